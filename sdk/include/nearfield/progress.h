#pragma once
/// \file progress.h
/// A terminal progress bar for long work: done/total, rate, time left. Draws on stderr
/// only when it is a terminal (or NEARFIELD_PROGRESS=1), at most 10 times a second.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <string>

namespace nearfield {

class Progress {
  public:
    Progress(std::string what, std::uint64_t total, std::string unit);
    ~Progress();
    /// Thread-safe: add to the count done.
    void add(std::uint64_t n);
    /// Print the final line (called by the destructor if not before).
    void finish();
    double seconds() const;

  private:
    void draw(bool final);
    std::string m_what, m_unit;
    std::uint64_t m_total;
    std::atomic<std::uint64_t> m_done{0};
    std::atomic<std::int64_t> m_last_draw_ms{-1000};
    std::chrono::steady_clock::time_point m_start;
    bool m_enabled, m_finished = false;
};

}  // namespace nearfield
