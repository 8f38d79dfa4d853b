// Tests for nearfield/dual.h: exact and K-tap duals, biorthogonality, separable application.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <vector>

#include "nearfield/bspline.h"
#include "nearfield/dual.h"
#include "nearfield/error.h"
#include "nearfield/gram.h"
#include "nearfield/quadrature.h"

using namespace nearfield;

namespace {

// ⟨Φ*_i, Φ_j⟩ by Gauss-Legendre quadrature, with Φ*_i = Σ_k a_k Φ_k: independent of the
// Gram formula (it only uses basis evaluation). Only Φ_(j−p)…Φ_(j+p) overlap Φ_j, so the
// quadrature runs on a local basis of 2p+1 functions centred at x = 0: at index ~10^4,
// double coordinates alone would add a 1e-12 error that is not the dual's.
double dual_inner_product(int p, double h, const std::vector<double>& a, std::ptrdiff_t j) {
    const UniformBSpline b(p, h, -p * h, 2 * std::size_t(p) + 1);
    const auto& rule = nearfield::gauss_legendre(p + 1);  // exact to degree 2p+1
    const auto s = b.support(p);
    double vals[kMaxDegree + 1];
    double sum = 0.0;
    for (int seg = 0; seg <= p; ++seg) {
        const double lo = s.lo + seg * h;
        for (std::size_t g = 0; g < rule.x.size(); ++g) {
            const double x = lo + 0.5 * h * (1.0 + rule.x[g]);
            const std::ptrdiff_t first = b.nonzero(x, vals);
            double dual = 0.0;
            for (int q = 0; q <= p; ++q) {
                const std::ptrdiff_t k = j - p + first + q;  // global index
                if (k >= 0 && k < std::ptrdiff_t(a.size())) dual += a[std::size_t(k)] * vals[q];
            }
            sum += 0.5 * h * rule.w[g] * dual * b.value(p, x);
        }
    }
    return sum;
}

}  // namespace

TEST_CASE("dual: exact dual is biorthogonal to 1e-12 for p = 1..7, N = 1..10000",
          "[dual][stability]") {
    for (int p = 1; p <= 7; ++p) {
        for (std::size_t n : {1u, 2u, 3u, 8u, 23u, 345u, 10000u}) {
            const double h = 0.0455;
            for (std::size_t i : {std::size_t(0), n / 3, n / 2, n - 1}) {
                const std::vector<double> a = exact_inverse_row(p, h, n, i);
                const std::ptrdiff_t lo = std::max<std::ptrdiff_t>(0, std::ptrdiff_t(i) - 3 * p);
                const std::ptrdiff_t hi =
                    std::min<std::ptrdiff_t>(std::ptrdiff_t(n) - 1, std::ptrdiff_t(i) + 3 * p);
                for (std::ptrdiff_t j = lo; j <= hi; ++j) {
                    const double ip = dual_inner_product(p, h, a, j);
                    const double expect = (std::size_t(j) == i) ? 1.0 : 0.0;
                    INFO("p = " << p << " N = " << n << " i = " << i << " j = " << j);
                    // ⟨Φ*_i, Φ_j⟩ is O(1); the quadrature and the solve each add a few ulps
                    // times the condition number (≤ 687 for p = 7).
                    CHECK(std::fabs(ip - expect) < 1e-12);
                }
            }
        }
    }
}

TEST_CASE("dual: N = 100000 functions stay biorthogonal", "[dual][stability][large]") {
    const std::size_t n = 100000;
    for (int p : {2, 5}) {
        const double h = 0.01638;
        for (std::size_t i : {std::size_t(0), std::size_t(12345), n / 2, n - 1}) {
            const std::vector<double> a = exact_inverse_row(p, h, n, i);
            for (std::ptrdiff_t j = std::ptrdiff_t(i) - 4; j <= std::ptrdiff_t(i) + 4; ++j) {
                if (j < 0 || j >= std::ptrdiff_t(n)) continue;
                const double ip = dual_inner_product(p, h, a, j);
                INFO("p = " << p << " i = " << i << " j = " << j);
                CHECK(std::fabs(ip - (std::size_t(j) == i ? 1.0 : 0.0)) < 1e-12);
            }
        }
    }
}

