// nearfield: the one command-line tool. CLI11 parses each subcommand's options (their
// defaults those of the library's structs); the subcommand calls the library. A bad
// command line and an error thrown by the library each become one line on stderr and exit
// code 1; help and version exit 0.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "commands.h"
#include "nearfield/cancel.h"
#include "nearfield/error.h"
#include "nearfield/format/nfl_io.h"
#include "progress_bar.h"

using nearfield::cli::Command;

namespace {

nlohmann::json basis_json(const nearfield::BasisInfo& b) {
    return {{"degree", b.degree},
            {"spacing_m", {b.spacing_m[0], b.spacing_m[1]}},
            {"count", {b.count[0], b.count[1]}},
            {"origin_m", {b.origin_m[0], b.origin_m[1]}}};
}

int run_info(const std::string& file, bool json) {
    nearfield::NflHeader h = nearfield::read_nfl_header(file);
    // Files written before the sign attributes existed: the figures from the data itself.
    if (std::isnan(h.min_coefficient) || std::isnan(h.abs_flux_ratio))
        h = nearfield::verify_nfl(file);
    nlohmann::json j;
    j["file"] = file;
    j["format_version"] = h.version;
    j["configuration"] = nearfield::to_string(h.configuration);
    j["channels"] = h.channels;
    if (!h.wavelengths_nm.empty()) j["wavelengths_nm"] = h.wavelengths_nm;
    j["units"] = nearfield::to_string(h.units);
    j["flux_unit"] = h.units == nearfield::Units::Radiometric ? "W" : "lm";
    if (h.flux.size() == 1)
        j["flux"] = h.flux[0];
    else
        j["flux"] = h.flux;
    j["basis_s"] = basis_json(h.basis_s);
    j["basis_m"] = basis_json(h.basis_m);
    if (h.configuration == nearfield::Configuration::Planar) {
        j["plane_s_z_m"] = h.planar.s_z_m;
        j["plane_m_z_m"] = h.planar.m_z_m;
    } else {
        const auto& c = h.cylindrical;
        j["cylinder"] = {{"axis_origin_m", c.axis_origin_m},
                         {"axis_direction", c.axis_direction},
                         {"angular_origin", c.angular_origin},
                         {"radius_s_m", c.radius_s_m},
                         {"radius_m_m", c.radius_m_m}};
    }
    j["sample_type"] = h.sample_type == nearfield::SampleType::Half ? "half" : "float32";
    j["scale"] = h.scale;
    j["mosaic"] = {h.mosaic_width(), h.mosaic_height()};
    j["provenance"] = {{"software", h.provenance.software},
                       {"manifest_hash", h.provenance.manifest_hash},
                       {"dual_method", h.provenance.dual_method},
                       {"dual_taps", h.provenance.dual_taps},
                       {"created_utc", h.provenance.created_utc}};
    j["checksum"] = h.checksum;
    // The sign of the light field (SPEC §3): declared non-negative by its projection, the
    // smallest coefficient, and Σ|c|/Σc (how much flux an |L| consumer carries in excess).
    j["nonnegative"] = h.provenance.nonnegative;
    // The non-negative solver's report, when the file has it (written since issue 30).
    if (!h.provenance.nonnegative_method.empty())
        j["nonnegative_solver"] = {
            {"method", h.provenance.nonnegative_method},
            {"iterations", h.provenance.nonnegative_iterations},
            {"residual", h.provenance.nonnegative_residual},
            {"converged", h.provenance.nonnegative_converged},
            {"measurement_residual", h.provenance.nonnegative_measurement_residual}};
    j["min_coefficient"] = h.min_coefficient;
    j["abs_flux_ratio"] = h.abs_flux_ratio;
    if (json) {
        // Strings from the file may be any bytes (provenance): invalid UTF-8 is replaced
        // (U+FFFD) rather than failing the whole command.
        std::cout << j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
        return 0;
    }
    std::printf("%s: nearfield format v%d, %s, units %s\n", file.c_str(), h.version,
                nearfield::to_string(h.configuration), nearfield::to_string(h.units));
    if (h.configuration == nearfield::Configuration::Planar)
        std::printf("  planes: S at z = %g m, M at z = %g m\n", h.planar.s_z_m, h.planar.m_z_m);
    else
        std::printf("  cylinders: R_S = %g m, R_M = %g m\n", h.cylindrical.radius_s_m,
                    h.cylindrical.radius_m_m);
    for (const auto& [name, b] : {std::pair{"S", &h.basis_s}, std::pair{"M", &h.basis_m}})
        std::printf(
            "  basis %s: degree %d, %lld x %lld functions, spacing %g x %g m, origin (%g, %g) m\n",
            name, b->degree, (long long)b->count[0], (long long)b->count[1], b->spacing_m[0],
            b->spacing_m[1], b->origin_m[0], b->origin_m[1]);
    for (std::size_t c = 0; c < h.channels.size(); ++c)
        std::printf("  flux %s: %.6g %s\n", h.channels[c].c_str(), h.flux[c],
                    h.units == nearfield::Units::Radiometric ? "W" : "lm");
    std::printf("  storage: %s, mosaic %lld x %lld, %s\n",
                j["sample_type"].get<std::string>().c_str(), (long long)h.mosaic_width(),
                (long long)h.mosaic_height(), h.checksum.c_str());
    std::printf(
        "  provenance: %s, dual %s%s, created %s\n", h.provenance.software.c_str(),
        h.provenance.dual_method.c_str(),
        h.provenance.dual_taps ? (" K=" + std::to_string(h.provenance.dual_taps)).c_str() : "",
        h.provenance.created_utc.c_str());
    std::printf("  sign: %s, min coefficient %.6g, sum|c|/sum c %.4f\n",
                h.provenance.nonnegative
                    ? "non-negative projection"
                    : (h.min_coefficient < 0 ? "signed" : "non-negative values"),
                h.min_coefficient, h.abs_flux_ratio);
    return 0;
}

int run_check(const std::string& file) {
    try {
        // In bands of rows: memory stays bounded whatever the file declares.
        const nearfield::NflHeader h = nearfield::verify_nfl(file);
        std::printf(
            "ok: %s (%lld coefficients, %s)\n", file.c_str(),
            (long long)(h.mosaic_width() * h.mosaic_height() * std::int64_t(h.channels.size())),
            h.checksum.c_str());
        return 0;
    } catch (const nearfield::Error& e) {
        std::printf("invalid: %s\n", e.what());
        return 1;
    }
}

Command add_info(CLI::App& app) {
    auto a = std::make_shared<std::pair<std::string, bool>>();
    CLI::App* c = app.add_subcommand("info", "header summary");
    c->add_option("FILE.nfl", a->first, "the light field")->required();
    c->add_flag("--json", a->second, "one JSON object");
    return {c, [a] { return run_info(a->first, a->second); }};
}

Command add_check(CLI::App& app) {
    auto file = std::make_shared<std::string>();
    CLI::App* c =
        app.add_subcommand("check", "full validation; exit 0 if valid, else 1 and one line");
    c->add_option("FILE.nfl", *file, "the light field")->required();
    return {c, [file] { return run_check(*file); }};
}

Command add_version(CLI::App& app) {
    CLI::App* c = app.add_subcommand("version", "print the version");
    return {c, [] {
                std::printf("nearfield %s\n", NEARFIELD_VERSION);
                return 0;
            }};
}

// The command line's error as one line on stderr, naming the command, the option and what
// was wrong (CLI11's message), and where the options are listed.
int parse_error(const CLI::App& app, const CLI::ParseError& e) {
    std::string cmd;
    for (const CLI::App* sub = &app; !sub->get_subcommands().empty();)
        cmd += " " + (sub = sub->get_subcommands().front())->get_name();
    std::fprintf(stderr, "nearfield%s: %s (nearfield%s --help lists the options)\n", cmd.c_str(),
                 e.what(), cmd.c_str());
    return 1;
}

}  // namespace

