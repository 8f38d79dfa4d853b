// Tests for the virtual rig: luminaires against closed forms, images against quadrature.
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <string>

#include "nearfield/bspline.h"
#include "nearfield/converter.h"
#include "nearfield/error.h"
#include "nearfield/light_field.h"
#include "nearfield/manifest.h"
#include "nearfield/simulator/ground_truth.h"
#include "nearfield/simulator/luminaire.h"
#include "nearfield/simulator/planar_rig.h"
#include "nearfield/simulator/rig_knobs.h"
#include "support/rig_image.h"

using namespace nearfield;

TEST_CASE("disk: direct ground truth matches the closed form of docs/DESIGN.md §6", "[simulator]") {
    const auto disk = make_disk(0.05, 1.0);
    for (double D : {0.3, 1.2, 3.0})
        for (double rho : {0.0, 0.02, 0.1, 0.5, 1.3}) {
            const double e = disk->wall_irradiance({rho * 0.6, rho * 0.8, D});
            // Polar Gauss-Legendre 48x96 of a smooth integrand: 1e-9 relative.
            CHECK(e == Approx(disk_irradiance_closed_form(0.05, 1.0, D, rho)).epsilon(1e-9));
        }
    // Flux π r² π L.
    CHECK(disk->flux() == Approx(M_PI * M_PI * 0.0025).epsilon(1e-15));
}

TEST_CASE("point: E = I cos(theta) / d^2", "[simulator]") {
    const auto p = make_point(2.5);
    CHECK(p->wall_irradiance({0, 0, 2}) == Approx(2.5 / 4).epsilon(1e-15));
    CHECK(p->wall_irradiance({1, 1, 1}) == Approx(2.5 * (1 / std::sqrt(3.0)) / 3).epsilon(1e-14));
    CHECK(p->flux() == Approx(4 * M_PI * 2.5).epsilon(1e-15));
}

TEST_CASE("rig: simulated disk images agree with irradiance through the filter by quadrature",
          "[simulator][rig]") {
    const auto disk = make_disk(0.05, 1.0);
    PlanarRigSettings s = planar_preset("small", *disk);
    s.rays = 20'000'000;
    s.slide_range = 0;  // ideal slide: the quadrature below has no floor
    const std::string dir = std::string(NEARFIELD_BINARY_DIR) + "/rig-disk";
    const auto rep = simulate_planar(*disk, s, dir);
    REQUIRE(rep.images == s.grid[0] * s.grid[1]);
    const Manifest man = read_manifest(dir + "/manifest.json");
    // Filter position in the middle, blocks of 8x8 pixels around three screen points.
    const int m = s.grid[0] / 2, n = s.grid[1] / 2;
    const nearfield_test::RigImage ri = nearfield_test::read_rig_image(dir, m, n);
    const int W = ri.width, H = ri.height;
    const std::vector<float>& img = ri.pixels;
    const UniformBSpline fu(2, s.filter_spacing_m, man.filter_origin_m[0], std::size_t(s.grid[0]));
    const UniformBSpline fv(2, s.filter_spacing_m, man.filter_origin_m[1], std::size_t(s.grid[1]));
    const double dx = 1.2 / W, dy = 1.0 / H;
    for (auto [px, py] :
         {std::pair{112, 92}, std::pair{140, 70}, std::pair{90, 110}, std::pair{128, 84}}) {
        // Measured: mean over a 16x16 block. Expected: E'(P) = ∫ L·g·Φ_m(u)Φ_n(v) du dv with
        // L = 1 where the line from P through Q meets the disk, on a 300² grid over the
        // filter support, at the block's 4x4 sub-points.
        double meas = 0;
        for (int y = py; y < py + 16; ++y)
            for (int x = px; x < px + 16; ++x)
                meas += img[std::size_t(y) * std::size_t(W) + std::size_t(x)] / 256.0;
        double quad = 0;
        const auto su = fu.support(m), sv = fv.support(n);
        const int g = 300;
        for (int a = 0; a < 4; ++a)
            for (int b = 0; b < 4; ++b) {
                const Vec3 P{-0.6 + (px + 4 * a + 2) * dx, 0.5 - (py + 4 * b + 2) * dy, 1.05};
                double e = 0;
                for (int i = 0; i < g; ++i)
                    for (int j = 0; j < g; ++j) {
                        const double u = su.lo + (i + 0.5) * (su.hi - su.lo) / g,
                                     v = sv.lo + (j + 0.5) * (sv.hi - sv.lo) / g;
                        const Vec3 d = P - Vec3{u, v, 0.3};
                        const double t = -0.3 / d.z;  // back to z = 0
                        const double hx = u + t * d.x, hy = v + t * d.y;
                        if (hx * hx + hy * hy > 0.0025) continue;
                        const double r2 = dot(d, d), c = d.z / std::sqrt(r2);
                        e += c * c / r2 * fu.value(m, u) * fv.value(n, v);
                    }
                quad += e * (su.hi - su.lo) * (sv.hi - sv.lo) / (g * g) / 16.0;
            }
        // Monte Carlo error of the block: with transmittances T_i ≤ 1 the relative standard
        // deviation is sqrt(ΣT²)/ΣT ≤ 1/sqrt(ΣT), ΣT = 256·mean/(power per ray per pixel area)
        // (quasi-random rays do better still). Tolerance: 3σ plus 0.5% for the quadrature's
        // midpoint rule across the disk's sharp edge.
        const double per_ray = disk->flux() / double(s.rays) / (dx * dy);
        const double sigma = 1.0 / std::sqrt(256.0 * meas / per_ray);
        INFO("block at " << px << "," << py << ": measured " << meas << ", quadrature " << quad
                         << ", sigma " << sigma);
        CHECK(quad > 0.0);
        CHECK(meas == Approx(quad).epsilon(3 * sigma + 0.005));
    }
}

