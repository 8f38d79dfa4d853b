// Tests for nearfield/light_field.h: evaluation, flux, wall quadrature and far field.
#include <stdlib.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <memory>
#include <random>
#include <thread>
#include <vector>

#include "nearfield/dual.h"
#include "nearfield/error.h"
#include "nearfield/format/nfl_io.h"
#include "nearfield/geometry.h"
#include "nearfield/light_field.h"
#include "nearfield/quadrature.h"
#include "nearfield/rng.h"
#include "nearfield/transform.h"
#include "support/peak_memory.h"

using namespace nearfield;

namespace {

// A planar light field with the given coefficients function f(m, n, k, l).
template <typename F>
LightField make_field(int pS, int pM, std::array<int, 4> n, F f, double hs = 0.05,
                      double hm = 0.03) {
    NflFile file;
    NflHeader& h = file.header;
    h.planar = {0.3, 1.05};
    h.basis_s = {
        pS, {{hs, hs}}, {{-0.5 * (n[0] - 1) * hs, -0.5 * (n[1] - 1) * hs}}, {{n[0], n[1]}}};
    h.basis_m = {
        pM, {{hm, hm}}, {{-0.5 * (n[2] - 1) * hm, -0.5 * (n[3] - 1) * hm}}, {{n[2], n[3]}}};
    NflCoefficients& c = file.coefficients;
    c.width = h.mosaic_width();
    c.height = h.mosaic_height();
    c.channels = 1;
    c.data.resize(std::size_t(c.width * c.height));
    for (int m = 0; m < n[0]; ++m)
        for (int nn = 0; nn < n[1]; ++nn)
            for (int k = 0; k < n[2]; ++k)
                for (int l = 0; l < n[3]; ++l)
                    c.data[c.index(m, nn, k, l, 0, n[2], n[3])] = float(f(m, nn, k, l));
    return LightField(std::move(file));
}

// The L² projection of a Gaussian exp(−x²/2σ²) onto a centred degree-p basis (spacing h,
// N functions): inner products by Gauss–Legendre (12 nodes per knot interval: exact to
// round-off for this smooth function), then the exact dual. Returns the coefficients.
std::vector<double> project_gaussian(int p, double h, std::size_t N, double sigma) {
    const UniformBSpline b(p, h, -0.5 * double(N - 1) * h, N);
    const GaussRule& g = gauss_legendre(12);
    std::vector<double> c(N, 0.0);
    for (std::size_t i = 0; i < N; ++i) {
        const Interval sup = b.support(std::ptrdiff_t(i));
        for (int cell = 0; cell <= p; ++cell)
            for (std::size_t q = 0; q < g.x.size(); ++q) {
                const double x = sup.lo + h * (cell + 0.5 * (1 + g.x[q]));
                c[i] += 0.5 * h * g.w[q] * b.value(std::ptrdiff_t(i), x) *
                        std::exp(-0.5 * x * x / (sigma * sigma));
            }
    }
    ExactDual(p, h, N).apply_blocked(c.data(), 1, 1);
    return c;
}

// max |P f − f| / max f over the axis (1001 points across the basis's support).
double projection_error(int p, double h, std::size_t N, double sigma) {
    const std::vector<double> c = project_gaussian(p, h, N, sigma);
    const UniformBSpline b(p, h, -0.5 * double(N - 1) * h, N);
    const Interval d = b.domain();
    double worst = 0;
    for (int k = 0; k <= 1000; ++k) {
        const double x = d.lo + (d.hi - d.lo) * k / 1000.0;
        double pf = 0;
        for (std::size_t i = 0; i < N; ++i) pf += c[i] * b.value(std::ptrdiff_t(i), x);
        worst = std::max(worst, std::fabs(pf - std::exp(-0.5 * x * x / (sigma * sigma))));
    }
    return worst;
}

// E at (x, y, D) by a midpoint rule on n² cells over S of L̃·cos θ_S cos θ_X / |X − Q|²:
// the reference the exact wall formulas are checked against.
double brute_force_wall(const LightField& lf, double x, double y, double D, int n = 600) {
    const auto ext = lf.extent_on_s();
    const double du = (ext[2] - ext[0]) / n, dv = (ext[3] - ext[1]) / n;
    double sum = 0;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            const Vec3 q{ext[0] + (i + 0.5) * du, ext[1] + (j + 0.5) * dv, 0.3};
            const Vec3 d = Vec3{x, y, D} - q;
            const double r2 = dot(d, d), c = d.z / std::sqrt(r2);
            sum += lf.radiance({q, d}) * c * c / r2 * du * dv;
        }
    return sum;
}

}  // namespace

