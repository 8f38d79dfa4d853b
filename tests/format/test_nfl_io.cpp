// Tests for nearfield/format/nfl_io.h: round trips, limits, atomic writes.
#include <Imath/half.h>
#include <dirent.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>

#include "nearfield/error.h"
#include "nearfield/format/checksum.h"
#include "nearfield/format/nfl_io.h"
#include "nfl_samples.h"
#include "support/peak_memory.h"

using namespace nearfield;
namespace nt = nearfield_test;

namespace {

std::string temp_dir() {
    static std::string dir = [] {
        char tmpl[] = "/tmp/nearfield-test-XXXXXX";
        const char* d = mkdtemp(tmpl);
        return std::string(d ? d : "/tmp");
    }();
    return dir;
}

bool bit_equal(const std::vector<float>& a, const std::vector<float>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

std::size_t files_in(const std::string& dir) {
    std::size_t n = 0;
    DIR* d = opendir(dir.c_str());
    while (dirent* e = d ? readdir(d) : nullptr)
        if (e->d_name[0] != '.') ++n;
    if (d) closedir(d);
    return n;
}

}  // namespace

TEST_CASE("nfl: float32 write then read is bit-exact, planar and cylindrical, 1/3/N channels",
          "[format][roundtrip]") {
    for (int conf = 0; conf < 2; ++conf)
        for (int chans : {1, 3, 5}) {
            NflHeader h = conf == 0 ? nt::planar_header(3, 5, 7, 2) : nt::cylindrical_header();
            if (chans == 3) h.channels = {"R", "G", "B"};
            if (chans == 5) {
                h.channels = {"S000", "S001", "S002", "S003", "S004"};
                h.wavelengths_nm = {400, 480.5, 560, 640, 720};
            }
            const NflCoefficients c = nt::coefficients_for(h, unsigned(conf * 10 + chans));
            const std::string path = temp_dir() + "/rt.nfl";
            const NflHeader written = write_nfl(path, h, c);
            const NflFile f = read_nfl(path);
            INFO("configuration " << conf << " channels " << chans);
            CHECK(bit_equal(f.coefficients.data, c.data));
            CHECK(f.header.channels == h.channels);
            CHECK(f.header.wavelengths_nm == h.wavelengths_nm);
            CHECK(f.header.configuration == h.configuration);
            CHECK(f.header.basis_m.count == h.basis_m.count);
            CHECK(f.header.basis_s.spacing_m == h.basis_s.spacing_m);
            CHECK(f.header.checksum == written.checksum);
            CHECK(f.header.flux == written.flux);
            if (conf == 1) CHECK(f.header.cylindrical.radius_m_m == 1.0);
            // flux = Σ coefficients · hS² hM² (docs/DESIGN.md §2), in double from the float values.
            double sum = 0;
            for (std::size_t i = 0; i < c.data.size(); i += std::size_t(chans)) sum += c.data[i];
            const double w = 0.0455 * 0.0455 * 0.01638 * 0.01638;
            CHECK(f.header.flux[0] == Approx(sum * w).epsilon(1e-12));
        }
}

TEST_CASE("nfl: 1x1x1x1 and odd sizes round-trip", "[format][roundtrip]") {
    for (auto dims : {std::array<int, 4>{1, 1, 1, 1}, std::array<int, 4>{1, 7, 3, 1},
                      std::array<int, 4>{13, 1, 1, 17}}) {
        NflHeader h = nt::planar_header(dims[0], dims[1], dims[2], dims[3]);
        const NflCoefficients c = nt::coefficients_for(h, 3);
        const std::string path = temp_dir() + "/odd.nfl";
        write_nfl(path, h, c);
        CHECK(bit_equal(read_nfl(path).coefficients.data, c.data));
    }
}

TEST_CASE("nfl: half storage is within half precision across a 1:50,000 range",
          "[format][roundtrip][hard]") {
    NflHeader h = nt::planar_header(4, 3, 5, 6);
    h.sample_type = SampleType::Half;
    const NflCoefficients c = nt::coefficients_for(h, 9);  // values 0.2 … 3.7e4, negatives too
    const std::string path = temp_dir() + "/half.nfl";
    const NflHeader written = write_nfl(path, h, c);
    const NflFile f = read_nfl(path);
    CHECK(f.header.sample_type == SampleType::Half);
    CHECK(written.scale != 1.0);
    // Half has an 11-bit significand: relative rounding error ≤ 2^-11 for normal values;
    // the power-of-two scale keeps the smallest |value| (≈ 0.2/3.7e4 of the peak ≈ 2^-17.5
    // of it, i.e. ≈ 0.09 after scaling to 2^14) well inside the normal range (≥ 6.1e-5).
    double worst = 0;
    for (std::size_t i = 0; i < c.data.size(); ++i)
        worst = std::max(
            worst, std::fabs(double(f.coefficients.data[i]) - c.data[i]) / std::fabs(c.data[i]));
    CHECK(worst <= std::ldexp(1.0, -11));
    CHECK(worst > 0.0);  // half really was used
}

TEST_CASE("nfl: attributes are readable as plain OpenEXR", "[format]") {
    // The header struct survives, and the checksum is the CRC-32C of the float32 samples.
    NflHeader h = nt::planar_header();
    const NflCoefficients c = nt::coefficients_for(h);
    const std::string path = temp_dir() + "/attr.nfl";
    write_nfl(path, h, c);
    const NflHeader r = read_nfl_header(path);
    char expect[24];
    std::snprintf(expect, sizeof expect, "crc32c:%08x",
                  crc32c(0, c.data.data(), c.data.size() * 4));
    CHECK(r.checksum == expect);
    CHECK(r.provenance.dual_method == "exact");
    CHECK(r.provenance.created_utc.size() == 20);
    CHECK(r.planar.s_z_m == 0.30);
    CHECK(r.planar.m_z_m == 1.05);
}

TEST_CASE("crc32c: known check value", "[format][checksum]") {
    // The CRC-32C check value of "123456789" is 0xE3069283 (RFC 3720, appendix B.4).
    CHECK(crc32c(0, "123456789", 9) == 0xE3069283u);
    // Piecewise equals whole.
    CHECK(crc32c(crc32c(0, "1234", 4), "56789", 5) == 0xE3069283u);
    CHECK(crc32c(0, "", 0) == 0u);
}

TEST_CASE("nfl: limits are checked before allocation", "[format][limits]") {
    NflHeader h = nt::planar_header();
    const std::string path = temp_dir() + "/limits.nfl";
    write_nfl(path, h, nt::coefficients_for(h));
    ReadLimits small;
    small.max_coefficients = 10;
    CHECK_THROWS_WITH(read_nfl(path, small),
                      Catch::Contains("too many coefficients: expected at most 10, found 72"));
    ReadLimits bytes;
    bytes.max_bytes = 100;
    CHECK_THROWS_WITH(read_nfl(path, bytes), Catch::Contains("coefficient data too large"));
    CHECK_NOTHROW(read_nfl(path));
}

TEST_CASE("nfl: the writer rejects bad input and writes nothing", "[format][writer]") {
    const std::string dir = temp_dir() + "/writer-bad";
    std::string cmd = "mkdir -p " + dir;
    REQUIRE(std::system(cmd.c_str()) == 0);
    NflHeader h = nt::planar_header();
    NflCoefficients c = nt::coefficients_for(h);
    c.data[3] = NAN;
    CHECK_THROWS_WITH(write_nfl(dir + "/x.nfl", h, c),
                      Catch::Contains("coefficient is not finite"));
    c = nt::coefficients_for(h);
    c.data.pop_back();
    CHECK_THROWS_AS(write_nfl(dir + "/x.nfl", h, c), FormatError);
    NflHeader bad = h;
    bad.basis_s.spacing_m[0] = -1;
    CHECK_THROWS_WITH(write_nfl(dir + "/x.nfl", bad, nt::coefficients_for(h)),
                      Catch::Contains("spacing must be positive"));
    CHECK(files_in(dir) == 0);
    CHECK_THROWS_WITH(write_nfl("/nonexistent-dir/x.nfl", h, nt::coefficients_for(h)),
                      Catch::Contains("cannot create temporary file"));
}

TEST_CASE(
    "nfl: finite but unusable geometry is refused, so a file that passes check renders finite "
    "values",
    "[format][hard]") {
    // Each once passed validation and gave infinite flux (a vacuous flux check) or all-NaN
    // walls. The writer and the reader share validate_header: the writer's refusal is the
    // reader's. Each message names the field and the range.
    const NflHeader h = nt::planar_header();
    auto refused = [&](NflHeader bad, const char* field) {
        INFO(field);
        CHECK_THROWS_WITH(write_nfl(temp_dir() + "/unusable.nfl", bad, nt::coefficients_for(h)),
                          Catch::Contains(field) && Catch::Contains("out of range"));
    };
    NflHeader b = h;
    b.basis_s.spacing_m[0] = 1e300;
    refused(b, "nearfield.basis_s.spacing_m");
    b = h;
    b.basis_m.spacing_m[1] = 1e-12;
    refused(b, "nearfield.basis_m.spacing_m");
    b = h;
    b.basis_m.origin_m[0] = -1e200;
    refused(b, "nearfield.basis_m.origin_m");
    b = h;
    b.planar = {-1e308, 1e308};
    refused(b, "nearfield.planar");
    b = h;
    b.planar = {0.3, 0.3 + 1e-12};
    refused(b, "nearfield.planar");
    // The largest values still accepted render finite radiance (here: the spacing limit).
    b = h;
    b.basis_s.spacing_m = {1e6 / double(h.basis_s.count[0]), 1e6 / double(h.basis_s.count[1])};
    CHECK_NOTHROW(write_nfl(temp_dir() + "/large.nfl", b, nt::coefficients_for(h)));
}

TEST_CASE("nfl: a failure mid-write leaves the previous file intact", "[format][atomic]") {
    const std::string dir = temp_dir() + "/atomic";
    REQUIRE(std::system(("mkdir -p " + dir).c_str()) == 0);
    const std::string path = dir + "/light.nfl";
    NflHeader h = nt::planar_header(6, 5, 20, 18);
    const NflCoefficients first = nt::coefficients_for(h, 1), second = nt::coefficients_for(h, 2);
    write_nfl(path, h, first);
    WriteOptions fail;
    fail.on_write = [](std::uint64_t bytes) {
        if (bytes > 2000) throw std::runtime_error("injected: disk full");
    };
    CHECK_THROWS_WITH(write_nfl(path, h, second, fail), Catch::Contains("injected: disk full"));
    CHECK(bit_equal(read_nfl(path).coefficients.data, first.data));
    CHECK(files_in(dir) == 1);  // the temporary was removed
    write_nfl(path, h, second);
    CHECK(bit_equal(read_nfl(path).coefficients.data, second.data));
}

TEST_CASE("nfl: a writer process killed mid-write leaves the previous file intact",
          "[format][atomic]") {
    const std::string dir = temp_dir() + "/killed";
    REQUIRE(std::system(("mkdir -p " + dir).c_str()) == 0);
    const std::string path = dir + "/light.nfl";
    NflHeader h = nt::planar_header(8, 8, 30, 30);
    const NflCoefficients first = nt::coefficients_for(h, 1);
    write_nfl(path, h, first);
    const pid_t pid = fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
        WriteOptions die;
        die.threads = 1;
        die.on_write = [](std::uint64_t bytes) {
            if (bytes > 20000) ::kill(::getpid(), SIGKILL);
        };
        write_nfl(path, h, nt::coefficients_for(h, 2), die);
        _exit(0);  // not reached
    }
    int status = 0;
    waitpid(pid, &status, 0);
    REQUIRE(WIFSIGNALED(status));
    CHECK(WTERMSIG(status) == SIGKILL);
    CHECK(bit_equal(read_nfl(path).coefficients.data, first.data));
}

