#pragma once
/// \file gram.h
/// The Gram matrix G_ij = ∫ Φ_i Φ_j of a uniform B-spline basis, exact: the correlation
/// of two centred degree-p B-splines is the degree-(2p+1) B-spline, so
/// G_ij = h · B_(2p+1)(i − j), non-zero for |i − j| ≤ p (banded, symmetric, SPD).

#include <cstddef>
#include <vector>

#include "nearfield/banded_cholesky.h"

namespace nearfield {

/// The p+1 distinct Gram entries h·B_(2p+1)(k), k = 0…p (units: length).
std::vector<double> gram_entries(int degree, double spacing);

/// The Gram matrix of `count` functions of degree `degree` and spacing `spacing`.
template <typename T = double>
SymmetricBandMatrix<T> gram_matrix(int degree, double spacing, std::size_t count);

/// Limit of the Gram matrix's condition number as count → ∞: the ratio of the largest to
/// the smallest value of its symbol Σ_k B_(2p+1)(k)·cos(kω), reached at ω = 0 and ω = π.
/// Independent of the spacing; a finite matrix's condition number stays below it.
double gram_condition_limit(int degree);

}  // namespace nearfield
