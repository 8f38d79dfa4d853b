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
    return overlap_matrix(phi, psi, beta, gamma, 0, phi.count());
}

std::vector<OverlapEntry> overlap_matrix(const UniformBSpline& phi, const UniformBSpline& psi,
                                         double beta, double gamma, std::size_t i_begin,
                                         std::size_t i_end) {
    std::vector<OverlapEntry> out;
    i_end = std::min(i_end, phi.count());
    const double half_psi = 0.5 * (psi.degree() + 1);
    const double last = double(psi.count()) - 1;
    // The Ψ_j overlapping [y0, y1]: their centres lie within half their support of it.
    // Clamped in double before the cast: a grazing direction puts [y0, y1] ~1e301 away,
    // and converting that to an integer is undefined (clang's UBSan found it). False when
    // none (NaN included).
    const auto psi_range = [&](double y0, double y1, std::ptrdiff_t& jlo, std::ptrdiff_t& jhi) {
        if (y0 > y1) std::swap(y0, y1);
        const double j0 = std::ceil((y0 - psi.origin()) / psi.spacing() - half_psi);
        const double j1 = std::floor((y1 - psi.origin()) / psi.spacing() + half_psi);
        if (!(j1 >= 0) || !(j0 <= last)) return false;
        jlo = j0 > 0 ? std::ptrdiff_t(j0) : 0;
        jhi = j1 < last ? std::ptrdiff_t(j1) : std::ptrdiff_t(psi.count()) - 1;
        return true;
    };
    if (beta == 0.0) {  // Ψ_j constant over Φ_i: bspline_overlap's own rule
        std::ptrdiff_t jlo = 0, jhi = -1;
        if (!psi_range(gamma, gamma, jlo, jhi)) return out;
        for (std::size_t i = i_begin; i < i_end; ++i)
            for (std::ptrdiff_t j = jlo; j <= jhi; ++j) {
                const double v = bspline_overlap(phi, std::ptrdiff_t(i), psi, j, beta, gamma);
                if (v != 0.0) out.push_back({int(i), int(j), v});
            }
        return out;
    }
    // Row by row: on each piece between the knots of Φ_i and the preimages of all Ψ knots,
    // Φ_i and every Ψ_j are single polynomials, so one Gauss rule of the product's degree
    // integrates all of them at once from the p + 1 values of the Ψ basis at each node
    // (bspline_overlap's integrals, to rounding, at a (p + 1)-th of their evaluations: the
    // exact light sampler computes these at every shading point, issue 29).
    const int pp = phi.degree(), pq = psi.degree();
    const GaussRule& rule = gauss_legendre((pp + pq) / 2 + 1);
    const double hp = phi.spacing(), hq = psi.spacing();
    // Uncentred coordinates: Φ_i(u) = N_p(X), X = (u − origin)/h − i + (p + 1)/2, and
    // Ψ_j(y) = N_q(Y − j), Y = (y − origin)/h + (q + 1)/2 (bspline.h's cardinal B-splines).
    const double xp0 = 0.5 * (pp + 1) - phi.origin() / hp;
    const double yq0 = 0.5 * (pq + 1) - psi.origin() / hq;
    std::vector<double> cuts, acc;
    double vp[kMaxDegree + 1], vq[kMaxDegree + 1];
    for (std::size_t i = i_begin; i < i_end; ++i) {
        const Interval a = phi.support(std::ptrdiff_t(i));
        std::ptrdiff_t jlo = 0, jhi = -1;
        if (!psi_range(beta * a.lo + gamma, beta * a.hi + gamma, jlo, jhi)) continue;
        // [lo, hi]: the support of Φ_i within the preimage of Ψ_jlo … Ψ_jhi's.
        double lo = (psi.support(jlo).lo - gamma) / beta, hi = (psi.support(jhi).hi - gamma) / beta;
        if (lo > hi) std::swap(lo, hi);
        lo = std::max(lo, a.lo);
        hi = std::min(hi, a.hi);
        if (!(hi > lo)) continue;
        cuts.clear();
        cuts.push_back(lo);
        for (int k = 1; k <= pp; ++k) {
            const double x = a.lo + k * hp;
            if (x > lo && x < hi) cuts.push_back(x);
        }
        // Ψ's knots y_k = (k − yq0)·h_q for whole k, between the images of lo and hi.
        double ylo = beta * lo + gamma, yhi = beta * hi + gamma;
        if (ylo > yhi) std::swap(ylo, yhi);
        const double k0 = std::ceil(ylo / hq + yq0), k1 = std::floor(yhi / hq + yq0);
        for (double k = k0; k <= k1; ++k) {
            const double x = ((k - yq0) * hq - gamma) / beta;
            if (x > lo && x < hi) cuts.push_back(x);
        }
        cuts.push_back(hi);
        std::sort(cuts.begin(), cuts.end());
        acc.assign(std::size_t(jhi - jlo + 1), 0.0);
        const double xi = xp0 - double(i);
        for (std::size_t c = 0; c + 1 < cuts.size(); ++c) {
            const double x0 = cuts[c], len = cuts[c + 1] - x0;
            if (!(len > 0)) continue;
            // The pieces the middle of this interval lies in (the nodes lie in the same ones:
            // a node a rounding outside is the same polynomial, continued).
            const double mid = x0 + 0.5 * len;
            const double Xm = mid / hp + xi, Ym = (beta * mid + gamma) / hq + yq0;
            const int ip = std::min(std::max(int(std::floor(Xm)), 0), pp);
            const double iq = std::floor(Ym);
            for (std::size_t g = 0; g < rule.x.size(); ++g) {
                const double u = x0 + 0.5 * len * (1.0 + rule.x[g]);
                cardinal_bspline_local(pp, u / hp + xi - ip, vp);
                const double w = 0.5 * len * rule.w[g] * vp[ip];
                cardinal_bspline_local(pq, (beta * u + gamma) / hq + yq0 - iq, vq);
                // Ψ_j(y) = N_q(t + r) = vq[r] for j = iq − r.
                for (int r = 0; r <= pq; ++r) {
                    const double j = iq - r;
                    if (j >= double(jlo) && j <= double(jhi))
                        acc[std::size_t(j - double(jlo))] += w * vq[r];
                }
            }
        }
        for (std::ptrdiff_t j = jlo; j <= jhi; ++j) {
            const double v = acc[std::size_t(j - jlo)];
            if (v != 0.0) out.push_back({int(i), int(j), v});
        }
    }
    return out;
}

}  // namespace nearfield
