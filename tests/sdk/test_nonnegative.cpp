// Tests for nearfield/nonnegative.h and nearfield/refinement.h: the projection onto the
// flux simplex, the least-squares solver's optimality (KKT), the refinement's exactness,
// and Richardson–Lucy on a sharp edge, degrees 0–9.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

#include "nearfield/dual.h"
#include "nearfield/error.h"
#include "nearfield/gram.h"
#include "nearfield/nonnegative.h"
#include "nearfield/refinement.h"

using namespace nearfield;

namespace {

std::array<UniformBSpline, 4> bases_of(int p, std::array<std::size_t, 4> n, double hs = 0.05,
                                       double hm = 0.02) {
    auto axis = [&](double h, std::size_t c) {
        return UniformBSpline(p, h, -0.5 * double(c - 1) * h, c);
    };
    return {axis(hs, n[0]), axis(hs, n[1]), axis(hm, n[2]), axis(hm, n[3])};
}

KroneckerGram gram_of(const std::array<UniformBSpline, 4>& b) {
    return KroneckerGram({gram_matrix(b[0].degree(), b[0].spacing(), b[0].count()),
                          gram_matrix(b[1].degree(), b[1].spacing(), b[1].count()),
                          gram_matrix(b[2].degree(), b[2].spacing(), b[2].count()),
                          gram_matrix(b[3].degree(), b[3].spacing(), b[3].count())},
                         {b[0].count(), b[1].count(), b[2].count(), b[3].count()}, 1);
}

std::vector<double> exact_dual(const std::array<UniformBSpline, 4>& b, std::vector<double> c) {
    const std::vector<std::size_t> shape = {b[0].count(), b[1].count(), b[2].count(), b[3].count()};
    for (int a = 3; a >= 0; --a)
        apply_along_axis(*make_dual("exact", b[std::size_t(a)].degree(),
                                    b[std::size_t(a)].spacing(), b[std::size_t(a)].count()),
                         c.data(), shape, a);
    return c;
}

// The inner products of a separable field f(u)g(v)g(s)g(t), f a box [lo, hi] (the sharp
// edge) and g a Gaussian of width 2.5 spacings, with the tensor basis: exact for the box
// (B-spline integrals), 12-point Gauss per knot interval for the Gaussian.
std::vector<double> box_measurements(const std::array<UniformBSpline, 4>& b, double lo, double hi) {
    std::array<std::vector<double>, 4> one;
    for (int a = 0; a < 4; ++a) {
        const UniformBSpline& B = b[std::size_t(a)];
        for (std::size_t i = 0; i < B.count(); ++i) {
            if (a == 0) {
                one[0].push_back(B.integral(std::ptrdiff_t(i), lo, hi));
                continue;
            }
            const Interval sup = B.support(std::ptrdiff_t(i));
            const double sigma = 2.5 * B.spacing();
            double s = 0;
            const int m = 400;
            for (int q = 0; q < m; ++q) {  // midpoint rule over the support: smooth integrand
                const double x = sup.lo + (q + 0.5) * (sup.hi - sup.lo) / m;
                s += B.value(std::ptrdiff_t(i), x) * std::exp(-0.5 * x * x / (sigma * sigma));
            }
            one[std::size_t(a)].push_back(s * (sup.hi - sup.lo) / m);
        }
    }
    std::vector<double> out;
    for (double a : one[0])
        for (double c : one[1])
            for (double d : one[2])
                for (double e : one[3]) out.push_back(a * c * d * e);
    return out;
}

// The inner products of a field D(u, v)·g(s)g(t) with the tensor basis, D the indicator of
// the disk u² + v² ≤ r² (a sharp round edge on S, as the disk luminaire's) and g the
// Gaussian of box_measurements: the disk by a 64² midpoint rule per knot cell, g as there.
std::vector<double> disk_measurements(const std::array<UniformBSpline, 4>& b, double r) {
    const UniformBSpline &U = b[0], &V = b[1];
    std::vector<double> uv(U.count() * V.count(), 0.0);
    const int m = 64;
    for (std::size_t i = 0; i < U.count(); ++i)
        for (std::size_t j = 0; j < V.count(); ++j) {
            const Interval su = U.support(std::ptrdiff_t(i)), sv = V.support(std::ptrdiff_t(j));
            const int cu = int(std::lround((su.hi - su.lo) / U.spacing())) * m,
                      cv = int(std::lround((sv.hi - sv.lo) / V.spacing())) * m;
            const double du = (su.hi - su.lo) / cu, dv = (sv.hi - sv.lo) / cv;
            double sum = 0;
            for (int q = 0; q < cu; ++q) {
                const double x = su.lo + (q + 0.5) * du, bu = U.value(std::ptrdiff_t(i), x);
                for (int w = 0; w < cv; ++w) {
                    const double y = sv.lo + (w + 0.5) * dv;
                    if (x * x + y * y <= r * r) sum += bu * V.value(std::ptrdiff_t(j), y);
                }
            }
            uv[i * V.count() + j] = sum * du * dv;
        }
    // s, t: the Gaussian of box_measurements, 2.5 spacings wide.
    std::array<std::vector<double>, 2> g;
    for (int a = 2; a < 4; ++a) {
        const UniformBSpline& B = b[std::size_t(a)];
        for (std::size_t i = 0; i < B.count(); ++i) {
            const Interval sup = B.support(std::ptrdiff_t(i));
            const double sigma = 2.5 * B.spacing();
            double sum = 0;
            for (int q = 0; q < 400; ++q) {
                const double x = sup.lo + (q + 0.5) * (sup.hi - sup.lo) / 400;
                sum += B.value(std::ptrdiff_t(i), x) * std::exp(-0.5 * x * x / (sigma * sigma));
            }
            g[std::size_t(a - 2)].push_back(sum * (sup.hi - sup.lo) / 400);
        }
    }
    std::vector<double> out;
    for (double d : uv)
        for (double x : g[0])
            for (double y : g[1]) out.push_back(d * x * y);
    return out;
}

}  // namespace

