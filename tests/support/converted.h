#pragma once
// Test support: a luminaire's light field through the whole chain — the small-preset
// virtual acquisition (planar or cylindrical rig), the exact conversion, the loaded file —
// in the test build folder.
#include <string>

#include "nearfield/converter.h"
#include "nearfield/light_field.h"
#include "nearfield/simulator/luminaire.h"
#include "nearfield/simulator/cylindrical_rig.h"
#include "nearfield/simulator/planar_rig.h"

namespace nearfield_test {

inline nearfield::LightField converted(const nearfield::Luminaire& lum, const std::string& name,
                                      const nearfield::PlanarRigSettings& rig) {
    const std::string dir = std::string(NEARFIELD_BINARY_DIR) + "/" + name;
    nearfield::simulate_planar(lum, rig, dir);
    nearfield::convert_acquisition(dir + "/manifest.json", dir + "/lf.nfl");
    return nearfield::LightField::load(dir + "/lf.nfl");
}

inline nearfield::LightField converted(const nearfield::Luminaire& lum, const std::string& name) {
    return converted(lum, name, nearfield::planar_preset("small", lum));
}

/// The same through the cylindrical rig's small preset.
inline nearfield::LightField converted_cylindrical(const nearfield::Luminaire& lum, const std::string& name,
                                                   nearfield::ConvertReport* report = nullptr) {
    const std::string dir = std::string(NEARFIELD_BINARY_DIR) + "/" + name;
    nearfield::simulate_cylindrical(lum, nearfield::cylindrical_preset("small", lum), dir);
    const auto r = nearfield::convert_acquisition(dir + "/manifest.json", dir + "/lf.nfl");
    if (report) *report = r;
    return nearfield::LightField::load(dir + "/lf.nfl");
}

}  // namespace nearfield_test
