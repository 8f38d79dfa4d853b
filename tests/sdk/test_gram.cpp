// Tests for nearfield/gram.h and nearfield/banded_cholesky.h.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <vector>

#include "nearfield/banded_cholesky.h"
#include "nearfield/bspline.h"
#include "nearfield/error.h"
#include "nearfield/gram.h"
#include "nearfield/quadrature.h"

using namespace nearfield;

TEST_CASE("gram: entries equal Gauss-Legendre inner products for p = 0..9", "[gram]") {
    for (int p = 0; p <= 9; ++p) {
        const double h = 0.0455;
        UniformBSpline b(p, h, 0.0, 2 * std::size_t(p) + 3);
        const auto& rule = nearfield::gauss_legendre(p + 2);  // exact to degree 2p+3
        const std::vector<double> e = gram_entries(p, h);
        const std::ptrdiff_t i = p + 1;
        for (int k = 0; k <= p + 1; ++k) {
            // ⟨Φ_i, Φ_(i+k)⟩ by quadrature over the knot intervals of Φ_i's support.
            const auto s = b.support(i);
            double q = 0.0;
            for (int seg = 0; seg <= p; ++seg) {
                const double a = s.lo + seg * h, c = a + h;
                for (std::size_t g = 0; g < rule.x.size(); ++g) {
                    const double x = 0.5 * (a + c) + 0.5 * h * rule.x[g];
                    q += 0.5 * h * rule.w[g] * b.value(i, x) * b.value(i + k, x);
                }
            }
            const double expect = k <= p ? e[std::size_t(k)] : 0.0;
            INFO("p = " << p << " offset " << k);
            CHECK(q == Approx(expect).epsilon(1e-13).margin(1e-17));
        }
    }
}

TEST_CASE("gram: condition number grows about 2.5x per degree, as docs/DESIGN.md §8 states",
          "[gram][stability]") {
    // Published growth (docs/DESIGN.md §8): 1, 3, 7.5, 18.5, 45.7, 113, 278, 687, 1695, 4182 for
    // p = 0..9, given to 3-4 significant digits, hence the 0.3% tolerance.
    const double known[10] = {1, 3, 7.5, 18.5, 45.7, 113, 278, 687, 1695, 4182};
    for (int p = 0; p <= 9; ++p) {
        INFO("p = " << p);
        CHECK(gram_condition_limit(p) == Approx(known[p]).epsilon(3e-3));
        if (p > 1) {
            const double growth = gram_condition_limit(p) / gram_condition_limit(p - 1);
            CHECK(growth > 2.3);
            CHECK(growth < 2.7);
        }
    }
}

TEST_CASE("gram: a finite matrix's condition number approaches the limit from below",
          "[gram][stability]") {
    // Power iteration on G and on G⁻¹ (through the Cholesky solve) for N = 400.
    for (int p = 1; p <= 9; ++p) {
        const std::size_t n = 400;
        auto g = gram_matrix(p, 1.0, n);
        BandedCholesky<double> chol(g);
        std::vector<double> x(n), y(n);
        std::mt19937_64 rng(p);
        std::normal_distribution<double> nd;
        auto norm = [](std::vector<double>& v) {
            double s = 0;
            for (double e : v) s += e * e;
            s = std::sqrt(s);
            for (double& e : v) e /= s;
            return s;
        };
        for (auto& e : x) e = nd(rng);
        norm(x);
        double lmax = 0;
        for (int it = 0; it < 3000; ++it) {
            g.multiply(x.data(), y.data());
            lmax = norm(y);
            x.swap(y);
        }
        for (auto& e : x) e = nd(rng);
        norm(x);
        double inv_lmin = 0;
        for (int it = 0; it < 3000; ++it) {
            chol.solve(x.data());
            inv_lmin = norm(x);
        }
        const double cond = lmax * inv_lmin;
        INFO("p = " << p << " cond(N=400) = " << cond << " limit " << gram_condition_limit(p));
        CHECK(cond <= gram_condition_limit(p) * (1 + 1e-9));
        CHECK(cond >= 0.97 * gram_condition_limit(p));
    }
}

TEST_CASE("banded cholesky: solve residual below 1e-13 relative for p <= 7", "[gram][stability]") {
    for (int p = 0; p <= 9; ++p) {
        for (std::size_t n : {1u, 2u, 5u, 23u, 345u, 10000u}) {
            auto g = gram_matrix(p, 0.01638, n);
            BandedCholesky<double> chol(g);
            std::vector<double> b(n), x, r(n);
            std::mt19937_64 rng(n + p);
            std::uniform_real_distribution<double> u(-1, 1);
            for (auto& e : b) e = u(rng);
            x = b;
            chol.solve(x.data());
            g.multiply(x.data(), r.data());
            double num = 0, den = 0;
            for (std::size_t i = 0; i < n; ++i) {
                num = std::max(num, std::fabs(r[i] - b[i]));
                den = std::max(den, std::fabs(b[i]));
            }
            INFO("p = " << p << " N = " << n << " residual " << num / den);
            // Backward stability: residual ~ cond·eps at worst; 1e-13 holds for p ≤ 7
            // (cond ≤ 687), and 1e-12 above.
            CHECK(num / den < (p <= 7 ? 1e-13 : 1e-12));
        }
    }
}

TEST_CASE("banded cholesky: strided and blocked solves equal the contiguous one", "[gram]") {
    const std::size_t n = 57, inner = 5;
    BandedCholesky<double> chol(gram_matrix(3, 0.2, n));
    std::vector<double> data(2 * n * inner);
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-1, 1);
    for (auto& e : data) e = u(rng);
    std::vector<double> blocked = data, strided = data;
    chol.solve_blocked(blocked.data(), 2, inner);
    for (std::size_t o = 0; o < 2; ++o)
        for (std::size_t c = 0; c < inner; ++c)
            chol.solve(strided.data() + o * n * inner + c, std::ptrdiff_t(inner));
    for (std::size_t i = 0; i < data.size(); ++i)
        CHECK(blocked[i] == Approx(strided[i]).epsilon(1e-14));
}

TEST_CASE("banded cholesky: an indefinite matrix is rejected, not factored", "[gram]") {
    SymmetricBandMatrix<double> g;
    g.n = 3;
    g.bandwidth = 1;
    g.band = {1.0, 0.0, 1.0, 2.0, 1.0, 2.0};  // [[1,2,0],[2,1,2],[0,2,1]]: indefinite
    CHECK_THROWS_WITH(BandedCholesky<double>(g), Catch::Contains("not positive definite"));
    g.band = {NAN, 0.0, 1.0, 0.1, 1.0, 0.1};
    CHECK_THROWS_AS(BandedCholesky<double>(g), nearfield::Error);
}

TEST_CASE("quadrature: Gauss-Legendre rules integrate polynomials of degree 2n-1 exactly",
          "[quadrature]") {
    for (int n : {1, 2, 3, 6, 24, 96}) {
        const auto& r = nearfield::gauss_legendre(n);
        REQUIRE(r.x.size() == std::size_t(n));
        for (int deg = 0; deg <= 2 * n - 1 && deg <= 40; ++deg) {
            double q = 0;
            for (std::size_t i = 0; i < r.x.size(); ++i) q += r.w[i] * std::pow(r.x[i], deg);
            const double exact = deg % 2 ? 0.0 : 2.0 / (deg + 1);
            INFO("n = " << n << " degree " << deg);
            CHECK(q == Approx(exact).margin(1e-14));
        }
    }
    CHECK_THROWS_AS(nearfield::gauss_legendre(0), nearfield::InvalidArgument);
}
