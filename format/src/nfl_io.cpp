#include "nearfield/format/nfl_io.h"

#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStdIO.h>
#include <OpenEXR/ImfVersion.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>

#include "attributes.h"
#include "nearfield/atomic_file.h"
#include "nearfield/error.h"
#include "nearfield/format/checksum.h"
#include "nearfield/input_file.h"
#include "nearfield/threads.h"
#include "nearfield/utc_time.h"
#include "streams.h"

namespace nearfield {

const char* to_string(Configuration c) noexcept {
    return c == Configuration::Planar ? "planar" : "cylindrical";
}
const char* to_string(Units u) noexcept {
    return u == Units::Radiometric ? "radiometric" : "photometric";
}
const char* to_string(SampleType t) noexcept { return t == SampleType::Half ? "half" : "float32"; }
SampleType sample_type_from_name(const std::string& name, const std::string& field) {
    if (name == "float32") return SampleType::Float32;
    if (name == "half") return SampleType::Half;
    throw InvalidArgument(field, "'float32' or 'half'", "'" + name + "'");
}
std::string channel_set_name(const std::vector<std::string>& channels) {
    if (channels == std::vector<std::string>{"Y"}) return "Y";
    if (channels == std::vector<std::string>{"R", "G", "B"}) return "R,G,B";
    return "spectral";
}

namespace {

using E = FormatErrorCode;

std::string num(double v) { return message_number(v); }
std::string pair(const std::array<double, 2>& a) {
    return "(" + num(a[0]) + ", " + num(a[1]) + ")";
}

bool finite_all(std::initializer_list<double> v) {
    return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

// Overflow-safe product; false on overflow.
bool mul(std::uint64_t a, std::uint64_t b, std::uint64_t& out) {
    return !__builtin_mul_overflow(a, b, &out);
}

constexpr std::int64_t kMaxCountPerAxis = 1 << 24;

// Geometry limits (metres): a luminaire frame of ±1000 km and knots of at least 1 nm hold
// every light source while keeping h⁴, g and 1/g finite in double.
constexpr double kMaxLength_m = 1e6, kMinSpacing_m = 1e-9;

void validate_basis(const BasisInfo& b, const std::string& prefix, const std::string& file) {
    if (b.degree < 0 || b.degree > 9)
        throw FormatError(E::BadValue, "degree out of range", file, prefix + ".degree", "0…9",
                          std::to_string(b.degree));
    if (!finite_all({b.spacing_m[0], b.spacing_m[1]}) || !(b.spacing_m[0] > 0) ||
        !(b.spacing_m[1] > 0))
        throw FormatError(E::BadValue, "spacing must be positive", file, prefix + ".spacing_m",
                          "finite values > 0", pair(b.spacing_m));
    if (!finite_all({b.origin_m[0], b.origin_m[1]}))
        throw FormatError(E::BadValue, "origin must be finite", file, prefix + ".origin_m",
                          "finite values", pair(b.origin_m));
    for (int a = 0; a < 2; ++a)
        if (b.count[std::size_t(a)] < 1 || b.count[std::size_t(a)] > kMaxCountPerAxis)
            throw FormatError(
                E::BadValue, "count out of range", file, prefix + ".count",
                "1…" + std::to_string(kMaxCountPerAxis) + " per axis",
                "(" + std::to_string(b.count[0]) + ", " + std::to_string(b.count[1]) + ")");
    // Finite is not enough to render: a spacing of 1e300 makes h⁴ and the flux infinite
    // (and the flux check vacuous). A luminaire frame of ±kMaxLength_m holds any lamp.
    for (int a = 0; a < 2; ++a) {
        const double h = b.spacing_m[std::size_t(a)], o = b.origin_m[std::size_t(a)];
        if (!(h >= kMinSpacing_m) || !(h * double(b.count[std::size_t(a)]) <= kMaxLength_m))
            throw FormatError(
                E::BadValue, "spacing out of range", file, prefix + ".spacing_m",
                num(kMinSpacing_m) + " m … a basis no longer than " + num(kMaxLength_m) + " m",
                pair(b.spacing_m));
        if (!(std::fabs(o) <= kMaxLength_m))
            throw FormatError(E::BadValue, "origin out of range", file, prefix + ".origin_m",
                              "within ±" + num(kMaxLength_m) + " m", pair(b.origin_m));
    }
}

void validate_geometry(const NflHeader& h, const std::string& file) {
    for (double v : h.luminaire_to_world)
        if (!std::isfinite(v))
            throw FormatError(E::BadValue, "transform must be finite", file,
                              "nearfield.frame.luminaire_to_world", "finite entries", num(v));
    const auto& t = h.luminaire_to_world;
    if (t[12] != 0 || t[13] != 0 || t[14] != 0 || t[15] != 1)
        throw FormatError(
            E::BadValue, "transform must be affine", file, "nearfield.frame.luminaire_to_world",
            "last row (0, 0, 0, 1)",
            "(" + num(t[12]) + ", " + num(t[13]) + ", " + num(t[14]) + ", " + num(t[15]) + ")");
    if (h.configuration == Configuration::Planar) {
        const auto& p = h.planar;
        if (!finite_all({p.s_z_m, p.m_z_m}))
            throw FormatError(E::BadValue, "plane positions must be finite", file,
                              "nearfield.planar", "finite z_S, z_M",
                              "z_S = " + num(p.s_z_m) + ", z_M = " + num(p.m_z_m));
        if (!(p.m_z_m > p.s_z_m))
            throw FormatError(E::BadValue, "the M plane must lie beyond the S plane", file,
                              "nearfield.planar.m_z_m", "z_M > z_S = " + num(p.s_z_m),
                              num(p.m_z_m));
        // Planes at ±1e308 are finite but their gap is not (all-NaN walls).
        if (!(std::fabs(p.s_z_m) <= kMaxLength_m) || !(std::fabs(p.m_z_m) <= kMaxLength_m) ||
            !(p.m_z_m - p.s_z_m >= kMinSpacing_m))
            throw FormatError(
                E::BadValue, "plane positions out of range", file, "nearfield.planar",
                "within ±" + num(kMaxLength_m) + " m, at least " + num(kMinSpacing_m) + " m apart",
                "z_S = " + num(p.s_z_m) + ", z_M = " + num(p.m_z_m));
        return;
    }
    const auto& c = h.cylindrical;
    auto norm = [](const std::array<double, 3>& v) {
        return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    };
    auto tri = [](const std::array<double, 3>& v) {
        return "(" + num(v[0]) + ", " + num(v[1]) + ", " + num(v[2]) + ")";
    };
    for (const auto& [name, v] : {std::pair{"axis_origin_m", &c.axis_origin_m},
                                  std::pair{"axis_direction", &c.axis_direction},
                                  std::pair{"angular_origin", &c.angular_origin}})
        if (!finite_all({(*v)[0], (*v)[1], (*v)[2]}))
            throw FormatError(E::BadValue, "vector must be finite", file,
                              std::string("nearfield.cylinder.") + name, "finite components",
                              tri(*v));
    if (std::fabs(norm(c.axis_direction) - 1.0) > 1e-9)
        throw FormatError(E::BadValue, "axis direction must be a unit vector", file,
                          "nearfield.cylinder.axis_direction", "length 1", tri(c.axis_direction));
    const double dot = c.axis_direction[0] * c.angular_origin[0] +
                       c.axis_direction[1] * c.angular_origin[1] +
                       c.axis_direction[2] * c.angular_origin[2];
    if (std::fabs(norm(c.angular_origin) - 1.0) > 1e-9 || std::fabs(dot) > 1e-9)
        throw FormatError(E::BadValue,
                          "angular origin must be a unit vector perpendicular to the axis", file,
                          "nearfield.cylinder.angular_origin", "unit, perpendicular to the axis",
                          tri(c.angular_origin));
    if (!std::isfinite(c.radius_s_m) || !(c.radius_s_m > 0))
        throw FormatError(E::BadValue, "radius must be positive", file,
                          "nearfield.cylinder.radius_s_m", "finite value > 0", num(c.radius_s_m));
    if (!(c.radius_m_m <= kMaxLength_m) || !(std::fabs(c.axis_origin_m[0]) <= kMaxLength_m) ||
        !(std::fabs(c.axis_origin_m[1]) <= kMaxLength_m) ||
        !(std::fabs(c.axis_origin_m[2]) <= kMaxLength_m))
        throw FormatError(E::BadValue, "cylinder out of range", file, "nearfield.cylinder",
                          "radii and axis origin within " + num(kMaxLength_m) + " m",
                          "R_M = " + num(c.radius_m_m));
    if (!std::isfinite(c.radius_m_m) || !(c.radius_m_m > c.radius_s_m))
        throw FormatError(E::BadValue, "the M cylinder must lie beyond the S cylinder", file,
                          "nearfield.cylinder.radius_m_m",
                          "finite R_M > R_S = " + num(c.radius_s_m), num(c.radius_m_m));
}

void validate_channels(const NflHeader& h, const std::string& file) {
    const std::string set = channel_set_name(h.channels);
    if (h.channels.empty() || h.channels.size() > 1000)
        throw FormatError(E::BadValue, "channel count out of range", file, "nearfield.channels",
                          "1…1000 channels", std::to_string(h.channels.size()));
    if (set == "spectral") {
        if (h.wavelengths_nm.size() != h.channels.size())
            throw FormatError(E::BadValue, "one wavelength per spectral band", file,
                              "nearfield.channels.wavelengths_nm",
                              std::to_string(h.channels.size()),
                              std::to_string(h.wavelengths_nm.size()));
        for (std::size_t i = 0; i < h.channels.size(); ++i) {
            char name[24];
            std::snprintf(name, sizeof name, "S%03zu", i);
            if (h.channels[i] != name)
                throw FormatError(E::BadValue, "spectral bands are named S000, S001, …", file,
                                  "nearfield.channels", name, h.channels[i]);
            const double w = h.wavelengths_nm[i];
            if (!std::isfinite(w) || !(w > 0) || (i > 0 && !(w > h.wavelengths_nm[i - 1])))
                throw FormatError(E::BadValue, "wavelengths must be positive and increasing", file,
                                  "nearfield.channels.wavelengths_nm", "increasing values > 0 nm",
                                  num(w) + " at band " + std::to_string(i));
        }
    } else if (!h.wavelengths_nm.empty()) {
        throw FormatError(E::BadValue, "wavelengths given for a non-spectral channel set", file,
                          "nearfield.channels.wavelengths_nm", "absent",
                          std::to_string(h.wavelengths_nm.size()) + " values");
    }
}

}  // namespace

void validate_header(const NflHeader& h, const std::string& file, const ReadLimits& limits) {
    if (h.version != kNflVersion)
        throw FormatError(E::UnsupportedVersion, "unsupported format version", file,
                          "nearfield.version", std::to_string(kNflVersion),
                          std::to_string(h.version));
    validate_geometry(h, file);
    validate_basis(h.basis_s, "nearfield.basis_s", file);
    validate_basis(h.basis_m, "nearfield.basis_m", file);
    validate_channels(h, file);
    if (!std::isfinite(h.scale) || !(h.scale > 0))
        throw FormatError(E::BadValue, "scale must be positive", file, "nearfield.scale",
                          "finite value > 0", num(h.scale));
    // Stored values (at most 65504 for half, 3.4e38 for float) times the scale must stay a
    // float32 coefficient: scale 1e300 gave all-NaN walls. The writer uses 1 for float32
    // and 2^(e − 14) for half, far inside these bounds.
    if (!(h.scale >= 0x1p-100) || !(h.scale <= 0x1p100))
        throw FormatError(E::BadValue, "scale out of range", file, "nearfield.scale",
                          "2^-100 … 2^100", num(h.scale));
    for (std::size_t c = 0; c < h.flux.size(); ++c)
        if (!std::isfinite(h.flux[c]))
            throw FormatError(E::BadValue, "flux must be finite", file,
                              "nearfield.flux." + (c < h.channels.size() ? h.channels[c] : "?"),
                              "finite value", num(h.flux[c]));
    if (!std::isnan(h.min_coefficient) && !std::isfinite(h.min_coefficient))
        throw FormatError(E::BadValue, "smallest coefficient must be finite", file,
                          "nearfield.min_coefficient", "finite value", num(h.min_coefficient));
    if (!std::isnan(h.abs_flux_ratio) && (!std::isfinite(h.abs_flux_ratio) ||
                                          !(h.abs_flux_ratio == 0 || h.abs_flux_ratio >= 1 - 1e-9)))
        throw FormatError(E::BadValue, "abs flux ratio must be 0 or >= 1", file,
                          "nearfield.abs_flux_ratio", "sum|c| / sum c >= 1, or 0 when sum c <= 0",
                          num(h.abs_flux_ratio));
    if (h.provenance.nonnegative && !std::isnan(h.min_coefficient) && h.min_coefficient < 0)
        throw FormatError(E::BadValue, "a file declared non-negative has a negative coefficient",
                          file, "nearfield.min_coefficient",
                          ">= 0 (nearfield.provenance.nonnegative = 1)", num(h.min_coefficient));
    const auto& pv = h.provenance;
    if (pv.dual_method != "exact" && pv.dual_method != "taps" && pv.dual_method != "none")
        throw FormatError(E::BadValue, "unknown dual method", file,
                          "nearfield.provenance.dual_method", "'exact', 'taps' or 'none'",
                          "'" + pv.dual_method + "'");
    if ((pv.dual_method == "taps") != (pv.dual_taps > 0) || pv.dual_taps < 0)
        throw FormatError(E::BadValue, "dual taps must be > 0 exactly when the method is 'taps'",
                          file, "nearfield.provenance.dual_taps",
                          pv.dual_method == "taps" ? "K >= 1" : "0", std::to_string(pv.dual_taps));

    // Sizes: overflow-safe products, then limits; all before any allocation.
    std::uint64_t n = 1;
    const std::int64_t counts[4] = {h.basis_s.count[0], h.basis_s.count[1], h.basis_m.count[0],
                                    h.basis_m.count[1]};
    std::string shape;
    bool overflow = false;
    for (std::int64_t c : counts) {
        shape += (shape.empty() ? "" : "x") + std::to_string(c);
        overflow |= !mul(n, std::uint64_t(c), n);
    }
    overflow |= !mul(n, h.channels.size(), n);
    if (overflow)
        throw FormatError(E::SizeLimit, "coefficient count overflows 64 bits", file,
                          "nearfield.basis_*.count", "a product below 2^64",
                          shape + " x " + std::to_string(h.channels.size()) + " channels");
    if (n > limits.max_coefficients)
        throw FormatError(
            E::SizeLimit, "too many coefficients", file, "nearfield.basis_*.count",
            "at most " + std::to_string(limits.max_coefficients),
            std::to_string(n) + " (" + shape + " x " + std::to_string(h.channels.size()) + ")");
    std::uint64_t bytes = 0;
    if (!mul(n, h.sample_type == SampleType::Half ? 2 : 4, bytes) || bytes > limits.max_bytes)
        throw FormatError(E::SizeLimit, "coefficient data too large", file,
                          "nearfield.basis_*.count",
                          "at most " + std::to_string(limits.max_bytes) + " bytes",
                          std::to_string(bytes) + " bytes");
    if (h.mosaic_width() > INT32_MAX || h.mosaic_height() > INT32_MAX)
        throw FormatError(
            E::SizeLimit, "mosaic exceeds OpenEXR's 2^31 pixel limit per axis", file,
            "nearfield.basis_*.count", "width and height below 2^31",
            std::to_string(h.mosaic_width()) + " x " + std::to_string(h.mosaic_height()));
}

namespace {

// ---- reading -------------------------------------------------------------------------

void check_magic(const unsigned char* b, std::uint64_t size, const std::string& file) {
    if (size == 0)
        throw FormatError(E::NotExr, "empty file", file, {}, "an OpenEXR file", "0 bytes");
    if (size < 8 || !(b[0] == 0x76 && b[1] == 0x2f && b[2] == 0x31 && b[3] == 0x01)) {
        char found[64];
        std::snprintf(found, sizeof found, "%llu bytes starting %02x %02x %02x %02x",
                      (unsigned long long)size, size > 0 ? b[0] : 0, size > 1 ? b[1] : 0,
                      size > 2 ? b[2] : 0, size > 3 ? b[3] : 0);
        throw FormatError(E::NotExr, "not an OpenEXR file", file, "magic number", "76 2f 31 01",
                          found);
    }
    const int version = int(b[4]) | int(b[5]) << 8 | int(b[6]) << 16 | int(b[7]) << 24;
    if (Imf::getVersion(version) != 2)
        throw FormatError(E::NotExr, "unsupported OpenEXR version", file, "version field", "2",
                          std::to_string(Imf::getVersion(version)));
    if (Imf::isTiled(version) || Imf::isNonImage(version) || Imf::isMultiPart(version))
        throw FormatError(E::UnsupportedLayout, "only single-part scanline files are .nfl files",
                          file, "version flags", "scanline, single part",
                          "tiled, deep or multi-part");
}

// OpenEXR parses some attribute types by their content rather than by their declared
// size (a channel list runs to its terminating empty name; fixed-size types read a fixed
// count; unknown types are allocated at the declared size). For the walk above to agree
// with OpenEXR's own parse on every input it lets through, each attribute's declared size
// must match what OpenEXR will consume, and only known types are admitted.
void check_attribute_shape(Imf::IStream& is, const std::string& name, const std::string& type,
                           std::uint64_t size, std::size_t max_name, const std::string& file) {
    static const std::pair<const char*, std::uint64_t> fixed[] = {{"box2i", 16},
                                                                  {"box2f", 16},
                                                                  {"v2i", 8},
                                                                  {"v2f", 8},
                                                                  {"v2d", 16},
                                                                  {"v3i", 12},
                                                                  {"v3f", 12},
                                                                  {"v3d", 24},
                                                                  {"m33f", 36},
                                                                  {"m33d", 72},
                                                                  {"m44f", 64},
                                                                  {"m44d", 128},
                                                                  {"int", 4},
                                                                  {"float", 4},
                                                                  {"double", 8},
                                                                  {"compression", 1},
                                                                  {"lineOrder", 1},
                                                                  {"envmap", 1},
                                                                  {"deepImageState", 1},
                                                                  {"chromaticities", 32},
                                                                  {"rational", 8},
                                                                  {"timecode", 8},
                                                                  {"keycode", 28},
                                                                  {"tiledesc", 9}};
    auto bad = [&](const std::string& expected) {
        throw FormatError(E::HeaderParse, "attribute value does not match its declared size", file,
                          name, expected, std::to_string(size) + " bytes of type " + type);
    };
    for (const auto& [t, n] : fixed)
        if (type == t) {
            if (size != n) bad(std::to_string(n) + " bytes");
            return;
        }
    if (type == "string") return;
    if (type == "floatvector") {
        if (size % 4) bad("a multiple of 4 bytes");
        return;
    }
    if (type == "chlist") {
        // Entries: name\0, then 16 bytes (type, pLinear, reserved, xSampling, ySampling),
        // ending with an empty name; the whole must fill the declared size exactly.
        const std::uint64_t start = is.tellg();
        std::uint64_t used = 0;
        for (;;) {
            std::string ch;
            char c = 0;
            do {
                if (used >= size) bad("a channel list ending inside its size");
                is.read(&c, 1);
                ++used;
                if (c) ch += c;
            } while (c && ch.size() <= max_name);
            if (ch.size() > max_name)
                bad("channel names of at most " + std::to_string(max_name) + " bytes");
            if (ch.empty()) break;
            if (size - used < 16) bad("16 bytes per channel entry");
            char skip[16];
            is.read(skip, 16);
            used += 16;
        }
        if (used != size) bad(std::to_string(used) + " bytes of channel list");
        is.seekg(start);
        return;
    }
    throw FormatError(E::HeaderParse, "attribute type not allowed in a .nfl file", file, name,
                      "a standard OpenEXR attribute type", "'" + type + "'");
}

// Walk the attribute list (name, type, 32-bit size, value) checking every declared size
// against the bytes left in the file, so that OpenEXR never allocates for an attribute the
// file cannot hold (a mutated size field would otherwise cost gigabytes).
void prescan_attributes(Imf::IStream& is, std::uint64_t file_size, int version,
                        const std::string& file) {
    // OpenEXR reads names of at most 31 bytes (255 with the long-names flag); a longer one
    // would make its parse diverge from this walk, so it is rejected here.
    const std::size_t max_name = (version & Imf::LONG_NAMES_FLAG) ? 255 : 31;
    auto read_name = [&](const char* what) {
        std::string name;
        char c = 0;
        do {
            if (is.tellg() >= file_size)
                throw FormatError(E::HeaderParse,
                                  "OpenEXR header could not be parsed (truncated or corrupt)", file,
                                  {}, {}, std::string("end of file inside an attribute ") + what);
            is.read(&c, 1);
            if (c) name += c;
        } while (c && name.size() <= max_name);
        if (name.size() > max_name)
            throw FormatError(E::HeaderParse,
                              "OpenEXR header could not be parsed (truncated or corrupt)", file, {},
                              "attribute " + std::string(what) + "s of at most " +
                                  std::to_string(max_name) + " bytes",
                              "'" + name.substr(0, 40) + "…'");
        return name;
    };
    try {
        is.seekg(8);
        // A .nfl header has about 40 attributes, none larger than a provenance string:
        // 100,001 attributes once got past the walk (it stopped counting at 10^5), and a
        // 2 GB string cost 2.2 GB even for `info`.
        constexpr int kMaxAttributes = 1024;
        constexpr std::uint64_t kMaxAttributeBytes = 1 << 20;
        for (int count = 0;; ++count) {
            const std::string name = read_name("name");
            if (name.empty()) return;
            if (count >= kMaxAttributes)
                throw FormatError(E::HeaderParse, "too many attributes", file, name,
                                  "at most " + std::to_string(kMaxAttributes), "more");
            const std::string type = read_name("type");
            if (file_size - is.tellg() < 4)
                throw FormatError(E::HeaderParse,
                                  "OpenEXR header could not be parsed (truncated or corrupt)", file,
                                  name, {}, "end of file inside the attribute size");
            unsigned char b[4];
            is.read(reinterpret_cast<char*>(b), 4);
            const std::uint64_t size = std::uint64_t(b[0]) | std::uint64_t(b[1]) << 8 |
                                       std::uint64_t(b[2]) << 16 | std::uint64_t(b[3]) << 24;
            const std::uint64_t left = file_size - is.tellg();
            if (size > left)
                throw FormatError(E::HeaderParse, "attribute size runs past the end of the file",
                                  file, name, "at most " + std::to_string(left) + " bytes",
                                  std::to_string(size) + " bytes");
            if (size > kMaxAttributeBytes)
                throw FormatError(E::HeaderParse, "attribute too large", file, name,
                                  "at most 1 MiB", std::to_string(size) + " bytes");
            check_attribute_shape(is, name, type, size, max_name, file);
            is.seekg(is.tellg() + size);
        }
    } catch (const FormatError&) {
        throw;
    } catch (const std::exception& e) {
        throw FormatError(E::HeaderParse,
                          "OpenEXR header could not be parsed (truncated or corrupt)", file, {}, {},
                          e.what());
    }
}

Imf::Header parse_exr_header(Imf::IStream& is, int version, const std::string& file) {
    Imf::Header exr;
    try {
        is.seekg(8);
        exr.readFrom(is, version);
    } catch (const std::exception& e) {
        throw FormatError(E::HeaderParse,
                          "OpenEXR header could not be parsed (truncated or corrupt)", file, {}, {},
                          e.what());
    }
    return exr;
}

// Structure of the EXR image against the nearfield header: data window, channels,
// compression, and whether the file is large enough to hold what it declares.
void check_structure(const Imf::Header& exr, const NflHeader& h, std::uint64_t file_size,
                     const std::string& file) {
    const Imath::Box2i dw = exr.dataWindow();
    const std::int64_t w = std::int64_t(dw.max.x) - dw.min.x + 1,
                       ht = std::int64_t(dw.max.y) - dw.min.y + 1;
    if (dw.min.x != 0 || dw.min.y != 0 || w != h.mosaic_width() || ht != h.mosaic_height())
        throw FormatError(E::SizeMismatch, "mosaic size differs from the basis counts", file,
                          "dataWindow",
                          "(0,0)-(" + std::to_string(h.mosaic_width() - 1) + "," +
                              std::to_string(h.mosaic_height() - 1) + ")",
                          "(" + std::to_string(dw.min.x) + "," + std::to_string(dw.min.y) + ")-(" +
                              std::to_string(dw.max.x) + "," + std::to_string(dw.max.y) + ")");
    std::vector<std::string> names;
    int type = -1;
    for (auto it = exr.channels().begin(); it != exr.channels().end(); ++it) {
        names.push_back(it.name());
        const Imf::Channel& ch = it.channel();
        if (ch.xSampling != 1 || ch.ySampling != 1)
            throw FormatError(E::ChannelMismatch, "subsampled channel", file,
                              std::string("channel ") + it.name(), "sampling 1x1",
                              std::to_string(ch.xSampling) + "x" + std::to_string(ch.ySampling));
        if (ch.type != Imf::FLOAT && ch.type != Imf::HALF)
            throw FormatError(E::ChannelMismatch, "channel type", file,
                              std::string("channel ") + it.name(), "FLOAT or HALF", "UINT");
        if (type >= 0 && int(ch.type) != type)
            throw FormatError(E::ChannelMismatch, "channels of mixed sample types", file,
                              std::string("channel ") + it.name(), "one type for all channels",
                              "FLOAT and HALF");
        type = int(ch.type);
    }
    std::vector<std::string> want = h.channels;
    std::sort(want.begin(), want.end());
    if (names != want) {
        auto join = [](const std::vector<std::string>& v) {
            std::string s;
            for (const auto& x : v) s += (s.empty() ? "" : ",") + x;
            return s.empty() ? std::string("none") : s;
        };
        throw FormatError(E::ChannelMismatch, "EXR channels differ from nearfield.channels", file,
                          "channels", join(want), join(names));
    }
    const Imf::Compression comp = exr.compression();
    std::uint64_t max_ratio = 0, lines_per_chunk = 1;
    switch (comp) {
        case Imf::NO_COMPRESSION:
            max_ratio = 1;
            break;
        case Imf::RLE_COMPRESSION:
            max_ratio = 64;
            break;
        case Imf::ZIPS_COMPRESSION:
            max_ratio = 1100;
            break;
        case Imf::ZIP_COMPRESSION:
            max_ratio = 1100;
            lines_per_chunk = 16;
            break;
        case Imf::PIZ_COMPRESSION:
            max_ratio = 1100;
            lines_per_chunk = 32;
            break;
        default:
            throw FormatError(E::BadValue, "lossy compression cannot hold exact coefficients", file,
                              "compression", "NONE, RLE, ZIPS, ZIP or PIZ",
                              std::to_string(int(comp)));
    }
    // Each chunk costs ≥ 8 bytes of offset table and 8 of chunk header; the pixel data
    // cannot shrink below raw/max_ratio (deflate's ceiling is about 1032:1).
    const std::uint64_t bytes_per = type == Imf::HALF ? 2 : 4;
    const std::uint64_t raw = std::uint64_t(w) * std::uint64_t(ht) * h.channels.size() * bytes_per;
    const std::uint64_t chunks = (std::uint64_t(ht) + lines_per_chunk - 1) / lines_per_chunk;
    if (chunks * 16 > file_size || raw / max_ratio > file_size)
        throw FormatError(
            E::SizeMismatch, "file too small for the data it declares", file, "dataWindow",
            "at least " + std::to_string(std::max(chunks * 16, raw / max_ratio)) + " bytes",
            std::to_string(file_size) + " bytes");
}

std::string format_checksum(std::uint32_t crc) {
    char s[24];
    std::snprintf(s, sizeof s, "crc32c:%08x", crc);
    return s;
}

// CRC-32C of the stored samples (float32 bits, or half bits) in mosaic order, continued
// from `crc` (so a file read in bands of rows gives the checksum of the whole).
std::uint32_t stored_checksum(std::uint32_t crc, const float* v, std::size_t n, SampleType type) {
    if (type == SampleType::Float32) return crc32c(crc, v, n * sizeof(float));
    std::vector<std::uint16_t> buf(std::min<std::size_t>(n, 1 << 16));
    for (std::size_t i = 0; i < n; i += buf.size()) {
        const std::size_t m = std::min(buf.size(), n - i);
        for (std::size_t j = 0; j < m; ++j) buf[j] = half(v[i + j]).bits();
        crc = crc32c(crc, buf.data(), m * 2);
    }
    return crc;
}

// The stored values, scanned once in any number of consecutive pieces (whole pixels): the
// checksum, per-channel sums and absolute sums (times the scale and the spacings: the flux,
// docs/DESIGN.md §2), the smallest value, and the index of the first non-finite value.
class ValueScan {
  public:
    explicit ValueScan(const NflHeader& h)
        : m_h(h), m_channels(h.channels.size()), flux(m_channels, 0.0), abs_flux(m_channels, 0.0) {}

