// Every file of tests/data/corrupt/ is rejected with its named code and message, by the
// file reader and by the in-memory checker the fuzzer uses. None crashes.
#include <dirent.h>

#include <catch2/catch.hpp>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <vector>

#include "nearfield/format/nfl_io.h"

using nearfield::FormatErrorCode;

namespace {

struct Case {
    const char* file;
    FormatErrorCode code;
    const char* message;  // a substring what() must contain
};

const Case kCases[] = {
    {"empty.nfl", FormatErrorCode::NotExr, "empty file"},
    {"text_file.nfl", FormatErrorCode::NotExr,
     "magic number': not an OpenEXR file: expected 76 2f 31 01, found 39 bytes starting 74 68 69 "
     "73"},
    {"png_signature.nfl", FormatErrorCode::NotExr, "found 12 bytes starting 89 50 4e 47"},
    {"truncated_at_4.nfl", FormatErrorCode::NotExr, "not an OpenEXR file"},
    {"truncated_at_40.nfl", FormatErrorCode::HeaderParse,
     "field 'channels': attribute size runs past the end of the file: expected at most 12 bytes, "
     "found 19 bytes"},
    {"truncated_mid_header.nfl", FormatErrorCode::HeaderParse, "header could not be parsed"},
    {"truncated_in_pixels.nfl", FormatErrorCode::CorruptData, "pixel data could not be decoded"},
    {"truncated_last_byte.nfl", FormatErrorCode::CorruptData, "pixel data could not be decoded"},
    {"bitflip_last_coefficient.nfl", FormatErrorCode::ChecksumMismatch,
     "does not match its checksum"},
    {"bitflip_first_coefficient.nfl", FormatErrorCode::ChecksumMismatch,
     "does not match its checksum"},
    {"exr_version_3.nfl", FormatErrorCode::NotExr,
     "unsupported OpenEXR version: expected 2, found 3"},
    {"tiled_flag.nfl", FormatErrorCode::UnsupportedLayout, "only single-part scanline files"},
    {"fuzz_chlist_size_overrun.nfl", FormatErrorCode::HeaderParse,
     "field 'channels': attribute value does not match its declared size: expected 19 bytes of "
     "channel list, found 38 bytes of type chlist"},
    {"fuzz_box2i_size_zero.nfl", FormatErrorCode::HeaderParse,
     "field 'dataWindow': attribute value does not match its declared size: expected 16 bytes, "
     "found 0 bytes of type box2i"},
    {"fuzz_attribute_size_past_eof.nfl", FormatErrorCode::HeaderParse,
     "field 'nearfield.provenance.software': attribute size runs past the end of the file"},
    {"fuzz_opaque_attribute_type.nfl", FormatErrorCode::HeaderParse,
     "field 'nearfield.version': attribute type not allowed in a .nfl file: expected a standard "
     "OpenEXR attribute type, found 'inx'"},
    {"missing_version.nfl", FormatErrorCode::MissingAttribute,
     "field 'nearfield.version': required attribute is absent"},
    {"version_2.nfl", FormatErrorCode::UnsupportedVersion,
     "unsupported format version: expected 1, found 2"},
    {"version_as_string.nfl", FormatErrorCode::WrongType, "wrong type: expected int, found string"},
    {"missing_configuration.nfl", FormatErrorCode::MissingAttribute, "'nearfield.configuration'"},
    {"configuration_spherical.nfl", FormatErrorCode::BadValue,
     "unknown configuration: expected 'planar' or 'cylindrical', found 'spherical'"},
    {"extra_attribute.nfl", FormatErrorCode::UnknownAttribute,
     "field 'nearfield.colour': attribute not defined"},
    {"missing_basis_m_degree.nfl", FormatErrorCode::MissingAttribute, "'nearfield.basis_m.degree'"},
    {"degree_12.nfl", FormatErrorCode::BadValue,
     "'nearfield.basis_s.degree': degree out of range: expected 0…9, found 12"},
    {"spacing_zero.nfl", FormatErrorCode::BadValue,
     "'nearfield.basis_s.spacing_m': spacing must be positive: expected finite values > 0, found "
     "(0, 0.0455"},
    {"spacing_negative.nfl", FormatErrorCode::BadValue,
     "'nearfield.basis_m.spacing_m': spacing must be positive"},
    {"spacing_nan.nfl", FormatErrorCode::BadValue, "found (nan, 0.01638"},
    {"origin_inf.nfl", FormatErrorCode::BadValue,
     "'nearfield.basis_s.origin_m': origin must be finite"},
    {"plane_m_before_s.nfl", FormatErrorCode::BadValue,
     "the M plane must lie beyond the S plane: expected z_M > z_S = 0.3, found 0.2"},
    {"plane_z_nan.nfl", FormatErrorCode::BadValue, "plane positions must be finite"},
    {"cylinder_radius_zero.nfl", FormatErrorCode::BadValue,
     "'nearfield.cylinder.radius_s_m': radius must be positive"},
    {"cylinder_radii_swapped.nfl", FormatErrorCode::BadValue,
     "the M cylinder must lie beyond the S cylinder"},
    {"count_zero.nfl", FormatErrorCode::BadValue,
     "'nearfield.basis_m.count': count out of range: expected 1…16777216 per axis, found (0, 3)"},
    {"count_overflow_64bit.nfl", FormatErrorCode::SizeLimit, "coefficient count overflows 64 bits"},
    {"count_over_limit.nfl", FormatErrorCode::SizeLimit,
     "too many coefficients: expected at most 4000000000, found 1000000000000"},
    {"mosaic_size_mismatch.nfl", FormatErrorCode::SizeMismatch,
     "mosaic size differs from the basis counts: expected (0,0)-(14,5), found (0,0)-(11,5)"},
    {"channels_declared_rgb_stored_y.nfl", FormatErrorCode::ChannelMismatch,
     "EXR channels differ from nearfield.channels: expected B,G,R, found Y"},
    {"channels_mixed_types.nfl", FormatErrorCode::ChannelMismatch,
     "channels of mixed sample types"},
    {"units_candela.nfl", FormatErrorCode::BadValue,
     "unknown units: expected 'radiometric' or 'photometric', found 'candela'"},
    {"flux_missing.nfl", FormatErrorCode::MissingAttribute, "'nearfield.flux.Y'"},
    {"flux_nan.nfl", FormatErrorCode::BadValue, "flux must be finite"},
    {"flux_inconsistent.nfl", FormatErrorCode::BadValue, "flux disagrees with the coefficients"},
    {"nan_coefficient.nfl", FormatErrorCode::BadValue,
     "coefficient is not finite: expected finite values, found nan at (m,n,k,l) = (1,0,1,0), "
     "channel Y"},
    {"spectral_without_wavelengths.nfl", FormatErrorCode::MissingAttribute,
     "'nearfield.channels.wavelengths_nm'"},
    {"checksum_malformed.nfl", FormatErrorCode::BadValue, "malformed checksum"},
    {"checksum_wrong.nfl", FormatErrorCode::ChecksumMismatch,
     "expected crc32c:00000000, found crc32c:"},
    {"lossy_compression.nfl", FormatErrorCode::BadValue,
     "lossy compression cannot hold exact coefficients"},
    {"scale_zero.nfl", FormatErrorCode::BadValue, "'nearfield.scale': scale must be positive"},
    {"dual_method_unknown.nfl", FormatErrorCode::BadValue, "unknown dual method"},
    {"data_window_offset.nfl", FormatErrorCode::SizeMismatch, "found (1,0)-(12,5)"},
    {"file_too_small_for_mosaic.nfl", FormatErrorCode::SizeMismatch,
     "file too small for the data it declares"},
};

std::string corpus_dir() { return std::string(NEARFIELD_SOURCE_DIR) + "/tests/data/corrupt/"; }

}  // namespace

