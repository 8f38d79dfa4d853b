// nearfield: the one command-line tool. Each subcommand parses its options and calls the
// library; errors thrown by the library become one line on stderr and exit code 1.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "commands.h"
#include "nearfield/error.h"
#include "nearfield/format/nfl_io.h"
#include "progress_bar.h"

namespace {

// The usage text: one block per command, each starting "  COMMAND " at two spaces, its
// continuation lines indented further.
const char* const usage_text =
    "usage: nearfield <command> [options]\n"
    "commands:\n"
    "  info FILE.nfl [--json]   header summary (--json: one JSON object)\n"
    "  check FILE.nfl           full validation; exit 0 if valid, else 1 and one line\n"
    "  simulate --luminaire point|disk|headlight|tm25 [--ray-file F.tm25ray] --rig "
    "planar|cylindrical [--preset small|paper|headlight]\n"
    "           [--projection radial|perpendicular|unprojected|curved] [--position "
    "tangent|inner]\n"
    "           [--screen planar|curved] [--margin N]   (cylindrical rig)\n"
    "           [--filter-distance M] [--filter-spacing M] [--degree P] [--screen-spacing M] "
    "[--margin N]\n"
    "           [--screen-distance M] [--screen-size W,H] [--screen-pixels NX,NY]   (planar "
    "rig)\n"
    "           [--disk-radius M] [--radiance L] [--flux W] [--seed N] [--rays N]\n"
    "           [--camera-noise [--full-well E] [--read-noise E]] [--json FILE] --out DIR\n"
    "  ground-truth --luminaire ... --wall-distance D[,D...] [--rays N] [WALL] "
    "[--wide-wall-distance D[,D...]] --out DIR\n"
    "                           WALL: [--pixels N] (±30 deg, N x N) or [--window-deg "
    "XMIN,YMIN,XMAX,YMAX] [--pixel-deg P]\n"
    "                           --wide-wall-distance: also walls of ±30 deg, 241 x 241, traced "
    "by the same rays\n"
    "  convert MANIFEST.json -o FILE.nfl [--dual exact|taps=K] [--storage float32|half] "
    "[--threads N] [--json FILE]\n"
    "  render FILE.nfl --wall-distance D[,D...] [--method photons|quadrature] [--photons N] "
    "[--k K (default 0: chosen from the photons)]\n"
    "         [--far-field|--near-field] [--far-tolerance F] [--positive] [--no-difference] "
    "[WALL] [--json FILE]\n"
    "           --no-difference: no far-field wall and near - far map beside a near-field one\n"
    "         [--compare-to DIR [--within-deg A] [--lit-threshold F] [--cut-off X1,X2,...]]\n"
    "           each wall against DIR's of the same name, as `compare` does (printed, and in "
    "--json)\n"
    "         [--scene FILE.gltf [--unit-scale S] [--interreflection on|off] [--specular "
    "on|off]\n"
    "          [--caustic-photons N (default: --photons; 0 = no caustic map)] [--k-caustic K]] "
    "--out DIR\n"
    "  render [FILE.nfl] --scene FILE.gltf ...   FILE from the luminaire node's extras when "
    "left out\n"
    "  luminance FILE.nfl --camera X,Y,Z [--look-at X,Y,Z] [--fov DEG] [--pixels N] -o OUT\n"
    "  intensity FILE.nfl [--c-step DEG] [--gamma-step DEG] [--gamma-max DEG] -o TABLE.csv\n"
    "                           far-field intensity on a (C, gamma) grid, gamma from the "
    "optical axis\n"
    "  export FILE.nfl --ies OUT.ies [--c-step DEG] [--gamma-step DEG] [--gamma-max DEG] "
    "[--efficacy LM_PER_W] [--flux-tolerance F]\n"
    "         [--height M]      the far field as IES LM-63-2002 type C photometry (optical "
    "axis = nadir)\n"
    "  export FILE.nfl --ldt OUT.ldt [--c-step DEG] [--gamma-step DEG] [--efficacy LM_PER_W] "
    "[--flux-tolerance F] [--height M]   EULUMDAT\n"
    "  export FILE.nfl --tm25 OUT.tm25ray [--rays N] [--seed S]   N rays drawn from the light "
    "field\n"
    "  import RAYS.tm25ray -o OUT.nfl [--filter-distance M] [--screen-distance M] "
    "[--filter-spacing M]   (S: from the rays when not given)\n"
    "         [--screen-spacing M] [--degree P] [--margin N] [--half-angle DEG]\n"
    "                           a TM-25 ray file projected onto the basis directly (no rig)\n"
    "  compare TEST.exr REFERENCE.exr [--within-deg A] [--lit-threshold F] [--cut-off "
    "X1,X2,...] [--cut-off-floor F] [--bin N] [--json FILE]\n"
    "                           wall-map error over the lit region, % of the reference peak; "
    "--cut-off: a\n"
    "                           headlight's cut-off position and sharpness on vertical lines "
    "at X deg\n"
    "  profile REFERENCE.exr [TEST.exr ...] [--x-deg X] [--labels A,B,...] -o PROFILE.csv\n"
    "                           E along the vertical line through the reference's hot spot (or "
    "at X deg)\n"
    "                           on walls of one grid, as CSV: beta_deg then one column per "
    "wall\n"
    "  version                  print the version\n"
    "--json FILE (simulate, convert, render, compare): the command's record (settings, times, "
    "results)\n"
    "as one JSON object, for scripts that tabulate runs (scripts/report)\n";

int usage(std::FILE* to) {
    std::fputs(usage_text, to);
    return to == stdout ? 0 : 2;
}

// `nearfield COMMAND --help`: that command's blocks of the usage text (render has two).
int command_help(const std::string& cmd) {
    std::istringstream in(usage_text);
    std::string line, out;
    bool mine = false;
    while (std::getline(in, line)) {
        const bool starts_block =
            line.size() > 2 && line.compare(0, 2, "  ") == 0 && line[2] != ' ';
        if (starts_block)
            mine = line.compare(2, cmd.size() + 1, cmd + " ") == 0;
        else if (line.compare(0, 2, "  ") != 0)
            mine = false;  // the text after the commands
        if (mine) out += line + "\n";
    }
    if (out.empty()) return usage(stderr);
    std::printf("usage: nearfield %s ...\n%s", cmd.c_str(), out.c_str());
    if (out.find("--json") != std::string::npos)
        std::printf(
            "--json FILE: the command's record (settings, times, results) as one JSON object\n");
    return 0;
}

nlohmann::json basis_json(const nearfield::BasisInfo& b) {
    return {{"degree", b.degree},
            {"spacing_m", {b.spacing_m[0], b.spacing_m[1]}},
            {"count", {b.count[0], b.count[1]}},
            {"origin_m", {b.origin_m[0], b.origin_m[1]}}};
}

int cmd_info(const std::vector<std::string>& args) {
    std::string file;
    bool json = false;
    for (const auto& a : args) {
        if (a == "--json")
            json = true;
        else if (file.empty() && a.rfind("--", 0) != 0)
            file = a;
        else
            throw nearfield::InvalidArgument("info", "FILE.nfl [--json]", a);
    }
    if (file.empty()) throw nearfield::InvalidArgument("info", "FILE.nfl [--json]", "no file");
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

int cmd_check(const std::vector<std::string>& args) {
    if (args.size() != 1)
        throw nearfield::InvalidArgument("check", "exactly one FILE.nfl",
                                         std::to_string(args.size()) + " arguments");
    try {
        // In bands of rows: memory stays bounded whatever the file declares.
        const nearfield::NflHeader h = nearfield::verify_nfl(args[0]);
        std::printf(
            "ok: %s (%lld coefficients, %s)\n", args[0].c_str(),
            (long long)(h.mosaic_width() * h.mosaic_height() * std::int64_t(h.channels.size())),
            h.checksum.c_str());
        return 0;
    } catch (const nearfield::Error& e) {
        std::printf("invalid: %s\n", e.what());
        return 1;
    }
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) return usage(stderr);
    nearfield::cli::install_progress_bar();
    const std::string cmd = argv[1];
    std::vector<std::string> args(argv + 2, argv + argc);
    try {
        if (cmd == "--help" || cmd == "-h" || cmd == "help") return usage(stdout);
        if (cmd == "version" || cmd == "--version") {
            std::printf("nearfield %s\n", NEARFIELD_VERSION);
            return 0;
        }
        for (const std::string& a : args)
            if (a == "--help" || a == "-h") return command_help(cmd);
        if (cmd == "info") return cmd_info(args);
        if (cmd == "check") return cmd_check(args);
        if (cmd == "simulate") return cmd_simulate(args);
        if (cmd == "ground-truth") return cmd_ground_truth(args);
        if (cmd == "convert") return cmd_convert(args);
        if (cmd == "render") return cmd_render(args);
        if (cmd == "compare") return cmd_compare(args);
        if (cmd == "profile") return cmd_profile(args);
        if (cmd == "luminance") return cmd_luminance(args);
        if (cmd == "intensity") return cmd_intensity(args);
        if (cmd == "export") return cmd_export(args);
        if (cmd == "import") return cmd_import(args);
        std::fprintf(stderr, "nearfield: unknown command '%s'\n", cmd.c_str());
        return usage(stderr);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "nearfield %s: %s\n", cmd.c_str(), e.what());
        return 1;
    }
}
