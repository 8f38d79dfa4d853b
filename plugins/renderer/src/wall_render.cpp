#include "nearfield/renderer/wall_render.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>

#include "nearfield/error.h"
#include "nearfield/far_field.h"
#include "nearfield/renderer/scene.h"

namespace nearfield {

namespace {

// printf into a std::string (the lines the command line printed before they came here).
std::string format(const char* fmt, ...) {
    va_list args, again;
    va_start(args, fmt);
    va_copy(again, args);
    const int n = std::vsnprintf(nullptr, 0, fmt, args);
    va_end(args);
    std::string out(std::size_t(std::max(n, 0)) + 1, '\0');
    std::vsnprintf(out.data(), out.size(), fmt, again);
    va_end(again);
    out.resize(std::size_t(std::max(n, 0)));
    return out;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void check_settings(const WallRenderSettings& s) {
    if (s.method != "photons" && s.method != "quadrature")
        throw InvalidArgument("method", "'photons' or 'quadrature'", "'" + s.method + "'");
    if (s.distances_m.empty())
        throw InvalidArgument("wall distances", "at least one wall distance", "none");
    if (s.far_field && s.near_field)
        throw InvalidArgument("far_field and near_field", "at most one plan forced", "both");
    if (!(std::isfinite(s.far_tolerance) && s.far_tolerance > 0 && s.far_tolerance < 1))
        throw InvalidArgument("far_tolerance", "a finite RMS share in (0, 1)",
                              message_number(s.far_tolerance));
    if (!(std::isfinite(s.within_deg) && s.within_deg > 0 && s.within_deg < 90))
        throw InvalidArgument("within_deg", "a half-angle in (0, 90) degrees",
                              message_number(s.within_deg));
    if (s.k < 0)
        throw InvalidArgument("k", ">= 1, or 0 to choose it from the photons", std::to_string(s.k));
    if (s.method == "photons" && s.photons == 0)
        throw InvalidArgument("photons", "at least one photon", "0");
}

WallMap wall_shape(const WallRenderSettings& s, double d) {
    return s.window ? make_wall(d, *s.window) : make_wall(d, s.half_angle_deg, s.pixels);
}

}  // namespace

WallRenderReport render_walls(const LightField& lf, const WallRenderSettings& s,
                              const std::function<void(const std::string&)>& log) {
    check_settings(s);
    // Every wall's shape checked before any work (make_wall refuses a distance or a window
    // out of range by name).
    std::vector<WallMap> shapes;
    for (double d : s.distances_m) shapes.push_back(wall_shape(s, d));
    WallRenderReport report;
    const auto say = [&](const std::string& line, bool plan) {
        if (plan) report.plan.push_back(line);
        if (log) log(line);
    };

    // The plan's distance: the near-field emission inside, the point source beyond.
    const bool forced = s.far_field || s.near_field;
    if (!forced) {
        const double dmax = *std::max_element(s.distances_m.begin(), s.distances_m.end());
        const double search = std::max(2 * dmax, 1.0);
        report.far_field_distance_m =
            far_field_distance(lf, s.far_tolerance, lf.s_distance() * 1.5, search);
        report.far_field_found = report.far_field_distance_m < search;
        say(report.far_field_found
                ? format("far field within %.1f%% RMS of the peak beyond %.2f m (measured on "
                         "this file)",
                         100 * s.far_tolerance, report.far_field_distance_m)
                : format("the far field stays worse than %.1f%% RMS of the peak up to %.2f m "
                         "(measured on this file)",
                         100 * s.far_tolerance, search),
            true);
    }

    for (std::size_t i = 0; i < shapes.size(); ++i) {
        const double d = s.distances_m[i];
        RenderedWall r;
        r.distance_m = d;
        r.far_field = s.far_field ||
                      (!s.near_field && report.far_field_found && d >= report.far_field_distance_m);
        const bool far = r.far_field;
        say(format("plan for the wall at %.2f m: one planar receiver, direct light only (a lone "
                   "wall sees no other surface), %s, %s%s",
                   d, far ? "far-field point source" : "near-field emission",
                   s.method == "quadrature" ? (lf.planar() ? "exact quadrature over S"
                                                           : "Gauss-Legendre quadrature over S")
                                            : "photon map (signed photons, k-nearest estimate)",
                   forced ? " (forced)" : ""),
            true);
        r.wall = std::move(shapes[i]);
        WallMap& w = r.wall;
        const auto xs = w.xs(), ys = w.ys();
        const auto t0 = std::chrono::steady_clock::now();
        if (s.method == "quadrature") {
            w.values = far ? lf.far_field_wall(d, xs, ys) : lf.wall_irradiance(d, xs, ys);
            r.seconds = seconds_since(t0);
        } else {
            RenderPlan plan;
            plan.near_field = !far;
            plan.positive_photons = s.positive_photons;
            const auto photons =
                trace_photons(lf, wall_scene(d), plan, s.photons, s.seed, &r.photon_stats);
            // k = 0 lets the estimate choose it per pixel (r.k: the median over the lit region).
            r.k = estimate_wall(photons, 0, s.k, w);
            r.seconds = seconds_since(t0);
            // A lone planar receiver: the exact quadrature cross-checks the photon estimate.
            WallMap q = w;
            q.values = far ? lf.far_field_wall(d, xs, ys) : lf.wall_irradiance(d, xs, ys);
            r.vs_quadrature = compare_walls(w, q, 14.0);
            const PhotonStats& st = r.photon_stats;
            say(format("%llu photons (%llu on the wall), k = %d%s, sampling %.1f s, Embree "
                       "tracing %.1f s (thread time); photon map vs quadrature within 14 deg: "
                       "RMS %.3f%%, max %.3f%% of peak",
                       (unsigned long long)st.emitted, (unsigned long long)st.stored, r.k,
                       s.k == 0
                           ? " (chosen per pixel from the photons: the median over the lit region)"
                           : "",
                       st.seconds_sampling, st.seconds_tracing, 100 * r.vs_quadrature.rms_rel_peak,
                       100 * r.vs_quadrature.max_rel_peak),
                false);
        }
        r.title = std::string(far ? "far field" : "near field") + ", " + s.method;
        // What the file measured of each pixel: the EXR's `covered` channel.
        w.covered = lf.wall_coverage(d, xs, ys, far);
        const auto none = std::count(w.covered.begin(), w.covered.end(), 0.0f);
        const auto under_half =
            std::count_if(w.covered.begin(), w.covered.end(), [](float c) { return c < 0.5f; });
        const auto partly =
            std::count_if(w.covered.begin(), w.covered.end(), [](float c) { return c < 1.0f; });
        if (partly > 0)
            say(format("coverage (the EXR's `covered` channel): of %zu pixels, %lld receive no "
                       "ray the file measured, %lld fewer than half of them (hatched in the "
                       "PNG), %lld some unmeasured rays; what they show there is what was "
                       "measured, not darkness",
                       w.covered.size(), (long long)none, (long long)under_half, (long long)partly),
                false);
        // Near against far: the same wall under the far-field point source (the exact
        // quadrature of the file's intensity).
        if (!far && s.difference) {
            WallMap f = w;
            f.values = lf.far_field_wall(d, xs, ys);
            f.covered = lf.wall_coverage(d, xs, ys, true);
            r.near_vs_far = compare_walls(f, w, s.within_deg);
            say(format("near-field effect at %.2f m: far field vs near field within %.0f deg: "
                       "RMS %.3f%%, max %.3f%% of the near-field peak",
                       d, s.within_deg, 100 * r.near_vs_far.rms_rel_peak,
                       100 * r.near_vs_far.max_rel_peak),
                false);
            r.far_wall = std::move(f);
        }
        report.walls.push_back(std::move(r));
    }
    return report;
}

}  // namespace nearfield
