#include "nearfield/progress.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace nearfield {

Progress::Progress(std::string what, std::uint64_t total, std::string unit)
    : m_what(std::move(what)),
      m_unit(std::move(unit)),
      m_total(total),
      m_start(std::chrono::steady_clock::now()) {
    const char* env = std::getenv("NEARFIELD_PROGRESS");
    m_enabled = env ? std::strcmp(env, "0") != 0 : isatty(STDERR_FILENO) == 1;
}

Progress::~Progress() { finish(); }

double Progress::seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - m_start).count();
}

void Progress::add(std::uint64_t n) {
    m_done += n;
    if (!m_enabled) return;
    const std::int64_t ms = std::int64_t(seconds() * 1000);
    std::int64_t last = m_last_draw_ms.load();
    if (ms - last >= 100 && m_last_draw_ms.compare_exchange_strong(last, ms)) draw(false);
}

void Progress::finish() {
    if (m_finished) return;
    m_finished = true;
    if (m_enabled) draw(true);
}

void Progress::draw(bool final) {
    const double t = seconds();
    const std::uint64_t done = final ? m_total : m_done.load();
    const double frac = m_total ? double(done) / double(m_total) : 1.0;
    const double rate = t > 0 ? double(done) / t : 0.0;
    const double left = rate > 0 ? double(m_total - std::min(done, m_total)) / rate : 0.0;
    char bar[31];
    const int fill = int(frac * 30);
    for (int i = 0; i < 30; ++i) bar[i] = i < fill ? '#' : '.';
    bar[30] = 0;
    auto human = [](double v, char* out, std::size_t n) {
        const char* suf = "";
        if (v >= 1e9) {
            v /= 1e9;
            suf = "G";
        } else if (v >= 1e6) {
            v /= 1e6;
            suf = "M";
        } else if (v >= 1e3) {
            v /= 1e3;
            suf = "k";
        }
        std::snprintf(out, n, "%.1f%s", v, suf);
    };
    char d[16], tot[16], r[16];
    human(double(done), d, sizeof d);
    human(double(m_total), tot, sizeof tot);
    human(rate, r, sizeof r);
    std::fprintf(stderr, "\r%-12s [%s] %5.1f%% %s/%s %s, %s %s/s, %s %.0fs   %s", m_what.c_str(),
                 bar, 100 * frac, d, tot, m_unit.c_str(), r, m_unit.c_str(),
                 final ? "took" : "left", final ? t : left, final ? "\n" : "");
    std::fflush(stderr);
}

}  // namespace nearfield
