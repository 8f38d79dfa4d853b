// The cylindrical configuration: crossings, the geometric term, the seam at φ = 0.
#include <catch2/catch.hpp>

#include <cmath>

#include "nearfield/emission.h"
#include "nearfield/error.h"
#include "nearfield/geometry.h"
#include "nearfield/light_field.h"

using namespace nearfield;

namespace {

const Vec3 kO{0, 0, 0}, kAxis{0, 1, 0}, kE0{0, 0, 1};

// A cylindrical field; `full` makes the u basis cover the whole S circle (it wraps).
LightField cyl_field(bool full, int only_m = -1, int only_k = -1) {
    NflFile file;
    NflHeader& h = file.header;
    h.configuration = Configuration::Cylindrical;
    h.cylindrical = {{{0, 0, 0}}, {{0, 1, 0}}, {{0, 0, 1}}, 0.7, 1.0};
    const double cs = 2 * M_PI * 0.7, cm = 2 * M_PI * 1.0;
    const int nu = full ? 40 : 12, ns = full ? 60 : 16;
    const double hu = full ? cs / nu : 0.08, hs = full ? cm / ns : 0.09;
    h.basis_s = {2, {{hu, 0.1}}, {{full ? 0.0 : -0.4, -0.2}}, {{nu, 5}}};
    h.basis_m = {2, {{hs, 0.12}}, {{full ? 0.0 : -0.6, -0.25}}, {{ns, 5}}};
    NflCoefficients& c = file.coefficients;
    c.width = h.mosaic_width();
    c.height = h.mosaic_height();
    c.channels = 1;
    c.data.assign(std::size_t(c.width * c.height), 0.0f);
    for (int m = 0; m < nu; ++m)
        for (int n = 0; n < 5; ++n)
            for (int k = 0; k < ns; ++k)
                for (int l = 0; l < 5; ++l) {
                    if ((only_m >= 0 && m != only_m) || (only_k >= 0 && k != only_k) || (only_m >= 0 && (n != 2 || l != 2))) continue;
                    c.data[c.index(m, n, k, l, 0, ns, 5)] = float(0.3 + 0.6 * std::sin(0.7 * m + n) - 0.2 * std::cos(0.3 * k - l));
                }
    return LightField(std::move(file));
}

}  // namespace

TEST_CASE("cylinder: ray(u,v,s,t) crosses back at (u,v,s,t), across the seam too", "[geometry][cylinder]") {
    const CylindricalRig rig(kO, kAxis, kE0, 0.7, 1.0);
    const double cs = rig.circumference_s(), cm = rig.circumference_m();
    for (double u : {0.01, 1.0, cs / 2, cs - 0.01})
        for (double s : {0.02, 0.5, cm - 0.02})
            for (double v : {-0.1, 0.0, 0.2}) {
                // Keep rays that actually go outwards from S to M (s near u's angle).
                const double su = std::fmod(u / 0.7 * 1.0 + (s - 0.5) * 0.1 + cm, cm);
                const Ray r = rig.ray(u, v, su, v + 0.05);
                CylindricalCrossing c;
                REQUIRE(rig.cross(r, c));
                INFO("u " << u << " s " << su);
                CHECK(c.u == Approx(u).margin(1e-12));
                CHECK(c.v == Approx(v).margin(1e-12));
                CHECK(c.s == Approx(su).margin(1e-12));
                CHECK(c.t == Approx(v + 0.05).margin(1e-12));
                // g = cos θS cos θM / d² from the two points directly.
                const Vec3 p = r.origin, q = r.origin + r.direction;
                const Vec3 ns = normalize(Vec3{p.x, 0, p.z}), nm = normalize(Vec3{q.x, 0, q.z});
                const Vec3 d = normalize(q - p);
                const double d2 = dot(q - p, q - p);
                CHECK(c.g == Approx(dot(ns, d) * dot(nm, d) / d2).epsilon(1e-12));
            }
    // Rays along the axis, from outside M, or not finite: no crossing.
    CylindricalCrossing c;
    CHECK_FALSE(rig.cross({{0.1, 0, 0}, {0, 1, 0}}, c));
    CHECK_FALSE(rig.cross({{2, 0, 0}, {1, 0, 0}}, c));
    CHECK_FALSE(rig.cross({{NAN, 0, 0}, {1, 0, 0}}, c));
    CHECK_THROWS_AS(CylindricalRig(kO, kAxis, kE0, 1.0, 0.7), InvalidArgument);
    CHECK_THROWS_AS(CylindricalRig(kO, kAxis, Vec3{0, 1, 0}, 0.7, 1.0), InvalidArgument);
}

