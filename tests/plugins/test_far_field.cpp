// Far field of converted light fields (isotropic point, Lambertian disk), flux in a cone,
// the near/far discrepancy, and the source luminance image.
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "nearfield/bspline.h"
#include "nearfield/converter.h"
#include "nearfield/dual.h"
#include "nearfield/error.h"
#include "nearfield/far_field.h"
#include "nearfield/light_field.h"
#include "nearfield/luminance_image.h"
#include "nearfield/quadrature.h"
#include "nearfield/simulator/luminaire.h"
#include "nearfield/simulator/planar_rig.h"
#include "support/converted.h"
#include "support/synthetic_field.h"

using namespace nearfield;

using nearfield_test::converted;

namespace {

// Worst |I/I_expected − 1| over θ ≤ 15° in 0.5° steps and every 15° of azimuth (744
// directions): "inside the covered cone" — the small preset's screen spans ±29.7° x ±25.5°.
double worst_intensity_error(const LightField& lf, double i0, bool lambertian) {
    double worst = 0;
    for (double th = 0; th <= 15.0; th += 0.5)
        for (double ph = 0; ph < 360; ph += 15) {
            const double t = th * M_PI / 180, p = ph * M_PI / 180;
            const double I =
                lf.intensity({std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)});
            worst = std::max(worst, std::fabs(I / (i0 * (lambertian ? std::cos(t) : 1.0)) - 1));
        }
    return worst;
}

}  // namespace

TEST_CASE("far field: isotropic point and Lambertian disk give I0 and I0 cos(theta)",
          "[far_field][e2e]") {
    // The disk through the default small preset (filter 30 cm from the source, two filter
    // positions of margin beyond the footprint): measured worst 0.41% (1.38% without the
    // margin, where the finite dual's edge distortion reaches the footprint).
    const auto disk = make_disk(0.05, 1.0);
    const LightField ld = converted(*disk);
    const double i0_disk = 1.0 * M_PI * 0.05 * 0.05;  // L · π r²
    const double disk_worst = worst_intensity_error(ld, i0_disk, true);
    WARN("disk, small preset: worst far-field error inside 15 deg " << 100 * disk_worst << "%");
    CHECK(disk_worst < 0.01);
    // A point source is smaller than any filter cell: behind S its light field is a line
    // delta whose S projection aliases scale-free (4.4% per axis for p = 2 at the small
    // preset's z_M/z_S = 3.5, the next test). The rig that resolves it puts the filter
    // close to the source (z_M/z_S = 21, aliasing < 0.3%), with six positions of margin
    // (the footprint is only six positions wide) and a 33 mm M basis; 8e7 rays. Measured
    // worst 0.66% (0.54% with 1.6e8 rays, 0.80% with 4e7). With the 16 mm M basis it is 1.9%,
    // and 2.1% with 4x the rays: not noise, not explained (bench_far_field has the table).
    const auto point = make_point(1.0);
    PlanarRigSettings rig = planar_preset("small", *point);
    rig.filter_z_m = 0.05;
    rig.filter_spacing_m = 0.015;
    rig.filter_margin = 6;
    rig.screen_spacing_m = 2 * 0.01638;
    rig.rays = 80'000'000;
    rig.grid = planar_grid(rig, *point);
    const LightField lp = converted(*point, "point-far", rig);
    const double point_worst = worst_intensity_error(lp, 1.0, false);
    WARN("point, filter 5 cm from the source: worst far-field error inside 15 deg "
         << 100 * point_worst << "%");
    CHECK(point_worst < 0.01);
    // Flux in a 15° cone: 2π I0 (1 − cos 15°) for the point, π I0 sin² 15° for the disk:
    // within 1%, as each direction is.
    CHECK(flux_in_cone(lp, {0, 0, 1}, 15.0) ==
          Approx(2 * M_PI * (1 - std::cos(15 * M_PI / 180))).epsilon(0.01));
    CHECK(flux_in_cone(ld, {0, 0, 1}, 15.0) ==
          Approx(M_PI * i0_disk * std::pow(std::sin(15 * M_PI / 180), 2)).epsilon(0.01));
    // A 10 cm disk: the far field is faithful at 1.2 m (12 sizes away, docs/DESIGN.md §2: beyond
    // ~5).
    const NearFarDiscrepancy nf = near_far_discrepancy(ld, 1.2);
    CHECK(nf.rms_rel_peak < 0.01);
    // The source luminance: a camera at 3 m on the axis sees the disk's radiance L = 1
    // inside its image and nothing outside. The disk's sharp edge makes the reconstruction
    // overshoot (Gibbs, measured +11% at the centre): 15%.
    PinholeCamera cam;
    cam.position = {0, 0, 3};
    cam.fov_deg = 4;
    cam.width = cam.height = 41;
    const LuminanceImage img = luminance_image(ld, cam);
    CHECK(img.values[20 * 41 + 20] == Approx(1.0).epsilon(0.15));  // centre of the disk
    CHECK(std::fabs(img.values[0]) <
          0.05);  // corner: the line meets z = 0 at 15 cm, outside the disk
}