TEST_CASE("dual: the report's K-tap figures for a constant source, p = 2", "[dual][taps]") {
    // A constant f = 1 measured through Φ_j gives c_j = ∫Φ_j = h; far from the borders the
    // exact coefficients are 1. Error of the truncated dual = |1 − Σ_taps w·h| (report §3.3).
    const std::size_t n = 2001, mid = 1000;
    const double h = 0.0455;
    auto err = [&](int k, bool renorm) {
        TapDual d(2, h, n, k, renorm);
        double s = 0.0;
        for (double w : d.row(mid).weight) s += w * h;
        return std::fabs(1.0 - s);
    };
    // Independent computation quoted in docs/DESIGN.md §2 / the issue: 1.19%, 0.34%, 0.51%,
    // given to 2-3 digits: tolerance ±0.005 percentage points.
    CHECK(err(13, false) * 100 == Approx(1.19).margin(0.005));
    CHECK(err(14, false) * 100 == Approx(0.34).margin(0.005));
    CHECK(err(15, false) * 100 == Approx(0.51).margin(0.005));
    CHECK(err(14, false) < 0.005);  // the report: "below 0.5% with 14 coefficients"
    // Geometric decay: each step of one tap offset (two taps, K odd) multiplies the error by
    // the Gram symbol's root, |z| = 0.4306 for p = 2.
    for (int k = 5; k <= 19; k += 2) {
        const double ratio = err(k + 2, false) / err(k, false);
        INFO("K = " << k << " ratio " << ratio);
        CHECK(ratio == Approx(0.4306).margin(0.01));
    }
    // Renormalised taps and the exact dual are exact on the constant.
    for (int k : {5, 9, 14, 21}) CHECK(err(k, true) < 1e-13);
    std::vector<double> c(n, h);
    ExactDual(2, h, n).apply_blocked(c.data(), 1, 1);
    for (std::size_t i = 100; i < n - 100; ++i) CHECK(std::fabs(c[i] - 1.0) < 1e-12);
}

TEST_CASE("dual: K-tap with K >= N equals the exact dual", "[dual][taps]") {
    for (int p = 1; p <= 5; ++p) {
        const std::size_t n = 31;
        std::vector<double> x(n), y;
        std::mt19937_64 rng(p);
        std::uniform_real_distribution<double> u(-1, 1);
        for (auto& e : x) e = u(rng);
        y = x;
        ExactDual(p, 0.1, n).apply_blocked(x.data(), 1, 1);
        TapDual(p, 0.1, n, int(n), false).apply_blocked(y.data(), 1, 1);
        for (std::size_t i = 0; i < n; ++i)
            CHECK(y[i] == Approx(x[i]).epsilon(1e-12).margin(1e-12));
    }
}

TEST_CASE("dual: windowed tap rows equal the full inverse row, even for p = 9",
          "[dual][taps][stability]") {
    // p = 9 has the slowest decay of G⁻¹ (root ≈ 0.83); the window must still hold it.
    // The row's window ends ~720 functions from either border: the borders' effect there is
    // ~0.83^720 ≈ 1e-58 of the peak, far below the 1e-13 asked (6000 functions cost 6x
    // the time, 44 s under ASan, for the same check).
    for (int p : {2, 9}) {
        const std::size_t n = 1500, mid = 750;
        const std::vector<double> full = exact_inverse_row(p, 1.0, n, mid);
        TapDual d(p, 1.0, n, 60, false);
        double peak = 0;
        for (double v : full) peak = std::max(peak, std::fabs(v));
        const DualRow& r = d.row(mid);
        REQUIRE(r.index.size() == 60);
        for (std::size_t q = 0; q < r.index.size(); ++q) {
            INFO("p = " << p << " tap " << r.index[q]);
            CHECK(std::fabs(r.weight[q] - full[r.index[q]]) < 1e-13 * peak);
        }
        // The largest tap is the diagonal.
        CHECK(r.index[0] == mid);
    }
}

