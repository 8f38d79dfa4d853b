// The subcommands that make and measure light fields: simulate, ground-truth, convert,
// import, export, intensity, compare, profile (render and luminance: render.cpp).
#include "commands.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>

#include "arguments.h"
#include "common.h"
#include "nearfield/converter.h"
#include "nearfield/far_field.h"
#include "nearfield/interchange/eulumdat.h"
#include "nearfield/interchange/ies.h"
#include "nearfield/interchange/tm25.h"
#include "nearfield/light_field.h"
#include "nearfield/output_file.h"
#include "nearfield/ray_projection.h"
#include "nearfield/simulator/ground_truth.h"
#include "nearfield/simulator/rig_knobs.h"
#include "nearfield/text_file.h"
#include "nearfield/wall_image.h"
#include "nearfield/wall_map.h"

namespace nearfield::cli {

namespace {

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

struct SimulateArgs {
    LuminaireArgs luminaire;
    nearfield::RigKnobs knobs;  // the rig's knobs (rig_knobs.h decides what each rig takes)
    std::vector<double> screen_size_m, screen_pixels;
    std::string out, json;
};

// --rig, --preset and the knobs over the preset, each unset unless given.
void add_rig_knobs(CLI::App& c, SimulateArgs& a) {
    nearfield::RigKnobs& k = a.knobs;
    c.add_option("--rig", k.rig, "planar or cylindrical")->capture_default_str();
    c.add_option("--preset", k.preset, "small, paper or headlight")->capture_default_str();
    add_value(c, "--seed", k.seed, "the rays' seed");
    add_knob(c, "--rays", k.rays, "rays traced", "(preset)");
    add_value(c, "--threads", k.threads, "0: the default (threads.h)");
    add_knob(c, "--slide-range", k.slide_range, "the filter slide's range", "(preset)");
    add_knob(c, "--margin", k.margin, "filter positions beyond the footprint, each side",
             "(preset)");
    add_knob(c, "--filter-distance", k.filter_distance_m, "planar: the filter plane S (m)",
             "(preset)");
    add_knob(c, "--filter-spacing", k.filter_spacing_m, "planar: filter knot spacing (m)",
             "(preset)");
    add_knob(c, "--screen-distance", k.screen_distance_m, "planar: the screen plane M (m)",
             "(preset)");
    add_knob(c, "--screen-spacing", k.screen_spacing_m, "planar: screen knot spacing (m)",
             "(preset)");
    add_knob(c, "--degree", k.degree, "planar: the filter and screen bases' degree", "(preset)");
    add_numbers(c, "--screen-size", a.screen_size_m, "planar: the screen (m)", "W,H", 2)
        ->default_str("(preset)");
    add_numbers(c, "--screen-pixels", a.screen_pixels, "planar: the camera's pixels", "NX,NY", 2)
        ->check(whole_number<int>())
        ->default_str("(preset)");
    CLI::Option* noise =
        c.add_flag("--camera-noise", k.camera_noise, "planar: shot and read noise, bracketed");
    add_knob(c, "--full-well", k.full_well_e, "the camera's full well (e-)", "(preset)")
        ->needs(noise);
    add_knob(c, "--read-noise", k.read_noise_e, "the camera's read noise (e-)", "(preset)")
        ->needs(noise);
    add_knob(c, "--projection", k.projection,
             "cylindrical: radial, perpendicular, unprojected or curved", "(preset)");
    add_knob(c, "--position", k.position, "cylindrical: tangent or inner", "(preset)");
    add_knob(c, "--screen", k.screen, "cylindrical: planar or curved", "(preset)");
}

int run_simulate(SimulateArgs& a) {
    nearfield::RigKnobs& knobs = a.knobs;
    if (!a.screen_size_m.empty())
        knobs.screen_size_m = std::array<double, 2>{a.screen_size_m[0], a.screen_size_m[1]};
    if (!a.screen_pixels.empty())
        knobs.screen_pixels = std::array<int, 2>{int(a.screen_pixels[0]), int(a.screen_pixels[1])};
    const std::string& out = a.out;
    nearfield::OutputPlan()
        .input(a.luminaire.spec.ray_file, "--ray-file")
        .output(out + "/manifest.json", "the manifest")
        .output(a.json, "--json")
        .check();
    const auto lum = a.luminaire.make("simulate");
    const nearfield::OutputFolder folder(out);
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
    write_json_record(a.json, j);
    return 0;
}

}  // namespace

Command add_simulate(CLI::App& app) {
    auto a = std::make_shared<SimulateArgs>();
    CLI::App* c = app.add_subcommand(
        "simulate", "the virtual rig's acquisition of a luminaire: images and manifest.json");
    a->luminaire.add_to(*c);
    add_rig_knobs(*c, *a);
    add_json_option(*c, a->json);
    c->add_option("--out", a->out, "the acquisition's folder")->required()->type_name("DIR");
    return {c, [a] { return run_simulate(*a); }};
}

namespace {

struct GroundTruthArgs {
    LuminaireArgs luminaire;
    WallArgs wall;
    std::vector<double> distances, wide_distances;
    // The library's defaults (ground_truth.h), shown in --help.
    std::uint64_t rays = nearfield::kGroundTruthRays, seed = nearfield::kGroundTruthSeed;
    std::string out;
    // --camera: what a camera sees of the luminaire itself (ground_truth_view).
    nearfield::PinholeCamera camera;
    std::vector<double> camera_at, look_at{0, 0, 0};
};

int run_ground_truth(const GroundTruthArgs& a) {
    // Two distances of one centimetre name one file (wall_basename): refused before tracing.
    nearfield::OutputPlan files;
    files.input(a.luminaire.spec.ray_file, "--ray-file");
    for (const auto* ds : {&a.distances, &a.wide_distances})
        for (double d : *ds) nearfield::plan_wall_map(files, a.out, d);
    if (!a.camera_at.empty())
        files.output(a.out + "/view.exr", "the camera view")
            .output(a.out + "/view.png", "the camera view (PNG)");
    files.check();
    const auto lum = a.luminaire.make("ground-truth");
    if (!a.camera_at.empty()) {
        // The camera's view of the lamp, traced back into its geometry (no rays to draw).
        nearfield::PinholeCamera cam = a.camera;
        cam.position = {a.camera_at[0], a.camera_at[1], a.camera_at[2]};
        cam.look_at = {a.look_at[0], a.look_at[1], a.look_at[2]};
        cam.height = cam.width;
        const nearfield::LuminanceImage view = nearfield::ground_truth_view(*lum, cam);
        const nearfield::OutputFolder folder(a.out);
        nearfield::write_luminance_image(a.out + "/view", view);
        std::printf(
            "ground-truth: %s/view.exr and .png (the camera's rays traced back into the "
            "luminaire, %d x %d pixels, 4 x 4 samples each)\n",
            a.out.c_str(), cam.width, cam.height);
        if (a.distances.empty() && a.wide_distances.empty()) return 0;
    }
    std::vector<nearfield::WallMap> shapes;
    for (double d : a.distances) shapes.push_back(a.wall.wall(d));
    // Walls of the default shape (±30°, 241 x 241) traced by the same rays as the windowed
    // ones: near and far walls from one pass instead of two (the demo's ground truth).
    for (double d : a.wide_distances) shapes.push_back(nearfield::make_wall(d));
    if (shapes.empty())
        throw nearfield::InvalidArgument("--wall-distance",
                                         "at least one wall distance, or --camera", "none");
    const nearfield::OutputFolder folder(a.out);
    const auto walls = nearfield::ground_truth_on_walls(*lum, std::move(shapes), a.rays, a.seed);
    for (const auto& w : walls) {
        const std::string path =
            nearfield::write_wall_map(a.out, w, "ground truth: " + lum->describe_json());
        double peak = 0;
        for (double v : w.values) peak = std::max(peak, v);
        std::printf("ground-truth: %s (peak %.6g W/m^2)\n", path.c_str(), peak);
    }
    return 0;
}

}  // namespace

Command add_ground_truth(CLI::App& app) {
    auto a = std::make_shared<GroundTruthArgs>();
    CLI::App* c = app.add_subcommand("ground-truth",
                                     "the luminaire's walls traced directly (no light field)");
    a->luminaire.add_to(*c);
    add_numbers(*c, "--wall-distance", a->distances, "walls at these distances (m)", "D[,D...]");
    add_numbers(*c, "--wide-wall-distance", a->wide_distances,
                "also walls of ±30°, 241 x 241 pixels, traced by the same rays", "D[,D...]");
    CLI::Option* pixels =
        add_knob(*c, "--pixels", a->wall.pixels, "the wall's N x N pixels over ±30°",
                 std::to_string(default_wall_pixels()));
    a->wall.add_to(*c, pixels);
    add_value(*c, "--rays", a->rays, "rays traced");
    add_value(*c, "--seed", a->seed, "the rays' seed");
    add_numbers(*c, "--camera", a->camera_at,
                "also DIR/view.exr: what a pinhole camera here sees of the luminaire itself (m, "
                "luminaire frame; as `luminance` renders a file's)",
                "X,Y,Z", 3);
    add_numbers(*c, "--look-at", a->look_at, "the camera's target", "X,Y,Z", 3);
    add_value(*c, "--fov", a->camera.fov_deg, "the camera's horizontal field of view (deg)");
    add_value(*c, "--camera-pixels", a->camera.width, "the camera's N x N pixels");
    c->add_option("--out", a->out, "the walls' folder")->required()->type_name("DIR");
    return {c, [a] { return run_ground_truth(*a); }};
}

namespace {

struct ConvertArgs {
    std::string manifest, out, json, storage;
    nearfield::ConvertOptions options;
    NonnegativeArgs nonnegative;
};

int run_convert(ConvertArgs& a) {
    nearfield::ConvertOptions& opt = a.options;
    a.nonnegative.apply(opt.nonnegative_settings);
    const std::string& out = a.out;
    opt.sample_type = nearfield::sample_type_from_name(a.storage, "--storage");
    const std::string& storage = a.storage;
    nearfield::OutputPlan files;
    files.input(a.manifest, "the manifest");
    for (const std::string& p :
         nearfield::manifest_image_paths(nearfield::read_manifest(a.manifest)))
        files.input(p, "an image of the manifest");
    files.output(out, "-o").output(a.json, "--json").check();
    const auto r = nearfield::convert_acquisition(a.manifest, out, opt);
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
    write_json_record(a.json, {{"images", r.images},
                               {"counts", {r.counts[0], r.counts[1], r.counts[2], r.counts[3]}},
                               {"dual", opt.dual},
                               {"nonnegative", r.nonnegative},
                               {"storage", storage},
                               {"convert_s", r.seconds},
                               {"nonnegative_iterations", r.solve.iterations},
                               {"nonnegative_converged", r.solve.converged},
                               {"nonnegative_method", nearfield::to_string(r.solve.method)},
                               {"nonnegative_residual", r.solve.residual},
                               {"nonnegative_measurement_residual", r.solve.measurement_residual},
                               {"flux", r.flux},
                               {"negative_fraction", r.negative_fraction},
                               {"abs_flux_ratio", r.abs_flux_ratio},
                               {"file", out}});
    return 0;
}

}  // namespace

Command add_convert(CLI::App& app) {
    auto a = std::make_shared<ConvertArgs>();
    nearfield::ConvertOptions& opt = a->options;
    CLI::App* c = app.add_subcommand("convert", "an acquisition into a .nfl light field");
    c->add_option("MANIFEST.json", a->manifest, "the acquisition's manifest")->required();
    c->add_option("-o,--out-file", a->out, "the light field written")
        ->required()
        ->type_name("FILE.nfl");
    c->add_option("--dual", opt.dual, "the dual basis: exact, taps=K or taps=K,renormalised")
        ->type_name("exact|taps=K")
        ->capture_default_str();
    a->storage = nearfield::to_string(opt.sample_type);
    c->add_option("--storage", a->storage, "how the file stores coefficients (half: 2 bytes)")
        ->type_name("float32|half")  // the format library decides (sample_type_from_name)
        ->capture_default_str();
    add_value(*c, "--threads", opt.threads, "0: hardware concurrency");
    a->nonnegative.add_to(*c, opt.nonnegative, opt.nonnegative_settings);
    add_json_option(*c, a->json);
    return {c, [a] { return run_convert(*a); }};
}

namespace {

struct ImportArgs {
    std::string rays, out;
    nearfield::RayProjectionSettings settings;
    NonnegativeArgs nonnegative;
};

int run_import(ImportArgs& a) {
    nearfield::RayProjectionSettings& s = a.settings;
    a.nonnegative.apply(s.nonnegative_settings);
    const std::string& out = a.out;
    nearfield::OutputPlan().input(a.rays, "the ray file").output(out, "-o").check();
    const auto r = nearfield::import_tm25(a.rays, out, s);
    if (r.nonnegative) print_solve("import", r.solve, s.nonnegative_settings);
    for (const auto& w : r.warnings) std::printf("import: warning: %s\n", w.c_str());
    const char* unit = r.photometric ? "lm" : "W";
    // The S plane when the rays chose it.
    if (r.origin_extent_m > 0 || a.settings.s_z_m == 0 || a.settings.s_spacing_m == 0)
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
        a.rays.c_str(), out.c_str(), (unsigned long long)r.used, (unsigned long long)r.rays,
        r.flux_used, r.flux_in, unit, s.half_angle_deg, (long long)r.counts[0],
        (long long)r.counts[1], (long long)r.counts[2], (long long)r.counts[3], r.flux, unit,
        r.seconds);
    return 0;
}

}  // namespace

