// Next-event estimation with the light-source interface (light_source.h) against the area
// lights renderers already have: the per-point relative standard deviation of the irradiance
// estimate L cos θ_x / p over the lit part of a wall (median and mean over the points), and
// the time per sample with one sample per fresh point (each sample at a new point, jittered
// within the wall's grid cell: what a path tracer's vertices are).
//   - exact: sample_li with LiSampling::Exact (the point's distribution built per call);
//   - cached: LiSampling::Cached at node spacings `--cells` (h_M units); its nodes are built
//     in a first pass over fresh points (the "build" column: seconds, nodes, MB) and the
//     timed pass reuses them, as a render does after its first samples;
//   - uniform on S: y uniform over the file's S rectangle (an emitter built on radiance()
//     alone, without tabulating);
//   - ideal disk: the Lambertian disk itself (r = 5 cm, L = 1) sampled uniformly by area —
//     what Mitsuba's or pbrt's disk area light does, the floor a measured source is held to;
//   - radiance(): one evaluation of the file, the unit the cost is stated in.
// For the disk through the small planar rig (exact dual and non-negative projection), the
// procedural headlight (small preset), and any --file given (e.g. the demo's
// headlight-nonnegative.nfl), at walls 1.2, 3 and 10 m; points on a 15 × 15 grid within
// ±12° kept where the exact irradiance exceeds 5 % of the grid's peak.
// Usage: bench_light_source [--samples N] [--dir D] [--file F.nfl]... [--cells c1,c2,...]
//                           [--defensive EPS] [--no-small]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <sstream>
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

struct Spread {
    double median = 0, mean = 0;  // of the per-point relative standard deviation
    // max over points |mean/E − 1| over the pooled standard error: the relative variance
    // averaged over the points (a point's own 1000 samples understate a near-zero-variance
    // estimator's: the cached sampler's values sit within 0.5% of E but for rare zeros, 553
    // in 2·10⁶ at the disk's worst point, which most sets of 1000 miss — the per-point
    // error made an unbiased sampler look 56σ off).
    double bias = 0;
};

// Per-point relative std of f(x, u) (an estimate of E at x) from n samples at each point.
template <class Estimator>
Spread spread(const std::vector<Vec3>& xs, const std::vector<double>& exact, int n, Estimator f) {
    Spread r;
    Rng rng(5);
    std::vector<double> rel, off;
    double pooled = 0;
    for (std::size_t i = 0; i < xs.size(); ++i) {
        double s = 0, s2 = 0;
        for (int k = 0; k < n; ++k) {
            const double u[2] = {rng.uniform(), rng.uniform()};
            const double v = f(xs[i], u);
            s += v;
            s2 += v * v;
        }
        const double mean = s / n, var = std::max(0.0, s2 / n - mean * mean);
        rel.push_back(std::sqrt(var) / exact[i]);
        r.mean += rel.back();
        pooled += rel.back() * rel.back();
        off.push_back(std::fabs(mean / exact[i] - 1));
    }
    r.mean /= double(xs.size());
    const double se = std::sqrt(pooled / double(xs.size()) / n);
    for (double o : off)
        if (se > 0) r.bias = std::max(r.bias, o / se);
    std::sort(rel.begin(), rel.end());
    r.median = rel[rel.size() / 2];
    return r;
}

// ns per sample of f over `count` fresh points: each a lit grid point jittered by up to half
// a grid step in both directions on the wall.
template <class Estimator>
double ns_fresh(const std::vector<Vec3>& xs, double step_m, std::size_t count, unsigned seed,
                Estimator f) {
    Rng rng(seed);
    std::vector<Vec3> pts(count);
    std::vector<double> us(2 * count);
    for (std::size_t i = 0; i < count; ++i) {
        const Vec3& x = xs[i % xs.size()];
        pts[i] = {x.x + (rng.uniform() - 0.5) * step_m, x.y + (rng.uniform() - 0.5) * step_m, x.z};
        us[2 * i] = rng.uniform();
        us[2 * i + 1] = rng.uniform();
    }
    double sink = 0;
    const auto t0 = clk::now();
    for (std::size_t i = 0; i < count; ++i) sink += f(pts[i], &us[2 * i]);
    const double ns = std::chrono::duration<double, std::nano>(clk::now() - t0).count() / count;
    if (sink == 12345.678) std::puts("");  // keeps the loop
    return ns;
}