TEST_CASE("nonnegative: the projection onto {x >= 0, sum x = F} equals the sorting algorithm's",
          "[nonnegative]") {
    std::mt19937 rng(3);
    std::normal_distribution<double> N(0.0, 1.0);
    for (int trial = 0; trial < 50; ++trial) {
        const std::size_t n = 1 + std::size_t(trial) * 7;
        std::vector<double> y(n);
        for (double& v : y) v = N(rng) * (trial % 2 ? 1e5 : 1.0);
        const double total = 0.1 + std::fabs(N(rng)) * double(n);
        // Reference (Held, Wolfe & Crowder 1974): sort descending, the largest k with
        // y_k > (Σ_{i≤k} y_i − F)/k sets τ.
        std::vector<double> s(y);
        std::sort(s.rbegin(), s.rend());
        double cum = 0, tau = 0;
        for (std::size_t k = 0; k < n; ++k) {
            cum += s[k];
            const double t = (cum - total) / double(k + 1);
            if (s[k] > t) tau = t;
        }
        std::vector<double> x(y);
        const double got = project_nonnegative_sum(x.data(), n, total);
        CHECK(got == Approx(tau).epsilon(1e-12).margin(1e-12 * (1 + std::fabs(tau))));
        double sum = 0;
        for (std::size_t i = 0; i < n; ++i) {
            REQUIRE(x[i] >= 0.0);
            CHECK(x[i] == Approx(std::max(y[i] - tau, 0.0)).margin(1e-9 * (1 + std::fabs(tau))));
            sum += x[i];
        }
        // Each x_i = y_i − τ carries a rounding of |y|·ε: the sum's tolerance follows Σ|y|.
        double scale = 0;
        for (double v : y) scale += std::fabs(v);
        CHECK(sum == Approx(total).margin(1e-14 * scale + 1e-14 * total));
    }
    std::vector<double> y = {1.0, 2.0};
    CHECK_THROWS_AS(project_nonnegative_sum(y.data(), 2, 0.0), InvalidArgument);
    CHECK_THROWS_AS(project_nonnegative_sum(y.data(), 2, NAN), InvalidArgument);
}

