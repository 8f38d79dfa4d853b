// The photon-mapped walls of the converted Lambertian disk against the closed form.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "nearfield/converter.h"
#include "nearfield/light_field.h"
#include "nearfield/renderer/photon_map.h"
#include "nearfield/simulator/ground_truth.h"
#include "nearfield/simulator/luminaire.h"
#include "nearfield/simulator/planar_rig.h"
#include "support/converted.h"

using namespace nearfield;

TEST_CASE(
    "photons: disk walls at 1.2 m and 3.0 m within 1% RMS of the peak inside 14 deg at k = 10^5 "
    "and 0.6% with k chosen per pixel",
    "[renderer][photons][e2e][large]") {
    const LightField lf = nearfield_test::converted(*make_disk(0.05, 1.0));
    for (double d : {1.2, 3.0}) {
        RenderPlan plan = analyse_scene(wall_scene(d), 100.0);
        PhotonStats st;
        // 4·10^7 signed photons, k = 10^5 (the best fixed k on this smooth wall,
        // docs/PHOTONS.md). Measured: 0.53% and 0.74% against the closed form, 0.70% and
        // 0.74% against the quadrature (deterministic photons: the same numbers each run).
        // 10^8 photons took 3.6 minutes of the suite's 14 for the same checks.
        const auto rec = trace_photons(lf, wall_scene(d), plan, 40'000'000, 1, &st);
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
        CHECK(st.stored > 38'000'000u);  // a lone wall: every photon towards it lands
        // The default, k = 0 (chosen per pixel), from the same photons. Measured 0.341% and
        // 0.405% (the single k for the whole map of the rule before: 1.08% and 1.51%);
        // 0.6% leaves 1.5x for another platform's photons and fails that rule. It must also
        // beat the fixed k above (0.53%, 0.74%).
        WallMap chosen = make_wall(d);
        estimate_wall(rec, 0, 0, chosen);
        const WallError ec = compare_walls(chosen, closed, 14.0);
        WARN("D = " << d << " m: k chosen per pixel, vs closed form RMS " << 100 * ec.rms_rel_peak
                    << "%");
        CHECK(ec.rms_rel_peak < 0.006);
        CHECK(ec.rms_rel_peak < e.rms_rel_peak);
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

// Photons on a regular lattice over the wall map w, 2 × 2 to a cell of the estimate's grid
// (f times finer than the pixels), reaching `beyond` pixels past each edge, each of
// power(x) W on surface 0.
template <class Power>
std::vector<PhotonRecord> photon_lattice(const WallMap& w, int f, int beyond, Power power) {
    const int gx = w.nx * f, gy = w.ny * f, b = 2 * f * beyond;
    const double cx = (w.extent_m[2] - w.extent_m[0]) / gx,
                 cy = (w.extent_m[3] - w.extent_m[1]) / gy;
    std::vector<PhotonRecord> ph;
    for (int y = -b; y < 2 * gy + b; ++y)
        for (int x = -b; x < 2 * gx + b; ++x) {
            const double px = w.extent_m[0] + (x + 0.5) * cx / 2;
            ph.push_back(
                {float(px), float(w.extent_m[1] + (y + 0.5) * cy / 2), 1.0f, float(power(px)), 0});
        }
    return ph;
}

TEST_CASE(
    "photons: k chosen from the photons per pixel: exact on a uniform field, small at an edge, "
    "large away from it, near the best fixed k",
    "[renderer][photons]") {
    // A uniform field on the map: photons on a regular lattice, 4 per cell of the estimate's
    // 4x finer grid, each of 1/4 W: E = 1 W per cell area. Whatever k it picks (one of
    // 16·2^j), every pixel reads the exact irradiance (a box of whole cells over a uniform
    // field has no bias, a lattice no noise), up to float rounding.
    WallMap w = make_wall(1.0, 10.0, 20);
    const int f = 4, gx = w.nx * f, gy = w.ny * f;
    const double cx = (w.extent_m[2] - w.extent_m[0]) / gx,
                 cy = (w.extent_m[3] - w.extent_m[1]) / gy;
    std::vector<PhotonRecord> ph = photon_lattice(w, f, 0, [](double) { return 0.25; });
    ph.push_back({0.0f, 0.0f, 1.0f, 5.0f, 1});  // another surface: not counted
    std::vector<int> k_of;
    const int k = estimate_wall(ph, 0, 0, w, &k_of);
    CHECK(k >= 16);
    CHECK(k % 16 == 0);
    for (double v : w.values) REQUIRE(v * cx * cy == Approx(1.0).epsilon(1e-6));
    REQUIRE(k_of.size() == w.values.size());
    for (int kp : k_of) REQUIRE((kp >= 16 && kp % 16 == 0));
    // A fixed k is used as given, at every pixel; a negative one is refused by name.
    CHECK(estimate_wall(ph, 0, 16, w, &k_of) == 16);
    CHECK(std::count(k_of.begin(), k_of.end(), 16) == long(k_of.size()));
    CHECK_THROWS_WITH(estimate_wall(ph, 0, -1, w), Catch::Contains("k"));

    // Random photons (Poisson noise): a smooth field, density ∝ 1 + x/2 over the map, and a
    // sharp one, the same but dark right of x = 0.3·xmax. On each the chosen k's RMS error
    // against the exact density must be within 1.5x of the best fixed k of 16·2^j (the
    // selection's bias estimate is itself noisy; measured 0.94x and 0.97x). On the sharp
    // one the pixels next to the edge must get a k at most 1/8 of that of the pixels a
    // third of the map away from it (measured 256–512 against 16384: the window of the
    // error estimate is local), and those in turn at least half the smooth field's there.
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(0, 1);
    const double xmin = w.extent_m[0], xmax = w.extent_m[2], ymin = w.extent_m[1],
                 ymax = w.extent_m[3];
    auto density = [&](double x, bool edge) {
        return edge && x > 0.3 * xmax ? 0.0 : 1 + 0.5 * (x - xmin) / (xmax - xmin);
    };
    int smooth_far_k = 0;
    for (bool edge : {false, true}) {
        std::vector<PhotonRecord> rp;
        const int n = 400'000;
        double mass = 0;  // ∫ density over the map, for the photons' power (1 W in all)
        for (int i = 0; i < 2000; ++i)
            mass += density(xmin + (i + 0.5) / 2000 * (xmax - xmin), edge);
        mass *= (xmax - xmin) / 2000 * (ymax - ymin);
        while (int(rp.size()) < n) {  // rejection sampling of the density (its max is 1.5)
            const double x = xmin + u(rng) * (xmax - xmin), y = ymin + u(rng) * (ymax - ymin);
            if (1.5 * u(rng) < density(x, edge))
                rp.push_back({float(x), float(y), 1.0f, float(1.0 / n), 0});
        }
        auto rms_error = [&](const WallMap& m) {
            const auto xs = m.xs();
            double e2 = 0;
            for (int py = 0; py < m.ny; ++py)
                for (int px = 0; px < m.nx; ++px) {
                    const double d = m.values[std::size_t(py * m.nx + px)] -
                                     density(xs[std::size_t(px)], edge) / mass;
                    e2 += d * d;
                }
            return std::sqrt(e2 / double(m.nx * m.ny));
        };
        WallMap a = make_wall(1.0, 10.0, 20);
        std::vector<int> k_map;
        const int chosen = estimate_wall(rp, 0, 0, a, &k_map);
        const double e_auto = rms_error(a);
        // The median k of the pixels whose centre lies in [x_lo, x_hi).
        auto median_k = [&](double x_lo, double x_hi) {
            const auto xs = a.xs();
            std::vector<int> sel;
            for (int py = 0; py < a.ny; ++py)
                for (int px = 0; px < a.nx; ++px)
                    if (xs[std::size_t(px)] >= x_lo && xs[std::size_t(px)] < x_hi)
                        sel.push_back(k_map[std::size_t(py * a.nx + px)]);
            std::sort(sel.begin(), sel.end());
            return sel.at(sel.size() / 2);
        };
        const double pixel = (xmax - xmin) / a.nx, edge_x = 0.3 * xmax;
        const int k_far = median_k(xmin, edge_x - (xmax - xmin) / 3);
        double best = 1e300;
        int best_k = 0;
        for (int kk = 16; kk <= n / 8; kk *= 2) {
            WallMap b = make_wall(1.0, 10.0, 20);
            estimate_wall(rp, 0, kk, b);
            if (rms_error(b) < best) best = rms_error(b), best_k = kk;
        }
        WARN((edge ? "edge" : "smooth")
             << ": chosen k " << chosen << " (median; " << k_far << " far from x = 0.3 xmax) RMS "
             << e_auto << ", best fixed k " << best_k << " RMS " << best);
        CHECK(e_auto <= 1.5 * best);
        if (edge) {
            const int k_edge = median_k(edge_x - 2 * pixel, edge_x);
            WARN("edge: median k of the two columns next to it " << k_edge);
            CHECK(8 * k_edge <= k_far);
            CHECK(2 * k_far >= smooth_far_k);
        } else {
            smooth_far_k = k_far;
        }
    }
}

TEST_CASE(
    "photons: a map that is a window of the lit wall reads its edge pixels from centred boxes",
    "[renderer][photons]") {
    // A field linear in x, photons on a regular lattice (4 per cell of the estimate's grid,
    // each of power p(x)): a box centred on a pixel reads p at its centre exactly, whatever
    // its size; one clipped at an edge reads the mean of one side. The photons cover the map
    // and 8 pixels beyond each edge; the grid reaches up to a quarter of the map (5 pixels)
    // beyond, so with k = 1600 (boxes of half-width 2.5 pixels) every pixel is exact to
    // float rounding. The same photons cut at the map's edges: there the boxes are clipped,
    // and the edge columns are off by the gradient (measured 4.9%: the test can fail).
    WallMap w = make_wall(1.0, 10.0, 20);
    const int f = 4, gx = w.nx * f, gy = w.ny * f;
    const double cx = (w.extent_m[2] - w.extent_m[0]) / gx,
                 cy = (w.extent_m[3] - w.extent_m[1]) / gy;
    auto p_of = [&](double x) {
        return 1.0 + 0.5 * (x - w.extent_m[0]) / (w.extent_m[2] - w.extent_m[0]);
    };
    auto lattice = [&](int beyond_pixels) { return photon_lattice(w, f, beyond_pixels, p_of); };
    const auto xs = w.xs();
    auto worst = [&](const WallMap& m) {
        double e = 0;
        for (int y = 0; y < m.ny; ++y)
            for (int x = 0; x < m.nx; ++x) {
                const double exact = p_of(xs[std::size_t(x)]) / (cx * cy / 4);
                e = std::max(e, std::fabs(m.at(x, y) / exact - 1));
            }
        return e;
    };
    estimate_wall(lattice(8), 0, 1600, w);
    CHECK(worst(w) < 1e-6);
    WallMap cut = make_wall(1.0, 10.0, 20);
    estimate_wall(lattice(0), 0, 1600, cut);
    WARN("photons only on the map: worst pixel " << 100 * worst(cut) << "% off");
    CHECK(worst(cut) > 0.01);
}

TEST_CASE("photons: k chosen from photons with NaN or infinite power still gives a whole map",
          "[renderer][photons][hard]") {
    // Hostile powers: the estimated errors are not finite, so no candidate wins; the map
    // must keep its size (the first candidate's), never come back empty or crash.
    WallMap w = make_wall(1.0, 10.0, 20);
    std::vector<PhotonRecord> ph;
    for (int i = 0; i < 5000; ++i)
        ph.push_back({float(-0.1 + 0.2 * (i % 100) / 100.0), float(-0.1 + 0.2 * (i / 50) / 100.0),
                      1.0f, 1e-4f, 0});
    ph[17].power = std::numeric_limits<float>::quiet_NaN();
    ph[42].power = std::numeric_limits<float>::infinity();
    const int k = estimate_wall(ph, 0, 0, w);
    CHECK(k >= 16);
    CHECK(w.values.size() == std::size_t(w.nx) * std::size_t(w.ny));
}
