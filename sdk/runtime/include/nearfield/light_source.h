#pragma once
/// \file light_source.h
/// A light field as a path tracer's light source, in the shape renderers already use
/// (pbrt-v4's Light: SampleLi / PDF_Li / L / SampleLe / PDF_Le / Phi / Bounds; Mitsuba 3's
/// Emitter: sample_direction / pdf_direction / eval / sample_ray / bbox).
///
/// Next-event estimation follows the light arriving at the shading point x. For a planar
/// file, the irradiance on a plane through x facing the luminaire is exactly
///     E(x) = α² Σ_mnkl L_mnkl A_mk(x) B_nl(y),  A_mk = ∫Φ_m(u) Φ_k((1−α)u + αx) du,
/// α = Δ/(z − z_S) (light_field.h, the wall quadrature). sample_li draws a term (m, n, k, l)
/// with probability |L_mnkl|·A_mk·B_nl / Z(x) (Z the sum over all terms), then u from the
/// density Φ_m(u)Φ_k((1−α)u + αx)/A_mk and v likewise, each by inverting its exact CDF. The
/// density of the point y = (u, v, z_S) on S is then
///     p_A(y) = Σ_terms |L|·Φ_m Φ_n Φ_k Φ_l / Z(x) = g · L̃_|L|(y → x) / Z(x),
/// the |L| mixture's radiance along y → x times the geometric term g = cos⁴θ/Δ². So the
/// estimator L̃ cos θ_x / p_ω is constant — zero variance — for a non-negative file and a
/// receiver facing +z, and stays unbiased for signed files (p > 0 wherever L̃ ≠ 0: a term
/// non-zero at y has a positive overlap). Lu, Pacanowski and Granier (2015) and Atanasov and
/// Koylazov (2025) importance-sample measured luminaires by the radiance reaching x in the
/// same spirit; here the distribution is the light field's own basis, built per point in
/// O(N_S · b_M²) (b_M: the M functions one S function's rays reach through x, ~3 at the
/// screen's distance, more near S).
///
/// Measures: sample_li's pdf and pdf_li are per unit solid angle at x (1/sr); sample_le's
/// pdf_pos per unit area of S (1/m²) and pdf_dir per unit solid angle of the direction given
/// the origin (1/sr). Positions and directions are in the world frame of `to_world`
/// (identity: the luminaire frame, origin at the source, optical axis +z, metres).
///
/// Two samplers for sample_li (LiSampling). `Exact` builds the distribution above at every
/// call: zero variance on a non-negative file, but O(N_S · b_M²) per fresh point (49–284 µs
/// on the headlight). `Cached` (the default) builds the same exact distribution once per node
/// of a grid over receiver space and reuses it: the grid is regular in (α, αx, αy), the
/// coordinates the distribution depends on (a ray from u on S reaches M at
/// s = (1 − α)u + αx), spaced `cell`·h_M in αx and αy and `cell`·h_M / U in α (U the largest
/// |u| of the S domain), so that the rays of neighbouring nodes cross M within cell·h_M of
/// each other. At x, one of the four corners of x's cell in the nearest α layer is chosen
/// with its bilinear weight in (αx, αy) and the point y drawn from that node's
/// distribution; with probability `defensive` (and always where
/// no corner receives light) y is drawn instead from the S marginal Σ_kl|L_mnkl| Φ_m Φ_n,
/// which is positive wherever any ray of the file starts, so the estimator stays unbiased
/// for every x. The density is the mixture, evaluated exactly:
///     p_A(y | x) = (1 − ε) Σ_c w_c(x) p_A(y | x_c) + ε p_S(y),
/// one |L|-mixture radiance per corner (light_field.h) — so pdf_li is the exact density of
/// what sample_li draws, as MIS needs. Nodes are built on first use, by any thread (a
/// sharded map, readers shared), and kept up to `max_cache_bytes`; past it a node is built
/// for the call and dropped (same samples, slower). bench_light_source measures the trade.
/// Both samplers first test whether any ray of the file can reach x at all (it must start in
/// the box on S of the functions that carry light and cross M in theirs): a point outside
/// that frustum gets pdf = 0 at once and builds no node — most of a room lit by a beam.
///
/// Planar files only for now: a cylindrical file is refused by the constructor.
///
/// Thread safety: every member function is const and touches no shared mutable state; one
/// LightSource may be used from any number of threads at once. It holds the LightField by
/// shared ownership, so copies and moves of either never dangle.