TEST_CASE(
    "light field: an analytic light field projected into the basis evaluates back within the "
    "projection's error",
    "[light_field][projection]") {
    // L̃·g = G(u)G(v)G(s)G(t), Gaussians of σ_S = 8 cm on S and σ_M = 5 cm on M, each well
    // inside its axis. Its projection onto the tensor basis is the product of the four 1-D
    // projections, so the radiance must equal f/g within the product of their errors (plus
    // the float32 storage of the coefficients, ~1e-7 relative).
    const double sS = 0.08, sM = 0.05, hs = 0.05, hm = 0.03;
    const std::array<int, 4> n{{16, 16, 20, 20}};
    for (int p : {1, 2, 3, 5}) {
        const auto cu = project_gaussian(p, hs, std::size_t(n[0]), sS),
                   cs = project_gaussian(p, hm, std::size_t(n[2]), sM);
        const LightField lf = make_field(
            p, p, n,
            [&](int m, int nn, int k, int l) {
                return cu[std::size_t(m)] * cu[std::size_t(nn)] * cs[std::size_t(k)] *
                       cs[std::size_t(l)];
            },
            hs, hm);
        const double eS = projection_error(p, hs, std::size_t(n[0]), sS),
                     eM = projection_error(p, hm, std::size_t(n[2]), sM);
        const double bound = (1 + eS) * (1 + eS) * (1 + eM) * (1 + eM) - 1 + 1e-6;
        PlanarRig rig(0.3, 1.05);
        std::mt19937_64 rng{std::uint64_t(p)};
        std::uniform_real_distribution<double> us(-0.3, 0.3), um(-0.25, 0.25);
        double worst = 0;
        for (int i = 0; i < 20000; ++i) {
            const double uu = us(rng), vv = us(rng), ss = um(rng), tt = um(rng);
            const Ray r = rig.ray(uu, vv, ss, tt);
            PlanarCrossing c;
            REQUIRE(rig.cross(r, c));
            const double f = std::exp(-0.5 * (uu * uu + vv * vv) / (sS * sS) -
                                      0.5 * (ss * ss + tt * tt) / (sM * sM));
            worst = std::max(worst, std::fabs(lf.radiance(r) * c.g - f));
        }
        WARN("p = " << p << ": worst |L g - f| " << worst << " (1-D projection errors: S " << eS
                    << ", M " << eM << ")");
        CHECK(worst <= bound);
        CHECK(worst > 0.2 * (eS + eM));  // it is the projection's error that shows, not zero
    }
    // And that error is the projection's: halving the spacing divides it by about 2^(p+1)
    // (measured ratios in the WARN; at least 0.6 of the asymptotic factor).
    for (int p : {1, 2, 3}) {
        const double e1 = projection_error(p, 0.05, 16, 0.08),
                     e2 = projection_error(p, 0.025, 32, 0.08);
        WARN("p = " << p << ": projection error " << e1 << " -> " << e2
                    << " with half the spacing (x" << e1 / e2 << ")");
        CHECK(e1 / e2 > 0.6 * std::pow(2.0, p + 1));
    }
}

TEST_CASE("light field: a single basis function evaluates to PhiPhiPhiPhi/g exactly",
          "[light_field]") {
    for (int p = 1; p <= 5; ++p) {
        const LightField lf = make_field(p, p, {5, 4, 7, 6}, [](int m, int n, int k, int l) {
            return (m == 2 && n == 1 && k == 3 && l == 2) ? 1.0 : 0.0;
        });
        PlanarRig rig(0.3, 1.05);
        std::mt19937_64 rng(p);
        std::uniform_real_distribution<double> u(-0.15, 0.15);
        for (int i = 0; i < 2000; ++i) {
            const double uu = u(rng), vv = u(rng), ss = u(rng), tt = u(rng);
            const Ray r = rig.ray(uu, vv, ss, tt);
            PlanarCrossing c;
            REQUIRE(rig.cross(r, c));
            const double expect = lf.basis(0).value(2, uu) * lf.basis(1).value(1, vv) *
                                  lf.basis(2).value(3, ss) * lf.basis(3).value(2, tt) / c.g;
            INFO("p = " << p);
            CHECK(lf.radiance(r) == Approx(expect).epsilon(1e-12).margin(1e-300));
        }
    }
}

TEST_CASE("light field: rays outside the measured set carry no radiance, never NaN",
          "[light_field][hard]") {
    const LightField lf = make_field(2, 2, {5, 5, 6, 6}, [](int, int, int, int) { return 1.0; });
    CHECK(lf.radiance({{0, 0, 0}, {0, 0, -1}}) == 0.0);  // away from the planes
    CHECK(lf.radiance({{0, 0, 0}, {1, 0, 0}}) == 0.0);   // parallel to them
    CHECK(lf.radiance({{5, 5, 0}, {0, 0, 1}}) == 0.0);   // far outside the grid
    CHECK(lf.radiance({{NAN, 0, 0}, {0, 0, 1}}) == 0.0);
    CHECK(lf.radiance({{0, 0, 0}, {INFINITY, 0, 1}}) == 0.0);
    // Grazing: cos θ → 0 makes 1/g huge, but the basis is then zero on M: finite, 0.
    const double r = lf.radiance({{0, 0, 0}, {1e6, 0, 1}});
    CHECK(std::isfinite(r));
    CHECK(r == 0.0);
    // On knots exactly: finite and equal to the limit from both sides (C^(p-1), p = 2).
    PlanarRig rig(0.3, 1.05);
    const double knot = lf.basis(0).centre(2) + 0.5 * lf.basis(0).spacing();
    const double a = lf.radiance(rig.ray(knot, 0.01, 0.0, 0.0));
    const double b = lf.radiance(rig.ray(knot - 1e-9, 0.01, 0.0, 0.0));
    const double c = lf.radiance(rig.ray(knot + 1e-9, 0.01, 0.0, 0.0));
    CHECK(std::isfinite(a));
    CHECK(a == Approx(b).epsilon(1e-6));
    CHECK(a == Approx(c).epsilon(1e-6));
}

TEST_CASE("light field: near-grazing, huge and NaN rays give 0 in every evaluation path, p = 0..9",
          "[light_field][hard]") {
    // Regression: direction (1, 0, 1e-9) from the origin crosses S at u = 3e8 m; the general
    // path's index window (first = -6.6e9) was narrowed to int and read far outside the
    // coefficients (SIGSEGV). Degrees 1-3 also take the unrolled path, 0 and 4-9 the general
    // one; the batched call takes the pipelined path for p = 1, 2.
    const std::vector<Ray> hostile = {
        {{0, 0, 0}, {1, 0, 1e-9}},        {{0, 0, 0}, {-1, 1, 1e-12}},
        {{0, 0, 0}, {1e300, 0, 1}},       {{1e300, 0, 0}, {0, 0, 1}},
        {{-1e300, -1e300, 0}, {0, 0, 1}}, {{0, 0, 0}, {0, 1, 4.9e-324}},
        {{0, 0, 0}, {NAN, 0, 1}},         {{0, NAN, 0}, {0, 0, 1}},
        {{0, 0, 0}, {0, 0, INFINITY}},    {{0, 0, 0}, {0, 0, 0}},
        {{0, 0, 1e308}, {1, 1, 1}},       {{0, 0, -1e308}, {1e-300, 0, 1}}};
    for (int p = 0; p <= 9; ++p) {
        const LightField lf = make_field(p, p, {12, 12, 14, 14}, [](int m, int n, int k, int l) {
            return 1.0 + 0.1 * (m - n + k - l);
        });
        std::vector<double> out(hostile.size(), -1.0);
        lf.radiance(hostile.data(), hostile.size(), out.data());
        for (std::size_t i = 0; i < hostile.size(); ++i) {
            INFO("p = " << p << ", ray " << i);
            CHECK(lf.radiance(hostile[i]) == 0.0);
            CHECK(lf.mixture_radiance(hostile[i]) == 0.0);
            CHECK(lf.radiance_through(hostile[i].origin, hostile[i].direction) == 0.0);
            CHECK(out[i] == 0.0);
        }
        // A ray through the middle still sees the light field.
        CHECK(lf.radiance({{0, 0, 0}, {0.001, 0.002, 1}}) > 0.0);
    }
}