TEST_CASE("rig: simulated point-source images equal I * slide * cos / r^2", "[simulator][rig]") {
    // An isotropic point at the origin: the ray to screen point P = (X, Y, z_M) crosses S at
    // (X, Y)·z_S/z_M, so E(P) = I·Φ_m(u)Φ_n(v)·cos θ / |P|² with an ideal slide.
    const auto point = make_point(1.0);
    PlanarRigSettings s = planar_preset("small", *point);
    s.rays = 20'000'000;
    s.slide_range = 0;
    const std::string dir = std::string(NEARFIELD_BINARY_DIR) + "/rig-point";
    simulate_planar(*point, s, dir);
    const Manifest man = read_manifest(dir + "/manifest.json");
    const int m = s.grid[0] / 2 + 1, n = s.grid[1] / 2 - 1;
    const nearfield_test::RigImage ri = nearfield_test::read_rig_image(dir, m, n);
    const int W = ri.width, H = ri.height;
    const std::vector<float>& img = ri.pixels;
    const UniformBSpline fu(2, s.filter_spacing_m, man.filter_origin_m[0], std::size_t(s.grid[0]));
    const UniformBSpline fv(2, s.filter_spacing_m, man.filter_origin_m[1], std::size_t(s.grid[1]));
    const double dx = s.screen_size_m[0] / W, dy = s.screen_size_m[1] / H,
                 k = s.filter_z_m / s.screen_z_m;
    int checked = 0;
    // Blocks of 8x8 pixels across the slide's footprint on the screen.
    for (int bx = 0; bx + 8 <= W; bx += 8)
        for (int by = 0; by + 8 <= H; by += 8) {
            double meas = 0, want = 0;
            for (int y = by; y < by + 8; ++y)
                for (int x = bx; x < bx + 8; ++x) {
                    meas += img[std::size_t(y) * std::size_t(W) + std::size_t(x)];
                    const double X = -0.5 * s.screen_size_m[0] + (x + 0.5) * dx,
                                 Y = 0.5 * s.screen_size_m[1] - (y + 0.5) * dy;
                    const double r2 = X * X + Y * Y + s.screen_z_m * s.screen_z_m;
                    want += fu.value(m, k * X) * fv.value(n, k * Y) *
                            (s.screen_z_m / std::sqrt(r2)) / r2;
                }
            if (want < 0.3 * 64 * 0.75 * 0.75 / (s.screen_z_m * s.screen_z_m))
                continue;  // the slide's bright part only
            INFO("block " << bx << ", " << by << ": simulated " << meas / 64 << ", formula "
                          << want / 64);
            // ~10^4 quasi-random rays per block: 1%; the formula at pixel centres against
            // pixel means: < 0.1%. Tolerance 2%.
            CHECK(meas == Approx(want).epsilon(0.02));
            ++checked;
        }
    CHECK(checked >= 10);
}

