#pragma once
/// \file ground_truth.h
/// The ground truth the light field is judged against: a luminaire's walls computed from the
/// luminaire itself (its closed form or quadrature, or rays traced from it), never through a
/// light field.

#include <cstdint>
#include <vector>

#include "nearfield/luminance_image.h"
#include "nearfield/simulator/luminaire.h"
#include "nearfield/wall_map.h"

namespace nearfield {

/// The rays and the seed a traced ground truth uses unless told otherwise.
constexpr std::uint64_t kGroundTruthRays = 100'000'000;
constexpr std::uint64_t kGroundTruthSeed = 7;

/// Ground truth (the report's "real light source", Fig. 10): wall maps at each distance,
/// values at pixel centres computed directly from the luminaire (its wall_irradiance), not
/// through any light field. Walls cover ±half_angle_deg.
/// For luminaires without direct irradiance, the walls are estimated from `rays` traced rays
/// (quasi-random, binned per pixel).
std::vector<WallMap> ground_truth_walls(const Luminaire& lum,
                                        const std::vector<double>& distances_m, int pixels = 241,
                                        double half_angle_deg = 30.0,
                                        std::uint64_t rays = kGroundTruthRays,
                                        std::uint64_t seed = kGroundTruthSeed);
/// The same on walls given by the caller (their distances, extents and pixels, e.g. from a
/// WallWindow); their values are replaced.
std::vector<WallMap> ground_truth_on_walls(const Luminaire& lum, std::vector<WallMap> walls,
                                           std::uint64_t rays = kGroundTruthRays,
                                           std::uint64_t seed = kGroundTruthSeed);

/// What the camera `cam` sees of the luminaire itself (its radiance_seen: the camera's rays
/// traced back into its geometry, no light field and no noise): each pixel the mean over
/// samples_per_side² stratified points of its area, so that an edge sharper than a pixel is
/// averaged as a sensor would. The reference a light field's luminance_image() is compared
/// with. Throws Error for a luminaire without radiance_seen (a point, a set of rays), and
/// InvalidArgument naming the camera's field or samples_per_side (1…16).
LuminanceImage ground_truth_view(const Luminaire& lum, const PinholeCamera& cam,
                                 int samples_per_side = 4);

/// A map like `wall` (its distance, extent and pixels) holding that closed form at every
/// pixel centre: the reference the disk's walls are compared with.
WallMap disk_closed_form_wall(const WallMap& wall, double radius_m, double radiance);

}  // namespace nearfield
