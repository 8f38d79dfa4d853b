#include "common.h"

#include <sys/stat.h>

#include <cstdio>

#include "arguments.h"
#include "nearfield/error.h"
#include "nearfield/text_file.h"
#include "nearfield/wall_image.h"

namespace nearfield::cli {

void LuminaireArgs::add_to(CLI::App& cmd) {
    cmd.add_option("--luminaire", spec.kind, "point, disk, headlight or tm25 (--ray-file)")
        ->required();
    add_value(cmd, "--disk-radius", spec.disk_radius_m, "disk: radius (m)");
    add_value(cmd, "--radiance", spec.radiance, "disk: radiance (W m^-2 sr^-1)");
    add_value(cmd, "--intensity", spec.intensity_w_sr, "point: intensity (W/sr)");
    add_value(cmd, "--flux", spec.headlight_flux_w, "headlight: the filament's flux (W)");
    cmd.add_option("--ray-file", spec.ray_file, "tm25: the IES TM-25 ray file (F.tm25ray)");
}

std::unique_ptr<nearfield::Luminaire> LuminaireArgs::make(const char* command) const {
    std::vector<std::string> warnings;
    auto lum = nearfield::make_luminaire(spec, &warnings);
    for (const auto& w : warnings) std::fprintf(stderr, "%s: warning: %s\n", command, w.c_str());
    return lum;
}

int default_wall_pixels() { return nearfield::make_wall(1.0).nx; }

void WallArgs::add_to(CLI::App& cmd, CLI::Option* pixels_option) {
    const nearfield::WallWindow w;
    std::vector<double> shown = {w.x_min_deg, w.y_min_deg, w.x_max_deg, w.y_max_deg};
    CLI::Option* window = add_numbers(cmd, "--window-deg", window_deg,
                                      "the wall's window in degrees seen from the origin (x "
                                      "right, y up) instead of ±30°",
                                      "XMIN,YMIN,XMAX,YMAX", 4);
    window->default_str(CLI::detail::join(
        shown, [](double v) { return CLI::detail::to_string(v); }, ","));
    CLI::Option* pixel =
        add_knob(cmd, "--pixel-deg", pixel_deg, "the window's square pixels, degrees on the axis",
                 CLI::detail::to_string(w.pixel_deg));
    pixels_option->excludes(window)->excludes(pixel);
}

nearfield::WallMap WallArgs::wall(double d) const {
    if (window_deg.empty() && !pixel_deg)
        return pixels ? nearfield::make_wall(d, 30.0, *pixels) : nearfield::make_wall(d);
    return nearfield::make_wall(d, window());
}

nearfield::WallWindow WallArgs::window() const {
    nearfield::WallWindow win;
    if (!window_deg.empty())
        win = {window_deg[0], window_deg[1], window_deg[2], window_deg[3], win.pixel_deg};
    win.pixel_deg = pixel_deg.value_or(win.pixel_deg);
    return win;
}

void NonnegativeArgs::add_to(CLI::App& cmd, bool& nonnegative, nearfield::NonnegativeSettings& s) {
    CLI::Option* on = cmd.add_flag("--nonnegative", nonnegative,
                                   "the non-negative projection (c >= 0, the exact flux)");
    CLI::Option* off = cmd.add_flag_callback(
        "--signed", [&nonnegative] { nonnegative = false; },
        "the exact dual's signed coefficients");
    on->excludes(off);
    method = nearfield::to_string(s.method);
    refine = nearfield::refinement_name(s);
    weight = nearfield::to_string(s.weight);
    cmd.add_option("--nonnegative-method", method,
                   "rl (Richardson-Lucy, fixed count), pg (projected gradient on the "
                   "measurements, to a tolerance) or l2 (least squares to the exact field)")
        ->capture_default_str();
    add_value(cmd, "--iterations", s.iterations, "rl: the iterations; l2: their cap");
    add_value(cmd, "--max-iterations", s.max_iterations, "pg: the iteration cap");
    add_value(cmd, "--tolerance", s.tolerance,
              "l2, pg: the projected-gradient residual to stop at");
    cmd.add_option("--weight", weight,
                   "pg: the misfit's weight, gram (the coarse inverse Gram matrix) or none")
        ->capture_default_str();
    cmd.add_option("--refine", refine,
                   "the axes refined once (half the spacing): all, none, or parts joined by + "
                   "of s (u and v), m (s and t), su, sv, ms, mt (one axis), e.g. s+mt")
        ->capture_default_str();
    add_value(cmd, "--max-coefficients", s.max_coefficients,
              "a refinement that would exceed this many coefficients is left out, an axis at a "
              "time (M's s, t, then S's v, u)");
}

void NonnegativeArgs::apply(nearfield::NonnegativeSettings& s) const {
    s.method = nearfield::nonnegative_method(method);
    s.weight = nearfield::nonnegative_weight(weight);
    nearfield::set_refinement(s, refine);
    s.on_progress = [](int it, double residual) {
        std::fprintf(stderr, "\rnonnegative: iteration %d, residual %.3e", it, residual);
        std::fflush(stderr);
    };
}

void print_solve(const char* what, const nearfield::NonnegativeReport& r,
                 const nearfield::NonnegativeSettings& s) {
    std::fprintf(stderr, "\n");
    const bool capped = s.refine != r.refined;
    static const char* const axis_names[4] = {"u", "v", "s", "t"};
    std::string axes;
    for (int a = 0; a < 4; ++a)
        if (r.refined[std::size_t(a)])
            axes += (axes.empty() ? "" : ", ") + std::string(axis_names[a]);
    std::printf("%s: non-negative basis refined on %s%s%s%s\n", what,
                axes.empty() ? "no axis" : "the axes ", axes.c_str(),
                axes.empty() ? "" : " (half the spacing)",
                capped ? " (a refinement left out: it would exceed the coefficient cap)" : "");
    if (r.method == nearfield::NonnegativeMethod::RichardsonLucy)
        std::printf(
            "%s: non-negative projection (Richardson-Lucy): %d iterations in %.2f s, measurement "
            "residual %.3e, "
            "flux scale %.6f; the exact dual had %zu negative coefficients (min %.4g)\n",
            what, r.iterations, r.seconds, r.residual, r.flux_scale, r.negative_exact, r.min_exact);
    else if (r.method == nearfield::NonnegativeMethod::ProjectedGradient)
        std::printf(
            "%s: non-negative projection (projected gradient, weight %s): %d iterations in %.2f "
            "s, projected-gradient residual %.2e (tolerance %.1e%s), measurement residual %.3e, "
            "misfit %.3e, flux scale %.6f; the exact dual had %zu negative coefficients (min "
            "%.4g), %zu now 0\n",
            what, nearfield::to_string(s.weight), r.iterations, r.seconds, r.residual, s.tolerance,
            r.converged ? ", converged" : ": NOT reached, raise --max-iterations",
            r.measurement_residual, r.misfit, r.flux_scale, r.negative_exact, r.min_exact, r.zero);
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

void CompareArgs::add_to(CLI::App& cmd, CLI::Option* needs) {
    CLI::Option* opts[] = {
        add_value(cmd, "--lit-threshold", lit_threshold,
                  "the lit region: reference above this share of its peak"),
        add_numbers(cmd, "--cut-off", cut_off_deg,
                    "a headlight's cut-off position and sharpness on vertical lines at X deg",
                    "X1,X2,...")
            ->check(CLI::Validator(
                [](std::string& s) {
                    return std::isfinite(std::strtod(s.c_str(), nullptr))
                               ? std::string()
                               : "expected horizontal angles in degrees, found '" + s + "'";
                },
                "", "finite")),
        add_value(cmd, "--cut-off-floor", cut_off_floor,
                  "the cut-off's floor, a share of the line's peak")};
    if (needs)
        for (CLI::Option* o : opts) o->needs(needs);
}

nlohmann::json compare_record(const nearfield::WallMap& a, const nearfield::WallMap& b,
                              const std::string& test_name, const std::string& reference_name,
                              const CompareArgs& o, double deg) {
    const auto e = nearfield::compare_walls(a, b, deg, o.lit_threshold);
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
        const auto c = nearfield::compare_walls_covered(a, b, deg, o.lit_threshold, &left);
        std::printf(
            "compare: measured part (the test's covered = 1; %d lit pixels of the reference "
            "outside it): lit region "
            "%d pixels: RMS %.4f%% of peak, max %.4f%% of peak, peak ratio %.4f\n",
            left, c.lit_pixels, 100 * c.rms_lit, 100 * c.max_lit, c.peak_ratio);
        record["measured_part"] = errors(c);
        record["measured_part"]["uncovered_lit_pixels"] = left;
    }
    if (!o.cut_off_deg.empty()) {
        // A headlight's cut-off along vertical lines at these horizontal angles (wall_map.h).
        const std::vector<double>& lines = o.cut_off_deg;
        const auto c = nearfield::compare_cut_offs(a, b, lines, o.cut_off_floor);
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

void write_json_record(const std::string& path, const nlohmann::json& j) {
    if (path.empty()) return;
    nearfield::write_text_file(path, [&](std::ostream& os) {
        os << j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
    });
}

CLI::Option* add_json_option(CLI::App& cmd, std::string& path) {
    return cmd
        .add_option("--json", path,
                    "the command's record (settings, times, results) as one JSON object, "
                    "for scripts that tabulate runs (scripts/report)")
        ->type_name("FILE");
}

}  // namespace nearfield::cli
