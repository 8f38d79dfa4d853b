// EULUMDAT export of a light field's far field and the reader: a round trip, the disk's
// I0 cos γ in cd/klm against the file's own flux base, and bad files named.
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "nearfield/error.h"
#include "nearfield/interchange/eulumdat.h"
#include "nearfield/simulator/luminaire.h"
#include "support/converted.h"

using namespace nearfield;

namespace {
std::string tmp(const char* name) { return std::string(NEARFIELD_BINARY_DIR) + "/" + name; }

// A EULUMDAT file (the line order of the format) with Mc planes Dc apart, γ = 0…180 in 10°
// steps, and I = 100 + C + γ cd/klm on the planes symmetry `isym` stores.
std::string symmetric_ldt(const char* name, int isym, int mc) {
    const double dc = 360.0 / mc;
    std::ofstream f(tmp(name));
    f << "nearfield test\n3\n"
      << isym << "\n"
      << mc << "\n"
      << dc << "\n19\n10\nreport\nluminaire\nnumber\n"
      << name
      << "\n2026-12-"
         "13\n100\n100\n50\n80\n80\n0\n0\n0\n0\n100\n100\n1\n0\n1\n1\nLED\n1000\n3000K\n80\n10\n";
    for (int i = 0; i < 10; ++i) f << "0\n";
    for (int i = 0; i < mc; ++i) f << i * dc << "\n";
    for (int g = 0; g <= 18; ++g) f << 10 * g << "\n";
    std::vector<double> planes;
    for (int i = 0; i < mc; ++i) {
        const double c = i * dc;
        if (isym == 0 || (isym == 1 && i == 0) || (isym == 2 && c <= 180) || (isym == 4 && c <= 90))
            planes.push_back(c);
    }
    if (isym == 3)
        for (int i = 0; i < mc; ++i)
            if (i * dc >= 90 && i * dc <= 270) planes.push_back(i * dc);
    for (double c : planes)
        for (int g = 0; g <= 18; ++g) f << 100 + c + 10 * g << "\n";
    return tmp(name);
}
}  // namespace

TEST_CASE("eulumdat: the disk's far field in cd/klm, read back", "[interchange][eulumdat]") {
    const LightField lf = nearfield_test::converted(*make_disk(0.05, 1.0));
    EulumdatExportOptions opt;
    CHECK_THROWS_WITH(export_eulumdat(lf, tmp("disk.ldt"), opt), Catch::Contains("efficacy"));
    opt.efficacy_lm_per_w = 683;
    opt.c_step_deg = 30;
    opt.gamma_step_deg = 2.5;
    // 2.5 deg in gamma interpolates the edge of the file's cone of directions linearly: the
    // table holds 98.71% of the flux exactly (and each reader's rule a similar share), refused
    // at the default 0.5%, accepted at 2%.
    CHECK_THROWS_WITH(export_eulumdat(lf, tmp("disk.ldt"), opt),
                      Catch::Contains("too coarse for this beam") &&
                          Catch::Contains("98.71% of it exactly") &&
                          Catch::Contains("by the trapezoid in gamma"));
    opt.flux_tolerance = 0.02;
    const EulumdatFile w = export_eulumdat(lf, tmp("disk.ldt"), opt);
    const EulumdatFile r = read_eulumdat(tmp("disk.ldt"));
    REQUIRE(r.c_deg.size() == 12);
    REQUIRE(r.gamma_deg.size() == 73);
    CHECK(r.symmetry == 0);
    // The cd/klm base is the light field's flux (lm): 683 × its W.
    CHECK(r.lamp_flux_lm == Approx(683 * lf.flux()).epsilon(1e-6));
    // Six significant digits written: at most 5e-6 relative.
    for (std::size_t i = 0; i < w.cd_per_klm.size(); ++i)
        CHECK(r.cd_per_klm[i] == Approx(w.cd_per_klm[i]).epsilon(5e-6).margin(1e-9));
    // The disk: I(γ) = L π r² cos γ (W/sr) → 1000·I/flux cd/klm, within 2% inside 15°
    // (the far field's measured worst 1.4%).
    const double i0 = M_PI * 0.05 * 0.05 * 1000.0 / lf.flux();
    for (std::size_t c = 0; c < r.c_deg.size(); ++c)
        for (std::size_t g = 0; r.gamma_deg[g] <= 15.0; ++g)
            CHECK(r.at(c, g) == Approx(i0 * std::cos(r.gamma_deg[g] * M_PI / 180)).epsilon(0.02));
    // Backwards (γ > 90°) nothing.
    CHECK(r.at(0, 72) == 0.0);
    // The luminaire's height is the user's to give (a light field has no depth): written to
    // line 15 and read back; out of EULUMDAT's 4 digits it is refused.
    EulumdatExportOptions tall = opt;
    tall.height_mm = 85;
    export_eulumdat(lf, tmp("tall.ldt"), tall);
    CHECK(read_eulumdat(tmp("tall.ldt")).height_mm == 85.0);
    tall.height_mm = 12000;
    CHECK_THROWS_WITH(export_eulumdat(lf, tmp("tall.ldt"), tall), Catch::Contains("4 digits"));
    EulumdatExportOptions seven;  // 7 deg does not divide 360
    seven.c_step_deg = 7, seven.gamma_step_deg = 5, seven.efficacy_lm_per_w = 683;
    CHECK_THROWS_AS(export_eulumdat(lf, tmp("bad.ldt"), seven), InvalidArgument);
}

