#include "nearfield/geometry.h"

#include <string>

#include "nearfield/error.h"

namespace nearfield {

PlanarRig::PlanarRig(double z_s_m, double z_m_m) : m_zs(z_s_m), m_zm(z_m_m) {
    if (!std::isfinite(z_s_m) || !std::isfinite(z_m_m) || !(z_m_m > z_s_m))
        throw InvalidArgument("planes", "finite z_S < z_M",
                              "z_S = " + std::to_string(z_s_m) + ", z_M = " + std::to_string(z_m_m));
}

bool PlanarRig::cross(const Ray& r, PlanarCrossing& c) const noexcept {
    const Vec3 d = r.direction;
    if (!(d.z > 0.0) || !std::isfinite(d.x) || !std::isfinite(d.y) || !std::isfinite(d.z) ||
        !std::isfinite(r.origin.x) || !std::isfinite(r.origin.y) || !std::isfinite(r.origin.z))
        return false;
    const double ax = d.x / d.z, ay = d.y / d.z;
    c.u = r.origin.x + ax * (m_zs - r.origin.z);
    c.v = r.origin.y + ay * (m_zs - r.origin.z);
    c.s = r.origin.x + ax * (m_zm - r.origin.z);
    c.t = r.origin.y + ay * (m_zm - r.origin.z);
    // cos²θ = 1/(1 + ax² + ay²); g = cos⁴θ/Δ², computed without the square root.
    const double inv_cos2 = 1.0 + ax * ax + ay * ay;
    const double gap = m_zm - m_zs;
    c.g = 1.0 / (inv_cos2 * inv_cos2 * gap * gap);
    return std::isfinite(c.u) && std::isfinite(c.v) && std::isfinite(c.s) && std::isfinite(c.t);
}

}  // namespace nearfield