TEST_CASE(
    "light field: a channel or index the file lacks gives 0 or InvalidArgument, never a read "
    "outside",
    "[light_field][hard]") {
    const LightField lf = make_field(2, 2, {5, 5, 6, 6}, [](int, int, int, int) { return 1.0; });
    const Ray r{{0, 0, 0}, {0, 0, 1}};
    REQUIRE(lf.radiance(r) > 0.0);
    CHECK(lf.radiance(r, 7) == 0.0);
    CHECK(lf.radiance(r, -1) == 0.0);
    CHECK(lf.flux(7) == 0.0);
    double out = -1;
    lf.radiance(&r, 1, &out, 3);
    CHECK(out == 0.0);
    CHECK_THROWS_AS(lf.intensity({0, 0, 1}, 1), InvalidArgument);
    CHECK_THROWS_AS(lf.irradiance({0, 0, 2}, {0, 0, -1}, 1), InvalidArgument);
    CHECK_THROWS_AS(lf.wall_irradiance(1.2, {0.0}, {0.0}, 1), InvalidArgument);
    CHECK_THROWS_AS(lf.far_field_wall(1.2, {0.0}, {0.0}, -2), InvalidArgument);
    CHECK_THROWS_AS(lf.coefficient(5, 0, 0, 0), InvalidArgument);
    CHECK_THROWS_AS(lf.coefficient(0, 0, -1, 0), InvalidArgument);
    CHECK_THROWS_AS(lf.coefficient(0, 0, 0, 0, 1), InvalidArgument);
    CHECK(lf.coefficient(4, 4, 5, 5) == 1.0f);
}

TEST_CASE("light field: flux is the sum of coefficients times h^4, with negative coefficients",
          "[light_field]") {
    const LightField lf = make_field(2, 3, {4, 3, 5, 6}, [](int m, int n, int k, int l) {
        return (m + 2 * n - k + l) % 3 - 0.7;
    });
    double sum = 0;
    for (int m = 0; m < 4; ++m)
        for (int n = 0; n < 3; ++n)
            for (int k = 0; k < 5; ++k)
                for (int l = 0; l < 6; ++l) sum += double(float((m + 2 * n - k + l) % 3 - 0.7));
    CHECK(lf.flux() == Approx(sum * 0.05 * 0.05 * 0.03 * 0.03).epsilon(1e-12));
}

TEST_CASE("light field: exact wall quadrature equals brute-force integration of radiance",
          "[light_field][quadrature][threads]") {
    // E(X) = ∫_S L̃(Q→X) cos θ_S cos θ_X / |X−Q|² dA_Q, integrated here with a fine midpoint
    // rule over S; the separable overlap formula must agree to the midpoint rule's error.
    const LightField lf = make_field(2, 2, {5, 5, 8, 8}, [](int m, int n, int k, int l) {
        return 1.0 + 0.5 * std::sin(m + 0.7 * n) + 0.3 * std::cos(0.5 * k - l) -
               0.4 * ((m + k) % 2);
    });
    const double D = 1.4;
    const std::vector<double> xs = {0.0, 0.05, -0.11}, ys = {0.02, -0.07};
    const auto fast = lf.wall_irradiance(D, xs, ys);
    for (std::size_t iy = 0; iy < ys.size(); ++iy)
        for (std::size_t ix = 0; ix < xs.size(); ++ix) {
            INFO("x = " << xs[ix] << " y = " << ys[iy]);
            // Midpoint rule on 600² cells of a C¹ integrand: relative error ~1e-5.
            CHECK(fast[iy * xs.size() + ix] ==
                  Approx(brute_force_wall(lf, xs[ix], ys[iy], D)).epsilon(1e-4));
        }
}

TEST_CASE("light field: a wall on the M plane itself is the limit of the walls beside it",
          "[light_field][quadrature][hard]") {
    // At D = z_M the overlap's change of variable degenerates (β = 1 − Δ/(D − z_S) = 0):
    // every ray from S to the wall point crosses M there. The β = 0 form Ψ(γ)·∫Φ must meet
    // the walls 1e-9 m before and after it to the rounding of the sums (relative 1e-6: β
    // itself is 1e-9 there), and the brute-force integral of radiance within 1e-4 (the
    // midpoint rule's error, as in the test above). The rig behind it (issue 13): the
    // headlight preset puts its screen at a wall distance the demo renders, 3 m.
    const LightField lf = make_field(2, 2, {5, 5, 8, 8}, [](int m, int n, int k, int l) {
        return 1.0 + 0.5 * std::sin(m + 0.7 * n) + 0.3 * std::cos(0.5 * k - l) -
               0.4 * ((m + k) % 2);
    });
    const double D = 1.05;  // make_field's z_M
    const std::vector<double> xs = {0.0, 0.05, -0.11}, ys = {0.02, -0.07};
    const auto at = lf.wall_irradiance(D, xs, ys);
    const auto before = lf.wall_irradiance(D - 1e-9, xs, ys),
               after = lf.wall_irradiance(D + 1e-9, xs, ys);
    for (std::size_t i = 0; i < at.size(); ++i) {
        CHECK(std::isfinite(at[i]));
        CHECK(at[i] == Approx(before[i]).epsilon(1e-6));
        CHECK(at[i] == Approx(after[i]).epsilon(1e-6));
    }
    for (std::size_t iy = 0; iy < ys.size(); ++iy)
        for (std::size_t ix = 0; ix < xs.size(); ++ix)
            CHECK(at[iy * xs.size() + ix] ==
                  Approx(brute_force_wall(lf, xs[ix], ys[iy], D)).epsilon(1e-4));
}

