#pragma once
/// \file header.h
/// The in-memory header of a .nfl file (format/SPEC.md, version 1). All lengths in metres,
/// in the luminaire frame; wavelengths in nm; flux in W (radiometric) or lm (photometric).

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace nearfield {

/// Version of the .nfl specification this library writes and reads.
constexpr int kNflVersion = 1;

enum class Configuration { Planar, Cylindrical };
enum class Units { Radiometric, Photometric };
enum class SampleType { Float32, Half };
enum class Compression { Zip, None };

/// One surface's B-spline basis: function (i, j) is Φ_i(x)·Φ_j(y), centre of (0, 0) at
/// origin_m, spacing_m per axis. On a cylinder x is arc length R·φ and y the height.
struct BasisInfo {
    int degree = 2;                               ///< of the B-splines on both axes
    std::array<double, 2> spacing_m{{0.0, 0.0}};  ///< knot spacing per axis (m)
    std::array<double, 2> origin_m{{0.0, 0.0}};   ///< centre of function (0, 0) (m)
    std::array<std::int64_t, 2> count{{0, 0}};    ///< functions per axis
};

/// Two parallel planes z = s_z_m (S, the filter) and z = m_z_m (M, the screen), with
/// (u, v) and (s, t) the x and y coordinates on them.
struct PlanarGeometry {
    double s_z_m = 0.0;  ///< the plane S, z = s_z_m (m)
    double m_z_m = 0.0;  ///< the plane M, z = m_z_m (m)
};

/// Two coaxial cylinders. φ is measured around `axis_direction` from `angular_origin`
/// (a unit vector perpendicular to the axis); height along the axis from `axis_origin_m`.
struct CylindricalGeometry {
    std::array<double, 3> axis_origin_m{{0.0, 0.0, 0.0}};
    std::array<double, 3> axis_direction{{0.0, 1.0, 0.0}};
    std::array<double, 3> angular_origin{{0.0, 0.0, 1.0}};
    double radius_s_m = 0.0;  ///< the cylinder S's radius (m)
    double radius_m_m = 0.0;  ///< the cylinder M's radius (m)
};

/// Where the data came from.
struct Provenance {
    std::string software;       ///< e.g. "nearfield 0.1.0"
    std::string manifest_hash;  ///< hash of the acquisition manifest ("" if none)
    std::string dual_method;    ///< "exact", "taps" or "none"
    int dual_taps = 0;          ///< K for "taps", else 0
    /// The coefficients were constrained to c ≥ 0 (the non-negative projection): the
    /// light field is non-negative everywhere. Absent in a file means false.
    bool nonnegative = false;
    /// The non-negative projection's solver and how it ended (docs/NONNEGATIVE.md), channel
    /// 0: "rl", "pg" or "l2"; "" when none ran or the file predates these attributes (then
    /// the four below are absent too and keep their defaults).
    std::string nonnegative_method;
    int nonnegative_iterations = 0;  ///< iterations run
    /// pg, l2: the projected-gradient residual the tolerance was on; rl: the measurement
    /// residual ‖A·c − b‖/‖b‖ (it has no optimality test).
    double nonnegative_residual = 0.0;
    bool nonnegative_converged = false;             ///< pg, l2: residual ≤ tolerance; rl: true
    double nonnegative_measurement_residual = 0.0;  ///< rl, pg: ‖A·c − b‖/‖b‖
    std::string created_utc;                        ///< ISO 8601, filled by the writer when empty
};

/// Everything a .nfl file says besides its coefficients.
struct NflHeader {
    int version = kNflVersion;  ///< of the format specification (format/SPEC.md)
    Configuration configuration = Configuration::Planar;  ///< "planar" or "cylindrical"
    PlanarGeometry planar;
    CylindricalGeometry cylindrical;
    /// Row-major 4×4 luminaire-to-world transform (identity by default).
    std::array<double, 16> luminaire_to_world{{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}};
    BasisInfo basis_s;  ///< filter surface S, coordinates (u, v), index (m, n)
    BasisInfo basis_m;  ///< measurement surface M, coordinates (s, t), index (k, l)
    /// {"Y"}, {"R","G","B"}, or spectral bands {"S000", "S001", …} with wavelengths_nm.
    std::vector<std::string> channels{"Y"};
    std::vector<double> wavelengths_nm;  ///< per channel, spectral files only (nm)
    Units units = Units::Radiometric;    ///< "radiometric" (W) or "photometric" (lm)
    /// Total flux per channel (W or lm) = Σ coefficients · hS_u·hS_v·hM_s·hM_t. The writer
    /// computes it; the reader checks it.
    std::vector<double> flux;
    /// Stored value = coefficient / scale (a power of two; ≠ 1 only for half storage).
    double scale = 1.0;
    /// The smallest coefficient over all channels (W·m⁻⁴ or lm·m⁻⁴) and Σ|c| / Σc over all
    /// channels (1 for a non-negative file; 0 when Σc ≤ 0). The writer computes both and
    /// the reader checks them; NaN in a header read from a file that lacks them.
    double min_coefficient = std::numeric_limits<double>::quiet_NaN();
    double abs_flux_ratio = std::numeric_limits<double>::quiet_NaN();  ///< Σ|c| / Σc (above)
    Provenance provenance;                                             ///< where the data came from
    SampleType sample_type = SampleType::Float32;                      ///< "float32" or "half"
    Compression compression = Compression::Zip;
    std::string checksum;  ///< "crc32c:xxxxxxxx" of the stored data; set by the writer

    /// Mosaic width = count_S,u · count_M,s; height = count_S,v · count_M,t (EXR pixels).
    std::int64_t mosaic_width() const { return basis_s.count[0] * basis_m.count[0]; }
    std::int64_t mosaic_height() const { return basis_s.count[1] * basis_m.count[1]; }
};

/// Configuration name as in the file: "planar" or "cylindrical".
const char* to_string(Configuration c) noexcept;
/// Units name as in the file: "radiometric" or "photometric".
const char* to_string(Units u) noexcept;
/// Storage name, as `nearfield convert --storage` takes it: "float32" or "half".
const char* to_string(SampleType t) noexcept;
/// The storage by name: "float32" or "half" (InvalidArgument naming `field` otherwise).
SampleType sample_type_from_name(const std::string& name, const std::string& field = "storage");
/// Channel set as written into nearfield.channels: "Y", "R,G,B" or "spectral".
std::string channel_set_name(const std::vector<std::string>& channels);

/// Coefficients of a .nfl file in mosaic order, channels interleaved:
/// value(m, n, k, l, c) = data[((n·nl + l)·W + m·nk + k)·C + c], W = nm·nk. Owned here.
struct NflCoefficients {
    std::int64_t width = 0, height = 0, channels = 0;
    std::vector<float> data;

    std::size_t index(std::int64_t m, std::int64_t n, std::int64_t k, std::int64_t l,
                      std::int64_t c, std::int64_t nk, std::int64_t nl) const {
        return std::size_t(((n * nl + l) * width + m * nk + k) * channels + c);
    }
};

/// A whole file.
struct NflFile {
    NflHeader header;
    NflCoefficients coefficients;
};

}  // namespace nearfield
