// The named corrupt corpora of the interchange readers and the manifest reader (issue 15):
// each file refused with its message, none crashing (also under ASan/UBSan: scripts/test
// --sanitize). The files and what each one breaks: tests/data/corrupt/make_reader_corpus.py.
#include <catch2/catch.hpp>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>

#include "nearfield/input_file.h"
#include "nearfield/interchange/eulumdat.h"
#include "nearfield/interchange/ies.h"
#include "nearfield/interchange/tm25.h"
#include "nearfield/manifest.h"
#include "support/peak_memory.h"
#include "support/reader_corpus.h"

using nearfield_test::check_reader_corpus;

TEST_CASE("corpus: every corrupt IES file is refused by name, line and field", "[corpus]") {
    check_reader_corpus("ies", [](const std::string& p) { nearfield::read_ies(p); });
}

TEST_CASE("corpus: every corrupt EULUMDAT file is refused by name, line and field", "[corpus]") {
    check_reader_corpus("ldt", [](const std::string& p) { nearfield::read_eulumdat(p); });
}

TEST_CASE("corpus: every corrupt TM-25 ray file is refused by name and field", "[corpus]") {
    check_reader_corpus("tm25", [](const std::string& p) { nearfield::read_tm25(p); });
}

TEST_CASE("corpus: every corrupt manifest is refused by name and field", "[corpus]") {
    check_reader_corpus("manifest", [](const std::string& p) { nearfield::read_manifest(p); });
}

namespace {

// Refuses `path` with `read` and returns the growth of the peak resident memory over the
// memory resident before, in bytes; -1 where the kernel cannot reset the peak.
template <class Read>
long long rejected_peak_growth(const std::string& path, Read read, const std::string& message) {
    const nearfield_test::PeakMemory peak;
    if (!peak.ok()) return -1;
    CHECK_THROWS_WITH(read(path), Catch::Contains(message));
    return peak.growth_bytes();
}

std::string scratch(const std::string& name) {
    return std::string(NEARFIELD_BINARY_DIR) + "/" + name;
}

}  // namespace

TEST_CASE("readers: a rejected IES or manifest costs at most twice its size plus 64 MB",
          "[corpus]") {
    // Issue 15's bound for hostile inputs. Each file is tens of MB and costs far more than
    // the bound in a reader that parses before it checks: the IES table as (value, line)
    // pairs took 16 bytes per 2-byte number, a manifest's JSON nodes 16 bytes and more per
    // 2-byte value.
    constexpr long long kSlack = 64ll << 20;
    SECTION("IES: a 3000 x 3000 table, valid but for its last value") {
        const std::string path = scratch("hostile_table.ies");
        {
            std::ofstream f(path);
            f << "IESNA:LM-63-2002\nTILT=NONE\n1 -1 1 3000 3000 1 2 0 0 0\n1 1 0\n";
            for (int i = 0; i < 3000; ++i) f << i * 0.06 << (i % 10 == 9 ? '\n' : ' ');
            for (int i = 0; i < 3000; ++i) f << i * 0.12 << (i % 10 == 9 ? '\n' : ' ');
            for (long i = 0; i + 1 < 3000l * 3000l; ++i) f << "0\n";
            f << "-1\n";
        }
        const long long size = (long long)nearfield::input_file_size(path, "test file", UINT64_MAX);
        REQUIRE(size > (16ll << 20));
        const long long growth = rejected_peak_growth(
            path, [](const std::string& p) { nearfield::read_ies(p); }, "negative candela");
        if (growth < 0)
            WARN("the kernel cannot reset the peak resident memory: not measured");
        else
            CHECK(growth <= 2 * size + kSlack);
        std::remove(path.c_str());
    }
    // A manifest whose images are `values` zeros: refused before parsing past 2^19 values,
    // after it (no geometry) below.
    auto manifest_of_zeros = [&](const std::string& name, long values, const std::string& message) {
        const std::string path = scratch(name);
        {
            std::ofstream f(path);
            f << "{\"version\": 1, \"images\": [0";
            for (long i = 1; i < values; ++i) f << ",0";
            f << "]}";
        }
        const long long size = (long long)nearfield::input_file_size(path, "test file", UINT64_MAX);
        const long long growth = rejected_peak_growth(
            path, [](const std::string& p) { nearfield::read_manifest(p); }, message);
        if (growth < 0)
            WARN("the kernel cannot reset the peak resident memory: not measured");
        else
            CHECK(growth <= 2 * size + kSlack);
        std::remove(path.c_str());
    };
    SECTION("manifest: 15 million values, refused before they are parsed") {
        manifest_of_zeros("hostile_values.json", 15'000'000, "at most 524288 JSON values");
    }
    SECTION("manifest: 500,000 values (within the limit), refused after parsing") {
        manifest_of_zeros("hostile_parsed.json", 500'000, "geometry");
    }
}