TEST_CASE(
    "far field: the (C, gamma) table holds intensity() on its grid and the disk's I0 cos(gamma)",
    "[far_field][threads]") {
    const LightField ld = converted(*make_disk(0.05, 1.0));
    const std::vector<double> c = {0, 45, 90, 180, 270}, g = {0, 5, 10, 15};
    const IntensityTable t = intensity_table(ld, c, g);
    REQUIRE(t.values.size() == c.size() * g.size());
    const double i0 = M_PI * 0.05 * 0.05;
    for (std::size_t ic = 0; ic < c.size(); ++ic)
        for (std::size_t ig = 0; ig < g.size(); ++ig) {
            const double cr = c[ic] * M_PI / 180, gr = g[ig] * M_PI / 180;
            // The same number as intensity() in that direction (the table is that loop).
            CHECK(t.at(ic, ig) == ld.intensity({std::sin(gr) * std::cos(cr),
                                                std::sin(gr) * std::sin(cr), std::cos(gr)}));
            // The disk: I0 cos γ within 2% (the worst measured above: 0.41%).
            CHECK(t.at(ic, ig) == Approx(i0 * std::cos(gr)).epsilon(0.02));
        }
    // γ beyond 90° looks backwards: no light (planar files), and not measured either: the
    // table says so, and its CSV writes nan there (issue 13: coverage is not zero light).
    const IntensityTable back = intensity_table(ld, {0}, {0, 120});
    CHECK(back.values[1] == 0.0);
    REQUIRE(back.covered.size() == 2);
    CHECK(back.covered[0] == 1);
    CHECK(back.covered[1] == 0);
    const std::string csv = std::string(NEARFIELD_BINARY_DIR) + "/table-coverage.csv";
    write_intensity_csv(csv, back, "W/sr");
    std::ifstream in(csv);
    std::string line, last;
    while (std::getline(in, line)) last = line;
    CHECK(last == "120,nan");
    for (std::size_t i = 0; i < t.covered.size(); ++i)
        CHECK(t.covered[i] == 1);  // the disk's cone within 15°
    CHECK_THROWS_AS(intensity_table(ld, {}, {0}), InvalidArgument);
    CHECK_THROWS_AS(intensity_table(ld, {0}, {NAN}), InvalidArgument);
}

TEST_CASE("far field: the headlight's far field is wrong at 1.2 and 3 m and converges by 20 m",
          "[far_field][headlight][slow]") {
    const auto hl = make_headlight(10.0);
    const LightField lf = converted(*hl);
    const NearFarDiscrepancy at120 = near_far_discrepancy(lf, 1.2),
                             at300 = near_far_discrepancy(lf, 3.0);
    const NearFarDiscrepancy at20 = near_far_discrepancy(lf, 20.0);
    WARN("headlight near/far discrepancy (RMS of peak within 14 deg): "
         << 100 * at120.rms_rel_peak << "% at 1.2 m, " << 100 * at300.rms_rel_peak << "% at 3.0 m, "
         << 100 * at20.rms_rel_peak << "% at 20 m");
    // The far field is wrong at lamp-test distances and converges far away.
    CHECK(at120.max_rel_peak > 0.2);
    CHECK(at300.max_rel_peak > 0.2);
    CHECK(at20.rms_rel_peak < 0.5 * at120.rms_rel_peak);
    const double d = far_field_distance(lf, 0.02, 0.5, 20.0);
    WARN("far field within 2% RMS of peak beyond " << d << " m");
    CHECK(d > 1.2);
}

