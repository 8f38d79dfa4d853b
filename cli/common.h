#pragma once
/// \file common.h
/// Options and steps more than one subcommand shares: the luminaire (simulate,
/// ground-truth), the wall (ground-truth, render), the non-negative projection (convert,
/// import), the comparison of walls (compare, render --compare-to), output folders and the
/// --json record.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "nearfield/nonnegative.h"
#include "nearfield/output_file.h"
#include "nearfield/simulator/luminaire.h"
#include "nearfield/simulator/luminaire_factory.h"
#include "nearfield/wall_map.h"

namespace nearfield::cli {

/// --luminaire and its parameters, defaults from LuminaireSpec{}.
struct LuminaireArgs {
    nearfield::LuminaireSpec spec;
    void add_to(CLI::App& cmd);
    /// The luminaire; a ray file's reader warnings on stderr.
    std::unique_ptr<nearfield::Luminaire> make(const char* command) const;
};

/// The wall at each distance: ±30° and --pixels square pixels (make_wall's default), or
/// the angular window of --window-deg XMIN,YMIN,XMAX,YMAX with pixels of --pixel-deg
/// (WallWindow{}'s defaults).
struct WallArgs {
    std::optional<int> pixels;
    std::vector<double> window_deg;
    std::optional<double> pixel_deg;
    /// Adds --window-deg and --pixel-deg, which exclude `pixels_option` (added by the
    /// command: render's --pixels is also its camera's).
    void add_to(CLI::App& cmd, CLI::Option* pixels_option);
    nearfield::WallMap wall(double distance_m) const;
    /// The window of --window-deg / --pixel-deg (the defaults for the one not given).
    nearfield::WallWindow window() const;
};
/// The pixels of make_wall's default wall (the help's default of --pixels).
int default_wall_pixels();

/// --nonnegative / --signed and the solver's knobs (--nonnegative-method, --iterations,
/// --max-iterations, --tolerance, --weight, --refine), defaults from the settings given.
struct NonnegativeArgs {
    std::string method, refine, weight;
    void add_to(CLI::App& cmd, bool& nonnegative, nearfield::NonnegativeSettings& s);
    /// The method and refinement by name into `s` (the library checks them), and the
    /// solver's progress on stderr.
    void apply(nearfield::NonnegativeSettings& s) const;
};
/// The solver's report, as convert and import print it.
void print_solve(const char* what, const nearfield::NonnegativeReport& r,
                 const nearfield::NonnegativeSettings& s);

/// What `compare` and `render --compare-to` measure besides the walls.
struct CompareArgs {
    double lit_threshold = nearfield::WallError{}.lit_threshold;
    std::vector<double> cut_off_deg;  ///< vertical lines for the cut-off (none: not measured)
    double cut_off_floor = nearfield::kCutOffFloor;
    /// Adds --lit-threshold, --cut-off and --cut-off-floor; each needs `needs` when given.
    void add_to(CLI::App& cmd, CLI::Option* needs = nullptr);
};

/// TEST against REFERENCE where users look (the lit region, the part the test's file
/// measured when it says, the cut-off on the lines asked): printed, and returned as the
/// JSON record.
nlohmann::json compare_record(const nearfield::WallMap& a, const nearfield::WallMap& b,
                              const std::string& test_name, const std::string& reference_name,
                              const CompareArgs& args, double within_deg);

/// --json FILE: the command's measured record (what it did, its times and results) as one
/// JSON object, written atomically, for scripts such as scripts/report that tabulate runs.
/// Nothing when `path` is empty.
void write_json_record(const std::string& path, const nlohmann::json& j);
CLI::Option* add_json_option(CLI::App& cmd, std::string& path);

}  // namespace nearfield::cli
