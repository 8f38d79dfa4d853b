#pragma once
/// \file geometry.h
/// Two-plane parametrisation of rays (DESIGN §2): S is the plane z = z_S (coordinates
/// u, v), M the plane z = z_M (s, t), z_S < z_M, in the luminaire frame, metres.

#include "nearfield/vec3.h"

namespace nearfield {

/// Where a ray crosses S and M, and the geometric term g = cos⁴θ / Δ² (1/m²).
struct PlanarCrossing {
    double u = 0, v = 0, s = 0, t = 0;
    double g = 0;
};

class PlanarRig {
public:
    /// Throws InvalidArgument unless both are finite and z_s < z_m.
    PlanarRig(double z_s_m, double z_m_m);

    double z_s() const noexcept { return m_zs; }
    double z_m() const noexcept { return m_zm; }
    double gap() const noexcept { return m_zm - m_zs; }

    /// Crossings of the line carrying `ray`. Returns false for rays that do not travel
    /// towards +z (direction.z ≤ 0) or have non-finite components: such rays carry no
    /// measured radiance.
    bool cross(const Ray& ray, PlanarCrossing& out) const noexcept;

    /// The ray from (u, v) on S through (s, t) on M (origin on S, direction unnormalised).
    Ray ray(double u, double v, double s, double t) const noexcept {
        return {{u, v, m_zs}, {s - u, t - v, m_zm - m_zs}};
    }

private:
    double m_zs, m_zm;
};

}  // namespace nearfield
