#pragma once
/// \file cancel.h
/// Stopping a long call (simulation, conversion, photon tracing) from outside it: the caller
/// sets a flag, the call throws Cancelled soon after (within one progress step or solver
/// iteration), and writes nothing (every output is committed atomically at the end, so a
/// stopped call leaves no file, whole or partial). The Python bindings set the flag on
/// Ctrl-C; a renderer, when its user closes the job.

#include <atomic>
#include <string>

#include "nearfield/error.h"

namespace nearfield {

/// Thrown by a long call whose cancellation flag was set; names the call.
class Cancelled : public Error {
  public:
    explicit Cancelled(const std::string& what)
        : Error("cancelled", {}, what, {}, "its cancellation flag set") {}
};

/// While alive, long calls started on this thread watch `flag` (which must outlive the
/// scope): they throw Cancelled soon after it becomes true. Scopes nest; the innermost one
/// counts. Costs one relaxed atomic load per check.
class CancelScope {
  public:
    explicit CancelScope(const std::atomic<bool>& flag) noexcept;
    ~CancelScope();
    CancelScope(const CancelScope&) = delete;
    CancelScope& operator=(const CancelScope&) = delete;

  private:
    const std::atomic<bool>* m_previous;
};

/// The flag of the calling thread's innermost CancelScope, or null. A long call reads it
/// on the thread that called it and hands it to its workers (Progress does).
const std::atomic<bool>* current_cancel_flag() noexcept;

/// Throws Cancelled(what) when `flag` (may be null: never) is set.
inline void check_cancelled(const std::atomic<bool>* flag, const char* what) {
    if (flag && flag->load(std::memory_order_relaxed)) throw Cancelled(what);
}

/// The same with the calling thread's flag: for loops that run on the caller's thread
/// between parallel steps (a solver's iterations).
inline void check_cancelled(const char* what) { check_cancelled(current_cancel_flag(), what); }

}  // namespace nearfield
