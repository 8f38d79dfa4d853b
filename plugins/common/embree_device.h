#pragma once
// Private to the plugins that trace with Embree (the simulator's headlight, the renderer's
// scenes): one Embree 3 device whose errors become exceptions. Embree reports an error
// through a C callback, which must not throw; the callback keeps the first error and its
// message, and check(), called after each setup step and after tracing, throws it as an
// Error naming the step. Nothing is printed: the library leaves output to its caller.
#include <embree3/rtcore.h>

#include <mutex>
#include <string>

#include "nearfield/error.h"

namespace nearfield::detail {

/// Embree's name of an error code (rtcore_device.h), for messages.
inline const char* embree_error_name(RTCError code) noexcept {
    switch (code) {
        case RTC_ERROR_NONE:
            return "RTC_ERROR_NONE";
        case RTC_ERROR_UNKNOWN:
            return "RTC_ERROR_UNKNOWN";
        case RTC_ERROR_INVALID_ARGUMENT:
            return "RTC_ERROR_INVALID_ARGUMENT";
        case RTC_ERROR_INVALID_OPERATION:
            return "RTC_ERROR_INVALID_OPERATION";
        case RTC_ERROR_OUT_OF_MEMORY:
            return "RTC_ERROR_OUT_OF_MEMORY";
        case RTC_ERROR_UNSUPPORTED_CPU:
            return "RTC_ERROR_UNSUPPORTED_CPU";
        case RTC_ERROR_CANCELLED:
            return "RTC_ERROR_CANCELLED";
    }
    return "an Embree error code this build does not know";
}

class EmbreeDevice {
  public:
    /// `config`: rtcNewDevice's configuration string (nullptr: Embree's defaults).
    explicit EmbreeDevice(const char* config) : m_device(rtcNewDevice(config)) {
        if (!m_device)
            throw Error("cannot create an Embree device", {}, "embree device configuration",
                        "a configuration Embree accepts on this CPU",
                        std::string(config ? config : "(defaults)") + ": " +
                            embree_error_name(rtcGetDeviceError(nullptr)));
        rtcSetDeviceErrorFunction(m_device, &EmbreeDevice::record, this);
    }
    ~EmbreeDevice() { rtcReleaseDevice(m_device); }
    EmbreeDevice(const EmbreeDevice&) = delete;
    EmbreeDevice& operator=(const EmbreeDevice&) = delete;

    RTCDevice get() const noexcept { return m_device; }

    /// Throws the first error Embree reported since the last check, naming `step`.
    void check(const std::string& step) {
        RTCError code;
        std::string message;
        {
            const std::lock_guard<std::mutex> lock(m_mutex);
            code = m_code;
            message = m_message;
            m_code = RTC_ERROR_NONE;
            m_message.clear();
        }
        // The device's own record too: it holds an error the callback may not have seen.
        const RTCError pending = rtcGetDeviceError(m_device);
        if (code == RTC_ERROR_NONE) code = pending;
        if (code == RTC_ERROR_NONE) return;
        throw Error("Embree failed", {}, step, "no error",
                    std::string(embree_error_name(code)) + (message.empty() ? "" : ": " + message));
    }

  private:
    static void record(void* self, RTCError code, const char* str) noexcept {
        auto* d = static_cast<EmbreeDevice*>(self);
        try {
            const std::lock_guard<std::mutex> lock(d->m_mutex);
            if (d->m_code != RTC_ERROR_NONE) return;  // the first error explains the rest
            d->m_code = code;
            d->m_message = str ? str : "";
        } catch (...) {
            // A message that cannot be stored: the code alone stays in Embree's own
            // record, which check() reads too.
        }
    }

    RTCDevice m_device;
    std::mutex m_mutex;
    RTCError m_code = RTC_ERROR_NONE;
    std::string m_message;
};

}  // namespace nearfield::detail
