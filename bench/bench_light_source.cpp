// Next-event estimation with the light-source interface (light_source.h) against the area
// lights renderers already have: the per-sample variance of the irradiance estimate
// L cos θ_x / p over the lit part of a wall, and the time per sample.
//   - light source: sample_li (the per-point |L| term distribution of the wall quadrature);
//   - uniform on S: y uniform over the file's S rectangle (what an emitter built on
//     radiance() alone does without tabulating);
//   - ideal disk: the Lambertian disk itself (r = 5 cm, L = 1) as an area light sampled
//     uniformly by area — what Mitsuba's or pbrt's disk area light does; the floor a
//     measured light source is compared with.
// "ls, per point": the light source with a point's samples drawn in one call.
// For the disk through the small planar rig (exact dual and non-negative projection) and the
// procedural headlight (small preset), at walls 1.2 and 3 m; points on a 15 × 15 grid
// within ±12° kept where the exact irradiance exceeds 5 % of the grid's peak.
// Usage: bench_light_source [--samples N] [--dir D]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "nearfield/converter.h"
#include "nearfield/light_source.h"
#include "nearfield/rng.h"
#include "nearfield/simulator/luminaire.h"
#include "nearfield/simulator/planar_rig.h"

using namespace nearfield;
using clk = std::chrono::steady_clock;

namespace {

struct Result {
    double rel_var = 0;  // mean over points of Var[f]/E², per sample
    double bias = 0;     // max over points |mean − E| / E in units of the standard error
    double ns = 0;       // per sample
};

// f(y) estimates E at x (normal −z) from uniforms; the mean over points of the per-sample
// relative variance.
template <class Estimator>
Result measure(const std::vector<Vec3>& xs, const std::vector<double>& exact, int n, Estimator f) {
    Result r;
    Rng rng(5);
    const auto t0 = clk::now();
    for (std::size_t i = 0; i < xs.size(); ++i) {
        double s = 0, s2 = 0;
        for (int k = 0; k < n; ++k) {
            const double u[2] = {rng.uniform(), rng.uniform()};
            const double v = f(xs[i], u);
            s += v;
            s2 += v * v;
        }
        const double mean = s / n, var = std::max(0.0, s2 / n - mean * mean);
        r.rel_var += var / (exact[i] * exact[i]);
        const double se = std::sqrt(var / n);
        if (se > 0) r.bias = std::max(r.bias, std::fabs(mean - exact[i]) / se);
    }
    r.ns =
        std::chrono::duration<double, std::nano>(clk::now() - t0).count() / (double(xs.size()) * n);
    r.rel_var /= double(xs.size());
    return r;
}

// The bias column only for the light source: a heavy-tailed estimator (uniform on S, most
// samples 0) underestimates its own variance over a few thousand samples, so its "bias in
// standard errors" would mislead (2·10⁶ of its samples agree with the quadrature).
void row(const char* file, double d, const char* method, const Result& r, double floor, bool bias) {
    char b[32] = "-";
    if (bias) std::snprintf(b, sizeof b, "%.1f", r.bias);
    char v[32] = "-";
    if (floor > 0) std::snprintf(v, sizeof v, "%.4g", r.rel_var / floor);
    std::printf("%-22s %5.1f %-14s %14.4g %12s %10s %10.0f\n", file, d, method,
                std::sqrt(r.rel_var), v, b, r.ns);
}

}  // namespace