TEST_CASE("headlight: its angular pattern changes between 120 and 300 cm (the near-field effect)",
          "[simulator][headlight]") {
    const auto hl = make_headlight(10.0);
    // Two independent traced estimates at 120 cm measure the noise floor of the comparison.
    auto a = ground_truth_walls(*hl, {1.2, 3.0}, 121, 30.0, 8'000'000, 1);
    auto b = ground_truth_walls(*hl, {1.2}, 121, 30.0, 8'000'000, 2);
    // Angular pattern E·D²: identical at every distance for a far-field source.
    for (auto* w : {&a[0], &a[1], &b[0]})
        for (double& v : w->values) v *= w->distance_m * w->distance_m;
    WallMap far = a[1];
    far.distance_m = 1.2;
    const WallError effect = compare_walls(a[0], far, 30.0);
    const WallError noise = compare_walls(b[0], a[0], 30.0);
    WARN("near-field effect: RMS " << 100 * effect.rms_rel_peak << "%, max "
                                   << 100 * effect.max_rel_peak << "% of peak; noise floor RMS "
                                   << 100 * noise.rms_rel_peak << "%, max "
                                   << 100 * noise.max_rel_peak << "%");
    // The cut-off moves: the difference is well above the estimate's own noise.
    CHECK(effect.max_rel_peak > 0.15);
    CHECK(effect.rms_rel_peak > 3 * noise.rms_rel_peak);
    // The beam leaves below the horizon: on a wall the mirror's 16 cm aperture smears it
    // up by a few cm (itself a near-field effect), so this is checked on the rays' angles.
    Rng rng(5);
    int leaving = 0, above3 = 0, below = 0;
    for (int i = 0; i < 400000; ++i) {
        Ray r;
        if (!hl->emit(rng, r)) continue;
        ++leaving;
        const double ty = r.direction.y / r.direction.z;
        above3 += ty > std::tan(3.0 * M_PI / 180.0);
        below += ty < 0;
    }
    INFO("rays leaving " << leaving << ", more than 3 deg up " << above3 << ", below the horizon "
                         << below);
    CHECK(double(above3) < 0.01 * leaving);
    CHECK(double(below) > 0.85 * leaving);
    // The mirror and the shield pass a real share of the filament's flux (a real lamp ~40%).
    CHECK(double(leaving) > 0.2 * 400000);
}

TEST_CASE("headlight: invalid flux is rejected", "[simulator][headlight]") {
    CHECK_THROWS_AS(make_headlight(0.0), InvalidArgument);
    CHECK_THROWS_AS(make_headlight(NAN), InvalidArgument);
}