TEST_CASE("corrupt corpus: at least 25 named files, each listed with its message",
          "[format][corrupt]") {
    std::set<std::string> on_disk, listed;
    DIR* d = opendir(corpus_dir().c_str());
    REQUIRE(d != nullptr);
    while (dirent* e = readdir(d)) {
        const std::string n = e->d_name;
        if (n.size() > 4 && n.compare(n.size() - 4, 4, ".nfl") == 0) on_disk.insert(n);
    }
    closedir(d);
    for (const Case& c : kCases) listed.insert(c.file);
    CHECK(on_disk.size() >= 25);
    CHECK(on_disk == listed);
}

TEST_CASE("corrupt corpus: each file is rejected with its code and message", "[format][corrupt]") {
    for (const Case& c : kCases) {
        const std::string path = corpus_dir() + c.file;
        INFO(c.file);
        bool threw = false;
        try {
            nearfield::read_nfl(path);
        } catch (const nearfield::FormatError& e) {
            threw = true;
            INFO(e.what());
            CHECK(std::string(nearfield::to_string(e.code())) == nearfield::to_string(c.code));
            CHECK_THAT(e.what(), Catch::Contains(c.message));
            CHECK_THAT(e.what(), Catch::Contains(c.file));  // the message names the file
        }
        CHECK(threw);
        // The streaming validation of `nearfield check` (bands of rows) gives the same one.
        try {
            nearfield::verify_nfl(path);
            FAIL("verify_nfl accepted " << c.file);
        } catch (const nearfield::FormatError& e) {
            CHECK(std::string(nearfield::to_string(e.code())) == nearfield::to_string(c.code));
            CHECK_THAT(e.what(), Catch::Contains(c.message));
        }
        // The banded reader that LightField::load uses gives the same one (whatever rows it
        // handed over before the verdict).
        try {
            nearfield::read_nfl_rows(
                path, [](const nearfield::NflHeader&) {},
                [](const float*, std::int64_t, std::int64_t) {});
            FAIL("read_nfl_rows accepted " << c.file);
        } catch (const nearfield::FormatError& e) {
            CHECK(std::string(nearfield::to_string(e.code())) == nearfield::to_string(c.code));
            CHECK_THAT(e.what(), Catch::Contains(c.message));
        }
        // The in-memory checker (fuzzer entry point) gives the same verdict.
        std::ifstream f(path, std::ios::binary);
        std::vector<char> bytes{std::istreambuf_iterator<char>(f), {}};
        try {
            nearfield::check_nfl_bytes(bytes.data(), bytes.size(), c.file);
            FAIL("check_nfl_bytes accepted " << c.file);
        } catch (const nearfield::FormatError& e) {
            CHECK(std::string(nearfield::to_string(e.code())) == nearfield::to_string(c.code));
            CHECK_THAT(e.what(), Catch::Contains(c.message));
        }
    }
}
