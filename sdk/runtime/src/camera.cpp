#include "nearfield/camera.h"

#include <cmath>
#include <string>

#include "nearfield/error.h"

namespace nearfield {

namespace {

// The readers' bound on lengths (a luminaire frame of ±1000 km; nfl_io.cpp): beyond it a
// camera's rays, single precision in a ray tracer, are no longer rays.
constexpr double kMaxCoordinate_m = 1e6;

bool finite(Vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

bool within(Vec3 v) {
    return std::fabs(v.x) <= kMaxCoordinate_m && std::fabs(v.y) <= kMaxCoordinate_m &&
           std::fabs(v.z) <= kMaxCoordinate_m;
}

std::string shown(Vec3 v) {
    return message_number(v.x) + ", " + message_number(v.y) + ", " + message_number(v.z);
}

}  // namespace

CameraFrame camera_frame(Vec3 position, Vec3 look_at, Vec3 up, double fov_deg, int width,
                         int height) {
    if (!within(position))
        throw InvalidArgument("camera.position", "finite coordinates within ±1e6 m",
                              shown(position));
    if (!within(look_at))
        throw InvalidArgument("camera.look_at", "finite coordinates within ±1e6 m", shown(look_at));
    const Vec3 view = look_at - position;
    const double distance = length(view);
    if (!(distance > 0))
        throw InvalidArgument("camera.look_at", "a point other than the camera's position",
                              shown(look_at) + " (the position is " + shown(position) + ")");
    if (!finite(up) || !(length(up) > 0) || !std::isfinite(length(up)))
        throw InvalidArgument("camera.up", "a finite non-zero vector", shown(up));
    if (!(fov_deg > 0 && fov_deg < 180))
        throw InvalidArgument("camera.fov_deg", "a field of view in (0, 180) degrees",
                              message_number(fov_deg));
    if (width < 1) throw InvalidArgument("camera.width", "at least 1 pixel", std::to_string(width));
    if (height < 1)
        throw InvalidArgument("camera.height", "at least 1 pixel", std::to_string(height));
    CameraFrame c;
    c.position = position;
    c.forward = (1 / distance) * view;
    const Vec3 u = (1 / length(up)) * up;
    const Vec3 r = cross(c.forward, u);
    // sin of the angle between up and the view: below ~1e-9 the right vector is rounding
    // noise (or exactly zero for a camera looking straight along up).
    if (!(length(r) > 1e-9))
        throw InvalidArgument("camera.up", "a vector not parallel to the view direction",
                              shown(up) + " along the view " + shown(c.forward));
    c.right = normalize(r);
    c.up = cross(c.right, c.forward);
    c.tan_half_x = std::tan(0.5 * fov_deg * M_PI / 180.0);
    c.tan_half_y = c.tan_half_x * height / width;
    c.width = width, c.height = height;
    return c;
}

}  // namespace nearfield
