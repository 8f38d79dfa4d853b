#pragma once
// Internal: an image through OpenImageIO, written with the project's atomic writer
// (nearfield/atomic_file.h): whole or not at all. Used by the wall and luminance images and
// by the simulator's rig images.
#include <OpenImageIO/imageio.h>

#include <cstddef>
#include <memory>
#include <string>

namespace nearfield::detail {

/// Write `pixels` (of `type`, laid out as `spec` says) to `path`, format by its extension.
/// Throws Error naming `path`; a failed write leaves any previous file unchanged.
void write_image_file(const std::string& path, const OIIO::ImageSpec& spec, OIIO::TypeDesc type,
                      const void* pixels);

/// Opens `path` (`what`: "wall map", "luminance image") for reading, as every reader: a
/// regular file only (input_file.h), and its data window checked before any pixel is
/// allocated — at least 1 x 1, and width × height × `bytes_per_pixel` within the array limit
/// (size_limit.h). Throws Error naming the file.
std::unique_ptr<OIIO::ImageInput> open_image_for_reading(const std::string& path,
                                                         const std::string& what,
                                                         std::size_t bytes_per_pixel);

}  // namespace nearfield::detail