TEST_CASE("light field: wall coverage says where the file measured what reaches a wall",
          "[light_field][coverage]") {
    // make_field's planes: S at 0.3 m (5 functions of 0.05 m: domain ±0.175 m, the union of
    // their supports), M at 1.05 m (8 of 0.03 m: ±0.15 m). On the M plane every ray to a
    // point crosses M there: points inside M's domain are covered from all of S (1), points
    // beyond it from none (0). Far field: 1 exactly where covers_direction() holds.
    const LightField lf = make_field(2, 2, {5, 5, 8, 8}, [](int, int, int, int) { return 1.0; });
    const std::vector<double> xs = {0.0, 0.05, 0.2, 1.0}, ys = {0.0};
    const auto near = lf.wall_coverage(1.05, xs, ys);
    REQUIRE(near.size() == 4);
    CHECK(near[0] == 1.0f);
    CHECK(near[1] == 1.0f);
    CHECK(near[2] == 0.0f);
    CHECK(near[3] == 0.0f);
    // Beyond M a point sees some of S through the domain and some not: strictly between.
    // The points sampled span the lit S (support_on_s(0.05)), s in [a, b] on each axis: their
    // rays to X at 3 m cross M at m = (1 − k) s + k X, k = Δ/D' = 0.75/2.7, all inside M's
    // domain [lo, hi] below X = (hi − (1 − k) b) / k and none beyond (hi − (1 − k) a) / k.
    const auto box = lf.support_on_s(0.05);
    const double a = box[0], b = box[2];
    const double k = 0.75 / 2.7,
                 hi = 0.5 * (8 - 1) * 0.03 +
                      0.5 * (2 + 1) * 0.03;  // domain(): last centre + half a support
    INFO("S box " << box[0] << " .. " << box[2] << ", M domain up to " << hi);
    const double all_in = (hi - (1 - k) * b) / k, none_in = (hi - (1 - k) * a) / k;
    const auto far_wall = lf.wall_coverage(3.0, {0.0, 0.5 * (all_in + none_in), 5.0}, {0.0});
    CHECK(far_wall[0] == 1.0f);
    CHECK(far_wall[1] > 0.0f);
    CHECK(far_wall[1] < 1.0f);
    CHECK(lf.wall_coverage(3.0, {0.99 * all_in}, {0.0})[0] == 1.0f);
    CHECK(lf.wall_coverage(3.0, {1.01 * none_in}, {0.0})[0] == 0.0f);
    CHECK(far_wall[2] == 0.0f);
    const auto ff = lf.wall_coverage(3.0, {0.0, 0.1, 0.5, 5.0}, {0.0}, true);
    const double d[4] = {0.0, 0.1, 0.5, 5.0};
    for (int i = 0; i < 4; ++i)
        CHECK(ff[std::size_t(i)] == (lf.covers_direction({d[i], 0.0, 3.0}) ? 1.0f : 0.0f));
    CHECK(ff[0] == 1.0f);
    CHECK(ff[3] == 0.0f);
    CHECK_THROWS_AS(lf.wall_coverage(NAN, xs, ys), InvalidArgument);
}

TEST_CASE("light field: far-field intensity equals brute-force projected-area integral",
          "[light_field][far_field]") {
    const LightField lf = make_field(2, 2, {5, 5, 8, 8}, [](int m, int n, int k, int l) {
        return 1.0 + 0.2 * (m - n) + 0.1 * (k + l);
    });
    const auto ext = lf.extent_on_s();
    for (const Vec3 dir : {Vec3{0, 0, 1}, Vec3{0.1, -0.05, 1}, Vec3{-0.2, 0.12, 1}}) {
        const int n = 600;
        double sum = 0;
        const double du = (ext[2] - ext[0]) / n, dv = (ext[3] - ext[1]) / n;
        const double c = dir.z / length(dir);
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j)
                sum += lf.radiance({{ext[0] + (i + 0.5) * du, ext[1] + (j + 0.5) * dv, 0.3}, dir}) *
                       c * du * dv;
        CHECK(lf.intensity(dir) == Approx(sum).epsilon(1e-4));
    }
    CHECK(lf.intensity({0, 0, -1}) == 0.0);
}

TEST_CASE("light field: far-field wall equals intensity * cos / d^2 pixel by pixel",
          "[light_field][far_field]") {
    const LightField lf = make_field(2, 2, {5, 5, 8, 8}, [](int m, int n, int k, int l) {
        return 1.0 + 0.2 * (m - n) + 0.1 * (k + l);
    });
    const std::vector<double> xs = {-0.3, 0.0, 0.21}, ys = {0.1, -0.25};
    const double D = 2.0;
    const auto w = lf.far_field_wall(D, xs, ys);
    for (std::size_t iy = 0; iy < ys.size(); ++iy)
        for (std::size_t ix = 0; ix < xs.size(); ++ix) {
            const Vec3 p{xs[ix], ys[iy], D};
            const double r2 = dot(p, p);
            CHECK(w[iy * xs.size() + ix] ==
                  Approx(lf.intensity(p) * (D / std::sqrt(r2)) / r2).epsilon(1e-12));
        }
}

