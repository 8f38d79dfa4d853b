#include "nearfield/simulator/lab_time.h"

#include <cmath>
#include <string>

#include "nearfield/error.h"

namespace nearfield {

AcquisitionCost acquisition_cost(int images, std::array<int, 2> pixels,
                                 const std::vector<double>& exposures_s, double stage_s) {
    if (images < 0) throw InvalidArgument("images", ">= 0", std::to_string(images));
    if (pixels[0] < 0 || pixels[1] < 0)
        throw InvalidArgument("pixels", ">= 0",
                              std::to_string(pixels[0]) + " x " + std::to_string(pixels[1]));
    if (!(stage_s >= 0) || !std::isfinite(stage_s))
        throw InvalidArgument("stage_s", "a finite time >= 0", std::to_string(stage_s));
    AcquisitionCost c;
    c.images = images;
    c.camera_pixels = std::int64_t(pixels[0]) * std::int64_t(pixels[1]);
    c.seconds_per_image = stage_s;
    for (double t : exposures_s) {
        if (!(t >= 0) || !std::isfinite(t))
            throw InvalidArgument("exposures_s", "finite times >= 0", std::to_string(t));
        c.seconds_per_image += t;
    }
    c.lab_seconds = double(images) * c.seconds_per_image;
    return c;
}

}  // namespace nearfield
