#pragma once
/// \file wall_map.h
/// Wall maps (docs/DESIGN.md §7): irradiance (W/m²) or illuminance (lx) on the wall plane z = D of
/// the luminaire frame, square pixels, written as `wall_<D cm>cm.exr` (channel Y, attributes
/// nearfield.wall.distance_m and nearfield.wall.extent_m = [xmin, ymin, xmax, ymax], pixel
/// edges, metres) with a PNG beside it: log false colour and 15 isolines.

#include <array>
#include <string>
#include <vector>

namespace nearfield {

/// A wall map: the values on a grid of square pixels of the wall plane z = distance_m.
struct WallMap {
    double distance_m = 0;  ///< the wall plane z = distance_m (m, luminaire frame)
    std::array<double, 4> extent_m{{0, 0, 0, 0}};  ///< xmin, ymin, xmax, ymax (pixel edges)
    int nx = 0;                                    ///< pixels across
    int ny = 0;                                    ///< pixels up
    /// Row-major, row 0 at the top (y = ymax), like the image.
    std::vector<double> values;
    std::string units = "radiometric";  ///< "radiometric" (W/m²) or "photometric" (lx)
    /// Optional, nx·ny like values: the share of each pixel's light the source file measured
    /// (LightField::wall_coverage), written as the EXR channel `covered` and hatched in the
    /// PNG where below 1/2. Empty: not known (a ground truth, or an older map).
    std::vector<float> covered;

