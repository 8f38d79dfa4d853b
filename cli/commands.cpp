// Subcommands that run the chain: simulate, ground-truth, convert, render.
#include "commands.h"

#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "nearfield/converter.h"
#include "nearfield/far_field.h"
#include "nearfield/interchange/eulumdat.h"
#include "nearfield/interchange/ies.h"
#include "nearfield/interchange/tm25.h"
#include "nearfield/light_field.h"
#include "nearfield/luminance_image.h"
#include "nearfield/renderer/camera_view.h"
#include "nearfield/renderer/photon_map.h"
#include "nearfield/renderer/scene.h"
#include "nearfield/simulator/cylindrical_rig.h"
#include "nearfield/simulator/ground_truth.h"
#include "nearfield/simulator/luminaire.h"
#include "nearfield/simulator/luminaire_factory.h"
#include "nearfield/simulator/planar_rig.h"
#include "nearfield/simulator/rig_knobs.h"
#include "nearfield/text_file.h"
#include "nearfield/transform.h"
#include "nearfield/wall_image.h"
#include "nearfield/wall_map.h"
#include "options.h"

namespace {

std::unique_ptr<nearfield::Luminaire> luminaire(const Options& o) {
    const nearfield::LuminaireSpec d;  // the library's defaults
    nearfield::LuminaireSpec spec;
    spec.kind = o.need("--luminaire");
    spec.disk_radius_m = o.number("--disk-radius", d.disk_radius_m);
    spec.radiance = o.number("--radiance", d.radiance);
    spec.intensity_w_sr = o.number("--intensity", d.intensity_w_sr);
    spec.headlight_flux_w = o.number("--flux", d.headlight_flux_w);
    // A measured ray set: the rig "measures" its rays, the converter puts them in the basis.
    if (spec.kind == "tm25") spec.ray_file = o.need("--ray-file");
    std::vector<std::string> warnings;
    auto lum = nearfield::make_luminaire(spec, &warnings);
    for (const auto& w : warnings) std::fprintf(stderr, "simulate: warning: %s\n", w.c_str());
    return lum;
}

// The wall at distance d: ±30° and --pixels square pixels, or the angular window of
// --window-deg XMIN,YMIN,XMAX,YMAX with pixels of --pixel-deg (0.25 if not given).
const std::set<std::string> kWallOptions = {"--pixels", "--window-deg", "--pixel-deg"};
nearfield::WallMap wall_for(const Options& o, double d) {
    if (!o.values.count("--window-deg") && !o.values.count("--pixel-deg"))
        return nearfield::make_wall(d, 30.0, int(o.number("--pixels", 241)));
    if (o.values.count("--pixels"))
        throw nearfield::InvalidArgument(
            "--pixels", "not with --window-deg/--pixel-deg (the window sets the pixels)",
            o.get("--pixels"));
    nearfield::WallWindow win;
    if (o.values.count("--window-deg")) {
        const auto v = o.numbers("--window-deg");
        if (v.size() != 4)
            throw nearfield::InvalidArgument("--window-deg",
                                             "XMIN,YMIN,XMAX,YMAX (four angles in degrees)",
                                             "'" + o.get("--window-deg") + "'");
        win = {v[0], v[1], v[2], v[3], win.pixel_deg};
    }
    win.pixel_deg = o.number("--pixel-deg", win.pixel_deg);
    return nearfield::make_wall(d, win);
}

const std::set<std::string> kLuminaireOptions = {"--luminaire", "--disk-radius", "--radiance",
                                                 "--intensity", "--flux",        "--ray-file"};

// A camera (the renderer's view or the luminance image's pinhole) from --camera,
// --look-at, --fov and --pixels.
template <class Camera>
Camera camera(const Options& o, double default_fov_deg) {
    Camera cam;
    const auto c = o.triple("--camera");
    cam.position = {c[0], c[1], c[2]};
    if (o.values.count("--look-at")) {
        const auto l = o.triple("--look-at");
        cam.look_at = {l[0], l[1], l[2]};
    }
    cam.fov_deg = o.number("--fov", default_fov_deg);
    cam.width = cam.height = int(o.number("--pixels", 256));
    return cam;
}

std::set<std::string> with(std::set<std::string> a, const std::set<std::string>& b) {
    a.insert(b.begin(), b.end());
    return a;
}

void make_dir(const std::string& d) {
    std::string cur;
    for (std::size_t i = 0; i <= d.size(); ++i) {
        if (i == d.size() || d[i] == '/') {
            if (!cur.empty()) ::mkdir(cur.c_str(), 0755);
        }
        if (i < d.size()) cur += d[i];
    }
    struct stat st;
    if (::stat(d.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
        throw nearfield::Error("cannot create output directory", d);
}

// --json FILE: the command's measured record (what it did, its times and results) as one
// JSON object, written atomically, for scripts such as scripts/report that tabulate runs.
void write_json_record(const Options& o, const nlohmann::json& j) {
    if (!o.values.count("--json")) return;
    nearfield::write_text_file(o.get("--json"), [&](std::ostream& os) {
        os << j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
    });
}

void print_cost(const nearfield::SimulationReport& rep) {
    std::printf(
        "simulate: lab time by the model of lab_time.h: %d images x (%.0f s stage + %.3f s "
        "exposures) = %.1f min, "
        "%lld camera pixels an image\n",
        rep.cost.images, nearfield::kStageSettleSeconds,
        rep.cost.seconds_per_image - nearfield::kStageSettleSeconds, rep.cost.lab_seconds / 60,
        (long long)rep.cost.camera_pixels);
}

nlohmann::json cost_json(const nearfield::SimulationReport& rep) {
    return {{"images", rep.cost.images},
            {"grid", {rep.grid[0], rep.grid[1]}},
            {"camera_pixels", rep.cost.camera_pixels},
            {"seconds_per_image", rep.cost.seconds_per_image},
            {"stage_settle_s", nearfield::kStageSettleSeconds},
            {"lab_seconds", rep.cost.lab_seconds},
            {"rays", rep.rays},
            {"simulation_s", rep.seconds}};
}

nlohmann::json compare_record(const nearfield::WallMap& a, const nearfield::WallMap& b,
                              const std::string& test_name, const std::string& reference_name,
                              const Options& o, double deg);

}  // namespace

namespace {

// The rig's knobs as the options give them (rig_knobs.h decides what each rig takes).
nearfield::RigKnobs rig_knobs(const Options& o) {
    nearfield::RigKnobs k;
    k.rig = o.get("--rig", k.rig);
    k.preset = o.get("--preset", k.preset);
    k.seed = std::uint64_t(o.number("--seed", double(k.seed)));
    if (o.values.count("--rays")) k.rays = std::uint64_t(o.number("--rays", 0));
    k.threads = int(o.number("--threads", k.threads));
    auto number = [&](const char* name, std::optional<double>& knob) {
        if (o.values.count(name)) knob = o.number(name, 0);
    };
    auto whole = [&](const char* name, std::optional<int>& knob) {
        if (o.values.count(name)) knob = int(o.number(name, 0));
    };
    auto text = [&](const char* name, std::optional<std::string>& knob) {
        if (o.values.count(name)) knob = o.get(name);
    };
    number("--slide-range", k.slide_range);
    whole("--margin", k.margin);
    number("--filter-distance", k.filter_distance_m);
    number("--filter-spacing", k.filter_spacing_m);
    number("--screen-distance", k.screen_distance_m);
    number("--screen-spacing", k.screen_spacing_m);
    whole("--degree", k.degree);
    if (o.values.count("--screen-size")) {
        const auto v = o.numbers("--screen-size");
        if (v.size() != 2)
            throw nearfield::InvalidArgument("--screen-size", "W,H (metres, > 0)",
                                             "'" + o.get("--screen-size") + "'");
        k.screen_size_m = std::array<double, 2>{v[0], v[1]};
    }
    if (o.values.count("--screen-pixels")) {
        const auto v = o.numbers("--screen-pixels");
        if (v.size() != 2 || !(v[0] >= 1 && v[0] <= 16384) || !(v[1] >= 1 && v[1] <= 16384) ||
            v[0] != std::floor(v[0]) || v[1] != std::floor(v[1]))
            throw nearfield::InvalidArgument("--screen-pixels", "NX,NY (whole numbers in 1…16384)",
                                             "'" + o.get("--screen-pixels") + "'");
        k.screen_pixels = std::array<int, 2>{int(v[0]), int(v[1])};
    }
    k.camera_noise = o.flag("--camera-noise");
    number("--full-well", k.full_well_e);
    number("--read-noise", k.read_noise_e);
    text("--projection", k.projection);
    text("--position", k.position);
    text("--screen", k.screen);
    return k;
}

}  // namespace

int cmd_simulate(const std::vector<std::string>& args) {
    const Options o(args,
                    with(kLuminaireOptions, {"--rig",
                                             "--preset",
                                             "--seed",
                                             "--out",
                                             "--rays",
                                             "--threads",
                                             "--slide-range",
                                             "--full-well",
                                             "--read-noise",
                                             "--projection",
                                             "--position",
                                             "--screen",
                                             "--filter-distance",
                                             "--filter-spacing",
                                             "--degree",
                                             "--screen-spacing",
                                             "--margin",
                                             "--screen-distance",
                                             "--screen-size",
                                             "--screen-pixels",
                                             "--json"}),
                    {"--camera-noise"});
    const auto lum = luminaire(o);
    const nearfield::RigKnobs knobs = rig_knobs(o);
    const std::string out = o.need("--out");
    make_dir(out);
    const nearfield::RigRun run = nearfield::simulate_rig(*lum, knobs, out);
    const nearfield::SimulationReport& rep = run.report;
    if (knobs.rig == "cylindrical") {
        const nearfield::CylindricalRigSettings& c = run.cylindrical;
        std::printf(
            "simulate: %s, cylindrical rig (R_S %.2f m, R_M %.2f m, %s slide, %s position, %s "
            "screen), preset %s: %d x %d filter "
            "positions (angle x height), %d x %d pixels, %llu rays in %.1f s (%.1f M rays/s)\n",
            lum->describe_json().c_str(), c.radius_s_m, c.radius_m_m, c.projection.c_str(),
            c.position.c_str(), c.screen.c_str(), c.preset.c_str(), rep.grid[0], rep.grid[1],
            c.pixels[0], c.pixels[1], (unsigned long long)rep.rays, rep.seconds,
            rep.rays / rep.seconds / 1e6);
    } else {
        const nearfield::PlanarRigSettings& s = run.planar;
        std::printf(
            "simulate: %s, preset %s: %d x %d filter positions, %d x %d pixels, %llu rays in %.1f "
            "s (%.1f M rays/s)\n",
            lum->describe_json().c_str(), s.preset.c_str(), rep.grid[0], rep.grid[1], s.pixels[0],
            s.pixels[1], (unsigned long long)rep.rays, rep.seconds, rep.rays / rep.seconds / 1e6);
    }
    std::printf("simulate: wrote %s/manifest.json and %d images\n", out.c_str(), rep.images);
    print_cost(rep);
    auto j = cost_json(rep);
    j["rig"] = knobs.rig;
    write_json_record(o, j);
    return 0;
}

int cmd_ground_truth(const std::vector<std::string>& args) {
    const Options o(args,
                    with(with(kLuminaireOptions, kWallOptions),
                         {"--wall-distance", "--wide-wall-distance", "--out", "--rays", "--seed"}),
                    {});
    const auto lum = luminaire(o);
    const std::string out = o.need("--out");
    std::vector<nearfield::WallMap> shapes;
    if (o.values.count("--wall-distance"))
        for (double d : o.numbers("--wall-distance")) shapes.push_back(wall_for(o, d));
    // Walls of the default shape (±30°, 241 x 241) traced by the same rays as the windowed
    // ones: near and far walls from one pass instead of two (the demo's ground truth).
    if (o.values.count("--wide-wall-distance"))
        for (double d : o.numbers("--wide-wall-distance"))
            shapes.push_back(nearfield::make_wall(d, 30.0, 241));
    if (shapes.empty())
        throw nearfield::InvalidArgument("--wall-distance", "at least one wall distance", "none");
    make_dir(out);
    const auto walls = nearfield::ground_truth_on_walls(*lum, std::move(shapes),
                                                        std::uint64_t(o.number("--rays", 1e8)),
                                                        std::uint64_t(o.number("--seed", 7)));
    for (const auto& w : walls) {
        const std::string path =
            nearfield::write_wall_map(out, w, "ground truth: " + lum->describe_json());
        double peak = 0;
        for (double v : w.values) peak = std::max(peak, v);
        std::printf("ground-truth: %s (peak %.6g W/m^2)\n", path.c_str(), peak);
    }
    return 0;
}

namespace {

// --nonnegative / --signed and the solver's knobs (--nonnegative-method, --iterations,
// --tolerance, --refine), with its progress on stderr; returns whether the non-negative
// projection is chosen.
bool nonnegative_from(const Options& o, bool default_choice, nearfield::NonnegativeSettings& s) {
    if (o.flag("--nonnegative") && o.flag("--signed"))
        throw nearfield::InvalidArgument("--nonnegative", "either --nonnegative or --signed",
                                         "both");
    s.method = nearfield::nonnegative_method(
        o.get("--nonnegative-method", nearfield::to_string(s.method)));
    s.tolerance = o.number("--tolerance", s.tolerance);
    const double cap = o.number("--iterations", s.iterations);
    if (!(cap >= 0) || cap != std::floor(cap) || cap > 1e7)
        throw nearfield::InvalidArgument("--iterations", "a whole number >= 0",
                                         o.get("--iterations"));
    s.iterations = int(cap);
    nearfield::set_refinement(s, o.get("--refine", nearfield::refinement_name(s)));
    s.on_progress = [](int it, double residual) {
        std::fprintf(stderr, "\rnonnegative: iteration %d, residual %.3e", it, residual);
        std::fflush(stderr);
    };
    return o.flag("--nonnegative") ? true : o.flag("--signed") ? false : default_choice;
}

void print_solve(const char* what, const nearfield::NonnegativeReport& r,
                 const nearfield::NonnegativeSettings& s) {
    std::fprintf(stderr, "\n");
    const bool capped = (s.refine_s && !r.refined_s) || (s.refine_m && !r.refined_m);
    std::printf("%s: non-negative basis refined on %s%s\n", what,
                r.refined_s ? (r.refined_m ? "S and M (half the spacings)" : "S (half its spacing)")
                            : (r.refined_m ? "M" : "no axis"),
                capped ? " (a refinement left out: it would exceed the coefficient cap)" : "");
    if (r.method == nearfield::NonnegativeMethod::RichardsonLucy)
        std::printf(
            "%s: non-negative projection (Richardson-Lucy): %d iterations in %.2f s, measurement "
            "residual %.3e, "
            "flux scale %.6f; the exact dual had %zu negative coefficients (min %.4g)\n",
            what, r.iterations, r.seconds, r.residual, r.flux_scale, r.negative_exact, r.min_exact);
    else
        std::printf(
            "%s: non-negative projection (least squares): %d iterations in %.2f s, residual "
            "%.2e%s; the exact dual had "
            "%zu negative coefficients (min %.4g), %zu now 0; L2 distance to the exact projection "
            "%.3f%%\n",
            what, r.iterations, r.seconds, r.residual,
            r.converged ? "" : " (tolerance NOT reached: raise --iterations)", r.negative_exact,
            r.min_exact, r.zero, 100 * r.distance_l2);
}

}  // namespace

int cmd_convert(const std::vector<std::string>& args) {
    const Options o(args,
                    {"--out-file", "--dual", "--threads", "--tolerance", "--iterations",
                     "--nonnegative-method", "--refine", "--storage", "--json"},
                    {"--nonnegative", "--signed"});
    if (o.positional.size() != 1)
        throw nearfield::InvalidArgument("convert", "MANIFEST.json -o OUT.nfl", "no manifest");
    nearfield::ConvertOptions opt;
    opt.dual = o.get("--dual", "exact");
    opt.threads = int(o.number("--threads", 0));
    opt.nonnegative = nonnegative_from(o, opt.nonnegative, opt.nonnegative_settings);
    opt.nonnegative_settings.threads = opt.threads;
    const std::string storage = o.get("--storage", "float32");
    if (storage != "float32" && storage != "half")
        throw nearfield::InvalidArgument("--storage", "'float32' or 'half'", "'" + storage + "'");
    opt.sample_type =
        storage == "half" ? nearfield::SampleType::Half : nearfield::SampleType::Float32;
    const std::string out = o.need("--out-file");
    const auto r = nearfield::convert_acquisition(o.positional[0], out, opt);
    std::printf(
        "convert: %d images -> %s (%lld x %lld x %lld x %lld coefficients, dual %s%s) in %.2f s\n",
        r.images, out.c_str(), (long long)r.counts[0], (long long)r.counts[1],
        (long long)r.counts[2], (long long)r.counts[3], opt.dual.c_str(),
        r.nonnegative ? ", non-negative" : "", r.seconds);
    if (r.nonnegative) print_solve("convert", r.solve, opt.nonnegative_settings);
    std::printf(
        "convert: flux %.6g, negative coefficients %.1f%%, min coefficient %.4g, abs flux ratio "
        "%.4f, energy in border functions "
        "%.3f%%, round-trip residual %.2e\n",
        r.flux, 100 * r.negative_fraction, r.min_coefficient, r.abs_flux_ratio,
        100 * r.border_energy_fraction, r.roundtrip_residual);
    for (const auto& w : r.warnings) std::printf("convert: warning: %s\n", w.c_str());
    write_json_record(o, {{"images", r.images},
                          {"counts", {r.counts[0], r.counts[1], r.counts[2], r.counts[3]}},
                          {"dual", opt.dual},
                          {"nonnegative", r.nonnegative},
                          {"storage", storage},
                          {"convert_s", r.seconds},
                          {"nonnegative_iterations", r.solve.iterations},
                          {"nonnegative_converged", r.solve.converged},
                          {"flux", r.flux},
                          {"negative_fraction", r.negative_fraction},
                          {"abs_flux_ratio", r.abs_flux_ratio},
                          {"file", out}});
    return 0;
}

namespace {

// A glTF scene: the plan from the scene, photons traced through it, a map of the photons
// stored per surface printed as a summary (camera views are not built yet).
int render_scene(const Options& o) {
    nearfield::Scene scene = nearfield::load_gltf(o.get("--scene"), o.number("--unit-scale", 1.0));
    // The light field: FILE.nfl on the command line, else the one the luminaire node names.
    std::string file = o.positional.empty() ? scene.luminaire_file : o.positional[0];
    if (file.empty())
        throw nearfield::Error(
            "no light field: give FILE.nfl or name it in the luminaire node's extras "
            "({\"nearfield\": {\"file\": \"lamp.nfl\"}})",
            o.get("--scene"), "nodes");
    if (o.values.count("--luminaire-at")) {
        // Place the luminaire frame: origin at the point, +z along --luminaire-aim.
        const auto p = o.triple("--luminaire-at");
        const auto a = o.values.count("--luminaire-aim") ? o.triple("--luminaire-aim")
                                                         : std::array<double, 3>{{0, 0, 1}};
        scene.luminaire_to_world =
            nearfield::LuminaireTransform::look_at({p[0], p[1], p[2]}, {a[0], a[1], a[2]}).matrix();
        scene.has_luminaire = true;
    }
    if (!scene.has_luminaire)
        throw nearfield::Error(
            "the scene places no luminaire (a node with extras {\"nearfield\": {...}})",
            o.get("--scene"), "nodes");
    std::printf("render: light field %s%s\n", file.c_str(),
                o.positional.empty() ? " (named by the scene's luminaire node)" : "");
    const nearfield::LightField lf = nearfield::LightField::load(file);
    const double d_far = nearfield::far_field_distance(lf, o.number("--far-tolerance", 0.01),
                                                       lf.s_distance() * 1.5, 20.0);
    nearfield::RenderPlan plan = nearfield::analyse_scene(scene, d_far);
    auto force = [&](const char* name, bool& flag) {
        if (!o.values.count(name)) return;
        const std::string v = o.get(name);
        if (v != "on" && v != "off")
            throw nearfield::InvalidArgument(name, "'on' or 'off'", "'" + v + "'");
        flag = v == "on";
    };
    force("--interreflection", plan.interreflection);
    force("--specular", plan.specular);
    if (o.flag("--far-field")) plan.near_field = false;
    if (o.flag("--near-field")) plan.near_field = true;
    plan.positive_photons = o.flag("--positive");
    const std::uint64_t photons = std::uint64_t(o.number("--photons", 2e7));
    // Specular paths get their own caustic map, from as many photons as the global one.
    if (plan.specular)
        plan.caustic_photons = std::uint64_t(o.number("--caustic-photons", double(photons)));
    std::printf("render: plan: %s\n", plan.describe().c_str());
    nearfield::PhotonStats st, cs;
    const auto t0 = std::chrono::steady_clock::now();
    const std::uint64_t seed = std::uint64_t(o.number("--seed", 1));
    const auto rec = nearfield::trace_photons(lf, scene, plan, photons, seed, &st);
    const auto caustic = nearfield::trace_caustic_photons(lf, scene, plan, seed, &cs);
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
    if (o.values.count("--camera")) {
        const auto cam = camera<nearfield::ViewCamera>(o, 40.0);
        const int k = int(o.number("--k", 200));
        const auto img = nearfield::render_view(scene, rec, caustic, cam, k,
                                                int(o.number("--k-caustic", std::max(1, k / 4))));
        const std::string out = o.need("--out");
        make_dir(out);
        nearfield::LuminanceImage li{cam.width, cam.height, img};
        nearfield::write_luminance_image(out + "/view", li, 0);
        std::printf(
            "render: camera view %s/view.exr and .png (radiance of the photon map seen from the "
            "camera)\n",
            out.c_str());
    }
    return 0;
}

}  // namespace

int cmd_render(const std::vector<std::string>& args) {
    const Options o(args, {"--wall-distance",   "--out",       "--method",       "--photons",
                           "--scene",           "--pixels",    "--window-deg",   "--pixel-deg",
                           "--far-tolerance",   "--k",         "--within-deg",   "--seed",
                           "--interreflection", "--specular",  "--unit-scale",   "--camera",
                           "--look-at",         "--fov",       "--luminaire-at", "--luminaire-aim",
                           "--caustic-photons", "--k-caustic", "--json",         "--compare-to",
                           "--lit-threshold",   "--cut-off",   "--cut-off-floor"},
                    {"--far-field", "--near-field", "--positive", "--no-difference"});
    const std::string method = o.get("--method", "photons");
    if (method != "quadrature" && method != "photons")
        throw nearfield::InvalidArgument("--method", "'photons' or 'quadrature'",
                                         "'" + method + "'");
    if (o.values.count("--scene") && o.positional.size() <= 1) return render_scene(o);
    if (o.positional.size() != 1)
        throw nearfield::InvalidArgument("render", "FILE.nfl --wall-distance D,... --out DIR",
                                         "no file");
    if (o.flag("--far-field") && o.flag("--near-field"))
        throw nearfield::InvalidArgument("--far-field/--near-field", "at most one of them", "both");
    const nearfield::LightField lf = nearfield::LightField::load(o.positional[0]);
    const std::string out = o.need("--out");
    make_dir(out);
    const auto distances = o.numbers("--wall-distance");
    nlohmann::json record = {
        {"file", o.positional[0]}, {"method", method}, {"walls", nlohmann::json::array()}};
    // The plan: near-field emission inside the distance where the far field's error exceeds
    // the tolerance, the far-field point source beyond it, unless forced either way.
    const double tol = o.number("--far-tolerance", 0.01);
    double d_far = 0;
    if (!o.flag("--far-field") && !o.flag("--near-field")) {
        const double dmax = *std::max_element(distances.begin(), distances.end());
        const double search = std::max(2 * dmax, 1.0);
        d_far = nearfield::far_field_distance(lf, tol, lf.s_distance() * 1.5, search);
        if (d_far >= search)
            std::printf(
                "render: the far field stays worse than %.1f%% RMS of the peak up to %.2f m "
                "(measured on this file)\n",
                100 * tol, search);
        else
            std::printf(
                "render: far field within %.1f%% RMS of the peak beyond %.2f m (measured on this "
                "file)\n",
                100 * tol, d_far);
    }
    for (double d : distances) {
        const bool far = o.flag("--far-field") || (!o.flag("--near-field") && d >= d_far);
        std::printf(
            "render: plan for the wall at %.2f m: one planar receiver, direct light only (a lone "
            "wall sees no other "
            "surface), %s, %s%s\n",
            d, far ? "far-field point source" : "near-field emission",
            method == "quadrature"
                ? (lf.planar() ? "exact quadrature over S" : "Gauss-Legendre quadrature over S")
                : "photon map (signed photons, k-nearest estimate)",
            o.flag("--far-field") || o.flag("--near-field") ? " (forced)" : "");
        nearfield::WallMap w = wall_for(o, d);
        const auto t0 = std::chrono::steady_clock::now();
        const auto xs = w.xs(), ys = w.ys();
        double sec = 0;
        int k_used = 0;
        if (method == "quadrature") {
            w.values = far ? lf.far_field_wall(d, xs, ys) : lf.wall_irradiance(d, xs, ys);
        } else {
            nearfield::RenderPlan plan;
            plan.near_field = !far;
            plan.positive_photons = o.flag("--positive");
            const auto photons = std::uint64_t(o.number("--photons", 1e8));
            nearfield::PhotonStats st;
            const auto rec = nearfield::trace_photons(lf, nearfield::wall_scene(d), plan, photons,
                                                      std::uint64_t(o.number("--seed", 1)), &st);
            // --k: the kernel's photon count; 0 (the default) lets the estimate choose it.
            const double k_arg = o.number("--k", 0);
            if (!(k_arg >= 0 && k_arg <= 1e9))
                throw nearfield::InvalidArgument("--k", "0 (chosen from the photons) or 1..1e9",
                                                 o.get("--k"));
            k_used = nearfield::estimate_wall(rec, 0, int(k_arg), w);
            sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            // A lone planar receiver: the exact quadrature cross-checks the photon estimate.
            nearfield::WallMap q = w;
            q.values = far ? lf.far_field_wall(d, xs, ys) : lf.wall_irradiance(d, xs, ys);
            const auto e = nearfield::compare_walls(w, q, 14.0);
            std::printf(
                "render: %llu photons (%llu on the wall), k = %d%s, sampling %.1f s, Embree "
                "tracing %.1f s (thread time); "
                "photon map vs quadrature within 14 deg: RMS %.3f%%, max %.3f%% of peak\n",
                (unsigned long long)st.emitted, (unsigned long long)st.stored, k_used,
                k_arg == 0 ? " (chosen from the photons)" : "", st.seconds_sampling,
                st.seconds_tracing, 100 * e.rms_rel_peak, 100 * e.max_rel_peak);
        }
        // The render's own time (a photon map's cross-check against the quadrature is not in it).
        if (method == "quadrature")
            sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        nlohmann::json wall = {
            {"distance_m", d}, {"far_field", far}, {"render_s", sec}, {"pixels", {w.nx, w.ny}}};
        if (method == "photons") {
            wall["photons"] = o.number("--photons", 1e8);
            wall["k"] = k_used;
        }
        // What the file measured of each pixel: the EXR's `covered` channel, hatched in the PNG.
        w.covered = lf.wall_coverage(d, xs, ys, far);
        const auto none = std::count(w.covered.begin(), w.covered.end(), 0.0f);
        const auto under_half =
            std::count_if(w.covered.begin(), w.covered.end(), [](float c) { return c < 0.5f; });
        const auto partly =
            std::count_if(w.covered.begin(), w.covered.end(), [](float c) { return c < 1.0f; });
        const std::string path = nearfield::write_wall_map(
            out, w, std::string(far ? "far field" : "near field") + ", " + method);
        std::printf("render: %s in %.2f s\n", path.c_str(), sec);
        wall["path"] = path;
        if (o.values.count("--compare-to")) {
            // The wall as written (float32) against the reference of the same name in DIR:
            // the numbers `compare` gives for these two files.
            const std::string name = path.substr(path.find_last_of('/') + 1);
            const std::string ref = o.get("--compare-to") + "/" + name;
            wall["compare"] =
                compare_record(nearfield::read_wall_map(path), nearfield::read_wall_map(ref), path,
                               ref, o, o.number("--within-deg", 30.0));
        }
        record["walls"].push_back(wall);
        if (partly > 0)
            std::printf(
                "render: coverage (the EXR's `covered` channel): of %zu pixels, %lld receive no "
                "ray the file measured, "
                "%lld fewer than half of them (hatched in the PNG), %lld some unmeasured rays; "
                "what they show there is "
                "what was measured, not darkness\n",
                w.covered.size(), (long long)none, (long long)under_half, (long long)partly);
        if (!far && !o.flag("--no-difference")) {
            // Near against far: the same wall under the far-field point source (exact
            // quadrature of the file's intensity) and the difference map, near − far.
            nearfield::WallMap f = w;
            f.values = lf.far_field_wall(d, xs, ys);
            f.covered = lf.wall_coverage(d, xs, ys, true);
            make_dir(out + "/far-field");
            nearfield::write_wall_map(out + "/far-field", f, "far field, quadrature");
            const std::string dp =
                nearfield::write_difference_map(out, w, f, "near field - far field");
            const double half = o.number("--within-deg", 30.0);
            const auto e = nearfield::compare_walls(f, w, half);
            std::printf(
                "render: near-field effect at %.2f m: far field vs near field within %.0f deg: RMS "
                "%.3f%%, max %.3f%% of "
                "the near-field peak (%s, far field in %s/far-field/)\n",
                d, half, 100 * e.rms_rel_peak, 100 * e.max_rel_peak, dp.c_str(), out.c_str());
        }
    }
    write_json_record(o, record);
    return 0;
}

int cmd_luminance(const std::vector<std::string>& args) {
    const Options o(args, {"--camera", "--look-at", "--fov", "--pixels", "--out-file"}, {});
    if (o.positional.size() != 1)
        throw nearfield::InvalidArgument("luminance", "FILE.nfl --camera X,Y,Z -o OUT", "no file");
    const nearfield::LightField lf = nearfield::LightField::load(o.positional[0]);
    const auto cam = camera<nearfield::PinholeCamera>(o, 10.0);
    const std::string out = o.need("--out-file");
    nearfield::write_luminance_image(out, nearfield::luminance_image(lf, cam));
    std::printf("luminance: %s.exr and %s.png (radiance along %d x %d camera rays)\n", out.c_str(),
                out.c_str(), cam.width, cam.height);
    return 0;
}

int cmd_intensity(const std::vector<std::string>& args) {
    const Options o(args, {"--c-step", "--gamma-step", "--gamma-max", "--out-file"}, {});
    if (o.positional.size() != 1)
        throw nearfield::InvalidArgument("intensity", "FILE.nfl -o TABLE.csv", "no file");
    const nearfield::LightField lf = nearfield::LightField::load(o.positional[0]);
    const double cs = o.number("--c-step", 15.0), gs = o.number("--gamma-step", 5.0),
                 gmax = o.number("--gamma-max", 90.0);
    if (!(cs > 0) || !(gs > 0) || !(gmax >= 0) || !(gmax <= 180))
        throw nearfield::InvalidArgument("--c-step/--gamma-step/--gamma-max",
                                         "steps > 0 and 0 <= gamma-max <= 180", "invalid");
    std::vector<double> c, g;
    for (double a = 0; a < 360 - 1e-9; a += cs) c.push_back(a);
    for (double a = 0; a <= gmax + 1e-9; a += gs) g.push_back(a);
    const auto t = nearfield::intensity_table(lf, c, g);
    const std::string unit = lf.header().units == nearfield::Units::Photometric ? "cd" : "W/sr";
    const std::string out = o.need("--out-file");
    nearfield::write_intensity_csv(out, t, unit);
    std::size_t best = 0;
    for (std::size_t i = 1; i < t.values.size(); ++i)
        if (t.values[i] > t.values[best]) best = i;
    std::printf(
        "intensity: %s (%zu C planes x %zu gamma angles); peak %.6g %s at C %.1f deg, gamma %.1f "
        "deg\n",
        out.c_str(), c.size(), g.size(), t.values[best], unit.c_str(), c[best / g.size()],
        g[best % g.size()]);
    const auto unmeasured = std::count(t.covered.begin(), t.covered.end(), 0);
    if (unmeasured > 0)
        std::printf(
            "intensity: note: %lld of %zu directions lie outside what the file measured: written "
            "as nan, not 0\n",
            (long long)unmeasured, t.values.size());
    return 0;
}

int cmd_import(const std::vector<std::string>& args) {
    const Options o(args,
                    {"--out-file", "--filter-distance", "--screen-distance", "--filter-spacing",
                     "--screen-spacing", "--degree", "--margin", "--half-angle", "--threads",
                     "--tolerance", "--iterations", "--nonnegative-method", "--refine"},
                    {"--nonnegative", "--signed"});
    if (o.positional.size() != 1)
        throw nearfield::InvalidArgument("import", "RAYS.tm25ray -o OUT.nfl", "no ray file");
    nearfield::RayProjectionSettings s;
    s.s_z_m = o.number("--filter-distance", s.s_z_m);
    s.m_z_m = o.number("--screen-distance", s.m_z_m);
    s.s_spacing_m = o.number("--filter-spacing", s.s_spacing_m);
    s.m_spacing_m = o.number("--screen-spacing", s.m_spacing_m);
    s.degree = int(o.number("--degree", s.degree));
    s.margin = int(o.number("--margin", s.margin));
    s.half_angle_deg = o.number("--half-angle", s.half_angle_deg);
    s.threads = int(o.number("--threads", 0));
    s.nonnegative = nonnegative_from(o, s.nonnegative, s.nonnegative_settings);
    s.nonnegative_settings.threads = s.threads;
    const std::string out = o.need("--out-file");
    const auto r = nearfield::import_tm25(o.positional[0], out, s);
    if (r.nonnegative) print_solve("import", r.solve, s.nonnegative_settings);
    for (const auto& w : r.warnings) std::printf("import: warning: %s\n", w.c_str());
    const char* unit = r.photometric ? "lm" : "W";
    if (r.origin_extent_m > 0 || o.values.count("--filter-distance") == 0 ||
        o.values.count("--filter-spacing") == 0)
        std::printf("import: S plane at z = %.4g m, spacing %.4g m%s\n", r.s_z_m, r.s_spacing_m,
                    r.origin_extent_m > 0 ? (" (from the rays: their origins span " +
                                             std::to_string(r.origin_extent_m * 1000) +
                                             " mm across; nearfield::auto_s_plane)")
                                                .c_str()
                                          : "");
    std::printf(
        "import: %s -> %s: %llu of %llu rays projected (%.4g of %.4g %s; the rest beyond %.0f deg "
        "of +z), "
        "%lld x %lld x %lld x %lld coefficients, flux %.6g %s, in %.2f s\n",
        o.positional[0].c_str(), out.c_str(), (unsigned long long)r.used,
        (unsigned long long)r.rays, r.flux_used, r.flux_in, unit, s.half_angle_deg,
        (long long)r.counts[0], (long long)r.counts[1], (long long)r.counts[2],
        (long long)r.counts[3], r.flux, unit, r.seconds);
    return 0;
}

int cmd_export(const std::vector<std::string>& args) {
    const Options o(args,
                    {"--ies", "--ldt", "--tm25", "--rays", "--seed", "--c-step", "--gamma-step",
                     "--gamma-max", "--efficacy", "--name", "--flux-tolerance", "--height"},
                    {"--clamp"});
    if (o.positional.size() != 1)
        throw nearfield::InvalidArgument(
            "export", "FILE.nfl --ies OUT.ies | --ldt OUT.ldt | --tm25 OUT.tm25ray", "no file");
    const nearfield::LightField lf = nearfield::LightField::load(o.positional[0]);
    if (o.values.count("--ldt")) {
        nearfield::EulumdatExportOptions e;
        e.c_step_deg = o.number("--c-step", e.c_step_deg);
        e.gamma_step_deg = o.number("--gamma-step", e.gamma_step_deg);
        e.efficacy_lm_per_w = o.number("--efficacy", 0.0);
        e.flux_tolerance = o.number("--flux-tolerance", e.flux_tolerance);
        e.height_mm = 1000 * o.number("--height", 0.0);
        e.luminaire = o.get("--name", o.positional[0]);
        const auto f = nearfield::export_eulumdat(lf, o.get("--ldt"), e);
        std::printf(
            "export: %s (EULUMDAT, %zu C-planes x %zu gamma angles%s in cd/klm of %.6g lm, the "
            "table holding %.2f%% of it; "
            "optical axis = nadir)\n",
            o.get("--ldt").c_str(), f.c_deg.size(), f.gamma_deg.size(),
            e.c_step_deg > 0 && e.gamma_step_deg > 0 ? "" : ", steps chosen for the beam",
            f.lamp_flux_lm, 100 * f.flux_ratio);
        if (f.clamped_values)
            std::printf(
                "export: warning: %zu negative intensities of the signed light field written as 0 "
                "(%.2f%% of the table's flux); "
                "convert with --nonnegative for a table without clamping\n",
                f.clamped_values, 100 * f.clamped_flux_fraction);
        if (f.uncovered_values)
            std::printf(
                "export: note: %zu of %zu directions of the table lie outside what the file "
                "measured (beyond gamma %.4g deg "
                "at most): their 0 is not measured darkness\n",
                f.uncovered_values, f.cd_per_klm.size(), f.covered_gamma_max_deg);
        if (!o.values.count("--ies") && !o.values.count("--tm25")) return 0;
    }
    if (o.values.count("--tm25")) {
        const std::string out = o.get("--tm25");
        const double n = o.number("--rays", 1e6);
        if (!(n >= 1) || n != std::floor(n) || n > 1e10)
            throw nearfield::InvalidArgument("--rays", "a whole number >= 1", o.get("--rays"));
        const auto r =
            nearfield::export_tm25(lf, out, std::uint64_t(n), std::uint64_t(o.number("--seed", 1)),
                                   o.get("--name", o.positional[0]), o.flag("--clamp"));
        double sum = 0;
        for (std::size_t i = 0; i < r.n_rays; ++i) sum += r.flux(i);
        std::printf(
            "export: %s (IES TM-25, %llu rays drawn as %s, %.6g %s in all against the file's %.6g "
            "(%+.2f%%), positions in mm on S)\n",
            out.c_str(), (unsigned long long)r.n_rays,
            lf.nonnegative() ? "L" : "max(L, 0) of a signed file", sum,
            r.photometric() ? "lm" : "W", lf.flux(), 100 * (sum / lf.flux() - 1));
        if (!o.values.count("--ies")) return 0;
    }
    nearfield::IesExportOptions opt;
    opt.c_step_deg = o.number("--c-step", opt.c_step_deg);
    opt.gamma_step_deg = o.number("--gamma-step", opt.gamma_step_deg);
    opt.gamma_max_deg = o.number("--gamma-max", opt.gamma_max_deg);
    opt.efficacy_lm_per_w = o.number("--efficacy", 0.0);
    opt.flux_tolerance = o.number("--flux-tolerance", opt.flux_tolerance);
    opt.height_m = o.number("--height", 0.0);
    opt.luminaire = o.get("--name", o.positional[0]);
    const std::string out = o.need("--ies");
    const nearfield::IesFile f = nearfield::export_ies(lf, out, opt);
    const double peak = *std::max_element(f.candela.begin(), f.candela.end());
    std::printf(
        "export: %s (IES LM-63-2002, type C, %zu vertical x %zu horizontal angles%s, peak %.6g cd, "
        "the table holding %.2f%% "
        "of the file's flux; optical axis = nadir)\n",
        out.c_str(), f.vertical_deg.size(), f.horizontal_deg.size(),
        opt.c_step_deg > 0 && opt.gamma_step_deg > 0 ? "" : ", steps chosen for the beam", peak,
        100 * f.flux_ratio);
    if (f.clamped_values)
        std::printf(
            "export: warning: %zu negative intensities of the signed light field written as 0 "
            "(%.2f%% of the table's flux); "
            "convert with --nonnegative for a table without clamping\n",
            f.clamped_values, 100 * f.clamped_flux_fraction);
    if (f.uncovered_values)
        std::printf(
            "export: note: %zu of %zu directions of the table lie outside what the file measured "
            "(beyond gamma %.4g deg "
            "at most): their 0 is not measured darkness\n",
            f.uncovered_values, f.candela.size(), f.covered_gamma_max_deg);
    return 0;
}

namespace {

// TEST against REFERENCE where users look: the lit region, the part the test's file measured
// (when it says), the cut-off on the lines of --cut-off; printed, and returned as the JSON
// record. `compare` and `render --compare-to` both call it.
nlohmann::json compare_record(const nearfield::WallMap& a, const nearfield::WallMap& b,
                              const std::string& test_name, const std::string& reference_name,
                              const Options& o, double deg) {
    const auto e = nearfield::compare_walls(a, b, deg, o.number("--lit-threshold", 0.05));
    std::printf(
        "compare: %s vs %s: lit region (reference > %g%% of its peak, %d pixels): RMS %.4f%% of "
        "peak, max %.4f%% of peak, "
        "peak ratio %.4f; within %.1f deg: RMS %.4f%% of peak, max %.4f%% of peak (peak %.6g, %d "
        "pixels)\n",
        test_name.c_str(), reference_name.c_str(), 100 * e.lit_threshold, e.lit_pixels,
        100 * e.rms_lit, 100 * e.max_lit, e.peak_ratio, deg, 100 * e.rms_rel_peak,
        100 * e.max_rel_peak, e.peak, e.pixels);
    auto errors = [](const nearfield::WallError& x) {
        return nlohmann::json{{"lit_pixels", x.lit_pixels},
                              {"rms_lit_pct", 100 * x.rms_lit},
                              {"max_lit_pct", 100 * x.max_lit},
                              {"peak_ratio", x.peak_ratio},
                              {"rms_within_pct", 100 * x.rms_rel_peak},
                              {"max_within_pct", 100 * x.max_rel_peak},
                              {"peak", x.peak}};
    };
    nlohmann::json record = {
        {"test", test_name}, {"reference", reference_name}, {"lit_threshold", e.lit_threshold},
        {"within_deg", deg}, {"distance_m", b.distance_m},  {"lit", errors(e)}};
    if (!a.covered.empty()) {
        // The test wall says what its file measured: the same over that part alone.
        int left = 0;
        const auto c =
            nearfield::compare_walls_covered(a, b, deg, o.number("--lit-threshold", 0.05), &left);
        std::printf(
            "compare: measured part (the test's covered = 1; %d lit pixels of the reference "
            "outside it): lit region "
            "%d pixels: RMS %.4f%% of peak, max %.4f%% of peak, peak ratio %.4f\n",
            left, c.lit_pixels, 100 * c.rms_lit, 100 * c.max_lit, c.peak_ratio);
        record["measured_part"] = errors(c);
        record["measured_part"]["uncovered_lit_pixels"] = left;
    }
    if (o.values.count("--cut-off")) {
        // A headlight's cut-off along vertical lines at these horizontal angles (wall_map.h).
        std::vector<double> lines;
        std::stringstream ss(o.get("--cut-off"));
        for (std::string t; std::getline(ss, t, ',');) {
            char* end = nullptr;
            const double v = std::strtod(t.c_str(), &end);
            if (t.empty() || *end != '\0' || !std::isfinite(v))
                throw nearfield::InvalidArgument("--cut-off",
                                                 "horizontal angles in degrees, comma separated",
                                                 o.get("--cut-off"));
            lines.push_back(v);
        }
        const auto c = nearfield::compare_cut_offs(
            a, b, lines, o.number("--cut-off-floor", nearfield::kCutOffFloor));
        for (std::size_t i = 0; i < lines.size(); ++i) {
            const auto &t = c.test[i], &r = c.reference[i];
            if (!r.found || !t.found) {
                std::printf("compare: cut-off at %+.2f deg: %s\n", lines[i],
                            r.found ? "none in the test wall" : "none in the reference");
                continue;
            }
            std::printf(
                "compare: cut-off at %+.2f deg: position %+.3f deg (reference %+.3f, error %+.3f), "
                "sharpness G %.3f "
                "(reference %.3f, ratio %.3f)\n",
                lines[i], t.position_deg, r.position_deg, t.position_deg - r.position_deg,
                t.sharpness, r.sharpness, t.sharpness / r.sharpness);
        }
        std::printf(
            "compare: cut-off over %d lines: position error at most %.3f deg, sharpness ratio %.3f "
            "to %.3f\n",
            c.lines, c.max_position_error_deg, c.min_sharpness_ratio, c.max_sharpness_ratio);
        record["cut_off"] = {{"lines", c.lines},
                             {"max_position_error_deg", c.max_position_error_deg},
                             {"min_sharpness_ratio", c.min_sharpness_ratio},
                             {"max_sharpness_ratio", c.max_sharpness_ratio}};
    }
    return record;
}

}  // namespace

int cmd_compare(const std::vector<std::string>& args) {
    const Options o(
        args,
        {"--within-deg", "--lit-threshold", "--cut-off", "--cut-off-floor", "--bin", "--json"},
        {"--angular"});
    if (o.positional.size() != 2)
        throw nearfield::InvalidArgument(
            "compare", "TEST.exr REFERENCE.exr [--within-deg A] [--angular] [--cut-off X1,X2,...]",
            "wrong arguments");
    auto a = nearfield::read_wall_map(o.positional[0]);
    auto b = nearfield::read_wall_map(o.positional[1]);
    if (o.values.count("--bin")) {
        // Both walls averaged over the same blocks (a reference splatted from a finite ray set).
        const double n = o.number("--bin", 1);
        if (!(n >= 1 && n <= 4096) || n != std::floor(n))
            throw nearfield::InvalidArgument("--bin", "a whole number of pixels >= 1",
                                             o.get("--bin"));
        a = nearfield::bin_wall(a, int(n));
        b = nearfield::bin_wall(b, int(n));
    }
    if (o.flag("--angular")) {
        // Walls at different distances with the same angular pixel grid: compare E·D², the
        // angular pattern a far-field source would keep at every distance.
        for (double& v : a.values) v *= a.distance_m * a.distance_m;
        for (double& v : b.values) v *= b.distance_m * b.distance_m;
        a.distance_m = b.distance_m;
    }
    const double deg = o.number("--within-deg", 14.0);
    write_json_record(o, compare_record(a, b, o.positional[0], o.positional[1], o, deg));
    return 0;
}

int cmd_profile(const std::vector<std::string>& args) {
    const Options o(args, {"--x-deg", "--labels", "--out-file"}, {});
    if (o.positional.empty())
        throw nearfield::InvalidArgument(
            "profile", "REFERENCE.exr [TEST.exr ...] [--x-deg X] [--labels A,B,...] -o PROFILE.csv",
            "no wall");
    std::vector<nearfield::WallMap> walls;
    for (const auto& p : o.positional) walls.push_back(nearfield::read_wall_map(p));
    for (std::size_t i = 1; i < walls.size(); ++i)
        if (walls[i].nx != walls[0].nx || walls[i].ny != walls[0].ny ||
            walls[i].extent_m != walls[0].extent_m)
            throw nearfield::InvalidArgument(
                o.positional[i], "the reference's pixel grid and extent", "another grid");
    std::vector<std::string> labels;
    if (o.values.count("--labels")) {
        std::stringstream ss(o.get("--labels"));
        for (std::string t; std::getline(ss, t, ',');) labels.push_back(t);
        if (labels.size() != walls.size())
            throw nearfield::InvalidArgument(
                "--labels", std::to_string(walls.size()) + " comma-separated names",
                o.get("--labels"));
    } else {
        for (const auto& p : o.positional) labels.push_back(p);
    }
    // The vertical line through the reference's hot spot unless asked otherwise: it crosses
    // a headlight's cut-off just above the spot.
    const double x =
        o.values.count("--x-deg") ? o.number("--x-deg", 0) : nearfield::hot_spot_x_deg(walls[0]);
    std::vector<nearfield::WallProfile> prof;
    for (const auto& w : walls) prof.push_back(nearfield::vertical_profile(w, x));
    const auto cut = nearfield::find_cut_off(walls[0], prof[0].x_deg);
    const std::string out = o.need("--out-file");
    nearfield::write_text_file(out, [&](std::ostream& f) {
        f << "# vertical profile of wall maps at " << walls[0].distance_m
          << " m, column at x = " << prof[0].x_deg
          << " deg; E in the maps' units (W/m^2 or lx); reference cut-off at beta = "
          << (cut.found ? std::to_string(cut.position_deg) : std::string("none")) << " deg\n";
        f << "beta_deg";
        for (const auto& l : labels) f << ',' << l;
        f << '\n';
        f.precision(9);
        for (std::size_t r = 0; r < prof[0].beta_deg.size(); ++r) {
            f << prof[0].beta_deg[r];
            for (const auto& p : prof) f << ',' << p.values[r];
            f << '\n';
        }
    });
    std::printf(
        "profile: %s (x = %.3f deg, %zu rows, %zu walls%s)\n", out.c_str(), prof[0].x_deg,
        prof[0].beta_deg.size(), walls.size(),
        cut.found ? (", reference cut-off at " + std::to_string(cut.position_deg) + " deg").c_str()
                  : "");
    return 0;
}
