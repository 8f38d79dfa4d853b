// The Lambertian disk through the whole chain: simulate (small preset) → convert → wall
// irradiance by exact quadrature → compare with the direct ground truth and with the closed
// form of docs/DESIGN.md §6 at 1.2 m and 3.0 m. Every layer's mistake shows in these numbers.
#include <catch2/catch.hpp>
#include <cmath>
#include <string>

#include "nearfield/converter.h"
#include "nearfield/light_field.h"
#include "nearfield/simulator/ground_truth.h"
#include "nearfield/simulator/luminaire.h"
#include "nearfield/simulator/planar_rig.h"
#include "nearfield/wall_map.h"
#include "support/converted.h"

using namespace nearfield;

TEST_CASE("chain: disk walls at 1.2 m and 3.0 m within 1% RMS of the peak inside 14 deg", "[e2e]") {
    const auto disk = make_disk(0.05, 1.0);
    // The small preset's acquisition and exact conversion, made once per build and shared
    // with the other tests of this disk (tests/support/converted.h); this test made its own
    // copy of the same 4·10^7-ray simulation before.
    ConvertReport rep;
    const std::string dir = nearfield_test::shared_acquisition(*disk, false, &rep);
    // The re-filtered reconstruction gives the measurements back to round-off.
    CHECK(rep.roundtrip_residual < 1e-12);
    // A sharp-edged source has many negative coefficients (the flatland study: 45%).
    CHECK(rep.negative_fraction > 0.2);
    const LightField lf = LightField::load(dir + "/lf.nfl");
    CHECK(lf.flux() == Approx(rep.flux).epsilon(1e-6));
    const auto truth = ground_truth_walls(*disk, {1.2, 3.0});
    for (const WallMap& gt : truth) {
        WallMap w = gt;
        w.values = lf.wall_irradiance(gt.distance_m, gt.xs(), gt.ys());
        const WallError e = compare_walls(w, gt, 14.0);
        const WallError ec = compare_walls(w, disk_closed_form_wall(gt, 0.05, 1.0), 14.0);
        WARN("D = " << gt.distance_m << " m: RMS " << 100 * e.rms_rel_peak << "% (ground truth), "
                    << 100 * ec.rms_rel_peak << "% (closed form) of the peak; max "
                    << 100 * e.max_rel_peak << "%");
        // Acceptance of the converter issue: 1% RMS of the peak inside ±14°.
        CHECK(e.rms_rel_peak < 0.01);
        CHECK(ec.rms_rel_peak < 0.01);
    }
}