TEST_CASE("nfl: writes the CLI sample file", "[format][sample]") {
    // Fixture for the CLI tests (tests/CMakeLists.txt: "cli: write sample"): a small valid
    // file. Rewritten atomically whenever this case runs (only its creation time changes),
    // so a CLI test reading it meanwhile sees a whole file.
    NflHeader h = nt::planar_header();
    write_nfl(std::string(NEARFIELD_BINARY_DIR) + "/sample.nfl", h, nt::coefficients_for(h));
    CHECK(read_nfl(std::string(NEARFIELD_BINARY_DIR) + "/sample.nfl").coefficients.data.size() ==
          72);
    // The same with provenance bytes that are not UTF-8 (Latin-1 'é' and a stray 0xff): a
    // legal string attribute, on which `info --json` once failed.
    h.provenance.software =
        "Mesures \xe9"
        "clair\xe9"
        "es \xff lab";
    write_nfl(std::string(NEARFIELD_BINARY_DIR) + "/sample_latin1.nfl", h, nt::coefficients_for(h));
}

TEST_CASE("nfl: 10^8 coefficients round-trip with bounded memory", "[format][large]") {
    // 100 x 100 filter positions x 100 x 100 screen functions = 10^8 float32 = 400 MB.
    NflHeader h = nt::planar_header(100, 100, 100, 100);
    NflCoefficients c;
    c.width = h.mosaic_width();
    c.height = h.mosaic_height();
    c.channels = 1;
    c.data.resize(std::size_t(c.width * c.height));
    for (std::size_t i = 0; i < c.data.size(); ++i)
        c.data[i] = float(std::sin(double(i % 9973) * 0.01)) * 100.0f;
    const std::string path = temp_dir() + "/large.nfl";
    write_nfl(path, h, c);
    {
        const NflFile f = read_nfl(path);
        CHECK(bit_equal(f.coefficients.data, c.data));
    }
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    const double peak_mb = double(ru.ru_maxrss) / 1024.0;
    WARN("peak resident memory " << peak_mb << " MB for two 400 MB coefficient arrays");
    // The source array and the read array are 400 MB each; the reader and the writer add
    // only per-chunk buffers, so the peak stays below 2 x 400 MB + 150 MB.
    CHECK(peak_mb < 950.0);
    std::remove(path.c_str());
}

