// The cylindrical rig (report §4.2, §5): its images against the irradiance through the
// slide computed directly, the error studies' limiting cases, and the whole chain for the
// Lambertian disk (simulate → reproject and convert → wall quadrature → compare).
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "nearfield/bspline.h"
#include "nearfield/converter.h"
#include "nearfield/error.h"
#include "nearfield/light_field.h"
#include "nearfield/manifest.h"
#include "nearfield/simulator/cylindrical_rig.h"
#include "nearfield/simulator/ground_truth.h"
#include "nearfield/wall_map.h"
#include "support/converted.h"
#include "support/rig_image.h"

using namespace nearfield;

TEST_CASE(
    "cylindrical rig: a point source's images equal I * slide * cos / r^2 on the planar screen",
    "[simulator][cylinder]") {
    // The isotropic point at the axis: every ray is radial, so the radial slide passes
    // exactly the cylinder's filter; the irradiance on the screen plane tangent to M at φ_m
    // is E(P) = I·Φ(R_S·Δφ)·Φ_n(y_slide)·cos θ / |P|², θ to the screen's normal.
    const auto point = make_point(1.0);
    CylindricalRigSettings s = cylindrical_preset("small", *point);
    s.rays = 20'000'000;
    s.slide_range = 0;
    const std::string dir = std::string(NEARFIELD_BINARY_DIR) + "/cyl-rig-point";
    const auto rep = simulate_cylindrical(*point, s, dir);
    REQUIRE(rep.images == s.grid[0] * s.grid[1]);
    const Manifest man = read_manifest(dir + "/manifest.json");
    CHECK(man.configuration == "cylindrical");
    CHECK(man.radius_s_m == 0.30);
    CHECK(man.radius_m_m == 0.90);
    const int m = s.grid[0] / 2 + 1, n = s.grid[1] / 2;  // one position off the axis in angle
    const nearfield_test::RigImage ri = nearfield_test::read_rig_image(dir, m, n);
    const int W = ri.width, H = ri.height;
    const std::vector<float>& img = ri.pixels;
    const double h = s.filter_spacing_m, RS = s.radius_s_m, RM = s.radius_m_m;
    const UniformBSpline fv(2, h, man.filter_origin_m[1], std::size_t(s.grid[1]));
    const UniformBSpline slide(2, h, 0.0, 1);
    const double px = s.screen_size_m[0] / W, py = s.screen_size_m[1] / H;
    int checked = 0;
    for (auto [bx, by] :
         {std::pair{80, 80}, std::pair{70, 86}, std::pair{88, 74}, std::pair{76, 76}}) {
        // Mean over an 8x8 block against the formula at the block's 8x8 pixel centres.
        double meas = 0, want = 0;
        for (int y = by; y < by + 8; ++y)
            for (int x = bx; x < bx + 8; ++x) {
                meas += img[std::size_t(y) * std::size_t(W) + std::size_t(x)];
                const double xs = -0.5 * s.screen_size_m[0] + (x + 0.5) * px,
                             ys = 0.5 * s.screen_size_m[1] - (y + 0.5) * py;
                // P in the frame of position m: distance RM along the normal, xs along the tangent.
                const double r2 = RM * RM + xs * xs + ys * ys, cos_t = RM / std::sqrt(r2);
                const double dphi = std::atan2(xs, RM);  // the radial line's angle from φ_m
                const double y_slide = ys * RS / RM;     // its height where it crosses the slide
                want += 1.0 * slide.value(0, RS * dphi) * fv.value(n, y_slide) * cos_t / r2;
            }
        INFO("block at " << bx << ", " << by << ": simulated " << meas / 64 << ", formula "
                         << want / 64);
        if (want > 1e-3 * 64) {
            // 20 M quasi-random rays, ~2,000 per pixel through the slide: 1%; the formula at
            // pixel centres against pixel means: < 0.1%.
            CHECK(meas == Approx(want).epsilon(0.02));
            ++checked;
        }
    }
    CHECK(checked >= 3);
}

