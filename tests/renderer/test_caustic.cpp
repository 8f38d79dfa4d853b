// Only the effects a scene calls for: a mirror brings specular paths (a caustic on the
// wall); the same scene with the mirror made diffuse plans no specular paths.
#include <catch2/catch.hpp>

#include <chrono>
#include <string>

#include "nearfield/converter.h"
#include "nearfield/light_field.h"
#include "nearfield/renderer/camera_view.h"
#include "nearfield/renderer/photon_map.h"
#include "nearfield/simulator/luminaire.h"
#include "nearfield/simulator/planar_rig.h"
#include "support/converted.h"

using namespace nearfield;

namespace {

// The wall at 2 m and, off to the side, a mirror tilted to send part of the beam back onto
// the wall: the photons it reflects form a bright patch (a caustic) that the direct light
// does not put there.
Scene mirror_scene() {
    Scene s = wall_scene(2.0);
    Material mirror;
    mirror.name = "mirror";
    mirror.mirror = true;
    s.materials.push_back(mirror);
    s.surfaces.push_back({"mirror", 1});
    // A 40 cm tall, nearly vertical mirror at x ≈ 0.45 m (22° off axis, inside the measured
    // cone), normal (−0.988, 0, −0.153): light from the origin hitting it at z = 1.1 m is
    // sent to x ≈ −0.3 m on the wall.
    const Vec3 a{0.481, -0.2, 0.9}, b{0.419, -0.2, 1.3}, c{0.419, 0.2, 1.3}, d{0.481, 0.2, 0.9};
    s.triangles.push_back({a, b, c, 1, 1});
    s.triangles.push_back({a, c, d, 1, 1});
    return s;
}

}  // namespace

TEST_CASE("plan: a mirror gives a caustic; made diffuse, no specular paths and a faster render", "[renderer][plan][caustic]") {
    const LightField lf = nearfield_test::converted(*make_disk(0.05, 1.0), "caustic-disk");

    Scene with_mirror = mirror_scene();
    const RenderPlan p1 = analyse_scene(with_mirror, 100.0);
    CHECK(p1.specular);
    CHECK(p1.interreflection);  // the mirror and the wall face each other
    Scene diffuse = with_mirror;
    diffuse.materials[1].mirror = false;
    RenderPlan p2 = analyse_scene(diffuse, 100.0);
    CHECK_FALSE(p2.specular);
    // Compare the specular effect alone: no diffuse bounces in either render.
    RenderPlan q1 = p1, q2 = p2;
    q1.interreflection = q2.interreflection = false;

    const std::uint64_t n = 4'000'000;
    PhotonStats s1, s2;
    auto t0 = std::chrono::steady_clock::now();
    const auto r1 = trace_photons(lf, with_mirror, q1, n, 1, &s1);
    const double t1 = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    t0 = std::chrono::steady_clock::now();
    const auto r2 = trace_photons(lf, diffuse, q2, n, 1, &s2);
    const double t2 = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    WARN("with mirror (specular paths): " << t1 << " s; mirror diffuse (no specular paths): " << t2 << " s");
    // The caustic: flux the mirror reflects onto the left half of the wall (x < 0), on top of
    // what the direct light puts there.
    double wall_mirror = 0, wall_diffuse = 0;
    for (const auto& p : r1)
        if (p.surface == 0 && p.x < 0) wall_mirror += p.power;
    for (const auto& p : r2)
        if (p.surface == 0 && p.x < 0) wall_diffuse += p.power;
    INFO("wall flux at x < 0: with mirror " << wall_mirror << ", diffuse " << wall_diffuse);
    CHECK(wall_mirror > 1.02 * wall_diffuse);
    // Without specular paths the mirror's photons end there: fewer bounces to trace.
    CHECK(t2 <= t1 * 1.2);
}

TEST_CASE("camera view: the photon map seen on the wall equals albedo * E / pi", "[renderer][view]") {
    const LightField lf = nearfield_test::converted(*make_disk(0.05, 1.0), "view-disk");
    const Scene wall = wall_scene(1.2);
    const auto rec = trace_photons(lf, wall, analyse_scene(wall, 100.0), 4'000'000, 1);
    ViewCamera cam;
    cam.position = {0.0, 0.0, 0.5};
    cam.look_at = {0.0, 0.0, 1.2};
    cam.fov_deg = 20;
    cam.width = cam.height = 21;
    const auto img = render_view(wall, rec, cam, 4000);
    // The centre pixel looks at (0, 0, 1.2): radiance = ρ E / π with ρ = 1 and E the exact
    // wall irradiance there. k = 4000 signed photons: ~5% noise, so 15%.
    const double e = lf.wall_irradiance(1.2, {0.0}, {0.0})[0];
    CHECK(img[10 * 21 + 10] == Approx(e / M_PI).epsilon(0.15));
    // Every pixel sees the lit wall.
    for (double v : img) CHECK(v > 0);
}