#include <array>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "nearfield/emission.h"
#include "nearfield/light_field.h"
#include "nearfield/transform.h"
#include "nearfield/vec3.h"

namespace nearfield {

/// A point of the luminaire sampled as seen from x (next-event estimation).
struct LiSample {
    Vec3 point;           ///< y on S (world, m)
    Vec3 wi;              ///< unit direction from x towards y (world)
    double distance = 0;  ///< |y − x| (m): the shadow ray's length
    double radiance = 0;  ///< L̃ of the light travelling y → x (signed for a signed file)
    double pdf = 0;       ///< per unit solid angle at x (1/sr); 0 when the file sends no light to x
};

/// An emitted ray (light tracing, photon mapping, BDPT, VCM).
struct LeSample {
    Ray ray;              ///< origin on S, unit direction (world)
    double radiance = 0;  ///< L̃ along the ray (signed)
    double pdf_pos = 0;   ///< of the origin, per unit area of S (1/m²)
    double pdf_dir = 0;   ///< of the direction given the origin, per unit solid angle (1/sr)
    /// radiance·cos θ / (pdf_pos·pdf_dir): the ray's power (W or lm); its mean over samples is
    /// power(). Equals Σ|L|h⁴ times L̃/L̃_|L| (its magnitude is Σ|L|h⁴ on a non-negative file).
    double weight = 0;
};

/// The emitting surface: the S rectangle of the file's basis domain (every ray the file holds
/// leaves it), with `corner` and edges `edge_u`, `edge_v` (world), emitting towards `normal`.
struct EmittingSurface {
    Vec3 corner, edge_u, edge_v, normal;
    double area() const noexcept { return length(cross(edge_u, edge_v)); }
};

/// How sample_li chooses the point of the luminaire (this file's comment).
enum class LiSampling {
    Cached,  ///< per-node distributions over receiver space, reused (the default)
    Exact,   ///< the distribution of each point built for it (zero variance, O(N_S·b_M²))
};

/// "cached" or "exact" (InvalidArgument otherwise), and back.
LiSampling li_sampling(const std::string& name);
const char* to_string(LiSampling s) noexcept;

/// The settings of sample_li's sampler (this file's comment).
struct LiSamplerSettings {
    LiSampling method = LiSampling::Cached;  ///< Cached (default) or Exact
    /// Cached: the node spacing in units of the M spacing h_M (0.05 … 8). Measured by
    /// bench_light_source (docs/LIGHT_SOURCE.md): the per-point variance grows and the build
    /// cost falls with it. On the small non-negative files at 1.2–10 m (defensive 0.002),
    /// median relative std a sample 0.005–0.008 at 0.5, 0.008–0.019 at 1, 0.02–0.05 at 2,
    /// with 3.5–4× fewer nodes each step: 1 keeps the noise near an area light's (0.007 for
    /// Mitsuba's disk at 1.2 m) at a quarter of 0.5's nodes, which a render builds once per
    /// region it lights (each costs as much as one exact sample: 0.1–0.6 ms).
    double cell = 1.0;
    /// Cached: the share of samples drawn from the S marginal (0.001 … 0.5): the floor of
    /// the density where the nodes' distributions miss x's light. Most marginal samples
    /// land where x receives little, so the per-point variance grows about ∝ ε; measured by
    /// bench_light_source on the small non-negative disk at 1.2–10 m (median relative std a
    /// sample): 0.20 at 0.05, 0.09 at 0.01, 0.011 at 0.002. Smaller ε, rarer but larger
    /// outliers where the corners miss light (a weight of up to 1/ε times the mean).
    double defensive = 0.002;
    /// Cached: the memory the nodes may keep (bytes); beyond it nodes are rebuilt per call.
    std::size_t max_cache_bytes = std::size_t(512) << 20;
};

/// What the cached sampler holds (for reports and benchmarks).
struct LiCacheStats {
    std::size_t nodes = 0;      ///< nodes built and kept (lit or dark)
    std::size_t lit_nodes = 0;  ///< of which receive light
    std::size_t bytes = 0;      ///< their memory
    std::size_t transient = 0;  ///< nodes built for one call only (the cache was full)
};

/// A light field as a path tracer's light source (this file's comment: the sampling, the
/// measures of the pdfs, thread safety).
class LightSource {
  public:
    /// Uniforms consumed by sample_li and sample_le.
    static constexpr int kLiDimensions = 2;
    static constexpr int kLeDimensions = 5;

