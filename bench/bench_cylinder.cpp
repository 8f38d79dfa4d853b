// The report's error study of the cylindrical rig (§5), recomputed: Table 2 (maximum
// parallax error of the planar slide) and Table 3 (maximum reprojection error of the screen
// correction, Eq. 10), each printed beside the report's figures, plus the time each takes.
// docs/CYLINDRICAL.md holds this program's output and explains the differences. Then, given
// a cylindrical .nfl, the time of its wall quadrature: point by point (irradiance() at each
// pixel, the old path) against the node-outer sum wall_irradiance() uses, same wall, same run.
// Usage: bench_cylinder [FILE.nfl [PIXELS]]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "nearfield/light_field.h"
#include "nearfield/simulator/cylindrical_rig.h"
#include "nearfield/wall_map.h"

using namespace nearfield;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// Wall quadrature of a cylindrical file at 1.2 m, ±30°: the point-by-point sum over S nodes
// (irradiance() per pixel, threads over rows as the old wall_irradiance did) against the
// node-outer one; the largest difference relative to the peak (the same sum reordered).
void wall_timing(const std::string& path, int pixels) {
    const LightField lf = LightField::load(path);
    const WallMap w = make_wall(1.2, 30.0, pixels);
    const auto xs = w.xs(), ys = w.ys();
    auto t = std::chrono::steady_clock::now();
    const auto fast = lf.wall_irradiance(1.2, xs, ys);
    const double t_fast = seconds_since(t);
    t = std::chrono::steady_clock::now();
    std::vector<double> slow(fast.size());
    for (std::size_t iy = 0; iy < ys.size(); ++iy)
        for (std::size_t ix = 0; ix < xs.size(); ++ix)
            slow[iy * xs.size() + ix] = lf.irradiance({xs[ix], ys[iy], 1.2}, {0, 0, -1});
    const double t_slow = seconds_since(t);
    double peak = 0, diff = 0;
    for (std::size_t i = 0; i < fast.size(); ++i)
        peak = std::max(peak, std::fabs(slow[i])),
        diff = std::max(diff, std::fabs(fast[i] - slow[i]));
    std::printf("# cylindrical wall quadrature, %s, 1.2 m, %d x %d pixels\n", path.c_str(), pixels,
                pixels);
    std::printf("%-44s %10s %8s\n", "method", "seconds", "ratio");
    std::printf("%-44s %10.2f %8.2f\n", "point by point (irradiance() per pixel, 1 thread)", t_slow,
                1.0);
    std::printf("%-44s %10.2f %8.2f\n", "node-outer (wall_irradiance(), all threads)", t_fast,
                t_fast / t_slow);
    std::printf("largest difference %.2e of the peak\n", diff / peak);
}

}  // namespace

int main(int argc, char** argv) {
    if (argc > 1) {
        wall_timing(argv[1], argc > 2 ? std::atoi(argv[2]) : 61);
        return 0;
    }
    const auto t0 = std::chrono::steady_clock::now();
    // Table 2: R_S = 70 cm, D = 30 cm, the light source bounded by the inner radius; the
    // filter a degree-2 B-spline whose support is the aperture.
    const double apertures[5] = {3 * M_PI / 5, 3 * M_PI / 10, 3 * M_PI / 20, 3 * M_PI / 40,
                                 3 * M_PI / 80};
    const char* names[5] = {"3pi/5", "3pi/10", "3pi/20", "3pi/40", "3pi/80"};
    struct Row {
        const char* label;
        const char* projection;
        const char* position;
        double report[5];  // −1: not given
    };
    const Row rows[5] = {
        {"tangent, radial", "radial", "tangent", {0.21, 0.05, 0.038, 0.023, 0.0122}},
        {"tangent, un-projected", "unprojected", "tangent", {0.176, 0.07, 0.042, 0.024, 0.0123}},
        {"tangent, perpendicular", "perpendicular", "tangent", {-1, 0.08, 0.043, 0.025, 0.0124}},
        {"inner, radial", "radial", "inner", {0.84, 0.28, 0.168, 0.094, 0.05}},
        {"inner, perpendicular", "perpendicular", "inner", {0.56, 0.32, 0.178, 0.097, 0.051}}};
    // The report does not give the source radius it assumed ("bounded by the inner
    // radius"): the table is computed for a source filling S, for half of it, and for the
    // radius that makes one cell (tangent, radial, 3π/80) equal the report's 1.22%.
    double lo = 0.05, hi = 0.69;
    for (int it = 0; it < 40; ++it) {
        const double mid = 0.5 * (lo + hi);
        (max_parallax_error(0.70, apertures[4], 2, "radial", "tangent", mid) < 0.0122 ? lo : hi) =
            mid;
    }
    const double fitted = 0.5 * (lo + hi);
    for (double src : {0.7, 0.35, fitted}) {
        std::printf(
            "# Table 2: maximum parallax error, %% of the filter's peak (R_S = 0.70 m, source "
            "radius %.2f m, degree 2)\n",
            src);
        std::printf("%-24s", "aperture");
        for (const char* n : names) std::printf(" %16s", n);
        std::printf("\n");
        for (const Row& r : rows) {
            std::printf("%-24s", r.label);
            for (int i = 0; i < 5; ++i) {
                const double e =
                    max_parallax_error(0.70, apertures[i], 2, r.projection, r.position, src);
                char cell[32];
                if (r.report[i] >= 0)
                    std::snprintf(cell, sizeof cell, "%.2f (%.2f)", 100 * e, 100 * r.report[i]);
                else
                    std::snprintf(cell, sizeof cell, "%.2f (-)", 100 * e);
                std::printf(" %16s", cell);
            }
            std::printf("\n");
            std::fflush(stdout);
        }
        std::printf("(ours, the report's in brackets)\n\n");
    }
    // Table 3: original set-up R_S = R, source radius R/8, aperture π/20, D = 2R; each column
    // changes one factor. Pixel 1.25 mm (the paper camera: 1.2 m over 960 pixels).
    struct Col {
        const char* label;
        double source, distance, aperture, report;
    };
    const double R = 0.70;
    const Col cols[7] = {{"original", R / 8, 2 * R, M_PI / 20, 0.05},
                         {"light R/2", R / 2, 2 * R, M_PI / 20, 0.062},
                         {"light 0", 0.0, 2 * R, M_PI / 20, 0.038},
                         {"D = R", R / 8, R, M_PI / 20, 0.104},
                         {"D = 4R", R / 8, 4 * R, M_PI / 20, 0.024},
                         {"aperture 3pi/20", R / 8, 2 * R, 3 * M_PI / 20, 0.20},
                         {"aperture 3pi/80", R / 8, 2 * R, 3 * M_PI / 80, 0.032}};
    std::printf("# Table 3: maximum reprojection error, %% (R = R_S = 0.70 m, pixel 1.25 mm)\n");
    for (const Col& c : cols) std::printf(" %16s", c.label);
    std::printf("\n");
    for (const Col& c : cols) {
        char cell[32];
        std::snprintf(cell, sizeof cell, "%.2f (%.1f)",
                      100 * max_reprojection_error(R, c.distance, c.aperture, c.source, 0.00125),
                      100 * c.report);
        std::printf(" %16s", cell);
    }
    std::printf("\n(ours, the report's in brackets)\n");
    std::printf("\n%.1f s\n",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    return 0;
}