    void add(const float* v, std::size_t n) {
        crc = stored_checksum(crc, v, n, m_h.sample_type);
        for (std::size_t k = 0; k < m_channels && k < n; ++k) {
            // Four partial sums keep the loop vectorisable without -ffast-math.
            double s[4] = {0, 0, 0, 0}, a[4] = {0, 0, 0, 0};
            float lo = v[k];
            std::size_t lane = 0;
            for (std::size_t i = k; i < n; i += m_channels, lane = (lane + 1) & 3) {
                const double x = v[i];
                s[lane] += x;
                a[lane] += std::fabs(x);
                lo = std::min(lo, v[i]);
            }
            // Over all channels of all pieces. (It was `!m_any || lo < m_min`, with m_any
            // set after the piece: within the first piece every channel replaced the one
            // before, so a file read or written in one piece kept its last channel's
            // minimum — an RGB file's channel B — and `check`, reading in bands, refused a
            // valid multi-channel file of more than 16 MB.)
            m_min = std::min(m_min, double(lo));
            m_channel_min[k] = std::min(m_channel_min[k], double(lo));
            const double sum = (s[0] + s[1]) + (s[2] + s[3]), asum = (a[0] + a[1]) + (a[2] + a[3]);
            // A NaN or Inf anywhere makes the absolute sum non-finite: only then search for it.
            if (!std::isfinite(asum) && first_non_finite == kNone)
                for (std::size_t j = k; j < n; j += m_channels)
                    if (!std::isfinite(v[j])) {
                        first_non_finite = m_seen + j;
                        bad_value = v[j];
                        break;
                    }
            m_sum[k] += sum;
            m_asum[k] += asum;
        }
        m_any = m_any || n > 0;
        m_seen += n;
    }