// Ctrl-C (or SIGTERM) stops the command the way a Python caller's Ctrl-C stops a call: the
// library's cancellation flag is set, the running call throws Cancelled at its next check
// and its destructors run, so no temporary file and no empty output folder is left; the
// command exits 130. A second signal ends the process at once (the default action), for a
// step that does not check the flag.
std::atomic<bool> g_cancel{false};
static_assert(std::atomic<bool>::is_always_lock_free, "a signal handler may only store it then");

extern "C" void on_stop_signal(int sig) {
    g_cancel.store(true, std::memory_order_relaxed);
    static const char msg[] = "\nnearfield: stopping (again to quit at once)\n";
    [[maybe_unused]] const auto n = ::write(2, msg, sizeof msg - 1);
    std::signal(sig, SIG_DFL);
}

// The options of `cmd` that a library error's field stands for: the library names its
// settings' fields ('c_step_deg x gamma_step_deg', 'full_well', 'camera.look_at'), the
// user typed options (--c-step, --full-well, --look-at). Each word of the field, with its
// unit suffix dropped and '_' as '-', is looked up among the command's options; the few
// whose option is named otherwise are listed here.
std::string options_for(const CLI::App& cmd, const std::string& field) {
    static const std::pair<const char*, const char*> renamed[] = {
        {"camera.width", "--pixels"},      {"camera.height", "--pixels"},
        {"camera.position", "--camera"},   {"IES grid", "--c-step"},
        {"IES grid", "--gamma-step"},      {"EULUMDAT grid", "--c-step"},
        {"EULUMDAT grid", "--gamma-step"}, {"intensity grid", "--c-step"},
        {"intensity grid", "--gamma-step"}};
    std::vector<std::string> found;
    const auto add = [&](const std::string& name) {
        if (cmd.get_option_no_throw(name) != nullptr &&
            std::find(found.begin(), found.end(), name) == found.end())
            found.push_back(name);
    };
    for (const auto& [f, option] : renamed)
        if (field == f) add(option);
    std::string word;
    for (std::size_t i = 0; i <= field.size(); ++i) {
        const char ch = i < field.size() ? field[i] : ' ';
        if (std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '.') {
            word += ch;
            continue;
        }
        if (word.empty()) continue;
        for (const auto& [f, option] : renamed)
            if (word == f) add(option);
        std::string name = word.substr(word.find_last_of('.') + 1);
        for (const char* unit : {"_deg", "_m", "_nm", "_s", "_lm_per_w"}) {
            const std::size_t n = std::strlen(unit);
            if (name.size() > n && name.compare(name.size() - n, n, unit) == 0)
                name.resize(name.size() - n);
        }
        std::replace(name.begin(), name.end(), '_', '-');
        add("--" + name);
        word.clear();
    }
    std::string out;
    for (const auto& o : found) out += (out.empty() ? "" : ", ") + o;
    return out;
}

