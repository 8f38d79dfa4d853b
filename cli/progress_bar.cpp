#include "progress_bar.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>

namespace nearfield::cli {

namespace {

// 1234567 -> "1.2M": the bar's counts and rates.
void human(double v, char* out, std::size_t n) {
    const char* suffix = "";
    if (v >= 1e9) {
        v /= 1e9;
        suffix = "G";
    } else if (v >= 1e6) {
        v /= 1e6;
        suffix = "M";
    } else if (v >= 1e3) {
        v /= 1e3;
        suffix = "k";
    }
    std::snprintf(out, n, "%.1f%s", v, suffix);
}

}  // namespace

void draw_progress_bar(const ProgressReport& r) {
    // Reports of one call can come from two threads at once (a final one overtaking the
    // last); the line is drawn whole.
    static std::mutex draw_mutex;
    const std::lock_guard<std::mutex> lock(draw_mutex);
    const double frac = r.total ? double(r.done) / double(r.total) : 1.0;
    const double rate = r.seconds > 0 ? double(r.done) / r.seconds : 0.0;
    const double left = rate > 0 ? double(r.total - r.done) / rate : 0.0;
    char bar[31];
    const int fill = int(frac * 30);
    for (int i = 0; i < 30; ++i) bar[i] = i < fill ? '#' : '.';
    bar[30] = 0;
    char done[16], total[16], per_s[16];
    human(double(r.done), done, sizeof done);
    human(double(r.total), total, sizeof total);
    human(rate, per_s, sizeof per_s);
    std::fprintf(stderr, "\r%-12s [%s] %5.1f%% %s/%s %s, %s %s/s, %s %.0fs   %s", r.what.c_str(),
                 bar, 100 * frac, done, total, r.unit.c_str(), per_s, r.unit.c_str(),
                 r.final ? "took" : "left", r.final ? r.seconds : left, r.final ? "\n" : "");
    std::fflush(stderr);
}

void install_progress_bar() {
    const char* env = std::getenv("NEARFIELD_PROGRESS");
    if (env ? std::strcmp(env, "0") != 0 : isatty(STDERR_FILENO) == 1)
        set_progress_handler(draw_progress_bar);
}

}  // namespace nearfield::cli
