// Far-field accuracy against the rig's knobs, and what each costs in time: for an isotropic
// point and a Lambertian disk (r = 5 cm), the worst and RMS error of I(θ) inside 15° of the
// axis (0.5° steps, every 15° of azimuth) after simulate → convert, with the time of each
// step and the number of images. The first row is the default small preset; each later row
// changes the knobs named in it. Ratios are to the first row's time, measured in the same run.
// Usage: bench_far_field [--rays N]   (default 4e7; the far-field test uses 1.6e8)
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "nearfield/converter.h"
#include "nearfield/light_field.h"
#include "nearfield/simulator/luminaire.h"
#include "nearfield/simulator/planar_rig.h"

using namespace nearfield;

namespace {

struct Knobs {
    const char* label;
    double filter_z_m, filter_spacing_m, screen_spacing_m;
    int margin, degree;
};

struct Result {
    double worst = 0, rms = 0, seconds = 0;
    int images = 0;
};

Result measure(const Luminaire& lum, bool point, const Knobs& k, std::uint64_t rays) {
    PlanarRigSettings s = planar_preset("small", lum);
    s.filter_z_m = k.filter_z_m;
    s.filter_spacing_m = k.filter_spacing_m;
    s.screen_spacing_m = k.screen_spacing_m;
    s.filter_margin = k.margin;
    s.filter_degree = s.screen_degree = k.degree;
    s.rays = rays;
    s.grid = planar_grid(s, lum);
    const std::string dir = "bench-far-field";
    const auto t0 = std::chrono::steady_clock::now();
    const SimulationReport sim = simulate_planar(lum, s, dir);
    convert_acquisition(dir + "/manifest.json", dir + "/lf.nfl");
    Result r;
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.images = sim.images;
    const LightField lf = LightField::load(dir + "/lf.nfl");
    const double i0 = point ? 1.0 : M_PI * 0.05 * 0.05;
    double sum2 = 0;
    int n = 0;
    for (double th = 0; th <= 15.0; th += 0.5)
        for (double ph = 0; ph < 360; ph += 15) {
            const double t = th * M_PI / 180, p = ph * M_PI / 180;
            const double I =
                lf.intensity({std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)});
            const double e = I / (i0 * (point ? 1.0 : std::cos(t))) - 1;
            r.worst = std::max(r.worst, std::fabs(e));
            sum2 += e * e;
            ++n;
        }
    r.rms = std::sqrt(sum2 / n);
    return r;
}

}  // namespace

int main(int argc, char** argv) {
    std::uint64_t rays = 40'000'000;
    for (int i = 1; i + 1 < argc; ++i)
        if (!std::strcmp(argv[i], "--rays")) rays = std::uint64_t(std::atof(argv[i + 1]));
    const Knobs rows[] = {
        {"small preset (z_S 30 cm, h_S 45.5 mm, margin 2)", 0.30, 0.0455, 0.01638, 2, 2},
        {"  no margin", 0.30, 0.0455, 0.01638, 0, 2},
        {"  margin 4", 0.30, 0.0455, 0.01638, 4, 2},
        {"  degree 3", 0.30, 0.0455, 0.01638, 2, 3},
        {"  h_S 22.75 mm", 0.30, 0.02275, 0.01638, 2, 2},
        {"z_S 5 cm, h_S 15 mm, margin 6", 0.05, 0.015, 0.01638, 6, 2},
        {"  h_M 32.8 mm (the far-field test's rig)", 0.05, 0.015, 0.03276, 6, 2},
        {"  h_M 32.8 mm, margin 3", 0.05, 0.015, 0.03276, 3, 2},
    };
    const auto point = make_point(1.0);
    const auto disk = make_disk(0.05, 1.0);
    std::printf(
        "# far field inside 15 deg: worst / RMS of |I/I_exact - 1|, %% (%.3g rays per acquisition, "
        "one run)\n",
        double(rays));
    std::printf("%-46s %16s %8s %7s %16s %8s %7s\n", "rig", "point worst/rms", "s", "x first",
                "disk worst/rms", "s", "x first");
    double first_p = 0, first_d = 0;
    for (const Knobs& k : rows) {
        const Result p = measure(*point, true, k, rays), d = measure(*disk, false, k, rays);
        if (first_p == 0) first_p = p.seconds, first_d = d.seconds;
        char pc[32], dc[32];
        std::snprintf(pc, sizeof pc, "%.2f / %.2f", 100 * p.worst, 100 * p.rms);
        std::snprintf(dc, sizeof dc, "%.2f / %.2f", 100 * d.worst, 100 * d.rms);
        std::printf("%-46s %16s %8.2f %7.2f %16s %8.2f %7.2f   (%d / %d images)\n", k.label, pc,
                    p.seconds, p.seconds / first_p, dc, d.seconds, d.seconds / first_d, p.images,
                    d.images);
        std::fflush(stdout);
    }
    std::printf("(s: simulate + convert, 2 threads; x first: ratio to the first row's time)\n");
    return 0;
}