void row(const std::string& file, double d, const std::string& method, const Spread& r, double ns,
         double ns_radiance, const std::string& note) {
    char med[32] = "-", mean[32] = "-", bias[32] = "-";
    if (r.median >= 0) {
        std::snprintf(med, sizeof med, "%.4g", r.median);
        std::snprintf(mean, sizeof mean, "%.4g", r.mean);
        std::snprintf(bias, sizeof bias, "%.1f", r.bias);
    }
    std::printf("%-24s %5.1f %-14s %10s %10s %8s %10.0f %9.1f  %s\n", file.c_str(), d,
                method.c_str(), med, mean, bias, ns, ns / ns_radiance, note.c_str());
}

double nee(const LightSource& ls, Vec3 x, const double* u) {
    const LiSample q = ls.sample_li(x, u);
    return q.pdf > 0 ? q.radiance * (-q.wi.z) / q.pdf : 0.0;  // receiver normal −z
}

}  // namespace

int main(int argc, char** argv) {
    int samples = 2000;
    std::string dir = "/tmp/nearfield-bench-light-source";
    std::vector<std::string> files;
    std::vector<double> cells = {0.5, 1.0, 2.0};
    double defensive = LiSamplerSettings{}.defensive;
    bool small = true;
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--samples") && i + 1 < argc)
            samples = std::atoi(argv[++i]);
        else if (!std::strcmp(argv[i], "--dir") && i + 1 < argc)
            dir = argv[++i];
        else if (!std::strcmp(argv[i], "--file") && i + 1 < argc)
            files.push_back(argv[++i]);
        else if (!std::strcmp(argv[i], "--defensive") && i + 1 < argc)
            defensive = std::atof(argv[++i]);
        else if (!std::strcmp(argv[i], "--no-small"))
            small = false;
        else if (!std::strcmp(argv[i], "--cells") && i + 1 < argc) {
            cells.clear();
            std::stringstream ss(argv[++i]);
            for (std::string c; std::getline(ss, c, ',');) cells.push_back(std::atof(c.c_str()));
        } else {
            std::fprintf(stderr,
                         "usage: bench_light_source [--samples N] [--dir D] [--file F.nfl]... "
                         "[--cells c1,c2,...] [--defensive EPS] [--no-small]\n");
            return 2;
        }
    }
    std::vector<std::string> names;
    if (small) {
        std::filesystem::create_directories(dir + "/disk");
        std::filesystem::create_directories(dir + "/headlight");
        const auto disk = make_disk(0.05, 1.0);
        const auto lamp = make_headlight(10.0);
        ConvertOptions nonneg;
        nonneg.nonnegative = true;
        if (!std::filesystem::exists(dir + "/disk-nonnegative.nfl")) {
            simulate_planar(*disk, planar_preset("small", *disk), dir + "/disk");
            convert_acquisition(dir + "/disk/manifest.json", dir + "/disk.nfl");
            convert_acquisition(dir + "/disk/manifest.json", dir + "/disk-nonnegative.nfl", nonneg);
        }
        if (!std::filesystem::exists(dir + "/headlight-nonnegative.nfl")) {
            simulate_planar(*lamp, planar_preset("small", *lamp), dir + "/headlight");
            convert_acquisition(dir + "/headlight/manifest.json", dir + "/headlight.nfl");
            convert_acquisition(dir + "/headlight/manifest.json",
                                dir + "/headlight-nonnegative.nfl", nonneg);
        }
        for (const char* n : {"disk", "disk-nonnegative", "headlight", "headlight-nonnegative"})
            names.push_back(dir + "/" + n + ".nfl");
    }
    names.insert(names.end(), files.begin(), files.end());

    std::printf(
        "# NEE of wall irradiance, one thread: per-point relative std of L cos/p (median, mean "
        "over the lit points;\n# %d samples a point), max |bias| in pooled standard errors, ns per "
        "sample at fresh points, that over one radiance() call\n",
        samples);
    std::printf("%-24s %5s %-14s %10s %10s %8s %10s %9s  %s\n", "file", "wall", "method",
                "rel.std md", "mean", "bias", "ns/sample", "x rad()", "build / note");
    const Spread none{-1, -1, -1};
    for (const std::string& path : names) {
        const auto lf = std::make_shared<const LightField>(LightField::load(path));
        const std::string name = std::filesystem::path(path).stem().string();
        LiSamplerSettings exact_settings;
        exact_settings.method = LiSampling::Exact;
        const LightSource exact_ls(lf, 0, {}, exact_settings);
        const bool is_disk = name.rfind("disk", 0) == 0;
        for (const double d : {1.2, 3.0, 10.0}) {
            std::vector<Vec3> grid, xs;
            std::vector<double> all, exact;
            for (int i = 0; i < 15; ++i)
                for (int j = 0; j < 15; ++j)
                    grid.push_back({d * std::tan((-12 + 24.0 * i / 14) * M_PI / 180),
                                    d * std::tan((-12 + 24.0 * j / 14) * M_PI / 180), d});
            const double step = d * std::tan(24.0 / 14 * M_PI / 180);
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
            // The unit of cost: radiance() along the exact sampler's directions.
            std::vector<Ray> rays;
            {
                Rng rng(9);
                for (const Vec3& x : xs)
                    for (int k = 0; k < 50; ++k) {
                        const double u[2] = {rng.uniform(), rng.uniform()};
                        const LiSample q = exact_ls.sample_li(x, u);
                        if (q.pdf > 0) rays.push_back({q.point, -1.0 * q.wi});
                    }
            }
            double sink = 0, ns_rad = 1e300;
            for (int pass = 0; pass < 3; ++pass) {  // the fastest of three, as for the samplers
                const auto t0 = clk::now();
                for (int rep = 0; rep < 20; ++rep)
                    for (const Ray& r : rays) sink += lf->radiance(r);
                ns_rad = std::min(
                    ns_rad, std::chrono::duration<double, std::nano>(clk::now() - t0).count() /
                                (20.0 * double(rays.size())));
            }
            row(name, d, "radiance()", none, ns_rad, ns_rad, sink == 0 ? "(no light)" : "");
            if (is_disk) {
                std::vector<double> closed;
                for (const Vec3& x : xs)
                    closed.push_back(
                        disk_irradiance_closed_form(0.05, 1.0, d, std::hypot(x.x, x.y)));
                auto disk = [](Vec3 x, const double* u) {
                    const double rr = 0.05 * std::sqrt(u[0]), ph = 2 * M_PI * u[1];
                    const Vec3 y{rr * std::cos(ph), rr * std::sin(ph), 0};
                    const Vec3 dd = x - y;
                    const double r2 = dot(dd, dd), c = dd.z / std::sqrt(r2);
                    return 1.0 * c * c / r2 * M_PI * 0.05 * 0.05;
                };
                row(name, d, "ideal disk", spread(xs, closed, samples, disk),
                    ns_fresh(xs, step, 200000, 3, disk), ns_rad, "");
            }
            auto f_exact = [&](Vec3 x, const double* u) { return nee(exact_ls, x, u); };
            row(name, d, "exact", spread(xs, exact, std::min(samples, 200), f_exact),
                ns_fresh(xs, step, std::max<std::size_t>(200, 20 * xs.size()), 3, f_exact), ns_rad,
                "");
            for (const double cell : cells) {
                LiSamplerSettings cs;
                cs.cell = cell;
                cs.defensive = defensive;
                const LightSource ls(lf, 0, {}, cs);
                auto f = [&](Vec3 x, const double* u) { return nee(ls, x, u); };
                // The first pass builds the nodes the wall's fresh points touch.
                const auto b0 = clk::now();
                ns_fresh(xs, step, 200000, 7, f);
                const double build_s = std::chrono::duration<double>(clk::now() - b0).count();
                // The fastest of three passes over the same fresh points (the first may still
                // build a few nodes; the shared cores' drift shows in the others).
                double ns = ns_fresh(xs, step, 200000, 3, f);
                for (int rep = 0; rep < 2; ++rep)
                    ns = std::min(ns, ns_fresh(xs, step, 200000, 3, f));
                const LiCacheStats st = ls.cache_stats();
                char note[128];
                std::snprintf(note, sizeof note, "first 2e5: %.2f s, %zu nodes (%zu lit), %.1f MB",
                              build_s, st.nodes, st.lit_nodes, double(st.bytes) / 1e6);
                char method[32];
                std::snprintf(method, sizeof method, "cached %.2g", cell);
                row(name, d, method, spread(xs, exact, samples, f), ns, ns_rad, note);
            }
            const EmittingSurface s = exact_ls.surface();
            auto uniform = [&](Vec3 x, const double* u) {
                const Vec3 y = s.corner + u[0] * s.edge_u + u[1] * s.edge_v;
                const Vec3 dd = x - y;
                const double r2 = dot(dd, dd), c = dd.z / std::sqrt(r2);
                return lf->radiance({y, dd}) * c * c / r2 * s.area();
            };
            row(name, d, "uniform on S", spread(xs, exact, samples, uniform),
                ns_fresh(xs, step, 200000, 3, uniform), ns_rad, "");
        }
    }
    return 0;
}
