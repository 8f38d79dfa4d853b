#pragma once
// Test support: a luminaire's light field through the whole chain — the small-preset
// virtual acquisition, the exact conversion, the loaded file — in the test build folder.
#include <string>

#include "nearfield/converter.h"
#include "nearfield/light_field.h"
#include "nearfield/simulator/luminaire.h"
#include "nearfield/simulator/planar_rig.h"

namespace nearfield_test {

inline nearfield::LightField converted(const nearfield::Luminaire& lum, const std::string& name) {
    const std::string dir = std::string(NEARFIELD_BINARY_DIR) + "/" + name;
    nearfield::simulate_planar(lum, nearfield::planar_preset("small", lum), dir);
    nearfield::convert_acquisition(dir + "/manifest.json", dir + "/lf.nfl");
    return nearfield::LightField::load(dir + "/lf.nfl");
}

}  // namespace nearfield_test
