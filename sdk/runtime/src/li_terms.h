#pragma once
// The pieces of sample_li shared by the exact sampler (light_source.cpp) and the cached one
// (li_cache.cpp): the distribution of the light arriving at one point, and the draws from it.
// Private to the runtime (not installed).

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "nearfield/light_field.h"
#include "nearfield/light_source.h"
#include "nearfield/overlap.h"

namespace nearfield {

// A wall closer to S than this has α = Δ/(z − z_S) beyond what the overlaps resolve
// (light_field.cpp's wall limit).
constexpr double kMinGap_m = 1e-6;

// [0, 1), NaN to 0 (the samplers' rule for uniforms from any source).
double unit_interval(double x) noexcept;

// The distribution of sample_li at one point: the overlaps of the S functions with the M
// functions the rays to x cross, grouped by S function, and the |L|-weighted term sums.
struct LightSource::Terms {
    double alpha = 0, beta = 0, x = 0, y = 0;
    // Per S function m (resp. n): its overlaps, entries [first[m], first[m + 1]) of a (b).
    std::vector<std::size_t> first_a, first_b;
    std::vector<OverlapEntry> a, b;
    std::vector<double> w;  // W_mn = Σ_kl |L_mnkl| A_mk B_nl, [m][n]
    double z = 0;           // Σ W_mn
};

// The S pairs that carry light: `mass` (nm·nn, or null for all) is Σ_kl|L_mnkl| per pair,
// and the rows m0 ≤ m < m1, n0 ≤ n < n1 hold every pair with mass (most of S is dark for a
// lamp smaller than the rig's screen). Points into the vector lit_pairs() was given.
struct LitPairs {
    const double* mass = nullptr;
    std::size_t m0 = 0, m1 = SIZE_MAX, n0 = 0, n1 = SIZE_MAX;
};
LitPairs lit_pairs(const std::vector<double>& mass, std::size_t nm, std::size_t nn) noexcept;

// The distribution at x (luminaire frame) of the file's channel; false when no light of the
// file reaches x (x not beyond S, non-finite, outside every ray) or memory ran out. Pairs
// without mass in `lit` are skipped, rows outside its ranges not computed.
bool li_terms(const LightField& lf, int channel, Vec3 x, LightSource::Terms& t,
              const LitPairs& lit = {}) noexcept;

// Within the S pair (m, n), whose coefficients [k][l] start at `row0`: the term (k, l) drawn
// by |L_mnkl|·A_mk·B_nl from `target` ∈ [0, W_mn), a[0…na) and b[0…nb) the pair's overlaps.
// Returns the chosen entries and the target's remainder as a fraction of the term.
struct TermPick {
    std::size_t ia = 0, ib = 0;
    double frac = 0.5;
};
TermPick pick_term(const float* row0, std::size_t nl, const OverlapEntry* a, std::size_t na,
                   const OverlapEntry* b, std::size_t nb, double target) noexcept;

// The cached sampler's nodes for a file's channel (li_cache.cpp).
std::shared_ptr<LightSource::Cache> make_li_cache(std::shared_ptr<const LightField> lf, int channel,
                                                  const LiSamplerSettings& s,
                                                  std::vector<double> pair_mass);

}  // namespace nearfield
