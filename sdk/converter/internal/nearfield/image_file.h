#pragma once
// Internal: an image through OpenImageIO, written with the project's atomic writer
// (nearfield/atomic_file.h): whole or not at all. Used by the wall and luminance images and
// by the simulator's rig images.
#include <OpenImageIO/imageio.h>

#include <string>

namespace nearfield::detail {

/// Write `pixels` (of `type`, laid out as `spec` says) to `path`, format by its extension.
/// Throws Error naming `path`; a failed write leaves any previous file unchanged.
void write_image_file(const std::string& path, const OIIO::ImageSpec& spec, OIIO::TypeDesc type,
                      const void* pixels);

}  // namespace nearfield::detail
