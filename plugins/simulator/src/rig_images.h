#pragma once
// Private: writing one rig image (single-channel float EXR, irradiance in W/m²), shared by
// the planar and the cylindrical rig, through the converter's atomic image writer.
#include <OpenImageIO/imageio.h>

#include <string>

#include "nearfield/image_file.h"

namespace nearfield::detail {

inline void write_rig_image(const std::string& path, const float* px, int w, int h) {
    OIIO::ImageSpec spec(w, h, 1, OIIO::TypeDesc::FLOAT);
    spec.channelnames = {"Y"};
    spec.attribute("compression", "zip");
    spec.attribute("nearfield.quantity", "irradiance W/m^2");
    write_image_file(path, spec, OIIO::TypeDesc::FLOAT, px);
}

}  // namespace nearfield::detail
