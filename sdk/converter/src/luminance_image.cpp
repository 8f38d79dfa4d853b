#include "nearfield/luminance_image.h"

#include <OpenImageIO/imageio.h>

#include <cmath>

#include "nearfield/error.h"
#include "nearfield/image_file.h"
#include "nearfield/wall_image.h"
#include "nearfield/wall_map.h"

namespace nearfield {

LuminanceImage luminance_image(const LightField& lf, const PinholeCamera& cam, int channel) {
    if (cam.width < 1 || cam.height < 1 || !(cam.fov_deg > 0) || !(cam.fov_deg < 180))
        throw InvalidArgument("camera", "width, height >= 1 and 0 < fov < 180", "invalid");
    const Vec3 f = normalize(cam.look_at - cam.position);
    Vec3 r{f.y * cam.up.z - f.z * cam.up.y, f.z * cam.up.x - f.x * cam.up.z,
           f.x * cam.up.y - f.y * cam.up.x};
    if (!(length(r) > 0))
        throw InvalidArgument("camera.up", "not parallel to the view direction", "parallel");
    r = normalize(r);
    const Vec3 u{r.y * f.z - r.z * f.y, r.z * f.x - r.x * f.z, r.x * f.y - r.y * f.x};
    const double tx = std::tan(0.5 * cam.fov_deg * M_PI / 180.0), ty = tx * cam.height / cam.width;
    LuminanceImage img;
    img.width = cam.width;
    img.height = cam.height;
    img.values.resize(std::size_t(cam.width) * std::size_t(cam.height));
    for (int y = 0; y < cam.height; ++y)
        for (int x = 0; x < cam.width; ++x) {
            const double sx = (2 * (x + 0.5) / cam.width - 1) * tx,
                         sy = (1 - 2 * (y + 0.5) / cam.height) * ty;
            const Vec3 d = f + sx * r + sy * u;  // from the camera into the scene
            // The light travels towards the camera: the line through the camera, direction −d.
            img.values[std::size_t(y) * std::size_t(cam.width) + std::size_t(x)] =
                lf.radiance_through(cam.position, -1.0 * d, channel);
        }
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

}  // namespace nearfield