    /// Throws InvalidArgument for a null or cylindrical light field, a channel it lacks or
    /// sampler settings out of range.
    explicit LightSource(std::shared_ptr<const LightField> lf, int channel = 0,
                         LuminaireTransform to_world = {}, LiSamplerSettings li = {});

    const LightField& light_field() const noexcept { return *m_lf; }
    /// The light field, shared (for another LightSource of the same file).
    const std::shared_ptr<const LightField>& light_field_ptr() const noexcept { return m_lf; }
    const LuminaireTransform& to_world() const noexcept { return m_to_world; }
    int channel() const noexcept { return m_channel; }
    /// The settings of sample_li's sampler (LiSamplerSettings).
    const LiSamplerSettings& li_settings() const noexcept { return m_li; }
    /// The cached sampler's nodes so far (zeros for the exact sampler). Copies of a
    /// LightSource share one cache.
    LiCacheStats cache_stats() const noexcept;

    /// A point y of the luminaire as seen from `x` (world) from two uniforms in [0, 1) (values
    /// outside, NaN included, are taken to the nearest end). pdf = 0 (and the rest zero) when
    /// no light of the file reaches x: x not beyond S, outside every measured ray, non-finite.
    LiSample sample_li(Vec3 x, const double u[2]) const noexcept;
    /// sample_li's density of the direction `wi` (world, any length > 0, from x towards the
    /// light) at x, per unit solid angle; 0 where it cannot sample wi.
    double pdf_li(Vec3 x, Vec3 wi) const noexcept;
    /// The radiance arriving at x from direction wi (the light travelling along −wi through
    /// x), 0 for light the file does not hold or for x not beyond S.
    double li(Vec3 x, Vec3 wi) const noexcept;

    /// An emitted ray from five uniforms: one picks the basis function (alias table, its
    /// fraction the coin), four invert the CDFs of Φ_m, Φ_n, Φ_k, Φ_l.
    LeSample sample_le(const double u[5]) const noexcept;
    /// sample_le's densities of `ray` (world; any point of its line): {pdf_pos, pdf_dir};
    /// {0, 0} for a ray the file does not hold.
    std::array<double, 2> pdf_le(const Ray& ray) const noexcept;

    /// The file's flux in this channel (W or lm): Σ L·h⁴.
    double power() const noexcept { return m_lf->flux(m_channel); }
    /// World axis-aligned box {xmin, ymin, zmin, xmax, ymax, zmax} of the emitting surface.
    std::array<double, 6> bounds() const noexcept;
    /// The emitting surface in the world (a BSDF-sampled ray that hits it from its front
    /// sees li()).
    EmittingSurface surface() const noexcept;
    /// Whether the file measured some light leaving in direction `dir` (world).
    bool covers(Vec3 dir) const noexcept {
        return m_lf->covers_direction(m_to_world.to_luminaire_dir(dir));
    }

