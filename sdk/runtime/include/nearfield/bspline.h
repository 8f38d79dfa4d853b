#pragma once
/// \file bspline.h
/// Uniform B-spline bases of degree p = 0…9 (the reference report, section 3; docs/DESIGN.md §2).
///
/// Basis function i of a UniformBSpline is Φ_i(x) = B_p((x − origin)/h − i), where B_p is
/// the centred cardinal B-spline of degree p (support [−(p+1)/2, (p+1)/2], C^(p−1)). The
/// functions form a partition of unity wherever all functions covering x exist, take
/// values in [0, 1] and integrate to h, so a slide with transmittance Φ_i is realisable.

#include <array>
#include <cstddef>

namespace nearfield {

/// Highest degree offered. The Gram matrix stays well conditioned up to it (docs/DESIGN.md §8).
constexpr int kMaxDegree = 9;

/// A closed interval [lo, hi].
struct Interval {
    double lo = 0.0;
    double hi = 0.0;
};

/// Values of the p+1 cardinal B-splines N_p (support [0, p+1]) that are non-zero at a
/// point t + r, r = 0…p, with t ∈ [0, 1]: out[r] = N_p(t + r). Computed by the positive
/// (cancellation-free) recurrence N_d(y) = (y·N_(d−1)(y) + (d+1−y)·N_(d−1)(y−1)) / d.
/// `out` must hold p+1 values.
void cardinal_bspline_local(int p, double t, double* out);

/// The centred cardinal B-spline B_p(x) (support [−(p+1)/2, (p+1)/2]), p ≤ 2·kMaxDegree+2
/// (the Gram matrix needs degree 2p+1); 0 for larger p.
double cardinal_bspline(int p, double x);

/// ∫_{−∞}^{x} B_p(ξ) dξ, in [0, 1].
double cardinal_bspline_cdf(int p, double x);

/// A uniform B-spline basis on one axis: `count` functions of degree `degree`, knot
/// spacing `spacing` (metres when the axis is a length), centre of function 0 at
/// `origin` and of function i at origin + i·spacing.
class UniformBSpline {
  public:
    /// Throws InvalidArgument for a degree outside 0…9, a spacing that is not finite
    /// and > 0, a non-finite origin, or a count < 1.
    UniformBSpline(int degree, double spacing, double origin, std::size_t count);

    int degree() const noexcept { return m_degree; }
    double spacing() const noexcept { return m_spacing; }
    double origin() const noexcept { return m_origin; }
    std::size_t count() const noexcept { return m_count; }

    /// Centre of basis function i.
    double centre(std::size_t i) const noexcept { return m_origin + m_spacing * double(i); }

    /// Φ_i(x), in [0, 1]. Zero outside the support; defined for any i, even ≥ count.
    double value(std::ptrdiff_t i, double x) const noexcept;

    /// d^order Φ_i / dx^order at x (units 1/length^order). Order 0 is value(). For order
    /// ≥ degree+1 the result is 0 (the spline is piecewise polynomial of degree p).
    double derivative(std::ptrdiff_t i, double x, int order) const noexcept;

    /// Exact ∫_a^b Φ_i(x) dx (a > b gives the negative). ∫ over the support is `spacing`.
    double integral(std::ptrdiff_t i, double a, double b) const noexcept;

    /// Support of Φ_i: [centre − (p+1)h/2, centre + (p+1)h/2].
    Interval support(std::ptrdiff_t i) const noexcept;

    /// Support of the whole basis: from the start of Φ_0 to the end of Φ_(count−1).
    Interval domain() const noexcept;

    /// The (at most p+1) functions non-zero at x, restricted to 0…count−1. Writes their
    /// values to `values` (p+1 slots, unused ones set to 0) and returns the index of the
    /// function in values[0] (which may be < 0 or ≥ count: those slots are 0).
    std::ptrdiff_t nonzero(double x, double* values) const noexcept;

    /// Draw x from the density Φ_i/h given p+1 independent uniforms in [0, 1): a centred
    /// degree-p B-spline is the density of the sum of p+1 uniforms on [−1/2, 1/2].
    double sample(std::ptrdiff_t i, const double* uniforms) const noexcept;

    /// Density of sample(): Φ_i(x)/h (units 1/length).
    double pdf(std::ptrdiff_t i, double x) const noexcept { return value(i, x) / m_spacing; }

    /// Cumulative distribution of sample(): ∫_{−∞}^{x} Φ_i/h.
    double cdf(std::ptrdiff_t i, double x) const noexcept;

  private:
    double local(std::ptrdiff_t i, double x) const noexcept {
        return (x - m_origin) / m_spacing - double(i);
    }

    int m_degree;
    double m_spacing;
    double m_inv_spacing;
    double m_origin;
    std::size_t m_count;
};

}  // namespace nearfield