TEST_CASE("cylindrical error studies: limiting cases and the report's orderings",
          "[simulator][cylinder]") {
    // A point source on the axis sends radial rays only: the radial slide has no parallax.
    CHECK(max_parallax_error(0.7, 3 * M_PI / 20, 2, "radial", "tangent", 0.0) < 1e-12);
    // The flat (un-projected) slide does, even for that source.
    CHECK(max_parallax_error(0.7, 3 * M_PI / 20, 2, "unprojected", "tangent", 0.0) > 1e-3);
    // Table 2's orderings (source radius R_S/2): radial < un-projected < perpendicular, the
    // tangent position better than the inner one; the error falls with the aperture.
    const double a = 3 * M_PI / 20;
    const double rad = max_parallax_error(0.7, a, 2, "radial", "tangent", 0.35);
    const double unp = max_parallax_error(0.7, a, 2, "unprojected", "tangent", 0.35);
    const double per = max_parallax_error(0.7, a, 2, "perpendicular", "tangent", 0.35);
    const double inner = max_parallax_error(0.7, a, 2, "radial", "inner", 0.35);
    CHECK(rad < unp);
    CHECK(unp < per);
    CHECK(inner > 2 * rad);
    CHECK(max_parallax_error(0.7, a / 2, 2, "radial", "tangent", 0.35) < 0.6 * rad);
    // Measured values (bench_cylinder, docs/CYLINDRICAL.md), kept as regression: a
    // deterministic grid search, so 1e-6.
    CHECK(rad == Approx(0.0315328).epsilon(1e-6));
    // Reprojection: exact on the central ray, so it vanishes with the filter and the pixel;
    // larger with a wider filter and a shorter throw (Table 3's trends).
    CHECK(max_reprojection_error(0.7, 1.4, 1e-6, 0.0, 1e-7) < 1e-4);
    const double orig = max_reprojection_error(0.7, 1.4, M_PI / 20, 0.7 / 8, 0.00125);
    CHECK(max_reprojection_error(0.7, 0.7, M_PI / 20, 0.7 / 8, 0.00125) > orig);
    CHECK(max_reprojection_error(0.7, 2.8, M_PI / 20, 0.7 / 8, 0.00125) < orig);
    CHECK(max_reprojection_error(0.7, 1.4, 3 * M_PI / 20, 0.7 / 8, 0.00125) > 3 * orig);
    CHECK_THROWS_AS(slide_arc("conical", 0.3, 0.3, 0.0), InvalidArgument);
}

TEST_CASE(
    "chain, cylindrical rig: disk walls at 1.2 m and 3.0 m within 1% RMS of the peak inside 14 deg",
    "[e2e][cylinder]") {
    const auto disk = make_disk(0.05, 1.0);
    ConvertReport rep;
    const LightField lf = nearfield_test::converted_cylindrical(*disk, &rep);
    REQUIRE_FALSE(lf.planar());
    // The re-filtered reconstruction reproduces the (reprojected) measurements to round-off.
    CHECK(rep.roundtrip_residual < 1e-12);
    for (double D : {1.2, 3.0}) {
        WallMap w = make_wall(D, 30.0, 41);
        w.values = lf.wall_irradiance(D, w.xs(), w.ys());
        const WallError e = compare_walls(w, disk_closed_form_wall(w, 0.05, 1.0), 14.0);
        WARN("cylindrical disk chain, D = " << D << ": RMS " << 100 * e.rms_rel_peak << "%, max "
                                            << 100 * e.max_rel_peak << "% of the peak");
        // Measured 0.34% and 0.23% (small preset, 30 mm slide, margin 2; 0.39% and 0.24%
        // without the margin); the 1%.
        CHECK(e.rms_rel_peak < 0.01);
    }
}