TEST_CASE(
    "light field: the generic S quadrature equals the exact planar wall and far-field integrals",
    "[light_field][quadrature]") {
    // irradiance() and intensity_quadrature() are what cylindrical files use; on a planar
    // file they must agree with the exact overlap formulas. Gauss–Legendre with p + 2 nodes
    // per S cell integrates the S pieces exactly; the M factor is piecewise polynomial with
    // kinks inside the cell (M knots), so agreement is to the rule's error on those, here
    // measured below 1e-4 relative: tolerance 5e-4.
    for (int p : {1, 2, 3}) {
        const LightField lf = make_field(p, p, {6, 5, 9, 8}, [](int m, int n, int k, int l) {
            return 1.0 + 0.5 * std::sin(m + 0.7 * n) + 0.3 * std::cos(0.5 * k - l) -
                   0.4 * ((m + k) % 2);
        });
        INFO("degree " << p);
        for (double D : {0.8, 1.4, 3.0}) {
            const std::vector<double> xs = {0.0, 0.05, -0.11}, ys = {0.02, -0.07};
            const auto exact = lf.wall_irradiance(D, xs, ys);
            double peak = 0;
            for (double e : exact) peak = std::max(peak, std::fabs(e));
            for (std::size_t iy = 0; iy < ys.size(); ++iy)
                for (std::size_t ix = 0; ix < xs.size(); ++ix) {
                    const double q = lf.irradiance({xs[ix], ys[iy], D}, {0, 0, -1});
                    INFO("D " << D << " x " << xs[ix] << " y " << ys[iy]);
                    CHECK(q == Approx(exact[iy * xs.size() + ix]).margin(5e-4 * peak));
                }
        }
        for (const Vec3 dir : {Vec3{0, 0, 1}, Vec3{0.1, -0.05, 1}, Vec3{-0.2, 0.12, 1}}) {
            const double I = lf.intensity(dir), Iq = lf.intensity_quadrature(dir);
            CHECK(Iq == Approx(I).epsilon(5e-4));
        }
        // A receiver facing away, or behind S, gets nothing.
        CHECK(lf.irradiance({0, 0, 1.4}, {0, 0, 1}) == 0.0);
        CHECK(lf.irradiance({0, 0, 0.1}, {0, 0, -1}) == 0.0);
    }
}

TEST_CASE("light field: the batched call gives each ray's radiance, edges and bad rays included",
          "[light_field][hard]") {
    // The batch locates blocks of rays and prefetches ahead; rays near the grid's edge,
    // outside it, backwards or NaN take the general path. Every value must equal the
    // one-ray call (the same arithmetic: exactly).
    for (int p : {1, 2, 3, 4}) {
        const LightField lf = make_field(p, p, {7, 6, 11, 9}, [](int m, int n, int k, int l) {
            return std::sin(0.9 * m + 0.3 * n) + 0.5 * std::cos(0.4 * k - 0.7 * l) - 0.2;
        });
        std::vector<Ray> rays;
        Rng rng(11);
        for (int i = 0; i < 1000; ++i) {
            // Crossings spread a little beyond the support on every axis.
            const double u = 0.4 * (rng.uniform() - 0.5), v = 0.36 * (rng.uniform() - 0.5);
            const double s = 0.4 * (rng.uniform() - 0.5), t = 0.34 * (rng.uniform() - 0.5);
            rays.push_back(PlanarRig(0.3, 1.05).ray(u, v, s, t));
        }
        rays.push_back({{0, 0, 0}, {0, 0, -1}});
        rays.push_back({{NAN, 0, 0}, {0, 0, 1}});
        rays.push_back({{0, 0, 0}, {INFINITY, 0, 1}});
        std::vector<double> batch(rays.size());
        lf.radiance(rays.data(), rays.size(), batch.data());
        int inside = 0;
        for (std::size_t i = 0; i < rays.size(); ++i) {
            const double one = lf.radiance(rays[i]);
            INFO("degree " << p << ", ray " << i);
            CHECK(batch[i] == one);
            inside += one != 0.0;
        }
        CHECK(inside > 300);  // the test covers interior rays, not only misses
    }
}

TEST_CASE("light field: radiance is C^(p-1) across knots and its p-th derivative jumps, p = 1..5",
          "[light_field][hard]") {
    // Along a family of rays whose S crossing u passes a knot (v, s, t fixed), one-sided
    // finite differences of order j at the knot must agree for j ≤ p − 1 (the spline is
    // C^(p−1) there; g is smooth) and differ for j = p (the p-th derivative of a degree-p
    // spline jumps at its knots). Step δ = h/1000: truncation ~δ/h, round-off ~1e-16·(h/δ)^j,
    // both well below the 1% of the scale |L|/h^j used as tolerance.
    for (int p = 1; p <= 5; ++p) {
        const LightField lf = make_field(p, p, {9, 8, 11, 10}, [](int m, int n, int k, int l) {
            return 1.0 + 0.8 * std::sin(1.7 * m + 0.4 * n) - 0.6 * std::cos(0.9 * k + 1.3 * l);
        });
        PlanarRig rig(0.3, 1.05);
        const double h = lf.basis(0).spacing();
        // A knot of the u basis: Φ_i's knots are c_i + (j − (p+1)/2)·h, so on the centres for
        // odd p and halfway between them for even p.
        const double knot = lf.basis(0).centre(4) + ((p % 2) ? 0.0 : 0.5 * h);
        auto f = [&](double x) { return lf.radiance(rig.ray(knot + x, 0.013, 0.021, -0.017)); };
        const double scale0 = std::fabs(f(0.0));
        REQUIRE(scale0 > 0);
        const double d = h / 1000;
        auto binom = [](int n, int k) {
            double c = 1;
            for (int i = 1; i <= k; ++i) c = c * (n - k + i) / i;
            return c;
        };
        for (int j = 0; j <= p; ++j) {
            double right = 0, left = 0;
            for (int k = 0; k <= j; ++k) {
                right += ((j - k) % 2 ? -1.0 : 1.0) * binom(j, k) * f(k * d);
                left += (k % 2 ? -1.0 : 1.0) * binom(j, k) * f(-k * d);
            }
            right /= std::pow(d, j);
            left /= std::pow(d, j);
            const double scale = scale0 / std::pow(h, j);
            INFO("degree " << p << ", derivative " << j << ": left " << left << ", right " << right
                           << ", scale " << scale);
            if (j < p)
                CHECK(std::fabs(right - left) < 1e-2 * scale);
            else
                CHECK(std::fabs(right - left) >
                      1e-2 * scale);  // the test sees a jump where there is one
        }
    }
}