TEST_CASE("nonnegative: least squares reaches its KKT conditions on a small problem",
          "[nonnegative]") {
    // A signed random field: about half the optimum's coefficients are active (0). KKT of
    // min ½cᵀGc − bᵀc, c ≥ 0, Σc = F: with g = Gc − b there is ν such that g_i = ν where
    // c_i > 0 and g_i ≥ ν where c_i = 0. FISTA with restart, 1e-12 tolerance: the
    // conditions hold to 1e-8 of max|b| (the float64 residual left after convergence).
    const auto b4 = bases_of(2, {5, 4, 7, 6});
    const KroneckerGram G = gram_of(b4);
    std::mt19937 rng(1);
    std::normal_distribution<double> N(0.3, 1.0);
    std::vector<double> truth(G.size()), b(G.size()), scratch;
    for (double& v : truth) v = N(rng);
    G.multiply(truth.data(), b.data(), scratch);
    std::vector<double> c = exact_dual(b4, b);
    for (std::size_t i = 0; i < c.size(); ++i) REQUIRE(c[i] == Approx(truth[i]).margin(1e-9));
    const double F = std::accumulate(c.begin(), c.end(), 0.0);
    REQUIRE(F > 0);
    NonnegativeSettings s;
    s.tolerance = 1e-12;
    s.iterations = 100000;
    const NonnegativeReport r = nonnegative_projection(G, b.data(), c.data(), s);
    CHECK(r.converged);
    WARN("least squares: " << r.iterations << " iterations, residual " << r.residual << ", "
                           << r.zero << " of " << c.size() << " zero");
    std::vector<double> g(c.size());
    G.multiply(c.data(), g.data(), scratch);
    double bmax = 0, nu = 0, sum = 0;
    std::size_t support = 0;
    for (std::size_t i = 0; i < c.size(); ++i) {
        bmax = std::max(bmax, std::fabs(b[i]));
        g[i] -= b[i];
        if (c[i] > 0) nu += g[i], ++support;
        sum += c[i];
        REQUIRE(c[i] >= 0.0);
    }
    nu /= double(support);
    double stationarity = 0, dual_feasibility = 0;
    for (std::size_t i = 0; i < c.size(); ++i) {
        if (c[i] > 0)
            stationarity = std::max(stationarity, std::fabs(g[i] - nu));
        else
            dual_feasibility = std::max(dual_feasibility, nu - g[i]);
    }
    CHECK(r.zero > c.size() / 5);
    CHECK(support > c.size() / 5);
    CHECK(stationarity / bmax < 1e-8);
    CHECK(dual_feasibility / bmax < 1e-8);
    CHECK(sum == Approx(F).epsilon(1e-12));
    // The objective can only rise above the unconstrained minimum.
    CHECK(r.objective >= r.objective_exact);
}

