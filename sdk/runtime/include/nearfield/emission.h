#pragma once
/// \file emission.h
/// Photon emission from a light field (docs/DESIGN.md §2). Because 1/g cancels the étendue, the
/// flux of basis function i is exactly L_i·h⁴, so emission is exact:
/// - EmissionSampler (signed): pick i with probability |L_i|/Σ|L|, draw u ~ Φ_m, v ~ Φ_n,
///   s ~ Φ_k, t ~ Φ_l (each a sum of p+1 uniforms); the photon is the ray from (u,v) on S
///   through (s,t) on M with power sign(L_i)·Σ|L|h⁴. The mean power is the flux, unbiased.
/// - PositiveSampler: rays distributed exactly as max(L̃, 0), equal weights, by accepting
///   draws of the |L| mixture with probability max(L̃,0)/Σ|L_i|Ψ_i ≤ 1 (for ray files).

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <vector>

#include "nearfield/light_field.h"
#include "nearfield/rng.h"
#include "nearfield/vec3.h"

namespace nearfield {

/// An emitted photon: origin on S (m), unit direction, power (W or lm; signed).
struct Photon {
    Vec3 origin;
    Vec3 direction;
    double power = 0;
};

class EmissionSampler {
  public:
    /// Builds an alias table over |L| of one channel, O(count). Keeps a reference to `lf`.
    explicit EmissionSampler(const LightField& lf, int channel = 0);

    /// Support of one coefficient's basis function: [lo, hi] on u, v, s and t (m).
    using SupportBox = std::array<Interval, 4>;
    /// The same sampler restricted to the coefficients whose support `keep` accepts (the
    /// others get probability 0): it draws only rays that may reach some region — the
    /// renderer's caustic pass keeps those that can hit a mirror. Photons carry
    /// sign·Σ_kept|L|h⁴, so any quantity the left-out coefficients cannot reach is estimated
    /// without bias. Planar files only (InvalidArgument otherwise). Nothing kept: empty().
    EmissionSampler(const LightField& lf, int channel,
                    const std::function<bool(const SupportBox&)>& keep);

    /// True when no coefficient is kept (a restricted sampler that must not be sampled).
    bool empty() const noexcept { return !(m_abs_sum > 0); }
    /// Fraction of Σ|L| the sampler draws from (1 unless restricted).
    double kept_fraction() const noexcept { return m_kept_fraction; }

    /// Uniforms one sample consumes: 2 (alias table) + 2·(pS+1) + 2·(pM+1).
    int dimensions() const noexcept { return m_dims; }
    /// A photon from dimensions() uniforms in [0, 1) from any source. Values outside (1.0,
    /// negative, NaN) are taken to the nearest end of [0, 1), NaN to 0.
    Photon sample(const double* u) const noexcept;
    Photon sample(Rng& rng) const noexcept;
    /// count photons at once, photon j from the dimensions() uniforms at u + j·stride (the
    /// same photons as one sample() each, drawn faster: the table reads overlap).
    void sample(const double* u, std::size_t stride, std::size_t count, Photon* out) const noexcept;

    /// Σ|L|·h⁴: the magnitude of every photon's power.
    double abs_flux() const noexcept { return m_abs_flux; }
    /// Σ L·h⁴: the mean photon power.
    double flux() const noexcept { return m_flux; }
    /// Probability of picking coefficient i (index in [m][n][k][l] order); 0 past the end.
    double index_pdf(std::size_t i) const noexcept;
    /// Density of the sampled (u, v, s, t) in 1/m⁴: Σ_i |L_i|/Σ|L| · Φ_mΦ_nΦ_kΦ_l / h⁴.
    double pdf(double u, double v, double s, double t) const noexcept;

    /// Coefficient index of the sample drawn from these uniforms (for tests).
    std::size_t pick(const double* u) const noexcept;

  private:
    const LightField& m_lf;
    int m_channel, m_dims;
    // Alias table entry j over the coefficients drawn from (non-zero and kept, in index
    // order): draw `index` with probability prob, else `alias`; bit 0 of `negative` is the
    // sign of the first, bit 1 that of the second. The coefficient indices ride in the
    // entry, so a draw reads one entry and no coefficient.
    struct AliasEntry {
        float prob;
        std::uint32_t negative;
        std::uint64_t index, alias;
    };
    struct Pick {
        std::size_t index;
        bool negative;
    };
    std::size_t entry_of(double u0) const noexcept;
    Pick resolve(std::size_t entry, double u1) const noexcept;
    Photon photon(const Pick& p, const double* u) const noexcept;
    // |L_i| as drawn: the file's coefficient where kept (m_kept: a restricted sampler's
    // bit per coefficient; empty when every coefficient is kept), else 0.
    double drawn_abs(std::size_t i) const noexcept;
    std::vector<AliasEntry> m_table;
    std::vector<bool> m_kept;
    const float* m_coef = nullptr;  // the channel's coefficients, [m][n][k][l]
    void build(const std::function<bool(const SupportBox&)>* keep);
    double m_abs_sum = 0, m_abs_flux = 0, m_flux = 0, m_kept_fraction = 1;
    bool m_restricted = false;
    std::size_t m_n[4] = {0, 0, 0, 0};
};

class PositiveSampler {
  public:
    explicit PositiveSampler(const LightField& lf, int channel = 0);
    /// Draw until a ray is accepted (at most max_tries draws; returns false if none was).
    /// The photon's power is left 0: every accepted ray has the same weight, positive_flux()/N.
    bool sample(Rng& rng, Photon& out, int max_tries = 1000) const noexcept;
    /// Accepted / drawn so far, over all calls from all threads. The counts are atomic:
    /// sample() may be called from many threads at once, and the totals (hence
    /// positive_flux()) depend only on the draws made, not on their interleaving.
    double acceptance_rate() const noexcept {
        const std::uint64_t drawn = m_drawn.load(std::memory_order_relaxed);
        return drawn ? double(m_accepted.load(std::memory_order_relaxed)) / double(drawn) : 0.0;
    }
    /// ∫max(L̃,0)·g = Σ|L|h⁴ · acceptance probability, estimated from the draws so far.
    double positive_flux() const noexcept { return m_signed.abs_flux() * acceptance_rate(); }

  private:
    const LightField& m_lf;
    EmissionSampler m_signed;
    int m_channel;
    mutable std::atomic<std::uint64_t> m_drawn{0}, m_accepted{0};
};

}  // namespace nearfield
