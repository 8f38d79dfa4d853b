#pragma once
/// \file ray_projection.h
/// A ray set (a TM-25 file, a ray tracer's output) put into the B-spline basis directly,
/// without images: the rays sample the measure L̃·g du dv ds dt, so the inner product of
/// L̃·g with a basis function is the sum over the rays of flux · Φ_m(u)Φ_n(v)Φ_k(s)Φ_l(t)
/// at the ray's crossings of S and M, exact for the ray set (no filter, pixel or screen in
/// between). The exact dual on each axis then gives the coefficients, as the converter's
/// last step does for a rig's images: the same L² projection, of the rays themselves.

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "nearfield/nonnegative.h"
#include "nearfield/vec3.h"

namespace nearfield {

/// One ray of a set: origin and direction in the luminaire frame (m; direction any length),
/// and the flux it carries (W, or lm for a photometric set).
struct FluxRay {
    Vec3 origin, direction;
    double flux = 0;
};

/// How a ray set becomes a planar basis (the planes, spacings, degree) and its coefficients.
struct RayProjectionSettings {
    /// The S plane; 0 = from the rays (auto_s_plane): just in front of their origins, where a
    /// small emitter is small. A fixed plane far from a small emitter (0.30 m for a 6 mm LED)
    /// turns it into a lattice of blobs on a near wall (+43% at 0.5 m, issue 13).
    double s_z_m = 0;
    double m_z_m = 1.05;  ///< the M plane (as the rig's screen)
    int degree = 2;       ///< on all four axes
    /// Knot spacing on S; 0 = from the rays: a sixth of their origins' extent across.
    double s_spacing_m = 0;
    double m_spacing_m = 0.01638;  ///< knot spacing on M
    int margin = 2;              ///< functions beyond the rays' footprint on each side of each axis
    double half_angle_deg = 45;  ///< rays farther than this from +z are left out (reported)
    bool photometric = false;    ///< the fluxes are lm (the file's units)
    int threads = 0;             ///< 0 = hardware concurrency; the solver's too
    /// The non-negative projection (nonnegative.h) after the exact dual, from the same
    /// inner products; the file's bases are then the refined ones it chooses.
    bool nonnegative = false;
    NonnegativeSettings nonnegative_settings;  ///< its solver, when nonnegative
};

/// What a ray set's projection did.
struct RayProjectionReport {
    std::uint64_t rays = 0;  ///< in the set
    std::uint64_t used = 0;  ///< inside the half-angle and travelling towards +z
    double s_z_m = 0;        ///< the S plane used (chosen from the rays when 0 was asked)
    double s_spacing_m = 0;  ///< the S spacing used (chosen from the rays when 0 was asked)
    /// The used rays' origins across (x or y, the larger), when S was chosen from them.
    double origin_extent_m = 0;
    double flux_in = 0;    ///< Σ flux of all rays
    double flux_used = 0;  ///< Σ flux of the rays used
    double flux = 0;       ///< the written light field's flux (Σ L h⁴)
    std::array<std::int64_t, 4> counts{{0, 0, 0, 0}};  ///< nS,u nS,v nM,s nM,t of the file
    bool photometric = false;                          ///< the file's units: lm (else W)
    double seconds = 0;        ///< the projection and the write (wall clock)
    bool nonnegative = false;  ///< the non-negative projection was used
    NonnegativeReport solve;   ///< its iterations, residual, time
    std::vector<std::string>
        warnings;  ///< from the ray set's reader (a header that disagrees with its rays)
};

/// The S plane and spacing chosen for rays whose used origins span `extent_m` across with
/// their largest z at `z_max_m`: z_S = z_max + max(extent/4, 1 mm), h_S = max(extent/6,
/// 0.1 mm). On a wall D' beyond S the basis blurs by about h_S·|1 − D'/Δ| + h_M·D'/Δ
/// (docs/RIG.md): a small h_S close to the emitter keeps near walls sharp, and a plane just
/// in front of the origins keeps the S footprint, and the coefficient count, small.
struct AutoSPlane {
    double s_z_m = 0, s_spacing_m = 0;
};
AutoSPlane auto_s_plane(double extent_m, double z_max_m);

/// Project `rays` onto a planar basis covering their crossings of S and M (plus the margin)
/// and write the .nfl file `out_nfl` atomically. Throws InvalidArgument for bad settings
/// (naming the field) and Error when no ray is usable.
RayProjectionReport project_rays(const std::vector<FluxRay>& rays, const std::string& out_nfl,
                                 const RayProjectionSettings& settings = {},
                                 const std::string& source = "");

/// The same for `n` rays made on demand: ray_at(i, ray) fills ray i (false: no ray). It is
/// called twice per ray, from several threads, and must give the same ray each time — a
/// generator instead of a stored set (10^8 rays would take 5.6 GB as FluxRay).
RayProjectionReport project_rays(std::uint64_t n,
                                 const std::function<bool(std::uint64_t, FluxRay&)>& ray_at,
                                 const std::string& out_nfl,
                                 const RayProjectionSettings& settings = {},
                                 const std::string& source = "");

}  // namespace nearfield
