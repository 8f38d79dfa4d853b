#pragma once
/// \file quadrature.h
/// Gauss–Legendre rules: n nodes and weights on [−1, 1], exact for polynomials of degree
/// ≤ 2n − 1 — the B-spline pieces, their products, and smooth emitter integrals.

#include <vector>

namespace nearfield {

struct GaussRule {
    std::vector<double> x, w;  ///< nodes in (−1, 1), ascending; weights summing to 2
};

/// The n-point rule (n ≥ 1), computed by Newton iteration on P_n; cached up to n = 128.
const GaussRule& gauss_legendre(int n);

}  // namespace nearfield