int main(int argc, char** argv) {
    int samples = 2000;
    std::string dir = "/tmp/nearfield-bench-light-source";
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--samples") && i + 1 < argc)
            samples = std::atoi(argv[++i]);
        else if (!std::strcmp(argv[i], "--dir") && i + 1 < argc)
            dir = argv[++i];
        else {
            std::fprintf(stderr, "usage: bench_light_source [--samples N] [--dir D]\n");
            return 2;
        }
    }
    std::filesystem::create_directories(dir + "/disk");
    std::filesystem::create_directories(dir + "/headlight");
    const auto disk = make_disk(0.05, 1.0);
    const auto lamp = make_headlight(10.0);
    simulate_planar(*disk, planar_preset("small", *disk), dir + "/disk");
    simulate_planar(*lamp, planar_preset("small", *lamp), dir + "/headlight");
    ConvertOptions nonneg;
    nonneg.nonnegative = true;
    convert_acquisition(dir + "/disk/manifest.json", dir + "/disk.nfl");
    convert_acquisition(dir + "/disk/manifest.json", dir + "/disk-nonnegative.nfl", nonneg);
    convert_acquisition(dir + "/headlight/manifest.json", dir + "/headlight.nfl");
    convert_acquisition(dir + "/headlight/manifest.json", dir + "/headlight-nonnegative.nfl",
                        nonneg);

    std::printf(
        "# NEE of wall irradiance: per-sample relative std (mean over lit points), variance ratio "
        "to the ideal\n"
        "# disk area light on the same points, max |bias| in standard errors, ns per sample (one "
        "thread);\n"
        "# %d samples per point\n",
        samples);
    std::printf("%-22s %5s %-14s %14s %12s %10s %10s\n", "file", "wall", "method", "rel. std",
                "var / disk", "bias (se)", "ns/sample");
    for (const char* name : {"disk", "disk-nonnegative", "headlight", "headlight-nonnegative"}) {
        const auto lf =
            std::make_shared<const LightField>(LightField::load(dir + "/" + name + ".nfl"));
        const LightSource ls(lf);
        const bool is_disk = std::strncmp(name, "disk", 4) == 0;
        for (const double d : {1.2, 3.0}) {
            std::vector<Vec3> grid, xs;
            std::vector<double> all, exact;
            for (int i = 0; i < 15; ++i)
                for (int j = 0; j < 15; ++j)
                    grid.push_back({d * std::tan((-12 + 24.0 * i / 14) * M_PI / 180),
                                    d * std::tan((-12 + 24.0 * j / 14) * M_PI / 180), d});
            double peak = 0;
            for (const Vec3& x : grid) {
                all.push_back(lf->wall_irradiance(d, {x.x}, {x.y})[0]);
                peak = std::max(peak, all.back());
            }
            for (std::size_t i = 0; i < grid.size(); ++i)
                if (all[i] > 0.05 * peak) {
                    xs.push_back(grid[i]);
                    exact.push_back(all[i]);
                }
            const Vec3 n{0, 0, -1};
            // The ideal disk: uniform by area over the disk at z = 0, E by its closed form.
            double floor = 0;
            if (is_disk) {
                std::vector<double> closed;
                for (const Vec3& x : xs)
                    closed.push_back(
                        disk_irradiance_closed_form(0.05, 1.0, d, std::hypot(x.x, x.y)));
                const Result r = measure(xs, closed, samples, [&](Vec3 x, const double* u) {
                    const double rr = 0.05 * std::sqrt(u[0]), ph = 2 * M_PI * u[1];
                    const Vec3 y{rr * std::cos(ph), rr * std::sin(ph), 0};
                    const Vec3 dd = x - y;
                    const double r2 = dot(dd, dd), c = dd.z / std::sqrt(r2);
                    return 1.0 * c * c / r2 * M_PI * 0.05 * 0.05;
                });
                floor = r.rel_var;
                row(name, d, "ideal disk", r, floor, false);
            }
            row(name, d, "light source",
                measure(xs, exact, samples,
                        [&](Vec3 x, const double* u) {
                            const LiSample q = ls.sample_li(x, u);
                            return q.pdf > 0 ? q.radiance * dot(n, q.wi) / q.pdf : 0.0;
                        }),
                floor, true);
            {
                // The same estimator with all samples of a point drawn by one call: the point's
                // distribution built once (several shadow rays per shading point).
                Result r;
                Rng rng(5);
                std::vector<double> u(2 * std::size_t(samples));
                std::vector<LiSample> q(static_cast<std::size_t>(samples));
                const auto t0 = clk::now();
                for (std::size_t i = 0; i < xs.size(); ++i) {
                    for (double& v : u) v = rng.uniform();
                    ls.sample_li(xs[i], u.data(), q.size(), q.data());
                    double sum = 0, sum2 = 0;
                    for (const LiSample& e : q) {
                        const double v = e.pdf > 0 ? e.radiance * dot(n, e.wi) / e.pdf : 0.0;
                        sum += v;
                        sum2 += v * v;
                    }
                    const double mean = sum / samples;
                    r.rel_var +=
                        std::max(0.0, sum2 / samples - mean * mean) / (exact[i] * exact[i]);
                }
                r.ns = std::chrono::duration<double, std::nano>(clk::now() - t0).count() /
                       (double(xs.size()) * samples);
                r.rel_var /= double(xs.size());
                row(name, d, "ls, per point", r, floor, false);
            }
            {
                // The runtime's radiance() and the source's li() on the sampled directions, per
                // call (the baseline a sample_li is measured against).
                std::vector<LiSample> q;
                Rng rng(9);
                for (const Vec3& x : xs)
                    for (int k = 0; k < 200; ++k) {
                        const double u[2] = {rng.uniform(), rng.uniform()};
                        q.push_back(ls.sample_li(x, u));
                    }
                double sink = 0;
                auto t0 = clk::now();
                for (int rep = 0; rep < 20; ++rep)
                    for (std::size_t i = 0; i < q.size(); ++i)
                        sink += lf->radiance({q[i].point, -1.0 * q[i].wi});
                const double ns_rad =
                    std::chrono::duration<double, std::nano>(clk::now() - t0).count() /
                    (20.0 * double(q.size()));
                t0 = clk::now();
                for (int rep = 0; rep < 20; ++rep)
                    for (std::size_t i = 0; i < q.size(); ++i) sink += ls.li(xs[i / 200], q[i].wi);
                const double ns_li =
                    std::chrono::duration<double, std::nano>(clk::now() - t0).count() /
                    (20.0 * double(q.size()));
                std::printf("%-22s %5.1f %-14s %14s %12s %10s %10.0f\n", name, d, "radiance()", "",
                            "", "", ns_rad);
                std::printf("%-22s %5.1f %-14s %14s %12s %10s %10.0f   (checksum %.3g)\n", name, d,
                            "li()", "", "", "", ns_li, sink);
            }
            const EmittingSurface s = ls.surface();
            row(name, d, "uniform on S",
                measure(xs, exact, samples,
                        [&](Vec3 x, const double* u) {
                            const Vec3 y = s.corner + u[0] * s.edge_u + u[1] * s.edge_v;
                            const Vec3 dd = x - y;
                            const double r2 = dot(dd, dd), c = dd.z / std::sqrt(r2);
                            return lf->radiance({y, dd}) * c * c / r2 * s.area();
                        }),
                floor, false);
        }
    }
    return 0;
}
