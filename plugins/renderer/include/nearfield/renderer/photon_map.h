#pragma once
/// \file photon_map.h
/// Photon tracing with Embree and k-nearest-neighbour density estimation on diffuse
/// receivers. Photons come from the runtime's exact emission sampler (signed by default,
/// the positive sampler as an option), so the estimate is unbiased in the photon count and
/// only the kernel adds bias: a uniform square kernel over the k nearest photons in the L∞
/// norm (the smallest square around the pixel holding k photons), E ≈ Σ power / area. It
/// blurs the map by about the square's half-width h (second order where the irradiance is
/// smooth: E_est ≈ E + (h²/6)·∇²E). Signed photons need a larger k than positive ones for
/// the same noise: their variance grows with (Σ|L| / Σ L)².

#include <cstdint>
#include <string>
#include <vector>

#include "nearfield/light_field.h"
#include "nearfield/renderer/scene.h"
#include "nearfield/wall_map.h"

namespace nearfield {

/// What to simulate; the renderer's plan (decided by analyse_scene, each flag forceable).
struct RenderPlan {
    bool near_field = true;  ///< emission from the light field (else its far-field point source)
    bool interreflection = false;  ///< diffuse bounces between surfaces that see each other
    bool specular = false;         ///< mirror reflections (caustics)
    /// Photons emitted for the caustic map (Jensen 1996): with specular paths, the light
    /// that reaches a diffuse surface through mirrors only (L S+ D) is estimated from its
    /// own map, denser and with a smaller kernel than the global one, so a caustic's edge
    /// stays sharp; the global map then leaves those photons out. 0: no caustic map, the
    /// caustic is in the global map. Ignored without specular paths.
    std::uint64_t caustic_photons = 0;
    bool positive_photons = false;  ///< the positive sampler instead of signed photons
    int max_bounces = 8;
    std::string describe() const;
};

/// Decide the effects from the scene: specular paths only if a material is a mirror;
/// interreflection only if some pair of surfaces can see each other (non-coplanar surfaces
/// whose triangles face each other); near field unless every surface is beyond the far-field
/// distance `far_distance_m` from the luminaire.
RenderPlan analyse_scene(const Scene& scene, double far_distance_m);

/// A stored photon, 20 bytes (10^8 photons = 2 GB): world position (m), power, surface.
struct PhotonRecord {
    float x = 0, y = 0, z = 0;
    float power = 0;
    int surface = 0;
    /// Diffuse bounces before this hit: 0 for light that came straight from the luminaire
    /// (or through mirrors only); a path tracer that estimates direct light itself looks up
    /// the photons with 1 or more (path_trace_view).
    int diffuse = 0;
};

struct PhotonStats {
    std::uint64_t emitted = 0, stored = 0;
    std::uint64_t rays = 0;  ///< Embree intersection queries: the work the plan's effects cost
    double seconds_tracing = 0, seconds_sampling = 0;
};

/// Trace `photons` photons through the scene (multi-threaded, deterministic for a seed: the
/// same photons in the same order on every run) and keep those that land on diffuse
/// surfaces, with their power (W or lm, signed). Photons travel in groups of 8, each bounce
/// one Embree packet query (rtcIntersect8: 1.5× the single-ray rate on these incoherent
/// rays, measured in the Cornell room).
std::vector<PhotonRecord> trace_photons(const LightField& lf, const Scene& scene,
                                        const RenderPlan& plan, std::uint64_t photons,
                                        std::uint64_t seed, PhotonStats* stats = nullptr);

/// The caustic map of a plan with specular paths: `plan.caustic_photons` photons emitted
/// (another stream of the same sampler), traced only where their first hit is a mirror,
/// stored where they first reach a diffuse surface after one or more mirrors, and ended
/// there (their further diffuse bounces are the global map's). Each carries its sample's
/// power / caustic_photons, so the map is unbiased on its own and adds to the global map
/// of trace_photons() under the same plan. Empty without specular paths.
std::vector<PhotonRecord> trace_caustic_photons(const LightField& lf, const Scene& scene,
                                                const RenderPlan& plan, std::uint64_t seed,
                                                PhotonStats* stats = nullptr);

/// Irradiance on the wall plane z = w.distance_m (luminaire frame = world for the built-in
/// wall scene) at each pixel centre, from the photons on `surface`: k-nearest-neighbour
/// density estimation with a square kernel, O(log) per pixel through summed-area tables.
///
/// The kernel: the smallest axis-aligned square around the pixel centre (half-width r, on
/// a grid 4× finer than the map) holding at least k photons; E ≈ Σ power / area. Its bias is
/// that of a box filter: E_est = E + (r²/6)·∇²E + O(r⁴), so it flattens peaks and fills
/// valleys where the irradiance curves, and r grows where photons are sparse (r² ∝ k/E).
/// The noise falls as 1/√k (signed photons: times Σ|L|/ΣL). Measured on the disk wall at
/// 1.2 m (bench_renderer, k = N/1000): 10⁸ photons give 0.66% RMS of the peak; the bias
/// term is below that there. The grid reaches beyond the map as far as the photons do, up
/// to a quarter of the map each side, so a map that is a window of a larger lit wall reads
/// its edge pixels from centred boxes (on the disk's ±14° window, 3·10⁷ photons: 0.40% RMS
/// against 0.82% with boxes clipped at the window, biased by the gradient); at the grid's
/// edge a box is clipped and its area is the part inside. Memory: three tables of 8-byte
/// sums over that grid (22 MB for 241 × 241 pixels, at most 2.25× that with the margins).
///
/// k = 0 chooses k from the photons, for each pixel, and is what a caller without a reason
/// for another k should pass: of k = 16, 32, 64, … (up to an eighth of the photons on the
/// grid), the one whose estimated squared error, averaged over the pixels within twice the
/// candidate box's half-width, is least; the bias estimated from the change between k and
/// 2k, the variance from the photons' own powers. So a wall's smooth parts get a large k and
/// its edges a small one. Measured (docs/PHOTONS.md), 10⁸ photons on the small-preset disk's
/// default walls (±30°, far-field plan) against the closed form within 14°: 0.34% and 0.41%
/// RMS of the peak at 1.2 and 3 m for the exact dual (signed photons; 1.20% at both with the
/// one k for the whole map that the rule before chose, k = 65,536), 0.48% at both for its
/// non-negative projection (0.90%, 0.89%); the exact dual's near-field walls at 1.2 and 3 m
/// 0.28% and 0.34% (1.40%, 1.61%). On the headlight's 3 and 25 m walls (2.5·10⁷ photons,
/// lit region) 0.22–0.60%, 10–23% below the single k's error and below the best fixed k's.
/// Deterministic: the same map and k for the same photons, whatever the thread count.
///
/// Returns k itself when k > 0; with k = 0 the median of the pixels' k over the lit region
/// (the estimate above 5% of its peak). `k_per_pixel`, when given, receives each pixel's k
/// (row-major like w.values). Throws InvalidArgument for k < 0.
int estimate_wall(const std::vector<PhotonRecord>& photons, int surface, int k, WallMap& w,
                  std::vector<int>* k_per_pixel = nullptr);

}  // namespace nearfield
