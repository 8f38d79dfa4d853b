#include "nearfield/luminance_image.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "nearfield/camera.h"
#include "nearfield/error.h"
#include "nearfield/image_file.h"
#include "nearfield/parallel.h"
#include "nearfield/progress.h"
#include "nearfield/size_limit.h"
#include "nearfield/wall_image.h"
#include "nearfield/wall_map.h"

namespace nearfield {

namespace {

// What one pixel costs from luminance_image to its files: the double image, the float copy
// the EXR is written from, the false-colour map's double copy and its 8-bit RGB.
constexpr std::uint64_t kBytesPerPixel = 8 + 4 + 8 + 3;

}  // namespace

LuminanceImage luminance_image(const LightField& lf, const PinholeCamera& cam, int channel) {
    const CameraFrame c =
        camera_frame(cam.position, cam.look_at, cam.up, cam.fov_deg, cam.width, cam.height);
    // The image in double, and for writing its float copy and the false-colour map's copy
    // and RGB bytes: sized before any of them exists.
    const std::uint64_t pixels = std::uint64_t(c.width) * std::uint64_t(c.height);
    check_array_size("camera.width x camera.height", pixels, kBytesPerPixel, "pixels");
    LuminanceImage img;
    img.width = cam.width;
    img.height = cam.height;
    img.values.resize(std::size_t(pixels));
    Progress progress("luminance", std::uint64_t(c.height), "rows");
    parallel_chunks(std::uint64_t(c.height), 0, [&](int, std::uint64_t y) {
        for (int x = 0; x < c.width; ++x)
            // The light travels towards the camera: the line through the camera, direction −d.
            img.values[y * std::uint64_t(c.width) + std::uint64_t(x)] =
                lf.radiance_through(c.position, -1.0 * c.pixel_direction(x, int(y)), channel);
        progress.add(1);
    });
    progress.finish();
    return img;
}

void write_luminance_image(const std::string& path, const LuminanceImage& img, int isolines) {
    std::vector<float> px(img.values.begin(), img.values.end());
    OIIO::ImageSpec spec(img.width, img.height, 1, OIIO::TypeDesc::FLOAT);
    spec.channelnames = {"Y"};
    spec.attribute("nearfield.quantity", "radiance along camera rays");
    detail::write_image_file(path + ".exr", spec, OIIO::TypeDesc::FLOAT, px.data());
    WallMap w;
    w.nx = img.width;
    w.ny = img.height;
    w.values = img.values;
    write_false_colour_png(path + ".png", w, 4.0, isolines);
}

LuminanceImage read_luminance_image(const std::string& path) {
    const auto in =
        detail::open_image_for_reading(path, "luminance image", sizeof(float) + sizeof(double));
    const OIIO::ImageSpec& spec = in->spec();
    LuminanceImage img;
    img.width = spec.width;
    img.height = spec.height;
    const int cy = std::max(0, spec.channelindex("Y"));
    std::vector<float> px(std::size_t(img.width) * std::size_t(img.height));
    if (!in->read_image(0, 0, cy, cy + 1, OIIO::TypeDesc::FLOAT, px.data()))
        throw Error("cannot read luminance image: " + in->geterror(), path);
    img.values.assign(px.begin(), px.end());
    return img;
}

WallError compare_images(const LuminanceImage& test, const LuminanceImage& reference,
                         double lit_threshold) {
    if (test.width != reference.width || test.height != reference.height)
        throw InvalidArgument("images", "the same pixels",
                              std::to_string(test.width) + " x " + std::to_string(test.height) +
                                  " against " + std::to_string(reference.width) + " x " +
                                  std::to_string(reference.height));
    // As wall maps on one grid (their angles play no part in the lit-region figures).
    const auto as_wall = [](const LuminanceImage& img) {
        WallMap w = make_wall(1.0, 45.0, 2);
        w.nx = img.width;
        w.ny = img.height;
        w.values = img.values;
        return w;
    };
    return compare_walls(as_wall(test), as_wall(reference), 89.0, lit_threshold);
}

}  // namespace nearfield
