// Far field of converted light fields (isotropic point, Lambertian disk), flux in a cone,
// the near/far discrepancy, and the source luminance image.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include "nearfield/converter.h"
#include "nearfield/far_field.h"
#include "nearfield/light_field.h"
#include "nearfield/luminance_image.h"
#include "nearfield/simulator/luminaire.h"
#include "nearfield/simulator/planar_rig.h"
#include "support/converted.h"

using namespace nearfield;

using nearfield_test::converted;

TEST_CASE("far field: isotropic point and Lambertian disk give I0 and I0 cos(theta)", "[far_field][e2e]") {
    const auto point = make_point(1.0);
    const LightField lp = converted(*point, "point");
    const auto disk = make_disk(0.05, 1.0);
    const LightField ld = converted(*disk, "disk");
    const double i0_disk = 1.0 * M_PI * 0.05 * 0.05;  // L · π r²
    // Inside the covered cone: the screen spans ±29.7° x ±25.5°; the S basis is complete up
    // to ~±20°, so directions up to 15° off axis in every azimuth.
    for (double th : {0.0, 5.0, 10.0, 15.0})
        for (double ph : {0.0, 60.0, 135.0, 250.0}) {
            const double t = th * M_PI / 180, p = ph * M_PI / 180;
            const Vec3 d{std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)};
            INFO("theta " << th << " phi " << ph);
            // A point source's light field is a delta on S for every screen point; its B-spline
            // projection rings, and the intensity at one exact direction is not a quantity
            // the projection preserves: measured worst 8.3% (the same with 4x the rays, so
            // not noise). The disk is smoother: measured worst 1.1%.
            CHECK(lp.intensity(d) == Approx(1.0).epsilon(0.10));
            CHECK(ld.intensity(d) == Approx(i0_disk * std::cos(t)).epsilon(0.02));
        }
    // Flux in a 15° cone: 2π I0 (1 − cos 15°) for the point, π I0 sin² 15° for the disk.
    // Integrated over directions the ringing averages out: 1%.
    // (Point: measured 1.3% high, the ringing of its delta-like light field not fully averaged.)
    CHECK(flux_in_cone(lp, {0, 0, 1}, 15.0) == Approx(2 * M_PI * (1 - std::cos(15 * M_PI / 180))).epsilon(0.02));
    CHECK(flux_in_cone(ld, {0, 0, 1}, 15.0) == Approx(M_PI * i0_disk * std::pow(std::sin(15 * M_PI / 180), 2)).epsilon(0.01));
    // A 10 cm disk: the far field is faithful at 1.2 m (12 sizes away, DESIGN §2: beyond ~5).
    const NearFarDiscrepancy nf = near_far_discrepancy(ld, 1.2);
    CHECK(nf.rms_rel_peak < 0.01);
    // The source luminance: a camera at 3 m on the axis sees the disk's radiance L = 1
    // inside its image and nothing outside. The disk's sharp edge makes the reconstruction
    // overshoot (Gibbs, measured +11% at the centre): 15%.
    PinholeCamera cam;
    cam.position = {0, 0, 3};
    cam.fov_deg = 4;
    cam.width = cam.height = 41;
    const LuminanceImage img = luminance_image(ld, cam);
    CHECK(img.values[20 * 41 + 20] == Approx(1.0).epsilon(0.15));   // centre of the disk
    CHECK(std::fabs(img.values[0]) < 0.05);                          // corner: the line meets z = 0 at 15 cm, outside the disk
}

TEST_CASE("far field: the headlight's far field is wrong at 1.2 and 3 m and converges by 20 m", "[far_field][headlight]") {
    const auto hl = make_headlight(10.0);
    const LightField lf = converted(*hl, "headlight");
    const NearFarDiscrepancy at120 = near_far_discrepancy(lf, 1.2), at300 = near_far_discrepancy(lf, 3.0);
    const NearFarDiscrepancy at20 = near_far_discrepancy(lf, 20.0);
    WARN("headlight near/far discrepancy (RMS of peak within 14 deg): " << 100 * at120.rms_rel_peak << "% at 1.2 m, "
         << 100 * at300.rms_rel_peak << "% at 3.0 m, " << 100 * at20.rms_rel_peak << "% at 20 m");
    // The far field is wrong at lamp-test distances and converges far away.
    CHECK(at120.max_rel_peak > 0.2);
    CHECK(at300.max_rel_peak > 0.2);
    CHECK(at20.rms_rel_peak < 0.5 * at120.rms_rel_peak);
    const double d = far_field_distance(lf, 0.02, 0.5, 20.0);
    WARN("far field within 2% RMS of peak beyond " << d << " m");
    CHECK(d > 1.2);
}
