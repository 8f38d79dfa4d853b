#pragma once
/// \file ground_truth.h
/// The ground truth the light field is judged against: a luminaire's walls computed from the
/// luminaire itself (its closed form or quadrature, or rays traced from it), never through a
/// light field.

#include <cstdint>
#include <vector>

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

/// A map like `wall` (its distance, extent and pixels) holding that closed form at every
/// pixel centre: the reference the disk's walls are compared with.
WallMap disk_closed_form_wall(const WallMap& wall, double radius_m, double radiance);

}  // namespace nearfield
