#include "nearfield/image_file.h"

#include <cstdint>
#include <cstdio>

#include "nearfield/atomic_file.h"
#include "nearfield/error.h"
#include "nearfield/input_file.h"
#include "nearfield/size_limit.h"

namespace nearfield::detail {

void write_image_file(const std::string& path, const OIIO::ImageSpec& spec, OIIO::TypeDesc type,
                      const void* pixels) {
    const std::string tmp = unique_temp_name(path);
    auto out = OIIO::ImageOutput::create(tmp);
    if (!out) throw Error("cannot create an image writer for this file type", path);
    if (!out->open(tmp, spec) || !out->write_image(type, pixels) || !out->close()) {
        const std::string why = out->geterror();
        std::remove(tmp.c_str());
        throw Error("cannot write image: " + why, path);
    }
    commit_file(tmp, path);
}

std::unique_ptr<OIIO::ImageInput> open_image_for_reading(const std::string& path,
                                                         const std::string& what,
                                                         std::size_t bytes_per_pixel) {
    // Only regular files: OpenImageIO opened /dev/zero and FIFOs and never returned.
    input_file_size(path, what, UINT64_MAX);
    auto in = OIIO::ImageInput::open(path);
    if (!in) throw Error("cannot open " + what + ": " + OIIO::geterror(), path);
    // The header sizes the pixels: checked before they are allocated (issue 33). OpenEXR
    // refuses a forged data window whose line-offset table is short; this is the guard for
    // one whose table is whole (2·10⁵ × 2·10⁵ would ask for 640 GB).
    const int w = in->spec().width, h = in->spec().height;
    if (w < 1 || h < 1)
        throw Error("not a " + what + " the library can read", path, "data window",
                    "at least 1 x 1", std::to_string(w) + " x " + std::to_string(h));
    try {
        check_array_size(what, std::uint64_t(w) * std::uint64_t(h), bytes_per_pixel, "pixels");
    } catch (const InvalidArgument& e) {
        throw Error("not a " + what + " the library can read", path, "data window", e.expected(),
                    e.found());
    }
    return in;
}

}  // namespace nearfield::detail
