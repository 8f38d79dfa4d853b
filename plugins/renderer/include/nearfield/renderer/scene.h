#pragma once
/// \file scene.h
/// A renderable scene: triangles in world space (metres) with a material each, plus where
/// the luminaire sits. Loaded from glTF 2.0 (.gltf or .glb) or built in (walls).

#include <array>
#include <string>
#include <vector>

#include "nearfield/vec3.h"

namespace nearfield {

/// Diffuse (Lambertian, albedo = glTF baseColor) or a perfect mirror (glTF metallic ≈ 1
/// with roughness ≈ 0: metallic ≥ 0.9 and roughness ≤ 0.1) reflecting baseColor (a
/// metal's F0 in glTF's BRDF).
struct Material {
    std::string name;
    std::array<double, 3> albedo{{0.8, 0.8, 0.8}};
    bool mirror = false;
    double luminance_albedo() const {
        return 0.2126 * albedo[0] + 0.7152 * albedo[1] + 0.0722 * albedo[2];
    }
};

struct Triangle {
    Vec3 a, b, c;
    int material = 0;
    int surface = 0;  ///< index into Scene::surfaces (one per glTF mesh primitive instance)
};

/// A named group of triangles (one mesh primitive as placed by one node).
struct Surface {
    std::string name;
    int material = 0;
};

struct Scene {
    std::vector<Triangle> triangles;
    std::vector<Surface> surfaces;
    std::vector<Material> materials;
    /// Luminaire frame → world, row-major 4×4 (affine). Identity: luminaire at the origin,
    /// optical axis +z.
    std::array<double, 16> luminaire_to_world{{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}};
    bool has_luminaire = false;
    std::string luminaire_file;  ///< from the glTF node's extras, if any; relative paths resolved
                                 ///< against the glTF's folder

    /// World-space axis-aligned bounds of all triangles: {xmin, ymin, zmin, xmax, ymax, zmax}.
    std::array<double, 6> bounds() const;
};

/// Load a glTF 2.0 scene. Node matrices and TRS, hierarchies, shared meshes, missing
/// indices (non-indexed), missing materials (glTF's default: white, metallic 1,
/// roughness 1 — diffuse here), sparse accessors, .gltf and .glb, and files without a
/// default scene (then every scene's root nodes). `unit_scale` multiplies positions (e.g.
/// 0.001 for a file in millimetres). The luminaire is the node whose extras hold
/// {"nearfield": {"file": "lamp.nfl"}} (its world rotation and translation place the
/// luminaire frame, +z the optical axis; scale is ignored, the light field is in metres);
/// none is also fine, has_luminaire then stays false; two such nodes are an error. Throws Error for
/// a missing or unreadable file, non-finite vertices, degenerate triangles (naming mesh and
/// triangle), and primitives that are not triangles.
Scene load_gltf(const std::string& path, double unit_scale = 1.0);

/// The built-in wall scene: one diffuse wall (albedo 1) facing the luminaire at z = D,
/// covering ±half_angle_deg around the axis, luminaire at the origin.
Scene wall_scene(double distance_m, double half_angle_deg = 30.0);

}  // namespace nearfield
