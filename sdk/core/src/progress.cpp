#include "nearfield/progress.h"

#include <algorithm>
#include <mutex>
#include <utility>

#include "nearfield/cancel.h"

namespace nearfield {

namespace {

std::mutex g_handler_mutex;
std::shared_ptr<const ProgressHandler> g_handler;  // null: no handler

std::shared_ptr<const ProgressHandler> current_handler() {
    const std::lock_guard<std::mutex> lock(g_handler_mutex);
    return g_handler;
}

}  // namespace

ProgressHandler set_progress_handler(ProgressHandler handler) {
    auto next = handler ? std::make_shared<const ProgressHandler>(std::move(handler)) : nullptr;
    std::shared_ptr<const ProgressHandler> previous;
    {
        const std::lock_guard<std::mutex> lock(g_handler_mutex);
        previous = std::exchange(g_handler, std::move(next));
    }
    return previous ? *previous : ProgressHandler{};
}

Progress::Progress(std::string what, std::uint64_t total, std::string unit)
    : m_what(std::move(what)),
      m_unit(std::move(unit)),
      m_total(total),
      m_start(std::chrono::steady_clock::now()),
      m_handler(current_handler()),
      m_cancel(current_cancel_flag()) {
    m_enabled = m_handler != nullptr;
}

Progress::~Progress() {
    try {
        finish();
    } catch (...) {  // a destructor cannot pass it on (progress.h)
    }
}

double Progress::seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - m_start).count();
}

void Progress::add(std::uint64_t n) {
    check_cancelled(m_cancel, m_what.c_str());
    m_done += n;
    if (!m_enabled.load(std::memory_order_relaxed)) return;
    const std::int64_t ms = std::int64_t(seconds() * 1000);
    std::int64_t last = m_last_report_ms.load();
    if (ms - last >= 100 && m_last_report_ms.compare_exchange_strong(last, ms)) report(false);
}

void Progress::finish() {
    if (m_finished) return;
    m_finished = true;
    if (m_enabled.load()) report(true);
}

void Progress::report(bool final) {
    ProgressReport r;
    r.what = m_what;
    r.unit = m_unit;
    r.total = m_total;
    r.done = final ? m_total : std::min(m_done.load(), m_total);
    r.seconds = seconds();
    r.final = final;
    try {
        (*m_handler)(r);
    } catch (...) {
        // A failing handler ends the call (an exception from a Python handler, even
        // KeyboardInterrupt, is the user's and goes back to them): no more reports, and
        // the exception leaves add() or finish() like Cancelled.
        m_enabled = false;
        throw;
    }
}

}  // namespace nearfield