namespace {

// The S projection of a point source behind S, in one dimension: the source's rays cross
// S at u and M at s = a·u (a = z_M/z_S); with the M axis kept exact, the far-field line
// integral in the direction of slope c is (1/a)∫ Φ(u)ᵀ G⁻¹ Φ((u + c)/a) du, exactly
// 1/(a − 1) without the projection. Returns the worst relative deviation over c ∈ [0, 3h]
// (a full period of the grid's phase), unit spacing.
double s_projection_aliasing(int p, double a) {
    const std::size_t N = 60;
    const UniformBSpline b(p, 1.0, -0.5 * double(N - 1), N);
    const ExactDual dual(p, 1.0, N);
    const GaussRule& g = gauss_legendre(p + 3);
    double worst = 0;
    for (int ic = 0; ic <= 30; ++ic) {
        const double c = 0.1 * ic;
        double I = 0;
        std::vector<double> phi_y(N);
        for (int cell = -12; cell < 12; ++cell)
            for (std::size_t q = 0; q < g.x.size(); ++q) {
                // Nodes per unit cell of u (the Φ(u) pieces); Φ((u+c)/a) is smooth on them.
                const double u = cell + 0.5 * (1 + g.x[q]), w = 0.5 * g.w[q];
                for (std::size_t n = 0; n < N; ++n)
                    phi_y[n] = b.value(std::ptrdiff_t(n), (u + c) / a);
                dual.apply_blocked(phi_y.data(), 1, 1);  // G⁻¹ Φ(y)
                double s = 0;
                for (std::size_t m = 0; m < N; ++m) s += b.value(std::ptrdiff_t(m), u) * phi_y[m];
                I += w * s / a;
            }
        worst = std::max(worst, std::fabs(I * (a - 1) - 1));
    }
    return worst;
}

}  // namespace

TEST_CASE("far field: a point source behind S, its error explained by the S projection",
          "[far_field][hard]") {
    // The rig's point source sits 0.30 m behind S, M at 1.05 m: a = 3.5. The projection of its
    // delta-like light field onto the S basis aliases, scale-free (the same for any h):
    // modelled per axis 4.4% for p = 2, falling with the degree.
    const double p2 = s_projection_aliasing(2, 3.5), p3 = s_projection_aliasing(3, 3.5),
                 p5 = s_projection_aliasing(5, 3.5);
    WARN("S-projection aliasing of a point 0.30 m behind S, per axis: p=2 "
         << 100 * p2 << "%, p=3 " << 100 * p3 << "%, p=5 " << 100 * p5 << "%");
    CHECK(p2 == Approx(0.0439).margin(0.003));
    CHECK(p3 < 0.02);
    CHECK(p5 < p3);
    // The converted point source through the small preset (two axes): its worst intensity
    // error inside 15° lies between one and two axes' worth of that aliasing — the aliasing
    // accounts for it (measured 10.1% at 1° steps; 8.96% with a screen twice as large, so
    // the rest is the finite basis's edges).
    const LightField lp = converted(*make_point(1.0));
    double worst = 0;
    for (double th = 0; th <= 15.0; th += 1.0)
        for (double ph : {0.0, 30.0, 45.0, 90.0, 135.0, 200.0, 290.0}) {
            const double t = th * M_PI / 180, q = ph * M_PI / 180;
            worst =
                std::max(worst, std::fabs(lp.intensity({std::sin(t) * std::cos(q),
                                                        std::sin(t) * std::sin(q), std::cos(t)}) -
                                          1.0));
        }
    WARN("converted point source, small preset: worst intensity error inside 15 deg (1 deg steps) "
         << 100 * worst << "%");
    CHECK(worst > p2);
    CHECK(worst < 2 * p2 + 0.02);
    // With the filter close to the source the aliasing vanishes: a = 21 (S 5 cm from the
    // source, M at 1.05 m), the rig of the first test, whose point is within 1%.
    const double close = s_projection_aliasing(2, 21.0);
    WARN("S-projection aliasing of a point 5 cm behind S, per axis, p=2: " << 100 * close << "%");
    CHECK(close < 0.003);
}

