// Only the effects a scene calls for: a mirror brings specular paths (a caustic on the
// wall); the same scene with the mirror made diffuse plans no specular paths. Both scenes
// are glTF files whose luminaire node names its light field.
#include <catch2/catch.hpp>
#include <string>

#include "nearfield/converter.h"
#include "nearfield/light_field.h"
#include "nearfield/renderer/camera_view.h"
#include "nearfield/renderer/direct_light.h"
#include "nearfield/renderer/photon_map.h"
#include "nearfield/simulator/luminaire.h"
#include "nearfield/simulator/planar_rig.h"
#include "support/converted.h"
#include "support/synthetic_field.h"

using namespace nearfield;

namespace {

// tests/data/scenes/mirror_wall.gltf (written by make_scenes.py there): a wall at 2 m and a
// 1.2 m mirror panel on the +x side of the beam, nearly parallel to the axis, that folds the
// light leaving at 8°…35° back across the axis onto the wall: a bright band there (a
// caustic) that direct light does not put there. mirror_wall_diffuse.gltf: the same panel
// made diffuse (metallic 0).
std::string scene_file(const char* name) {
    return std::string(NEARFIELD_SOURCE_DIR) + "/tests/data/scenes/" + name;
}

}  // namespace

TEST_CASE("scene: the luminaire node places the light field named in its extras",
          "[renderer][scene]") {
    const Scene s = load_gltf(scene_file("mirror_wall.gltf"));
    CHECK(s.has_luminaire);
    // Relative to the glTF file, as glTF URIs are.
    CHECK(s.luminaire_file == scene_file("lamp.nfl"));
    for (int i = 0; i < 16; ++i)
        CHECK(s.luminaire_to_world[std::size_t(i)] == (i % 5 == 0 ? 1.0 : 0.0));
    // The panel's material: metallic 1, roughness 0, baseColor 0.8 -> a mirror reflecting 0.8.
    auto panel = [](const Scene& sc) {
        for (const Surface& f : sc.surfaces)
            if (f.name.find("panel") != std::string::npos)
                return sc.materials.at(std::size_t(f.material));
        FAIL("no panel surface");
        return Material{};
    };
    CHECK(panel(s).mirror);
    CHECK(panel(s).albedo[0] == Approx(0.8).epsilon(1e-6));
    CHECK_FALSE(panel(load_gltf(scene_file("mirror_wall_diffuse.gltf"))).mirror);
}

TEST_CASE("plan: a mirror gives a caustic, made diffuse no specular paths",
          "[renderer][plan][caustic]") {
    const LightField lf = nearfield_test::converted(*make_disk(0.05, 1.0));

    const Scene with_mirror = load_gltf(scene_file("mirror_wall.gltf"));
    const RenderPlan p1 = analyse_scene(with_mirror, 100.0);
    CHECK(p1.specular);
    CHECK(p1.interreflection);  // the wall sees the panel
    const Scene diffuse = load_gltf(scene_file("mirror_wall_diffuse.gltf"));
    const RenderPlan p2 = analyse_scene(diffuse, 100.0);
    CHECK_FALSE(p2.specular);
    CHECK(p2.interreflection);  // made diffuse, the panel still sees the wall

    const std::uint64_t n = 2'000'000;
    PhotonStats s1, s2, s3;
    const auto r1 = trace_photons(lf, with_mirror, p1, n, 1, &s1);
    const auto r2 = trace_photons(lf, diffuse, p2, n, 1, &s2);
    // The caustic: the flux on the wall's strip −0.3 m < x < 0.1 m (where the folded light
    // lands) with the mirror against with the diffuse panel. The mirror sends 80% of what it
    // catches into that strip, the diffuse panel spreads it over its hemisphere.
    int wall = -1;
    for (std::size_t i = 0; i < with_mirror.surfaces.size(); ++i)
        if (with_mirror.surfaces[i].name.find("wall") != std::string::npos) wall = int(i);
    REQUIRE(wall >= 0);
    auto strip = [wall](const std::vector<PhotonRecord>& r) {
        double f = 0;
        for (const auto& p : r)
            if (p.surface == wall && p.x > -0.3f && p.x < 0.1f) f += p.power;
        return f;
    };
    const double caustic = strip(r1), spread = strip(r2);
    INFO("wall flux in the strip: with mirror " << caustic << " W, diffuse panel " << spread
                                                << " W");
    CHECK(caustic > 1.3 * spread);
    // Both account for the same light: emitted flux reaches the wall directly or via the panel.
    // Work: the rays traced (deterministic for the seed; the time is in bench_renderer).
    INFO("rays: mirror " << s1.rays << ", diffuse " << s2.rays);
    CHECK(s1.rays > n);
    // The specular effect alone: on the mirror scene, forcing specular paths off ends the
    // photons at the mirror — fewer rays, no caustic.
    RenderPlan off = p1;
    off.specular = false;
    const auto r3 = trace_photons(lf, with_mirror, off, n, 1, &s3);
    CHECK(s3.rays < s1.rays);
    CHECK(strip(r3) < 0.8 * caustic);
}