TEST_CASE("luminaire transform: placing the luminaire in a world frame", "[geometry][transform]") {
    // 90° about world y (the luminaire's +z along world +x), then moved to (1, 2, 3).
    const LuminaireTransform t =
        LuminaireTransform::from_matrix({0, 0, 1, 1, 0, 1, 0, 2, -1, 0, 0, 3, 0, 0, 0, 1});
    const Vec3 axis = t.to_world_dir({0, 0, 1});
    CHECK(axis.x == Approx(1.0).margin(1e-15));
    CHECK(std::fabs(axis.y) + std::fabs(axis.z) < 1e-15);
    const Vec3 p = t.to_world_point({0.1, 0.2, 0.3});
    CHECK(p.x == Approx(1.3));
    CHECK(p.y == Approx(2.2));
    CHECK(p.z == Approx(2.9));
    const Vec3 back = t.to_luminaire_point(p);
    CHECK(back.x == Approx(0.1).margin(1e-14));
    CHECK(back.y == Approx(0.2).margin(1e-14));
    CHECK(back.z == Approx(0.3).margin(1e-14));
    // Radiance is frame-independent: a world ray carried into the luminaire frame sees the
    // same light field value as the luminaire-frame ray it came from.
    const LightField lf = make_field(
        2, 2, {5, 5, 8, 8}, [](int m, int n, int k, int l) { return 1.0 + 0.1 * (m - n + k - l); });
    const Ray local = PlanarRig(0.3, 1.05).ray(0.02, -0.01, 0.05, 0.03);
    CHECK(lf.radiance(t.to_luminaire(t.to_world(local))) ==
          Approx(lf.radiance(local)).epsilon(1e-12));
    // look_at puts +z along the aim; the matrix round-trips.
    const LuminaireTransform a = LuminaireTransform::look_at({0, 1, 0}, {0, -0.25, -1});
    const Vec3 z = a.to_world_dir({0, 0, 1});
    CHECK(z.y == Approx(-0.25 / std::sqrt(1.0625)).epsilon(1e-12));
    CHECK(z.z == Approx(-1 / std::sqrt(1.0625)).epsilon(1e-12));
    const auto m = a.matrix();
    CHECK(LuminaireTransform::from_matrix(m).matrix() == m);
    // Not a placement: a scale, a mirror, a projective row, NaN.
    CHECK_THROWS_WITH(
        LuminaireTransform::from_matrix({2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 1}),
        Catch::Contains("no scale or mirror"));
    CHECK_THROWS_WITH(
        LuminaireTransform::from_matrix({-1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}),
        Catch::Contains("det -1"));
    CHECK_THROWS_WITH(
        LuminaireTransform::from_matrix({1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 1, 1}),
        Catch::Contains("last row"));
    CHECK_THROWS_AS(
        LuminaireTransform::from_matrix({NAN, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}),
        InvalidArgument);
    CHECK_THROWS_AS(LuminaireTransform::look_at({0, 0, 0}, {0, 0, 0}), InvalidArgument);
}

TEST_CASE("light field: the luminous area on S is where the light is, not the basis's extent",
          "[light_field]") {
    // Light only in filter positions m = 3..5, n = 2 of a 12 x 8 grid (spacing 0.05): the
    // support is those functions' supports (p = 2: ±1.5 spacings around their centres).
    const LightField lf = make_field(2, 2, {12, 8, 6, 6}, [](int m, int n, int, int) {
        return (m >= 3 && m <= 5 && n == 2) ? 1.0 : 0.0;
    });
    const auto s = lf.support_on_s(0.0), e = lf.extent_on_s();
    const UniformBSpline& u = lf.basis(0);
    const UniformBSpline& v = lf.basis(1);
    CHECK(s[0] == Approx(u.centre(3) - 1.5 * 0.05));
    CHECK(s[2] == Approx(u.centre(5) + 1.5 * 0.05));
    CHECK(s[1] == Approx(v.centre(2) - 1.5 * 0.05));
    CHECK(s[3] == Approx(v.centre(2) + 1.5 * 0.05));
    CHECK(s[2] - s[0] < 0.5 * (e[2] - e[0]));
    // A share left out trims the faint edges: 1% of the light in m = 6 goes with 2% allowed.
    const LightField faint = make_field(2, 2, {12, 8, 6, 6}, [](int m, int n, int, int) {
        return n != 2 ? 0.0 : (m >= 3 && m <= 5) ? 1.0 : m == 6 ? 0.03 : 0.0;
    });
    CHECK(faint.support_on_s(0.0)[2] == Approx(u.centre(6) + 1.5 * 0.05));
    CHECK(faint.support_on_s(0.02)[2] == Approx(u.centre(5) + 1.5 * 0.05));
    CHECK_THROWS_AS(lf.support_on_s(1.0), InvalidArgument);
}

TEST_CASE("light field: radiance from 4 threads at once equals the one-thread values",
          "[light_field][threads]") {
    // Evaluation is const and shares no scratch state: renderers call it from every worker.
    // Under scripts/test --tsan this is also the race check of the evaluation paths.
    const LightField lf = make_field(2, 2, {7, 6, 11, 9}, [](int m, int n, int k, int l) {
        return std::sin(0.9 * m + 0.3 * n) + 0.5 * std::cos(0.4 * k - 0.7 * l) - 0.2;
    });
    std::vector<Ray> rays;
    Rng rng(5);
    for (int i = 0; i < 4000; ++i)
        rays.push_back(
            PlanarRig(0.3, 1.05).ray(0.4 * (rng.uniform() - 0.5), 0.36 * (rng.uniform() - 0.5),
                                     0.4 * (rng.uniform() - 0.5), 0.34 * (rng.uniform() - 0.5)));
    std::vector<double> serial(rays.size());
    for (std::size_t i = 0; i < rays.size(); ++i) serial[i] = lf.radiance(rays[i]);
    std::vector<std::vector<double>> got(4, std::vector<double>(rays.size()));
    std::vector<std::thread> workers;
    for (int w = 0; w < 4; ++w)
        workers.emplace_back([&, w] {
            // Half the workers use the one-ray call, half the batched one.
            if (w % 2)
                lf.radiance(rays.data(), rays.size(), got[std::size_t(w)].data());
            else
                for (std::size_t i = 0; i < rays.size(); ++i)
                    got[std::size_t(w)][i] = lf.radiance(rays[i]);
        });
    for (auto& t : workers) t.join();
    for (int w = 0; w < 4; ++w) CHECK(got[std::size_t(w)] == serial);
}

