#include "nearfield/overlap.h"

#include <algorithm>
#include <cmath>

#include "nearfield/quadrature.h"

namespace nearfield {

double bspline_overlap(const UniformBSpline& phi, std::ptrdiff_t i, const UniformBSpline& psi,
                       std::ptrdiff_t j, double beta, double gamma) {
    const Interval a = phi.support(i);
    const Interval b = psi.support(j);
    // β = 0 (a wall on the M plane itself: every ray from S to the wall point crosses M
    // there): Ψ_j is the constant Ψ_j(γ) and the integral is Ψ_j(γ)·∫Φ_i.
    if (beta == 0.0) return psi.value(j, gamma) * phi.integral(i, a.lo, a.hi);
    // Ψ_j(βu + γ) ≠ 0 for u in the preimage of b.
    double lo = (b.lo - gamma) / beta, hi = (b.hi - gamma) / beta;
    if (lo > hi) std::swap(lo, hi);
    lo = std::max(lo, a.lo);
    hi = std::min(hi, a.hi);
    if (!(hi > lo)) return 0.0;
    // Breakpoints: knots of Φ_i and preimages of the knots of Ψ_j inside [lo, hi].
    double cuts[2 * (kMaxDegree + 2) + 2];
    int nc = 0;
    cuts[nc++] = lo;
    for (int k = 1; k <= phi.degree(); ++k) {
        const double x = a.lo + k * phi.spacing();
        if (x > lo && x < hi) cuts[nc++] = x;
    }
    for (int k = 1; k <= psi.degree(); ++k) {
        const double x = (b.lo + k * psi.spacing() - gamma) / beta;
        if (x > lo && x < hi) cuts[nc++] = x;
    }
    cuts[nc++] = hi;
    std::sort(cuts, cuts + nc);
    // The product is a polynomial of degree p_phi + p_psi on each piece.
    const int n = (phi.degree() + psi.degree()) / 2 + 1;
    const GaussRule& rule = gauss_legendre(n);
    double sum = 0.0;
    for (int c = 0; c + 1 < nc; ++c) {
        const double x0 = cuts[c], len = cuts[c + 1] - cuts[c];
        if (!(len > 0)) continue;
        double piece = 0.0;
        for (std::size_t g = 0; g < rule.x.size(); ++g) {
            const double u = x0 + 0.5 * len * (1.0 + rule.x[g]);
            piece += rule.w[g] * phi.value(i, u) * psi.value(j, beta * u + gamma);
        }
        sum += 0.5 * piece * len;
    }
    return sum;
}

std::vector<OverlapEntry> overlap_matrix(const UniformBSpline& phi, const UniformBSpline& psi,
                                         double beta, double gamma) {
    std::vector<OverlapEntry> out;
    const double half_psi = 0.5 * (psi.degree() + 1);
    for (std::size_t i = 0; i < phi.count(); ++i) {
        const Interval a = phi.support(std::ptrdiff_t(i));
        double y0 = beta * a.lo + gamma, y1 = beta * a.hi + gamma;
        if (y0 > y1) std::swap(y0, y1);
        // Ψ_j overlaps [y0, y1] when its centre lies within half its support of it.
        const double j0 = std::ceil((y0 - psi.origin()) / psi.spacing() - half_psi);
        const double j1 = std::floor((y1 - psi.origin()) / psi.spacing() + half_psi);
        // Clamped in double before the cast: a grazing direction puts [y0, y1] ~1e301 away,
        // and converting that to an integer is undefined (clang's UBSan found it).
        const double last = double(psi.count()) - 1;
        if (!(j1 >= 0) || !(j0 <= last)) continue;  // no Ψ overlaps (NaN included)
        const std::ptrdiff_t jlo = j0 > 0 ? std::ptrdiff_t(j0) : 0;
        const std::ptrdiff_t jhi = j1 < last ? std::ptrdiff_t(j1) : std::ptrdiff_t(psi.count()) - 1;
        for (std::ptrdiff_t j = jlo; j <= jhi; ++j) {
            const double v = bspline_overlap(phi, std::ptrdiff_t(i), psi, j, beta, gamma);
            if (v != 0.0) out.push_back({int(i), int(j), v});
        }
    }
    return out;
}

}  // namespace nearfield
