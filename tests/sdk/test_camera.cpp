// The camera rule (camera.h) that luminance_image and a scene's camera view share: every
// camera that once reached Embree's ray.valid() assertion (a camera looking straight down
// with up +z, a NaN position) is refused here by field, and a valid frame is orthonormal.
#include <catch2/catch.hpp>
#include <cmath>

#include "nearfield/camera.h"
#include "nearfield/error.h"
#include "nearfield/luminance_image.h"
#include "support/synthetic_field.h"

using namespace nearfield;

TEST_CASE("camera: bad cameras are refused by field, before any pixel", "[camera][hostile]") {
    const Vec3 p{0, 0, 3}, at{0, 0, 0}, up{0, 1, 0};
    auto refused = [](Vec3 pos, Vec3 look, Vec3 u, double fov, int w, int h) {
        try {
            camera_frame(pos, look, u, fov, w, h);
        } catch (const InvalidArgument& e) {
            return e.field() + ": " + e.found();
        }
        return std::string("accepted");
    };
    // Looking straight down along up (the abort), and nearly so.
    CHECK(refused(p, at, {0, 0, 1}, 10, 8, 8) == "camera.up: 0, 0, 1 along the view 0, 0, -1");
    CHECK(refused(p, at, {0, 1e-12, 1}, 10, 8, 8).rfind("camera.up: ", 0) == 0);
    CHECK(refused({NAN, 0, 3}, at, up, 10, 8, 8) == "camera.position: nan, 0, 3");
    CHECK(refused(p, {0, INFINITY, 0}, up, 10, 8, 8) == "camera.look_at: 0, inf, 0");
    CHECK(refused({0, 0, 2e6}, at, up, 10, 8, 8) == "camera.position: 0, 0, 2e+06");
    CHECK(refused(p, p, up, 10, 8, 8) == "camera.look_at: 0, 0, 3 (the position is 0, 0, 3)");
    CHECK(refused(p, at, {0, 0, 0}, 10, 8, 8) == "camera.up: 0, 0, 0");
    CHECK(refused(p, at, {NAN, 1, 0}, 10, 8, 8) == "camera.up: nan, 1, 0");
    CHECK(refused(p, at, up, 180, 8, 8) == "camera.fov_deg: 180");
    CHECK(refused(p, at, up, NAN, 8, 8) == "camera.fov_deg: nan");
    CHECK(refused(p, at, up, 10, 0, 8) == "camera.width: 0");
    CHECK(refused(p, at, up, 10, 8, -1) == "camera.height: -1");
    CHECK(refused(p, at, up, 10, 8, 8) == "accepted");
}

TEST_CASE("camera: the frame is orthonormal and its centre ray looks at the target", "[camera]") {
    const CameraFrame c = camera_frame({1, 2, 3}, {0, 0, 0}, {0, 0, 5}, 40, 4, 2);
    auto len = [](Vec3 v) { return std::sqrt(dot(v, v)); };
    CHECK(len(c.forward) == Approx(1).epsilon(1e-15));
    CHECK(len(c.right) == Approx(1).epsilon(1e-15));
    CHECK(len(c.up) == Approx(1).epsilon(1e-15));
    CHECK(std::fabs(dot(c.forward, c.right)) < 1e-15);
    CHECK(std::fabs(dot(c.forward, c.up)) < 1e-15);
    CHECK(c.up.z > 0);  // image y leans towards the given up
    CHECK(c.tan_half_x == Approx(std::tan(20 * M_PI / 180)).epsilon(1e-15));
    CHECK(c.tan_half_y == Approx(c.tan_half_x / 2).epsilon(1e-15));
    // The four central pixels' rays straddle the view direction symmetrically.
    const Vec3 sum = c.pixel_direction(1, 0) + c.pixel_direction(2, 1);
    CHECK(len(sum - 2.0 * c.forward) < 1e-15);
}

TEST_CASE("luminance_image refuses bad cameras and impossible sizes by field",
          "[camera][hostile]") {
    const LightField lf = nearfield_test::synthetic_field(2, 1, 0.1, 1.0, 0.2, -0.7, -0.6);
    PinholeCamera cam;
    cam.position = {0, 0, 3};
    cam.up = {0, 0, 1};  // along the view: refused as camera_frame refuses it
    CHECK_THROWS_WITH(luminance_image(lf, cam),
                      Catch::Contains("field 'camera.up'") &&
                          Catch::Contains("not parallel to the view direction"));
    cam.up = {0, 1, 0};
    cam.width = cam.height = 200000;  // 4e10 pixels: sized before anything is allocated
    CHECK_THROWS_WITH(luminance_image(lf, cam),
                      Catch::Contains("field 'camera.width x camera.height'") &&
                          Catch::Contains("found 40000000000 pixels (920000000000 bytes)"));
    cam.width = cam.height = 16;
    const LuminanceImage img = luminance_image(lf, cam);
    CHECK(img.values.size() == 256);
}
