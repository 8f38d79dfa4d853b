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
                    if ((only_m >= 0 && m != only_m) || (only_k >= 0 && k != only_k) ||
                        (only_m >= 0 && (n != 2 || l != 2)))
                        continue;
                    c.data[c.index(m, n, k, l, 0, ns, 5)] =
                        float(0.3 + 0.6 * std::sin(0.7 * m + n) - 0.2 * std::cos(0.3 * k - l));
                }
    return LightField(std::move(file));
}

}  // namespace

TEST_CASE("cylinder: ray(u,v,s,t) crosses back at (u,v,s,t), across the seam too",
          "[geometry][cylinder]") {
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

TEST_CASE("cylinder: a basis function straddling the seam is whole and continuous",
          "[light_field][cylinder][hard]") {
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
    const double expect =
        L * 0.75 * lf.basis(1).value(2, x[1]) * 0.75 * lf.basis(3).value(2, x[3]) / g;
    CHECK(lf.radiance(on) == Approx(expect).epsilon(1e-9));
}

TEST_CASE("cylinder: a partial basis takes the angle nearest its domain, and emission is unbiased",
          "[light_field][cylinder][emission]") {
    const LightField lf = cyl_field(false);
    const CylindricalRig& rig = lf.cylinders();
    // u = −0.1 (just before the seam) is the same line as u = 2πR − 0.1.
    const Ray r = rig.ray(-0.1, 0.0, -0.15, 0.0);
    const Ray same = rig.ray(rig.circumference_s() - 0.1, 0.0, rig.circumference_m() - 0.15, 0.0);
    CHECK(lf.radiance(r) != 0.0);
    CHECK(lf.radiance(r) == Approx(lf.radiance(same)).epsilon(1e-9));
    // The wall quadrature works on a partial basis too (its S nodes cover only the domain).
    CHECK(std::isfinite(lf.wall_irradiance(1.2, {0.0}, {0.0})[0]));
    CHECK_THROWS_AS(lf.wall_irradiance(-1.0, {0.0}, {0.0}), InvalidArgument);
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
    INFO("mean " << sum / N << " flux " << es.flux() << " abs " << es.abs_flux() << " sigma "
                 << sigma);
    CHECK(es.flux() < 0.9 * es.abs_flux());  // negative coefficients present
    CHECK(std::fabs(sum / N - es.flux()) < 3 * sigma);
}

TEST_CASE("cylinder: wall irradiance and intensity by S quadrature equal brute-force integrals",
          "[light_field][cylinder][quadrature]") {
    // One basis function on each cylinder, straddling the seam (m = 0, k = 0 at φ = 0,
    // which faces +z): its light leaves the front of the cylinders towards a wall at z = D.
    const LightField lf = cyl_field(true, 0, 0);
    const double D = 2.5;
    const std::vector<double> xs = {-0.05, 0.0, 0.08}, ys = {0.0, 0.03};
    const auto w = lf.wall_irradiance(D, xs, ys);
    double peak = 0;
    for (double e : w) peak = std::max(peak, std::fabs(e));
    REQUIRE(peak > 0);
    for (std::size_t iy = 0; iy < ys.size(); ++iy)
        for (std::size_t ix = 0; ix < xs.size(); ++ix) {
            // Independent of the S nodes: integrate over the directions from the wall point,
            // parametrised by where the line crosses the plane z = 0 (through the axis):
            // E = ∫ L D² / r⁴ dA. The light occupies |x| < 0.3 m, |y| < 0.4 m there.
            const Vec3 x{xs[ix], ys[iy], D};
            const int n = 500;
            const double ax = 0.7, ay = 0.45, dx = 2 * ax / n, dy = 2 * ay / n;
            double sum = 0;
            for (int i = 0; i < n; ++i)
                for (int j = 0; j < n; ++j) {
                    const Vec3 q{-ax + (i + 0.5) * dx, -ay + (j + 0.5) * dy, 0.0};
                    const Vec3 d = x - q;
                    const double r2 = dot(d, d);
                    sum += lf.radiance_through(x, d) * D * D / (r2 * r2) * dx * dy;
                }
            INFO("x " << xs[ix] << " y " << ys[iy] << ": quadrature " << w[iy * xs.size() + ix]
                      << ", brute force " << sum);
            // Midpoint rule on 500² cells of a C¹ integrand, Gauss on S: both ~1e-4 of the
            // peak; tolerance 1e-3 of the peak.
            CHECK(w[iy * xs.size() + ix] == Approx(sum).margin(1e-3 * peak));
        }
    // Intensity: the projected-area integral over a plane ⟂ ω of the radiance along ω.
    for (const Vec3 dir : {Vec3{0, 0, 1}, Vec3{0.1, 0.02, 1}, Vec3{-0.15, -0.05, 1}}) {
        const Vec3 wdir = normalize(dir);
        const Vec3 e1 = normalize(Vec3{wdir.z, 0, -wdir.x});
        const Vec3 e2{wdir.y * e1.z - wdir.z * e1.y, wdir.z * e1.x - wdir.x * e1.z,
                      wdir.x * e1.y - wdir.y * e1.x};
        const int n = 500;
        const double a = 1.05, da = 2 * a / n;
        double sum = 0;
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) {
                const Vec3 q = ((i + 0.5) * da - a) * e1 + ((j + 0.5) * da - a) * e2;
                sum += lf.radiance_through(q, wdir) * da * da;
            }
        INFO("direction " << dir.x << ", " << dir.y << ", " << dir.z);
        CHECK(lf.intensity(dir) == Approx(sum).epsilon(2e-3));
        CHECK(lf.intensity(dir) > 0);
    }
    // The far-field wall is I cos θ / r² pixel by pixel, as for planar files.
    const auto f = lf.far_field_wall(D, xs, ys);
    const Vec3 p{xs[2], ys[1], D};
    CHECK(f[1 * xs.size() + 2] ==
          Approx(lf.intensity(p) * (D / length(p)) / dot(p, p)).epsilon(1e-12));
}

TEST_CASE("cylinder: the luminance image sees the light leaving the cylinders",
          "[light_field][cylinder]") {
    const LightField lf = cyl_field(true, 0, 0);
    // A camera on the +z side looking at the axis: the centre pixel's line passes through
    // the basis functions' overlap near φ = 0; radiance_through must equal the radiance of
    // the same line given with its origin inside the cylinders.
    const Vec3 cam{0.0, 0.0, 3.0}, d{0.0, 0.0, 1.0};
    const double seen = lf.radiance_through(cam, d);
    CHECK(seen == Approx(lf.radiance({{0.0, 0.0, 0.0}, d})).epsilon(1e-12));
    CHECK(seen != 0.0);
    // The line through the camera that misses M carries nothing.
    CHECK(lf.radiance_through({3.0, 0.0, 3.0}, {0, 0, 1}) == 0.0);
}