    /// Batched forms: n points (and 2n uniforms, x-major), n rays, n samples of 5 uniforms,
    /// on `threads` threads (threads.h: 0 the default count; 1, the default, the caller's
    /// alone — a renderer calling from its own pool). The results are those of the calls one
    /// by one, whatever the thread count (a wavefront renderer's batch: a whole image's
    /// shading points in one call). Throws InvalidArgument for a thread count out of range.
    void sample_li(const Vec3* x, const double* u, std::size_t n, LiSample* out,
                   int threads = 1) const;
    /// n samples at one point (2n uniforms), by the source's method: for the exact sampler
    /// the point's distribution, the costly part (O(N_S·b_M²)), is built once for all of
    /// them — several shadow rays per shading point.
    void sample_li(Vec3 x, const double* u, std::size_t n, LiSample* out) const noexcept;
    void pdf_li(const Vec3* x, const Vec3* wi, std::size_t n, double* out, int threads = 1) const;
    void li(const Vec3* x, const Vec3* wi, std::size_t n, double* out, int threads = 1) const;
    void sample_le(const double* u, std::size_t n, LeSample* out, int threads = 1) const;

    struct Terms;  // the per-point distribution of sample_li (li_terms.h)
    class Cache;   // the cached sampler's nodes (li_cache.cpp)

  private:
    bool terms(Vec3 x_lum, Terms& t) const noexcept;
    LiSample sample_from(const Terms& t, Vec3 x_lum, const double u[2]) const noexcept;
    double pdf_area(const Terms& t, Vec3 y_lum, Vec3 x_lum, double& radiance) const noexcept;
    double pdf_pos_lum(double u, double v) const noexcept;
    LiSample sample_li_cached(Vec3 x_lum, const double u[2]) const noexcept;
    double pdf_li_cached(Vec3 x_lum, Vec3 wi_lum) const noexcept;
    LiSample finish_li(Vec3 x_lum, Vec3 y_lum, double pdf_area, double radiance) const noexcept;
    // (u, v) on S from the S marginal (the defensive part), from a uniform pair.
    void sample_marginal(const double u[2], double& us, double& vs) const noexcept;
    // Whether any ray of the file may reach x (luminaire frame): one starting in the box of
    // the S functions that carry light and crossing M in the box of the M functions that
    // do. False means no light reaches x (a necessary condition, so never a wrong 0).
    bool reachable(Vec3 x_lum) const noexcept;

    std::shared_ptr<const LightField> m_lf;
    int m_channel;
    LuminaireTransform m_to_world;
    std::shared_ptr<const EmissionSampler>
        m_emission;  // the alias table over |L| (refers to *m_lf, kept alive here)
    std::vector<double> m_marginal_s;  // Σ_kl |L_mnkl| / Σ|L| per (m, n): the origin's distribution
    std::vector<double> m_marginal_cdf;  // its running sum (the defensive part's pick)
    // The S rows that hold every pair with light: m0, m1 (u) and n0, n1 (v), half-open.
    std::array<std::size_t, 4> m_lit_rows{};
    // The boxes of reachable(): u, v on S and s, t on M (m); empty (lo > hi) for a dark file.
    Interval m_reach_u{1, 0}, m_reach_v{1, 0}, m_reach_s{1, 0}, m_reach_t{1, 0};
    LiSamplerSettings m_li;
    std::shared_ptr<Cache> m_cache;  // the cached sampler's nodes; shared by copies
};

/// Draw x from the density ∝ Φ_i(x)·Ψ_j(β x + γ) (psi = nullptr: Φ_i alone) by inverting
/// its CDF at xi ∈ [0, 1): the product is a polynomial between the knots of Φ_i and the
/// preimages of Ψ_j's knots; on each piece it is one polynomial of degree p + q, built from
/// the two segments' polynomials and integrated exactly, and the piece holding xi is inverted
/// by safeguarded Newton steps to a relative 1e-13 of the support. Returns the
/// centre of Φ_i's support if the product vanishes. Also gives ∫Φ_iΨ_j (the normaliser) in
/// `integral` when non-null.
double sample_bspline_product(const UniformBSpline& phi, std::ptrdiff_t i,
                              const UniformBSpline* psi, std::ptrdiff_t j, double beta,
                              double gamma, double xi, double* integral = nullptr) noexcept;

}  // namespace nearfield
