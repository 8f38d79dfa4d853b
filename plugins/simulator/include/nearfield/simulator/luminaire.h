#pragma once
/// \file luminaire.h
/// Synthetic luminaires with exact ground truth, in the luminaire frame (origin at the
/// source, optical axis +z, metres, radiometric units). Each emits rays with power for the
/// virtual rig, and gives the irradiance it produces directly (not through a light field).

#include <memory>
#include <string>

#include "nearfield/rng.h"
#include "nearfield/vec3.h"

namespace nearfield {

class Luminaire {
  public:
    virtual ~Luminaire() = default;
    /// Total emitted flux (W).
    virtual double flux() const = 0;
    /// How many uniforms emit() consumes.
    virtual int dimensions() const = 0;
    /// One emitted ray, drawn with density ∝ emitted power from `dimensions()` uniforms in
    /// [0, 1) (random or quasi-random). Every draw carries flux()/N for N draws; a draw
    /// absorbed inside the luminaire (by a shield, say) returns false and carries nothing.
    virtual bool emit(const double* u, Ray& ray) const = 0;
    /// emit() from a random-number generator.
    bool emit(Rng& rng, Ray& ray) const {
        double u[16];
        for (int i = 0; i < dimensions(); ++i) u[i] = rng.uniform();
        return emit(u, ray);
    }
    /// Whether wall_irradiance() is available (a closed form or deterministic quadrature).
    virtual bool has_direct_irradiance() const { return true; }
    /// Irradiance (W/m²) at point `p` on a surface facing −z (a wall z = const), computed
    /// directly from the emitter by quadrature.
    virtual double wall_irradiance(Vec3 p) const = 0;
    /// Whether radiance_seen() is available: the luminaire's own geometry can be looked at
    /// (the disk, the headlight; not a point or a set of rays).
    virtual bool has_radiance() const { return false; }
    /// The radiance (W·m⁻²·sr⁻¹) that arrives at `eye` from direction `view` (any length;
    /// the light travels along −view): what a camera at `eye` looking along `view` sees of the
    /// luminaire itself, traced back through its geometry (0 where the line sees no emitting
    /// surface). Throws Error when has_radiance() is false.
    virtual double radiance_seen(Vec3 eye, Vec3 view) const;
    /// Whether the flux is luminous (lm, so the acquisition's units are photometric) rather
    /// than radiant (W). The synthetic luminaires are radiometric.
    virtual bool photometric() const { return false; }
    /// Largest distance of any emitting point from the origin (m).
    virtual double radius() const = 0;
    /// JSON object describing the luminaire and its parameters.
    virtual std::string describe_json() const = 0;
};

/// Isotropic point source of intensity I (W/sr) at the origin: flux 4πI, E = I cos θ / d².
std::unique_ptr<Luminaire> make_point(double intensity_w_sr = 1.0);

/// Lambertian disk of radius r (m) and radiance L (W·m⁻²·sr⁻¹) centred at the origin,
/// facing +z: flux π r² · π L (docs/DESIGN.md §6 for its wall irradiance).
std::unique_ptr<Luminaire> make_disk(double radius_m = 0.05, double radiance = 1.0);

/// A procedural low-beam car headlight: an axial cylindrical filament (Lambertian surface)
/// just in front of the focus of a parabolic mirror (focal length 20 mm, aperture 160 mm),
/// with a shield below the filament that leaves only the upper mirror lit, except for a 15°
/// wedge just below +x: the reflected beam falls below the horizon, with a cut-off that
/// rises on the −x side (asymmetric, low-beam-like). Light that leaves without a reflection is
/// stopped by the bulb cap. The mirror is ray traced with Embree. `flux_w` is the filament's
/// emitted flux.
std::unique_ptr<Luminaire> make_headlight(double flux_w = 10.0);

/// The closed form of docs/DESIGN.md §6: on-axis-offset ρ irradiance of the disk on a parallel
/// wall. Throws InvalidArgument for a radius or distance that is not finite > 0, a radiance
/// not finite >= 0 or an offset not finite; finite for every other input (1e300 m too).
double disk_irradiance_closed_form(double radius_m, double radiance, double distance_m,
                                   double rho_m);

}  // namespace nearfield
