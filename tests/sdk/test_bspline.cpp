// Tests for nearfield/bspline.h: the uniform B-spline basis of degree 0…9.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <vector>

#include "nearfield/bspline.h"
#include "nearfield/error.h"
#include "nearfield/quadrature.h"

using nearfield::UniformBSpline;

TEST_CASE("bspline: partition of unity and range [0,1] for p = 0..9", "[bspline]") {
    for (int p = 0; p <= 9; ++p) {
        const std::size_t n = 40;
        UniformBSpline b(p, 0.0455, -0.3, n);
        // Interior: every x covered by p+1 functions of the basis.
        const double lo = b.centre(std::size_t(p) + 1), hi = b.centre(n - std::size_t(p) - 2);
        std::mt19937_64 rng(p);
        std::uniform_real_distribution<double> u(lo, hi);
        double worst = 0.0;
        for (int s = 0; s < 2000; ++s) {
            const double x = u(rng);
            double sum = 0.0;
            for (std::size_t i = 0; i < n; ++i) {
                const double v = b.value(std::ptrdiff_t(i), x);
                REQUIRE(v >= 0.0);
                REQUIRE(v <= 1.0);
                sum += v;
            }
            worst = std::max(worst, std::fabs(sum - 1.0));
        }
        // Positive recurrence: error is a few ulps of 1, independent of the degree.
        INFO("p = " << p);
        CHECK(worst < 1e-14);
    }
}

TEST_CASE("bspline: nonzero() agrees with value() and covers the support", "[bspline]") {
    for (int p = 0; p <= 9; ++p) {
        UniformBSpline b(p, 0.7, 1.3, 12);
        double vals[10];
        for (double x = -8.0; x < 14.0; x += 0.0371) {
            const std::ptrdiff_t first = b.nonzero(x, vals);
            for (std::ptrdiff_t i = -3; i < 15; ++i) {
                const double expect = (i >= 0 && i < 12) ? b.value(i, x) : 0.0;
                const std::ptrdiff_t q = i - first;
                const double got = (q >= 0 && q <= p) ? vals[q] : 0.0;
                INFO("p = " << p << " x = " << x << " i = " << i);
                REQUIRE(got == Approx(expect).margin(1e-15));
            }
        }
    }
}

TEST_CASE("bspline: integral of each function equals the spacing for p = 0..9", "[bspline]") {
    for (int p = 0; p <= 9; ++p) {
        UniformBSpline b(p, 0.01638, 0.2, 5);
        const auto s = b.support(2);
        // Exact antiderivative: only round-off remains, relative 1e-14.
        CHECK(b.integral(2, s.lo - 1.0, s.hi + 1.0) == Approx(0.01638).epsilon(1e-14));
        CHECK(b.integral(2, s.lo, b.centre(2)) == Approx(0.5 * 0.01638).epsilon(1e-13));
        // Against Gauss-Legendre quadrature on knot-aligned pieces: 6 points are exact for
        // the polynomial pieces of degree ≤ 9, so only round-off separates the two.
        const auto& rule = nearfield::gauss_legendre(6);
        const double a = s.lo + 0.3 * b.spacing(), c = s.hi - 0.45 * b.spacing();
        std::vector<double> cuts = {a};
        for (double k = s.lo + b.spacing(); k < c - 1e-15; k += b.spacing())
            if (k > a) cuts.push_back(k);
        cuts.push_back(c);
        double quad = 0.0;
        for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
            const double x0 = cuts[k], x1 = cuts[k + 1];
            for (std::size_t g = 0; g < rule.x.size(); ++g)
                quad += 0.5 * (x1 - x0) * rule.w[g] *
                        b.value(2, 0.5 * (x0 + x1) + 0.5 * (x1 - x0) * rule.x[g]);
        }
        INFO("p = " << p);
        CHECK(b.integral(2, a, c) == Approx(quad).epsilon(1e-12));
    }
}

