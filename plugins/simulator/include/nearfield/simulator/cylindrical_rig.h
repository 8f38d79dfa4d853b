#pragma once
/// \file cylindrical_rig.h
/// The virtual cylindrical acquisition rig (the report's §4.2 and §5): S and M are coaxial
/// cylinders around the luminaire's y axis (angle from +z towards +x). The luminaire turns
/// on a rotation stage, so for filter position [m, n] the lab sees, at the luminaire angle
/// φ_m = u_m / R_S, a planar slide tangent to S (or in the "inner" position, its ends on S)
/// carrying the cylinder's B-spline projected onto the plane, and a planar screen tangent to
/// M imaged by the camera. The images are what a real lab would record: irradiance on the
/// planar screen; the converter reprojects them onto M (the report's Eq. 10).
///
/// Also here: the report's two error studies of this approximation (Tables 2 and 3), as
/// functions of the geometry, so that docs/CYLINDRICAL.md can be regenerated.

#include <array>
#include <cstdint>
#include <string>

#include "nearfield/simulator/luminaire.h"
#include "nearfield/simulator/planar_rig.h"

namespace nearfield {

struct CylindricalRigSettings {
    std::string preset = "small";
    double radius_s_m = 0.30;  ///< S cylinder (the filter)
    double radius_m_m = 0.90;  ///< M cylinder (the screen): D = R_M − R_S = 2 R_S, Table 3's set-up
    int filter_degree = 2;
    double filter_spacing_m = 0.0455;  ///< arc length and height (support 136.5 mm; "small": 30 mm)
    std::array<int, 2> grid{{0, 0}};   ///< angle × height positions; 0 = cover the footprint
    int filter_margin = 2;  ///< positions added on each side (PlanarRigSettings::filter_margin)
    /// "radial" (the report's choice), "perpendicular" or "unprojected" (the flat slide);
    /// or "curved": the ideal filter on S itself (the report's Fig. 4), no parallax.
    std::string projection = "radial";
    std::string position = "tangent";  ///< or "inner"
    /// "planar": the screen tangent to M (the report's practical set-up, Fig. 5, whose
    /// images the converter reprojects); "curved": the screen is M itself (Fig. 4), pixels in
    /// arc length × height, no reprojection needed.
    std::string screen = "planar";
    std::array<double, 2> screen_size_m{{0.8, 0.8}};  ///< tangential (or arc) × height
    std::array<int, 2> pixels{{160, 160}};
    int screen_degree = 2;
    double screen_spacing_m = 0.01638;
    double slide_range = 50000;  ///< as the planar rig
    double half_angle_deg = 30;  ///< directions around +z the filter positions must cover
    std::uint64_t rays = 0;      ///< 0 = the preset's default
    std::uint64_t seed = 1;
    int threads = 0;
};

/// Filter positions (angle × height) covering the luminaire's rays within half_angle_deg,
/// plus `filter_margin` on each side (the planar rig's rule, planar_grid()).
std::array<int, 2> cylindrical_grid(const CylindricalRigSettings& s, const Luminaire& lum);

/// "small" (seconds) or "paper" (the report's 9 × 7 positions of §6, 960 × 840 pixels).
CylindricalRigSettings cylindrical_preset(const std::string& name, const Luminaire& lum);

/// Simulate and write DIR/manifest.json (configuration "cylindrical") and the images.
SimulationReport simulate_cylindrical(const Luminaire& lum, const CylindricalRigSettings& s,
                                      const std::string& out_dir);

/// The arc coordinate on S (relative to the slide's centre) at which a slide of the given
/// projection carries the cylinder's filter value, for a point of the slide's plane at
/// tangential offset x from its centre line, the plane at distance `plane_r` from the axis.
/// Throws InvalidArgument for an unknown projection.
double slide_arc(const std::string& projection, double radius_s, double plane_r, double x);

/// Table 2 of the report: the maximum parallax error of the planar slide, in the horizontal
/// section — over every ray from a source point within `source_radius` of the axis that
/// crosses the theoretical filter's support on S, |ψ(cylinder crossing) − ψ_slide(plane
/// crossing)| divided by the filter's peak. `aperture_rad` is the angular support of the
/// degree-p filter on S.
double max_parallax_error(double radius_s, double aperture_rad, int degree,
                          const std::string& projection, const std::string& position,
                          double source_radius);

/// Table 3 of the report: the maximum reprojection error ε = max |1 − λ·g_plane/g_cyl| of
/// the per-pixel correction λ (taken on the ray from the filter's centre to the pixel's
/// centre, the report's Eq. 10), over rays from points of the filter's support to points of
/// each pixel of a planar screen tangent to M covering the rays from the source through the
/// filter. Distance D = R_M − R_S; pixel = the screen's pixel size.
double max_reprojection_error(double radius_s, double distance, double aperture_rad,
                              double source_radius, double pixel_m);

}  // namespace nearfield