    // Totals in coefficient units; call once, after the last piece.
    void finish() {
        const double w = m_h.scale * m_h.basis_s.spacing_m[0] * m_h.basis_s.spacing_m[1] *
                         m_h.basis_m.spacing_m[0] * m_h.basis_m.spacing_m[1];
        for (std::size_t k = 0; k < m_channels; ++k)
            flux[k] = m_sum[k] * w, abs_flux[k] = m_asum[k] * w;
        min_value = m_any ? m_min * m_h.scale : 0.0;
        last_channel_min = m_any && m_channels ? m_channel_min[m_channels - 1] * m_h.scale : 0.0;
    }

    // Σ|c| / Σc over all channels, 0 when Σc ≤ 0 (SPEC §3, nearfield.abs_flux_ratio).
    double abs_flux_ratio() const {
        double f = 0, a = 0;
        for (std::size_t c = 0; c < flux.size(); ++c) f += flux[c], a += abs_flux[c];
        return f > 0 ? a / f : 0.0;
    }

    static constexpr std::size_t kNone = ~std::size_t(0);

  private:
    const NflHeader& m_h;
    std::size_t m_channels;
    std::vector<double> m_sum = std::vector<double>(m_channels, 0.0),
                        m_asum = std::vector<double>(m_channels, 0.0);
    double m_min = std::numeric_limits<double>::infinity();
    std::vector<double> m_channel_min =
        std::vector<double>(m_channels, std::numeric_limits<double>::infinity());
    bool m_any = false;
    std::size_t m_seen = 0;