TEST_CASE("bspline: derivatives match central finite differences for p = 0..9", "[bspline]") {
    for (int p = 0; p <= 9; ++p) {
        UniformBSpline b(p, 0.5, 0.0, 3);
        for (int order = 1; order <= std::min(p, 3); ++order) {
            const double eps = 1e-4;
            for (double x = -2.2; x < 2.2; x += 0.173) {
                // Stay away from knots where the order-th derivative jumps (order ≥ p).
                const double y = x / 0.5 + 0.5 * (p + 1);
                if (std::fabs(y - std::round(y)) < 0.01) continue;
                const double fd =
                    (b.derivative(1, x + eps, order - 1) - b.derivative(1, x - eps, order - 1)) /
                    (2 * eps);
                INFO("p = " << p << " order = " << order << " x = " << x);
                // Central difference error is O(eps²·f''') ~ 1e-8 relative for h = 0.5.
                CHECK(b.derivative(1, x, order) == Approx(fd).epsilon(1e-5).margin(1e-6));
            }
        }
        CHECK(b.derivative(1, 0.1, p + 1) == 0.0);
    }
}

TEST_CASE("bspline: known values of the cardinal B-splines", "[bspline]") {
    // Centred quadratic: B2(0) = 3/4, B2(±1/2) = 1/2, B2(±1) = 1/8.
    CHECK(nearfield::cardinal_bspline(2, 0.0) == Approx(0.75).epsilon(1e-15));
    CHECK(nearfield::cardinal_bspline(2, 0.5) == Approx(0.5).epsilon(1e-15));
    CHECK(nearfield::cardinal_bspline(2, 1.0) == Approx(0.125).epsilon(1e-15));
    CHECK(nearfield::cardinal_bspline(2, 1.5) == 0.0);
    // Centred cubic: B3(0) = 2/3, B3(1) = 1/6. Quintic: B5(0)=11/20, B5(1)=13/60, B5(2)=1/120.
    CHECK(nearfield::cardinal_bspline(3, 0.0) == Approx(2.0 / 3.0).epsilon(1e-15));
    CHECK(nearfield::cardinal_bspline(3, 1.0) == Approx(1.0 / 6.0).epsilon(1e-15));
    CHECK(nearfield::cardinal_bspline(5, 0.0) == Approx(11.0 / 20.0).epsilon(1e-15));
    CHECK(nearfield::cardinal_bspline(5, 1.0) == Approx(13.0 / 60.0).epsilon(1e-15));
    CHECK(nearfield::cardinal_bspline(5, 2.0) == Approx(1.0 / 120.0).epsilon(1e-14));
    // Degree 0 is the box [-1/2, 1/2).
    CHECK(nearfield::cardinal_bspline(0, -0.5) == 1.0);
    CHECK(nearfield::cardinal_bspline(0, 0.5) == 0.0);
}

TEST_CASE("bspline: invalid parameters throw InvalidArgument", "[bspline]") {
    CHECK_THROWS_AS(UniformBSpline(10, 1.0, 0.0, 3), nearfield::InvalidArgument);
    CHECK_THROWS_AS(UniformBSpline(-1, 1.0, 0.0, 3), nearfield::InvalidArgument);
    CHECK_THROWS_AS(UniformBSpline(2, 0.0, 0.0, 3), nearfield::InvalidArgument);
    CHECK_THROWS_AS(UniformBSpline(2, NAN, 0.0, 3), nearfield::InvalidArgument);
    CHECK_THROWS_AS(UniformBSpline(2, 1.0, INFINITY, 3), nearfield::InvalidArgument);
    CHECK_THROWS_AS(UniformBSpline(2, 1.0, 0.0, 0), nearfield::InvalidArgument);
    CHECK_THROWS_WITH(UniformBSpline(12, 1.0, 0.0, 3), Catch::Contains("degree"));
}

