#include "nearfield/banded_cholesky.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "nearfield/error.h"

namespace nearfield {

template <typename T>
void SymmetricBandMatrix<T>::multiply(const T* x, T* y) const {
    for (std::size_t i = 0; i < n; ++i) {
        T sum = at(i, 0) * x[i];
        for (int k = 1; k <= bandwidth; ++k) {
            if (i >= std::size_t(k)) sum += at(i, k) * x[i - k];
            if (i + k < n) sum += at(i + k, k) * x[i + k];
        }
        y[i] = sum;
    }
}

template <typename T>
BandedCholesky<T>::BandedCholesky(const SymmetricBandMatrix<T>& g) : m_l(g) {
    const std::size_t n = g.n;
    const int p = g.bandwidth;
    m_inv_diag.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const int kmax = int(std::min<std::size_t>(std::size_t(p), i));
        // Off-diagonal entries L(i, i−k), from the furthest column inwards.
        for (int k = kmax; k >= 1; --k) {
            const std::size_t j = i - k;
            T sum = m_l.at(i, k);
            // Σ_{c<j} L(i,c)·L(j,c), over columns c both rows reach.
            for (int q = k + 1; q <= kmax; ++q) {
                const int kj = q - k;  // L(j, i−q) = L(j, j−(q−k))
                if (kj <= p) sum -= m_l.at(i, q) * m_l.at(j, kj);
            }
            m_l.at(i, k) = sum * m_inv_diag[j];
        }
        T d = m_l.at(i, 0);
        for (int k = 1; k <= kmax; ++k) d -= m_l.at(i, k) * m_l.at(i, k);
        if (!(d > T(0)) || !std::isfinite(double(d)))
            throw Error("matrix is not positive definite", {}, "pivot " + std::to_string(i), "> 0",
                        std::to_string(double(d)));
        m_l.at(i, 0) = std::sqrt(d);
        m_inv_diag[i] = T(1) / m_l.at(i, 0);
    }
}

template <typename T>
void BandedCholesky<T>::solve(T* x, std::ptrdiff_t stride) const noexcept {
    const std::size_t n = m_l.n;
    const int p = m_l.bandwidth;
    // Forward: L·y = b.
    for (std::size_t i = 0; i < n; ++i) {
        T sum = x[std::ptrdiff_t(i) * stride];
        const int kmax = int(std::min<std::size_t>(std::size_t(p), i));
        for (int k = 1; k <= kmax; ++k) sum -= m_l.at(i, k) * x[std::ptrdiff_t(i - k) * stride];
        x[std::ptrdiff_t(i) * stride] = sum * m_inv_diag[i];
    }
    // Backward: Lᵀ·x = y.
    for (std::size_t ii = n; ii-- > 0;) {
        T sum = x[std::ptrdiff_t(ii) * stride];
        for (int k = 1; k <= p && ii + k < n; ++k)
            sum -= m_l.at(ii + k, k) * x[std::ptrdiff_t(ii + k) * stride];
        x[std::ptrdiff_t(ii) * stride] = sum * m_inv_diag[ii];
    }
}

template <typename T>
void BandedCholesky<T>::solve_blocked(T* data, std::size_t outer,
                                      std::size_t inner) const noexcept {
    const std::size_t n = m_l.n;
    const int p = m_l.bandwidth;
    if (inner == 1) {
        for (std::size_t o = 0; o < outer; ++o) solve(data + o * n, 1);
        return;
    }
    for (std::size_t o = 0; o < outer; ++o) {
        T* block = data + o * n * inner;
        for (std::size_t i = 0; i < n; ++i) {
            T* row = block + i * inner;
            const int kmax = int(std::min<std::size_t>(std::size_t(p), i));
            for (int k = 1; k <= kmax; ++k) {
                const T l = m_l.at(i, k);
                const T* prev = block + (i - k) * inner;
                for (std::size_t c = 0; c < inner; ++c) row[c] -= l * prev[c];
            }
            const T s = m_inv_diag[i];
            for (std::size_t c = 0; c < inner; ++c) row[c] *= s;
        }
        for (std::size_t ii = n; ii-- > 0;) {
            T* row = block + ii * inner;
            for (int k = 1; k <= p && ii + k < n; ++k) {
                const T l = m_l.at(ii + k, k);
                const T* next = block + (ii + k) * inner;
                for (std::size_t c = 0; c < inner; ++c) row[c] -= l * next[c];
            }
            const T s = m_inv_diag[ii];
            for (std::size_t c = 0; c < inner; ++c) row[c] *= s;
        }
    }
}

template struct SymmetricBandMatrix<double>;
template struct SymmetricBandMatrix<long double>;
template class BandedCholesky<double>;
template class BandedCholesky<long double>;

}  // namespace nearfield
