#pragma once
/// \file manifest.h
/// The acquisition manifest (`manifest.json`): the converter's input, written by the
/// virtual rig and writable by hand by a lab. Schema: docs/MANIFEST.md.

#include <array>
#include <string>
#include <vector>

namespace nearfield {

/// One filtered image: filter grid position (m, n), file (relative to the manifest),
/// exposure in seconds.
struct ManifestImage {
    std::array<int, 2> index{{0, 0}};
    std::string file;
    double exposure_s = 1.0;
};

struct Manifest {
    int version = 1;
    std::string configuration = "planar";  ///< "planar" or "cylindrical"
    double filter_z_m = 0.30;              ///< planar: S plane, luminaire frame
    double screen_z_m = 1.05;              ///< planar: M plane
    /// Cylindrical (report §4.2): S and M are cylinders around the luminaire's y axis, angle
    /// measured from +z towards +x; the source turns on a rotation stage, so image [m, n]
    /// sees a planar filter tangent to S and a planar screen tangent to M, both at the angle
    /// φ_m = u_m / R_S of filter position m (u_m its arc-length centre).
    double radius_s_m = 0.30;
    double radius_m_m = 0.90;
    std::string filter_projection =
        "radial";  ///< how the slide maps the cylinder's filter onto its plane
    std::string filter_position = "tangent";  ///< "tangent" or "inner" (report §5.1.3)
    /// "planar" (tangent to M, reprojected by the converter) or "curved" (the screen is M;
    /// then size and pixels are in arc length × height around φ_m).
    std::string screen_shape = "planar";
    /// Filter (primary basis on S): degree, knot spacing, centre of position (0, 0), grid.
    int filter_degree = 2;
    std::array<double, 2> filter_spacing_m{{0.0455, 0.0455}};
    std::array<double, 2> filter_origin_m{{0.0, 0.0}};
    std::array<int, 2> filter_grid{{1, 1}};
    /// Screen: size, centre, pixels; mapping "rectified" = pixel (x, y) covers
    /// s ∈ [s0 + x·w/nx, s0 + (x+1)·w/nx], t ∈ [t1 − (y+1)·h/ny, t1 − y·h/ny] (rows top down).
    std::array<double, 2> screen_size_m{{1.2, 1.0}};
    std::array<double, 2> screen_center_m{{0.0, 0.0}};
    std::array<int, 2> screen_pixels{{960, 840}};
    std::string mapping = "rectified";
    /// mapping "homography": pixel (x + ½, y + ½, 1) of a camera image of camera_pixels
    /// maps to (s·w, t·w, w) on the screen plane by this row-major 3×3 matrix; the converter
    /// resamples each image onto the rectified grid of size/center/pixels above.
    std::array<double, 9> homography{{1, 0, 0, 0, 1, 0, 0, 0, 1}};
    std::array<int, 2> camera_pixels{{0, 0}};
    /// Reconstruction basis on M chosen for the conversion.
    int screen_degree = 2;
    std::array<double, 2> screen_spacing_m{{0.01638, 0.01638}};
    /// Pixel value · calibration / exposure_s = irradiance in W/m² (radiometric) or lx.
    std::string units = "radiometric";
    double calibration = 1.0;
    /// Optional: raw pixel value at or above which the camera saturated (0 = unknown).
    /// The converter counts such pixels and warns with their number per image.
    double saturation = 0.0;
    std::vector<ManifestImage> images;
    /// Free-form description of a synthetic luminaire (JSON text), empty for real data.
    std::string luminaire_json;
    /// Directory of the manifest (for resolving image files); set by read_manifest.
    std::string directory;
};

/// Parse and validate; throws Error naming the file, field and value.
Manifest read_manifest(const std::string& path);
/// The image files of `m` as the converter opens them (relative names resolved against the
/// manifest's directory), in the manifest's order: the acquisition's inputs besides the
/// manifest itself.
std::vector<std::string> manifest_image_paths(const Manifest& m);
/// Write atomically (temporary file + rename).
void write_manifest(const std::string& path, const Manifest& m);
/// Hex digest (FNV-1a 64) of the manifest file's bytes, for provenance.
std::string manifest_hash(const std::string& path);

}  // namespace nearfield
