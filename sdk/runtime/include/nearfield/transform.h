#pragma once
/// \file transform.h
/// The luminaire-to-world transform: where a renderer places the luminaire frame (origin at
/// the source, optical axis +z, metres) in its world. A rigid motion world = R·p + t — a
/// light field is measured in metres, so a scale would change the luminaire, not place it.

#include <array>

#include "nearfield/vec3.h"

namespace nearfield {

/// A rigid placement of the luminaire frame (origin at the source, optical axis +z) in a
/// renderer's world: a rotation and a translation.
class LuminaireTransform {
  public:
    LuminaireTransform() = default;
    /// From a row-major 4×4 affine matrix (the renderer's luminaire_to_world). Throws
    /// InvalidArgument unless its 3×3 part is a rotation (orthonormal to 1e-6, det +1) and
    /// its last row is 0 0 0 1.
    static LuminaireTransform from_matrix(const std::array<double, 16>& m);
    /// The luminaire at `position` with its optical axis along `axis` (any length > 0); its
    /// +x is horizontal (⟂ world +y) unless the axis is nearly vertical.
    static LuminaireTransform look_at(Vec3 position, Vec3 axis);

    /// A luminaire-frame point in the world.
    Vec3 to_world_point(Vec3 p) const noexcept { return rotate(p) + m_t; }
    /// A luminaire-frame direction in the world.
    Vec3 to_world_dir(Vec3 d) const noexcept { return rotate(d); }
    /// A world point in the luminaire frame.
    Vec3 to_luminaire_point(Vec3 p) const noexcept { return rotate_back(p - m_t); }
    /// A world direction in the luminaire frame.
    Vec3 to_luminaire_dir(Vec3 d) const noexcept { return rotate_back(d); }
    Ray to_world(const Ray& r) const noexcept {
        return {to_world_point(r.origin), to_world_dir(r.direction)};
    }
    Ray to_luminaire(const Ray& r) const noexcept {
        return {to_luminaire_point(r.origin), to_luminaire_dir(r.direction)};
    }
    /// Row-major 4×4, as from_matrix takes it.
    std::array<double, 16> matrix() const noexcept;

  private:
    Vec3 rotate(Vec3 v) const noexcept {
        return {m_r[0] * v.x + m_r[1] * v.y + m_r[2] * v.z,
                m_r[3] * v.x + m_r[4] * v.y + m_r[5] * v.z,
                m_r[6] * v.x + m_r[7] * v.y + m_r[8] * v.z};
    }
    Vec3 rotate_back(Vec3 v) const noexcept {  // Rᵀ: the inverse of a rotation
        return {m_r[0] * v.x + m_r[3] * v.y + m_r[6] * v.z,
                m_r[1] * v.x + m_r[4] * v.y + m_r[7] * v.z,
                m_r[2] * v.x + m_r[5] * v.y + m_r[8] * v.z};
    }
    std::array<double, 9> m_r{{1, 0, 0, 0, 1, 0, 0, 0, 1}};
    Vec3 m_t{0, 0, 0};
};

}  // namespace nearfield
