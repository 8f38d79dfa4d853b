#pragma once
/// \file refinement.h
/// Dyadic refinement of a uniform B-spline basis: halving the knot spacing gives a basis
/// whose span contains the coarse one exactly (two-scale relation, Lane & Riesenfeld 1980):
///
///     B_p(x) = Σ_{k=0}^{p+1} 2^(−p)·C(p+1, k) · B_p(2x − k + (p+1)/2)
///
/// for the centred cardinal B-spline B_p. Coarse function i (centre o + i·h) is then the
/// combination of fine functions j = 2i + k of the basis with spacing h/2 and origin
/// o − (p+1)·h/4: N coarse functions refine into 2N + p fine ones over the same support.
/// The non-negative projection represents a light field on such a refined basis.

#include <array>
#include <cstddef>
#include <vector>

#include "nearfield/bspline.h"

namespace nearfield {

/// The basis with half the spacing whose span contains `coarse`'s.
UniformBSpline refined_basis(const UniformBSpline& coarse);

/// The two-scale weights 2^(−p)·C(p+1, k), k = 0…p+1 (they sum to 2).
std::vector<double> refinement_weights(int degree);

/// Along axis `axis` of a row-major 4-D array of shape `shape` (updated to the fine shape):
/// the fine coefficients of the same function, fine_j = Σ_i w_(j−2i)·coarse_i (Rᵀ·c).
std::vector<double> refine_axis(const std::vector<double>& coarse,
                                std::array<std::size_t, 4>& shape, int axis, int degree);

/// The transpose (R·x): coarse_i = Σ_k w_k·fine_(2i+k); maps the fine axis of 2N + p back
/// to N. Inner products with the fine basis become inner products with the coarse one.
std::vector<double> restrict_axis(const std::vector<double>& fine,
                                  std::array<std::size_t, 4>& shape, int axis, int degree);

}  // namespace nearfield