TEST_CASE("rig: camera noise and exposure bracketing are unbiased with the expected shot noise",
          "[simulator][rig][noise]") {
    const auto disk = make_disk(0.05, 1.0);
    PlanarRigSettings s = planar_preset("small", *disk);
    s.rays = 5'000'000;
    const std::string clean = std::string(NEARFIELD_BINARY_DIR) + "/rig-clean",
                      noisy = std::string(NEARFIELD_BINARY_DIR) + "/rig-noisy";
    simulate_planar(*disk, s, clean);
    s.camera_noise = true;
    simulate_planar(*disk, s, noisy);
    auto load = [](const std::string& p) {
        auto in = OIIO::ImageInput::open(p);
        std::vector<float> v(std::size_t(in->spec().width) * std::size_t(in->spec().height));
        in->read_image(0, 0, 0, 1, OIIO::TypeDesc::FLOAT, v.data());
        return v;
    };
    const std::string img =
        "/img_" + std::to_string(s.grid[0] / 2) + "_" + std::to_string(s.grid[1] / 2) + ".exr";
    const auto a = load(clean + img), b = load(noisy + img);
    double peak = 0;
    for (float v : a) peak = std::max(peak, double(v));
    // Bright pixels (> 30% of this image's peak): signal ≥ 0.3·4·full well·(peak/global
    // peak) electrons in the longest unsaturated exposure; relative shot noise ~1/sqrt(N).
    double sa = 0, sb = 0, sq = 0;
    int n = 0, negative = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        if (b[i] < 0) ++negative;
        if (a[i] < 0.3 * peak) continue;
        sa += a[i];
        sb += b[i];
        sq += (b[i] - a[i]) * (b[i] - a[i]) / (double(a[i]) * a[i]);
        ++n;
    }
    REQUIRE(n > 100);
    const double rel_rms = std::sqrt(sq / n);
    INFO("bright pixels " << n << ": mean ratio " << sb / sa << ", relative RMS noise " << rel_rms
                          << ", negative pixels " << negative);
    CHECK(sb / sa == Approx(1.0).epsilon(3 * rel_rms / std::sqrt(double(n)) + 1e-4));  // unbiased
    // At most a few electrons' worth of 1/sqrt(20000·4·0.3/16) ≈ 5% between exposures;
    // at least the shot noise of a full well, 1/sqrt(20000) = 0.7%.
    CHECK(rel_rms > 0.007);
    CHECK(rel_rms < 0.05);
    CHECK(negative > 0);  // read noise in the dark: kept, never clamped
}

TEST_CASE("rig: the same seed and thread count give the same acquisition, bit for bit",
          "[simulator][rig][hard][threads]") {
    // Per-thread image sums see their chunks by a fixed stride, in order (float addition is
    // not associative: with chunks handed out first come, first served the last bits of the
    // images, and so the coefficients, changed between runs).
    const auto disk = make_disk(0.05, 1.0);
    PlanarRigSettings s = planar_preset("small", *disk);
    s.rays = 4'000'000;
    s.threads = 2;
    const std::string a = std::string(NEARFIELD_BINARY_DIR) + "/det-a",
                      b = std::string(NEARFIELD_BINARY_DIR) + "/det-b";
    simulate_planar(*disk, s, a);
    simulate_planar(*disk, s, b);
    convert_acquisition(a + "/manifest.json", a + "/lf.nfl");
    convert_acquisition(b + "/manifest.json", b + "/lf.nfl");
    const LightField la = LightField::load(a + "/lf.nfl"), lb = LightField::load(b + "/lf.nfl");
    const std::size_t n =
        la.basis(0).count() * la.basis(1).count() * la.basis(2).count() * la.basis(3).count();
    REQUIRE(n ==
            lb.basis(0).count() * lb.basis(1).count() * lb.basis(2).count() * lb.basis(3).count());
    std::size_t differ = 0;
    for (std::size_t i = 0; i < n; ++i)
        differ += la.coefficient_data()[i] != lb.coefficient_data()[i];
    CHECK(differ == 0);
}

