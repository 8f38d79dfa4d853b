// The photon-mapped walls of the converted Lambertian disk against the closed form.
#include <catch2/catch.hpp>
#include <cmath>
#include <string>

#include "nearfield/converter.h"
#include "nearfield/light_field.h"
#include "nearfield/renderer/photon_map.h"
#include "nearfield/simulator/luminaire.h"
#include "nearfield/simulator/planar_rig.h"
#include "support/converted.h"

using namespace nearfield;

TEST_CASE("photons: disk walls at 1.2 m and 3.0 m within 1% RMS of the peak inside 14 deg",
          "[renderer][photons][e2e][large]") {
    const LightField lf = nearfield_test::converted(*make_disk(0.05, 1.0));
    for (double d : {1.2, 3.0}) {
        RenderPlan plan = analyse_scene(wall_scene(d), 100.0);
        PhotonStats st;
        // The renderer's defaults (nearfield render): 10^8 signed photons, k = 10^5.
        const auto rec = trace_photons(lf, wall_scene(d), plan, 100'000'000, 1, &st);
        WallMap w = make_wall(d);
        estimate_wall(rec, 0, 100000, w);
        const WallMap closed = disk_closed_form_wall(w, 0.05, 1.0);
        WallMap quad = w;
        quad.values = lf.wall_irradiance(d, w.xs(), w.ys());
        const WallError e = compare_walls(w, closed, 14.0), eq = compare_walls(w, quad, 14.0);
        WARN("D = " << d << " m: photon map vs closed form RMS " << 100 * e.rms_rel_peak
                    << "%, vs quadrature " << 100 * eq.rms_rel_peak << "%; sampling "
                    << st.seconds_sampling << " s, tracing " << st.seconds_tracing
                    << " s (thread time)");
        CHECK(e.rms_rel_peak < 0.01);
        CHECK(eq.rms_rel_peak < 0.01);   // the quadrature cross-check agrees
        CHECK(st.stored > 95'000'000u);  // a lone wall: every photon towards it lands
    }
}

TEST_CASE("photons: degrees 0..9 trace, the photons' power sums to the flux that reaches the wall",
          "[renderer][photons][hard]") {
    // Regression: the emission sampler draws 2 + 2(pS+1) + 2(pM+1) quasi-random numbers
    // (42 at p = 9); the sequence held 32, and degrees >= 7 wrote past its arrays. A
    // constant light field on a small planar basis; every degree traces, and the photons
    // landing on a wall at 1.2 m carry its quadrature's flux within 3% (10^5 photons of
    // equal power, the wall catching most of them: binomial noise ~0.3%, the wall's
    // pixel-sum quadrature ~1%).
    for (int p = 0; p <= 9; ++p) {
        NflFile file;
        NflHeader& h = file.header;
        h.planar = {0.3, 1.05};
        const int n[4] = {8, 8, 10, 10};
        h.basis_s = {p, {{0.02, 0.02}}, {{-0.07, -0.07}}, {{n[0], n[1]}}};
        h.basis_m = {p, {{0.03, 0.03}}, {{-0.135, -0.135}}, {{n[2], n[3]}}};
        NflCoefficients& c = file.coefficients;
        c.width = h.mosaic_width();
        c.height = h.mosaic_height();
        c.channels = 1;
        c.data.assign(std::size_t(c.width * c.height), 1.0f);
        const LightField lf(std::move(file));
        const RenderPlan plan = analyse_scene(wall_scene(1.2), 100.0);
        PhotonStats st;
        const auto rec = trace_photons(lf, wall_scene(1.2), plan, 100'000, 3, &st);
        double power = 0;
        for (const PhotonRecord& r : rec) power += r.power;
        WallMap w = make_wall(1.2, 30.0, 121);
        w.values = lf.wall_irradiance(1.2, w.xs(), w.ys());
        double quad = 0;
        for (double v : w.values) quad += v;
        const double px = (w.extent_m[2] - w.extent_m[0]) / w.nx;
        quad *= px * px;
        INFO("p = " << p << ": photons " << power << " W, quadrature " << quad << " W");
        CHECK(std::isfinite(power));
        CHECK(power == Approx(quad).epsilon(0.03));
    }
}

TEST_CASE(
    "photons: the automatic kernel follows k = 0.12 (rho n)^(2/3) and a constant field comes out "
    "flat",
    "[renderer][photons]") {
    // The formula at its calibration points (docs/PHOTONS.md): 2.5·10⁷ positive photons give
    // 10,260 — the measured optimum was 10⁴ — and ρ = 3.4 gives 2.26 times that.
    CHECK(auto_wall_k(25'000'000, 1.0) == 10260);
    CHECK(double(auto_wall_k(25'000'000, 3.4)) / auto_wall_k(25'000'000, 1.0) ==
          Approx(std::pow(3.4, 2.0 / 3.0)).epsilon(1e-3));
    // Clamped to [1, n], and a ρ below 1 (impossible) or not finite (0/0) read as 1.
    CHECK(auto_wall_k(0, 1.0) == 1);
    CHECK(auto_wall_k(1, 1.0) == 1);
    CHECK(auto_wall_k(1000, 1e12) == 1000);
    CHECK(auto_wall_k(1'000'000, 0.5) == auto_wall_k(1'000'000, 1.0));
    CHECK(auto_wall_k(1'000'000, std::nan("")) == auto_wall_k(1'000'000, 1.0));

    // A uniform field on the map: photons on a regular lattice, 4 per cell of the estimate's
    // 4x finer grid, each of 1/4 W: E = 1 W per cell area. k = 0 picks auto_wall_k of the
    // photons in the map, and every pixel reads the exact irradiance (a box of whole cells
    // over a uniform field has no bias, a lattice no noise), up to float rounding.
    WallMap w = make_wall(1.0, 10.0, 20);
    const int f = 4, gx = w.nx * f, gy = w.ny * f;
    const double cx = (w.extent_m[2] - w.extent_m[0]) / gx,
                 cy = (w.extent_m[3] - w.extent_m[1]) / gy;
    std::vector<PhotonRecord> ph;
    for (int y = 0; y < 2 * gy; ++y)
        for (int x = 0; x < 2 * gx; ++x)
            ph.push_back({float(w.extent_m[0] + (x + 0.5) * cx / 2),
                          float(w.extent_m[1] + (y + 0.5) * cy / 2), 1.0f, 0.25f, 0});
    ph.push_back({0.0f, 0.0f, 1.0f, 5.0f, 1});  // another surface: not counted
    const int k = estimate_wall(ph, 0, 0, w);
    CHECK(k == auto_wall_k(std::size_t(4) * gx * gy, 1.0));
    for (double v : w.values) REQUIRE(v * cx * cy == Approx(1.0).epsilon(1e-6));
    // A fixed k is used as given; a negative one is refused by name.
    CHECK(estimate_wall(ph, 0, 16, w) == 16);
    CHECK_THROWS_WITH(estimate_wall(ph, 0, -1, w), Catch::Contains("k"));
}
