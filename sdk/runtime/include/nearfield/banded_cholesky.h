#pragma once
/// \file banded_cholesky.h
/// Cholesky factorisation G = L·Lᵀ of a symmetric positive-definite band matrix and the
/// solve G·x = b, O(N·p) for bandwidth p. Used for the exact dual of a B-spline basis:
/// its Gram matrix is banded and SPD (docs/DESIGN.md §2).

#include <cstddef>
#include <vector>

namespace nearfield {

/// A symmetric band matrix of order n with `bandwidth` off-diagonals, stored as its lower
/// band: entry (i, i−k) is band[i·(bandwidth+1) + k], k = 0…bandwidth.
template <typename T>
struct SymmetricBandMatrix {
    std::size_t n = 0;
    int bandwidth = 0;
    std::vector<T> band;

    T& at(std::size_t i, int k) { return band[i * std::size_t(bandwidth + 1) + std::size_t(k)]; }
    T at(std::size_t i, int k) const {
        return band[i * std::size_t(bandwidth + 1) + std::size_t(k)];
    }
    /// y = G·x for contiguous vectors of length n.
    void multiply(const T* x, T* y) const;
};

/// The factor L of a banded SPD matrix. Throws nearfield::Error if the matrix is not
/// positive definite (a pivot ≤ 0 or not finite).
template <typename T>
class BandedCholesky {
  public:
    explicit BandedCholesky(const SymmetricBandMatrix<T>& g);

    std::size_t size() const noexcept { return m_l.n; }
    int bandwidth() const noexcept { return m_l.bandwidth; }

    /// Solve G·x = b in place on one line with element stride `stride`.
    void solve(T* line, std::ptrdiff_t stride = 1) const noexcept;

    /// Solve in place along the middle axis of a [outer][n][inner] array: `inner`
    /// independent systems per outer block, swept together so memory is read in order.
    /// This is how the dual is applied along any axis of a 2D or 4D array.
    void solve_blocked(T* data, std::size_t outer, std::size_t inner) const noexcept;

  private:
    SymmetricBandMatrix<T> m_l;  // L in the same lower-band layout
    std::vector<T> m_inv_diag;
};

extern template struct SymmetricBandMatrix<double>;
extern template struct SymmetricBandMatrix<long double>;
extern template class BandedCholesky<double>;
extern template class BandedCholesky<long double>;

}  // namespace nearfield
