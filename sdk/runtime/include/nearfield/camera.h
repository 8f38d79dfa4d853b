#pragma once
/// \file camera.h
/// The pinhole camera of nearfield's images (luminance_image, a scene's camera view): its
/// frame from a position, a target and an up vector, and each pixel's ray. The one rule of
/// which cameras are valid, so every image refuses the same cameras by the same names.

#include "nearfield/vec3.h"

namespace nearfield {

/// An orthonormal camera frame, metres in the frame of the position and target.
struct CameraFrame {
    Vec3 position;
    Vec3 forward, right, up;                ///< unit vectors: view direction, image x, image y
    double tan_half_x = 0, tan_half_y = 0;  ///< tangents of the half fields of view
    int width = 0, height = 0;              ///< pixels
    /// The direction (not normalised) from the camera through the centre of pixel (x, y),
    /// row 0 at the top.
    Vec3 pixel_direction(int x, int y) const {
        const double sx = (2 * (x + 0.5) / width - 1) * tan_half_x,
                     sy = (1 - 2 * (y + 0.5) / height) * tan_half_y;
        return forward + sx * right + sy * up;
    }
};

/// The frame of a camera at `position` looking at `look_at` with `up` (any length, not
/// parallel to the view), a horizontal field of view of `fov_deg` over width x height
/// pixels. Throws InvalidArgument naming the field: camera.position or camera.look_at not
/// finite or beyond ±1e6 m (the readers' bound on lengths), the two the same point, camera.up zero,
/// non-finite or parallel to the view (a camera looking straight down with up +z), camera.fov_deg
/// outside (0, 180), camera.width or camera.height below 1.
CameraFrame camera_frame(Vec3 position, Vec3 look_at, Vec3 up, double fov_deg, int width,
                         int height);

}  // namespace nearfield
