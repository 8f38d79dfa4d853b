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
    /// One ray drawn with density ∝ emitted power from `dimensions()` uniforms in [0, 1)
    /// (random or quasi-random); every ray carries flux()/N for N rays.
    virtual Ray emit(const double* u) const = 0;
    /// emit() from a random-number generator.
    Ray emit(Rng& rng) const {
        double u[16];
        for (int i = 0; i < dimensions(); ++i) u[i] = rng.uniform();
        return emit(u);
    }
    /// Irradiance (W/m²) at point `p` on a surface facing −z (a wall z = const), computed
    /// directly from the emitter by quadrature.
    virtual double wall_irradiance(Vec3 p) const = 0;
    /// Largest distance of any emitting point from the origin (m).
    virtual double radius() const = 0;
    /// JSON object describing the luminaire and its parameters.
    virtual std::string describe_json() const = 0;
};

/// Isotropic point source of intensity I (W/sr) at the origin: flux 4πI, E = I cos θ / d².
std::unique_ptr<Luminaire> make_point(double intensity_w_sr = 1.0);

/// Lambertian disk of radius r (m) and radiance L (W·m⁻²·sr⁻¹) centred at the origin,
/// facing +z: flux π r² · π L (DESIGN §6 for its wall irradiance).
std::unique_ptr<Luminaire> make_disk(double radius_m = 0.05, double radiance = 1.0);

/// The closed form of DESIGN §6: on-axis-offset ρ irradiance of the disk on a parallel wall.
double disk_irradiance_closed_form(double radius_m, double radiance, double distance_m, double rho_m);

}  // namespace nearfield

#include <vector>

#include "nearfield/wall_map.h"

namespace nearfield {

/// Ground truth (the report's "real light source", Fig. 10): wall maps at each distance,
/// values at pixel centres computed directly from the luminaire (its wall_irradiance), not
/// through any light field. Walls cover ±half_angle_deg.
std::vector<WallMap> ground_truth_walls(const Luminaire& lum, const std::vector<double>& distances_m,
                                        int pixels = 241, double half_angle_deg = 30.0);

}  // namespace nearfield
