#include "nearfield/transform.h"

#include <cmath>
#include <string>

#include "nearfield/error.h"

namespace nearfield {

LuminaireTransform LuminaireTransform::from_matrix(const std::array<double, 16>& m) {
    for (double v : m)
        if (!std::isfinite(v))
            throw InvalidArgument("luminaire transform", "finite values", "a NaN or infinity");
    if (m[12] != 0 || m[13] != 0 || m[14] != 0 || m[15] != 1)
        throw InvalidArgument("luminaire transform", "an affine matrix (last row 0 0 0 1)",
                              std::to_string(m[12]) + " " + std::to_string(m[13]) + " " +
                                  std::to_string(m[14]) + " " + std::to_string(m[15]));
    LuminaireTransform t;
    t.m_r = {m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10]};
    t.m_t = {m[3], m[7], m[11]};
    // RᵀR = I and det R = +1.
    double worst = 0;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            double s = 0;
            for (int k = 0; k < 3; ++k)
                s += t.m_r[std::size_t(3 * k + i)] * t.m_r[std::size_t(3 * k + j)];
            worst = std::max(worst, std::fabs(s - (i == j ? 1.0 : 0.0)));
        }
    const auto& r = t.m_r;
    const double det = r[0] * (r[4] * r[8] - r[5] * r[7]) - r[1] * (r[3] * r[8] - r[5] * r[6]) +
                       r[2] * (r[3] * r[7] - r[4] * r[6]);
    if (worst > 1e-6 || det < 0)
        throw InvalidArgument(
            "luminaire transform",
            "a rotation and a translation (orthonormal, det +1; no scale or mirror)",
            "deviation " + std::to_string(worst) + ", det " + std::to_string(det));
    return t;
}

LuminaireTransform LuminaireTransform::look_at(Vec3 position, Vec3 axis) {
    const double len = length(axis);
    if (!(len > 0) || !std::isfinite(len) || !std::isfinite(position.x + position.y + position.z))
        throw InvalidArgument("luminaire placement", "a finite position and a non-zero axis",
                              "invalid");
    const Vec3 z = (1.0 / len) * axis;
    const Vec3 h = std::fabs(z.y) < 0.9 ? Vec3{0, 1, 0} : Vec3{1, 0, 0};
    const Vec3 x =
        normalize(Vec3{h.y * z.z - h.z * z.y, h.z * z.x - h.x * z.z, h.x * z.y - h.y * z.x});
    const Vec3 y{z.y * x.z - z.z * x.y, z.z * x.x - z.x * x.z, z.x * x.y - z.y * x.x};
    LuminaireTransform t;
    t.m_r = {x.x, y.x, z.x, x.y, y.y,
             z.y, x.z, y.z, z.z};  // columns: the luminaire's axes in the world
    t.m_t = position;
    return t;
}

std::array<double, 16> LuminaireTransform::matrix() const noexcept {
    return {m_r[0], m_r[1], m_r[2], m_t.x, m_r[3], m_r[4], m_r[5], m_t.y,
            m_r[6], m_r[7], m_r[8], m_t.z, 0,      0,      0,      1};
}

}  // namespace nearfield
