#pragma once
/// \file rig_knobs.h
/// The knobs a user turns on the virtual rig, over one of its presets: the one place that
/// decides what `nearfield simulate` and Python's `simulate()` accept, which rig takes which
/// knob, and when the filter grid is re-sized. A knob left unset keeps the preset's value.

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "nearfield/simulator/cylindrical_rig.h"
#include "nearfield/simulator/luminaire.h"
#include "nearfield/simulator/planar_rig.h"

namespace nearfield {

/// The virtual rig's settings as `nearfield simulate` takes them: a preset and what to change
/// in it (unset: the preset's value). planar_settings and cylindrical_settings apply them.
struct RigKnobs {
    std::string rig = "planar";         ///< "planar" or "cylindrical"
    std::string preset = "small";       ///< "small", "paper" or "headlight" (planar_rig.h)
    std::optional<std::uint64_t> rays;  ///< 1…10^12; unset: the preset's
    std::uint64_t seed = 1;             ///< of the rays' random streams
    int threads = 0;                    ///< 0: the default (threads.h)
    std::optional<double> slide_range;  ///< the cylindrical rig's slide travel (m)
    /// Filter positions beyond the footprint, each side (both rigs): re-sizes the grid.
    std::optional<int> margin;

    /// The planar rig's geometry: any of these re-sizes the filter grid to the footprint.
    std::optional<double> filter_distance_m, filter_spacing_m, screen_distance_m, screen_spacing_m;
    std::optional<int> degree;                           ///< of the filter and the screen basis
    std::optional<std::array<double, 2>> screen_size_m;  ///< the screen's width and height (m)
    std::optional<std::array<int, 2>> screen_pixels;     ///< the camera's pixels across it
    /// The planar rig's camera: shot and read noise on a bracket of exposures.
    bool camera_noise = false;
    std::optional<double> full_well_e;   ///< the sensor's full well (electrons, finite > 0)
    std::optional<double> read_noise_e;  ///< the read noise (electrons rms, finite >= 0)

    /// The cylindrical rig's slide, position and screen models (cylindrical_rig.h).
    std::optional<std::string> projection, position, screen;
};

/// The planar rig's settings: the preset with the knobs applied. Throws InvalidArgument
/// naming the knob for a knob of the cylindrical rig, a screen size ≤ 0 or screen pixels
/// outside 1…16384.
PlanarRigSettings planar_settings(const RigKnobs& knobs, const Luminaire& lum);

/// The cylindrical rig's settings: the preset with the knobs applied. Throws
/// InvalidArgument naming the knob for a knob of the planar rig.
CylindricalRigSettings cylindrical_settings(const RigKnobs& knobs, const Luminaire& lum);

/// What simulate_rig ran: the report and the settings used (of the rig knobs.rig names).
struct RigRun {
    SimulationReport report;
    PlanarRigSettings planar;            ///< when knobs.rig is "planar"
    CylindricalRigSettings cylindrical;  ///< when knobs.rig is "cylindrical"
};

/// Simulate the acquisition of `lum` into the folder `out_dir` (which must exist) on the
/// rig the knobs name. Throws InvalidArgument for an unknown rig, and what the settings and
/// the rig throw.
RigRun simulate_rig(const Luminaire& lum, const RigKnobs& knobs, const std::string& out_dir);

}  // namespace nearfield
