#include "nearfield/light_source.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "li_terms.h"
#include "nearfield/error.h"
#include "nearfield/overlap.h"
#include "nearfield/parallel.h"

namespace nearfield {

double unit_interval(double x) noexcept {
    if (!(x > 0)) return 0.0;
    return x < 1 ? x : std::nextafter(1.0, 0.0);
}

namespace {

double unit(double x) noexcept { return unit_interval(x); }

bool finite(Vec3 v) noexcept {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

}  // namespace

namespace {

constexpr int kMaxProduct = 2 * kMaxDegree;  // the degree of Φ_i·Ψ_j

// 1/(k + 1), k = 0 … kMaxProduct + 1: the integrals of τ^k without a division each.
struct Reciprocals {
    double r[kMaxProduct + 2];
    constexpr Reciprocals() : r() {
        for (int k = 0; k < kMaxProduct + 2; ++k) r[k] = 1.0 / (k + 1);
    }
};
constexpr Reciprocals kInverse{};

// The segments of the cardinal B-splines as polynomials: N_p(t + r) = Σ_k c_k t^k on
// t ∈ [0, 1], r = 0…p, from the recurrence of cardinal_bspline_local applied to the
// coefficients, P_(d,r)(t) = ((t + r)·P_(d−1,r)(t) + (d + 1 − r − t)·P_(d−1,r−1)(t)) / d
// (de Boor, "A Practical Guide to Splines", 1978, ch. IX), built once.
struct SegmentPolynomials {
    // [p][r][k], k ≤ p.
    double c[kMaxDegree + 1][kMaxDegree + 1][kMaxDegree + 1] = {};
    SegmentPolynomials() {
        c[0][0][0] = 1;
        for (int d = 1; d <= kMaxDegree; ++d)
            for (int r = 0; r <= d; ++r)
                for (int k = 0; k <= d; ++k) {
                    double v = 0;
                    if (r <= d - 1) {  // (t + r)·P_(d−1,r)
                        v += r * c[d - 1][r][k];
                        if (k > 0) v += c[d - 1][r][k - 1];
                    }
                    if (r >= 1) {  // (d + 1 − r − t)·P_(d−1,r−1)
                        v += (d + 1 - r) * c[d - 1][r - 1][k];
                        if (k > 0) v -= c[d - 1][r - 1][k - 1];
                    }
                    c[d][r][k] = v / d;
                }
    }
};

const SegmentPolynomials& segment_polynomials() {
    static const SegmentPolynomials table;
    return table;
}

// A polynomial in τ ∈ [−1, 1], coefficients of τ^k.
struct Poly {
    int degree;
    double c[kMaxProduct + 1];  // c[0 … degree] set
};

// The helpers below take their degree as a template argument D, or −1 for the spline's own:
// sample_bspline_product instantiates degrees 1–3 with fixed loops (the compiler unrolls
// them: 2.3× faster on a degree-2 file) and keeps the general form for the rest.

// Basis function i of `b` at x = mid + half·τ, on a piece inside one of its segments
// (x ↦ βx + γ first: the M function seen through the ray's map), as a polynomial in τ:
// the segment's polynomial composed with t = t0 + s·τ by Horner's scheme.
// `lo` is the function's support's start, `inv_h` 1/spacing.
template <int D>
Poly factor(const UniformBSpline& b, double lo, double inv_h, double beta, double gamma, double mid,
            double half) noexcept {
    const int p = D >= 0 ? D : b.degree();
    const double y = (beta * mid + gamma - lo) * inv_h;
    const int r = std::min(std::max(int(std::floor(y)), 0), p);
    const double t0 = y - r, s = beta * half * inv_h;
    const double* seg = segment_polynomials().c[p][r];
    Poly q;  // NOLINT(cppcoreguidelines-pro-type-member-init): set up to its degree
    q.degree = 0;
    q.c[0] = seg[p];
    for (int k = p - 1; k >= 0; --k) {  // q ← q·(t0 + sτ) + seg_k
        q.c[q.degree + 1] = 0;
        for (int j = q.degree + 1; j >= 1; --j) q.c[j] = q.c[j] * t0 + q.c[j - 1] * s;
        q.c[0] = q.c[0] * t0 + seg[k];
        ++q.degree;
    }
    return q;
}

template <int DA, int DB>
Poly multiply(const Poly& a, const Poly& b) noexcept {
    const int da = DA >= 0 ? DA : a.degree, db = DB >= 0 ? DB : b.degree;
    Poly out;  // NOLINT(cppcoreguidelines-pro-type-member-init): set up to its degree
    out.degree = da + db;
    for (int k = 0; k <= da + db; ++k) out.c[k] = 0;
    for (int i = 0; i <= da; ++i)
        for (int j = 0; j <= db; ++j) out.c[i + j] += a.c[i] * b.c[j];
    return out;
}

template <int D>
double horner(const double* c, int degree, double t) noexcept {
    const int d = D >= 0 ? D : degree;
    double v = c[d];
    for (int k = d - 1; k >= 0; --k) v = v * t + c[k];
    return v;
}

// ∫_−1^τ of the polynomial f (coefficients of its antiderivative, the constant making it 0
// at −1).
template <int D>
void antiderivative(const Poly& f, double* out) noexcept {
    const int d = D >= 0 ? D : f.degree;
    double at_minus1 = 0;
    for (int k = 0; k <= d; ++k) {
        out[k + 1] = f.c[k] * kInverse.r[k];
        at_minus1 += (k % 2 ? out[k + 1] : -out[k + 1]);  // (−1)^(k+1)
    }
    out[0] = -at_minus1;
}

}  // namespace

namespace {

// sample_bspline_product for degrees P of Φ and Q of Ψ (−1: any, read from the splines).
template <int P, int Q>
double sample_product(const UniformBSpline& phi, std::ptrdiff_t i, const UniformBSpline* psi,
                      std::ptrdiff_t j, double beta, double gamma, double xi,
                      double* integral) noexcept {
    constexpr int kProduct = P >= 0 && Q >= 0 ? P + Q : -1;
    const Interval sp = phi.support(i);
    double lo = sp.lo, hi = sp.hi;
    // Where Ψ_j(βx + γ) is non-zero.
    if (psi) {
        const Interval sq = psi->support(j);
        if (beta == 0.0) {
            if (!(gamma > sq.lo && gamma < sq.hi)) lo = hi;
        } else {
            const double inv_beta = 1.0 / beta;
            double a = (sq.lo - gamma) * inv_beta, b = (sq.hi - gamma) * inv_beta;
            if (a > b) std::swap(a, b);
            lo = std::max(lo, a);
            hi = std::min(hi, b);
        }
    }
    if (integral) *integral = 0.0;
    const double centre = 0.5 * (sp.lo + sp.hi);
    if (!(hi > lo)) return centre;
    // A non-finite map has no piece to draw from (and the segment index below must come
    // from a finite coordinate).
    if (psi && !(std::isfinite(beta) && std::isfinite(gamma))) return centre;
    // Breakpoints: Φ_i's knots and the preimages of Ψ_j's, inside [lo, hi].
    double cut[2 * (kMaxDegree + 2) + 2];
    int nc = 0;
    cut[nc++] = lo;
    cut[nc++] = hi;
    const int p = P >= 0 ? P : phi.degree();
    for (int r = 0; r <= p + 1; ++r) {
        const double k = sp.lo + r * phi.spacing();
        if (k > lo && k < hi) cut[nc++] = k;
    }
    const double psi_lo = psi ? psi->support(j).lo : 0.0;
    if (psi && beta != 0.0) {
        const double inv_beta = 1.0 / beta;
        for (int r = 0; r <= (Q >= 0 ? Q : psi->degree()) + 1; ++r) {
            const double k = (psi_lo + r * psi->spacing() - gamma) * inv_beta;
            if (k > lo && k < hi) cut[nc++] = k;
        }
    }
    std::sort(cut, cut + nc);
    const double inv_h_phi = 1.0 / phi.spacing(), inv_h_psi = psi ? 1.0 / psi->spacing() : 0.0;
    // On each piece the product is one polynomial of degree p + q: its coefficients follow
    // from the two segments' polynomials (no evaluation of either function), its integral and
    // partial integrals are exact. (Gauss–Legendre at every Newton step before: two B-spline
    // evaluations a node a step, most of a cached sample's time — bench_light_source.)
    auto product = [&](int c) {
        const double half = 0.5 * (cut[c + 1] - cut[c]), mid = 0.5 * (cut[c] + cut[c + 1]);
        const Poly a = factor<P>(phi, sp.lo, inv_h_phi, 1.0, 0.0, mid, half);
        return psi ? multiply<P, Q>(a, factor<Q>(*psi, psi_lo, inv_h_psi, beta, gamma, mid, half))
                   : a;
    };
    double part[2 * (kMaxDegree + 2) + 2];
    Poly f[2 * (kMaxDegree + 2) + 2];  // NOLINT: each set before use
    double total = 0;
    for (int c = 0; c + 1 < nc; ++c) {
        part[c] = 0;
        f[c].degree = -1;
        if (!(cut[c + 1] > cut[c])) continue;
        f[c] = product(c);
        // ∫ over the piece: τ^k integrates to 2/(k + 1) for even k, 0 for odd.
        double s = 0;
        for (int k = 0; k <= f[c].degree; k += 2) s += 2 * f[c].c[k] * kInverse.r[k];
        part[c] = std::max(0.0, 0.5 * (cut[c + 1] - cut[c]) * s);
        total += part[c];
    }
    if (integral) *integral = total;
    if (!(total > 0)) return centre;
    // The piece holding the target, then a safeguarded Newton iteration on its partial
    // integral F(τ) − target (F' = f ≥ 0): the bracket shrinks at every step, a step leaving
    // it is replaced by bisection; 4–6 steps from the linear guess.
    double target = unit(xi) * total;
    int c = 0;
    while (c + 2 < nc && target >= part[c]) target -= part[c++];
    const double a0 = cut[c], b0 = cut[c + 1];
    const double half = 0.5 * (b0 - a0), mid = 0.5 * (a0 + b0);
    if (f[c].degree < 0) return 0.5 * (a0 + b0);  // an empty piece (rounding)
    double anti[kMaxProduct + 2];
    antiderivative<kProduct>(f[c], anti);
    const int deg = f[c].degree;
    const double goal = target / half;  // in τ's measure
    const double tol_x = 1e-13 * (sp.hi - sp.lo), tol = tol_x / half;
    double lo_t = -1, hi_t = 1;
    double t = -1 + 2 * std::min(std::max(target / part[c], 0.0), 1.0);
    // F's own rounding (a few ulps of the piece's mass): below it a Newton step is noise,
    // and the bracket would shrink by bisection alone (12 steps on average instead of 4).
    const double resolution = 1e-14 * part[c] / half;
    for (int it = 0; it < 100 && hi_t - lo_t > tol; ++it) {
        const double F = horner < kProduct >= 0 ? kProduct + 1 : -1 > (anti, deg + 1, t) - goal;
        if (std::fabs(F) <= resolution) break;
        if (F < 0)
            lo_t = t;
        else
            hi_t = t;
        const double d = horner<kProduct>(f[c].c, deg, t);
        double next = d > 0 ? t - F / d : 0.5 * (lo_t + hi_t);
        if (!(next > lo_t && next < hi_t)) next = 0.5 * (lo_t + hi_t);
        const bool done = std::fabs(next - t) <= tol;
        t = next;
        if (done) break;
    }
    // Strictly inside the piece, as bisection's midpoints were: a uniform at 1 (or 0) must
    // not land on the end of the support (the domain's edge, where the density is 0).
    const double lo_end = a0 + 0.5 * tol_x, hi_end = b0 - 0.5 * tol_x;
    const double x = mid + half * t;
    return lo_end < hi_end ? std::min(std::max(x, lo_end), hi_end) : mid;
}

}  // namespace

double sample_bspline_product(const UniformBSpline& phi, std::ptrdiff_t i,
                              const UniformBSpline* psi, std::ptrdiff_t j, double beta,
                              double gamma, double xi, double* integral) noexcept {
    const int p = phi.degree(), q = psi ? psi->degree() : -1;
#define NEARFIELD_PRODUCT(P, Q) \
    if (p == P && q == Q) return sample_product<P, Q>(phi, i, psi, j, beta, gamma, xi, integral);
    NEARFIELD_PRODUCT(1, 1)
    NEARFIELD_PRODUCT(2, 2)
    NEARFIELD_PRODUCT(3, 3)
    NEARFIELD_PRODUCT(2, 3)
    NEARFIELD_PRODUCT(3, 2)
#undef NEARFIELD_PRODUCT
    return sample_product<-1, -1>(phi, i, psi, j, beta, gamma, xi, integral);
}

namespace {

// Overlap entries grouped by their first index i (0…count−1): CSR offsets.
void group(std::vector<OverlapEntry> e, std::size_t count, std::vector<std::size_t>& first,
           std::vector<OverlapEntry>& out) {
    std::stable_sort(e.begin(), e.end(),
                     [](const OverlapEntry& p, const OverlapEntry& q) { return p.i < q.i; });
    first.assign(count + 1, 0);
    for (const OverlapEntry& x : e) ++first[std::size_t(x.i) + 1];
    for (std::size_t m = 0; m < count; ++m) first[m + 1] += first[m];
    out = std::move(e);
}

}  // namespace

LiSampling li_sampling(const std::string& name) {
    if (name == "cached") return LiSampling::Cached;
    if (name == "exact") return LiSampling::Exact;
    throw InvalidArgument("li sampling", "cached or exact", name);
}

const char* to_string(LiSampling s) noexcept {
    return s == LiSampling::Cached ? "cached" : "exact";
}

LightSource::LightSource(std::shared_ptr<const LightField> lf, int channel,
                         LuminaireTransform to_world, LiSamplerSettings li)
    : m_lf(std::move(lf)), m_channel(channel), m_to_world(to_world), m_li(li) {
    if (!(li.cell >= 0.05 && li.cell <= 8))
        throw InvalidArgument("cell", "0.05 … 8 (node spacing in M spacings)",
                              std::to_string(li.cell));
    if (!(li.defensive >= 0.001 && li.defensive <= 0.5))
        throw InvalidArgument("defensive", "0.001 … 0.5", std::to_string(li.defensive));
    if (!m_lf) throw InvalidArgument("light field", "a light field", "none (null)");
    if (!m_lf->planar())
        throw InvalidArgument(
            "light field",
            "a planar file (the light-source interface does not sample cylindrical files yet)",
            "cylindrical");
    m_lf->check_channel(channel);
    m_emission = std::make_shared<const EmissionSampler>(*m_lf, channel);
    const std::size_t nm = m_lf->basis(0).count(), nn = m_lf->basis(1).count(),
                      nk = m_lf->basis(2).count(), nl = m_lf->basis(3).count();
    const float* c = m_lf->coefficient_data(channel);
    m_marginal_s.assign(nm * nn, 0.0);
    double sum = 0;
    // The ranges of the functions that carry light, for reachable().
    std::size_t m_lo = nm, m_hi = 0, n_lo = nn, n_hi = 0, k_lo = nk, k_hi = 0, l_lo = nl, l_hi = 0;
    for (std::size_t mn = 0; mn < nm * nn; ++mn) {
        double s = 0;
        const float* row = c + mn * nk * nl;
        for (std::size_t kl = 0; kl < nk * nl; ++kl) {
            if (row[kl] == 0.0f) continue;
            s += std::fabs(double(row[kl]));
            k_lo = std::min(k_lo, kl / nl), k_hi = std::max(k_hi, kl / nl);
            l_lo = std::min(l_lo, kl % nl), l_hi = std::max(l_hi, kl % nl);
        }
        m_marginal_s[mn] = s;
        sum += s;
        if (s > 0) {
            m_lo = std::min(m_lo, mn / nn), m_hi = std::max(m_hi, mn / nn);
            n_lo = std::min(n_lo, mn % nn), n_hi = std::max(n_hi, mn % nn);
        }
    }
    if (m_lo <= m_hi) {
        const auto span = [](const UniformBSpline& b, std::size_t lo, std::size_t hi) {
            return Interval{b.support(std::ptrdiff_t(lo)).lo, b.support(std::ptrdiff_t(hi)).hi};
        };
        m_reach_u = span(m_lf->basis(0), m_lo, m_hi);
        m_reach_v = span(m_lf->basis(1), n_lo, n_hi);
        m_reach_s = span(m_lf->basis(2), k_lo, k_hi);
        m_reach_t = span(m_lf->basis(3), l_lo, l_hi);
    }
    for (double& v : m_marginal_s) v = sum > 0 ? v / sum : 0.0;
    const LitPairs lit = lit_pairs(m_marginal_s, nm, nn);
    m_lit_rows = {lit.m0, lit.m1, lit.n0, lit.n1};
    m_marginal_cdf.resize(m_marginal_s.size());
    double run = 0;
    for (std::size_t i = 0; i < m_marginal_s.size(); ++i)
        m_marginal_cdf[i] = run += m_marginal_s[i];
    if (m_li.method == LiSampling::Cached)
        m_cache = make_li_cache(m_lf, m_channel, m_li, m_marginal_s);
}

bool LightSource::reachable(Vec3 x) const noexcept {
    const PlanarRig& rig = m_lf->rig();
    const double gap = x.z - rig.z_s();
    if (!finite(x) || !(gap >= kMinGap_m) || m_reach_u.lo > m_reach_u.hi) return false;
    // The ray from u on S through x crosses M at s = (1 − α)u + αx, α = (z_M − z_S)/(z − z_S):
    // some u of the S box must give an s in the M box, on each axis.
    const double alpha = rig.gap() / gap, beta = 1.0 - alpha;
    const auto axis = [&](double xc, Interval on_s, Interval on_m) {
        double lo = beta * on_s.lo, hi = beta * on_s.hi;
        if (lo > hi) std::swap(lo, hi);
        const double ax = alpha * xc;
        // A rounding margin, so that a ray grazing a box's edge is never refused.
        const double tol = 1e-9 * (std::fabs(ax) + std::fabs(lo) + std::fabs(hi) +
                                   std::fabs(on_m.lo) + std::fabs(on_m.hi));
        return ax + hi >= on_m.lo - tol && ax + lo <= on_m.hi + tol;
    };
    return axis(x.x, m_reach_u, m_reach_s) && axis(x.y, m_reach_v, m_reach_t);
}

LitPairs lit_pairs(const std::vector<double>& mass, std::size_t nm, std::size_t nn) noexcept {
    LitPairs lit;
    lit.mass = mass.data();
    lit.m0 = nm, lit.m1 = 0, lit.n0 = nn, lit.n1 = 0;
    for (std::size_t mn = 0; mn < nm * nn && mn < mass.size(); ++mn) {
        if (!(mass[mn] > 0)) continue;
        lit.m0 = std::min(lit.m0, mn / nn), lit.m1 = std::max(lit.m1, mn / nn + 1);
        lit.n0 = std::min(lit.n0, mn % nn), lit.n1 = std::max(lit.n1, mn % nn + 1);
    }
    return lit;
}

bool li_terms(const LightField& lf, int channel, Vec3 x, LightSource::Terms& t,
              const LitPairs& lit) noexcept {
    const double* pair_mass = lit.mass;
    const PlanarRig& rig = lf.rig();
    const double gap = x.z - rig.z_s();
    if (!finite(x) || !(gap >= kMinGap_m)) return false;
    t.alpha = rig.gap() / gap;
    t.beta = std::fabs(1.0 - t.alpha) < 1e-12 ? 0.0 : 1.0 - t.alpha;
    t.x = x.x;
    t.y = x.y;
    const std::size_t nm = lf.basis(0).count(), nn = lf.basis(1).count(), nk = lf.basis(2).count(),
                      nl = lf.basis(3).count();
    try {
        group(overlap_matrix(lf.basis(0), lf.basis(2), t.beta, t.alpha * x.x, lit.m0, lit.m1), nm,
              t.first_a, t.a);
        group(overlap_matrix(lf.basis(1), lf.basis(3), t.beta, t.alpha * x.y, lit.n0, lit.n1), nn,
              t.first_b, t.b);
        t.w.assign(nm * nn, 0.0);
    } catch (...) {  // out of memory: no sample rather than an exception through noexcept
        return false;
    }
    const float* c = lf.coefficient_data(channel);
    t.z = 0;
    for (std::size_t m = 0; m < nm; ++m) {
        if (t.first_a[m] == t.first_a[m + 1]) continue;
        for (std::size_t n = 0; n < nn; ++n) {
            if (pair_mass && !(pair_mass[m * nn + n] > 0)) continue;  // W_mn = 0
            double w = 0;
            for (std::size_t ia = t.first_a[m]; ia < t.first_a[m + 1]; ++ia) {
                const float* row = c + ((m * nn + n) * nk + std::size_t(t.a[ia].j)) * nl;
                double s = 0;
                for (std::size_t ib = t.first_b[n]; ib < t.first_b[n + 1]; ++ib)
                    s += t.b[ib].value * std::fabs(double(row[t.b[ib].j]));
                w += t.a[ia].value * s;
            }
            t.w[m * nn + n] = w;
            t.z += w;
        }
    }
    return t.z > 0 && std::isfinite(t.z);
}

bool LightSource::terms(Vec3 x, Terms& t) const noexcept {
    LitPairs lit;
    lit.mass = m_marginal_s.data();
    lit.m0 = m_lit_rows[0], lit.m1 = m_lit_rows[1], lit.n0 = m_lit_rows[2], lit.n1 = m_lit_rows[3];
    return li_terms(*m_lf, m_channel, x, t, lit);
}

TermPick pick_term(const float* row0, std::size_t nl, const OverlapEntry* a, std::size_t na,
                   const OverlapEntry* b, std::size_t nb, double target) noexcept {
    TermPick p;
    double wsel = 0;
    for (std::size_t ia = 0; ia < na; ++ia) {
        const float* row = row0 + std::size_t(a[ia].j) * nl;
        for (std::size_t ib = 0; ib < nb; ++ib) {
            const double w = a[ia].value * b[ib].value * std::fabs(double(row[b[ib].j]));
            if (!(w > 0)) continue;
            p.ia = ia;
            p.ib = ib;
            wsel = w;
            if (target < w) {
                p.frac = std::min(std::max(target / w, 0.0), 1.0);
                return p;
            }
            target -= w;
        }
    }
    // Rounding past the end: the last non-zero term, at its middle.
    p.frac = 0.5;
    (void)wsel;
    return p;
}

// p_A(y) on S (1/m²) of the point y for the distribution `t` of x: Σ|L|ΦΦΦΦ / Z, that is
// the |L| mixture's radiance along y → x times g, over Z. Also the signed radiance.
double LightSource::pdf_area(const Terms& t, Vec3 y, Vec3 x, double& radiance) const noexcept {
    const Ray r{y, x - y};
    double coords[4], g = 0;
    radiance = 0;
    if (!m_lf->crossing(r, coords, g)) return 0.0;
    radiance = m_lf->radiance(r, m_channel);
    return m_lf->mixture_radiance(r, m_channel) * g / t.z;
}

LiSample LightSource::sample_li(Vec3 x_world, const double u_in[2]) const noexcept {
    const Vec3 x = m_to_world.to_luminaire_point(x_world);
    if (!reachable(x)) return {};
    if (m_cache) return sample_li_cached(x, u_in);
    Terms t;
    if (!terms(x, t)) return {};
    return sample_from(t, x, u_in);
}

void LightSource::sample_li(Vec3 x_world, const double* u, std::size_t n,
                            LiSample* out) const noexcept {
    const Vec3 x = m_to_world.to_luminaire_point(x_world);
    if (!reachable(x)) {
        std::fill(out, out + n, LiSample{});
        return;
    }
    if (m_cache) {
        for (std::size_t i = 0; i < n; ++i) out[i] = sample_li_cached(x, u + 2 * i);
        return;
    }
    Terms t;
    const bool lit = terms(x, t);
    for (std::size_t i = 0; i < n; ++i) out[i] = lit ? sample_from(t, x, u + 2 * i) : LiSample{};
}

LiSample LightSource::sample_from(const Terms& t, Vec3 x, const double u_in[2]) const noexcept {
    const std::size_t nn = m_lf->basis(1).count(), nk = m_lf->basis(2).count(),
                      nl = m_lf->basis(3).count();
    // The S pair (m, n) by W_mn / Z, then (k, l) by |L|·A·B within it; the uniform's
    // remainder at each step is the next choice's uniform (53 bits leave ~30 after both).
    double target = unit(u_in[0]) * t.z;
    std::size_t mn = 0, last = 0;
    for (; mn < t.w.size(); ++mn) {
        if (t.w[mn] > 0) last = mn;
        if (t.w[mn] > 0 && target < t.w[mn]) break;
        target -= t.w[mn];
    }
    if (mn == t.w.size()) {  // rounding past the end: the last non-empty pair
        mn = last;
        target = t.w[mn] * 0.5;
    }
    const std::size_t m = mn / nn, n = mn % nn;
    const float* c = m_lf->coefficient_data(m_channel) + (m * nn + n) * nk * nl;
    const TermPick pick =
        pick_term(c, nl, t.a.data() + t.first_a[m], t.first_a[m + 1] - t.first_a[m],
                  t.b.data() + t.first_b[n], t.first_b[n + 1] - t.first_b[n], target);
    const std::size_t ka = t.first_a[m] + pick.ia, lb = t.first_b[n] + pick.ib;
    const double u = sample_bspline_product(m_lf->basis(0), std::ptrdiff_t(m), &m_lf->basis(2),
                                            t.a[ka].j, t.beta, t.alpha * x.x, pick.frac);
    const double v = sample_bspline_product(m_lf->basis(1), std::ptrdiff_t(n), &m_lf->basis(3),
                                            t.b[lb].j, t.beta, t.alpha * x.y, unit(u_in[1]));
    const Vec3 y{u, v, m_lf->rig().z_s()};
    double radiance = 0;
    const double pa = pdf_area(t, y, x, radiance);
    return finish_li(x, y, pa, radiance);
}

LiSample LightSource::finish_li(Vec3 x, Vec3 y, double pa, double radiance) const noexcept {
    LiSample out;
    const Vec3 d = y - x;
    const double r = length(d);
    if (!(r > 0)) return out;
    const double cos_y = (x.z - y.z) / r;  // S's normal is +z
    if (!(pa > 0) || !(cos_y > 0) || !std::isfinite(pa)) return out;
    out.point = m_to_world.to_world_point(y);
    out.wi = m_to_world.to_world_dir((1.0 / r) * d);
    out.distance = r;
    out.radiance = radiance;
    out.pdf = pa * r * r / cos_y;
    return out;
}

double LightSource::pdf_li(Vec3 x_world, Vec3 wi_world) const noexcept {
    const Vec3 x = m_to_world.to_luminaire_point(x_world),
               wi = m_to_world.to_luminaire_dir(wi_world);
    if (!finite(wi) || !(wi.z < 0)) return 0.0;
    const double zs = m_lf->rig().z_s();
    const double s = (zs - x.z) / wi.z;  // along wi from x to S
    if (!(s > 0) || !std::isfinite(s) || !reachable(x)) return 0.0;
    if (m_cache) return pdf_li_cached(x, wi);
    Terms t;
    if (!terms(x, t)) return 0.0;
    const Vec3 y = x + s * wi;
    const double r = length(y - x);
    const double cos_y = (x.z - zs) / r;
    double radiance = 0;
    const double pa = pdf_area(t, y, x, radiance);
    return pa > 0 && cos_y > 0 ? pa * r * r / cos_y : 0.0;
}

double LightSource::li(Vec3 x_world, Vec3 wi_world) const noexcept {
    const Vec3 x = m_to_world.to_luminaire_point(x_world),
               wi = m_to_world.to_luminaire_dir(wi_world);
    if (!finite(x) || !finite(wi) || !(x.z - m_lf->rig().z_s() > 0)) return 0.0;
    return m_lf->radiance_through(x, -1.0 * wi, m_channel);
}

double LightSource::pdf_pos_lum(double u, double v) const noexcept {
    const UniformBSpline &bu = m_lf->basis(0), &bv = m_lf->basis(1);
    double wu[kMaxDegree + 1], wv[kMaxDegree + 1];
    const std::ptrdiff_t fu = bu.nonzero(u, wu), fv = bv.nonzero(v, wv);
    const std::ptrdiff_t nm = std::ptrdiff_t(bu.count()), nn = std::ptrdiff_t(bv.count());
    double s = 0;
    for (int a = 0; a <= bu.degree(); ++a)
        for (int b = 0; b <= bv.degree(); ++b) {
            const std::ptrdiff_t m = fu + a, n = fv + b;
            if (m < 0 || n < 0 || m >= nm || n >= nn || wu[a] * wv[b] == 0) continue;
            s += m_marginal_s[std::size_t(m * nn + n)] * wu[a] * wv[b];
        }
    return s / (bu.spacing() * bv.spacing());
}

LeSample LightSource::sample_le(const double u_in[5]) const noexcept {
    LeSample out;
    if (m_emission->empty()) return out;
    double u[5];
    for (int d = 0; d < 5; ++d) u[d] = unit(u_in[d]);
    // One uniform for the alias table: its index part and, given the index, its fraction.
    const double n = double(m_lf->basis(0).count() * m_lf->basis(1).count() *
                            m_lf->basis(2).count() * m_lf->basis(3).count());
    const double scaled = u[0] * n;
    const double pick[2] = {u[0], scaled - std::floor(scaled)};
    const std::size_t i = m_emission->pick(pick);
    const std::size_t nl = m_lf->basis(3).count(), nk = m_lf->basis(2).count(),
                      nn = m_lf->basis(1).count();
    const std::size_t l = i % nl, k = (i / nl) % nk, nv = (i / (nl * nk)) % nn,
                      m = i / (nl * nk * nn);
    const std::ptrdiff_t idx[4] = {std::ptrdiff_t(m), std::ptrdiff_t(nv), std::ptrdiff_t(k),
                                   std::ptrdiff_t(l)};
    double c[4];
    for (int a = 0; a < 4; ++a)
        c[a] = sample_bspline_product(m_lf->basis(a), idx[a], nullptr, 0, 0.0, 0.0, u[1 + a]);
    const Ray r = m_lf->ray(c[0], c[1], c[2], c[3]);
    const Ray world = m_to_world.to_world({r.origin, normalize(r.direction)});
    const auto pd = pdf_le(world);
    out.ray = world;
    out.radiance = m_lf->radiance(r, m_channel);
    out.pdf_pos = pd[0];
    out.pdf_dir = pd[1];
    const double cos = std::fabs(normalize(r.direction).z);
    out.weight = pd[0] > 0 && pd[1] > 0 ? out.radiance * cos / (pd[0] * pd[1]) : 0.0;
    return out;
}

std::array<double, 2> LightSource::pdf_le(const Ray& world) const noexcept {
    const Ray r = m_to_world.to_luminaire(world);
    double c[4], g = 0;
    if (!finite(r.origin) || !finite(r.direction) || !m_lf->crossing(r, c, g)) return {0.0, 0.0};
    const double pos = pdf_pos_lum(c[0], c[1]);
    const double p4 = m_emission->pdf(c[0], c[1], c[2], c[3]);  // per m⁴ of (u, v, s, t)
    if (!(pos > 0) || !(p4 > 0)) return {0.0, 0.0};
    // dA_M = (r²/cos θ) dω with r = Δ/cos θ: per unit solid angle, p4/pos · Δ²/cos³θ.
    const double cos = std::fabs(normalize(r.direction).z), gap = m_lf->rig().gap();
    return {pos, p4 / pos * gap * gap / (cos * cos * cos)};
}

std::array<double, 6> LightSource::bounds() const noexcept {
    const EmittingSurface s = surface();
    std::array<double, 6> b{
        {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
         std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
         -std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()}};
    for (const Vec3 p :
         {s.corner, s.corner + s.edge_u, s.corner + s.edge_v, s.corner + s.edge_u + s.edge_v}) {
        const double v[3] = {p.x, p.y, p.z};
        for (int a = 0; a < 3; ++a) {
            b[std::size_t(a)] = std::min(b[std::size_t(a)], v[a]);
            b[std::size_t(a) + 3] = std::max(b[std::size_t(a) + 3], v[a]);
        }
    }
    return b;
}

EmittingSurface LightSource::surface() const noexcept {
    const Interval du = m_lf->basis(0).domain(), dv = m_lf->basis(1).domain();
    const double z = m_lf->rig().z_s();
    EmittingSurface s;
    s.corner = m_to_world.to_world_point({du.lo, dv.lo, z});
    s.edge_u = m_to_world.to_world_dir({du.hi - du.lo, 0, 0});
    s.edge_v = m_to_world.to_world_dir({0, dv.hi - dv.lo, 0});
    s.normal = m_to_world.to_world_dir({0, 0, 1});
    return s;
}

namespace {

// f(i0, i1) over [0, n) in chunks of 4096, on `threads` threads (parallel.h): each chunk
// writes its own rows, so the results do not depend on the thread count.
template <typename F>
void in_chunks(std::size_t n, int threads, F f) {
    constexpr std::size_t kChunk = 4096;
    const std::uint64_t chunks = (n + kChunk - 1) / kChunk;
    if (thread_count(threads) == 1 || chunks <= 1) return f(std::size_t(0), n);
    parallel_chunks(chunks, threads, [&](int, std::uint64_t c) {
        f(std::size_t(c) * kChunk, std::min(n, std::size_t(c + 1) * kChunk));
    });
}

}  // namespace

void LightSource::sample_li(const Vec3* x, const double* u, std::size_t n, LiSample* out,
                            int threads) const {
    in_chunks(n, threads, [&](std::size_t i0, std::size_t i1) {
        for (std::size_t i = i0; i < i1; ++i) out[i] = sample_li(x[i], u + 2 * i);
    });
}

void LightSource::pdf_li(const Vec3* x, const Vec3* wi, std::size_t n, double* out,
                         int threads) const {
    in_chunks(n, threads, [&](std::size_t i0, std::size_t i1) {
        for (std::size_t i = i0; i < i1; ++i) out[i] = pdf_li(x[i], wi[i]);
    });
}

void LightSource::li(const Vec3* x, const Vec3* wi, std::size_t n, double* out, int threads) const {
    in_chunks(n, threads, [&](std::size_t i0, std::size_t i1) {
        for (std::size_t i = i0; i < i1; ++i) out[i] = li(x[i], wi[i]);
    });
}

void LightSource::sample_le(const double* u, std::size_t n, LeSample* out, int threads) const {
    in_chunks(n, threads, [&](std::size_t i0, std::size_t i1) {
        for (std::size_t i = i0; i < i1; ++i) out[i] = sample_le(u + 5 * i);
    });
}

}  // namespace nearfield
