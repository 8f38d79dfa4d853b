#pragma once
/// \file ies.h
/// IES LM-63-2002 far-field files: export a light field's far field as Type C photometry,
/// and read such files back (names the file, line and field on bad input).
///
/// Frames: LM-63 Type C measures vertical angles from nadir and horizontal angles
/// counterclockwise seen from above. The luminaire frame's optical axis +z is taken as
/// nadir and +x as the 0° plane, so the IES axes are X = +x, Y = −y, Z (up) = −z (a half
/// turn about x): IES direction (C, γ) = (sin γ cos C, −sin γ sin C, cos γ) here.

#include <optional>
#include <string>
#include <vector>

#include "nearfield/far_field.h"
#include "nearfield/light_field.h"

namespace nearfield {

/// An IES LM-63-2002 photometric file: its keywords, geometry and candela table.
struct IesFile {
    std::vector<std::pair<std::string, std::string>> keywords;  ///< [KEYWORD] text, in order
    int lamps = 1;
    double lumens_per_lamp = -1;  ///< −1: absolute photometry
    double multiplier = 1;
    int photometric_type = 1;                  ///< 1 = C, 2 = B, 3 = A
    int units_type = 2;                        ///< 1 = feet, 2 = metres
    double width = 0, length = 0, height = 0;  ///< luminous dimensions (Y, X, Z)
    double ballast_factor = 1, input_watts = 0;
    std::vector<double> vertical_deg;    ///< vertical angles γ (degrees, from nadir)
    std::vector<double> horizontal_deg;  ///< horizontal angles C (degrees)
    std::vector<double> candela;         ///< [horizontal][vertical], already times the multiplier
    /// Export only (not in the file's data): negative values of the far field written as 0,
    /// and the flux they held relative to the positive values' (far_field.h, ClampCost).
    std::size_t clamped_values = 0;
    double clamped_flux_fraction = 0;  ///< export only: the flux of the clamped values, relative
    double flux_ratio = 0;  ///< export only: the table's flux / the light field's (FarFieldGrid)
    /// Export only: the table's flux by each reader's rule / the light field's (FarFieldGrid).
    TableFluxRules flux_ratios;
    /// Export only: table directions the file does not cover (written 0: not measured) and
    /// the largest γ it covers (FarFieldGrid).
    std::size_t uncovered_values = 0;
    double covered_gamma_max_deg = 0;  ///< export only: the largest γ the file covers
    double at(std::size_t ih, std::size_t iv) const {
        return candela[ih * vertical_deg.size() + iv];
    }
};

/// How export_ies samples the far field and what it writes in the keywords.
struct IesExportOptions {
    /// Horizontal angles 0, step, …, 360 (closing the circle); 0: chosen for the beam
    /// (far_field.h, far_field_grid: the coarsest rung of its ladder that holds the flux).
    double c_step_deg = 0;
    double gamma_step_deg = 0;  ///< vertical angles 0, step, …, gamma_max; 0: chosen
    double gamma_max_deg = 90;  ///< the last vertical angle (90: the lower hemisphere)
    /// The table must hold the light field's flux within this fraction (FarFieldGridRequest).
    double flux_tolerance = 0.005;
    /// The luminous opening's height (Z) in metres: 0 (flat) unless given; the light field
    /// records where the light crosses S, not the depth of what emits it.
    double height_m = 0;
    /// For radiometric files: lm per W to turn W/sr into cd, finite and > 0 (none: refused,
    /// the file has no photometric meaning without it). Photometric files ignore it.
    std::optional<double> efficacy_lm_per_w;
    std::string test = "nearfield far-field export";  ///< the [TEST] keyword
    std::string luminaire;                            ///< the [LUMINAIRE] keyword ("": none)
};

/// The far field of `lf` as an IES file (candela on the grid of `opt`), written atomically.
/// Throws InvalidArgument for bad options or a radiometric file without efficacy, Error on I/O.
IesFile export_ies(const LightField& lf, const std::string& path, const IesExportOptions& opt = {});

/// Read an LM-63 file (1995 or 2002; TILT=NONE). Throws Error naming file, line and field.
IesFile read_ies(const std::string& path);

}  // namespace nearfield