TEST_CASE(
    "refinement: the refined basis holds the same function, and restriction is its transpose, p = "
    "0..9",
    "[nonnegative][refinement][hard]") {
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    for (int p = 0; p <= 9; ++p) {
        const UniformBSpline coarse(p, 0.037, -0.11, 9);
        const UniformBSpline fine = refined_basis(coarse);
        REQUIRE(fine.count() == 18u + std::size_t(p));
        CHECK(fine.domain().lo == Approx(coarse.domain().lo).margin(1e-15));  // the same support
        CHECK(fine.domain().hi == Approx(coarse.domain().hi).margin(1e-15));
        std::vector<double> c(9);
        for (double& v : c) v = U(rng);
        std::array<std::size_t, 4> shape = {1, 1, 9, 1};
        const std::vector<double> f = refine_axis(c, shape, 2, p);
        REQUIRE(shape[2] == fine.count());
        const Interval d = coarse.support(0);
        for (int q = 0; q < 200; ++q) {
            const double x = d.lo + (coarse.domain().hi - d.lo) * (q + 0.37) / 200.0;
            double a = 0, b = 0;
            for (std::size_t i = 0; i < 9; ++i) a += c[i] * coarse.value(std::ptrdiff_t(i), x);
            for (std::size_t j = 0; j < fine.count(); ++j)
                b += f[j] * fine.value(std::ptrdiff_t(j), x);
            INFO("p = " << p << ", x = " << x);
            REQUIRE(b == Approx(a).margin(1e-12));
        }
        // ⟨Rᵀx, y⟩ = ⟨x, R y⟩ on a 4-D array along each axis.
        for (int axis = 0; axis < 4; ++axis) {
            std::array<std::size_t, 4> cs = {3, 4, 2, 5};
            const std::size_t nc = 3 * 4 * 2 * 5;
            std::vector<double> x(nc);
            for (double& v : x) v = U(rng);
            std::array<std::size_t, 4> fs = cs;
            const std::vector<double> up = refine_axis(x, fs, axis, p);
            std::vector<double> y(up.size());
            for (double& v : y) v = U(rng);
            std::array<std::size_t, 4> back = fs;
            const std::vector<double> down = restrict_axis(y, back, axis, p);
            REQUIRE(back == cs);
            if (p == 2 && axis == 0) {
                // Bad input is named, never read outside: wrong array size, axis, fine extent.
                std::array<std::size_t, 4> sh = cs;
                CHECK_THROWS_AS(refine_axis(std::vector<double>(nc - 1), sh, 0, p),
                                InvalidArgument);
                CHECK_THROWS_AS(refine_axis(x, sh, 4, p), InvalidArgument);
                std::array<std::size_t, 4> odd = {3, 4, 2, 5};  // 2N + p cannot be 3
                CHECK_THROWS_AS(restrict_axis(std::vector<double>(nc), odd, 0, p), InvalidArgument);
                CHECK(sh == cs);  // untouched by a refused call
            }
            double lhs = 0, rhs = 0;
            for (std::size_t i = 0; i < up.size(); ++i) lhs += up[i] * y[i];
            for (std::size_t i = 0; i < nc; ++i) rhs += x[i] * down[i];
            CHECK(lhs == Approx(rhs).epsilon(1e-12));
        }
    }
}

TEST_CASE(
    "nonnegative: Richardson-Lucy on a sharp edge, degree 3: c >= 0, the exact flux, the "
    "measurements approached",
    "[nonnegative][hard][threads]") {
    // A box 1.3 spacings wide in u (the disk's slanted sheet is 1.6 wide): its exact dual
    // rings, a third of the coefficients negative. RL on the once-refined basis: every
    // coefficient ≥ 0, the exact projection's flux (one final factor), and the measurement
    // residual ‖A·c − b‖/‖b‖ falls with the iterations from the clipped exact dual's.
    const auto b4 = bases_of(3, {10, 6, 8, 6});
    const std::vector<double> b = box_measurements(b4, -0.01, 0.055);
    const std::vector<double> exact = exact_dual(b4, b);
    std::size_t negative = 0;
    double flux = 0;
    for (double v : exact) negative += v < 0, flux += v;
    flux *= 0.05 * 0.05 * 0.02 * 0.02;
    CHECK(negative > exact.size() / 5);
    double previous = 1.0;
    for (int iterations : {0, 5, 40}) {
        NonnegativeSettings s;
        s.iterations = iterations;
        const NonnegativeField f = nonnegative_field(b4, b.data(), exact.data(), s);
        double sum = 0;
        for (double v : f.coefficients) {
            REQUIRE(v >= 0.0);
            sum += v;
        }
        REQUIRE(f.bases[0].count() == 2 * 10 + 3);
        REQUIRE(f.bases[2].count() == 2 * 8 + 3);
        const double h4 = f.bases[0].spacing() * f.bases[1].spacing() * f.bases[2].spacing() *
                          f.bases[3].spacing();
        CHECK(sum * h4 == Approx(flux).epsilon(1e-12));
        CHECK(f.report.negative_exact == negative);
        WARN("RL, " << iterations << " iterations: measurement residual " << f.report.residual
                    << ", flux scale " << f.report.flux_scale);
        if (iterations > 0) CHECK(f.report.residual < 0.8 * previous);
        previous = f.report.residual;
        // After iterations the flux scale is near 1: RL itself keeps Σ(Aᵀ1)·c = Σb. The start
        // (the exact dual clipped at 0) carries the ringing's positive lobes: more flux.
        if (iterations > 0)
            CHECK(f.report.flux_scale == Approx(1.0).epsilon(0.05));
        else
            CHECK(f.report.flux_scale < 1.0);
    }
    CHECK(previous < 0.05);
}