TEST_CASE(
    "nfl: too many attributes or a huge one are refused in the pre-scan, before OpenEXR reads them",
    "[format][hard]") {
    // A valid file with attributes spliced in after the magic and version (the pre-scan
    // walks them before anything else: the shifted offsets behind never matter). Each once
    // passed: 100,001 attributes (the walk stopped counting), a 2 MB string (read whole).
    const std::string path = temp_dir() + "/attributes.nfl";
    const NflHeader h = nt::planar_header();
    write_nfl(path, h, nt::coefficients_for(h));
    std::ifstream in(path, std::ios::binary);
    const std::string good((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    REQUIRE_NOTHROW(check_nfl_bytes(good.data(), good.size(), "good"));
    auto spliced = [&](const std::string& attributes) {
        return good.substr(0, 8) + attributes + good.substr(8);
    };
    auto attribute = [](const std::string& name, const std::string& value) {
        const std::uint32_t n = std::uint32_t(value.size());
        const char size[4] = {char(n & 255), char((n >> 8) & 255), char((n >> 16) & 255),
                              char((n >> 24) & 255)};
        return name + '\0' + "string" + '\0' + std::string(size, 4) + value;
    };
    std::string many;
    for (int i = 0; i < 1100; ++i) many += attribute("x" + std::to_string(i), "v");
    const std::string a = spliced(many);
    CHECK_THROWS_WITH(check_nfl_bytes(a.data(), a.size(), "many"),
                      Catch::Contains("too many attributes") && Catch::Contains("at most 1024"));
    const std::string b = spliced(attribute("comments", std::string(2 << 20, 'x')));
    CHECK_THROWS_WITH(check_nfl_bytes(b.data(), b.size(), "huge"),
                      Catch::Contains("attribute too large") && Catch::Contains("2097152 bytes"));
    // A few extra attributes of ordinary size stay legal (SPEC §3: other attributes allowed).
    const std::string c = spliced(attribute("owner", "a lab"));
    // (Its shifted offsets get it rejected later, by the structure check, not by these limits.)
    CHECK_THROWS_WITH(check_nfl_bytes(c.data(), c.size(), "owner"),
                      !Catch::Contains("too many") && !Catch::Contains("too large"));
}

TEST_CASE(
    "nfl: a small file declaring a huge mosaic is validated in bounded memory before it is "
    "allocated",
    "[format][hard]") {
    // Issue 15: a 4.8 MB file of ZIP-compressed zeros made check, render and LightField
    // allocate 3.1 GB. Here 17.8 million coefficients (71 MB) of zeros but one compress to
    // about 70 kB; with a wrong checksum the file is refused after a validation in bands of
    // rows (16 MB), before the 71 MB array exists; `check` (verify_nfl) never allocates it.
    NflHeader h = nt::planar_header(17, 16, 256, 256);
    NflCoefficients c;
    c.width = h.mosaic_width();
    c.height = h.mosaic_height();
    c.channels = 1;
    c.data.assign(std::size_t(c.width * c.height), 0.0f);
    c.data[12345] = 1.0f;
    const std::string path = temp_dir() + "/bomb.nfl";
    write_nfl(path, h, c);
    c.data = {};
    std::vector<char> bytes;
    {
        std::ifstream f(path, std::ios::binary);
        bytes.assign(std::istreambuf_iterator<char>(f), {});
    }
    const long long size = (long long)bytes.size();
    REQUIRE(size * 256 < 71ll << 20);  // compressed beyond 256:1, where the reader streams first
    {
        const nearfield_test::PeakMemory peak;
        const NflHeader v = verify_nfl(path);
        CHECK(v.min_coefficient == 0.0);
        if (peak.ok()) CHECK(peak.growth_bytes() < 40ll << 20);  // bands of 16 MB, not 71 MB
    }
    // The same file with one hex digit of its checksum changed.
    const std::string key = "crc32c:";
    const auto at = std::search(bytes.begin(), bytes.end(), key.begin(), key.end());
    REQUIRE(at != bytes.end());
    char& digit = *(at + std::ptrdiff_t(key.size()));
    digit = digit == '0' ? '1' : '0';
    const std::string bad = temp_dir() + "/bomb_bad_checksum.nfl";
    {
        std::ofstream f(bad, std::ios::binary);
        f.write(bytes.data(), std::streamsize(bytes.size()));
    }
    for (int verify = 0; verify < 2; ++verify) {
        const nearfield_test::PeakMemory peak;
        CHECK_THROWS_WITH(verify ? (void)verify_nfl(bad) : (void)read_nfl(bad),
                          Catch::Contains("does not match its checksum"));
        if (peak.ok())
            CHECK(peak.growth_bytes() < 40ll << 20);  // issue 15's bound is 2 x size + 64 MB
    }
    std::remove(path.c_str());
    std::remove(bad.c_str());
}

TEST_CASE("nfl: read_nfl_rows hands over the mosaic's rows in bands, the same values as read_nfl",
          "[format][roundtrip]") {
    // RGB, float32 and half (whose scale the rows must carry), over several 16 MB bands
    // (3 channels × 2,400 × 880 floats = 25 MB): every row exactly once, in order, and the
    // values bit-equal to read_nfl's mosaic.
    for (SampleType type : {SampleType::Float32, SampleType::Half}) {
        NflHeader h = nt::planar_header(10, 8, 240, 110);
        h.channels = {"R", "G", "B"};
        h.sample_type = type;
        const NflCoefficients c = nt::coefficients_for(h);
        const std::string path = temp_dir() + "/rows.nfl";
        write_nfl(path, h, c);
        const NflFile whole = read_nfl(path);
        std::vector<float> rows;
        std::int64_t next = 0, bands = 0, headers = 0;
        const NflHeader got = read_nfl_rows(
            path,
            [&](const NflHeader& hh) {
                ++headers;
                CHECK(hh.mosaic_width() == h.mosaic_width());
            },
            [&](const float* v, std::int64_t y0, std::int64_t y1) {
                CHECK(y0 == next);
                CHECK(y1 > y0);
                next = y1;
                ++bands;
                rows.insert(rows.end(), v, v + (y1 - y0) * whole.coefficients.width * 3);
            });
        INFO(to_string(type));
        CHECK(headers == 1);
        CHECK(bands >= 2);
        CHECK(next == h.mosaic_height());
        CHECK(bit_equal(rows, whole.coefficients.data));
        CHECK(got.min_coefficient == whole.header.min_coefficient);
        // Sums in bands (four lanes a band) against one piece: the same to rounding.
        CHECK(got.abs_flux_ratio == Approx(whole.header.abs_flux_ratio).epsilon(1e-12));
        CHECK(got.flux == whole.header.flux);
        std::remove(path.c_str());
    }
    CHECK_THROWS_AS(read_nfl_rows("x.nfl", {}, [](const float*, std::int64_t, std::int64_t) {}),
                    InvalidArgument);
}

TEST_CASE("nfl: read_nfl_rows of a bad file throws after its rows, and of a bomb before its header",
          "[format][hostile]") {
    // A checksum that disagrees is found after the last band: the rows went out and the
    // receiver is told by the throw. A file that decodes to far more than its size is
    // verified before the receiver is asked to allocate: its bad checksum then arrives
    // with no header and no row handed over.
    auto with_bad_checksum = [](const std::string& path) {
        std::vector<char> bytes;
        {
            std::ifstream f(path, std::ios::binary);
            bytes.assign(std::istreambuf_iterator<char>(f), {});
        }
        const std::string key = "crc32c:";
        const auto at = std::search(bytes.begin(), bytes.end(), key.begin(), key.end());
        REQUIRE(at != bytes.end());
        char& digit = *(at + std::ptrdiff_t(key.size()));
        digit = digit == '0' ? '1' : '0';
        std::ofstream f(path, std::ios::binary);
        f.write(bytes.data(), std::streamsize(bytes.size()));
    };
    for (int bomb = 0; bomb < 2; ++bomb) {
        NflHeader h = bomb ? nt::planar_header(17, 16, 256, 256) : nt::planar_header(3, 5, 7, 2);
        NflCoefficients c = nt::coefficients_for(h);
        if (bomb) std::fill(c.data.begin(), c.data.end(), 0.0f), c.data[12345] = 1.0f;
        const std::string path = temp_dir() + "/rows_bad.nfl";
        write_nfl(path, h, c);
        with_bad_checksum(path);
        int headers = 0, bands = 0;
        INFO((bomb ? "bomb" : "small file"));
        CHECK_THROWS_WITH(read_nfl_rows(
                              path, [&](const NflHeader&) { ++headers; },
                              [&](const float*, std::int64_t, std::int64_t) { ++bands; }),
                          Catch::Contains("does not match its checksum"));
        CHECK(headers == (bomb ? 0 : 1));
        CHECK(bands == (bomb ? 0 : 1));
        std::remove(path.c_str());
    }
}

TEST_CASE(
    "nfl: the smallest coefficient is over every channel, and old files' last-channel value reads",
    "[format][hostile]") {
    // The value scan kept its last channel's minimum when it saw a file in one piece (the
    // writer, read_nfl) and the true one in bands (check): an RGB file whose smallest value
    // is in R stated B's, and `check` refused a valid RGB file of more than 16 MB.
    NflHeader h = nt::planar_header(10, 8, 240, 110);  // 3 × 2.1·10⁶ floats: two bands
    h.channels = {"R", "G", "B"};
    NflCoefficients c = nt::coefficients_for(h);
    for (std::size_t i = 0; i < c.data.size(); ++i) c.data[i] = std::fabs(c.data[i]) + 1.0f;
    c.data[3 * 777] = -5.0f;     // R: the file's smallest value
    c.data[3 * 999 + 2] = 0.5f;  // B's smallest
    const std::string path = temp_dir() + "/rgb_min.nfl";
    const NflHeader written = write_nfl(path, h, c);
    CHECK(written.min_coefficient == -5.0);
    CHECK(read_nfl(path).header.min_coefficient == -5.0);
    CHECK(verify_nfl(path).min_coefficient == -5.0);
    // A file of the old writer: the same with B's minimum stated. It reads, with the true one.
    std::vector<char> bytes;
    {
        std::ifstream f(path, std::ios::binary);
        bytes.assign(std::istreambuf_iterator<char>(f), {});
    }
    const std::string key = std::string("nearfield.min_coefficient") + '\0' + "double" + '\0';
    const auto at = std::search(bytes.begin(), bytes.end(), key.begin(), key.end());
    REQUIRE(at != bytes.end());
    const double old_value = 0.5;
    std::memcpy(&*(at + std::ptrdiff_t(key.size()) + 4), &old_value, 8);  // after the size
    const std::string legacy = temp_dir() + "/rgb_min_legacy.nfl";
    {
        std::ofstream f(legacy, std::ios::binary);
        f.write(bytes.data(), std::streamsize(bytes.size()));
    }
    CHECK(read_nfl(legacy).header.min_coefficient == -5.0);
    CHECK(verify_nfl(legacy).min_coefficient == -5.0);
    // Any other stated value is still refused.
    const double wrong = 0.25;
    std::memcpy(&*(at + std::ptrdiff_t(key.size()) + 4), &wrong, 8);
    {
        std::ofstream f(legacy, std::ios::binary);
        f.write(bytes.data(), std::streamsize(bytes.size()));
    }
    CHECK_THROWS_WITH(read_nfl(legacy), Catch::Contains("smallest coefficient disagrees"));
    std::remove(path.c_str());
    std::remove(legacy.c_str());
}
