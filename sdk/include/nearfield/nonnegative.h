#pragma once
/// \file nonnegative.h
/// The non-negative projection (docs/NONNEGATIVE.md): coefficients c ≥ 0 of the tensor
/// B-spline basis that are as close to the measured light field as the constraint allows,
///
///     minimise  ½·cᵀGc − bᵀc   subject to  c ≥ 0  and  Σc = Σ G⁻¹b,
///
/// with b the inner products of the measurements with the primary basis (what the
/// converter and the ray projection compute before the dual) and G = G_u ⊗ G_v ⊗ G_s ⊗ G_t
/// the Kronecker product of the banded 1-D Gram matrices. Without constraints the minimum
/// is the exact dual G⁻¹b (the L² projection); with c ≥ 0 the light field is non-negative
/// everywhere, since the B-splines are. The equality keeps the flux (Σc·h⁴) equal to the
/// exact projection's: without it the constrained optimum gains flux, because clipping the
/// negative lobes leaves G·c ≥ b on the active set.
///
/// Solved by accelerated projected gradient (FISTA, Beck & Teboulle 2009) with the
/// gradient-based adaptive restart of O'Donoghue & Candès (2015), step 1/λ_max(G),
/// started from the exact dual projected onto the feasible set. The projection onto
/// {c ≥ 0, Σc = F} is c_i = max(y_i − τ, 0) with τ found by Newton's method on the
/// piecewise-linear Σ max(y_i − τ, 0) = F (monotone from the left, exact in a few passes).

#include <array>
#include <cstddef>
#include <functional>
#include <vector>

#include "nearfield/banded_cholesky.h"

namespace nearfield {

/// The Gram matrix of a 4-D tensor basis, G = G_0 ⊗ G_1 ⊗ G_2 ⊗ G_3, applied without
/// forming it: one banded multiply along each axis of a row-major [n0][n1][n2][n3] array.
class KroneckerGram {
public:
    /// Throws InvalidArgument when a factor's order differs from its axis extent.
    KroneckerGram(std::array<SymmetricBandMatrix<double>, 4> factors, std::array<std::size_t, 4> shape,
                  int threads = 0);
    std::size_t size() const noexcept { return m_size; }
    const std::array<std::size_t, 4>& shape() const noexcept { return m_shape; }
    /// y = G·x (both of size()); `scratch` is resized to size() and used as work space.
    void multiply(const double* x, double* y, std::vector<double>& scratch) const;
    /// λ_max(G) = Π λ_max(G_a), each by power iteration on the 1-D factor (relative
    /// accuracy 1e-10; the B-spline Gram matrices have non-negative entries, so the
    /// Perron vector is positive and the iteration converges from the all-ones vector).
    double largest_eigenvalue() const;

private:
    std::array<SymmetricBandMatrix<double>, 4> m_factors;
    std::array<std::size_t, 4> m_shape;
    std::size_t m_size;
    int m_threads;
};

struct NonnegativeSettings {
    /// Stop when the relative projected-gradient residual ‖c − P(c − ∇f/λ_max)‖₂ / ‖c‖₂
    /// falls to this (the size of one full gradient step, relative to the solution).
    double tolerance = 1e-4;
    int max_iterations = 1000;  ///< stop here even if the tolerance is not reached
    bool keep_flux = true;      ///< the equality Σc = Σ G⁻¹b (else c ≥ 0 alone)
    /// Called every few iterations and at the end with (iteration, residual); may throw
    /// to stop the solve (the exception propagates, nothing is written).
    std::function<void(int, double)> on_progress;
};

struct NonnegativeReport {
    int iterations = 0;
    double residual = 0;          ///< the relative residual of the returned solution
    bool converged = false;       ///< residual ≤ tolerance
    double objective = 0;         ///< ½cᵀGc − bᵀc at the solution
    double objective_exact = 0;   ///< the same at the exact dual (the unconstrained minimum)
    double distance_l2 = 0;       ///< ‖Σ(c − c_exact)Φ‖_L² / ‖Σ c_exact Φ‖_L²
    double min_exact = 0;         ///< the exact dual's smallest coefficient
    std::size_t negative_exact = 0;  ///< the exact dual's negative coefficients
    std::size_t zero = 0;         ///< coefficients of the solution that are 0 (the active set)
    double seconds = 0;
};

/// Solve the problem above for one channel. `b`: the inner products (size g.size());
/// `c`: on entry the exact dual G⁻¹b, on return the non-negative solution. Throws
/// InvalidArgument when keep_flux is set and Σ G⁻¹b ≤ 0 (no non-negative field has that
/// flux) or the settings are out of range.
NonnegativeReport nonnegative_projection(const KroneckerGram& g, const double* b, double* c,
                                         const NonnegativeSettings& settings = {});

/// The Euclidean projection of y (n values) onto {x ≥ 0, Σx = total}, in place; returns the
/// threshold τ with x_i = max(y_i − τ, 0). Throws InvalidArgument unless total > 0, finite.
double project_nonnegative_sum(double* y, std::size_t n, double total);

}  // namespace nearfield