int main(int argc, char** argv) {
    using namespace nearfield::cli;
    CLI::App app(
        "nearfield: near-field light sources, from a virtual acquisition to rendered "
        "walls, one command at a time",
        "nearfield");
    app.set_version_flag("--version", std::string("nearfield ") + NEARFIELD_VERSION);
    app.require_subcommand(1);
    const Command commands[] = {add_info(app),         add_check(app),     add_simulate(app),
                                add_ground_truth(app), add_convert(app),   add_render(app),
                                add_luminance(app),    add_intensity(app), add_export(app),
                                add_import(app),       add_compare(app),   add_profile(app),
                                add_version(app)};
    app.footer("nearfield COMMAND --help: that command's options, each with its default.");
    // An unknown command fails even with --help after it (CLI11 would print the help).
    if (argc < 2) {
        std::fputs(app.help().c_str(), stderr);
        return 2;
    }
    if (argv[1][0] != '-' &&
        std::none_of(std::begin(commands), std::end(commands),
                     [&](const Command& c) { return c.app->check_name(argv[1]); })) {
        std::fprintf(stderr, "nearfield: unknown command '%s' (nearfield --help lists them)\n",
                     argv[1]);
        return 2;
    }
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        return parse_error(app, e);
    }
    for (const Command& c : commands) {
        if (!c.app->parsed()) continue;
        nearfield::cli::install_progress_bar();
        const nearfield::CancelScope scope(g_cancel);
        std::signal(SIGINT, on_stop_signal);
        std::signal(SIGTERM, on_stop_signal);
        try {
            return c.run();
        } catch (const nearfield::Cancelled& e) {
            std::fprintf(stderr,
                         "nearfield %s: stopped by a signal (in %s); no partial file is left\n",
                         c.app->get_name().c_str(), e.field().c_str());
            return 130;
        } catch (const nearfield::Error& e) {
            const std::string options = options_for(*c.app, e.field());
            std::fprintf(stderr, "nearfield %s: %s%s\n", c.app->get_name().c_str(), e.what(),
                         options.empty() ? "" : (" [" + options + "]").c_str());
            return 1;
        } catch (const std::exception& e) {
            std::fprintf(stderr, "nearfield %s: %s\n", c.app->get_name().c_str(), e.what());
            return 1;
        }
    }
    return 2;  // require_subcommand(1): not reached
}
