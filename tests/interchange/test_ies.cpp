// IES LM-63-2002 export of a light field's far field, and the reader: a round trip, the
// Lambertian disk's I0 cos γ in candela, the flux in the file, and bad files named.
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <string>

#include "nearfield/error.h"
#include "nearfield/far_field.h"
#include "nearfield/interchange/ies.h"
#include "nearfield/simulator/luminaire.h"
#include "support/converted.h"

using namespace nearfield;

namespace {
std::string tmp(const char* name) { return std::string(NEARFIELD_BINARY_DIR) + "/" + name; }
void write_text(const std::string& path, const std::string& text) { std::ofstream(path) << text; }
}  // namespace

TEST_CASE("ies: the disk's far field exported as type C candela, read back", "[interchange][ies]") {
    const LightField lf = nearfield_test::converted(*make_disk(0.05, 1.0));
    IesExportOptions opt;
    opt.c_step_deg = 15;
    opt.gamma_step_deg = 2.5;
    opt.gamma_max_deg = 90;
    // The round trip, not the grid: at 2.5° the disk's edge leaves 99.77% of the flux exactly
    // but 99.53% by the trapezoid in γ (far_field.h, TableFluxRules), outside the default 0.5%.
    opt.flux_tolerance = 0.01;
    // A radiometric file needs an efficacy: refused without one, naming it.
    CHECK_THROWS_WITH(export_ies(lf, tmp("disk.ies"), opt), Catch::Contains("efficacy"));
    opt.efficacy_lm_per_w = 683.0;  // lm/W at 555 nm: W/sr → cd
    opt.height_m = 0.085;           // the user's to give: a light field has no depth
    const IesFile w = export_ies(lf, tmp("disk.ies"), opt);
    const IesFile r = read_ies(tmp("disk.ies"));
    CHECK(r.height == Approx(0.085));
    REQUIRE(r.vertical_deg.size() == 37);    // 0, 2.5, …, 90
    REQUIRE(r.horizontal_deg.size() == 25);  // 0, 15, …, 360
    CHECK(r.photometric_type == 1);
    CHECK(r.units_type == 2);
    CHECK(r.lumens_per_lamp == -1);
    // Written with 7 significant digits: the round trip holds to 1e-6 relative.
    for (std::size_t i = 0; i < w.candela.size(); ++i)
        CHECK(r.candela[i] == Approx(w.candela[i]).epsilon(1e-6).margin(1e-9));
    // The disk: I(γ) = 683·L·π r²·cos γ cd, within 2% inside 15° (measured worst 1.4%), in
    // every C plane; the IES frame's (C, γ) maps to the luminaire's (sin γ cos C, −sin γ sin C,
    // cos γ), which for this symmetric source only the value checks.
    const double i0 = 683.0 * M_PI * 0.05 * 0.05;
    for (std::size_t h = 0; h < r.horizontal_deg.size(); ++h)
        for (std::size_t v = 0; r.vertical_deg[v] <= 15.0; ++v)
            CHECK(r.at(h, v) ==
                  Approx(i0 * std::cos(r.vertical_deg[v] * M_PI / 180)).epsilon(0.02));
    // C = 360 repeats C = 0.
    for (std::size_t v = 0; v < r.vertical_deg.size(); ++v)
        CHECK(r.at(24, v) == Approx(r.at(0, v)).epsilon(1e-12));
    // Flux inside 15° from the file's table (trapezoid in γ, C average) against the library's
    // flux_in_cone × efficacy: 1% (the table's 2.5° steps).
    double flux = 0;
    for (std::size_t v = 0; r.vertical_deg[v] < 15.0; ++v) {
        double ring0 = 0, ring1 = 0;
        for (std::size_t h = 0; h + 1 < r.horizontal_deg.size(); ++h)
            ring0 += r.at(h, v), ring1 += r.at(h, v + 1);
        ring0 /= 24, ring1 /= 24;
        const double g0 = r.vertical_deg[v] * M_PI / 180, g1 = r.vertical_deg[v + 1] * M_PI / 180;
        flux += 0.5 * (ring0 * std::sin(g0) + ring1 * std::sin(g1)) * (g1 - g0) * 2 * M_PI;
    }
    CHECK(flux == Approx(683.0 * flux_in_cone(lf, {0, 0, 1}, 15.0)).epsilon(0.01));
    // Keywords: the standard's and ours.
    bool has_test = false, has_frame = false;
    for (const auto& [k, v] : r.keywords) {
        has_test |= k == "TEST";
        has_frame |= k == "_NEARFIELD" && v.find("nadir") != std::string::npos;
    }
    CHECK(has_test);
    CHECK(has_frame);
}