TEST_CASE("eulumdat: bad files are named with line and field",
          "[interchange][eulumdat][bad-data]") {
    CHECK_THROWS_WITH(read_eulumdat(tmp("none.ldt")), Catch::Contains("none.ldt"));
    std::ofstream(tmp("short.ldt")) << "company\n3\n0\n";
    CHECK_THROWS_WITH(read_eulumdat(tmp("short.ldt")),
                      Catch::Contains("file ends early") && Catch::Contains("line 4: Mc"));
    std::ofstream(tmp("sym.ldt")) << "company\n3\n5\n";
    CHECK_THROWS_WITH(read_eulumdat(tmp("sym.ldt")),
                      Catch::Contains("line 3: Isym") && Catch::Contains("found 5"));
    std::ofstream(tmp("odd.ldt")) << "company\n3\n2\n7\n";
    CHECK_THROWS_WITH(read_eulumdat(tmp("odd.ldt")),
                      Catch::Contains("line 4: Mc") && Catch::Contains("even number"));
    std::ofstream(tmp("word.ldt")) << "company\n3\n0\ntwelve\n";
    CHECK_THROWS_WITH(read_eulumdat(tmp("word.ldt")),
                      Catch::Contains("line 4: Mc") && Catch::Contains("'twelve'"));
}

TEST_CASE("eulumdat: symmetry indicators 1-4, the stored planes and any direction from them",
          "[interchange][eulumdat]") {
    // I = 100 + C + γ on the stored planes; value() folds C by the symmetry, then interpolates
    // linearly — exact for this linear table, so to round-off.
    {
        const EulumdatFile f = read_eulumdat(symmetric_ldt("sym1.ldt", 1, 8));
        REQUIRE(f.c_deg.size() == 1);
        CHECK(f.value(123, 40) == Approx(140));  // any C: the one plane
    }
    {
        const EulumdatFile f = read_eulumdat(symmetric_ldt("sym2.ldt", 2, 8));  // C0…C180
        REQUIRE(f.c_deg.size() == 5);
        CHECK(f.c_deg.back() == 180);
        CHECK(f.value(22.5, 5) == Approx(127.5));
        CHECK(f.value(270, 10) == Approx(200));  // mirrored: C90
        CHECK(f.value(315, 10) == Approx(155));  // C45
    }
    {
        const EulumdatFile f = read_eulumdat(symmetric_ldt("sym3.ldt", 3, 8));  // C90…C270
        REQUIRE(f.c_deg.size() == 5);
        CHECK(f.c_deg.front() == 90);
        CHECK(f.c_deg.back() == 270);
        CHECK(f.value(0, 0) == Approx(280));    // C0 mirrors to C180
        CHECK(f.value(45, 20) == Approx(255));  // C135
        CHECK(f.value(315, 0) == Approx(325));  // −45° mirrors to C225
    }
    {
        const EulumdatFile f = read_eulumdat(symmetric_ldt("sym4.ldt", 4, 8));  // C0…C90
        REQUIRE(f.c_deg.size() == 3);
        CHECK(f.value(135, 0) == Approx(145));  // C45
        CHECK(f.value(200, 0) == Approx(120));  // 360 − 200 = 160, 180 − 160 = 20
    }
    {
        const EulumdatFile f = read_eulumdat(symmetric_ldt("sym0.ldt", 0, 8));
        REQUIRE(f.c_deg.size() == 8);
        CHECK(f.value(337.5, 0) ==
              Approx(100 + 0.5 * 315));  // between C315 and C360 = C0: 0.5·415 + 0.5·100
        CHECK(f.value(0, 190) == 0.0);   // beyond the γ range
    }
    CHECK_THROWS_WITH(read_eulumdat(symmetric_ldt("sym4bad.ldt", 4, 6)),
                      Catch::Contains("multiple of 4"));
}