TEST_CASE(
    "nonnegative: the solver gives the same coefficients, bit for bit, run after run and for any "
    "thread count",
    "[nonnegative][threads]") {
    // Every axis operator sums each output in a fixed order whatever the chunking, so a seed-free
    // solver is deterministic: the same file from every run and every --threads.
    const auto b4 = bases_of(2, {9, 6, 8, 7});
    const std::vector<double> b = box_measurements(b4, -0.01, 0.055);
    const std::vector<double> exact = exact_dual(b4, b);
    for (const NonnegativeMethod m :
         {NonnegativeMethod::RichardsonLucy, NonnegativeMethod::LeastSquares,
          NonnegativeMethod::ProjectedGradient}) {
        std::vector<double> first;
        for (int threads : {1, 2, 3, 4, 2}) {
            NonnegativeSettings s;
            s.method = m;
            s.iterations = 12;
            s.max_iterations = 40;
            s.threads = threads;
            const NonnegativeField f = nonnegative_field(b4, b.data(), exact.data(), s);
            INFO(to_string(m) << ", " << threads << " threads");
            if (first.empty())
                first = f.coefficients;
            else
                CHECK(f.coefficients == first);
        }
    }
}

TEST_CASE(
    "nonnegative: both methods on degrees 0..9 give a finite, non-negative field with the flux",
    "[nonnegative][hard]") {
    for (int p = 0; p <= 9; ++p)
        for (NonnegativeMethod m :
             {NonnegativeMethod::RichardsonLucy, NonnegativeMethod::LeastSquares,
              NonnegativeMethod::ProjectedGradient}) {
            const auto b4 = bases_of(p, {std::size_t(p) + 3, 3, std::size_t(p) + 4, 3});
            const std::vector<double> b = box_measurements(b4, -0.02, 0.04);
            const std::vector<double> exact = exact_dual(b4, b);
            double flux = 0;
            for (double v : exact) flux += v;
            NonnegativeSettings s;
            s.method = m;
            s.iterations = 50;
            s.refine[2] = s.refine[3] = (p % 2) == 0;  // both refinements and none on M
            const NonnegativeField f = nonnegative_field(b4, b.data(), exact.data(), s);
            double sum = 0;
            for (double v : f.coefficients) {
                INFO("p = " << p << ", method " << to_string(m));
                REQUIRE(std::isfinite(v));
                REQUIRE(v >= 0.0);
                sum += v;
            }
            const double ratio =
                f.bases[0].spacing() * f.bases[1].spacing() * f.bases[2].spacing() *
                f.bases[3].spacing() /
                (b4[0].spacing() * b4[1].spacing() * b4[2].spacing() * b4[3].spacing());
            INFO("p = " << p << ", method " << to_string(m));
            CHECK(sum * ratio == Approx(flux).epsilon(1e-9));
        }
    // Refused by name: a field without positive flux, bad settings, unknown method names.
    const auto b4 = bases_of(2, {4, 3, 4, 3});
    std::vector<double> b(b4[0].count() * 3 * 4 * 3, -1.0), exact(b.size(), -1.0);
    CHECK_THROWS_AS(nonnegative_field(b4, b.data(), exact.data()), InvalidArgument);
    NonnegativeSettings bad;
    bad.iterations = -1;
    std::fill(exact.begin(), exact.end(), 1.0);
    CHECK_THROWS_AS(nonnegative_field(b4, b.data(), exact.data(), bad), InvalidArgument);
    CHECK_THROWS_WITH(nonnegative_method("fista"), Catch::Contains("'rl'") &&
                                                       Catch::Contains("'pg'") &&
                                                       Catch::Contains("'fista'"));
    CHECK(nonnegative_method(to_string(NonnegativeMethod::ProjectedGradient)) ==
          NonnegativeMethod::ProjectedGradient);
    CHECK_THROWS_AS(nonnegative_weight("l1"), InvalidArgument);
    NonnegativeSettings bad_tolerance;
    bad_tolerance.method = NonnegativeMethod::ProjectedGradient;
    bad_tolerance.tolerance = 0;
    CHECK_THROWS_AS(nonnegative_field(b4, b.data(), exact.data(), bad_tolerance), InvalidArgument);
}