  public:
    std::vector<double> flux, abs_flux;
    std::uint32_t crc = 0;
    std::size_t first_non_finite = kNone;
    float bad_value = 0;
    double min_value = 0;         // the smallest coefficient (stored value times the scale)
    double last_channel_min = 0;  // the same over the last channel alone (see check_values)
};

ValueScan scan_values(const NflHeader& h, const float* v, std::size_t n) {
    ValueScan scan(h);
    scan.add(v, n);
    scan.finish();
    return scan;
}

// Every check of the values against the header, in the order the corrupt corpus names
// them: finite values (located), checksum, flux, the stated minimum and abs flux ratio, the
// non-negative declaration. Then the scan's minimum and ratio go into the header.
void check_values(NflHeader& h, const ValueScan& scan, const std::string& file) {
    if (scan.first_non_finite != ValueScan::kNone) {
        const std::size_t i = scan.first_non_finite, nc = h.channels.size();
        const std::size_t px = i / nc, c = i % nc;
        const std::int64_t w = h.mosaic_width();
        const std::int64_t x = std::int64_t(px % std::size_t(w)),
                           y = std::int64_t(px / std::size_t(w));
        const std::int64_t nk = h.basis_m.count[0], nl = h.basis_m.count[1];
        throw FormatError(E::BadValue, "coefficient is not finite", file, "pixels", "finite values",
                          num(scan.bad_value) + " at (m,n,k,l) = (" + std::to_string(x / nk) + "," +
                              std::to_string(y / nl) + "," + std::to_string(x % nk) + "," +
                              std::to_string(y % nl) + "), channel " + h.channels[c]);
    }
    const std::string got = format_checksum(scan.crc);
    if (got != h.checksum)
        throw FormatError(E::ChecksumMismatch, "coefficient data does not match its checksum", file,
                          "nearfield.checksum", h.checksum, got);
    for (std::size_t c = 0; c < scan.flux.size(); ++c)
        if (std::fabs(scan.flux[c] - h.flux[c]) > 1e-9 * scan.abs_flux[c] + 1e-300)
            throw FormatError(E::BadValue, "flux disagrees with the coefficients", file,
                              "nearfield.flux." + h.channels[c], num(scan.flux[c]), num(h.flux[c]));
    // Files of several channels written before 2026-12-25 state their last channel's
    // minimum (the scan's bug, ValueScan::add): that value is accepted too, and replaced
    // below by the true one (SPEC §3).
    const bool legacy_min = h.channels.size() > 1 && h.min_coefficient == scan.last_channel_min;
    if (!std::isnan(h.min_coefficient) && h.min_coefficient != scan.min_value && !legacy_min)
        throw FormatError(E::BadValue, "smallest coefficient disagrees with the coefficients", file,
                          "nearfield.min_coefficient", num(scan.min_value), num(h.min_coefficient));
    if (!std::isnan(h.abs_flux_ratio) && std::fabs(h.abs_flux_ratio - scan.abs_flux_ratio()) >
                                             1e-9 * std::max(1.0, scan.abs_flux_ratio()))
        throw FormatError(E::BadValue, "abs flux ratio disagrees with the coefficients", file,
                          "nearfield.abs_flux_ratio", num(scan.abs_flux_ratio()),
                          num(h.abs_flux_ratio));
    if (h.provenance.nonnegative && scan.min_value < 0)
        throw FormatError(E::BadValue, "a file declared non-negative has a negative coefficient",
                          file, "pixels", ">= 0 (nearfield.provenance.nonnegative = 1)",
                          num(scan.min_value));
    h.min_coefficient = scan.min_value;
    h.abs_flux_ratio = scan.abs_flux_ratio();
}

// What a read takes from the file: the header only, every value checked without keeping
// them (check), or the coefficients.
enum class Pixels { HeaderOnly, Verify, Read, Rows };

// Where Pixels::Rows hands the header and the coefficients' rows (read_nfl_rows).
struct RowSink {
    const std::function<void(const NflHeader&)>* on_header = nullptr;
    const std::function<void(const float*, std::int64_t, std::int64_t)>* on_rows = nullptr;
};

NflFile read_stream(Imf::IStream& is, const unsigned char* first8, std::uint64_t size,
                    const std::string& file, const ReadLimits& limits, Pixels mode,
                    const RowSink& sink = {}) {
    check_magic(first8, size, file);
    // The same version field (with its long-names flag) drives both walks of the header.
    const int version =
        int(first8[4]) | int(first8[5]) << 8 | int(first8[6]) << 16 | int(first8[7]) << 24;
    prescan_attributes(is, size, version, file);
    const Imf::Header exr = parse_exr_header(is, version, file);
    NflFile out;
    out.header = detail::from_imf(exr, file);
    {
        int t = -1;
        for (auto it = exr.channels().begin(); it != exr.channels().end(); ++it)
            t = it.channel().type;
        out.header.sample_type = t == Imf::HALF ? SampleType::Half : SampleType::Float32;
    }
    validate_header(out.header, file, limits);
    const std::string& cs = out.header.checksum;
    if (cs.size() != 15 || cs.compare(0, 7, "crc32c:") != 0 ||
        cs.find_first_not_of("0123456789abcdef", 7) != std::string::npos)
        throw FormatError(E::BadValue, "malformed checksum", file, "nearfield.checksum",
                          "'crc32c:' and 8 lowercase hex digits", "'" + cs + "'");
    check_structure(exr, out.header, size, file);
    if (mode == Pixels::HeaderOnly) return out;

    NflHeader& h = out.header;
    NflCoefficients& co = out.coefficients;
    const std::size_t width = std::size_t(h.mosaic_width()),
                      height = std::size_t(h.mosaic_height()), nc = h.channels.size();
    const std::size_t n = width * height * nc;
    const std::uint64_t bytes_per = h.sample_type == SampleType::Half ? 2 : 4;
    // Decode rows [y0, y1) of the mosaic into `dst` (float, channels interleaved).
    auto decode = [&](Imf::InputFile& in, float* dst, int y0, int y1) {
        Imf::FrameBuffer fb;
        const std::size_t xs = sizeof(float) * nc, ys = xs * width;
        // OpenEXR addresses a slice by absolute row: the base is where row 0 would be.
        char* base = reinterpret_cast<char*>(reinterpret_cast<std::uintptr_t>(dst) -
                                             std::uintptr_t(y0) * ys);
        for (std::size_t c = 0; c < nc; ++c)
            fb.insert(h.channels[c], Imf::Slice(Imf::FLOAT, base + c * sizeof(float), xs, ys));
        in.setFrameBuffer(fb);
        in.readPixels(y0, y1 - 1);
    };
    auto corrupt = [&](const std::exception& e) {
        return FormatError(E::CorruptData, "pixel data could not be decoded (truncated or corrupt)",
                           file, "pixels", {}, e.what());
    };
    // A file that decodes to far more than its own size (ZIP holds zeros about 1000:1) is
    // validated in bands of rows first, in bounded memory: only a file whose every value,
    // checksum and flux are right gets its whole array allocated. `check` (verify) never
    // allocates it at all. A 4.8 MB file declaring 3.1 GB of zeros cost 3.1 GB before. Real
    // light fields compress less than 256:1 (the non-negative headlight, mostly zeros, 196:1)
    // and are decoded once; the threshold is what a hostile file can cost: 256 x its size.
    const std::uint64_t raw = std::uint64_t(n) * bytes_per;
    const bool stream_first = mode == Pixels::Verify || (raw > (64u << 20) && raw / 256 > size);
    // Every value in bands of at most 16 MB of rows, each band handed to `band_done` (rows
    // y, y + rows) after the scan has seen it; then the checks of the whole.
    auto stream = [&](const std::function<void(float*, std::size_t, std::size_t)>& band_done) {
        ValueScan scan(h);
        try {
            is.seekg(0);
            Imf::InputFile in(is, thread_count(0));
            const std::size_t row_values = width * nc;
            const std::size_t band_rows =
                std::max<std::size_t>(1, (std::size_t(16) << 20) / (row_values * sizeof(float)));
            std::vector<float> band(std::min(height, band_rows) * row_values);
            for (std::size_t y = 0; y < height; y += band_rows) {
                const std::size_t rows = std::min(band_rows, height - y);
                decode(in, band.data(), int(y), int(y + rows));
                scan.add(band.data(), rows * row_values);
                if (band_done) band_done(band.data(), y, rows);
            }
        } catch (const FormatError&) {
            throw;
        } catch (const std::exception& e) {
            throw corrupt(e);
        }
        scan.finish();
        check_values(h, scan, file);
    };
    if (stream_first) {
        stream({});
        if (mode == Pixels::Verify) return out;
    }
    if (mode == Pixels::Rows) {
        // The receiver allocates on the header (for a file that decodes to far more than its
        // size, only after the pass above found every value right) and gets coefficients:
        // stored values times the scale, checked to stay within float32.
        // An overflow is reported after the whole file's checks, as read_nfl reports it.
        (*sink.on_header)(h);
        bool overflow = false;
        stream([&](float* v, std::size_t y, std::size_t rows) {
            const std::size_t count = rows * width * nc;
            if (h.scale != 1.0)
                for (std::size_t i = 0; i < count; ++i) {
                    v[i] = float(double(v[i]) * h.scale);
                    overflow = overflow || !std::isfinite(v[i]);
                }
            (*sink.on_rows)(v, std::int64_t(y), std::int64_t(y + rows));
        });
        if (overflow)
            throw FormatError(E::BadValue, "a coefficient overflows float32 with the scale", file,
                              "nearfield.scale", "stored values x scale within float32",
                              num(h.scale));
        return out;
    }
    co.width = h.mosaic_width();
    co.height = h.mosaic_height();
    co.channels = std::int64_t(nc);
    co.data.assign(n, 0.0f);
    try {
        is.seekg(0);
        // Threads pay only for large files; a pool per small file costs more than it saves.
        Imf::InputFile in(is, n * 4 > (8u << 20) ? thread_count(0) : 0);
        decode(in, co.data.data(), 0, int(height));
    } catch (const std::exception& e) {
        throw corrupt(e);
    }
    check_values(h, scan_values(h, co.data.data(), n), file);
    // Stored values to coefficients.
    if (h.scale != 1.0)
        for (float& v : co.data) {
            v = float(double(v) * h.scale);
            if (!std::isfinite(v))
                throw FormatError(E::BadValue, "a coefficient overflows float32 with the scale",
                                  file, "nearfield.scale", "stored values x scale within float32",
                                  num(h.scale));
        }
    return out;
}

std::uint64_t file_size_of(const std::string& path) {
    check_path(path, "the .nfl file");
    struct stat st;
    if (::stat(path.c_str(), &st) != 0)
        throw FormatError(E::Io, std::string("cannot open: ") + std::strerror(errno), path);
    if (!S_ISREG(st.st_mode)) throw FormatError(E::Io, "not a regular file", path);
    return std::uint64_t(st.st_size);
}

NflFile read_path(const std::string& path, const ReadLimits& limits, Pixels pixels,
                  const RowSink& sink = {}) {
    const std::uint64_t size = file_size_of(path);
    unsigned char first8[8] = {0};
    {
        std::ifstream f(path, std::ios::binary);
        if (!f) throw FormatError(E::Io, std::string("cannot open: ") + std::strerror(errno), path);
        f.read(reinterpret_cast<char*>(first8), 8);
    }
    std::unique_ptr<Imf::StdIFStream> is;
    try {
        is = std::make_unique<Imf::StdIFStream>(path.c_str());
    } catch (const std::exception& e) {
        throw FormatError(E::Io, "cannot open", path, {}, {}, e.what());
    }
    return read_stream(*is, first8, size, path, limits, pixels, sink);
}

}  // namespace

NflFile read_nfl(const std::string& path, const ReadLimits& limits) {
    return read_path(path, limits, Pixels::Read);
}

NflHeader verify_nfl(const std::string& path, const ReadLimits& limits) {
    return read_path(path, limits, Pixels::Verify).header;
}

NflHeader read_nfl_rows(
    const std::string& path, const std::function<void(const NflHeader&)>& on_header,
    const std::function<void(const float*, std::int64_t, std::int64_t)>& on_rows,
    const ReadLimits& limits) {
    if (!on_header || !on_rows)
        throw InvalidArgument("read_nfl_rows", "both receivers set", "an empty function");
    const RowSink sink{&on_header, &on_rows};
    return read_path(path, limits, Pixels::Rows, sink).header;
}

NflHeader read_nfl_header(const std::string& path, const ReadLimits& limits) {
    return read_path(path, limits, Pixels::HeaderOnly).header;
}

NflFile check_nfl_bytes(const void* data, std::size_t size, const std::string& name,
                        const ReadLimits& limits) {
    detail::MemoryIStream is(data, size, name);
    unsigned char first8[8] = {0};
    if (size > 0) std::memcpy(first8, data, std::min<std::size_t>(size, 8));
    return read_stream(is, first8, size, name, limits, Pixels::Read);
}

// ---- writing -------------------------------------------------------------------------

NflHeader write_nfl(const std::string& path, const NflHeader& header_in, const NflCoefficients& co,
                    const WriteOptions& options) {
    NflHeader h = header_in;
    h.flux.clear();  // computed below; the caller's values are not trusted
    h.min_coefficient = h.abs_flux_ratio = std::numeric_limits<double>::quiet_NaN();
    validate_header(h, path);
    if (co.width != h.mosaic_width() || co.height != h.mosaic_height() ||
        co.channels != std::int64_t(h.channels.size()) ||
        co.data.size() != std::size_t(co.width) * std::size_t(co.height) * std::size_t(co.channels))
        throw FormatError(
            E::SizeMismatch, "coefficient array does not match the header", path, "coefficients",
            std::to_string(h.mosaic_width()) + "x" + std::to_string(h.mosaic_height()) + "x" +
                std::to_string(h.channels.size()),
            std::to_string(co.width) + "x" + std::to_string(co.height) + "x" +
                std::to_string(co.channels) + " (" + std::to_string(co.data.size()) + " values)");
    const std::size_t n = co.data.size();
    h.scale = 1.0;
    const ValueScan scan = scan_values(h, co.data.data(), n);
    if (scan.first_non_finite != ValueScan::kNone)
        throw FormatError(E::BadValue, "coefficient is not finite", path, "coefficients",
                          "finite values",
                          num(co.data[scan.first_non_finite]) + " at index " +
                              std::to_string(scan.first_non_finite));

    // Half: scale by a power of two so the largest magnitude sits at 2^14, keeping a
    // 1:50,000 range out of half's denormals (smallest normal 6.1e-5, docs/DESIGN.md §8).
    const float* stored = co.data.data();
    std::vector<float> scaled;  // quantised values, for flux and checksum
    std::vector<half> halves;   // what OpenEXR writes for half channels
    if (h.sample_type == SampleType::Half) {
        float peak = 0.0f;
        for (float v : co.data) peak = std::max(peak, std::fabs(v));
        if (peak > 0.0f) h.scale = std::ldexp(1.0, std::ilogb(double(peak)) - 14);
        scaled.resize(n);
        halves.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
            halves[i] = half(float(double(co.data[i]) / h.scale));
            scaled[i] = float(halves[i]);
        }
        stored = scaled.data();
    }
    const ValueScan final_scan =
        h.sample_type == SampleType::Half ? scan_values(h, stored, n) : scan;
    h.flux = final_scan.flux;
    h.min_coefficient = final_scan.min_value;
    h.abs_flux_ratio = final_scan.abs_flux_ratio();
    if (h.provenance.nonnegative && h.min_coefficient < 0)
        throw FormatError(E::BadValue, "a file declared non-negative has a negative coefficient",
                          path, "coefficients", ">= 0 (provenance.nonnegative)",
                          num(h.min_coefficient));
    h.checksum = format_checksum(final_scan.crc);
    if (h.provenance.created_utc.empty()) h.provenance.created_utc = utc_now("%Y-%m-%dT%H:%M:%SZ");
    if (h.provenance.dual_method.empty()) h.provenance.dual_method = "none";

