#pragma once
/// \file progress.h
/// Progress of long calls (simulation, conversion, photon tracing) as reports to a handler
/// the application installs. The library draws nothing itself: the command-line tool
/// installs a terminal bar, a Python program a callback of its own.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

namespace nearfield {

/// One report of a long call's progress.
struct ProgressReport {
    std::string what;         ///< the call: "simulate", "convert", "photons", …
    std::string unit;         ///< what it counts: "rays", "images", "photons"
    std::uint64_t done = 0;   ///< units done (done == total in the final report)
    std::uint64_t total = 0;  ///< units in all
    double seconds = 0;       ///< since the call began
    bool final = false;       ///< the call's last report
};

/// Receives progress reports. Long calls report at most 10 times a second and once at
/// their end, from whichever of their threads advances them: a handler must be
/// thread-safe and quick. An exception it throws ends that call: it leaves the library's
/// Progress::add() (or finish()) on the reporting thread and stops the call as Cancelled
/// would (nothing written), and reaches the caller; no more reports of that call follow.
/// Only the final report a Progress sends from its destructor (finish() not called) cannot
/// pass an exception on, and drops it.
using ProgressHandler = std::function<void(const ProgressReport&)>;

/// Installs the process's progress handler; an empty one (the default) silences progress.
/// Calls already running keep the handler they started with. Returns the one replaced.
/// Safe to call from any thread.
ProgressHandler set_progress_handler(ProgressHandler handler);

/// The reporting side, used by the library's long calls: counts units done from any
/// thread and reports to the handler installed when it was made. It also watches the
/// cancellation flag of the thread that made it (cancel.h): add() throws Cancelled once the
/// flag is set, from whichever thread calls it.
class Progress {
  public:
    Progress(std::string what, std::uint64_t total, std::string unit);
    ~Progress();
    Progress(const Progress&) = delete;
    Progress& operator=(const Progress&) = delete;
    /// Thread-safe: add to the count done. Throws Cancelled when the call was cancelled, and
    /// what the handler threw when it failed.
    void add(std::uint64_t n);
    /// Send the final report (the destructor does, if not before, dropping what a failing
    /// handler throws). Throws what the handler throws.
    void finish();
    double seconds() const;

  private:
    void report(bool final);
    std::string m_what, m_unit;
    std::uint64_t m_total;
    std::atomic<std::uint64_t> m_done{0};
    std::atomic<std::int64_t> m_last_report_ms{-1000};
    std::chrono::steady_clock::time_point m_start;
    std::shared_ptr<const ProgressHandler> m_handler;  // null: no reports
    const std::atomic<bool>* m_cancel;                 // null: cannot be cancelled
    std::atomic<bool> m_enabled{false};
    bool m_finished = false;
};

}  // namespace nearfield
