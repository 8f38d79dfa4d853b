// The non-negative projection through the chain and into every export (issue: light fields
// that every consumer can use). Small preset, measured against the closed form (disk) and
// the direct ground truth (headlight), and against the exact dual of the same acquisition.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <string>

#include "nearfield/converter.h"
#include "nearfield/far_field.h"
#include "nearfield/interchange/eulumdat.h"
#include "nearfield/interchange/ies.h"
#include "nearfield/interchange/tm25.h"
#include "nearfield/light_field.h"
#include "nearfield/simulator/ground_truth.h"
#include "nearfield/simulator/luminaire.h"
#include "nearfield/simulator/planar_rig.h"
#include "nearfield/wall_map.h"
#include "support/converted.h"

using namespace nearfield;

namespace {

std::string dir_of(const std::string& name) {
    return std::string(NEARFIELD_BINARY_DIR) + "/" + name;
}

// Simulate once, convert exactly and non-negatively (the defaults of --nonnegative).
struct Pair {
    ConvertReport nonneg_report;
    std::string exact, nonneg;
};

// The exact one is the shared small-preset conversion (tests/support/converted.h).
Pair convert_both(const Luminaire& lum, const std::string& name) {
    const std::string shared = nearfield_test::shared_acquisition(lum), dir = dir_of(name);
    std::filesystem::create_directories(dir);  // the outputs' folder (no simulation makes it)
    Pair p{{}, shared + "/lf.nfl", dir + "/nonneg.nfl"};
    ConvertOptions o;
    o.nonnegative = true;
    p.nonneg_report = convert_acquisition(shared + "/manifest.json", p.nonneg, o);
    return p;
}

// Σ flux of the rays inside a cone of half-angle deg around +z.
double ray_flux_in_cone(const Tm25RaySet& r, double deg) {
    const double c = std::cos(deg * M_PI / 180);
    double sum = 0;
    for (std::size_t i = 0; i < r.n_rays; ++i) {
        const float* v = r.ray(i);
        const double n = std::sqrt(double(v[3]) * v[3] + double(v[4]) * v[4] + double(v[5]) * v[5]);
        if (v[5] / n > c) sum += r.flux(i);
    }
    return sum;
}

// The far-field table's flux by trapezoids in γ and the C average (full circle, the last
// C plane repeating the first), in the table's units × sr.
double trapezoid_flux(const std::vector<double>& c_deg, const std::vector<double>& g_deg,
                      const std::function<double(std::size_t, std::size_t)>& at,
                      std::size_t planes) {
    double flux = 0;
    for (std::size_t v = 0; v + 1 < g_deg.size(); ++v) {
        double r0 = 0, r1 = 0;
        for (std::size_t h = 0; h < planes; ++h) r0 += at(h, v), r1 += at(h, v + 1);
        r0 /= double(planes), r1 /= double(planes);
        const double g0 = g_deg[v] * M_PI / 180, g1 = g_deg[v + 1] * M_PI / 180;
        flux += 0.5 * (r0 * std::sin(g0) + r1 * std::sin(g1)) * (g1 - g0) * 2 * M_PI;
    }
    (void)c_deg;
    return flux;
}

}  // namespace