    Imf::Header exr(int(h.mosaic_width()), int(h.mosaic_height()));
    detail::to_imf(h, exr);

    const std::string tmp = detail::unique_temp_name(path);
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd < 0)
        throw FormatError(
            E::Io, std::string("cannot create temporary file: ") + std::strerror(errno), tmp);
    auto fail = [&](const std::string& why) {
        ::close(fd);
        ::unlink(tmp.c_str());
        throw FormatError(E::Io, "write failed, previous file left unchanged: " + why, path);
    };
    detail::FdOStream os(fd, tmp, options.on_write);
    try {
        Imf::OutputFile out(os, exr, thread_count(options.threads));
        Imf::FrameBuffer fb;
        const std::size_t xs = sizeof(float) * std::size_t(co.channels),
                          ys = xs * std::size_t(co.width);
        const std::size_t hxs = sizeof(half) * std::size_t(co.channels),
                          hys = hxs * std::size_t(co.width);
        for (std::size_t c = 0; c < h.channels.size(); ++c) {
            if (h.sample_type == SampleType::Half)
                fb.insert(
                    h.channels[c],
                    Imf::Slice(Imf::HALF, reinterpret_cast<char*>(halves.data() + c), hxs, hys));
            else
                fb.insert(
                    h.channels[c],
                    Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(const_cast<float*>(stored + c)),
                               xs, ys));
        }
        out.setFrameBuffer(fb);
        out.writePixels(int(h.mosaic_height()));
    } catch (const std::exception& e) {
        fail(e.what());
    }
    if (os.failed()) fail(os.failure());
    if (::close(fd) != 0) {
        ::unlink(tmp.c_str());
        throw FormatError(E::Io, std::string("close failed: ") + std::strerror(errno), path);
    }
    const std::string why = detail::try_commit_file(tmp, path, options.durable);
    if (!why.empty())
        throw FormatError(E::Io, "write failed, previous file left unchanged: " + why, path);
    return h;
}

}  // namespace nearfield
