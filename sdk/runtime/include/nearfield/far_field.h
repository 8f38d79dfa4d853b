#pragma once
/// \file far_field.h
/// Far-field views of a light field: flux inside a cone of directions, the near/far
/// discrepancy of wall irradiance at a distance, and the distance beyond which the far
/// field is good enough (docs/DESIGN.md §5: "about five times the luminaire's size", measured here
/// instead of assumed).

#include <optional>
#include <string>
#include <utility>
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
    std::vector<double> c_deg;      ///< the azimuths C (degrees)
    std::vector<double> gamma_deg;  ///< the polar angles γ from +z (degrees)
    std::vector<double> values;     ///< W/sr or cd, values[ic·nγ + iγ]
    /// Like values: whether the file measured the direction (LightField::covers_direction);
    /// a 0 there is "not measured", not darkness. write_intensity_csv writes such values as nan.
    std::vector<unsigned char> covered;
    double at(std::size_t ic, std::size_t ig) const { return values[ic * gamma_deg.size() + ig]; }
};
/// What clamping a table's negative values to 0 costs (a candela table cannot hold them;
/// a signed light field rings below 0 outside its beam): how many, and the flux they hold
/// relative to the flux of the positive values, both by table_flux (so: the share of the
/// written table's flux that clamping added). 0 for a non-negative light field.
struct ClampCost {
    std::size_t values = 0;
    double flux_fraction = 0;
};
ClampCost negative_intensity(const IntensityTable& t);

/// Throws InvalidArgument for an empty grid, angles that are not finite, or a grid larger
/// than one array may be (size_limit.h). Reports progress per C plane ("intensity") and
/// stops when cancelled (cancel.h).
IntensityTable intensity_table(const LightField& lf, const std::vector<double>& c_deg,
                               const std::vector<double>& gamma_deg, int channel = 0);
/// intensity_table on the uniform grid C = 0, c_step, … below 360° and γ = 0, γ_step, … up
/// to gamma_max_deg (the last γ appended when the step does not reach it). Throws
/// InvalidArgument naming c_step_deg, gamma_step_deg or gamma_max_deg out of range, or the
/// steps when the grid is larger than one array may be, before anything is allocated.
IntensityTable intensity_grid(const LightField& lf, double c_step_deg, double gamma_step_deg,
                              double gamma_max_deg, int channel = 0);

/// The flux of a (C, γ) table as a reader of IES or EULUMDAT files sees it: values
/// interpolated linearly in C around the full circle (a last plane below 360° wraps to the
/// first) and linearly in γ, 0 outside the γ range, integrated exactly over solid angle.
/// `c_deg` ascending in [0, 360], `gamma_deg` ascending in [0, 180]; values[ic·nγ + iγ].
double table_flux(const std::vector<double>& c_deg, const std::vector<double>& gamma_deg,
                  const std::vector<double>& values);

/// A table's flux by each rule its readers integrate it with (the values' unit times sr: W
/// or lm). All weigh the C planes alike, by the trapezoid rule around the circle (a listed
/// 360° plane closes it, a last plane below 360° wraps to the first); they differ in γ, on
/// [γⱼ, γⱼ₊₁] with h = γⱼ₊₁ − γⱼ (radians):
struct TableFluxRules {
    /// The linear interpolant integrated exactly against sin γ dγ (table_flux).
    double exact = 0;
    /// The composite trapezoid rule on I(γ) sin γ: h (Iⱼ sin γⱼ + Iⱼ₊₁ sin γⱼ₊₁) / 2, the
    /// textbook numerical form of Φ = ∫∫ I sin γ dγ dC.
    double trapezoid = 0;
    /// The zonal rule: the band's solid angle per radian of C, cos γⱼ − cos γⱼ₊₁ (the zonal
    /// constants 2π(cos γ₁ − cos γ₂) of the IES Lighting Handbook's zonal-lumen method), times
    /// the mean of its two ends (Iⱼ + Iⱼ₊₁) / 2: the flux eulumdat 0.7.1 computes for a .ldt
    /// (crates/eulumdat/src/calculations.rs, downward_for_plane).
    double zonal = 0;
    /// The trapezoid rule on I sin γ of the plain mean of the listed planes, times 2π: the flux
    /// eulumdat 0.7.1 gives an absolute IES file it imports (crates/eulumdat/src/ies.rs,
    /// calculate_flux_from_intensities). A table listing 360° counts C = 0 twice in it: the
    /// export reports this rule but does not choose its grid by it (far_field_grid).
    double plane_mean = 0;
};
/// The flux of a table by each rule (TableFluxRules); arguments as table_flux.
TableFluxRules table_flux_rules(const std::vector<double>& c_deg,
                                const std::vector<double>& gamma_deg,
                                const std::vector<double>& values);
