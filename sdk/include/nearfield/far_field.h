#pragma once
/// \file far_field.h
/// Far-field views of a light field: flux inside a cone of directions, the near/far
/// discrepancy of wall irradiance at a distance, and the distance beyond which the far
/// field is good enough (DESIGN §5: "about five times the luminaire's size", measured here
/// instead of assumed).

#include "nearfield/light_field.h"

namespace nearfield {

/// ∫ I(ω) dω over the directions within half_angle_deg of `axis` (W or lm): Gauss–Legendre
/// in θ (24 points) and the trapezoid rule in φ (48 points) over the exact intensity.
double flux_in_cone(const LightField& lf, Vec3 axis, double half_angle_deg, int channel = 0);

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
