#include "nearfield/simulator/planar_rig.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>
#include <vector>

#include "emit_rays.h"
#include "nearfield/bspline.h"
#include "nearfield/error.h"
#include "nearfield/manifest.h"
#include "nearfield/output_file.h"
#include "nearfield/parallel.h"
#include "nearfield/progress.h"
#include "rig_grid.h"
#include "rig_images.h"

namespace nearfield {

std::array<int, 2> planar_grid(const PlanarRigSettings& s, const Luminaire& lum) {
    if (!(s.filter_spacing_m > 0) || !(s.filter_z_m > 0) || !(s.screen_z_m > s.filter_z_m))
        throw InvalidArgument("rig", "filter spacing > 0 and 0 < filter distance < screen distance",
                              std::to_string(s.filter_spacing_m) + ", " +
                                  std::to_string(s.filter_z_m) + ", " +
                                  std::to_string(s.screen_z_m));
    // Footprint on S of every ray from the source to the screen: |u| ≤ R + (W/2 + R)·z_S/z_M.
    const double R = lum.radius(), h = s.filter_spacing_m;
    std::array<int, 2> g{};
    for (std::size_t a = 0; a < 2; ++a) {
        const double U = R + (0.5 * s.screen_size_m[a] + R) * s.filter_z_m / s.screen_z_m;
        g[a] = detail::positions_covering(U, h, s.filter_degree, s.filter_margin);
    }
    return g;
}

PlanarRigSettings planar_preset(const std::string& name, const Luminaire& lum) {
    PlanarRigSettings s;
    s.preset = name;
    if (name == "small") {
        s.pixels = {240, 200};
        s.rays = 40'000'000;
    } else if (name == "paper") {
        // Table 4 and §6.2 of the report: 30 cm, 75 cm, a 120 × 100 cm screen imaged at
        // 960 × 840, and 23 × 15 positions of the smaller quadratic filter (support 49.14 mm,
        // knot spacing 16.38 mm), which cover ±18 × ±11 cm of the filter plane.
        s.filter_spacing_m = 0.01638;
        s.pixels = {960, 840};
        s.grid = {23, 15};
        s.rays = 400'000'000;
    } else if (name == "headlight") {
        // The rig that holds a headlight from 0.5 m to 25 m (docs/RIG.md): on a wall at
        // distance D' beyond S the tensor basis blurs by about h_S·|1 − D'/Δ| + h_M·D'/Δ
        // (Δ = screen − filter distance), so far walls want the screen far away and both
        // spacings small, near walls a small filter spacing. Filter 15 cm from the lamp
        // (just clear of a 6 cm deep reflector), screen at 3 m (2.8 × 1.6 m: ±25° × ±15°),
        // h_S 15 mm, h_M 10 mm, three camera pixels per M function.
        s.filter_z_m = 0.15;
        s.screen_z_m = 3.0;
        s.screen_size_m = {2.8, 1.6};
        s.filter_spacing_m = 0.015;
        s.screen_spacing_m = 0.010;
        s.pixels = {840, 480};
        s.rays = 40'000'000;
    } else {
        throw InvalidArgument("preset", "'small', 'paper' or 'headlight'", "'" + name + "'");
    }
    if (s.grid[0] == 0) s.grid = planar_grid(s, lum);
    return s;
}

namespace {

// The camera of the rig (PlanarRigSettings::camera_noise): the longest exposure saturates
// at 4x the brightest pixel of all images, the others are bracketed below it; each
// exposure gets shot and read noise and clips at the full well; the merge averages the
// unsaturated exposures with weights t²/variance and returns irradiance again.
void take_hdr(std::vector<float>& img, double peak, const PlanarRigSettings& s,
              std::uint64_t stream) {
    if (!(peak > 0)) return;
    const double tmax = *std::max_element(s.exposures_s.begin(), s.exposures_s.end());
    const double gain = 4.0 * s.full_well_e / (peak * tmax);  // electrons per (W/m²·s)
    Rng rng(s.seed ^ 0x5EED, stream);
    auto gauss = [&] {
        const double u1 = std::max(rng.uniform(), 1e-300), u2 = rng.uniform();
        return std::sqrt(-2 * std::log(u1)) * std::cos(2 * M_PI * u2);
    };
    for (float& px : img) {
        const double e = std::max(0.0, double(px));
        double num = 0, den = 0;
        for (double t : s.exposures_s) {
            const double mean = e * gain * t;
            double sig = mean + std::sqrt(mean) * gauss() + s.read_noise_e * gauss();
            if (sig >= s.full_well_e) continue;  // saturated: not used
            const double var = std::max(mean, 1.0) + s.read_noise_e * s.read_noise_e;
            const double w = t * t / var;
            num += w * sig / (gain * t);
            den += w;
        }
        // All saturated cannot happen (the shortest exposure is 4 stops below the longest,
        // which saturates at 4x the peak): keep the estimate finite anyway.
        px = float(den > 0 ? num / den
                           : s.full_well_e / (gain * *std::min_element(s.exposures_s.begin(),
                                                                       s.exposures_s.end())));
    }
}

}  // namespace

SimulationReport simulate_planar(const Luminaire& lum, const PlanarRigSettings& s,
                                 const std::string& dir) {
    const int gu = s.grid[0], gv = s.grid[1], W = s.pixels[0], H = s.pixels[1];
    if (gu < 1 || gv < 1 || W < 1 || H < 1)
        throw InvalidArgument("rig", "a grid and pixels > 0", "empty");
    // Made after the settings are checked; removed again if the run fails before it writes.
    const OutputFolder folder(dir);
    const double h = s.filter_spacing_m;
    const UniformBSpline fu(s.filter_degree, h, -0.5 * (gu - 1) * h, std::size_t(gu));
    const UniformBSpline fv(s.filter_degree, h, -0.5 * (gv - 1) * h, std::size_t(gv));
    const int p = s.filter_degree;
    const double s0 = -0.5 * s.screen_size_m[0], t1 = 0.5 * s.screen_size_m[1];
    const double dx = s.screen_size_m[0] / W, dy = s.screen_size_m[1] / H;
    const std::size_t image_px = std::size_t(W) * std::size_t(H);
    const std::uint64_t rays = s.rays ? s.rays : 10'000'000;
    const double weight = lum.flux() / double(rays) / (dx * dy);  // W per ray → W/m² per pixel
    const float floor_t = s.slide_range > 0 ? float(1.0 / s.slide_range) : 0.0f;
    const int threads = thread_count(s.threads);

    // Per-thread accumulators (summed at the end), so the result does not depend on timing.
    std::vector<std::vector<float>> acc(static_cast<std::size_t>(threads));
    // Quasi-random emission: for the same ray count the images carry several times less
    // noise than with independent samples (measured in the disk end-to-end test).
    for (auto& img : acc) img.assign(std::size_t(gu) * std::size_t(gv) * image_px, 0.0f);
    const auto t_start = std::chrono::steady_clock::now();
    detail::for_each_emitted_ray(
        lum, rays, s.seed, threads, "simulate", [&](int t, const Ray& ray) {
            std::vector<float>& img = acc[std::size_t(t)];
            double wu[kMaxDegree + 1], wv[kMaxDegree + 1];
            const double ax = ray.direction.x / ray.direction.z,
                         ay = ray.direction.y / ray.direction.z;
            const double sx = ray.origin.x + ax * (s.screen_z_m - ray.origin.z);
            const double sy = ray.origin.y + ay * (s.screen_z_m - ray.origin.z);
            const int ix = int(std::floor((sx - s0) / dx)), iy = int(std::floor((t1 - sy) / dy));
            if (ix < 0 || ix >= W || iy < 0 || iy >= H) return;
            const double u = ray.origin.x + ax * (s.filter_z_m - ray.origin.z);
            const double v = ray.origin.y + ay * (s.filter_z_m - ray.origin.z);
            const std::ptrdiff_t m0 = fu.nonzero(u, wu), n0 = fv.nonzero(v, wv);
            const std::size_t pix = std::size_t(iy) * std::size_t(W) + std::size_t(ix);
            for (int i = 0; i <= p; ++i) {
                const std::ptrdiff_t m = m0 + i;
                if (m < 0 || m >= gu) continue;
                for (int j = 0; j <= p; ++j) {
                    const std::ptrdiff_t nn = n0 + j;
                    if (nn < 0 || nn >= gv) continue;
                    const float tr = std::max(float(wu[i] * wv[j]), floor_t);
                    img[(std::size_t(m) * std::size_t(gv) + std::size_t(nn)) * image_px + pix] +=
                        float(weight) * tr;
                }
            }
        });
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    for (int t = 1; t < threads; ++t)
        for (std::size_t i = 0; i < acc[0].size(); ++i) acc[0][i] += acc[std::size_t(t)][i];

    Manifest man;
    man.filter_z_m = s.filter_z_m;
    man.screen_z_m = s.screen_z_m;
    man.filter_degree = s.filter_degree;
    man.filter_spacing_m = {h, h};
    man.filter_origin_m = {fu.origin(), fv.origin()};
    man.filter_grid = {gu, gv};
    man.screen_size_m = s.screen_size_m;
    man.screen_center_m = {0, 0};
    man.screen_pixels = {W, H};
    man.screen_degree = s.screen_degree;
    man.screen_spacing_m = {s.screen_spacing_m, s.screen_spacing_m};
    man.units = lum.photometric() ? "photometric" : "radiometric";
    man.calibration = 1.0;
    if (s.camera_noise) {
        if (s.exposures_s.empty())
            throw InvalidArgument("exposures", "at least one exposure", "none");
        double peak = 0;
        for (float v : acc[0]) peak = std::max(peak, double(v));
        for (std::size_t i = 0; i < std::size_t(gu) * std::size_t(gv); ++i) {
            std::vector<float> one(acc[0].begin() + std::ptrdiff_t(i * image_px),
                                   acc[0].begin() + std::ptrdiff_t((i + 1) * image_px));
            take_hdr(one, peak, s, i);
            std::copy(one.begin(), one.end(), acc[0].begin() + std::ptrdiff_t(i * image_px));
        }
    }
    for (int m = 0; m < gu; ++m)
        for (int n = 0; n < gv; ++n) {
            const std::string file = "img_" + std::to_string(m) + "_" + std::to_string(n) + ".exr";
            detail::write_rig_image(
                dir + "/" + file,
                acc[0].data() + (std::size_t(m) * std::size_t(gv) + std::size_t(n)) * image_px, W,
                H);
            man.images.push_back({{m, n}, file, 1.0});
        }
    man.luminaire_json = "{\"model\":" + lum.describe_json() + ",\"rays\":" + std::to_string(rays) +
                         ",\"seed\":" + std::to_string(s.seed) +
                         ",\"slide_range\":" + std::to_string(s.slide_range) + ",\"preset\":\"" +
                         s.preset + "\",\"camera_noise\":" + (s.camera_noise ? "true" : "false") +
                         "}";
    write_manifest(dir + "/manifest.json", man);
    SimulationReport rep;
    rep.rays = rays;
    rep.seconds = seconds;
    rep.images = gu * gv;
    rep.grid = {gu, gv};
    rep.flux_emitted_w = lum.flux();
    rep.cost = acquisition_cost(rep.images, s.pixels, s.exposures_s);
    return rep;
}

}  // namespace nearfield