    /// Pixel-centre x coordinates, left to right (m).
    std::vector<double> xs() const;
    /// Pixel-centre y coordinates, top to bottom (m).
    std::vector<double> ys() const;
    double at(int ix, int iy) const {
        return values[std::size_t(iy) * std::size_t(nx) + std::size_t(ix)];
    }
};

/// Throws InvalidArgument naming the member (field "<what>.values", "<what>.distance_m" …)
/// unless `w` is a wall map every function here can read: a finite distance > 0, a finite
/// extent with xmin < xmax and ymin < ymax, nx, ny ≥ 1 with nx·ny finite values, `covered`
/// empty or nx·ny shares, units "radiometric" or "photometric". Every function taking a
/// WallMap checks it first (a map of infinite values crashed the PNG writer).
void check_wall(const WallMap& w, const std::string& what = "wall");

/// A wall at distance D covering ±half_angle_deg around the axis, n×n square pixels.
/// Throws InvalidArgument naming the distance (finite, > 0), the half angle (in (0, 80]
/// degrees, as a WallWindow's angles) or the pixels (2…8192).
WallMap make_wall(double distance_m, double half_angle_deg = 30.0, int pixels = 241);

/// A window of the wall in angles seen from the origin (x right, y up, degrees) and the
/// angular size of a pixel on the axis: the wall spans D·tan(angle) and its square pixels
/// are D·tan(pixel_deg) wide (away from the axis a pixel subtends less, by cos² of the
/// angle). Headlight photometry reads walls this way: at 10 and 25 m a beam of ±12° needs
/// pixels of 0.1° or less to locate its cut-off.
struct WallWindow {
    double x_min_deg = -30;   ///< the window's left edge (degrees, x right)
    double y_min_deg = -30;   ///< its bottom edge (degrees, y up)
    double x_max_deg = 30;    ///< its right edge
    double y_max_deg = 30;    ///< its top edge
    double pixel_deg = 0.25;  ///< a pixel's angular size on the axis (degrees)
};
/// Throws InvalidArgument for an empty or non-finite window, angles beyond ±80° or more
/// than 8192 pixels on a side.
WallMap make_wall(double distance_m, const WallWindow& window);

/// "wall_120cm" for 1.2 m (rounded to whole centimetres).
std::string wall_basename(double distance_m);

/// How a wall `a` differs from a reference `b`, where users look (docs/DESIGN.md §7): over the lit
/// region — pixels whose reference exceeds `lit_threshold` × the reference's peak — the RMS
/// and maximum of (a − b) and the ratio of the peaks, each relative to the reference's peak;
/// and, as an extra column, RMS and maximum over every pixel within `half_angle_deg` of
/// the axis as seen from the origin (mostly dark on a headlight wall: not a headline).
struct WallError {
    double rms_rel_peak = 0, max_rel_peak = 0, peak = 0;  ///< within half_angle_deg
    int pixels = 0;                                       ///< within half_angle_deg
    double rms_lit = 0, max_lit = 0;  ///< over the lit region, relative to the peak of b
    double peak_ratio = 0;            ///< max a / max b over the lit region
    double lit_threshold = 0.05;      ///< the share of b's peak that defines the lit region
    int lit_pixels = 0;               ///< pixels in the lit region
};
/// The comparison of `a` against the reference `b` (WallError: lit region and whole wall).
/// Where b is dark over the whole half-angle region, the errors there are relative to a's
/// peak in it (0 when both are dark). Throws InvalidArgument for different grids, a half
/// angle outside (0, 90) degrees or a lit threshold outside (0, 1).
WallError compare_walls(const WallMap& a, const WallMap& b, double half_angle_deg,
                        double lit_threshold = 0.05);
/// The same over the part of the wall that `a`'s source file measured whole (a.covered = 1):
/// the reference's other pixels are left out of every sum, its lit region and its peak. A
/// lit pixel the file did not measure is a miss of the rig, not of the light field: the
/// full comparison counts it, this one separates it. `uncovered_lit` counts the reference's
/// lit pixels (by the full comparison's threshold) left out. Throws InvalidArgument when
/// `a` has no coverage.
WallError compare_walls_covered(const WallMap& a, const WallMap& b, double half_angle_deg,
                                double lit_threshold, int* uncovered_lit = nullptr);

/// A headlight's cut-off along one vertical line of a wall: where the light falls and how
/// sharply, as lighting regulations read it (UN ECE R112/R123: the sharpness G is the fall
/// of log10 E over 0.1° of vertical angle at the steepest place of a vertical scan, and
/// that place is the cut-off's position). On the column of pixels nearest the horizontal
/// angle x_deg (angles seen from the origin, the wall at z = D), scanning upwards from the
/// column's brightest pixel while E stays above floor × the wall's peak (below it, log E of
/// stray light and noise has no meaning, nor does a step that ends below it): the largest −d(log10
/// E)/dβ between neighbouring rows, scaled to 0.1°, and the β where it occurs (parabolic
/// interpolation of the three gradients around the largest).
struct CutOff {
    double x_deg = 0;         ///< horizontal angle of the line scanned
    double position_deg = 0;  ///< vertical angle β of the steepest fall (valid only if found)
    double sharpness = 0;     ///< G = −Δlog10 E per 0.1° there (R112 asks G ≥ 0.08 to 0.13)
    bool found = false;       ///< a fall exists: the column holds light above the floor
};
/// The default floor of a cut-off scan, a share of the wall's peak.
constexpr double kCutOffFloor = 0.01;
/// The cut-off on the vertical line nearest x_deg (CutOff above: the scan and its floor).
CutOff find_cut_off(const WallMap& w, double x_deg, double floor = kCutOffFloor);

/// The wall averaged over blocks of n×n pixels (the last partial row and column of blocks
/// dropped, the extent trimmed to match): a reference traced from a finite ray set (10⁵
/// rays of a TM-25 file) is only a meaningful sample at the scale where each pixel holds
/// many rays, and a test wall must be averaged over the same pixels to be compared with it.
/// n = 1 returns the wall. Throws InvalidArgument for n < 1 or n larger than the wall.
WallMap bin_wall(const WallMap& w, int n);

/// E along the column of pixels nearest the horizontal angle x_deg (seen from the origin),
/// bottom to top: the vertical angle β of each row and its value. A profile through the
/// hot spot crosses a headlight's cut-off above it.
struct WallProfile {
    double x_deg = 0;              ///< the column's own angle (nearest the one asked for)
    std::vector<double> beta_deg;  ///< each row's vertical angle, bottom to top (degrees)
    std::vector<double> values;    ///< each row's value (W/m² or lx)
};
/// The profile along the column nearest x_deg (WallProfile above).
WallProfile vertical_profile(const WallMap& w, double x_deg);
/// The horizontal angle of the column holding the wall's brightest pixel (its hot spot).
double hot_spot_x_deg(const WallMap& w);

/// The cut-off of `a` against the reference `b` along each line: the position error in
/// degrees and the sharpness ratio G_a / G_b; over the lines where b has a cut-off, the
/// largest |Δposition| and the smallest and largest ratio.
struct CutOffComparison {
    std::vector<CutOff> test, reference;
    double max_position_error_deg = 0;
    double min_sharpness_ratio = 0, max_sharpness_ratio = 0;
    int lines = 0;  ///< lines where both walls have a cut-off
};
CutOffComparison compare_cut_offs(const WallMap& a, const WallMap& b,
                                  const std::vector<double>& x_deg, double floor = kCutOffFloor);

}  // namespace nearfield