Command add_import(CLI::App& app) {
    auto a = std::make_shared<ImportArgs>();
    nearfield::RayProjectionSettings& s = a->settings;
    CLI::App* c =
        app.add_subcommand("import", "a TM-25 ray file projected onto the basis directly (no rig)");
    c->add_option("RAYS.tm25ray", a->rays, "the ray file")->required();
    c->add_option("-o,--out-file", a->out, "the light field written")
        ->required()
        ->type_name("FILE.nfl");
    add_value(*c, "--filter-distance", s.s_z_m, "the S plane (m); 0: from the rays");
    add_value(*c, "--screen-distance", s.m_z_m, "the M plane (m)");
    add_value(*c, "--filter-spacing", s.s_spacing_m, "knot spacing on S (m); 0: from the rays");
    add_value(*c, "--screen-spacing", s.m_spacing_m, "knot spacing on M (m)");
    add_value(*c, "--degree", s.degree, "the basis' degree on all four axes");
    add_value(*c, "--margin", s.margin, "functions beyond the rays' footprint, each side");
    add_value(*c, "--half-angle", s.half_angle_deg, "rays farther from +z are left out (deg)");
    add_value(*c, "--threads", s.threads, "0: hardware concurrency");
    a->nonnegative.add_to(*c, s.nonnegative, s.nonnegative_settings);
    return {c, [a] { return run_import(*a); }};
}

