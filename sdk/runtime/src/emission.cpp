#include "nearfield/emission.h"

#include <algorithm>
#include <cmath>

#include "nearfield/error.h"

namespace nearfield {

EmissionSampler::EmissionSampler(const LightField& lf, int channel) : m_lf(lf), m_channel(channel) {
    build(nullptr);
    if (!(m_abs_sum > 0))
        throw Error("the light field emits nothing (all coefficients are zero)", {},
                    "coefficients");
}

EmissionSampler::EmissionSampler(const LightField& lf, int channel,
                                 const std::function<bool(const SupportBox&)>& keep)
    : m_lf(lf), m_channel(channel), m_restricted(true) {
    if (!lf.planar())
        throw InvalidArgument("light field", "a planar light field (a restricted sampler)",
                              "a cylindrical one");
    build(&keep);
}

void EmissionSampler::build(const std::function<bool(const SupportBox&)>* keep) {
    const LightField& lf = m_lf;
    if (m_channel < 0 || m_channel >= lf.channels())
        throw InvalidArgument("channel", "0…" + std::to_string(lf.channels() - 1),
                              std::to_string(m_channel));
    for (int a = 0; a < 4; ++a) m_n[a] = lf.basis(a).count();
    m_dims = 2 + 2 * (lf.basis(0).degree() + 1) + 2 * (lf.basis(2).degree() + 1);
    m_coef = lf.coefficient_data(m_channel);
    const std::size_t n = m_n[0] * m_n[1] * m_n[2] * m_n[3];
    // The table holds only the coefficients drawn from: a non-negative file refined on S is
    // mostly zeros (the demo's headlight: 5.4·10⁵ non-zero of 1.5·10⁸), and a dense table of
    // 8 bytes a coefficient plus |L| as floats took 1.8 GB to draw from 0.4% of it.
    std::vector<std::uint64_t> drawn;
    if (keep) m_kept.assign(n, false);
    double sum = 0, all = 0;
    std::size_t i = 0;
    SupportBox box;
    for (std::size_t m = 0; m < m_n[0]; ++m) {
        box[0] = lf.basis(0).support(std::ptrdiff_t(m));
        for (std::size_t nn = 0; nn < m_n[1]; ++nn) {
            box[1] = lf.basis(1).support(std::ptrdiff_t(nn));
            for (std::size_t k = 0; k < m_n[2]; ++k) {
                box[2] = lf.basis(2).support(std::ptrdiff_t(k));
                for (std::size_t l = 0; l < m_n[3]; ++l, ++i) {
                    const double c = m_coef[i];
                    all += std::fabs(c);
                    if (c == 0) continue;
                    if (keep) {
                        box[3] = lf.basis(3).support(std::ptrdiff_t(l));
                        if (!(*keep)(box)) continue;
                        m_kept[i] = true;
                    }
                    drawn.push_back(i);
                    m_abs_sum += std::fabs(c);
                    sum += c;
                }
            }
        }
    }
    const double h4 = lf.basis(0).spacing() * lf.basis(1).spacing() * lf.basis(2).spacing() *
                      lf.basis(3).spacing();
    m_abs_flux = m_abs_sum * h4;
    m_flux = sum * h4;
    m_kept_fraction = all > 0 ? m_abs_sum / all : 0.0;
    if (!(m_abs_sum > 0)) return;
    // Vose's alias method: O(1) draws, one table entry (24 bytes) a draw.
    const std::size_t nz = drawn.size();
    if (nz > (std::size_t(1) << 31))
        throw InvalidArgument(
            "light field",
            "at most 2^31 non-zero coefficients a channel (the emission sampler's table)",
            std::to_string(nz));
    std::vector<double> scaled(nz);
    std::vector<std::uint32_t> small, large, alias(nz);
    std::vector<float> prob(nz, 1.0f);
    for (std::size_t j = 0; j < nz; ++j) {
        alias[j] = std::uint32_t(j);
        scaled[j] = std::fabs(double(m_coef[drawn[j]])) * double(nz) / m_abs_sum;
        (scaled[j] < 1.0 ? small : large).push_back(std::uint32_t(j));
    }
    while (!small.empty() && !large.empty()) {
        const std::uint32_t sm = small.back(), l = large.back();
        small.pop_back();
        prob[sm] = float(scaled[sm]);
        alias[sm] = l;
        scaled[l] -= 1.0 - scaled[sm];
        if (scaled[l] < 1.0) {
            large.pop_back();
            small.push_back(l);
        }
    }
    m_table.resize(nz);
    for (std::size_t j = 0; j < nz; ++j) {
        const std::uint64_t self = drawn[j], other = drawn[alias[j]];
        m_table[j] = {prob[j],
                      std::uint32_t((m_coef[self] < 0 ? 1u : 0u) | (m_coef[other] < 0 ? 2u : 0u)),
                      self, other};
    }
}

double EmissionSampler::drawn_abs(std::size_t i) const noexcept {
    const std::size_t n = m_n[0] * m_n[1] * m_n[2] * m_n[3];
    if (i >= n || (!m_kept.empty() && !m_kept[i])) return 0.0;
    return std::fabs(double(m_coef[i]));
}

namespace {

// A uniform as the samplers use it: in [0, 1). Renderers pass 0, values that round to 1 and,
// by mistake, NaN or numbers outside: those are taken to the nearest end (NaN to 0), never
// converted to an index out of range (undefined behaviour) or carried into the photon.
double unit(double x) noexcept {
    if (!(x > 0)) return 0.0;
    return x < 1 ? x : std::nextafter(1.0, 0.0);
}

}  // namespace

std::size_t EmissionSampler::entry_of(double u0) const noexcept {
    const std::size_t n = m_table.size();
    return std::min(n - 1, std::size_t(unit(u0) * double(n)));
}

EmissionSampler::Pick EmissionSampler::resolve(std::size_t i, double u1) const noexcept {
    const AliasEntry& e = m_table[i];
    if (unit(u1) < double(e.prob)) return {std::size_t(e.index), (e.negative & 1u) != 0};
    return {std::size_t(e.alias), (e.negative & 2u) != 0};
}

std::size_t EmissionSampler::pick(const double* u) const noexcept {
    return resolve(entry_of(u[0]), u[1]).index;
}

Photon EmissionSampler::photon(const Pick& p, const double* u) const noexcept {
    double x[4 * (kMaxDegree + 1)];
    for (int d = 2; d < m_dims; ++d) x[d - 2] = unit(u[d]);
    const std::size_t i = p.index;
    const std::size_t l = i % m_n[3], k = (i / m_n[3]) % m_n[2],
                      nn = (i / (m_n[3] * m_n[2])) % m_n[1], m = i / (m_n[3] * m_n[2] * m_n[1]);
    const int pS = m_lf.basis(0).degree(), pM = m_lf.basis(2).degree();
    const double uu = m_lf.basis(0).sample(std::ptrdiff_t(m), x);
    const double vv = m_lf.basis(1).sample(std::ptrdiff_t(nn), x + (pS + 1));
    const double ss = m_lf.basis(2).sample(std::ptrdiff_t(k), x + 2 * (pS + 1));
    const double tt = m_lf.basis(3).sample(std::ptrdiff_t(l), x + 2 * (pS + 1) + (pM + 1));
    const Ray r = m_lf.ray(uu, vv, ss, tt);
    return {r.origin, normalize(r.direction), p.negative ? -m_abs_flux : m_abs_flux};
}

Photon EmissionSampler::sample(const double* u) const noexcept {
    return photon(resolve(entry_of(u[0]), u[1]), u);
}

void EmissionSampler::sample(const double* u, std::size_t stride, std::size_t count,
                             Photon* out) const noexcept {
    // The table is 24 bytes a drawn coefficient (4·10⁸ bytes for the demo's signed
    // headlight): a draw is a cache miss. Prefetching a group's entries first lets their misses
    // overlap (measured on the demo's headlight, one thread: 360 ns a photon instead of 570).
    constexpr std::size_t kGroup = 16;
    for (std::size_t g = 0; g < count; g += kGroup) {
        const std::size_t end = std::min(count, g + kGroup);
        std::size_t entry[kGroup];
        for (std::size_t j = g; j < end; ++j) {
            entry[j - g] = entry_of(u[j * stride]);
            __builtin_prefetch(&m_table[entry[j - g]]);
        }
        for (std::size_t j = g; j < end; ++j)
            out[j] = photon(resolve(entry[j - g], u[j * stride + 1]), u + j * stride);
    }
}

Photon EmissionSampler::sample(Rng& rng) const noexcept {
    double u[2 + 4 * (kMaxDegree + 1)];
    for (int d = 0; d < m_dims; ++d) u[d] = rng.uniform();
    return sample(u);
}

double EmissionSampler::index_pdf(std::size_t i) const noexcept {
    return m_abs_sum > 0 ? drawn_abs(i) / m_abs_sum : 0.0;
}

double EmissionSampler::pdf(double u, double v, double s, double t) const noexcept {
    const double h4 = m_lf.basis(0).spacing() * m_lf.basis(1).spacing() * m_lf.basis(2).spacing() *
                      m_lf.basis(3).spacing();
    if (m_restricted) {
        // Σ over the kept coefficients only (|L_i| = 0 for the others): the (p+1)⁴ functions
        // non-zero at the point.
        if (!(m_abs_sum > 0)) return 0.0;
        const double x[4] = {u, v, s, t};
        double w[4][kMaxDegree + 1];
        std::ptrdiff_t first[4];
        for (int a = 0; a < 4; ++a) first[a] = m_lf.basis(a).nonzero(x[a], w[a]);
        const int p[4] = {m_lf.basis(0).degree(), m_lf.basis(1).degree(), m_lf.basis(2).degree(),
                          m_lf.basis(3).degree()};
        double sum = 0;
        for (int a = 0; a <= p[0]; ++a)
            for (int b = 0; b <= p[1]; ++b)
                for (int c = 0; c <= p[2]; ++c)
                    for (int d = 0; d <= p[3]; ++d) {
                        const double wt = w[0][a] * w[1][b] * w[2][c] * w[3][d];
                        if (wt == 0) continue;  // also every index outside the basis
                        const std::size_t i =
                            ((std::size_t(first[0] + a) * m_n[1] + std::size_t(first[1] + b)) *
                                 m_n[2] +
                             std::size_t(first[2] + c)) *
                                m_n[3] +
                            std::size_t(first[3] + d);
                        sum += drawn_abs(i) * wt;
                    }
        return sum / (m_abs_sum * h4);
    }
    const Ray r = m_lf.ray(u, v, s, t);
    double x[4], g;
    if (!m_lf.crossing(r, x, g)) return 0.0;
    // mixture_radiance = Σ|L|ΦΦΦΦ/g, so Σ|L|ΦΦΦΦ = mixture·g.
    return m_lf.mixture_radiance(r, m_channel) * g / (m_abs_sum * h4);
}

PositiveSampler::PositiveSampler(const LightField& lf, int channel)
    : m_lf(lf), m_signed(lf, channel), m_channel(channel) {}

bool PositiveSampler::sample(Rng& rng, Photon& out, int max_tries) const noexcept {
    for (int t = 0; t < max_tries; ++t) {
        const Photon p = m_signed.sample(rng);
        m_drawn.fetch_add(1, std::memory_order_relaxed);
        const Ray r{p.origin, p.direction};
        const double mix = m_lf.mixture_radiance(r, m_channel);
        if (!(mix > 0)) continue;
        const double l = m_lf.radiance(r, m_channel);
        if (l > 0 && rng.uniform() * mix < l) {
            m_accepted.fetch_add(1, std::memory_order_relaxed);
            out = p;
            out.power = 0;
            return true;
        }
    }
    return false;
}

}  // namespace nearfield
