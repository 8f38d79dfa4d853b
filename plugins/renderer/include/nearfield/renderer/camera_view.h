#pragma once
/// \file camera_view.h
/// A camera view of a scene: path-traced with next-event estimation through a LightSource
/// (path_trace_view, what `render --scene --camera` shows), or the photon map seen
/// directly (render_view, `--view photons`). The photon map's view: each
/// pixel's ray (Embree) finds the first surface; a mirror reflects it (up to 8 times); on a
/// diffuse surface the k nearest photons of that surface (3D, hashed grid) give the
/// irradiance E and the pixel the outgoing radiance ρE/π (W·m⁻²·sr⁻¹). Noisy where photons
/// are sparse, biased by the kernel radius like the wall maps.

#include <cstdint>
#include <string>
#include <vector>

#include "nearfield/light_source.h"
#include "nearfield/renderer/photon_map.h"
#include "nearfield/renderer/scene.h"

namespace nearfield {

struct ViewCamera {
    Vec3 position{0, 0, 0}, look_at{0, 0, -1}, up{0, 1, 0};
    double fov_deg = 40;
    int width = 256, height = 256;
};

/// Radiance image, row-major, row 0 at the top.
std::vector<double> render_view(const Scene& scene, const std::vector<PhotonRecord>& photons,
                                const ViewCamera& cam, int k = 200);

/// The same with a caustic map (trace_caustic_photons()): E is the sum of the global map's
/// estimate over k photons and the caustic map's over k_caustic (smaller: a caustic is
/// sharp, and its map dense where it matters).
std::vector<double> render_view(const Scene& scene, const std::vector<PhotonRecord>& photons,
                                const std::vector<PhotonRecord>& caustic, const ViewCamera& cam,
                                int k, int k_caustic);

/// The path tracer's settings (path_trace_view).
struct PathTraceSettings {
    int samples_per_pixel = 16;  ///< jittered camera rays a pixel (1 … 2^20)
    /// Diffuse bounces after the first diffuse hit: 0 is direct light only (a scene whose
    /// plan has no interreflection: nothing is lost), 3 the default with interreflection.
    int max_bounces = 3;
    std::uint64_t seed = 1;  ///< the image is a function of the seed, not the thread count
    int threads = 0;         ///< 0: all cores
    int k_caustic = 50;      ///< the caustic map's kernel (used when caustic photons are given)
    int k = 200;             ///< the global map's kernel on its indirect photons
};

/// What path_trace_view did.
struct PathTraceStats {
    std::uint64_t paths = 0;          ///< camera rays traced
    std::uint64_t light_samples = 0;  ///< next-event estimates (sample_li calls)
    std::uint64_t shadow_rays = 0;    ///< of which reached a surface-free segment test
    double seconds = 0;
};

/// A camera view path-traced (issue 29): each pixel averages `samples_per_pixel` jittered
/// camera rays; a mirror reflects a path (up to 8 times); at each diffuse vertex the light
/// is estimated by next-event estimation through `light` (LightSource::sample_li in the
/// world frame, its pdf per solid angle; Embree for the shadow ray) and the path continues
/// by cosine sampling (the Lambertian BSDF's f·cos/pdf = ρ), with Russian roulette after
/// two bounces. The luminaire is not a surface of the scene (a BSDF-sampled ray cannot hit
/// it), so next-event estimation is the whole of its direct light: no MIS weight is needed.
/// Light that reaches a diffuse surface through mirrors only (a caustic) cannot be found by
/// next-event estimation; when `caustic` photons (trace_caustic_photons) are given, their
/// k-nearest estimate is added at each diffuse vertex. With `photons` (trace_photons' global
/// map) the indirect light is the map's instead of more bounces (Jensen's two passes): at
/// the first diffuse vertex, ρ/π times the estimate of its photons that bounced diffusely
/// at least once (PhotonRecord::diffuse ≥ 1), and the path ends there — the direct light
/// exact and sharp, the interreflection smooth, where bounced paths that must find a small
/// bright spot by chance are fireflies. Radiance in W·m⁻²·sr⁻¹ (luminance
/// albedo ρ), row-major, row 0 at the top; unbiased for the light source, signed or not
/// (a signed file's estimates are signed: its variance is far larger).
/// Throws InvalidArgument naming a setting out of range, the camera's rule (camera.h).
std::vector<double> path_trace_view(const Scene& scene, const LightSource& light,
                                    const std::vector<PhotonRecord>& photons,
                                    const std::vector<PhotonRecord>& caustic, const ViewCamera& cam,
                                    const PathTraceSettings& settings = {},
                                    PathTraceStats* stats = nullptr);

}  // namespace nearfield
