#pragma once
/// \file wall_render.h
/// Walls rendered the way `nearfield render FILE.nfl --wall-distance D,...` renders them, for
/// every entry point (the command line and Python call this, so they give the same walls
/// and print the same plan): at each distance the plan (the file's near-field emission, or
/// its far-field point source beyond the distance where that is within a tolerance,
/// measured on the file), the method (the exact quadrature over S, or the photon map with
/// its kernel chosen from the photons), the share of each pixel's light that the file
/// measured, and the maps a render writes beside the wall: the same wall under the far
/// field and the near − far difference.
///
/// Nothing here writes a file: the caller writes `RenderedWall::wall` (and `far_wall`,
/// and their difference) with wall_image.h's writers, the command line into `--out`.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "nearfield/light_field.h"
#include "nearfield/renderer/photon_map.h"
#include "nearfield/wall_map.h"

namespace nearfield {

/// What to render. The defaults are the command line's.
struct WallRenderSettings {
    std::vector<double> distances_m;  ///< one wall at each (m), facing the luminaire's axis
    /// "photons" (the photon map: what a renderer of scenes does, cross-checked against the
    /// quadrature) or "quadrature" (the exact wall).
    std::string method = "photons";
    /// The wall's shape: ±half_angle_deg seen from the origin, pixels × pixels (make_wall),
    /// unless a window is given.
    double half_angle_deg = 30.0;
    int pixels = 241;                     ///< the wall's pixels along each side (without a window)
    std::optional<WallWindow> window;     ///< the wall's window and pixel size, when given
    std::uint64_t photons = 100'000'000;  ///< photons a wall (photon map)
    int k = 0;               ///< the kernel's photon count; 0: chosen per pixel (estimate_wall)
    std::uint64_t seed = 1;  ///< the photons' random stream (the same walls for the same seed)
    bool positive_photons = false;  ///< the positive sampler instead of signed photons
    /// Forced plans: the far-field point source at every distance, or the near field at
    /// every distance. Neither: measured on the file (far_tolerance).
    bool far_field = false, near_field = false;
    /// The far field counts as reached where its wall is within this RMS of the peak.
    double far_tolerance = 0.01;
    /// The far-field wall and the near − far difference beside each near-field wall.
    bool difference = true;
    /// Half-angle (degrees) of the near − far comparison printed for each wall.
    double within_deg = 30.0;
};

/// One wall as rendered.
struct RenderedWall {
    double distance_m = 0;   ///< the wall's distance (m)
    bool far_field = false;  ///< rendered from the far-field point source
    /// The wall, its `covered` channel the share of each pixel's light the file measured.
    WallMap wall;
    std::string title;         ///< what the wall is ("near field, photons"), for its file
    double seconds = 0;        ///< the render's own time (not the photon map's cross-check)
    int k = 0;                 ///< the kernel's photon count used (photon map), else 0
    PhotonStats photon_stats;  ///< the photon map's counts and times (photon map)
    WallError vs_quadrature;   ///< photon map against the exact quadrature within 14°
    /// The same wall under the far field, when `difference` is set and the wall is near
    /// field; title "far field, quadrature".
    std::optional<WallMap> far_wall;
    WallError near_vs_far;  ///< far against near within `within_deg`, when far_wall is set
};

/// The walls, with the plan and what was printed about them.
struct WallRenderReport {
    /// The distance beyond which the far field is within the tolerance, measured on the
    /// file (0 when the plan was forced); `far_field_found` false when it is not reached
    /// within the distance searched (the far field is then used nowhere).
    double far_field_distance_m = 0;
    bool far_field_found = false;  ///< whether far_field_distance_m was reached in the search
    /// The plan as lines of text (the far-field distance, then each wall's plan): the same
    /// for the same file and settings, whoever calls.
    std::vector<std::string> plan;
    std::vector<RenderedWall> walls;  ///< the walls, in the order of distances_m
};

/// Renders the walls of `s`. `log` (may be empty) receives each line of text as it is
/// decided or measured: the plan's lines (also in the report), each photon map's counts,
/// kernel and cross-check, the coverage, the near − far difference. Throws InvalidArgument
/// naming the setting for a method, distance or wall shape out of range.
WallRenderReport render_walls(const LightField& lf, const WallRenderSettings& s,
                              const std::function<void(const std::string&)>& log = {});

}  // namespace nearfield