TEST_CASE("dual: separable application along every axis of a 4D array", "[dual][separable]") {
    // c = c0 ⊗ c1 ⊗ c2 ⊗ c3, so the 4D result is the outer product of the 1D results.
    const std::vector<std::size_t> shape = {7, 5, 9, 4};
    const int degrees[4] = {2, 1, 3, 2};
    const double spacings[4] = {0.0455, 0.1, 0.01638, 0.2};
    std::vector<std::vector<double>> vec(4), ref(4);
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(0.5, 1.5);
    for (int a = 0; a < 4; ++a) {
        vec[a].resize(shape[a]);
        for (auto& e : vec[a]) e = u(rng);
        ref[a] = vec[a];
        ExactDual(degrees[a], spacings[a], shape[a]).apply_blocked(ref[a].data(), 1, 1);
    }
    std::vector<double> data(element_count(shape));
    std::size_t idx = 0;
    for (std::size_t i = 0; i < shape[0]; ++i)
        for (std::size_t j = 0; j < shape[1]; ++j)
            for (std::size_t k = 0; k < shape[2]; ++k)
                for (std::size_t l = 0; l < shape[3]; ++l)
                    data[idx++] = vec[0][i] * vec[1][j] * vec[2][k] * vec[3][l];
    for (int a = 0; a < 4; ++a)
        apply_along_axis(ExactDual(degrees[a], spacings[a], shape[a]), data.data(), shape, a);
    idx = 0;
    double worst = 0;
    for (std::size_t i = 0; i < shape[0]; ++i)
        for (std::size_t j = 0; j < shape[1]; ++j)
            for (std::size_t k = 0; k < shape[2]; ++k)
                for (std::size_t l = 0; l < shape[3]; ++l) {
                    const double e = ref[0][i] * ref[1][j] * ref[2][k] * ref[3][l];
                    worst = std::max(worst, std::fabs(data[idx++] - e) / std::fabs(e));
                }
    CHECK(worst < 1e-12);
    // Same for a 2D array with the tap dual: blocked (inner > 1) and line paths agree.
    const std::vector<std::size_t> s2 = {23, 15};
    std::vector<double> a2(23 * 15), b2;
    for (auto& e : a2) e = u(rng);
    b2 = a2;
    TapDual t(2, 0.0455, 23, 9, true);
    apply_along_axis(t, a2.data(), s2, 0);
    for (std::size_t col = 0; col < 15; ++col) {
        std::vector<double> line(23);
        for (std::size_t r = 0; r < 23; ++r) line[r] = b2[r * 15 + col];
        t.apply_blocked(line.data(), 1, 1);
        for (std::size_t r = 0; r < 23; ++r)
            CHECK(a2[r * 15 + col] == Approx(line[r]).epsilon(1e-14));
    }
}

TEST_CASE("dual: wrong sizes and descriptions are rejected", "[dual]") {
    std::vector<double> d(12);
    CHECK_THROWS_AS(apply_along_axis(ExactDual(2, 1.0, 5), d.data(), {3, 4}, 1), InvalidArgument);
    CHECK_THROWS_AS(apply_along_axis(ExactDual(2, 1.0, 4), d.data(), {3, 4}, 2), InvalidArgument);
    CHECK_THROWS_WITH(make_dual("tap=4", 2, 1.0, 5), Catch::Contains("'tap=4'"));
    CHECK_THROWS_AS(make_dual("taps=0", 2, 1.0, 5), InvalidArgument);
    CHECK_THROWS_AS(make_dual("taps=x", 2, 1.0, 5), InvalidArgument);
    CHECK(make_dual("taps=14", 2, 1.0, 50)->description() == "taps=14");
    CHECK(make_dual("taps=9,renormalised", 2, 1.0, 50)->description() == "taps=9,renormalised");
    CHECK(make_dual("exact", 2, 1.0, 50)->description() == "exact");
}