TEST_CASE("far field: a table's flux is the exact integral of its interpolant, on any grid",
          "[far_field]") {
    // Closed forms the interpolant reproduces exactly: a constant over the sphere (4 pi), over
    // the lower hemisphere (2 pi), and I = gamma in radians (linear, so interpolated without
    // error): 2 pi * integral of gamma sin gamma over [0, pi] = 2 pi^2.
    for (const auto& [cs, gs] :
         std::vector<std::pair<double, double>>{{15, 5}, {7, 3}, {90, 45}, {2.5, 0.25}}) {
        std::vector<double> c, g, h;
        for (double a = 0; a < 360 - 1e-9; a += cs) c.push_back(a);
        for (double a = 0; a <= 180 + 1e-9; a += gs) g.push_back(std::min(a, 180.0));
        if (g.back() < 180) g.push_back(180);
        for (double a : g)
            if (a <= 90) h.push_back(a);
        INFO("steps " << cs << " x " << gs);
        CHECK(nearfield::table_flux(c, g, std::vector<double>(c.size() * g.size(), 1.0)) ==
              Approx(4 * M_PI).epsilon(1e-12));
        CHECK(nearfield::table_flux(c, h, std::vector<double>(c.size() * h.size(), 1.0)) ==
              Approx(2 * M_PI * (1 - std::cos(h.back() * M_PI / 180))).epsilon(1e-12));
        std::vector<double> lin;
        for (std::size_t i = 0; i < c.size(); ++i)
            for (double a : g) lin.push_back(a * M_PI / 180);
        CHECK(nearfield::table_flux(c, g, lin) == Approx(2 * M_PI * M_PI).epsilon(1e-12));
        // A table closing the circle at 360 (IES) weighs the same as one that wraps (EULUMDAT).
        std::vector<double> closed = c;
        closed.push_back(360);
        CHECK(
            nearfield::table_flux(closed, g, std::vector<double>(closed.size() * g.size(), 1.0)) ==
            Approx(4 * M_PI).epsilon(1e-12));
    }
}

TEST_CASE("far field: the readers' rules of a table against their closed forms", "[far_field]") {
    // I = 1 over the sphere: the exact and zonal rules give 4 pi to rounding; the trapezoid on
    // sin gamma with n intervals of h gives h cot(h/2) per radian of C (h sum sin(k h)), and
    // so does the planes' mean of a table that wraps (its planes weigh alike).
    for (double gs : {5.0, 2.5, 1.0}) {
        std::vector<double> c, g;
        for (double a = 0; a < 360 - 1e-9; a += 15) c.push_back(a);
        for (double a = 0; a <= 180 + 1e-9; a += gs) g.push_back(std::min(a, 180.0));
        const nearfield::TableFluxRules r =
            nearfield::table_flux_rules(c, g, std::vector<double>(c.size() * g.size(), 1.0));
        const double h = gs * M_PI / 180, trapezoid = 2 * M_PI * h / std::tan(h / 2);
        INFO("gamma step " << gs);
        CHECK(r.exact == Approx(4 * M_PI).epsilon(1e-12));
        CHECK(r.zonal == Approx(4 * M_PI).epsilon(1e-12));
        CHECK(r.trapezoid == Approx(trapezoid).epsilon(1e-12));
        CHECK(r.plane_mean == Approx(trapezoid).epsilon(1e-12));
        CHECK(r.trapezoid < 4 * M_PI);  // h cot(h/2) = 2 − h²/6 − …: the trapezoid undercounts
    }
    // A table listing 360° (IES) with the plane C = 0 (and 360) at 2, the others at 1: the
    // trapezoid in C weighs 0 and 360 half each, the planes' mean counts plane 0 twice, so
    // with N planes below 360 the mean over the trapezoid is N (N + 3) / (N + 1)².
    std::vector<double> c, g{0, 30, 60, 90}, v;
    for (double a = 0; a <= 360 + 1e-9; a += 30) c.push_back(a);
    for (double a : c)
        for (std::size_t j = 0; j < g.size(); ++j) v.push_back(a == 0 || a == 360 ? 2.0 : 1.0);
    const nearfield::TableFluxRules r = nearfield::table_flux_rules(c, g, v);
    const double n = double(c.size() - 1);
    CHECK(r.plane_mean / r.trapezoid == Approx(n * (n + 3) / ((n + 1) * (n + 1))).epsilon(1e-12));
    CHECK(r.exact == Approx(nearfield::table_flux(c, g, v)).epsilon(1e-15));
}

