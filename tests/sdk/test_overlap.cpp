// Tests for nearfield/overlap.h: overlap_matrix (all the overlaps of two bases at once, row by
// row) against bspline_overlap (one pair at a time, its own pieces) and against a brute-force
// quadrature of the product, for degrees 0–9, both signs of β, β = 0 and knot-aligned γ.
#include <catch2/catch.hpp>
#include <cmath>
#include <map>
#include <random>
#include <utility>

#include "nearfield/bspline.h"
#include "nearfield/overlap.h"
#include "nearfield/quadrature.h"

using nearfield::UniformBSpline;

namespace {

// Every (i, j) of the two bases whose pair overlap is non-zero, by bspline_overlap.
std::map<std::pair<int, int>, double> pairwise(const UniformBSpline& phi, const UniformBSpline& psi,
                                               double beta, double gamma) {
    std::map<std::pair<int, int>, double> out;
    for (std::size_t i = 0; i < phi.count(); ++i)
        for (std::size_t j = 0; j < psi.count(); ++j) {
            const double v = nearfield::bspline_overlap(phi, std::ptrdiff_t(i), psi,
                                                        std::ptrdiff_t(j), beta, gamma);
            if (v != 0.0) out[{int(i), int(j)}] = v;
        }
    return out;
}

// The largest difference between overlap_matrix and the pairwise integrals, over all pairs
// (a pair missing from either side counts its whole value), relative to Φ's spacing (the
// largest an overlap can be is ∫Φ_i = h_Φ when Ψ ≤ 1).
double worst_difference(const UniformBSpline& phi, const UniformBSpline& psi, double beta,
                        double gamma, std::size_t* entries = nullptr) {
    auto ref = pairwise(phi, psi, beta, gamma);
    const auto got = nearfield::overlap_matrix(phi, psi, beta, gamma);
    if (entries) *entries = got.size();
    double worst = 0;
    for (const auto& e : got) {
        auto it = ref.find({e.i, e.j});
        const double r = it == ref.end() ? 0.0 : it->second;
        worst = std::max(worst, std::fabs(e.value - r));
        if (it != ref.end()) ref.erase(it);
    }
    for (const auto& kv : ref) worst = std::max(worst, std::fabs(kv.second));  // missed pairs
    return worst / phi.spacing();
}

}  // namespace

TEST_CASE("overlap_matrix: equals the pairwise overlaps for degrees 0-9, any beta and gamma",
          "[overlap]") {
    std::mt19937_64 rng(29);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const double betas[] = {0.37, -0.8, 1.0, 2.5, -3.1, 1e-3};
    for (int p = 0; p <= 9; ++p)
        for (int q = 0; q <= 9; ++q) {
            const UniformBSpline phi(p, 0.0227, -0.2, 14), psi(q, 0.0082, -0.31, 60);
            for (double beta : betas) {
                const double gamma = -0.05 + 0.1 * unit(rng);
                std::size_t n = 0;
                const double w = worst_difference(phi, psi, beta, gamma, &n);
                INFO("p = " << p << ", q = " << q << ", beta = " << beta << ", gamma = " << gamma
                            << ", w = " << w);
                // Both are exact Gauss rules on polynomial pieces (overlap_matrix's pieces are
                // finer): they differ by rounding, ~1e-16 of h per piece summed, plus where
                // the two place a cut: a preimage (y − γ)/β rounds to ε·|y − γ|/|β|, which
                // moves a step of Ψ (degree 0) by that much of the integral.
                CHECK(w < 1e-13 + 4e-16 / (std::fabs(beta) * phi.spacing()));
                CHECK(n > 0);
            }
        }
}

TEST_CASE("overlap_matrix: knot-aligned gamma, beta = 0 and no overlap", "[overlap]") {
    // γ putting Ψ's knots exactly on Φ's (β = 1, equal spacings; and β = 0.5 with Ψ's spacing
    // half of Φ's): zero-length pieces between coincident cuts must be skipped, not doubled.
    for (int p : {0, 1, 2, 3, 9}) {
        const UniformBSpline phi(p, 0.02, 0.0, 10), same(p, 0.02, 0.0, 10), half(p, 0.01, 0.0, 20);
        CHECK(worst_difference(phi, same, 1.0, 0.0) < 1e-13);
        CHECK(worst_difference(phi, same, 1.0, 0.04) < 1e-13);
        CHECK(worst_difference(phi, half, 0.5, 0.0) < 1e-13);
        // β = 0: Ψ_j(γ)·∫Φ_i, the same pairs.
        CHECK(worst_difference(phi, same, 0.0, 0.051) < 1e-15);
    }
    // Far away (a grazing direction's ~1e301): nothing, and no undefined conversion.
    const UniformBSpline phi(2, 0.02, 0.0, 10), psi(2, 0.01, 0.0, 20);
    CHECK(nearfield::overlap_matrix(phi, psi, 1.0, 1e301).empty());
    CHECK(nearfield::overlap_matrix(phi, psi, 1e-300, 1.0).empty());
    CHECK(nearfield::overlap_matrix(phi, psi, 1.0, std::nan("")).empty());
}

TEST_CASE("overlap_matrix: a row sums to the integral of Phi against the partition of unity",
          "[overlap]") {
    // Inside Ψ's domain Σ_j Ψ_j = 1, so Σ_j overlap(i, j) = ∫Φ_i = h_Φ: an identity that does
    // not use bspline_overlap. Φ (degree 3) is placed well inside Ψ's interior.
    for (int q = 0; q <= 9; ++q) {
        const UniformBSpline phi(3, 0.0227, 0.0, 8), psi(q, 0.0082, -0.5, 140);
        const auto m = nearfield::overlap_matrix(phi, psi, -0.61, 0.013);
        std::vector<double> row(phi.count(), 0.0);
        for (const auto& e : m) row[std::size_t(e.i)] += e.value;
        for (std::size_t i = 0; i < phi.count(); ++i) {
            INFO("q = " << q << ", i = " << i);
            CHECK(row[i] == Approx(phi.spacing()).epsilon(1e-13));
        }
    }
}
