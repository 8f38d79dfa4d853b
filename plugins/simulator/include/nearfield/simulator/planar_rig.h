#pragma once
/// \file planar_rig.h
/// The virtual planar acquisition rig (the report's §4.1, Table 4): a filter plane carrying
/// the primary B-spline slide, stepped over a grid, and a diffuse screen imaged by an HDR
/// camera. One batch of rays serves every filter position: each ray adds its power times
/// the slide's transmittance to every position whose slide it crosses.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "nearfield/simulator/lab_time.h"
#include "nearfield/simulator/luminaire.h"

namespace nearfield {

struct PlanarRigSettings {
    std::string preset = "small";
    double filter_z_m = 0.30;  ///< source–filter distance
    double screen_z_m = 1.05;  ///< source–screen distance (filter–screen 75 cm)
    int filter_degree = 2;
    double filter_spacing_m = 0.0455;  ///< knot spacing (support 136.5 mm for p = 2)
    std::array<int, 2> grid{{0, 0}};   ///< filter positions; 0 = cover the ray footprint
    /// Filter positions added on each side beyond the ray footprint (planar_grid()). The
    /// exact dual of a finite basis is distorted over its last few functions (the inverse
    /// Gram matrix decays by ~0.43 per function for p = 2); a margin keeps that distortion
    /// off the footprint. The positions beyond the footprint see no light: their images are
    /// black, and cost only their share of the conversion.
    int filter_margin = 2;
    std::array<double, 2> screen_size_m{{1.2, 1.0}};
    std::array<int, 2> pixels{{960, 840}};
    int screen_degree = 2;
    double screen_spacing_m = 0.01638;  ///< reconstruction basis on M (support 49.14 mm)
    /// Slide dynamic range: transmittance never drops below 1/range inside a slide
    /// (Table 4: 1:50,000). 0 = an ideal slide.
    double slide_range = 50000;
    /// Camera model (off: the images are the exact irradiance estimates). On: each image
    /// is taken at every exposure of `exposures_s` with shot noise (Poisson, Gaussian
    /// approximation) and read noise on a sensor of `full_well_e` electrons, clipped at
    /// saturation, and merged to HDR from the unsaturated exposures weighted by their
    /// signal-to-noise (exposure bracketing, as a lab does).
    bool camera_noise = false;
    double full_well_e = 20000;                                   ///< electrons at saturation
    double read_noise_e = 5;                                      ///< electrons RMS
    std::vector<double> exposures_s{{1.0, 1.0 / 16, 1.0 / 256}};  ///< bracket, 4 stops apart
    std::uint64_t rays = 0;                                       ///< 0 = the preset's default
    std::uint64_t seed = 1;
    int threads = 0;  ///< 0 = hardware concurrency
};

/// Filter positions covering the luminaire's ray footprint on S (every ray from the source
/// that reaches the screen), plus `filter_margin` on each side.
std::array<int, 2> planar_grid(const PlanarRigSettings& s, const Luminaire& lum);

/// Settings of a preset ("small": seconds, for tests; "paper": Table 4, 23×15 × 960×840;
/// "headlight": a screen at 3 m and fine spacings, for walls from 0.5 to 25 m, docs/RIG.md),
/// with the filter grid sized to cover the luminaire's footprint when the preset has none.
PlanarRigSettings planar_preset(const std::string& name, const Luminaire& lum);

/// What a virtual acquisition did.
struct SimulationReport {
    std::uint64_t rays = 0;           ///< traced from the luminaire
    double seconds = 0;               ///< the simulation (wall clock)
    int images = 0;                   ///< written, one per filter position
    std::array<int, 2> grid{{0, 0}};  ///< filter positions across and up
    double flux_emitted_w = 0;        ///< the luminaire's flux the rays carried (W)
    AcquisitionCost cost;             ///< what the acquisition would cost a lab (lab_time.h)
};

/// Simulate and write DIR/manifest.json and DIR/img_<m>_<n>.exr (irradiance in W/m²).
SimulationReport simulate_planar(const Luminaire& lum, const PlanarRigSettings& s,
                                 const std::string& out_dir);

}  // namespace nearfield
