#pragma once
/// \file overlap.h
/// Exact integrals ∫ Φ_i(u) Ψ_j(β·u + γ) du of two uniform B-splines (possibly of
/// different degree and spacing) under an affine change of variable. They turn wall
/// irradiance and far-field intensity of a planar light field into separable sums over
/// coefficients, with no sampling error (Gauss–Legendre on every polynomial piece).

#include <cstddef>
#include <vector>

#include "nearfield/bspline.h"

namespace nearfield {

/// ∫ Φ_i(u) Ψ_j(β u + γ) du (units: the length unit of u); β = 0 gives Ψ_j(γ)·∫Φ_i.
double bspline_overlap(const UniformBSpline& phi, std::ptrdiff_t i, const UniformBSpline& psi,
                       std::ptrdiff_t j, double beta, double gamma);

/// All non-zero overlaps for i in 0…phi.count()−1 and j in 0…psi.count()−1.
struct OverlapEntry {
    int i = 0, j = 0;
    double value = 0;
};
std::vector<OverlapEntry> overlap_matrix(const UniformBSpline& phi, const UniformBSpline& psi,
                                         double beta, double gamma);
/// The same for the rows i_begin ≤ i < min(i_end, phi.count()) only, in order of i.
std::vector<OverlapEntry> overlap_matrix(const UniformBSpline& phi, const UniformBSpline& psi,
                                         double beta, double gamma, std::size_t i_begin,
                                         std::size_t i_end);

}  // namespace nearfield
