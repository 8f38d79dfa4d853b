#include "nearfield/geometry.h"

#include <string>

#include "nearfield/error.h"

namespace nearfield {

PlanarRig::PlanarRig(double z_s_m, double z_m_m) : m_zs(z_s_m), m_zm(z_m_m) {
    if (!std::isfinite(z_s_m) || !std::isfinite(z_m_m) || !(z_m_m > z_s_m))
        throw InvalidArgument(
            "planes", "finite z_S < z_M",
            "z_S = " + std::to_string(z_s_m) + ", z_M = " + std::to_string(z_m_m));
}

namespace {}  // namespace

CylindricalRig::CylindricalRig(Vec3 o, Vec3 a, Vec3 e0, double rs, double rm)
    : m_o(o), m_a(a), m_e0(e0), m_rs(rs), m_rm(rm) {
    auto finite = [](Vec3 v) {
        return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
    };
    if (!finite(o) || !finite(a) || !finite(e0))
        throw InvalidArgument("cylinder", "finite vectors", "non-finite");
    if (std::fabs(length(a) - 1) > 1e-9)
        throw InvalidArgument("cylinder axis", "a unit vector", std::to_string(length(a)));
    if (std::fabs(length(e0) - 1) > 1e-9 || std::fabs(dot(a, e0)) > 1e-9)
        throw InvalidArgument("cylinder angular origin", "a unit vector perpendicular to the axis",
                              "not");
    if (!std::isfinite(rs) || !std::isfinite(rm) || !(rs > 0) || !(rm > rs))
        throw InvalidArgument("cylinder radii", "0 < R_S < R_M",
                              std::to_string(rs) + ", " + std::to_string(rm));
    m_e1 = nearfield::cross(a, e0);
}

Vec3 CylindricalRig::point(double r, double arc, double height) const noexcept {
    const double phi = arc / r;
    return m_o + height * m_a + (r * std::cos(phi)) * m_e0 + (r * std::sin(phi)) * m_e1;
}

Ray CylindricalRig::ray(double u, double v, double s, double t) const noexcept {
    const Vec3 p = point(m_rs, u, v), q = point(m_rm, s, t);
    return {p, q - p};
}

bool CylindricalRig::leave(const Ray& r, Vec3& o, Vec3& op, Vec3& dp, double& ks,
                           double& km) const noexcept {
    o = r.origin - m_o;
    const Vec3 d = r.direction;
    if (!std::isfinite(o.x + o.y + o.z + d.x + d.y + d.z)) return false;
    // Components perpendicular to the axis: |o⊥ + k d⊥|² = R² has the outgoing root
    // k = (−b + √(b² − a(|o⊥|² − R²)))/a with a = |d⊥|², b = o⊥·d⊥.
    op = o - dot(o, m_a) * m_a, dp = d - dot(d, m_a) * m_a;
    const double a = dot(dp, dp), b = dot(op, dp), oo = dot(op, op);
    if (!(a > 1e-300) || oo >= m_rm * m_rm) return false;
    auto root = [&](double R, double& k) {
        const double disc = b * b - a * (oo - R * R);
        if (!(disc >= 0)) return false;
        k = (-b + std::sqrt(disc)) / a;
        return true;
    };
    return root(m_rs, ks) && root(m_rm, km) && km > ks;
}

bool CylindricalRig::cross(const Ray& r, CylindricalCrossing& c) const noexcept {
    Vec3 o, op, dp;
    double ks = 0, km = 0;
    if (!leave(r, o, op, dp, ks, km)) return false;
    const Vec3 d = r.direction;
    const Vec3 ps = o + ks * d, pm = o + km * d;
    auto coords = [&](Vec3 p, double R, double& arc, double& h) {
        double phi = std::atan2(dot(p, m_e1), dot(p, m_e0));
        if (phi < 0) phi += 2 * M_PI;
        arc = R * phi;
        h = dot(p, m_a);
    };
    coords(ps, m_rs, c.u, c.v);
    coords(pm, m_rm, c.s, c.t);
    // θ between the ray and each cylinder's outward normal (the radial direction there).
    const double dl = length(d);
    const Vec3 ns = (1.0 / m_rs) * (ps - dot(ps, m_a) * m_a),
               nm = (1.0 / m_rm) * (pm - dot(pm, m_a) * m_a);
    const double cs = dot(ns, d) / dl, cm = dot(nm, d) / dl;
    const double dist2 = (km - ks) * (km - ks) * dl * dl;
    c.g = cs * cm / dist2;
    return c.g > 0 && std::isfinite(c.g);
}

bool CylindricalRig::cross_across_axis(const Ray& r, AcrossAxis& c) const noexcept {
    // cross() with the axial parts dropped: k, the arcs and the normals' dot products use
    // the components perpendicular to the axis only.
    Vec3 o, op, dp;
    if (!leave(r, o, op, dp, c.ks, c.km)) return false;
    const Vec3 ps = op + c.ks * dp, pm = op + c.km * dp;
    double phi = std::atan2(dot(pm, m_e1), dot(pm, m_e0));
    if (phi < 0) phi += 2 * M_PI;
    c.s = m_rm * phi;
    c.ns_d = dot(ps, dp) / m_rs;
    c.nm_d = dot(pm, dp) / m_rm;
    return true;
}

}  // namespace nearfield
