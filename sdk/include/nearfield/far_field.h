#pragma once
/// \file far_field.h
/// Far-field views of a light field: flux inside a cone of directions, the near/far
/// discrepancy of wall irradiance at a distance, and the distance beyond which the far
/// field is good enough (DESIGN §5: "about five times the luminaire's size", measured here
/// instead of assumed).

#include <string>
#include <vector>

#include "nearfield/light_field.h"

namespace nearfield {

/// ∫ I(ω) dω over the directions within half_angle_deg of `axis` (W or lm): Gauss–Legendre
/// in θ (12 points) and the midpoint rule in φ (48 points) over the exact intensity.
double flux_in_cone(const LightField& lf, Vec3 axis, double half_angle_deg, int channel = 0);

/// Far-field intensity on a (C, γ) grid, W/sr or cd: γ the polar angle from the optical
/// axis +z (γ = 0 along +z), C the azimuth around it, from +x towards +y. values[ic·nγ + iγ].
/// Each value is intensity() in that direction (exact for planar files).
struct IntensityTable {
    std::vector<double> c_deg, gamma_deg;
    std::vector<double> values;
    double at(std::size_t ic, std::size_t ig) const { return values[ic * gamma_deg.size() + ig]; }
};
/// What clamping a table's negative values to 0 costs (a candela table cannot hold them;
/// a signed light field rings below 0 outside its beam): how many, and the flux they hold
/// relative to the flux of the positive values, both integrated over the grid's solid
/// angle (trapezoids in γ, uniform C cells). 0 for a non-negative light field.
struct ClampCost {
    std::size_t values = 0;
    double flux_fraction = 0;
};
ClampCost negative_intensity(const IntensityTable& t);

/// Throws InvalidArgument for an empty grid or angles that are not finite.
IntensityTable intensity_table(const LightField& lf, const std::vector<double>& c_deg, const std::vector<double>& gamma_deg,
                               int channel = 0);
/// Write a table as CSV (first row "gamma_deg\C_deg" then the C angles; one row per γ),
/// atomically (temporary file, then rename). Throws Error.
void write_intensity_csv(const std::string& path, const IntensityTable& t, const std::string& unit);

/// RMS and maximum of (far-field − near-field) wall irradiance at distance D, in units of
/// the near field's peak, over the pixels within half_angle_deg of the axis.
struct NearFarDiscrepancy {
    double distance_m = 0;
    double rms_rel_peak = 0, max_rel_peak = 0;
};
NearFarDiscrepancy near_far_discrepancy(const LightField& lf, double distance_m, double half_angle_deg = 14.0,
                                        int pixels = 121, int channel = 0);

/// The smallest distance in [d_min, d_max] (bisection to 1%) at which the discrepancy's
/// RMS falls below `tolerance`; d_max if it never does. Assumes the discrepancy decreases
/// with distance, which it does for a source of finite size.
double far_field_distance(const LightField& lf, double tolerance, double d_min, double d_max,
                          double half_angle_deg = 14.0, int channel = 0);

}  // namespace nearfield
