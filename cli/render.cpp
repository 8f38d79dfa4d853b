// render (walls, or a glTF scene) and luminance: what the light field lights, and what a
// camera sees of it.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "arguments.h"
#include "commands.h"
#include "common.h"
#include "nearfield/camera.h"
#include "nearfield/far_field.h"
#include "nearfield/light_field.h"
#include "nearfield/luminance_image.h"
#include "nearfield/output_file.h"
#include "nearfield/renderer/camera_view.h"
#include "nearfield/renderer/direct_light.h"
#include "nearfield/renderer/photon_map.h"
#include "nearfield/renderer/scene.h"
#include "nearfield/renderer/wall_render.h"
#include "nearfield/transform.h"
#include "nearfield/wall_image.h"
#include "nearfield/wall_map.h"

namespace nearfield::cli {

namespace {

// The command's own defaults for a scene (no library struct holds them): the photons it is
// traced with. A wall's are WallRenderSettings' (wall_render.h).
constexpr double kScenePhotons = 2e7;
constexpr int kViewK = 200;  // render_view's default kernel (camera_view.h)

std::vector<double> as_vector(const nearfield::Vec3& v) { return {v.x, v.y, v.z}; }
nearfield::Vec3 as_vec3(const std::vector<double>& v) { return {v[0], v[1], v[2]}; }

struct RenderArgs {
    std::string file, out, json, method = "photons";
    std::vector<double> distances;
    WallArgs wall;  // wall.pixels: the camera's too
    std::optional<std::uint64_t> photons, caustic_photons;
    std::optional<int> k, k_caustic;
    std::uint64_t seed = 1;
    bool far_field = false, near_field = false, positive = false, no_difference = false;
    double far_tolerance = 0.01, within_deg = 30;
    std::string compare_to;
    CompareArgs compare;
    // --scene and its camera
    std::string scene, interreflection, specular;  // on/off; empty: the plan's choice
    double unit_scale = 1.0;                       // load_gltf's default (scene.h)
    std::vector<double> luminaire_at, luminaire_aim{0, 0, 1};
    std::vector<double> camera, look_at = as_vector(nearfield::ViewCamera{}.look_at);
    double fov_deg = nearfield::ViewCamera{}.fov_deg;
    std::string view = "path";  // path (path_trace_view) or photons (render_view)
    int spp = nearfield::PathTraceSettings{}.samples_per_pixel;
    std::uint64_t direct_flux = 0;  // --direct-flux: next-event points a surface (0: none)
};

// The camera --camera, --look-at, --fov and --pixels describe.
nearfield::ViewCamera view_camera(const RenderArgs& o) {
    nearfield::ViewCamera cam;
    cam.position = as_vec3(o.camera);
    cam.look_at = as_vec3(o.look_at);
    cam.fov_deg = o.fov_deg;
    cam.width = cam.height = o.wall.pixels.value_or(cam.width);
    return cam;
}

// The camera view, when --camera is given: path-traced through the light source (the
// default), or the photon maps seen directly (--view photons).
void render_view(const RenderArgs& o, const nearfield::Scene& scene,
                 const std::shared_ptr<const nearfield::LightField>& lf,
                 const nearfield::RenderPlan& plan, const std::vector<nearfield::PhotonRecord>& rec,
                 const std::vector<nearfield::PhotonRecord>& caustic) {
    const nearfield::ViewCamera cam = view_camera(o);
    const int k = o.k.value_or(kViewK);
    const int k_caustic = o.k_caustic.value_or(std::max(1, k / 4));
    std::vector<double> img;
    std::string what;
    if (o.view == "photons") {
        img = nearfield::render_view(scene, rec, caustic, cam, k, k_caustic);
        what = "radiance of the photon map seen from the camera";
    } else {
        if (!lf->nonnegative())
            std::fprintf(stderr,
                         "render: warning: the light field is signed: its next-event estimates "
                         "are signed and far noisier; convert with --nonnegative for the view\n");
        // The exact sampler: in a room the shading points spread over the light's whole
        // reach and the cached sampler's nodes are hardly reused (the demo's Cornell room,
        // 128² pixels, 16 samples: 78,361 nodes for 235,216 light samples, 88 s, against
        // 13.5 s exact; at the largest node spacing 9.3 s with 14,184 nodes, noisier).
        nearfield::LiSamplerSettings li;
        li.method = nearfield::LiSampling::Exact;
        const nearfield::LightSource light(
            lf, 0, nearfield::LuminaireTransform::from_matrix(scene.luminaire_to_world), li);
        nearfield::PathTraceSettings ps;
        ps.samples_per_pixel = o.spp;
        ps.max_bounces = plan.interreflection ? ps.max_bounces : 0;
        ps.seed = o.seed;
        ps.k_caustic = k_caustic;
        nearfield::PathTraceStats st;
        ps.k = k;
        img = nearfield::path_trace_view(scene, light, rec, caustic, cam, ps, &st);
        const nearfield::LiCacheStats cs = light.cache_stats();
        char buf[320];
        std::snprintf(buf, sizeof buf,
                      "path-traced: %d samples a pixel, direct light by next-event estimation, "
                      "%s%s, %llu light samples in %.1f s; the light's cache: %zu nodes, %.1f MB",
                      ps.samples_per_pixel,
                      plan.interreflection ? "interreflection from the photon map's bounced photons"
                                           : "no interreflection (the plan's)",
                      caustic.empty() ? "" : ", the caustic map at each diffuse vertex",
                      (unsigned long long)st.light_samples, st.seconds, cs.nodes, cs.bytes / 1e6);
        what = buf;
    }
    const std::string& out = need(o.out, "--out");
    const nearfield::OutputFolder folder(out);
    nearfield::LuminanceImage li{cam.width, cam.height, img};
    nearfield::write_luminance_image(out + "/view", li, 0);
    std::printf("render: camera view %s/view.exr and .png (%s)\n", out.c_str(), what.c_str());
}

// The scene's plan: from the scene (the far-field distance measured on the file), each
// effect forced where the options say.
nearfield::RenderPlan scene_plan(const RenderArgs& o, const nearfield::Scene& scene,
                                 const nearfield::LightField& lf) {
    const double d_far =
        nearfield::far_field_distance(lf, o.far_tolerance, lf.s_distance() * 1.5, 20.0);
    nearfield::RenderPlan plan = nearfield::analyse_scene(scene, d_far);
    if (!o.interreflection.empty()) plan.interreflection = o.interreflection == "on";
    if (!o.specular.empty()) plan.specular = o.specular == "on";
    if (o.far_field) plan.near_field = false;
    if (o.near_field) plan.near_field = true;
    plan.positive_photons = o.positive;
    // Specular paths get their own caustic map, from as many photons as the global one.
    if (plan.specular)
        plan.caustic_photons =
            o.caustic_photons.value_or(o.photons.value_or(std::uint64_t(kScenePhotons)));
    return plan;
}

// --direct-flux N: each surface's direct flux by next-event estimation (direct_light.h), the
// exact sampler as the camera view's, beside the photon map's photons that came straight
// from the lamp — two routes to the same light (issue 29).
void direct_flux(const RenderArgs& o, const nearfield::Scene& scene,
                 const std::shared_ptr<const nearfield::LightField>& lf,
                 const std::vector<nearfield::PhotonRecord>& rec) {
    nearfield::LiSamplerSettings li;
    li.method = nearfield::LiSampling::Exact;
    const nearfield::LightSource light(
        lf, 0, nearfield::LuminaireTransform::from_matrix(scene.luminaire_to_world), li);
    const auto t0 = std::chrono::steady_clock::now();
    const auto nee = nearfield::direct_surface_flux(scene, light, o.direct_flux, o.seed, 0, &rec);
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto photons = nearfield::direct_photon_flux(scene, rec);
    std::printf(
        "render: direct flux, next-event estimation (%llu points a surface, %.1f s) "
        "against the photons straight from the lamp:\n",
        (unsigned long long)o.direct_flux, sec);
    for (std::size_t i = 0; i < nee.size(); ++i) {
        if (!nee[i].samples) continue;
        const double ratio = photons[i] != 0 ? nee[i].flux / photons[i] : 0.0;
        std::printf("render:   surface '%s': next-event %.6g W ± %.2g, photons %.6g W",
                    scene.surfaces[i].name.c_str(), nee[i].flux, nee[i].standard_error, photons[i]);
        if (photons[i] != 0) std::printf(" (ratio %.4f)", ratio);
        std::printf("\n");
    }
}

// A glTF scene: the plan from the scene, photons traced through it, a map of the photons
// stored per surface printed as a summary, and the camera's view when asked.
int render_scene(const RenderArgs& o) {
    nearfield::OutputPlan files;
    files.input(o.scene, "--scene").input(o.file, "FILE.nfl");
    if (!o.camera.empty() && !o.out.empty())
        files.output(o.out + "/view.exr", "the camera view")
            .output(o.out + "/view.png", "the camera view (PNG)");
    files.check();
    if (!o.camera.empty()) {  // the camera's rule (camera.h) before the photons are traced
        const nearfield::ViewCamera cam = view_camera(o);
        nearfield::camera_frame(cam.position, cam.look_at, cam.up, cam.fov_deg, cam.width,
                                cam.height);
    }
    nearfield::Scene scene = nearfield::load_gltf(o.scene, o.unit_scale);
    // The light field: FILE.nfl on the command line, else the one the luminaire node names.
    const std::string file = o.file.empty() ? scene.luminaire_file : o.file;
    if (file.empty())
        throw nearfield::Error(
            "no light field: give FILE.nfl or name it in the luminaire node's extras "
            "({\"nearfield\": {\"file\": \"lamp.nfl\"}})",
            o.scene, "nodes");
    if (!o.luminaire_at.empty()) {
        // Place the luminaire frame: origin at the point, +z along --luminaire-aim.
        scene.luminaire_to_world = nearfield::LuminaireTransform::look_at(as_vec3(o.luminaire_at),
                                                                          as_vec3(o.luminaire_aim))
                                       .matrix();
        scene.has_luminaire = true;
    }
    if (!scene.has_luminaire)
        throw nearfield::Error(
            "the scene places no luminaire (a node with extras {\"nearfield\": {...}})", o.scene,
            "nodes");
    std::printf("render: light field %s%s\n", file.c_str(),
                o.file.empty() ? " (named by the scene's luminaire node)" : "");
    const auto lf_ptr =
        std::make_shared<const nearfield::LightField>(nearfield::LightField::load(file));
    const nearfield::LightField& lf = *lf_ptr;
    const nearfield::RenderPlan plan = scene_plan(o, scene, lf);
    const std::uint64_t photons = o.photons.value_or(std::uint64_t(kScenePhotons));
    std::printf("render: plan: %s\n", plan.describe().c_str());
    nearfield::PhotonStats st, cs;
    const auto t0 = std::chrono::steady_clock::now();
    const auto rec = nearfield::trace_photons(lf, scene, plan, photons, o.seed, &st);
    const auto caustic = nearfield::trace_caustic_photons(lf, scene, plan, o.seed, &cs);
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::vector<double> per(scene.surfaces.size(), 0.0);
    for (const auto* map : {&rec, &caustic})
        for (const auto& r : *map) per[std::size_t(r.surface)] += r.power;
    std::printf(
        "render: %llu photons in %.2f s (%.2f M photons/s), %llu rays traced, %llu stored\n",
        (unsigned long long)(st.emitted + cs.emitted), sec, (st.emitted + cs.emitted) / sec / 1e6,
        (unsigned long long)(st.rays + cs.rays), (unsigned long long)(st.stored + cs.stored));
    if (cs.emitted)
        std::printf(
            "render: caustic map: %llu of %llu photons reached a diffuse surface through mirrors "
            "only\n",
            (unsigned long long)cs.stored, (unsigned long long)cs.emitted);
    for (std::size_t i = 0; i < per.size(); ++i)
        std::printf("render: surface '%s': %.6g W\n", scene.surfaces[i].name.c_str(), per[i]);
    if (o.direct_flux) direct_flux(o, scene, lf_ptr, rec);
    if (!o.camera.empty()) render_view(o, scene, lf_ptr, plan, rec, caustic);
    return 0;
}

// The walls: planned and rendered by the renderer library (wall_render.h, which Python calls
// too), written here into --out with the comparisons asked for.
int render_walls(const RenderArgs& o) {
    if (o.file.empty())
        throw nearfield::InvalidArgument("render", "FILE.nfl --wall-distance D,... --out DIR",
                                         "no file");
    need(o.out, "--out");
    if (o.distances.empty())
        throw nearfield::InvalidArgument("--wall-distance", "at least one wall distance", "none");
    // Every file the walls may write, checked before any work: two distances of one
    // centimetre name one file (wall_basename), and --compare-to's walls are inputs.
    nearfield::OutputPlan files;
    files.input(o.file, "FILE.nfl");
    for (double d : o.distances) {
        if (!o.compare_to.empty())
            files.input(nearfield::wall_map_files(o.compare_to, d)[0],
                        "--compare-to's wall at " + nearfield::message_number(d) + " m");
        // A far-field wall and a difference map beside every wall that may be near field.
        nearfield::plan_rendered_wall(files, o.out, d, !o.far_field && !o.no_difference);
    }
    files.output(o.json, "--json").check();
    nearfield::WallRenderSettings s;
    s.distances_m = o.distances;
    s.method = o.method;
    if (o.wall.pixels) s.pixels = *o.wall.pixels;
    if (!o.wall.window_deg.empty() || o.wall.pixel_deg) s.window = o.wall.window();
    if (o.photons) s.photons = *o.photons;
    s.k = o.k.value_or(0);
    s.seed = o.seed;
    s.positive_photons = o.positive;
    s.far_field = o.far_field;
    s.near_field = o.near_field;
    s.far_tolerance = o.far_tolerance;
    s.difference = !o.no_difference;
    s.within_deg = o.within_deg;
    const nearfield::LightField lf = nearfield::LightField::load(o.file);
    const nearfield::OutputFolder folder(o.out);
    const auto report = nearfield::render_walls(lf, s, [](const std::string& line) {
        std::printf("render: %s\n", line.c_str());
        std::fflush(stdout);
    });
    nlohmann::json record = {
        {"file", o.file}, {"method", o.method}, {"walls", nlohmann::json::array()}};
    for (const auto& r : report.walls) {
        nlohmann::json wall = {{"distance_m", r.distance_m},
                               {"far_field", r.far_field},
                               {"render_s", r.seconds},
                               {"pixels", {r.wall.nx, r.wall.ny}}};
        if (o.method == "photons") {
            wall["photons"] = double(s.photons);
            wall["k"] = r.k;
        }
        const auto written = nearfield::write_rendered_wall(o.out, r.wall, r.title,
                                                            r.far_wall ? &*r.far_wall : nullptr);
        const std::string& path = written.wall;
        std::printf("render: %s in %.2f s\n", path.c_str(), r.seconds);
        if (r.far_wall)
            std::printf("render: near - far at %.2f m: %s (far field %s)\n", r.distance_m,
                        written.difference.c_str(), written.far_field.c_str());
        wall["path"] = path;
        if (!o.compare_to.empty()) {
            // The wall as written (float32) against the reference of the same name in DIR:
            // the numbers `compare` gives for these two files.
            const std::string ref = o.compare_to + "/" + path.substr(path.find_last_of('/') + 1);
            wall["compare"] =
                compare_record(nearfield::read_wall_map(path), nearfield::read_wall_map(ref), path,
                               ref, o.compare, o.within_deg);
        }
        record["walls"].push_back(wall);
    }
    write_json_record(o.json, record);
    return 0;
}

// --scene and what only a scene takes (each needs --scene), the camera's view among them.
void add_scene_options(CLI::App& c, RenderArgs& a) {
    CLI::Option* scene = c.add_option("--scene", a.scene,
                                      "a glTF scene lit by the light field (FILE.nfl from "
                                      "the luminaire node's extras when left out)")
                             ->type_name("FILE.gltf");
    const CLI::IsMember on_off({"on", "off"});
    CLI::Option* needs_scene[] = {
        add_value(c, "--unit-scale", a.unit_scale, "the scene's units in metres"),
        c.add_option("--interreflection", a.interreflection, "diffuse bounces: on or off")
            ->check(on_off)
            ->default_str("(the scene's plan)"),
        c.add_option("--specular", a.specular, "mirror paths and their caustic map: on or off")
            ->check(on_off)
            ->default_str("(the scene's plan)"),
        add_knob(c, "--caustic-photons", a.caustic_photons,
                 "photons of the caustic map; 0: no caustic map", "(as --photons)"),
        add_knob(c, "--k-caustic", a.k_caustic, "the camera's kernel on the caustic map",
                 "(K/4, at least 1)"),
        add_numbers(c, "--luminaire-at", a.luminaire_at,
                    "place the luminaire: its origin here (m, the scene's frame)", "X,Y,Z", 3),
        add_numbers(c, "--camera", a.camera, "the camera's position (a view of the scene)", "X,Y,Z",
                    3)};
    for (CLI::Option* o : needs_scene) o->needs(scene);
    add_numbers(c, "--luminaire-aim", a.luminaire_aim, "and its +z along this direction", "X,Y,Z",
                3)
        ->needs(needs_scene[5]);
    add_numbers(c, "--look-at", a.look_at, "the camera's target", "X,Y,Z", 3)
        ->needs(needs_scene[6]);
    add_value(c, "--fov", a.fov_deg, "the camera's horizontal field of view (deg)")
        ->needs(needs_scene[6]);
    c.add_option("--view", a.view,
                 "the camera's view: path (path-traced, next-event estimation through the "
                 "light source) or photons (the photon maps seen directly)")
        ->check(CLI::IsMember({"path", "photons"}))
        ->capture_default_str()
        ->needs(needs_scene[6]);
    add_value(c, "--spp", a.spp, "--view path: camera rays a pixel")->needs(needs_scene[6]);
    add_value(c, "--direct-flux", a.direct_flux,
              "check the photon map: each surface's direct flux by next-event estimation from "
              "N points, beside the photons that came straight from the lamp")
        ->needs(scene)
        ->type_name("N");
}

}  // namespace

Command add_render(CLI::App& app) {
    auto a = std::make_shared<RenderArgs>();
    CLI::App* c = app.add_subcommand(
        "render", "walls lit by a light field (photon map or quadrature), or a glTF scene");
    c->add_option("FILE.nfl", a->file, "the light field");
    add_numbers(*c, "--wall-distance", a->distances, "walls at these distances (m)", "D[,D...]");
    c->add_option("--out", a->out, "the walls' folder")->type_name("DIR");
    c->add_option("--method", a->method, "photons or quadrature")
        ->check(CLI::IsMember({"photons", "quadrature"}))
        ->capture_default_str();
    add_knob(*c, "--photons", a->photons, "photons traced",
             std::to_string(nearfield::WallRenderSettings{}.photons) + " a wall, " +
                 std::to_string(std::uint64_t(kScenePhotons)) + " a scene");
    c->add_option_function<int>(
         "--k", [a](int k) { a->k = k; }, "the kernel's photon count (the camera's with --scene)")
        ->transform(whole_number(0, 1e9, "0 (chosen from the photons) or 1..1e9"))
        ->default_str("0: chosen from the photons; " + std::to_string(kViewK) + " for a camera");
    add_value(*c, "--seed", a->seed, "the photons' seed");
    CLI::Option* far = c->add_flag("--far-field", a->far_field, "force the far-field point source");
    c->add_flag("--near-field", a->near_field, "force near-field emission")->excludes(far);
    add_value(*c, "--far-tolerance", a->far_tolerance,
              "the plan: the far field beyond the distance where its RMS error falls to this");
    c->add_flag("--positive", a->positive, "the positive photon sampler instead of signed photons");
    c->add_flag("--no-difference", a->no_difference,
                "no far-field wall and near - far map beside a near-field one");
    CLI::Option* pixels = add_knob(*c, "--pixels", a->wall.pixels,
                                   "the wall's N x N pixels over ±30° (the camera's image)",
                                   std::to_string(default_wall_pixels()) + " (a camera " +
                                       std::to_string(nearfield::ViewCamera{}.width) + ")");
    a->wall.add_to(*c, pixels);
    add_value(*c, "--within-deg", a->within_deg,
              "the near - far and --compare-to comparisons: pixels within this angle");
    CLI::Option* compare_to =
        c->add_option("--compare-to", a->compare_to,
                      "each wall against DIR's of the same name, as `compare` does")
            ->type_name("DIR");
    a->compare.add_to(*c, compare_to);
    add_scene_options(*c, *a);
    add_json_option(*c, a->json);
    return {c, [a] { return a->scene.empty() ? render_walls(*a) : render_scene(*a); }};
}

namespace {

struct LuminanceArgs {
    std::string file, out, compare_to;
    nearfield::PinholeCamera camera;
    std::vector<double> position, look_at = as_vector(camera.look_at);
};

int run_luminance(LuminanceArgs& a) {
    nearfield::OutputPlan()
        .input(a.file, "FILE.nfl")
        .input(a.compare_to, "--compare-to")
        .output(a.out + ".exr", "-o (EXR)")
        .output(a.out + ".png", "-o (PNG)")
        .check();
    const nearfield::LightField lf = nearfield::LightField::load(a.file);
    nearfield::PinholeCamera& cam = a.camera;
    cam.position = as_vec3(a.position);
    cam.look_at = as_vec3(a.look_at);
    cam.height = cam.width;
    const std::string& out = a.out;
    // The reference read before any work (a bad one is refused with nothing written).
    const std::optional<nearfield::LuminanceImage> reference =
        a.compare_to.empty() ? std::nullopt
                             : std::optional(nearfield::read_luminance_image(a.compare_to));
    const nearfield::LuminanceImage img = nearfield::luminance_image(lf, cam);
    nearfield::write_luminance_image(out, img);
    std::printf("luminance: %s.exr and %s.png (radiance along %d x %d camera rays)\n", out.c_str(),
                out.c_str(), cam.width, cam.height);
    if (reference) {
        // Against the reference where it is lit (ground-truth --camera: the lamp itself).
        const auto e = nearfield::compare_images(img, *reference);
        const auto negative =
            std::count_if(img.values.begin(), img.values.end(), [](double v) { return v < 0; });
        std::printf(
            "luminance: against %s over the lit region (reference > %.0f%% of its peak, %d "
            "pixels): RMS %.2f%%, max %.1f%% of the reference's peak, peak ratio %.3f; %lld "
            "negative pixels\n",
            a.compare_to.c_str(), 100 * e.lit_threshold, e.lit_pixels, 100 * e.rms_lit,
            100 * e.max_lit, e.peak_ratio, (long long)negative);
    }
    return 0;
}

}  // namespace

Command add_luminance(CLI::App& app) {
    auto a = std::make_shared<LuminanceArgs>();
    CLI::App* c = app.add_subcommand("luminance", "what a pinhole camera sees of the luminaire");
    c->add_option("FILE.nfl", a->file, "the light field")->required();
    add_numbers(*c, "--camera", a->position, "the camera (m, luminaire frame)", "X,Y,Z", 3)
        ->required();
    add_numbers(*c, "--look-at", a->look_at, "its target", "X,Y,Z", 3);
    add_value(*c, "--fov", a->camera.fov_deg, "horizontal field of view (deg)");
    add_value(*c, "--pixels", a->camera.width, "N x N pixels");
    c->add_option("-o,--out-file", a->out, "OUT.exr and OUT.png written")
        ->required()
        ->type_name("OUT");
    c->add_option("--compare-to", a->compare_to,
                  "a reference image of the same camera (ground-truth --camera's view.exr): "
                  "the error over its lit region and the negative pixels, printed")
        ->type_name("VIEW.exr");
    return {c, [a] { return run_luminance(*a); }};
}

}  // namespace nearfield::cli
