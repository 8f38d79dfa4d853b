#pragma once
/// \file wall_image.h
/// Wall maps as files: `wall_<D cm>cm.exr` (channel Y, and `covered` when the map has it;
/// attributes nearfield.wall.distance_m and nearfield.wall.extent_m = [xmin, ymin, xmax,
/// ymax], pixel edges, metres) with a PNG beside it: log false colour and 15 isolines.
/// Every file lands whole or not at all.

#include <array>
#include <string>

#include "nearfield/output_file.h"
#include "nearfield/wall_map.h"

namespace nearfield {

/// The files of the wall map at `distance_m` in DIR: DIR/wall_<D>cm<suffix>.exr and its .png
/// (suffix "_difference": write_difference_map's). Two distances that round to the same
/// centimetre name the same files: a command checks them before it writes (output_file.h).
std::array<std::string, 2> wall_map_files(const std::string& dir, double distance_m,
                                          const std::string& suffix = {});

/// Write DIR/wall_<D>cm.exr (channel Y, and `covered` when the map has it) and .png.
/// Returns the EXR path. Throws Error.
std::string write_wall_map(const std::string& dir, const WallMap& w, const std::string& title = {});
/// Read a wall map written by write_wall_map. Throws Error (for a path that is not a regular
/// file too, as every reader: input_file.h).
WallMap read_wall_map(const std::string& exr_path);

/// Log false colour with 15 isolines (display only: values ≤ floor are shown as floor).
/// `decades`: dynamic range shown below the peak.
void write_false_colour_png(const std::string& path, const WallMap& w, double decades = 3.0,
                            int isolines = 15);

/// Write DIR/wall_<D>cm_difference.exr holding a − b (signed, same units and attributes)
/// and a .png beside it in diverging colours (blue a < b, white equal, red a > b, saturating
/// at the 98th percentile of |a − b|). Returns the EXR path. Throws Error, or InvalidArgument if
/// the grids differ.
std::string write_difference_map(const std::string& dir, const WallMap& a, const WallMap& b,
                                 const std::string& title = {});

/// Adds the two files of wall_map_files(dir, distance_m, suffix) to `plan` as outputs,
/// named "<what> at <D> m" (and "(PNG)") in its messages.
void plan_wall_map(OutputPlan& plan, const std::string& dir, double distance_m,
                   const std::string& suffix = {}, const std::string& what = "the wall");

/// A rendered wall's files in DIR, as `nearfield render` and Python's render_walls write
/// them: the wall (write_wall_map), and when its far-field wall is given the far-field wall
/// in DIR/far-field/ and the near − far difference map (write_difference_map) in DIR.
struct RenderedWallFiles {
    std::string wall, far_field, difference;  ///< EXR paths; empty when not written
};

/// Adds the files write_rendered_wall writes for the wall at `distance_m` (with or without
/// its far-field wall) to `plan` as outputs, so a call checks them all before any work.
void plan_rendered_wall(OutputPlan& plan, const std::string& dir, double distance_m,
                        bool with_far_field);

/// Writes the wall `w` (title `title`) and, when `far` is not null, the far-field wall and
/// the difference w − far. Makes DIR/far-field/ when needed (removed again if that write
/// fails). Throws Error.
RenderedWallFiles write_rendered_wall(const std::string& dir, const WallMap& w,
                                      const std::string& title, const WallMap* far = nullptr);

}  // namespace nearfield