TEST_CASE(
    "cylindrical wall: the node-outer sum equals the point-by-point quadrature, and a 241^2 wall "
    "takes seconds",
    "[cylinder][quadrature][slow]") {
    // wall_irradiance() of a cylindrical file contracts each S node's functions into an M
    // slice once (issue 13: a 241² headlight wall took over 20 minutes point by point).
    // It is the same sum in another order as irradiance() at each point: equal to 1e-9 of
    // the peak (rounding of ~10^4 terms per point). Timing is a benchmark's business; the
    // speed is in bench_cylinder.
    const auto disk = make_disk(0.05, 1.0);
    // The chain test's acquisition, shared (tests/support/converted.h: made once, under a lock).
    const LightField lf = nearfield_test::converted_cylindrical(*disk);
    // Each wall against its point-by-point reference: equal to 1e-9 of its peak.
    auto same = [](const std::vector<double>& fast, const std::vector<double>& xs,
                   const std::vector<double>& ys,
                   const std::function<double(double, double)>& slow) {
        double peak = 0;
        for (double v : fast) peak = std::max(peak, v);
        REQUIRE(peak > 0);
        for (std::size_t iy = 0; iy < ys.size(); ++iy)
            for (std::size_t ix = 0; ix < xs.size(); ++ix) {
                INFO("x " << xs[ix] << " y " << ys[iy]);
                CHECK(std::fabs(fast[iy * xs.size() + ix] - slow(xs[ix], ys[iy])) <= 1e-9 * peak);
            }
    };
    for (double D : {0.6, 1.2, 3.0}) {
        INFO("D " << D);
        const WallMap w = make_wall(D, 30.0, 13);
        const auto xs = w.xs(), ys = w.ys();
        same(lf.wall_irradiance(D, xs, ys), xs, ys, [&](double x, double y) {
            return lf.irradiance({x, y, D}, {0, 0, -1});
        });
        // The far-field wall the same way: intensity_quadrature() per direction, · cos θ / r².
        same(lf.far_field_wall(D, xs, ys), xs, ys, [&](double x, double y) {
            const double r2 = x * x + y * y + D * D;
            return lf.intensity({x, y, D}) * (D / std::sqrt(r2)) / r2;
        });
    }
    // Hostile calls: no points gives no values; a NaN point gives 0 there, never NaN.
    CHECK(lf.wall_irradiance(1.2, {}, {0.0}).empty());
    const auto nan_wall = lf.wall_irradiance(1.2, {NAN, 0.0}, {0.0});
    REQUIRE(nan_wall.size() == 2);
    CHECK(nan_wall[0] == 0.0);
    CHECK(nan_wall[1] > 0.0);
}

TEST_CASE(
    "chain, cylindrical rig: the headlight converts, its re-filtered reconstruction equals the "
    "measurements",
    "[converter][cylinder]") {
    // Noise-free round trip (the acceptance): whatever the data, G⁴·L = c to round-off.
    const auto hl = make_headlight(10.0);
    CylindricalRigSettings s = cylindrical_preset("small", *hl);
    s.rays = 4'000'000;
    const std::string dir = std::string(NEARFIELD_BINARY_DIR) + "/cyl-headlight";
    simulate_cylindrical(*hl, s, dir);
    const ConvertReport rep = convert_acquisition(dir + "/manifest.json", dir + "/lf.nfl");
    CHECK(rep.roundtrip_residual < 1e-12);
    CHECK(rep.images == s.grid[0] * s.grid[1]);
    // Flux accounted: the converted flux is the part of the 10 W that the screens catch;
    // the headlight's beam is mostly within ±30°, so most of it.
    CHECK(rep.flux > 0.3 * 10.0);
    CHECK(rep.flux < 10.0);
    const LightField lf = LightField::load(dir + "/lf.nfl");
    CHECK(lf.flux() == Approx(rep.flux).epsilon(1e-5));  // float32 storage
}