namespace {

// Export's tables share their grid and photometry options: given once, into the IES
// options, and copied into EULUMDAT's (whose defaults are the same: eulumdat.h, ies.h).
struct ExportArgs {
    std::string file, ies, ldt, tm25, name;
    nearfield::IesExportOptions table;
    std::uint64_t rays = 1000000;                     // the ray file's (the CLI's choice)
    std::uint64_t seed = nearfield::kExportTm25Seed;  // the library's default (tm25.h)
    bool clamp = false;
};

// The table's flux by the readers' other rules (far_field.h, TableFluxRules), after the exact.
std::string other_rules(const nearfield::TableFluxRules& r) {
    char b[160];
    std::snprintf(b, sizeof b,
                  " (exactly; %.2f%% by the trapezoid in gamma, %.2f%% by zones, %.2f%% by the "
                  "planes' mean)",
                  100 * r.trapezoid, 100 * r.zonal, 100 * r.plane_mean);
    return b;
}

void export_ldt(const nearfield::LightField& lf, const ExportArgs& a) {
    nearfield::EulumdatExportOptions e;
    e.c_step_deg = a.table.c_step_deg;
    e.gamma_step_deg = a.table.gamma_step_deg;
    e.efficacy_lm_per_w = a.table.efficacy_lm_per_w;
    e.flux_tolerance = a.table.flux_tolerance;
    e.height_mm = 1000 * a.table.height_m;
    e.luminaire = a.name.empty() ? a.file : a.name;
    const auto f = nearfield::export_eulumdat(lf, a.ldt, e);
    std::printf(
        "export: %s (EULUMDAT, %zu C-planes x %zu gamma angles%s in cd/klm of %.6g lm, the "
        "table holding %.2f%% of it%s; "
        "optical axis = nadir)\n",
        a.ldt.c_str(), f.c_deg.size(), f.gamma_deg.size(),
        e.c_step_deg > 0 && e.gamma_step_deg > 0 ? "" : ", steps chosen for the beam",
        f.lamp_flux_lm, 100 * f.flux_ratio, other_rules(f.flux_ratios).c_str());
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
}

void export_tm25(const nearfield::LightField& lf, const ExportArgs& a) {
    const auto r = nearfield::export_tm25(lf, a.tm25, a.rays, a.seed,
                                          a.name.empty() ? a.file : a.name, a.clamp);
    double sum = 0;
    for (std::size_t i = 0; i < r.n_rays; ++i) sum += r.flux(i);
    std::printf(
        "export: %s (IES TM-25, %llu rays drawn as %s, %.6g %s in all against the file's %.6g "
        "(%+.2f%%), positions in mm on S)\n",
        a.tm25.c_str(), (unsigned long long)r.n_rays,
        lf.nonnegative() ? "L" : "max(L, 0) of a signed file", sum, r.photometric() ? "lm" : "W",
        lf.flux(), 100 * (sum / lf.flux() - 1));
}

void export_ies(const nearfield::LightField& lf, const ExportArgs& a) {
    nearfield::IesExportOptions opt = a.table;
    opt.luminaire = a.name.empty() ? a.file : a.name;
    const std::string& out = a.ies;
    const nearfield::IesFile f = nearfield::export_ies(lf, out, opt);
    const double peak = *std::max_element(f.candela.begin(), f.candela.end());
    std::printf(
        "export: %s (IES LM-63-2002, type C, %zu vertical x %zu horizontal angles%s, peak %.6g cd, "
        "the table holding %.2f%% "
        "of the file's flux%s; optical axis = nadir)\n",
        out.c_str(), f.vertical_deg.size(), f.horizontal_deg.size(),
        opt.c_step_deg > 0 && opt.gamma_step_deg > 0 ? "" : ", steps chosen for the beam", peak,
        100 * f.flux_ratio, other_rules(f.flux_ratios).c_str());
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
}

// In the order the tool has always written them: EULUMDAT, TM-25, IES.
int run_export(const ExportArgs& a) {
    nearfield::OutputPlan()
        .input(a.file, "FILE.nfl")
        .output(a.ldt, "--ldt")
        .output(a.tm25, "--tm25")
        .output(a.ies, "--ies")
        .check();
    const nearfield::LightField lf = nearfield::LightField::load(a.file);
    if (!a.ldt.empty()) export_ldt(lf, a);
    if (!a.tm25.empty()) export_tm25(lf, a);
    if (!a.ies.empty()) export_ies(lf, a);
    return 0;
}

}  // namespace