TEST_CASE(
    "nonnegative: the disk converted with --nonnegative: c >= 0, its flux, walls within 0.5% of "
    "the closed form, TM-25 rays with its flux",
    "[interchange][nonnegative][e2e]") {
    const auto disk = make_disk(0.05, 1.0);
    const Pair p = convert_both(*disk, "nonneg-disk");
    const LightField exact = LightField::load(p.exact), lf = LightField::load(p.nonneg);
    CHECK(exact.min_coefficient() < 0);  // the exact dual is signed (50% negative)
    std::size_t n = 1;  // the exact dual's negative coefficients, as the solver counted them
    for (int a = 0; a < 4; ++a) n *= exact.basis(a).count();
    CHECK(double(p.nonneg_report.solve.negative_exact) / double(n) > 0.3);
    // Non-negative, declared so in the file, and the exact projection's flux: RL's final
    // scale (float32 storage: 1e-6).
    CHECK(lf.min_coefficient() >= 0.0);
    CHECK(lf.header().provenance.nonnegative);
    CHECK(lf.abs_flux_ratio() == Approx(1.0).epsilon(1e-12));
    CHECK(p.nonneg_report.negative_fraction == 0.0);
    CHECK(lf.flux() == Approx(exact.flux()).epsilon(1e-3));
    WARN("disk, non-negative: " << p.nonneg_report.solve.iterations << " RL iterations, "
                                << p.nonneg_report.solve.seconds << " s; flux " << lf.flux()
                                << " vs exact " << exact.flux());
    // Walls against the closed form inside ±14° (the disk's covered cone): 0.5% RMS of the
    // peak, the acceptance (measured 0.38% at 1.2 m, 0.20% at 3.0 m with 30
    // iterations; the exact dual gives 0.48% and 0.20%).
    for (const WallMap& gt : ground_truth_walls(*disk, {1.2, 3.0}, 121)) {
        WallMap w = gt, we = gt;
        w.values = lf.wall_irradiance(gt.distance_m, gt.xs(), gt.ys());
        we.values = exact.wall_irradiance(gt.distance_m, gt.xs(), gt.ys());
        const WallMap closed = disk_closed_form_wall(gt, 0.05, 1.0);
        const WallError e = compare_walls(w, closed, 14.0), ee = compare_walls(we, closed, 14.0);
        WARN("disk wall " << gt.distance_m << " m: non-negative RMS " << 100 * e.rms_rel_peak
                          << "% max " << 100 * e.max_rel_peak << "%; exact RMS "
                          << 100 * ee.rms_rel_peak << "% max " << 100 * ee.max_rel_peak << "%");
        CHECK(e.rms_rel_peak < 0.005);
    }
    // TM-25: a non-negative file's rays carry its flux (10^6 equal rays; the positive
    // sampler accepts every draw, so the total is exact up to float32: 0.5%).
    const Tm25RaySet rays = export_tm25(lf, dir_of("nonneg-disk") + "/disk.tm25ray", 1'000'000, 3);
    double sum = 0;
    for (std::size_t i = 0; i < rays.n_rays; ++i) sum += rays.flux(i);
    CHECK(sum == Approx(lf.flux()).epsilon(0.005));
    // Inside 10° and 15° the rays' flux against the closed form I₀·π·sin²θ, I₀ = L·πr²:
    // 1.5% (the issue's; ~7,600 and 17,000 rays per 10^6: Poisson 1.1% and 0.8%, 1σ).
    const double i0 = 1.0 * M_PI * 0.05 * 0.05;
    for (double deg : {10.0, 15.0}) {
        const double expected = i0 * M_PI * std::pow(std::sin(deg * M_PI / 180), 2);
        const double got = ray_flux_in_cone(rays, deg);
        WARN("disk rays inside " << deg << " deg: " << got << " W against " << expected << " W");
        CHECK(got == Approx(expected).epsilon(0.015));
    }
}

