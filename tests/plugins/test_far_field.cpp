// Far field of converted light fields (isotropic point, Lambertian disk), flux in a cone,
// the near/far discrepancy, and the source luminance image.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include "nearfield/bspline.h"
#include "nearfield/converter.h"
#include "nearfield/dual.h"
#include "nearfield/error.h"
#include "nearfield/far_field.h"
#include "nearfield/light_field.h"
#include "nearfield/luminance_image.h"
#include "nearfield/quadrature.h"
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
            // projection aliases, and the intensity at one exact direction is not a quantity
            // the projection preserves: measured worst 8.3% at these directions, 13.4% on a
            // 1° scan (the same with 4x the rays, so not noise; modelled in the next test).
            // The disk is smoother: measured worst 1.1%.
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

TEST_CASE("far field: the (C, gamma) table holds intensity() on its grid and the disk's I0 cos(gamma)", "[far_field]") {
    const LightField ld = converted(*make_disk(0.05, 1.0), "disk");
    const std::vector<double> c = {0, 45, 90, 180, 270}, g = {0, 5, 10, 15};
    const IntensityTable t = intensity_table(ld, c, g);
    REQUIRE(t.values.size() == c.size() * g.size());
    const double i0 = M_PI * 0.05 * 0.05;
    for (std::size_t ic = 0; ic < c.size(); ++ic)
        for (std::size_t ig = 0; ig < g.size(); ++ig) {
            const double cr = c[ic] * M_PI / 180, gr = g[ig] * M_PI / 180;
            // The same number as intensity() in that direction (the table is that loop).
            CHECK(t.at(ic, ig) == ld.intensity({std::sin(gr) * std::cos(cr), std::sin(gr) * std::sin(cr), std::cos(gr)}));
            // The disk: I0 cos γ within 2% (the worst measured above: 1.1%).
            CHECK(t.at(ic, ig) == Approx(i0 * std::cos(gr)).epsilon(0.02));
        }
    // γ beyond 90° looks backwards: no light (planar files).
    CHECK(intensity_table(ld, {0}, {120}).values[0] == 0.0);
    CHECK_THROWS_AS(intensity_table(ld, {}, {0}), InvalidArgument);
    CHECK_THROWS_AS(intensity_table(ld, {0}, {NAN}), InvalidArgument);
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

namespace {

// The S projection of a point source behind S, in one dimension: the source's rays cross
// S at u and M at s = a·u (a = z_M/z_S); with the M axis kept exact, the far-field line
// integral in the direction of slope c is (1/a)∫ Φ(u)ᵀ G⁻¹ Φ((u + c)/a) du, exactly
// 1/(a − 1) without the projection. Returns the worst relative deviation over c ∈ [0, 3h]
// (a full period of the grid's phase), unit spacing.
double s_projection_aliasing(int p, double a) {
    const std::size_t N = 60;
    const UniformBSpline b(p, 1.0, -0.5 * double(N - 1), N);
    const ExactDual dual(p, 1.0, N);
    const GaussRule& g = gauss_legendre(p + 3);
    double worst = 0;
    for (int ic = 0; ic <= 30; ++ic) {
        const double c = 0.1 * ic;
        double I = 0;
        std::vector<double> phi_y(N);
        for (int cell = -12; cell < 12; ++cell)
            for (std::size_t q = 0; q < g.x.size(); ++q) {
                // Nodes per unit cell of u (the Φ(u) pieces); Φ((u+c)/a) is smooth on them.
                const double u = cell + 0.5 * (1 + g.x[q]), w = 0.5 * g.w[q];
                for (std::size_t n = 0; n < N; ++n) phi_y[n] = b.value(std::ptrdiff_t(n), (u + c) / a);
                dual.apply_blocked(phi_y.data(), 1, 1);  // G⁻¹ Φ(y)
                double s = 0;
                for (std::size_t m = 0; m < N; ++m) s += b.value(std::ptrdiff_t(m), u) * phi_y[m];
                I += w * s / a;
            }
        worst = std::max(worst, std::fabs(I * (a - 1) - 1));
    }
    return worst;
}

}  // namespace

TEST_CASE("far field: a point source behind S, its error explained by the S projection", "[far_field][hard]") {
    // The rig's point source sits 0.30 m behind S, M at 1.05 m: a = 3.5. The projection of its
    // delta-like light field onto the S basis aliases, scale-free (the same for any h):
    // modelled per axis 4.4% for p = 2, falling with the degree.
    const double p2 = s_projection_aliasing(2, 3.5), p3 = s_projection_aliasing(3, 3.5), p5 = s_projection_aliasing(5, 3.5);
    WARN("S-projection aliasing of a point 0.30 m behind S, per axis: p=2 " << 100 * p2 << "%, p=3 " << 100 * p3
                                                                            << "%, p=5 " << 100 * p5 << "%");
    CHECK(p2 == Approx(0.0439).margin(0.003));
    CHECK(p3 < 0.02);
    CHECK(p5 < p3);
    // The converted point source (two axes): its worst intensity error inside 15° lies
    // between one and two axes' worth of that aliasing — the aliasing accounts for it.
    const LightField lp = converted(*make_point(1.0), "point");
    double worst = 0;
    for (double th = 0; th <= 15.0; th += 1.0)
        for (double ph : {0.0, 30.0, 45.0, 90.0, 135.0, 200.0, 290.0}) {
            const double t = th * M_PI / 180, q = ph * M_PI / 180;
            worst = std::max(worst, std::fabs(lp.intensity({std::sin(t) * std::cos(q), std::sin(t) * std::sin(q), std::cos(t)}) - 1.0));
        }
    WARN("converted point source: worst intensity error inside 15 deg (1 deg steps) " << 100 * worst << "%");
    // Aliasing-dominated: above one axis' worth (all four axes alias the same line-delta;
    // measured 13.4% at 1° steps, where the 16 directions of the test above see 8.3%).
    CHECK(worst > p2);
    CHECK(worst < 0.15);
    // With the filter closer to the source the model's aliasing vanishes (a = 52.5: S 2 cm
    // from the source), but then the M axes carry the delta: a rig simulated so gave 4.8%
    // (7 x 7 positions; 27% with 3 x 3, edge effects). Not kept as a test: it shows the
    // error moves between the axes, it does not remove it.
    CHECK(s_projection_aliasing(2, 52.5) < 0.002);
}