TEST_CASE("cylinder: a basis function straddling the seam is whole and continuous", "[light_field][cylinder][hard]") {
    // Function m = 0 of a full-circle basis is centred at φ = 0: half of it lies at φ just
    // below 2π. Its radiance just either side of the seam must agree.
    const LightField lf = cyl_field(true, 0, 0);
    const CylindricalRig& rig = lf.cylinders();
    const double cs = rig.circumference_s(), cm = rig.circumference_m();
    for (double eps : {1e-9, 1e-4, 0.01}) {
        const Ray before = rig.ray(cs - eps, 0.0, cm - eps / 0.7, 0.0);
        const Ray after = rig.ray(eps, 0.0, eps / 0.7, 0.0);
        const double a = lf.radiance(before), b = lf.radiance(after);
        INFO("eps " << eps << ": " << a << " vs " << b);
        CHECK(a > 0);
        CHECK(a == Approx(b).epsilon(eps < 1e-3 ? 1e-6 : 0.05));
    }
    // Exactly on the seam: the value of Φ_0(0)·Φ_0(0)·Φ_2(v)·Φ_2(t)·L/g (B_2(0) = 3/4).
    const Ray on = rig.ray(0.0, 0.0, 0.0, 0.0);
    double x[4], g;
    REQUIRE(lf.crossing(on, x, g));
    const double L = lf.coefficient(0, 2, 0, 2);
    const double expect = L * 0.75 * lf.basis(1).value(2, x[1]) * 0.75 * lf.basis(3).value(2, x[3]) / g;
    CHECK(lf.radiance(on) == Approx(expect).epsilon(1e-9));
}

TEST_CASE("cylinder: a partial basis takes the angle nearest its domain, and emission is unbiased", "[light_field][cylinder][emission]") {
    const LightField lf = cyl_field(false);
    const CylindricalRig& rig = lf.cylinders();
    // u = −0.1 (just before the seam) is the same line as u = 2πR − 0.1.
    const Ray r = rig.ray(-0.1, 0.0, -0.15, 0.0);
    const Ray same = rig.ray(rig.circumference_s() - 0.1, 0.0, rig.circumference_m() - 0.15, 0.0);
    CHECK(lf.radiance(r) != 0.0);
    CHECK(lf.radiance(r) == Approx(lf.radiance(same)).epsilon(1e-9));
    CHECK_THROWS_AS(lf.wall_irradiance(1.2, {0.0}, {0.0}), Error);  // planar only
    const EmissionSampler es(lf);
    Rng rng(9);
    const int N = 2'000'000;
    double sum = 0;
    for (int i = 0; i < N; ++i) {
        const Photon p = es.sample(rng);
        sum += p.power;
        if (i < 1000) {
            double x[4], g;
            REQUIRE(lf.crossing({p.origin, p.direction}, x, g));  // photons leave S towards M
        }
    }
    const double sigma = std::sqrt((es.abs_flux() * es.abs_flux() - es.flux() * es.flux()) / N);
    INFO("mean " << sum / N << " flux " << es.flux() << " abs " << es.abs_flux() << " sigma " << sigma);
    CHECK(es.flux() < 0.9 * es.abs_flux());  // negative coefficients present
    CHECK(std::fabs(sum / N - es.flux()) < 3 * sigma);
}