TEST_CASE(
    "light field: hostile directions, points and walls give finite values or InvalidArgument, p = "
    "0, 2, 9",
    "[light_field][hard]") {
    // The far-field and wall calls after the ray calls: NaN, zero, huge, grazing and backward
    // directions; NaN and huge points; walls at NaN, negative, zero and huge distances.
    const double nan = NAN, inf = INFINITY;
    const std::vector<Vec3> dirs = {
        {nan, 0, 1}, {0, 0, 0},   {1e300, 0, 1},           {1, 0, 1e-12},
        {0, 0, -1},  {0, inf, 1}, {1e-300, 1e-300, 1e-300}};
    const std::vector<Vec3> points = {
        {nan, 0, 2}, {0, 0, inf}, {1e300, 1e300, 2}, {0, 0, 0.3}, {0, 0, -5}};
    for (int p : {0, 2, 9}) {
        const LightField lf = make_field(p, p, {12, 12, 14, 14}, [](int m, int n, int k, int l) {
            return 1.0 + 0.1 * (m - n + k - l);
        });
        for (std::size_t i = 0; i < dirs.size(); ++i) {
            INFO("degree " << p << ", direction " << i);
            CHECK(std::isfinite(lf.intensity(dirs[i])));
            CHECK(std::isfinite(lf.intensity_quadrature(dirs[i])));
        }
        for (std::size_t i = 0; i < points.size(); ++i) {
            for (const Vec3& nrm : {Vec3{0, 0, -1}, Vec3{0, 0, 0}}) {
                INFO("degree " << p << ", point " << i);
                CHECK(std::isfinite(lf.irradiance(points[i], nrm)));
            }
            // A normal that is not finite is refused (-inf made NaN terms).
            CHECK_THROWS_AS(lf.irradiance(points[i], {nan, 0, 0}), InvalidArgument);
        }
        const std::vector<double> xs = {-0.1, 0.0, nan, 1e300}, ys = {0.0, inf};
        for (double d : {nan, -1.0, 0.0, 1e-300, 1e308, inf}) {
            INFO("degree " << p << ", wall at " << d);
            for (auto wall : {&LightField::wall_irradiance, &LightField::far_field_wall}) {
                try {
                    for (double e : (lf.*wall)(d, xs, ys, 0)) CHECK(std::isfinite(e));
                } catch (const InvalidArgument&) {
                    // a documented refusal of the distance
                }
            }
        }
    }
}

TEST_CASE("light field: coverage — rays and directions inside the bases' domains, none outside",
          "[light_field][coverage]") {
    // Planar: a direction is covered when Δ·tan θ lies in [s_lo − u_hi, s_hi − u_lo] on both
    // axes. Just inside and just outside each bound, and the ray through the middle.
    const LightField lf = make_field(2, 2, {7, 6, 11, 9}, [](int, int, int, int) { return 1.0; });
    const double gap = lf.rig().gap();
    const Interval u = lf.basis(0).domain(), v = lf.basis(1).domain(), s = lf.basis(2).domain(),
                   t = lf.basis(3).domain();
    const double lo_x = (s.lo - u.hi) / gap, hi_x = (s.hi - u.lo) / gap,
                 mid_y = 0.5 * ((t.lo - v.hi) + (t.hi - v.lo)) / gap;
    CHECK(lf.covers_direction({lo_x + 1e-6, mid_y, 1}));
    CHECK(lf.covers_direction({hi_x - 1e-6, mid_y, 1}));
    CHECK_FALSE(lf.covers_direction({lo_x - 1e-6, mid_y, 1}));
    CHECK_FALSE(lf.covers_direction({hi_x + 1e-6, mid_y, 1}));
    CHECK_FALSE(lf.covers_direction({0, 0, -1}));   // backwards
    CHECK_FALSE(lf.covers_direction({NAN, 0, 1}));  // not a direction
    const Ray mid =
        lf.ray(0.5 * (u.lo + u.hi), 0.5 * (v.lo + v.hi), 0.5 * (s.lo + s.hi), 0.5 * (t.lo + t.hi));
    CHECK(lf.covers(mid));
    CHECK(lf.covers_direction(mid.direction));
    CHECK_FALSE(lf.covers(
        lf.ray(u.hi + 0.01, 0.5 * (v.lo + v.hi), 0.5 * (s.lo + s.hi), 0.5 * (t.lo + t.hi))));
    // What is not covered carries no radiance: the file holds nothing there.
    CHECK(lf.intensity({hi_x + 1e-3, mid_y, 1}) == 0.0);
}

