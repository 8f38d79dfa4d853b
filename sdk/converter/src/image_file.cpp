#include "nearfield/image_file.h"

#include <cstdio>

#include "nearfield/atomic_file.h"
#include "nearfield/error.h"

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

}  // namespace nearfield::detail
