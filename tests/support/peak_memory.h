#pragma once
// Peak resident memory of this process since a reset: Linux's VmHWM, reset by writing 5 to
// /proc/self/clear_refs. Resident pages are what the machine pays for; memory reserved and
// never touched is not charged (nor does it need to be).
#include <cstring>
#include <fstream>
#include <string>

namespace nearfield_test {

class PeakMemory {
  public:
    /// Resets the peak; `ok()` is false where the kernel does not allow it.
    PeakMemory() {
        std::ofstream f("/proc/self/clear_refs");
        f << "5";
        f.flush();
        m_ok = bool(f);
        m_before = kb("VmRSS:");
    }
    bool ok() const { return m_ok && m_before >= 0; }
    /// How far the peak rose above the memory resident at the reset, in bytes.
    long long growth_bytes() const { return (kb("VmHWM:") - m_before) * 1024ll; }

  private:
    static long kb(const char* key) {
        std::ifstream in("/proc/self/status");
        for (std::string line; std::getline(in, line);)
            if (line.rfind(key, 0) == 0) return std::stol(line.substr(std::strlen(key)));
        return -1;
    }
    bool m_ok = false;
    long m_before = -1;
};

}  // namespace nearfield_test