TEST_CASE(
    "rig knobs: unset knobs keep the preset, geometry re-sizes the grid, each rig refuses "
    "the other's knobs by name",
    "[simulator][rig_knobs]") {
    const auto lum = make_point(1.0);
    RigKnobs k;
    const PlanarRigSettings preset = planar_preset("small", *lum);
    const PlanarRigSettings same = planar_settings(k, *lum);
    CHECK(same.filter_z_m == preset.filter_z_m);
    CHECK(same.grid == preset.grid);
    CHECK(same.rays == preset.rays);
    // The far-field rig of the CLI's test: 6 positions of footprint + 2 x 6 of margin.
    k.filter_distance_m = 0.05;
    k.filter_spacing_m = 0.015;
    k.margin = 6;
    const PlanarRigSettings far = planar_settings(k, *lum);
    CHECK(far.grid == std::array<int, 2>{{18, 18}});
    k.screen_pixels = std::array<int, 2>{{0, 10}};
    CHECK_THROWS_WITH(planar_settings(k, *lum), Catch::Contains("screen_pixels"));
    k.screen_pixels.reset();
    k.projection = "exact";
    CHECK_THROWS_WITH(planar_settings(k, *lum),
                      Catch::Contains("projection") && Catch::Contains("cylindrical rig"));
    RigKnobs c;
    c.rig = "cylindrical";
    c.margin = 1;  // the cylindrical rig takes a margin
    CHECK_NOTHROW(cylindrical_settings(c, *lum));
    c.degree = 3;
    CHECK_THROWS_WITH(cylindrical_settings(c, *lum),
                      Catch::Contains("degree") && Catch::Contains("planar rig"));
    RigKnobs bad;
    bad.rig = "spherical";
    CHECK_THROWS_WITH(simulate_rig(*lum, bad, "/nonexistent"), Catch::Contains("'spherical'"));
}

TEST_CASE("rig knobs: a length that is not finite > 0 is refused by name (the Python sweep)",
          "[simulator][rig_knobs][hostile]") {
    // A NaN slide range was written into the manifest as `nan`, which the converter's JSON
    // reader could not read back; a NaN screen spacing was accepted.
    const auto lum = make_point(1.0);
    RigKnobs k;
    k.slide_range = NAN;
    CHECK_THROWS_WITH(planar_settings(k, *lum),
                      "field 'slide_range': invalid argument: expected a finite length > 0 m, "
                      "found nan");
    k.slide_range.reset();
    k.screen_spacing_m = INFINITY;
    CHECK_THROWS_WITH(planar_settings(k, *lum),
                      Catch::Contains("field 'screen_spacing'") && Catch::Contains("found inf"));
    k.screen_spacing_m.reset();
    k.screen_size_m = std::array<double, 2>{{INFINITY, 0.5}};
    CHECK_THROWS_WITH(planar_settings(k, *lum), Catch::Contains("field 'screen_size'"));
    RigKnobs c;
    c.rig = "cylindrical";
    c.slide_range = -1.0;
    CHECK_THROWS_WITH(cylindrical_settings(c, *lum), Catch::Contains("found -1"));
}

TEST_CASE("disk: the closed form refuses what is not a disk and is finite at any scale",
          "[simulator][hostile]") {
    // A radius or distance of 1e300 m gave NaN (the squares overflowed), a NaN anything NaN.
    CHECK_THROWS_WITH(disk_irradiance_closed_form(NAN, 1.0, 1.2, 0.0),
                      "field 'disk radius': invalid argument: expected a finite value > 0 m, "
                      "found nan");
    CHECK_THROWS_WITH(disk_irradiance_closed_form(0.05, INFINITY, 1.2, 0.0),
                      Catch::Contains("field 'radiance'"));
    CHECK_THROWS_WITH(disk_irradiance_closed_form(0.05, 1.0, 0.0, 0.0),
                      Catch::Contains("field 'distance'"));
    CHECK_THROWS_WITH(disk_irradiance_closed_form(0.05, 1.0, 1.2, -INFINITY),
                      Catch::Contains("field 'rho'"));
    // Scaled by a power of two: the same value to the last bit at ordinary sizes.
    const double e = disk_irradiance_closed_form(0.05, 1.0, 1.2, 0.1);
    CHECK(disk_irradiance_closed_form(0.05 * 0x1p600, 1.0, 1.2 * 0x1p600, 0.1 * 0x1p600) == e);
    // An infinite disk right in front (E = πL), and one seen from infinitely far (E = 0).
    CHECK(disk_irradiance_closed_form(1e300, 1.0, 1.2, 0.0) == Approx(M_PI));
    CHECK(disk_irradiance_closed_form(0.05, 1.0, 1e300, 0.0) == 0.0);
}