TEST_CASE("bspline: NaN and Inf inputs give zero, never NaN", "[bspline][hard]") {
    UniformBSpline b(3, 0.1, 0.0, 8);
    double vals[4];
    CHECK(b.value(2, NAN) == 0.0);
    CHECK(b.value(2, INFINITY) == 0.0);
    CHECK(b.value(2, -INFINITY) == 0.0);
    b.nonzero(NAN, vals);
    for (double v : vals) CHECK(v == 0.0);
    CHECK(b.integral(2, -INFINITY, INFINITY) == Approx(0.1).epsilon(1e-14));
}

TEST_CASE("bspline: values on knots are continuous (C^(p-1))", "[bspline][hard]") {
    for (int p = 1; p <= 9; ++p) {
        UniformBSpline b(p, 1.0, 0.0, 1);
        const auto s = b.support(0);
        for (double k = s.lo; k <= s.hi; k += 1.0)
            for (int order = 0; order <= p - 1; ++order) {
                const double l = b.derivative(0, k - 1e-9, order);
                const double r = b.derivative(0, k + 1e-9, order);
                INFO("p = " << p << " knot " << k << " order " << order);
                // The next derivative is bounded by 2^order-ish, so a 2e-9 step moves ≤ 1e-7.
                CHECK(std::fabs(l - r) < 1e-6);
            }
    }
}

namespace {

// Kolmogorov–Smirnov statistic of samples against a cdf.
template <typename Cdf>
double ks_statistic(std::vector<double> xs, Cdf cdf) {
    std::sort(xs.begin(), xs.end());
    const double n = double(xs.size());
    double d = 0.0;
    for (std::size_t i = 0; i < xs.size(); ++i) {
        const double f = cdf(xs[i]);
        d = std::max({d, f - i / n, (i + 1) / n - f});
    }
    return d;
}

}  // namespace

TEST_CASE("bspline: sampler passes Kolmogorov-Smirnov at 1e-3 for p = 1..5",
          "[bspline][sampling]") {
    // Critical value of the KS statistic at significance α = 1e-3: sqrt(-ln(α/2)/2)/sqrt(n)
    // = 1.9495/sqrt(n) (asymptotic Kolmogorov distribution).
    const std::size_t n = 200000;
    const double critical = std::sqrt(-std::log(0.5e-3) / 2.0) / std::sqrt(double(n));
    for (int p = 1; p <= 5; ++p) {
        UniformBSpline b(p, 0.0455, 0.1, 10);
        std::mt19937_64 rng(1234 + p);
        std::uniform_real_distribution<double> u(0.0, 1.0);
        std::vector<double> xs(n);
        double us[10];
        for (auto& x : xs) {
            for (int j = 0; j <= p; ++j) us[j] = u(rng);
            x = b.sample(4, us);
        }
        const double d = ks_statistic(xs, [&](double x) { return b.cdf(4, x); });
        INFO("p = " << p << " D = " << d << " critical = " << critical);
        CHECK(d < critical);
        // pdf integrates to 1 and equals value/h.
        CHECK(b.pdf(4, b.centre(4)) == Approx(b.value(4, b.centre(4)) / 0.0455));
    }
}

TEST_CASE("bspline: the KS test rejects a wrong sampler (the test can fail)",
          "[bspline][sampling]") {
    // Samples of degree 2 tested against the degree-3 cdf must be rejected.
    const std::size_t n = 200000;
    const double critical = std::sqrt(-std::log(0.5e-3) / 2.0) / std::sqrt(double(n));
    UniformBSpline b2(2, 1.0, 0.0, 3), b3(3, 1.0, 0.0, 3);
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<double> xs(n);
    double us[4];
    for (auto& x : xs) {
        for (int j = 0; j < 3; ++j) us[j] = u(rng);
        x = b2.sample(1, us);
    }
    CHECK(ks_statistic(xs, [&](double x) { return b3.cdf(1, x); }) > critical);
}
