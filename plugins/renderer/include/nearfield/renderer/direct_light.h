#pragma once
/// \file direct_light.h
/// The direct light on a scene's surfaces by next-event estimation: an estimate of each
/// surface's incident flux that does not trace a single photon, to hold the photon map
/// (photon_map.h) and the path tracer (camera_view.h) against each other — the same
/// LightSource, reached by two independent routes (issue 29: "surface fluxes within 2% of
/// the photon map's").

#include <cstdint>
#include <vector>

#include "nearfield/light_source.h"
#include "nearfield/renderer/photon_map.h"
#include "nearfield/renderer/scene.h"

namespace nearfield {

/// One surface's direct flux (W, or lm for a photometric file) and its Monte Carlo
/// standard error; zero with zero samples for a mirror (photon maps store no photon there)
/// and for a surface without area.
struct SurfaceFlux {
    double flux = 0;
    double standard_error = 0;
    std::uint64_t samples = 0;
};

/// The flux arriving straight from `light` on each surface of `scene` (index as
/// Scene::surfaces), from either side: Φ = E[E(x)/q(x)] over points x of density q per unit
/// area, E(x) = L·|cos θ_x| / p by one LightSource::sample_li at x and an Embree shadow ray
/// to the drawn point. `samples` points a diffuse surface. Without `guide` the points are
/// uniform by area; with photons (trace_photons') they are drawn mostly where the photons
/// straight from the lamp landed (16 × 16 cells a triangle, 10% of the weight by area):
/// a lamp lights a small part of a room, where uniform points gave standard errors of
/// 5–15% with 2·10⁴ points a surface. The guide decides only where the points go; the
/// estimate is unbiased whatever it is, so the comparison with the photons stays a test.
/// Deterministic for a seed whatever `threads` (0: all cores). Light through mirrors is not
/// direct light here. Throws InvalidArgument for samples = 0 or above 2^32, Error for a
/// scene Embree refuses.
std::vector<SurfaceFlux> direct_surface_flux(const Scene& scene, const LightSource& light,
                                             std::uint64_t samples, std::uint64_t seed = 1,
                                             int threads = 0,
                                             const std::vector<PhotonRecord>* guide = nullptr);

/// The photons that came straight from the luminaire (PhotonRecord::diffuse = 0, stored on
/// their first diffuse hit; through mirrors too), summed by surface: the photon map's
/// direct flux, to compare.
std::vector<double> direct_photon_flux(const Scene& scene,
                                       const std::vector<PhotonRecord>& photons);

}  // namespace nearfield
