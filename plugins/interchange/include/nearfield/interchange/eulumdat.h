#pragma once
/// \file eulumdat.h
/// EULUMDAT (.ldt) far-field files: the far field of a light field as luminous intensity
/// in cd per 1000 lm on C-planes (no symmetry), and a reader. Angles as the IES export
/// (ies.h): γ from the optical axis +z taken as nadir, C = 0 along +x, C = 90 along −y.
/// Lines 1–29 are the format's fixed header (Stockmar 1990/1998); line 27's ten direct
/// ratios, which depend on room photometry this project does not model, are written as 0.

#include <optional>
#include <string>
#include <vector>

#include "nearfield/far_field.h"
#include "nearfield/light_field.h"

namespace nearfield {

/// A EULUMDAT (.ldt) photometric file: its header lines and cd/klm table.
struct EulumdatFile {
    std::string company, report, luminaire, luminaire_number, file_name, date;
    int type = 3;      ///< Ityp: 3 = point source with any other symmetry
    int symmetry = 0;  ///< Isym: 0 = none (all C-planes given)
    /// Export only (not in the file's data): negative values of the far field written as 0,
    /// and the flux they held relative to the positive values' (far_field.h, ClampCost).
    std::size_t clamped_values = 0;
    double clamped_flux_fraction = 0;  ///< export only: the clamped values' flux, relative
    double flux_ratio = 0;  ///< export only: the table's flux / the light field's (FarFieldGrid)
    /// Export only: the table's flux by each reader's rule / the light field's (FarFieldGrid).
    TableFluxRules flux_ratios;
    /// Export only: table directions the file does not cover (written 0: not measured) and
    /// the largest γ it covers (FarFieldGrid).
    std::size_t uncovered_values = 0;
    double covered_gamma_max_deg = 0;
    double length_mm = 0, width_mm = 0, height_mm = 0;  ///< luminaire
    double lum_length_mm = 0, lum_width_mm = 0;         ///< luminous area
    double downward_flux_percent = 100, lor_percent = 100, conversion_factor = 1, tilt_deg = 0;
    double lamp_flux_lm = 0;    ///< total luminous flux of the lamps (line 26c), the cd/klm base
    std::vector<double> c_deg;  ///< the C-planes (degrees)
    std::vector<double> gamma_deg;   ///< the angles γ in each plane (degrees, from nadir)
    std::vector<double> cd_per_klm;  ///< [C][γ]
    double at(std::size_t ic, std::size_t ig) const {
        return cd_per_klm[ic * gamma_deg.size() + ig];
    }
    /// cd/klm in any direction (C, γ in degrees): C folded by the symmetry into the stored
    /// planes, then linear interpolation in C and γ; 0 outside the γ range.
    double value(double c_deg, double gamma_deg) const;
};

/// How export_eulumdat samples the far field.
struct EulumdatExportOptions {
    /// Mc = 360 / step C-planes (0 … 360 − step); 0: chosen for the beam (far_field.h,
    /// far_field_grid). A given step must divide 360.
    double c_step_deg = 0;
    double gamma_step_deg = 0;      ///< Ng = 180 / step + 1 angles (0 … 180); 0: chosen
    double flux_tolerance = 0.005;  ///< as IesExportOptions
    /// The luminaire's height (line 15) in mm. A light field records the light crossing S,
    /// not the depth of the body behind it: 0 (EULUMDAT's flat luminaire) unless given.
    double height_mm = 0;
    std::optional<double> efficacy_lm_per_w;  ///< for radiometric files, as IesExportOptions
    std::string luminaire = "near-field light source";
};

/// Write the far field of `lf` as EULUMDAT, atomically. The cd/klm base is the light
/// field's flux. Throws InvalidArgument (bad options, radiometric without efficacy) or Error.
EulumdatFile export_eulumdat(const LightField& lf, const std::string& path,
                             const EulumdatExportOptions& opt = {});

/// Read a .ldt file, any symmetry indicator: c_deg holds the angles of the stored planes
/// (Isym 1: one; 2: C0…C180; 3: C90…C270; 4: C0…C90; 0: all), cd_per_klm their values.
/// Throws Error naming the file, line and field.
EulumdatFile read_eulumdat(const std::string& path);

}  // namespace nearfield