/// The tightest flux tolerance a far-field grid may be asked for: no table is closer.
constexpr double kMinFluxTolerance = 1e-6;

/// How a far-field export asks for its (C, γ) grid. C counts as IES and EULUMDAT count it
/// (from +x towards −y); γ from the optical axis +z, taken as nadir.
struct FarFieldGridRequest {
    double c_step_deg = 0;      ///< 0: choose from the ladder (far_field_grid)
    double gamma_step_deg = 0;  ///< 0: choose from the ladder
    double gamma_max_deg = 180;
    bool close_circle = false;  ///< list C = 360° too (IES); EULUMDAT stops one step before
    /// The table's flux (of the signed values) by the exact, trapezoid and zonal rules of
    /// TableFluxRules must be within this fraction of the light field's: a grid too coarse
    /// for a narrow beam misses it or counts it too often, and the rules disagree on it (the
    /// default 15° x 5° EULUMDAT grid held −8% to +37% of the headlight's flux, depending on
    /// the reader; a 10° x 2.5° one 99.7% exactly but 98.7% by the trapezoid). A signed
    /// file's negative values, written as 0, add to this on any grid (ClampCost). In
    /// [kMinFluxTolerance, 1].
    double flux_tolerance = 0.005;
    int channel = 0;
    std::string format = "far-field";  ///< for messages: "IES", "EULUMDAT"
};

/// The grid and its table. `table.c_deg` holds C as the request counts it.
struct FarFieldGrid {
    double c_step_deg = 0, gamma_step_deg = 0;
    IntensityTable table;
    /// Each rule's flux of the table (signed values) / the light field's flux.
    TableFluxRules flux_ratios;
    double flux_ratio = 0;  ///< flux_ratios.exact: table_flux / the light field's flux
    bool chosen = false;    ///< the steps came from the ladder
    /// Directions of the table the file does not cover (LightField::covers_direction): their
    /// 0 is "not measured", not darkness. `covered_gamma_max_deg`: the largest γ covered.
    std::size_t uncovered = 0;
    double covered_gamma_max_deg = 0;
};

/// Steps the export tries, coarsest first, when none are given: each divides 360° and 180°.
const std::vector<std::pair<double, double>>& far_field_step_ladder();

/// The table a far-field export writes. With both steps given: that grid, refused (Error
/// naming each rule's flux and the tolerance) when a rule misses the flux (the exact,
/// trapezoid and zonal rules; the planes' mean is reported only). With a step left 0: the
/// first rung of the ladder (the given step kept) on which those rules hold the flux; Error
/// when even the finest does not. Throws InvalidArgument for steps, γ max
/// or the flux tolerance out of range.
FarFieldGrid far_field_grid(const LightField& lf, const FarFieldGridRequest& request);

/// The factor from the file's unit to lumens (a far-field table's candela, a lamp's flux):
/// 1 for a photometric file, `efficacy_lm_per_w` for a radiometric one. Throws
/// InvalidArgument ("efficacy", expecting a finite lm/W > 0; `holds` names what the format
/// holds) for a radiometric file without one — the IES and EULUMDAT exporters' one rule.
double lumens_per_unit(const LightField& lf, std::optional<double> efficacy_lm_per_w,
                       const std::string& holds);

/// Write a table as CSV (first row "gamma_deg\C_deg" then the C angles; one row per γ),
/// atomically (temporary file, then rename). Throws Error.
void write_intensity_csv(const std::string& path, const IntensityTable& t, const std::string& unit);

/// RMS and maximum of (far-field − near-field) wall irradiance at distance D, in units of
/// the near field's peak, over the pixels within half_angle_deg of the axis.
struct NearFarDiscrepancy {
    double distance_m = 0;    ///< the wall's distance (m)
    double rms_rel_peak = 0;  ///< RMS of far − near over the pixels, / the near peak
    double max_rel_peak = 0;  ///< the largest |far − near|, / the near peak
};
/// The discrepancy at one distance (NearFarDiscrepancy above).
NearFarDiscrepancy near_far_discrepancy(const LightField& lf, double distance_m,
                                        double half_angle_deg = 14.0, int pixels = 121,
                                        int channel = 0);

/// The smallest distance in [d_min, d_max] (bisection to 1%) at which the discrepancy's
/// RMS falls below `tolerance`; d_max if it never does. Assumes the discrepancy decreases
/// with distance, which it does for a source of finite size. Throws InvalidArgument for a
/// tolerance that is not finite and > 0, or a range not beyond S.
double far_field_distance(const LightField& lf, double tolerance, double d_min, double d_max,
                          double half_angle_deg = 14.0, int channel = 0);

}  // namespace nearfield
