#pragma once
/// \file luminance_image.h
/// What a pinhole camera sees of the luminaire: the radiance (W·m⁻²·sr⁻¹, or cd/m² for
/// photometric files) arriving along each camera ray — the picture a glare study needs,
/// which no far-field (IES) file can give.

#include <string>
#include <vector>

#include "nearfield/light_field.h"
#include "nearfield/wall_map.h"

namespace nearfield {

struct PinholeCamera {
    Vec3 position{0, 0, 3};  ///< metres, luminaire frame (beyond M: rays reach it)
    Vec3 look_at{0, 0, 0};
    Vec3 up{0, 1, 0};
    double fov_deg = 10;  ///< horizontal field of view
    int width = 256, height = 256;
};

/// Row-major image, row 0 at the top.
struct LuminanceImage {
    int width = 0, height = 0;
    std::vector<double> values;
};

LuminanceImage luminance_image(const LightField& lf, const PinholeCamera& cam, int channel = 0);

/// Write PATH.exr (channel Y) and PATH.png (log false colour over 4 decades, with
/// `isolines` isolines; 0 for noisy images such as photon-map views). Throws Error.
void write_luminance_image(const std::string& path_without_extension, const LuminanceImage& img,
                           int isolines = 15);

/// Read PATH.exr as write_luminance_image wrote it (channel Y). Throws Error naming the
/// file (for a path that is not a regular file too, as every reader: input_file.h).
LuminanceImage read_luminance_image(const std::string& exr_path);

/// `test` against `reference` (the same pixels) where users look: WallError's lit-region
/// figures — RMS and maximum of test − reference over the pixels where the reference exceeds
/// lit_threshold of its peak, relative to that peak, and the peak ratio (rms_lit, max_lit,
/// peak_ratio, lit_pixels). Throws InvalidArgument when the sizes differ.
WallError compare_images(const LuminanceImage& test, const LuminanceImage& reference,
                         double lit_threshold = 0.05);

}  // namespace nearfield
