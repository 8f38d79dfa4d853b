#include "nearfield/ray_projection.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "nearfield/bspline.h"
#include "nearfield/dual.h"
#include "nearfield/error.h"
#include "nearfield/format/mosaic.h"
#include "nearfield/format/nfl_io.h"
#include "nearfield/output_file.h"
#include "nearfield/parallel.h"

namespace nearfield {

namespace {

// A centred-free basis complete on [lo − margin·h, hi + margin·h]: a degree-p basis of N
// functions from c_0 is complete on [c_0 + (p−1)h/2, c_(N−1) − (p−1)h/2].
UniformBSpline covering(int p, double h, double lo, double hi, int margin) {
    const double c0 = lo - (0.5 * (p - 1) + margin) * h;
    const std::size_t n = std::size_t(std::ceil((hi - lo) / h + (p - 1) + 2 * margin)) + 1;
    return UniformBSpline(p, h, c0, n);
}

}  // namespace

AutoSPlane auto_s_plane(double extent, double z_max) {
    if (!std::isfinite(extent) || !(extent >= 0) || !std::isfinite(z_max))
        throw InvalidArgument("ray origins", "a finite extent and depth",
                              message_number(extent) + ", " + message_number(z_max));
    return {z_max + std::max(0.25 * extent, 1e-3), std::max(extent / 6.0, 1e-4)};
}

RayProjectionReport project_rays(const std::vector<FluxRay>& rays, const std::string& out_nfl,
                                 const RayProjectionSettings& s, const std::string& source) {
    return project_rays(
        rays.size(),
        [&](std::uint64_t i, FluxRay& r) {
            r = rays[std::size_t(i)];
            return true;
        },
        out_nfl, s, source);
}

RayProjectionReport project_rays(std::uint64_t n_rays,
                                 const std::function<bool(std::uint64_t, FluxRay&)>& ray_at,
                                 const std::string& out_nfl, const RayProjectionSettings& asked,
                                 const std::string& source) {
    OutputPlan().output(out_nfl, "the light field").check();  // before any work
    check_nonnegative_settings(asked.nonnegative_settings);   // given, used or not
    const auto t0 = std::chrono::steady_clock::now();
    RayProjectionSettings s = asked;
    RayProjectionReport rep;
    if (!(s.half_angle_deg > 0 && s.half_angle_deg < 90))
        throw InvalidArgument("half_angle_deg", "0 < angle < 90", std::to_string(s.half_angle_deg));
    const double cos_max = std::cos(s.half_angle_deg * M_PI / 180);
    auto usable = [&](const FluxRay& r) {
        const double len = length(r.direction);
        return len > 0 && std::isfinite(len) && std::isfinite(r.flux) &&
               r.direction.z > cos_max * len && std::isfinite(r.origin.x + r.origin.y + r.origin.z);
    };
    if (s.s_z_m == 0 || s.s_spacing_m == 0) {
        // S from the rays' own origins (auto_s_plane): one more pass over the set.
        double x0 = HUGE_VAL, x1 = -HUGE_VAL, y0 = HUGE_VAL, y1 = -HUGE_VAL, zmax = -HUGE_VAL;
        for (std::uint64_t i = 0; i < n_rays; ++i) {
            FluxRay r;
            if (!ray_at(i, r) || !usable(r)) continue;
            x0 = std::min(x0, r.origin.x), x1 = std::max(x1, r.origin.x);
            y0 = std::min(y0, r.origin.y), y1 = std::max(y1, r.origin.y);
            zmax = std::max(zmax, r.origin.z);
        }
        if (!(zmax > -HUGE_VAL))
            throw Error("no ray travels towards +z within " + std::to_string(s.half_angle_deg) +
                            " degrees of it",
                        source, "rays");
        rep.origin_extent_m = std::max(x1 - x0, y1 - y0);
        const AutoSPlane a = auto_s_plane(rep.origin_extent_m, zmax);
        if (s.s_z_m == 0) s.s_z_m = a.s_z_m;
        if (s.s_spacing_m == 0) s.s_spacing_m = a.s_spacing_m;
    }
    rep.s_z_m = s.s_z_m, rep.s_spacing_m = s.s_spacing_m;
    if (!(s.s_z_m > 0) || !(s.m_z_m > s.s_z_m) || !std::isfinite(s.m_z_m))
        throw InvalidArgument("s_z_m, m_z_m", "0 < S < M (m)",
                              std::to_string(s.s_z_m) + ", " + std::to_string(s.m_z_m));
    if (s.degree < 1 || s.degree > kMaxDegree)
        throw InvalidArgument("degree", "1…" + std::to_string(kMaxDegree),
                              std::to_string(s.degree));
    if (!(s.s_spacing_m > 0) || !(s.m_spacing_m > 0) || !std::isfinite(s.s_spacing_m) ||
        !std::isfinite(s.m_spacing_m))
        throw InvalidArgument("spacing", "finite spacings > 0 (m)",
                              std::to_string(s.s_spacing_m) + ", " + std::to_string(s.m_spacing_m));
    if (s.margin < 0)
        throw InvalidArgument("margin", "a number of functions >= 0", std::to_string(s.margin));
    rep.rays = n_rays;
    // The crossings of the rays kept (travelling towards +z within the half-angle, finite),
    // computed on the fly in both passes: bounds first, then the sums; no copy of the set.
    auto crossing = [&](const FluxRay& r, double* c) {
        if (!usable(r)) return false;
        const double ax = r.direction.x / r.direction.z, ay = r.direction.y / r.direction.z;
        c[0] = r.origin.x + ax * (s.s_z_m - r.origin.z),
        c[1] = r.origin.y + ay * (s.s_z_m - r.origin.z);
        c[2] = r.origin.x + ax * (s.m_z_m - r.origin.z),
        c[3] = r.origin.y + ay * (s.m_z_m - r.origin.z);
        return std::isfinite(c[0] + c[1] + c[2] + c[3]);
    };
    double lo[4] = {HUGE_VAL, HUGE_VAL, HUGE_VAL, HUGE_VAL},
           hi[4] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    for (std::uint64_t i = 0; i < n_rays; ++i) {
        FluxRay r;
        if (!ray_at(i, r)) continue;
        rep.flux_in += r.flux;
        double c[4];
        if (!crossing(r, c)) continue;
        for (int a = 0; a < 4; ++a) lo[a] = std::min(lo[a], c[a]), hi[a] = std::max(hi[a], c[a]);
        ++rep.used;
        rep.flux_used += r.flux;
    }
    if (rep.used == 0)
        throw Error("no ray travels towards +z within " + std::to_string(s.half_angle_deg) +
                        " degrees of it",
                    source, "rays");
    const UniformBSpline b[4] = {covering(s.degree, s.s_spacing_m, lo[0], hi[0], s.margin),
                                 covering(s.degree, s.s_spacing_m, lo[1], hi[1], s.margin),
                                 covering(s.degree, s.m_spacing_m, lo[2], hi[2], s.margin),
                                 covering(s.degree, s.m_spacing_m, lo[3], hi[3], s.margin)};
    const std::size_t n[4] = {b[0].count(), b[1].count(), b[2].count(), b[3].count()};
    const std::size_t total = n[0] * n[1] * n[2] * n[3];
    if (total > (std::size_t(1) << 31))
        throw InvalidArgument("spacing",
                              "a basis of at most 2^31 functions for these rays' footprint",
                              std::to_string(n[0]) + " x " + std::to_string(n[1]) + " x " +
                                  std::to_string(n[2]) + " x " + std::to_string(n[3]));
    // Inner products Σ flux·ΦΦΦΦ, per thread (chunks by a fixed stride: bitwise reproducible
    // for a thread count), then summed.
    const int threads = thread_count(s.threads);
    const std::uint64_t chunk = 1 << 15, chunks = (n_rays + chunk - 1) / chunk;
    std::vector<std::vector<double>> acc(static_cast<std::size_t>(threads));
    parallel_chunks_strided(chunks, threads, [&](int t, std::uint64_t c) {
        std::vector<double>& a = acc[std::size_t(t)];
        if (a.empty()) a.assign(total, 0.0);
        const int p = s.degree;
        double w[4][kMaxDegree + 1];
        std::ptrdiff_t first[4];
        const std::uint64_t end = std::min(n_rays, (c + 1) * chunk);
        for (std::uint64_t r = c * chunk; r < end; ++r) {
            FluxRay ray;
            double xr[4];
            if (!ray_at(r, ray) || !crossing(ray, xr)) continue;
            for (int q = 0; q < 4; ++q) first[q] = b[q].nonzero(xr[q], w[q]);
            const double f = ray.flux;
            for (int i = 0; i <= p; ++i) {
                if (w[0][i] == 0) continue;
                for (int j = 0; j <= p; ++j) {
                    const double wij = f * w[0][i] * w[1][j];
                    if (wij == 0) continue;
                    const std::size_t row =
                        (std::size_t(first[0] + i) * n[1] + std::size_t(first[1] + j)) * n[2];
                    for (int k = 0; k <= p; ++k) {
                        if (w[2][k] == 0) continue;
                        double* line = a.data() + (row + std::size_t(first[2] + k)) * n[3] +
                                       std::size_t(first[3]);
                        const double wijk = wij * w[2][k];
                        for (int l = 0; l <= p; ++l) line[l] += wijk * w[3][l];
                    }
                }
            }
        }
    });
    std::vector<double> L(total, 0.0);
    for (const auto& a : acc)
        if (!a.empty())
            for (std::size_t i = 0; i < total; ++i) L[i] += a[i];
    acc.clear();
    // The exact dual along each axis: the L² projection's coefficients.
    const std::vector<std::size_t> shape = {n[0], n[1], n[2], n[3]};
    const std::vector<double> inner = s.nonnegative ? L : std::vector<double>{};
    for (int a = 3; a >= 0; --a)
        apply_along_axis(*make_dual("exact", s.degree, b[a].spacing(), n[a]), L.data(), shape, a);
    std::vector<UniformBSpline> out_b(b, b + 4);
    std::size_t out_n[4] = {n[0], n[1], n[2], n[3]};
    if (s.nonnegative) {
        // The solver runs on the projection's thread count (the one rule, as convert's).
        NonnegativeSettings settings = s.nonnegative_settings;
        settings.threads = s.threads;
        NonnegativeField f =
            nonnegative_field({b[0], b[1], b[2], b[3]}, inner.data(), L.data(), settings);
        L = std::move(f.coefficients);
        out_b.assign(f.bases.begin(), f.bases.end());
        for (int a = 0; a < 4; ++a) out_n[a] = f.bases[std::size_t(a)].count();
        rep.solve = f.report;
        rep.nonnegative = true;
    }
    const double h4 =
        out_b[0].spacing() * out_b[1].spacing() * out_b[2].spacing() * out_b[3].spacing();
    for (double v : L) rep.flux += v * h4;

    NflHeader hd;
    hd.configuration = Configuration::Planar;
    hd.planar = {s.s_z_m, s.m_z_m};
    hd.basis_s = {s.degree,
                  {{out_b[0].spacing(), out_b[1].spacing()}},
                  {{out_b[0].origin(), out_b[1].origin()}},
                  {{std::int64_t(out_n[0]), std::int64_t(out_n[1])}}};
    hd.basis_m = {s.degree,
                  {{out_b[2].spacing(), out_b[3].spacing()}},
                  {{out_b[2].origin(), out_b[3].origin()}},
                  {{std::int64_t(out_n[2]), std::int64_t(out_n[3])}}};
    hd.provenance.nonnegative = s.nonnegative;
    if (s.nonnegative) record_solver(rep.solve, hd.provenance);  // the solver's report
    hd.channels = {"Y"};
    hd.units = s.photometric ? Units::Photometric : Units::Radiometric;
    hd.provenance.software = "nearfield " NEARFIELD_VERSION_STRING " (ray projection)";
    hd.provenance.dual_method = "exact";
    const NflCoefficients co = mosaic_from_blocks(hd, L.data(), 1);
    write_nfl(out_nfl, hd, co);
    rep.photometric = s.photometric;
    rep.counts = {std::int64_t(out_n[0]), std::int64_t(out_n[1]), std::int64_t(out_n[2]),
                  std::int64_t(out_n[3])};
    rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return rep;
}

}  // namespace nearfield
