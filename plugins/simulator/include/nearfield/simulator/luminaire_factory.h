#pragma once
/// \file luminaire_factory.h
/// A luminaire from its description: the one place that turns a kind and its parameters
/// (the command line's `--luminaire`, Python's `luminaire=`) into a Luminaire, with the
/// defaults both use; and the luminaire that emits a measured ray set (IES TM-25).

#include <memory>
#include <string>
#include <vector>

#include "nearfield/interchange/tm25.h"
#include "nearfield/simulator/luminaire.h"

namespace nearfield {

/// What make_luminaire builds. Each kind reads its own fields; the defaults are the
/// luminaires' own (make_disk, make_point, make_headlight).
struct LuminaireSpec {
    std::string kind = "disk";       ///< "disk", "point", "headlight" or "tm25"
    double disk_radius_m = 0.05;     ///< disk: radius (m)
    double radiance = 1.0;           ///< disk: radiance (W·m⁻²·sr⁻¹)
    double intensity_w_sr = 1.0;     ///< point: intensity (W/sr)
    double headlight_flux_w = 10.0;  ///< headlight: the filament's flux (W)
    std::string ray_file;            ///< tm25: the ray file's path
};

/// The luminaire `spec` describes. A ray file's reader warnings are appended to `warnings`
/// when given. Throws InvalidArgument for an unknown kind or a tm25 without a ray file, and
/// the reader's Error for a bad ray file.
std::unique_ptr<Luminaire> make_luminaire(const LuminaireSpec& spec,
                                          std::vector<std::string>* warnings = nullptr);

/// A luminaire that emits the rays of a ray set (picked in proportion to their flux; origins
/// converted from mm to m), so that the virtual rig can "measure" it and the converter put
/// it into the basis. Its ground truth is traced from the same rays. `source` names the set
/// in errors and in describe_json().
std::unique_ptr<Luminaire> make_ray_file_luminaire(const Tm25RaySet& rays,
                                                   const std::string& source);

}  // namespace nearfield