TEST_CASE("light field: irradiance far away is the far field's I/z², never NaN",
          "[light_field][hostile]") {
    // At z = 1e300 the terms were inf/inf (r⁴ overflows): NaN. The right answer is I(+z)/z²
    // by the same S quadrature (intensity_quadrature), which underflows to 0 beyond ~1e154 m.
    // At 1e6 m the rays still spread by ~1e-7 rad: ~2e-6 of the intensity; beyond, exact.
    const LightField lf = make_field(2, 2, {5, 5, 6, 6}, [](int, int, int, int) { return 1.0; });
    const double I = lf.intensity_quadrature({0, 0, 1});
    REQUIRE(I > 0);
    CHECK(lf.irradiance({0, 0, 1e6}, {0, 0, -1}) * 1e12 == Approx(I).epsilon(1e-5));
    for (double z : {1e80, 1e100, 1e150}) {
        const double e = lf.irradiance({0, 0, z}, {0, 0, -1});
        INFO("z = " << z);
        CHECK(e * z * z == Approx(I).epsilon(1e-12));
    }
    for (double z : {1e160, 1e300, 1.7e308}) {
        const double e = lf.irradiance({0, 0, z}, {0, 0, -1});
        INFO("z = " << z);
        CHECK(e == 0.0);
    }
    CHECK(lf.irradiance({0, 0, INFINITY}, {0, 0, -1}) == 0.0);
    CHECK(lf.irradiance({0, 0, NAN}, {0, 0, -1}) == 0.0);
}

TEST_CASE(
    "light field: intensity of a huge direction is that of its unit direction, a normal "
    "that is not finite is refused",
    "[light_field][hard]") {
    // (1e300, 1e300, 1e300) overflowed length() to inf: cos θ = 0 and the intensity inf (the
    // Python sweep, issue 33); a normal of -inf made each irradiance term inf · 0 = NaN.
    const LightField lf = make_field(2, 2, {12, 12, 14, 14}, [](int m, int n, int k, int l) {
        return 1.0 + 0.1 * (m - n + k - l);
    });
    const double I = lf.intensity({0.01, 0.02, 1.0});
    REQUIRE(I > 0);
    CHECK(lf.intensity({1e298, 2e298, 1e300}) == Approx(I).epsilon(1e-12));
    CHECK(lf.intensity({0, 0, INFINITY}) == 0.0);
    CHECK_THROWS_WITH(lf.irradiance({0, 0, 1.2}, {-INFINITY, -INFINITY, -INFINITY}),
                      "field 'normal': invalid argument: expected a finite unit vector, found "
                      "(-inf, -inf, -inf)");
    CHECK_THROWS_WITH(lf.irradiance({0, 0, 1.2}, {0, NAN, -1}), Catch::Contains("(0, nan, -1)"));
    CHECK(std::isfinite(lf.irradiance({NAN, 0, 1.2}, {0, 0, -1})));
}

TEST_CASE(
    "light field: load() holds the same coefficients as reading the whole mosaic, in less memory",
    "[light_field][format]") {
    // load() puts the file's rows straight into the [m][n][k][l] arrays (read_nfl_rows)
    // instead of keeping the reader's mosaic beside them. The same light field either way —
    // every coefficient of every channel, the sign figures, the radiance — and the load's
    // peak above the arrays themselves (3 × 3.0·10⁶ floats, 36 MB) is a band (16 MB) and
    // the decoder's buffers, not a second 36 MB.
    NflHeader h;
    h.planar = {0.3, 1.05};
    h.basis_s = {2, {{0.05, 0.05}}, {{-0.2, -0.15}}, {{9, 7}}};
    h.basis_m = {2, {{0.01, 0.01}}, {{-1.0, -1.2}}, {{200, 240}}};
    h.channels = {"R", "G", "B"};
    h.provenance.software = "nearfield tests";
    h.provenance.dual_method = "exact";
    NflCoefficients c;
    c.width = h.mosaic_width();
    c.height = h.mosaic_height();
    c.channels = 3;
    c.data.resize(std::size_t(c.width * c.height * 3));
    Rng rng(5);
    for (float& v : c.data) v = float(rng.uniform() * 2.0 - 0.4);
    char dir[] = "/tmp/nearfield-lf-load-XXXXXX";
    REQUIRE(mkdtemp(dir) != nullptr);
    const std::string path = std::string(dir) + "/rgb.nfl";
    write_nfl(path, h, c);
    c.data = {};
    const std::size_t floats = 9 * 7 * 200 * 240;
    long long grown_whole = -1, grown_rows = -1;
    std::unique_ptr<LightField> whole, rows;
    {
        const nearfield_test::PeakMemory peak;
        whole = std::make_unique<LightField>(read_nfl(path));
        if (peak.ok()) grown_whole = peak.growth_bytes();
    }
    {
        const nearfield_test::PeakMemory peak;
        rows = std::make_unique<LightField>(LightField::load(path));
        if (peak.ok()) grown_rows = peak.growth_bytes();
    }
    for (int ch = 0; ch < 3; ++ch) {
        INFO("channel " << ch);
        CHECK(std::memcmp(whole->coefficient_data(ch), rows->coefficient_data(ch),
                          floats * sizeof(float)) == 0);
        CHECK(rows->flux(ch) == whole->flux(ch));
    }
    CHECK(rows->min_coefficient() == whole->min_coefficient());
    CHECK(rows->abs_flux_ratio() == Approx(whole->abs_flux_ratio()).epsilon(1e-14));
    CHECK(rows->header().checksum == whole->header().checksum);
    const Ray r{{0.01, -0.02, 0.3}, {0.1, 0.05, 1.0}};
    CHECK(rows->radiance(r, 1) == whole->radiance(r, 1));
    const long long arrays = 3ll * (long long)floats * 4;
    WARN("peak growth: read_nfl + LightField " << grown_whole / 1e6 << " MB, LightField::load "
                                               << grown_rows / 1e6 << " MB (arrays " << arrays / 1e6
                                               << " MB)");
    // Measured: 73 MB and 57 MB for 36 MB of arrays. The bounds: read_nfl's path holds the
    // mosaic beside the arrays (at least twice them), load() a band and the decoder's
    // buffers beyond them (16 MB and about 5 MB here, whatever the file's size), so it
    // saves the mosaic less a band (20 MB here; 600 MB for the demo's headlight).
    if (grown_whole >= 0 && grown_rows >= 0) {
        CHECK(grown_whole > 2 * arrays - (4ll << 20));
        CHECK(grown_rows < arrays + (32ll << 20));
        CHECK(grown_rows < grown_whole - arrays / 4);
    }
    std::remove(path.c_str());
    rmdir(dir);
}
