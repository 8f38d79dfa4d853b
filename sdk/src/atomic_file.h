#pragma once
// Private: every output file the SDK writes lands whole or not at all. A temporary name
// unique to the process and the call (two concurrent writers of one path once shared a
// fixed ".tmp" name and both reported success for data that was not what landed), in the
// same folder so the rename is atomic; fsync before the rename, the folder after it. The
// .nfl writer (format/) follows the same rules with its own streams.
#include <OpenImageIO/imageio.h>

#include <string>

namespace nearfield::detail {

/// `path` + ".tmp-<pid>-<n>" + the extension of `path` (image writers choose the format by
/// it).
std::string unique_temp_name(const std::string& path);

/// fsync `tmp`, rename it over `path`, fsync the folder; on any failure `tmp` is removed
/// and Error names `path`.
void commit_file(const std::string& tmp, const std::string& path);

/// An image through OpenImageIO, written to a unique temporary and committed.
void write_image_file(const std::string& path, const OIIO::ImageSpec& spec, OIIO::TypeDesc type,
                      const void* pixels);

}  // namespace nearfield::detail