Command add_export(CLI::App& app) {
    auto a = std::make_shared<ExportArgs>();
    nearfield::IesExportOptions& t = a->table;
    CLI::App* c = app.add_subcommand(
        "export", "the far field as IES LM-63-2002 or EULUMDAT (optical axis = nadir), or rays");
    c->add_option("FILE.nfl", a->file, "the light field")->required();
    CLI::App* outputs = c->add_option_group("outputs", "the files written");
    outputs->add_option("--ies", a->ies, "IES LM-63-2002, type C photometry")->type_name("OUT.ies");
    outputs->add_option("--ldt", a->ldt, "EULUMDAT")->type_name("OUT.ldt");
    outputs->add_option("--tm25", a->tm25, "IES TM-25 rays drawn from the light field")
        ->type_name("OUT.tm25ray");
    outputs->require_option(1, 0);
    add_value(*c, "--c-step", t.c_step_deg, "table: C-plane step (deg); 0: chosen for the beam");
    add_value(*c, "--gamma-step", t.gamma_step_deg,
              "table: gamma step (deg); 0: chosen for the beam");
    add_value(*c, "--gamma-max", t.gamma_max_deg, "IES: the largest gamma (deg)");
    add_knob(*c, "--efficacy", t.efficacy_lm_per_w, "table: lm per W of a radiometric file",
             "none: a radiometric file refused");
    add_value(*c, "--flux-tolerance", t.flux_tolerance,
              "table: the share of the flux the table may miss");
    add_value(*c, "--height", t.height_m, "table: the luminous opening's height (m)");
    c->add_option("--name", a->name, "the luminaire's name in the file")->default_str("FILE.nfl");
    c->add_option("--rays", a->rays, "TM-25: rays drawn")
        ->transform(whole_number(1, 1e10, "a whole number >= 1"))
        ->capture_default_str();
    add_value(*c, "--seed", a->seed, "TM-25: the rays' seed");
    c->add_flag("--clamp", a->clamp, "TM-25: draw max(L, 0) of a signed file");
    return {c, [a] { return run_export(*a); }};
}