TEST_CASE(
    "far field: the export grid is chosen for the beam, a coarse one refused by the flux it holds",
    "[far_field]") {
    // The disk's file covers a cone of directions with a sharp edge: coarse steps in gamma
    // interpolate the edge and miss flux. The chosen grid is the first rung of the ladder
    // within the tolerance, and every coarser rung is outside it.
    const LightField lf = nearfield_test::converted(*make_disk(0.05, 1.0));
    nearfield::FarFieldGridRequest q;
    q.format = "EULUMDAT";
    const nearfield::FarFieldGrid g = nearfield::far_field_grid(lf, q);
    CHECK(g.chosen);
    // Every reader's rule holds the flux, not only the exact integral.
    for (double r : {g.flux_ratios.exact, g.flux_ratios.trapezoid, g.flux_ratios.zonal,
                     g.flux_ratios.plane_mean})
        CHECK(std::fabs(r - 1) <= 0.005);
    CHECK(g.flux_ratio == g.flux_ratios.exact);
    // EULUMDAT's γ runs to 180°: the planar file covers a cone in front of it only, and the
    // table counts the directions it does not (their 0 is "not measured").
    CHECK(g.uncovered > 0);
    CHECK(g.uncovered < g.table.values.size());
    CHECK(g.covered_gamma_max_deg > 20);
    CHECK(g.covered_gamma_max_deg < 90);
    const auto& ladder = nearfield::far_field_step_ladder();
    bool before = true;
    for (const auto& [cs, gs] : ladder) {
        if (cs == g.c_step_deg && gs == g.gamma_step_deg) {
            before = false;
            continue;
        }
        if (!before) break;
        nearfield::FarFieldGridRequest r = q;
        r.c_step_deg = cs, r.gamma_step_deg = gs;
        INFO("coarser rung " << cs << " x " << gs);
        CHECK_THROWS_WITH(nearfield::far_field_grid(lf, r),
                          Catch::Contains("too coarse for this beam"));
    }
    CHECK_FALSE(before);  // the chosen steps are a rung of the ladder
    nearfield::FarFieldGridRequest bad = q;
    bad.c_step_deg = -1;
    CHECK_THROWS_AS(nearfield::far_field_grid(lf, bad), nearfield::InvalidArgument);
}

TEST_CASE("far field distance: a tolerance that is not a finite share > 0 is refused",
          "[far_field][hostile]") {
    // render --far-tolerance nan/inf ran and printed the NaN (tests/cli/sweep.py).
    const LightField lf = nearfield_test::synthetic_field(2, 1, 0.1, 1.0, 0.2, -0.7, -0.6);
    for (double tol : {double(NAN), double(INFINITY), -double(INFINITY), 0.0, -1.0})
        CHECK_THROWS_WITH(far_field_distance(lf, tol, 1.0, 20.0),
                          Catch::Contains("field 'tolerance'") &&
                              Catch::Contains("expected a finite RMS share > 0"));
}

TEST_CASE("far-field grid: a flux tolerance no table can meet is refused before any work",
          "[far_field][hostile]") {
    // 1e-300 ran every rung of the ladder (minutes at one thread) before refusing; inf
    // held on any grid (the Python sweep, issue 33).
    const LightField lf = nearfield_test::synthetic_field(2, 1, 0.1, 1.0, 0.2, -0.7, -0.6);
    FarFieldGridRequest q;
    for (double tol : {1e-300, 1e-7, 1.5, double(INFINITY), double(NAN), 0.0}) {
        q.flux_tolerance = tol;
        CHECK_THROWS_WITH(far_field_grid(lf, q),
                          Catch::Contains("field 'flux tolerance'") &&
                              Catch::Contains("expected a fraction in [1e-6, 1]"));
    }
}