namespace {

// The irradiance a camera's view carries onto the plane facing the view at the camera:
// E = Σ L Ω cos θ over the pixels, Ω cos θ = (pixel area in the tangent plane) · cos⁴ θ.
double irradiance_of_view(const nearfield::LuminanceImage& img,
                          const nearfield::PinholeCamera& cam) {
    const double th = std::tan(cam.fov_deg * M_PI / 360.0);
    const double dx = 2 * th / img.width, dy = 2 * th * img.height / img.width / img.height;
    double e = 0;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            const double sx = (x + 0.5) * dx - th,
                         sy = th * img.height / img.width - (y + 0.5) * dy;
            const double c2 = 1 / (1 + sx * sx + sy * sy);
            e += img.values[std::size_t(y) * std::size_t(img.width) + std::size_t(x)] * dx * dy *
                 c2 * c2;
        }
    return e;
}

}  // namespace

TEST_CASE("ground truth view: the lamp a camera sees carries the irradiance traced forward",
          "[simulator]") {
    using namespace nearfield;
    // The disk seen face on from (x, y, D): radiance L inside its image, and Σ L Ω cos θ the
    // closed form's irradiance there (the image's geometry, supersampled edges: 0.3%).
    const auto disk = make_disk(0.05, 2.0);
    PinholeCamera cam;
    cam.position = {0.03, -0.02, 1.2};
    cam.look_at = {0.03, -0.02, 0.0};
    cam.fov_deg = 8;
    cam.width = cam.height = 160;
    const LuminanceImage v = ground_truth_view(*disk, cam);
    CHECK(*std::max_element(v.values.begin(), v.values.end()) == Approx(2.0));
    CHECK(
        irradiance_of_view(v, cam) ==
        Approx(disk_irradiance_closed_form(0.05, 2.0, 1.2, std::hypot(0.03, 0.02))).epsilon(0.003));
    // The headlight: traced back through its mirror to the filament, against its own rays
    // traced forward onto a 2 cm patch of the wall z = 3 m at the camera (2·10⁴ of 10⁷ rays
    // land there: 0.7% noise, so 3% is 4σ; the view is averaged over 3 x 3 points of the same
    // patch). Measured: 53.09 against 52.97 W/m² (4·10⁷ rays).
    const auto lamp = make_headlight(10.0);
    cam.fov_deg = 6;
    cam.width = cam.height = 96;
    const double x0 = 0.05, y0 = -0.03, h = 0.01, d = 3.0;
    double back = 0;
    for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 3; ++i) {
            cam.position = {x0 + (i - 1) * 2 * h / 3, y0 + (j - 1) * 2 * h / 3, d};
            cam.look_at = {cam.position.x, cam.position.y, 0.0};
            back += irradiance_of_view(ground_truth_view(*lamp, cam), cam) / 9;
        }
    WallMap patch = make_wall(d, 30.0, 2);
    patch.nx = patch.ny = 1;
    patch.extent_m = {x0 - h, y0 - h, x0 + h, y0 + h};
    patch.values.assign(1, 0.0);
    const double forward = ground_truth_on_walls(*lamp, {patch}, 10'000'000, 3)[0].values[0];
    INFO("backward " << back << " W/m², forward " << forward << " W/m²");
    REQUIRE(forward > 0);
    CHECK(back == Approx(forward).epsilon(0.03));
    CHECK_THROWS_WITH(ground_truth_view(*make_point(1.0), cam), Catch::Contains("no geometry"));
}