TEST_CASE("ies: bad files are named with line and field", "[interchange][ies][bad-data]") {
    CHECK_THROWS_WITH(read_ies(tmp("none.ies")), Catch::Contains("none.ies"));
    write_text(tmp("notilt.ies"), "IESNA:LM-63-2002\n[TEST] x\n1 -1 1 2 1 1 2 0 0 0\n");
    CHECK_THROWS_WITH(read_ies(tmp("notilt.ies")), Catch::Contains("TILT"));
    write_text(tmp("tilt.ies"), "IESNA:LM-63-2002\nTILT=INCLUDE\n");
    CHECK_THROWS_WITH(read_ies(tmp("tilt.ies")), Catch::Contains("TILT=NONE"));
    write_text(tmp("short.ies"),
               "IESNA:LM-63-2002\nTILT=NONE\n1 -1 1 3 1 1 2 0 0 0\n1 1 0\n0 45 90\n0\n100 50\n");
    CHECK_THROWS_WITH(read_ies(tmp("short.ies")),
                      Catch::Contains("file ends early") && Catch::Contains("candela values"));
    write_text(tmp("type.ies"),
               "IESNA:LM-63-2002\nTILT=NONE\n1 -1 1 1 1 7 2 0 0 0\n1 1 0\n0\n0\n100\n");
    CHECK_THROWS_WITH(read_ies(tmp("type.ies")),
                      Catch::Contains("line 3: photometric type") && Catch::Contains("found 7"));
    write_text(tmp("order.ies"),
               "IESNA:LM-63-2002\nTILT=NONE\n1 -1 1 2 1 1 2 0 0 0\n1 1 0\n45 10\n0\n100 50\n");
    CHECK_THROWS_WITH(read_ies(tmp("order.ies")), Catch::Contains("angles not ascending"));
    write_text(tmp("word.ies"),
               "IESNA:LM-63-2002\nTILT=NONE\n1 -1 1 2 1 1 2 0 0 0\n1 1 0\n0 90\n0\n100 fifty\n");
    CHECK_THROWS_WITH(read_ies(tmp("word.ies")),
                      Catch::Contains("line 7") && Catch::Contains("'fifty'"));
    // Hostile counts: 10^6 x 10^6 declared in a few bytes is refused before the table is
    // allocated (it asked for 3.25 GB once), naming both counts and what is left.
    write_text(
        tmp("bomb.ies"),
        "IESNA:LM-63-2002\nTILT=NONE\n1 -1 1 1000000 1000000 1 2 0 0 0\n1 1 0\n0 90\n0\n100 50\n");
    CHECK_THROWS_WITH(read_ies(tmp("bomb.ies")), Catch::Contains("file ends early") &&
                                                     Catch::Contains("1000000 x 1000000 values") &&
                                                     Catch::Contains("80 bytes in the file"));
    // Multipliers that make no candela: negative, zero, 1e308 (overflow).
    for (const char* m : {"-1", "0", "1e308"}) {
        write_text(tmp("mult.ies"), std::string("IESNA:LM-63-2002\nTILT=NONE\n1 -1 ") + m +
                                        " 2 1 1 2 0 0 0\n1 1 0\n0 90\n0\n100 50\n");
        CHECK_THROWS_WITH(read_ies(tmp("mult.ies")),
                          Catch::Contains("candela multiplier") && Catch::Contains("(0, 1e12]"));
    }
    write_text(tmp("overflow.ies"),
               "IESNA:LM-63-2002\nTILT=NONE\n1 -1 1e12 2 1 1 2 0 0 0\n1 1 0\n0 90\n0\n1e300 50\n");
    CHECK_THROWS_WITH(read_ies(tmp("overflow.ies")), Catch::Contains("overflows"));
    // A well-formed minimal file reads, multiplier applied.
    write_text(tmp("ok.ies"),
               "IESNA:LM-63-2002\n[TEST] minimal\nTILT=NONE\n1 -1 2 2 1 1 2 0.1 0.2 0\n1 1 0\n0 "
               "90\n0\n100 50\n");
    const IesFile f = read_ies(tmp("ok.ies"));
    CHECK(f.at(0, 0) == 200.0);
    CHECK(f.at(0, 1) == 100.0);
    CHECK(f.width == 0.1);
}
