#pragma once
/// \file qmc.h
/// Internal (not installed): used by the rig, the ground truth and the photon tracer.
/// Quasi-random points for emission (the virtual rig, ground truth, photon tracing): for the
/// same count they integrate smooth and piecewise-smooth integrands with much less error
/// than independent random samples.

#include <cmath>
#include <cstdint>
#include <string>

#include "nearfield/error.h"
#include "nearfield/rng.h"

namespace nearfield {

// The R_d Kronecker sequence (M. Roberts, "The unreasonable effectiveness of quasirandom
// sequences", 2018): x_n,i = frac(shift_i + n·α_i), α_i = φ_d^−(i+1), φ_d the real root of
// x^(d+1) = x + 1, with a random shift per dimension from the seed (Cranley–Patterson).
class KroneckerSequence {
  public:
    /// The most dimensions: the emission sampler at degree 9 draws 2 + 2·10 + 2·10 = 42
    /// (32 once overflowed the arrays at degree 7 and above).
    static constexpr int kMaxDims = 48;
    /// 1 ≤ dims ≤ kMaxDims, else InvalidArgument.
    KroneckerSequence(std::uint64_t seed, int dims) : m_dims(dims) {
        if (dims < 1 || dims > kMaxDims)
            throw InvalidArgument("dimensions", "1 … " + std::to_string(kMaxDims),
                                  std::to_string(dims));
        double phi = 2.0;
        for (int it = 0; it < 100; ++it) phi = std::pow(1.0 + phi, 1.0 / (dims + 1));
        Rng shift(seed, 0xC0FFEE);
        double a = 1.0;
        for (int i = 0; i < dims; ++i) {
            a /= phi;
            m_alpha[i] = a;
            m_shift[i] = shift.uniform();
        }
    }
    void point(std::uint64_t n, double* out) const {
        const double k = double(n);
        for (int i = 0; i < m_dims; ++i) {
            const double v = m_shift[i] + k * m_alpha[i];
            out[i] = v - std::floor(v);
        }
    }

  private:
    int m_dims;
    double m_alpha[kMaxDims] = {}, m_shift[kMaxDims] = {};
};

}  // namespace nearfield
