#include "nearfield/bspline.h"

#include <cmath>
#include <string>

#include "nearfield/error.h"

namespace nearfield {

void cardinal_bspline_local(int p, double t, double* out) {
    // Closed forms for the common degrees (the same polynomials the recurrence produces).
    if (p == 1) {
        out[0] = t;
        out[1] = 1.0 - t;
        return;
    }
    if (p == 2) {
        out[0] = 0.5 * t * t;
        out[1] = 0.5 + t * (1.0 - t);
        out[2] = 0.5 * (1.0 - t) * (1.0 - t);
        return;
    }
    if (p == 3) {
        const double s = 1.0 - t, t2 = t * t, t3 = t2 * t;
        out[0] = t3 / 6.0;
        out[1] = (1.0 + 3.0 * (t + t2 - t3)) / 6.0;
        out[2] = (4.0 - 6.0 * t2 + 3.0 * t3) / 6.0;
        out[3] = s * s * s / 6.0;
        return;
    }
    // v_d[r] = N_d(t + r); every term of the recurrence is non-negative, so there is no
    // cancellation at any degree (unlike the truncated-power formula).
    out[0] = 1.0;
    for (int d = 1; d <= p; ++d) {
        const double inv_d = 1.0 / d;
        out[d] = 0.0;
        // Walk downwards so that out[r-1] still holds v_(d-1)[r-1] when needed.
        for (int r = d; r >= 0; --r) {
            const double y = t + r;
            const double left = r < d ? y * out[r] : 0.0;
            const double right = r > 0 ? (d + 1 - y) * out[r - 1] : 0.0;
            out[r] = (left + right) * inv_d;
        }
    }
}

namespace {

// Largest degree evaluated anywhere: the Gram entries use B_(2p+1), the cdf one more.
constexpr int kMaxEvaluatedDegree = 2 * kMaxDegree + 2;

// N_p(y), support [0, p+1], for p ≤ kMaxEvaluatedDegree.
double cardinal_uncentred(int p, double y) {
    if (!(y >= 0.0) || y >= p + 1 || p > kMaxEvaluatedDegree) return 0.0;
    double v[kMaxEvaluatedDegree + 1];
    const int j = std::min(int(std::floor(y)), p);
    cardinal_bspline_local(p, y - j, v);
    return v[j];
}

// ∫_0^y N_p = Σ_{k=0}^{p+1} N_(p+1)(y − k).
double cardinal_uncentred_cdf(int p, double y) {
    if (!(y > 0.0)) return 0.0;
    if (y >= p + 1) return 1.0;
    double sum = 0.0;
    for (int k = 0; k <= p + 1; ++k) sum += cardinal_uncentred(p + 1, y - k);
    return std::min(sum, 1.0);
}

}  // namespace

double cardinal_bspline(int p, double x) { return cardinal_uncentred(p, x + 0.5 * (p + 1)); }

double cardinal_bspline_cdf(int p, double x) {
    return cardinal_uncentred_cdf(p, x + 0.5 * (p + 1));
}

UniformBSpline::UniformBSpline(int degree, double spacing, double origin, std::size_t count)
    : m_degree(degree),
      m_spacing(spacing),
      m_inv_spacing(1.0 / spacing),
      m_origin(origin),
      m_count(count) {
    if (degree < 0 || degree > kMaxDegree)
        throw InvalidArgument("degree", "0…9", std::to_string(degree));
    if (!std::isfinite(spacing) || !(spacing > 0.0))
        throw InvalidArgument("spacing", "finite value > 0", std::to_string(spacing));
    if (!std::isfinite(origin))
        throw InvalidArgument("origin", "finite value", std::to_string(origin));
    if (count < 1) throw InvalidArgument("count", ">= 1", std::to_string(count));
}

double UniformBSpline::value(std::ptrdiff_t i, double x) const noexcept {
    return cardinal_bspline(m_degree, local(i, x));
}

double UniformBSpline::derivative(std::ptrdiff_t i, double x, int order) const noexcept {
    if (order <= 0) return value(i, x);
    if (order > m_degree) return 0.0;
    // d^k/dy^k N_p(y) = Σ_m (−1)^m C(k,m) N_(p−k)(y − m).
    const double y = local(i, x) + 0.5 * (m_degree + 1);
    double sum = 0.0, binom = 1.0;
    for (int m = 0; m <= order; ++m) {
        const double term = binom * cardinal_uncentred(m_degree - order, y - m);
        sum += (m % 2 == 0) ? term : -term;
        binom = binom * (order - m) / (m + 1);
    }
    return sum / std::pow(m_spacing, order);
}

double UniformBSpline::integral(std::ptrdiff_t i, double a, double b) const noexcept {
    const double fa = cardinal_bspline_cdf(m_degree, local(i, a));
    const double fb = cardinal_bspline_cdf(m_degree, local(i, b));
    return m_spacing * (fb - fa);
}

Interval UniformBSpline::support(std::ptrdiff_t i) const noexcept {
    const double half = 0.5 * (m_degree + 1) * m_spacing;
    const double c = m_origin + m_spacing * double(i);
    return {c - half, c + half};
}

Interval UniformBSpline::domain() const noexcept {
    return {support(0).lo, support(std::ptrdiff_t(m_count) - 1).hi};
}

std::ptrdiff_t UniformBSpline::nonzero(double x, double* values) const noexcept {
    const int p = m_degree;
    const double z = (x - m_origin) * m_inv_spacing + 0.5 * (p + 1);
    // Non-finite or huge coordinates (a near-grazing ray crosses a plane at 1e9 m and more)
    // lie outside every grid: no non-zero value, and a first index entirely below the grid,
    // so that no caller converts an out-of-range double to an integer.
    if (!(std::fabs(z) < 4e15)) {
        for (int q = 0; q <= p; ++q) values[q] = 0.0;
        return -std::ptrdiff_t(p) - 1;
    }
    const double jf = std::floor(z);
    const std::ptrdiff_t j = std::ptrdiff_t(jf);
    double v[kMaxDegree + 1];
    cardinal_bspline_local(p, z - jf, v);
    const std::ptrdiff_t first = j - p;
    for (int q = 0; q <= p; ++q) {
        const std::ptrdiff_t idx = first + q;
        values[q] = (idx >= 0 && idx < std::ptrdiff_t(m_count)) ? v[p - q] : 0.0;
    }
    return first;
}

double UniformBSpline::sample(std::ptrdiff_t i, const double* uniforms) const noexcept {
    double sum = 0.0;
    for (int j = 0; j <= m_degree; ++j) sum += uniforms[j];
    return m_origin + m_spacing * (double(i) + sum - 0.5 * (m_degree + 1));
}

double UniformBSpline::cdf(std::ptrdiff_t i, double x) const noexcept {
    return cardinal_bspline_cdf(m_degree, local(i, x));
}

}  // namespace nearfield
