#pragma once
/// \file geometry.h
/// Two-plane parametrisation of rays (docs/DESIGN.md §2): S is the plane z = z_S (coordinates
/// u, v), M the plane z = z_M (s, t), z_S < z_M, in the luminaire frame, metres.

#include <cmath>

#include "nearfield/vec3.h"

namespace nearfield {

/// Where a ray crosses S and M, and the geometric term g = cos⁴θ / Δ² (1/m²).
struct PlanarCrossing {
    double u = 0, v = 0, s = 0, t = 0;
    double g = 0, inv_g = 0;  ///< the geometric term and its reciprocal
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
    bool cross(const Ray& ray, PlanarCrossing& out) const noexcept {
        const Vec3 d = ray.direction, o = ray.origin;
        if (!(d.z > 0.0) || !std::isfinite(d.x) || !std::isfinite(d.y) || !std::isfinite(d.z) ||
            !std::isfinite(o.x) || !std::isfinite(o.y) || !std::isfinite(o.z))
            return false;
        const double inv_z = 1.0 / d.z, ax = d.x * inv_z, ay = d.y * inv_z;
        out.u = o.x + ax * (m_zs - o.z);
        out.v = o.y + ay * (m_zs - o.z);
        out.s = o.x + ax * (m_zm - o.z);
        out.t = o.y + ay * (m_zm - o.z);
        // cos²θ = 1/(1 + ax² + ay²); g = cos⁴θ/Δ², and 1/g without a division.
        const double inv_cos2 = 1.0 + ax * ax + ay * ay, gap = m_zm - m_zs;
        out.inv_g = inv_cos2 * inv_cos2 * gap * gap;
        out.g = 1.0 / out.inv_g;
        return std::isfinite(out.u) && std::isfinite(out.v) && std::isfinite(out.s) &&
               std::isfinite(out.t);
    }

    /// The ray from (u, v) on S through (s, t) on M (origin on S, direction unnormalised).
    Ray ray(double u, double v, double s, double t) const noexcept {
        return {{u, v, m_zs}, {s - u, t - v, m_zm - m_zs}};
    }

  private:
    double m_zs, m_zm;
};

/// Two coaxial cylinders (the report's §4.2): S of radius R_S, M of radius R_M > R_S around
/// the axis through `axis_origin` along the unit `axis`. On each, the first coordinate is
/// arc length R·φ with φ ∈ [0, 2π) measured from the unit `angular_origin` (⟂ axis),
/// counter-clockwise about the axis; the second is the height along the axis. Light
/// travels outwards: a ray crosses S, then M, where it leaves each cylinder.
struct CylindricalCrossing {
    double u = 0, v = 0, s = 0, t = 0;  ///< arc lengths and heights (m)
    double g = 0;                       ///< cos θS cos θM / d² (1/m²)
};

class CylindricalRig {
  public:
    /// Throws InvalidArgument for non-finite values, a non-unit axis or angular origin, an
    /// angular origin not ⟂ the axis, or radii not 0 < R_S < R_M.
    CylindricalRig(Vec3 axis_origin, Vec3 axis, Vec3 angular_origin, double radius_s_m,
                   double radius_m_m);

    double radius_s() const noexcept { return m_rs; }
    double radius_m() const noexcept { return m_rm; }
    /// 2πR_S and 2πR_M: the period of u and of s.
    double circumference_s() const noexcept { return 2 * M_PI * m_rs; }
    double circumference_m() const noexcept { return 2 * M_PI * m_rm; }

    /// Where the line of `ray` leaves S and M (in its direction of travel). False when the
    /// ray runs parallel to the axis, starts outside M, or is not finite.
    bool cross(const Ray& ray, CylindricalCrossing& out) const noexcept;

    /// The part of cross() that does not depend on the ray's component along the axis,
    /// for rays that differ only in it (a column of a wall parallel to the axis): where the
    /// line leaves S and M as multiples ks < km of the direction, the arc s on M, and the
    /// numerators of cos θ_S and cos θ_M (n_S·d, n_M·d; both normals ⟂ the axis). Then
    /// t = (o − axis origin)·axis + km·(d·axis) and g = n_S·d · n_M·d / ((km − ks)² |d|⁴).
    struct AcrossAxis {
        double ks = 0, km = 0, s = 0, ns_d = 0, nm_d = 0;
    };
    bool cross_across_axis(const Ray& ray, AcrossAxis& out) const noexcept;
    Vec3 axis() const noexcept { return m_a; }
    Vec3 axis_origin() const noexcept { return m_o; }

    /// The ray from (u, v) on S to (s, t) on M (origin on S, direction unnormalised).
    Ray ray(double u, double v, double s, double t) const noexcept;

    /// The point (u, v) of S (arc length u, height v) and S's outward unit normal there.
    Vec3 point_on_s(double u, double v) const noexcept { return point(m_rs, u, v); }
    Vec3 normal_on_s(double u) const noexcept {
        const double phi = u / m_rs;
        return std::cos(phi) * m_e0 + std::sin(phi) * m_e1;
    }
    /// The point of the line through `p` along `d` closest to the axis: a ray origin from
    /// which cross() finds where that line leaves S and M wherever p lies on it.
    Vec3 closest_to_axis(Vec3 p, Vec3 d) const noexcept {
        const Vec3 o = p - m_o, dp = d - dot(d, m_a) * m_a;
        const double a = dot(dp, dp);
        return a > 0 ? p - (dot(o, dp) / a) * d : p;
    }

  private:
    Vec3 point(double r, double arc, double height) const noexcept;
    // Where the line of `r` leaves S and M as multiples ks < km of its direction, with the
    // origin relative to the axis (o) and both vectors' parts perpendicular to it.
    bool leave(const Ray& r, Vec3& o, Vec3& op, Vec3& dp, double& ks, double& km) const noexcept;
    Vec3 m_o, m_a, m_e0, m_e1;
    double m_rs, m_rm;
};

}  // namespace nearfield
