#pragma once
/// \file tm25.h
/// IES TM-25-13 ray files: read them (to import a measured ray set into the B-spline basis
/// through the virtual rig), and write them (export any number of rays drawn from a light
/// field). Positions in TM-25 are millimetres, directions unit vectors, one float32 record
/// per ray: x y z kx ky kz, then the optional items the header's flags announce.
///
/// Layout (TM-25-13 §4.7): a 256-byte header (file type "TM25", version 2013, creation
/// method, luminous and radiant flux, ray count, date, …, 168 reserved bytes), eight int32
/// flags (position, direction, radiant flux, wavelength, luminous flux, Stokes,
/// tristimulus, spectrum index), nine 1000-character UTF-32 descriptions, the spectral
/// tables (padded to 32 bytes), the additional column names (512 bytes each) and text
/// block, then the rays.

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "nearfield/light_field.h"
#include "nearfield/ray_projection.h"

namespace nearfield {

struct Tm25RaySet {
    std::int32_t creation_method = 0;           ///< 0 simulation, 1 measurement
    float luminous_flux = 0, radiant_flux = 0;  ///< header totals (may disagree with the rays)
    std::uint64_t n_rays = 0;
    std::string date;
    std::int32_t spectrum_type = 0;
    float wavelength_nm = 0;
    bool has_radiant = false, has_wavelength = false, has_luminous = false, has_stokes = false,
         has_tristimulus = false, has_spectrum_index = false;
    std::int32_t additional_items = 0;
    std::string name, manufacturer;
    std::uint64_t data_offset = 0;              ///< byte where the rays start
    int items = 6;                              ///< floats per ray
    int radiant_item = -1, luminous_item = -1;  ///< column of each flux, −1 if absent
    std::vector<float> rays;  ///< n_rays × items, as stored (mm, unit vectors, W or lm)

    const float* ray(std::size_t i) const { return rays.data() + i * std::size_t(items); }
    /// The flux of ray i in the file's primary quantity (radiant if present, else luminous).
    double rays_flux = 0;               ///< Σ flux over the rays (read_tm25), what the set carries
    std::vector<std::string> warnings;  ///< e.g. a header total that disagrees with the rays
    double flux(std::size_t i) const;
    bool photometric() const { return !has_radiant; }
};

/// Read a TM-25 file. Throws Error naming the file, the section (TM-25 clause) and value.
Tm25RaySet read_tm25(const std::string& path);

/// The seed export_tm25 draws its rays with unless told otherwise.
constexpr std::uint64_t kExportTm25Seed = 1;

/// Write `n` rays drawn from `lf` by the positive sampler (rays distributed as max(L̃, 0),
/// equal flux each, summing to its positive flux) as a TM-25 file (creation method 0,
/// radiant or luminous flux per the file's units), atomically. Returns the set written.
/// A ray file holds positive rays only: for a non-negative light field (the non-negative
/// projection) they carry exactly its flux. A signed one is refused (Error naming the
/// smallest coefficient and Σ|c|/Σc, and `convert --nonnegative`) unless `allow_signed`,
/// when the rays carry max(L̃, 0) — more flux than the file (+27% for the disk, +62% for
/// the headlight on the small preset).
Tm25RaySet export_tm25(const LightField& lf, const std::string& path, std::uint64_t n,
                       std::uint64_t seed = kExportTm25Seed,
                       const std::string& name = "nearfield light field",
                       bool allow_signed = false);

/// The rays of a set in the luminaire frame: origins from mm to m, directions as stored,
/// each with its flux in the file's primary quantity.
std::vector<FluxRay> flux_rays(const Tm25RaySet& rays);

/// Import a TM-25 file into the basis directly (project_rays(): the rays' own inner
/// products with the basis, then the exact dual; no rig in between), written to
/// `out_nfl` in the file's units (lm for luminous rays).
RayProjectionReport import_tm25(const std::string& path, const std::string& out_nfl,
                                RayProjectionSettings settings = {});

}  // namespace nearfield
