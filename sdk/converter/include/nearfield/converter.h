#pragma once
/// \file converter.h
/// From filtered HDR acquisitions to a .nfl file (docs/DESIGN.md §2–3; the report's numerical half
/// of the projection): for each image, exact inner products with the M basis (each pixel
/// is the average irradiance over its footprint, so ∫_pixel Φ_k Φ_l is integrated
/// exactly), then the dual along s, t and u, v, then the file with its provenance.
/// Images are read one at a time per thread: memory is bounded by the coefficient tensor.

#include <cstdint>
#include <string>
#include <vector>

#include "nearfield/format/header.h"
#include "nearfield/manifest.h"
#include "nearfield/nonnegative.h"

namespace nearfield {

/// How convert_acquisition turns the images into coefficients and stores them.
struct ConvertOptions {
    std::string dual = "exact";  ///< "exact", "taps=K" or "taps=K,renormalised"
    int threads = 0;             ///< 0 = hardware concurrency; the solver's too
    /// The non-negative projection (nonnegative.h): c ≥ 0 with the exact dual's flux,
    /// started from the exact dual (requires dual = "exact").
    bool nonnegative = false;
    NonnegativeSettings nonnegative_settings;  ///< tolerance, iteration cap, progress
    /// How the file stores coefficients: float32, or half (2 bytes, 11-bit significand: a
    /// relative rounding of at most 2⁻¹¹ per coefficient, scaled into half's normal range).
    SampleType sample_type = SampleType::Float32;
};

/// What convert_acquisition did: the basis, the time, the flux and the sign of the result.
struct ConvertReport {
    int images = 0;                                    ///< the acquisition's images read
    std::array<std::int64_t, 4> counts{{0, 0, 0, 0}};  ///< nS,u nS,v nM,s nM,t
    double seconds = 0;                                ///< the whole conversion (wall clock)
    double flux = 0;                                   ///< channel 0, W or lm
    double negative_fraction = 0;                      ///< of coefficients < 0
    double border_energy_fraction = 0;                 ///< Σ|L| on border functions / Σ|L|
    double roundtrip_residual = 0;  ///< max |G⁴·L − c| / max |c| (≈ 1e-16 for the exact dual)
    double min_coefficient = 0;     ///< the written file's smallest coefficient (all channels)
    double abs_flux_ratio = 0;      ///< the written file's Σ|c| / Σc (1 when non-negative)
    bool nonnegative = false;       ///< the non-negative projection was used
    NonnegativeReport solve;        ///< its iterations, residual, time (channel 0)
    std::uint64_t negative_pixels = 0;   ///< image pixels below 0 (noise), used as they are
    std::uint64_t saturated_pixels = 0;  ///< image pixels at the manifest's saturation level
    std::vector<std::string> warnings;   ///< what the conversion noticed and went on with
};

/// Convert and write `out_nfl` atomically. Throws Error (naming file and place) on bad
/// data, and for an acquisition that holds no light (every pixel of every image 0 or below:
/// a file of flux 0); never writes a partial output.
ConvertReport convert_acquisition(const std::string& manifest_path, const std::string& out_nfl,
                                  const ConvertOptions& options = {});

}  // namespace nearfield
