#pragma once
// Private: writing one rig image (single-channel float EXR, irradiance in W/m²), shared by
// the planar and the cylindrical rig.
#include <OpenImageIO/imageio.h>

#include <string>

#include "nearfield/error.h"

namespace nearfield::detail {

inline void write_rig_image(const std::string& path, const float* px, int w, int h) {
    OIIO::ImageSpec spec(w, h, 1, OIIO::TypeDesc::FLOAT);
    spec.channelnames = {"Y"};
    spec.attribute("compression", "zip");
    spec.attribute("nearfield.quantity", "irradiance W/m^2");
    auto out = OIIO::ImageOutput::create(path);
    if (!out || !out->open(path, spec) || !out->write_image(OIIO::TypeDesc::FLOAT, px) ||
        !out->close())
        throw Error("cannot write image: " + (out ? out->geterror() : OIIO::geterror()), path);
}

}  // namespace nearfield::detail
