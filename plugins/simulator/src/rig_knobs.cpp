#include "nearfield/simulator/rig_knobs.h"

#include <cmath>
#include <optional>
#include <string>
#include <utility>

#include "nearfield/error.h"
#include "nearfield/output_file.h"

namespace nearfield {

namespace {

// Throws for the first knob that is set, naming it: the rig `rig` does not take it.
void refuse(const std::string& rig, const std::string& takes,
            std::initializer_list<std::pair<const char*, bool>> knobs) {
    for (const auto& [name, set] : knobs)
        if (set) throw InvalidArgument(name, "the " + takes, "the " + rig + " rig");
}

// The knobs of every rig that bad numbers would turn into bad data: rays whose count wraps
// (2^64 - 1 traced none, and the converter wrote a flux-0 file), a full well of 0 (NaN
// images).
void check_numbers(const RigKnobs& k) {
    constexpr double kMaxRays = 1e12;  // ~days of tracing: beyond it, a typo
    if (k.rays && !(*k.rays >= 1 && double(*k.rays) <= kMaxRays))
        throw InvalidArgument("rays", "a whole number of rays in 1…10^12 (unset: the preset's)",
                              std::to_string(*k.rays));
    if (k.full_well_e && !(*k.full_well_e > 0 && std::isfinite(*k.full_well_e)))
        throw InvalidArgument("full_well", "a finite full well > 0 electrons",
                              message_number(*k.full_well_e));
    if (k.read_noise_e && !(*k.read_noise_e >= 0 && std::isfinite(*k.read_noise_e)))
        throw InvalidArgument("read_noise", "a finite read noise >= 0 electrons",
                              message_number(*k.read_noise_e));
    // Lengths: a NaN slide range was written into the manifest as `nan`, which no JSON
    // reader reads back; a NaN screen spacing made a simulation of nothing.
    for (const auto& [name, v] :
         {std::pair<const char*, const std::optional<double>&>{"slide_range", k.slide_range},
          {"filter_distance", k.filter_distance_m},
          {"filter_spacing", k.filter_spacing_m},
          {"screen_distance", k.screen_distance_m},
          {"screen_spacing", k.screen_spacing_m}})
        if (v && !(*v > 0 && std::isfinite(*v)))
            throw InvalidArgument(name, "a finite length > 0 m", message_number(*v));
}

}  // namespace

PlanarRigSettings planar_settings(const RigKnobs& k, const Luminaire& lum) {
    refuse("planar", "cylindrical rig",
           {{"projection", bool(k.projection)},
            {"position", bool(k.position)},
            {"screen", bool(k.screen)}});
    check_numbers(k);
    PlanarRigSettings s = planar_preset(k.preset, lum);
    if (k.rays) s.rays = *k.rays;
    s.seed = k.seed;
    s.threads = k.threads;
    s.slide_range = k.slide_range.value_or(s.slide_range);
    s.camera_noise = k.camera_noise;
    s.full_well_e = k.full_well_e.value_or(s.full_well_e);
    s.read_noise_e = k.read_noise_e.value_or(s.read_noise_e);
    const bool geometry = k.filter_distance_m || k.filter_spacing_m || k.screen_distance_m ||
                          k.screen_spacing_m || k.degree || k.screen_size_m || k.screen_pixels ||
                          k.margin;
    if (!geometry) return s;
    s.filter_z_m = k.filter_distance_m.value_or(s.filter_z_m);
    s.screen_z_m = k.screen_distance_m.value_or(s.screen_z_m);
    if (k.screen_size_m) {
        const auto& v = *k.screen_size_m;
        if (!(v[0] > 0 && std::isfinite(v[0])) || !(v[1] > 0 && std::isfinite(v[1])))
            throw InvalidArgument("screen_size", "W,H (metres, finite > 0)",
                                  message_number(v[0]) + "," + message_number(v[1]));
        s.screen_size_m = v;
    }
    if (k.screen_pixels) {
        const auto& v = *k.screen_pixels;
        if (!(v[0] >= 1 && v[0] <= 16384) || !(v[1] >= 1 && v[1] <= 16384))
            throw InvalidArgument("screen_pixels", "NX,NY (whole numbers in 1…16384)",
                                  std::to_string(v[0]) + "," + std::to_string(v[1]));
        s.pixels = v;
    }
    s.filter_spacing_m = k.filter_spacing_m.value_or(s.filter_spacing_m);
    s.filter_degree = s.screen_degree = k.degree.value_or(s.filter_degree);
    s.screen_spacing_m = k.screen_spacing_m.value_or(s.screen_spacing_m);
    s.filter_margin = k.margin.value_or(s.filter_margin);
    s.grid = planar_grid(s, lum);
    return s;
}

CylindricalRigSettings cylindrical_settings(const RigKnobs& k, const Luminaire& lum) {
    refuse("cylindrical", "planar rig (the cylindrical rig takes margin)",
           {{"camera_noise", k.camera_noise},
            {"full_well", bool(k.full_well_e)},
            {"read_noise", bool(k.read_noise_e)},
            {"filter_distance", bool(k.filter_distance_m)},
            {"filter_spacing", bool(k.filter_spacing_m)},
            {"degree", bool(k.degree)},
            {"screen_spacing", bool(k.screen_spacing_m)},
            {"screen_distance", bool(k.screen_distance_m)},
            {"screen_size", bool(k.screen_size_m)},
            {"screen_pixels", bool(k.screen_pixels)}});
    check_numbers(k);
    CylindricalRigSettings c = cylindrical_preset(k.preset, lum);
    c.seed = k.seed;
    if (k.rays) c.rays = *k.rays;
    c.threads = k.threads;
    c.slide_range = k.slide_range.value_or(c.slide_range);
    c.projection = k.projection.value_or(c.projection);
    c.position = k.position.value_or(c.position);
    c.screen = k.screen.value_or(c.screen);
    if (k.margin) {
        c.filter_margin = *k.margin;
        c.grid = cylindrical_grid(c, lum);
    }
    return c;
}

RigRun simulate_rig(const Luminaire& lum, const RigKnobs& knobs, const std::string& out_dir) {
    // Before any work: the manifest is written last, after every image.
    OutputPlan().output(out_dir + "/manifest.json", "the manifest").check();
    RigRun run;
    if (knobs.rig == "planar") {
        run.planar = planar_settings(knobs, lum);
        run.report = simulate_planar(lum, run.planar, out_dir);
    } else if (knobs.rig == "cylindrical") {
        run.cylindrical = cylindrical_settings(knobs, lum);
        run.report = simulate_cylindrical(lum, run.cylindrical, out_dir);
    } else {
        throw InvalidArgument("rig", "'planar' or 'cylindrical'", "'" + knobs.rig + "'");
    }
    return run;
}

}  // namespace nearfield