TEST_CASE("camera view: the photon map seen on the wall equals albedo * E / pi",
          "[renderer][view][threads]") {
    const LightField lf = nearfield_test::converted(*make_disk(0.05, 1.0));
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

TEST_CASE("caustic map: the light through the mirror, denser, the same flux",
          "[renderer][caustic]") {
    const LightField lf = nearfield_test::converted(*make_disk(0.05, 1.0));
    const Scene mirror = load_gltf(scene_file("mirror_wall.gltf"));
    int wall = -1;
    for (std::size_t i = 0; i < mirror.surfaces.size(); ++i)
        if (mirror.surfaces[i].name.find("wall") != std::string::npos) wall = int(i);
    REQUIRE(wall >= 0);
    auto strip = [wall](const std::vector<PhotonRecord>& r, std::size_t* count = nullptr) {
        double f = 0;
        std::size_t c = 0;
        for (const auto& p : r)
            if (p.surface == wall && p.x > -0.3f && p.x < 0.1f) f += p.power, ++c;
        if (count) *count = c;
        return f;
    };
    const std::uint64_t n = 1'000'000;
    RenderPlan one = analyse_scene(mirror, 100.0);  // the caustic in the global map
    REQUIRE(one.specular);
    RenderPlan two = one;
    two.caustic_photons = n;
    PhotonStats s1, s2, sc;
    const auto all = trace_photons(lf, mirror, one, n, 1, &s1);
    const auto global = trace_photons(lf, mirror, two, n, 1, &s2);
    const auto caustic = trace_caustic_photons(lf, mirror, two, 1, &sc);
    std::size_t n_all = 0, n_global = 0, n_caustic = 0;
    const double f_all = strip(all, &n_all), f_global = strip(global, &n_global),
                 f_caustic = strip(caustic, &n_caustic);
    WARN("strip flux: one map " << f_all << " W (" << n_all << " photons); global " << f_global
                                << " W (" << n_global << ") + caustic " << f_caustic << " W ("
                                << n_caustic << " photons of " << sc.stored << " stored)");
    // Only L S+ D paths are in the caustic map: every one of its photons lies on a diffuse
    // surface, and the global map lost exactly the caustic photons of the same stream.
    CHECK(sc.emitted == n);
    CHECK(sc.stored == caustic.size());
    CHECK(s2.stored < s1.stored);
    // Drawn only from coefficients that can reach the mirror, the caustic map holds more
    // than twice the L S+ D photons the one-map render had for the same photon count
    // (n_all − n_global of them in the strip; measured 2.27x: the panel catches the rays
    // leaving at 8°…35° on one side, a large part of this wide beam's coefficients).
    CHECK(double(n_caustic) > 2.0 * double(n_all - n_global));
    // The same light: the two maps together carry the one map's flux into the strip. Signed
    // photons: the strip's relative noise at 10^6 photons is ~1% (measured across seeds), so 3%.
    CHECK(f_global + f_caustic == Approx(f_all).epsilon(0.03));
    // Without specular paths there is no caustic map.
    RenderPlan none = two;
    none.specular = false;
    PhotonStats s0;
    CHECK(trace_caustic_photons(lf, mirror, none, 1, &s0).empty());
    CHECK(s0.emitted == 0);
}

TEST_CASE("photon tracing: the same seed gives the same photons, bit for bit, in the same order",
          "[renderer][hard][threads]") {
    // Chunks run on whichever thread is free; each chunk's photons go to its own list, joined
    // in chunk order, so scheduling cannot change the map (a first version collected them per
    // thread: the Cornell room's photon count changed between runs, 3249845 vs 3249851).
    const LightField lf = nearfield_test::converted(*make_disk(0.05, 1.0));
    const Scene scene = load_gltf(scene_file("mirror_wall.gltf"));
    RenderPlan plan = analyse_scene(scene, 100.0);
    plan.caustic_photons = 200'000;
    for (int run = 0; run < 2; ++run) {
        const auto a = trace_photons(lf, scene, plan, 300'000, 7),
                   b = trace_photons(lf, scene, plan, 300'000, 7);
        const auto ca = trace_caustic_photons(lf, scene, plan, 7),
                   cb = trace_caustic_photons(lf, scene, plan, 7);
        REQUIRE(a.size() == b.size());
        REQUIRE(ca.size() == cb.size());
        std::size_t differ = 0;
        for (std::size_t i = 0; i < a.size(); ++i)
            differ += a[i].x != b[i].x || a[i].y != b[i].y || a[i].z != b[i].z ||
                      a[i].power != b[i].power || a[i].surface != b[i].surface;
        for (std::size_t i = 0; i < ca.size(); ++i)
            differ += ca[i].x != cb[i].x || ca[i].power != cb[i].power;
        CHECK(differ == 0);
    }
    // Another seed, other photons.
    CHECK(trace_photons(lf, scene, plan, 300'000, 8).size() !=
          trace_photons(lf, scene, plan, 300'000, 7).size());
}

TEST_CASE("path-traced view: the wall seen by next-event estimation equals albedo * E / pi",
          "[renderer][view][path]") {
    // The camera at 0.5 m looks at the wall 1.2 m ahead; direct light only (the wall scene
    // has nothing to interreflect with). A non-negative file and the exact sampler on a
    // receiver parallel to S: every next-event sample is the exact irradiance there
    // (test_light_source.cpp), so a pixel is ρ/π times E averaged over its jittered
    // points — within 0.5% of E at its centre (E is smooth over a 1 cm pixel at 1.2 m).
    auto lf = std::make_shared<const LightField>(
        nearfield_test::synthetic_field(2, 7, 0.0, 1.0, 0.06, -0.18, -0.15));
    const Scene wall = wall_scene(1.2);
    LiSamplerSettings li;
    li.method = LiSampling::Exact;
    const LightSource light(lf, 0, LuminaireTransform::from_matrix(wall.luminaire_to_world), li);
    ViewCamera cam;
    cam.position = {0.0, 0.0, 0.5};
    cam.look_at = {0.0, 0.0, 1.2};
    cam.fov_deg = 20;
    cam.width = cam.height = 21;
    PathTraceSettings s;
    s.samples_per_pixel = 64;
    s.max_bounces = 0;
    PathTraceStats st;
    const auto img = path_trace_view(wall, light, {}, {}, cam, s, &st);
    const double e = lf->irradiance({0.0, 0.0, 1.2}, {0.0, 0.0, -1.0});
    REQUIRE(e > 0);
    const double centre = img[10 * 21 + 10];
    INFO("centre " << centre << ", rho E / pi " << e / M_PI << ", " << st.light_samples
                   << " light samples in " << st.seconds << " s");
    CHECK(centre == Approx(e / M_PI).epsilon(0.005));
    for (double v : img) CHECK(std::isfinite(v));
    CHECK(st.paths == 21u * 21u * 64u);
    // The image is a function of the seed, not of the thread count.
    s.threads = 1;
    CHECK(path_trace_view(wall, light, {}, {}, cam, s) == img);
    s.samples_per_pixel = 0;
    CHECK_THROWS_WITH(path_trace_view(wall, light, {}, {}, cam, s),
                      Catch::Contains("samples_per_pixel"));
}

TEST_CASE("direct light: each surface's flux by next-event estimation equals the photon map's",
          "[renderer][path][flux]") {
    // The wall and the diffuse panel of mirror_wall_diffuse.gltf lit by a non-negative file
    // (every photon carries the same power, so the photon map's direct flux is a count):
    // the photons that reached each surface straight from the lamp, against the next-event
    // estimate of the same flux (points uniform by area, LightSource::sample_li, Embree
    // shadow rays). The two share only the light field: photons are drawn from |L| over the
    // whole 4-D field (EmissionSampler), next-event samples from the light arriving at each
    // point. Tolerance: 2% (the bound) plus 3 combined standard errors.
    const Scene scene = load_gltf(scene_file("mirror_wall_diffuse.gltf"));
    const auto shared = std::make_shared<const LightField>(
        nearfield_test::synthetic_field(2, 7, 0.0, 1.0, 0.06, -0.18, -0.15));
    const LightField& lf = *shared;
    const RenderPlan plan = analyse_scene(scene, 100.0);
    const std::uint64_t n_photons = 2'000'000;
    const auto photons = trace_photons(lf, scene, plan, n_photons, 3);
    const auto by_photons = direct_photon_flux(scene, photons);
    const LightSource light(shared, 0, LuminaireTransform::from_matrix(scene.luminaire_to_world));
    // Uniform points, and points guided by another photon map's hits (seed 4: the guide
    // shares nothing with the photons compared against).
    const auto by_nee = direct_surface_flux(scene, light, 200'000, 5);
    const auto guide = trace_photons(lf, scene, plan, 300'000, 4);
    const auto guided = direct_surface_flux(scene, light, 50'000, 6, 0, &guide);
    REQUIRE(by_nee.size() == scene.surfaces.size());
    const double photon_power = lf.flux(0) / double(n_photons);
    int lit = 0;
    for (std::size_t s = 0; s < scene.surfaces.size(); ++s) {
        const double ph = by_photons[s], se_ph = photon_power * std::sqrt(ph / photon_power);
        INFO(scene.surfaces[s].name << ": photons " << ph << " W, next-event " << by_nee[s].flux
                                    << " ± " << by_nee[s].standard_error << " W");
        if (ph < 0.02 * lf.flux(0)) continue;  // a surface the lamp hardly reaches
        ++lit;
        const double se = std::hypot(se_ph, by_nee[s].standard_error);
        CHECK(std::fabs(by_nee[s].flux - ph) <= 0.02 * ph + 3 * se);
        CHECK(by_nee[s].standard_error < 0.01 * ph);  // the check can tell 2% apart
        INFO("guided: " << guided[s].flux << " ± " << guided[s].standard_error);
        CHECK(std::fabs(guided[s].flux - ph) <=
              0.02 * ph + 3 * std::hypot(se_ph, guided[s].standard_error));
        // A quarter of the points, no larger an error: the guide puts them where the light is.
        CHECK(guided[s].standard_error < by_nee[s].standard_error);
    }
    CHECK(lit == 2);  // the wall and the panel
    // Deterministic for a seed, whatever the thread count.
    const auto one = direct_surface_flux(scene, light, 20'000, 5, 1);
    const auto two = direct_surface_flux(scene, light, 20'000, 5, 2);
    for (std::size_t s = 0; s < one.size(); ++s) CHECK(one[s].flux == two[s].flux);
    CHECK_THROWS_WITH(direct_surface_flux(scene, light, 0), Catch::Contains("samples"));
    CHECK_THROWS_WITH(direct_surface_flux(scene, light, (std::uint64_t(1) << 32) + 1),
                      Catch::Contains("samples"));
}
