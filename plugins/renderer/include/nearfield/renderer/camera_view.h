#pragma once
/// \file camera_view.h
/// A camera view of a photon-mapped scene by direct visualisation of the photon map: each
/// pixel's ray (Embree) finds the first surface; a mirror reflects it (up to 8 times); on a
/// diffuse surface the k nearest photons of that surface (3D, hashed grid) give the
/// irradiance E and the pixel the outgoing radiance ρE/π (W·m⁻²·sr⁻¹). Noisy where photons
/// are sparse, biased by the kernel radius like the wall maps.

#include <string>
#include <vector>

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

}  // namespace nearfield