TEST_CASE(
    "nonnegative: the headlight with --nonnegative holds its 1.2 m wall as the exact dual does, "
    "IES and LDT without clamping",
    "[interchange][nonnegative][e2e][large]") {
    const auto lamp = make_headlight(10.0);
    const Pair p = convert_both(*lamp, "nonneg-headlight");
    const LightField exact = LightField::load(p.exact), lf = LightField::load(p.nonneg);
    REQUIRE(lf.min_coefficient() >= 0.0);
    CHECK(exact.abs_flux_ratio() > 5);  // measured 8.4: the exact dual is mostly ringing
    CHECK(lf.flux() == Approx(exact.flux()).epsilon(1e-3));
    const WallMap gt = ground_truth_walls(*lamp, {1.2})[0];
    WallMap w = gt, we = gt;
    w.values = lf.wall_irradiance(1.2, gt.xs(), gt.ys());
    we.values = exact.wall_irradiance(1.2, gt.xs(), gt.ys());
    const WallError e = compare_walls(w, gt, 30.0), ee = compare_walls(we, gt, 30.0);
    WARN("headlight 1.2 m, lit region: non-negative RMS "
         << 100 * e.rms_lit << "% max " << 100 * e.max_lit << "% peak ratio " << e.peak_ratio
         << "; exact RMS " << 100 * ee.rms_lit << "% max " << 100 * ee.max_lit << "% peak ratio "
         << ee.peak_ratio);
    // The issue asks 1.1× the exact dual's errors over the lit region, RMS and maximum.
    // Measured: RMS 1.23% against 1.24% (0.99×), maximum 9.17% against 8.94% (1.03×, at
    // the cut-off). From the b / G·1 start the maximum was 10.3% (1.16×).
    CHECK(e.rms_lit <= 1.1 * ee.rms_lit);
    CHECK(e.max_lit <= 1.1 * ee.max_lit);
    CHECK(e.peak_ratio == Approx(1.0).epsilon(0.05));
    // TM-25: 10^6 rays of the non-negative headlight carry its flux (0.5%; the exact dual's
    // positive part carried +62%).
    const Tm25RaySet rays =
        export_tm25(lf, dir_of("nonneg-headlight") + "/lamp.tm25ray", 1'000'000, 5);
    double ray_sum = 0;
    for (std::size_t i = 0; i < rays.n_rays; ++i) ray_sum += rays.flux(i);
    CHECK(ray_sum == Approx(lf.flux()).epsilon(0.005));
    // IES and EULUMDAT: nothing clamped, and the table's flux is the file's (0.5%; the
    // table covers γ ≤ 90°, the rig's screen ±30°: all of the file's directions).
    // The grids are chosen for the beam (far_field_grid); the old default EULUMDAT grid,
    // 15 x 5 deg, missed it (-8% to +37% of the flux by reader) and is refused.
    IesExportOptions io;
    io.efficacy_lm_per_w = 683;
    const IesFile ies = export_ies(lf, dir_of("nonneg-headlight") + "/lamp.ies", io);
    WARN("headlight IES grid chosen: " << ies.horizontal_deg.size() << " x "
                                       << ies.vertical_deg.size() << " angles, table flux ratio "
                                       << ies.flux_ratio);
    CHECK(ies.flux_ratio == Approx(1).epsilon(0.005));
    CHECK(ies.clamped_values == 0u);
    const double ies_flux = trapezoid_flux(
        ies.horizontal_deg, ies.vertical_deg,
        [&](std::size_t h, std::size_t v) { return ies.at(h, v); }, ies.horizontal_deg.size() - 1);
    WARN("headlight IES flux " << ies_flux / 683 << " W against the file's " << lf.flux() << " W");
    CHECK(ies_flux / 683 == Approx(lf.flux()).epsilon(0.005));
    const IesFile signed_ies = export_ies(exact, dir_of("nonneg-headlight") + "/exact.ies", io);
    CHECK(signed_ies.clamped_values > 0u);  // the signed file's lobes, counted and weighed
    CHECK(signed_ies.clamped_flux_fraction > 0.0);
    EulumdatExportOptions eo;
    eo.efficacy_lm_per_w = 683;
    eo.c_step_deg = 15;
    eo.gamma_step_deg = 5;
    CHECK_THROWS_WITH(export_eulumdat(lf, dir_of("nonneg-headlight") + "/coarse.ldt", eo),
                      Catch::Contains("too coarse for this beam"));
    eo.c_step_deg = eo.gamma_step_deg = 0;
    const EulumdatFile ldt = export_eulumdat(lf, dir_of("nonneg-headlight") + "/lamp.ldt", eo);
    CHECK(ldt.clamped_values == 0u);
    const std::size_t ng = ldt.gamma_deg.size();
    const double ldt_flux =
        trapezoid_flux(
            ldt.c_deg, ldt.gamma_deg,
            [&](std::size_t h, std::size_t v) { return ldt.cd_per_klm[h * ng + v]; },
            ldt.c_deg.size()) *
        ldt.lamp_flux_lm / 1000;
    WARN("headlight LDT flux " << ldt_flux << " lm against " << ldt.lamp_flux_lm << " lm");
    CHECK(ldt_flux == Approx(ldt.lamp_flux_lm).epsilon(0.005));
}
