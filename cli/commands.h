#pragma once
/// \file commands.h
/// The subcommands of `nearfield`. Each adds itself to the app with every option it takes,
/// shown in its --help with the default of the library struct it fills, and returns what
/// runs it once the command line has parsed.
#include <CLI/CLI.hpp>
#include <functional>

namespace nearfield::cli {

struct Command {
    CLI::App* app = nullptr;   ///< the subcommand, owned by the app
    std::function<int()> run;  ///< the exit status; throws what the library throws
};

Command add_simulate(CLI::App& app);
Command add_ground_truth(CLI::App& app);
Command add_convert(CLI::App& app);
Command add_render(CLI::App& app);
Command add_luminance(CLI::App& app);
Command add_intensity(CLI::App& app);
Command add_export(CLI::App& app);
Command add_import(CLI::App& app);
Command add_compare(CLI::App& app);
Command add_profile(CLI::App& app);

}  // namespace nearfield::cli
