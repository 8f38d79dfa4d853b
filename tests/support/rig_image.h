#pragma once
// Test support: one image of a simulated acquisition, img_<m>_<n>.exr in `dir`, as floats.
#include <OpenImageIO/imageio.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace nearfield_test {

struct RigImage {
    int width = 0, height = 0;
    std::vector<float> pixels;  ///< row-major, row 0 at the top
    float at(int x, int y) const {
        return pixels[std::size_t(y) * std::size_t(width) + std::size_t(x)];
    }
};

inline RigImage read_rig_image(const std::string& dir, int m, int n) {
    const std::string path = dir + "/img_" + std::to_string(m) + "_" + std::to_string(n) + ".exr";
    auto in = OIIO::ImageInput::open(path);
    if (!in) throw std::runtime_error("cannot open " + path);
    RigImage r;
    r.width = in->spec().width;
    r.height = in->spec().height;
    r.pixels.resize(std::size_t(r.width) * std::size_t(r.height));
    if (!in->read_image(0, 0, 0, 1, OIIO::TypeDesc::FLOAT, r.pixels.data()))
        throw std::runtime_error("cannot read " + path);
    return r;
}

}  // namespace nearfield_test