namespace {

struct IntensityArgs {
    std::string file, out;
    double c_step_deg = 15, gamma_step_deg = 5, gamma_max_deg = 90;
};

int run_intensity(const IntensityArgs& a) {
    nearfield::OutputPlan().input(a.file, "FILE.nfl").output(a.out, "-o").check();
    const nearfield::LightField lf = nearfield::LightField::load(a.file);
    const auto t = nearfield::intensity_grid(lf, a.c_step_deg, a.gamma_step_deg, a.gamma_max_deg);
    const std::vector<double>&c = t.c_deg, &g = t.gamma_deg;
    const std::string unit = lf.header().units == nearfield::Units::Photometric ? "cd" : "W/sr";
    const std::string& out = a.out;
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

}  // namespace

Command add_intensity(CLI::App& app) {
    auto a = std::make_shared<IntensityArgs>();
    CLI::App* c = app.add_subcommand(
        "intensity",
        "far-field intensity on a (C, gamma) grid as CSV, gamma from the optical axis");
    c->add_option("FILE.nfl", a->file, "the light field")->required();
    c->add_option("-o,--out-file", a->out, "the table written")->required()->type_name("TABLE.csv");
    add_value(*c, "--c-step", a->c_step_deg, "C-plane step (deg)");
    add_value(*c, "--gamma-step", a->gamma_step_deg, "gamma step (deg)");
    add_value(*c, "--gamma-max", a->gamma_max_deg, "the largest gamma (deg)");
    return {c, [a] { return run_intensity(*a); }};
}

namespace {

struct CompareWallsArgs {
    std::string test, reference, json;
    CompareArgs compare;
    double within_deg = 14;
    int bin = 0;  // 0: no binning
    bool angular = false;
};

int run_compare(const CompareWallsArgs& o) {
    nearfield::OutputPlan()
        .input(o.test, "TEST.exr")
        .input(o.reference, "REFERENCE.exr")
        .output(o.json, "--json")
        .check();
    auto a = nearfield::read_wall_map(o.test);
    auto b = nearfield::read_wall_map(o.reference);
    if (o.bin > 0) {
        // Both walls averaged over the same blocks (a reference splatted from a finite ray set).
        a = nearfield::bin_wall(a, o.bin);
        b = nearfield::bin_wall(b, o.bin);
    }
    if (o.angular) {
        // Walls at different distances with the same angular pixel grid: compare E·D², the
        // angular pattern a far-field source would keep at every distance.
        for (double& v : a.values) v *= a.distance_m * a.distance_m;
        for (double& v : b.values) v *= b.distance_m * b.distance_m;
        a.distance_m = b.distance_m;
    }
    write_json_record(o.json, compare_record(a, b, o.test, o.reference, o.compare, o.within_deg));
    return 0;
}

}  // namespace

Command add_compare(CLI::App& app) {
    auto a = std::make_shared<CompareWallsArgs>();
    CLI::App* c = app.add_subcommand("compare",
                                     "wall-map error over the lit region, % of the reference peak");
    c->add_option("TEST.exr", a->test, "the wall measured")->required();
    c->add_option("REFERENCE.exr", a->reference, "the wall it is measured against")->required();
    add_value(*c, "--within-deg", a->within_deg, "also over every pixel within this angle");
    a->compare.add_to(*c);
    c->add_option("--bin", a->bin, "average both walls over N x N blocks of pixels")
        ->transform(whole_number(1, 4096, "a whole number of pixels >= 1"))
        ->default_str("(none)");
    c->add_flag("--angular", a->angular,
                "compare E D^2: walls at different distances on the same angular grid");
    add_json_option(*c, a->json);
    return {c, [a] { return run_compare(*a); }};
}

namespace {

struct ProfileArgs {
    std::vector<std::string> walls, labels;
    std::optional<double> x_deg;
    std::string out;
};

int run_profile(const ProfileArgs& a) {
    nearfield::OutputPlan files;
    for (const auto& p : a.walls) files.input(p, "WALL.exr");
    files.output(a.out, "-o").check();
    std::vector<nearfield::WallMap> walls;
    for (const auto& p : a.walls) walls.push_back(nearfield::read_wall_map(p));
    for (std::size_t i = 1; i < walls.size(); ++i)
        if (walls[i].nx != walls[0].nx || walls[i].ny != walls[0].ny ||
            walls[i].extent_m != walls[0].extent_m)
            throw nearfield::InvalidArgument(a.walls[i], "the reference's pixel grid and extent",
                                             "another grid");
    std::vector<std::string> labels = a.labels.empty() ? a.walls : a.labels;
    if (labels.size() != walls.size())
        throw nearfield::InvalidArgument("--labels",
                                         std::to_string(walls.size()) + " comma-separated names",
                                         CLI::detail::join(a.labels, ","));
    // The vertical line through the reference's hot spot unless asked otherwise: it crosses
    // a headlight's cut-off just above the spot.
    const double x = a.x_deg ? *a.x_deg : nearfield::hot_spot_x_deg(walls[0]);
    std::vector<nearfield::WallProfile> prof;
    for (const auto& w : walls) prof.push_back(nearfield::vertical_profile(w, x));
    const auto cut = nearfield::find_cut_off(walls[0], prof[0].x_deg);
    const std::string& out = a.out;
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

}  // namespace

Command add_profile(CLI::App& app) {
    auto a = std::make_shared<ProfileArgs>();
    CLI::App* c = app.add_subcommand(
        "profile",
        "E along the vertical line through the reference's hot spot (or at X deg) on walls of "
        "one grid, as CSV: beta_deg then one column per wall");
    c->add_option("WALL.exr", a->walls, "the reference, then the walls to profile beside it")
        ->required();
    add_knob(*c, "--x-deg", a->x_deg, "the vertical line's x (deg)", "(the reference's hot spot)");
    c->add_option("--labels", a->labels, "the columns' names, one a wall")
        ->delimiter(',')
        ->allow_extra_args(false)
        ->type_name("A,B,...")
        ->default_str("(the files)");
    c->add_option("-o,--out-file", a->out, "the profile written")
        ->required()
        ->type_name("PROFILE.csv");
    return {c, [a] { return run_profile(*a); }};
}

}  // namespace nearfield::cli