TEST_CASE(
    "nonnegative: the projected gradient converges to its tolerance on a sharp edge (degree 3) and "
    "a disk, c >= 0 with the exact flux, and fits the measurements closer than 20 RL iterations",
    "[nonnegative][pg][hard]") {
    struct Case {
        const char* name;
        std::array<UniformBSpline, 4> bases;
        std::vector<double> b;
    };
    std::vector<Case> cases;
    {
        const auto b4 = bases_of(3, {10, 6, 8, 6});  // the RL test's box: 1.3 spacings wide
        cases.push_back({"sharp edge, degree 3", b4, box_measurements(b4, -0.01, 0.055)});
    }
    {
        const auto b4 = bases_of(2, {9, 9, 6, 6});  // a disk 1.7 spacings across on S
        cases.push_back({"disk, degree 2", b4, disk_measurements(b4, 0.042)});
    }
    for (const Case& c : cases) {
        INFO(c.name);
        const std::vector<double> exact = exact_dual(c.bases, c.b);
        std::size_t negative = 0;
        double flux = 0;
        for (double v : exact) negative += v < 0, flux += v;
        flux *= c.bases[0].spacing() * c.bases[1].spacing() * c.bases[2].spacing() *
                c.bases[3].spacing();
        CHECK(negative > exact.size() / 10);  // the exact dual rings
        NonnegativeSettings rl;
        const NonnegativeField r = nonnegative_field(c.bases, c.b.data(), exact.data(), rl);
        for (const NonnegativeWeight w :
             {NonnegativeWeight::InverseGram, NonnegativeWeight::None}) {
            INFO("weight " << to_string(w));
            NonnegativeSettings s;
            s.method = NonnegativeMethod::ProjectedGradient;
            s.weight = w;
            s.max_iterations = 5000;
            const NonnegativeField f = nonnegative_field(c.bases, c.b.data(), exact.data(), s);
            WARN(c.name << ", weight " << to_string(w) << ": " << f.report.iterations
                        << " iterations, residual " << f.report.residual
                        << ", measurement residual " << f.report.measurement_residual
                        << " (RL 20: " << r.report.measurement_residual << "), flux scale "
                        << f.report.flux_scale);
            CHECK(f.report.method == NonnegativeMethod::ProjectedGradient);
            CHECK(f.report.converged);
            CHECK(f.report.residual <= s.tolerance);
            CHECK(f.report.iterations < s.max_iterations);
            double sum = 0;
            for (double v : f.coefficients) {
                REQUIRE(v >= 0.0);
                sum += v;
            }
            const double h4 = f.bases[0].spacing() * f.bases[1].spacing() * f.bases[2].spacing() *
                              f.bases[3].spacing();
            CHECK(sum * h4 == Approx(flux).epsilon(1e-12));
            CHECK(f.report.negative_exact == negative);
            CHECK(f.report.measurement_residual < r.report.measurement_residual);
        }
    }
}

