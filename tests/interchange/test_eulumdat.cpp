// EULUMDAT export of a light field's far field and the reader: a round trip, the disk's
// I0 cos γ in cd/klm against the file's own flux base, and bad files named.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <string>

#include "nearfield/error.h"
#include "nearfield/interchange/eulumdat.h"
#include "nearfield/simulator/luminaire.h"
#include "support/converted.h"

using namespace nearfield;

namespace {
std::string tmp(const char* name) { return std::string(NEARFIELD_BINARY_DIR) + "/" + name; }
}  // namespace

TEST_CASE("eulumdat: the disk's far field in cd/klm, read back", "[interchange][eulumdat]") {
    const LightField lf = nearfield_test::converted(*make_disk(0.05, 1.0), "ldt-disk");
    EulumdatExportOptions opt;
    CHECK_THROWS_WITH(export_eulumdat(lf, tmp("disk.ldt"), opt), Catch::Contains("efficacy"));
    opt.efficacy_lm_per_w = 683;
    opt.c_step_deg = 30;
    opt.gamma_step_deg = 2.5;
    const EulumdatFile w = export_eulumdat(lf, tmp("disk.ldt"), opt);
    const EulumdatFile r = read_eulumdat(tmp("disk.ldt"));
    REQUIRE(r.c_deg.size() == 12);
    REQUIRE(r.gamma_deg.size() == 73);
    CHECK(r.symmetry == 0);
    // The cd/klm base is the light field's flux (lm): 683 × its W.
    CHECK(r.lamp_flux_lm == Approx(683 * lf.flux()).epsilon(1e-6));
    // Six significant digits written: at most 5e-6 relative.
    for (std::size_t i = 0; i < w.cd_per_klm.size(); ++i) CHECK(r.cd_per_klm[i] == Approx(w.cd_per_klm[i]).epsilon(5e-6).margin(1e-9));
    // The disk: I(γ) = L π r² cos γ (W/sr) → 1000·I/flux cd/klm, within 2% inside 15°
    // (the far field's measured worst 1.4%).
    const double i0 = M_PI * 0.05 * 0.05 * 1000.0 / lf.flux();
    for (std::size_t c = 0; c < r.c_deg.size(); ++c)
        for (std::size_t g = 0; r.gamma_deg[g] <= 15.0; ++g)
            CHECK(r.at(c, g) == Approx(i0 * std::cos(r.gamma_deg[g] * M_PI / 180)).epsilon(0.02));
    // Backwards (γ > 90°) nothing.
    CHECK(r.at(0, 72) == 0.0);
    CHECK_THROWS_AS(export_eulumdat(lf, tmp("bad.ldt"), EulumdatExportOptions{7, 5, 683, "x"}), InvalidArgument);
}

TEST_CASE("eulumdat: bad files are named with line and field", "[interchange][eulumdat][bad-data]") {
    CHECK_THROWS_WITH(read_eulumdat(tmp("none.ldt")), Catch::Contains("none.ldt"));
    std::ofstream(tmp("short.ldt")) << "company\n3\n0\n";
    CHECK_THROWS_WITH(read_eulumdat(tmp("short.ldt")), Catch::Contains("file ends early") && Catch::Contains("line 4: Mc"));
    std::ofstream(tmp("sym.ldt")) << "company\n3\n2\n";
    CHECK_THROWS_WITH(read_eulumdat(tmp("sym.ldt")), Catch::Contains("line 3: Isym") && Catch::Contains("found 2"));
    std::ofstream(tmp("word.ldt")) << "company\n3\n0\ntwelve\n";
    CHECK_THROWS_WITH(read_eulumdat(tmp("word.ldt")), Catch::Contains("line 4: Mc") && Catch::Contains("'twelve'"));
}