TEST_CASE("nonnegative: settings out of range are refused whichever method is chosen",
          "[nonnegative][hostile]") {
    // The default RL solver has no tolerance: a NaN one was accepted and recorded (the
    // Python sweep, issue 33). The converters check the settings given even when the
    // projection is off.
    NonnegativeSettings s;
    CHECK_NOTHROW(check_nonnegative_settings(s));
    s.tolerance = NAN;
    CHECK_THROWS_WITH(
        check_nonnegative_settings(s),
        "field 'tolerance': invalid argument: expected a finite value > 0, found nan");
    s = {};
    s.max_iterations = -1;
    CHECK_THROWS_WITH(check_nonnegative_settings(s), Catch::Contains("field 'max_iterations'"));
    s = {};
    s.threads = 100000;
    CHECK_THROWS_WITH(check_nonnegative_settings(s), Catch::Contains("threads"));
}

TEST_CASE("nonnegative: refinement names round-trip for every set of axes, others are refused",
          "[nonnegative][refinement]") {
    // Every one of the 16 sets of axes has one shortest name, which reads back as itself.
    for (int mask = 0; mask < 16; ++mask) {
        const std::array<bool, 4> axes = {(mask & 1) != 0, (mask & 2) != 0, (mask & 4) != 0,
                                          (mask & 8) != 0};
        NonnegativeSettings s;
        set_refinement(s, refinement_name(axes));
        INFO(refinement_name(axes));
        CHECK(s.refine == axes);
    }
    NonnegativeSettings s;
    set_refinement(s, "s+mt");
    CHECK(s.refine == std::array<bool, 4>{{true, true, false, true}});
    CHECK(refinement_name(s) == "s+mt");
    set_refinement(s, "su+sv+ms+mt");
    CHECK(refinement_name(s) == "all");
    set_refinement(s, "m+su");
    CHECK(refinement_name(s) == "su+m");
    for (const char* bad : {"", "+", "s+", "+m", "S", "t", "s,mt", "all+s", "mt+x"}) {
        INFO("'" << bad << "'");
        CHECK_THROWS_AS(set_refinement(s, bad), InvalidArgument);
    }
}

TEST_CASE("nonnegative: the refined axes are the ones asked for, the cap leaves out M's s first",
          "[nonnegative][refinement]") {
    const int p = 2;
    const auto b4 = bases_of(p, {5, 4, 6, 5});
    const std::vector<double> b = box_measurements(b4, -0.02, 0.04);
    const std::vector<double> exact = exact_dual(b4, b);
    NonnegativeSettings s;
    s.iterations = 5;
    set_refinement(s, "s+mt");
    NonnegativeField f = nonnegative_field(b4, b.data(), exact.data(), s);
    CHECK(f.report.refined == std::array<bool, 4>{{true, true, false, true}});
    // A refined axis has 2N + p functions, half the spacing; the others are the coarse ones.
    const std::size_t coarse[4] = {5, 4, 6, 5};
    for (std::size_t a = 0; a < 4; ++a) {
        const bool r = s.refine[a];
        INFO("axis " << a);
        CHECK(f.bases[a].count() == (r ? 2 * coarse[a] + p : coarse[a]));
        CHECK(f.bases[a].spacing() == Approx(b4[a].spacing() * (r ? 0.5 : 1.0)));
    }
    std::size_t n = 1;
    for (const auto& basis : f.bases) n *= basis.count();
    CHECK(f.coefficients.size() == n);
    // All four asked, room for three: s (M's horizontal axis) is the one left out.
    set_refinement(s, "all");
    s.max_coefficients = (2 * 5 + p) * (2 * 4 + p) * 6 * (2 * 5 + p);
    f = nonnegative_field(b4, b.data(), exact.data(), s);
    CHECK(refinement_name(f.report.refined) == "s+mt");
    // Room for S alone: then t goes too, then (room for u only) v.
    s.max_coefficients = (2 * 5 + p) * (2 * 4 + p) * 6 * 5;
    f = nonnegative_field(b4, b.data(), exact.data(), s);
    CHECK(refinement_name(f.report.refined) == "s");
    s.max_coefficients = (2 * 5 + p) * 4 * 6 * 5;
    f = nonnegative_field(b4, b.data(), exact.data(), s);
    CHECK(refinement_name(f.report.refined) == "su");
}
