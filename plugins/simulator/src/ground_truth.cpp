#include "nearfield/simulator/ground_truth.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>
#include <thread>
#include <vector>

#include "emit_rays.h"
#include "nearfield/camera.h"
#include "nearfield/error.h"
#include "nearfield/parallel.h"
#include "nearfield/progress.h"
#include "nearfield/quadrature.h"
#include "nearfield/size_limit.h"

namespace nearfield {

std::vector<WallMap> ground_truth_walls(const Luminaire& lum, const std::vector<double>& distances,
                                        int pixels, double half_angle_deg, std::uint64_t rays,
                                        std::uint64_t seed) {
    std::vector<WallMap> walls;
    for (double d : distances) walls.push_back(make_wall(d, half_angle_deg, pixels));
    return ground_truth_on_walls(lum, std::move(walls), rays, seed);
}

std::vector<WallMap> ground_truth_on_walls(const Luminaire& lum, std::vector<WallMap> out,
                                           std::uint64_t rays, std::uint64_t seed) {
    if (lum.has_direct_irradiance()) {
        for (WallMap& w : out) {
            const auto xs = w.xs(), ys = w.ys();
            for (int y = 0; y < w.ny; ++y)
                for (int x = 0; x < w.nx; ++x)
                    w.values[std::size_t(y) * std::size_t(w.nx) + std::size_t(x)] =
                        lum.wall_irradiance({xs[std::size_t(x)], ys[std::size_t(y)], w.distance_m});
        }
        return out;
    }
    // Traced: every ray's crossing of each wall plane, binned; W per ray / pixel area.
    const int threads = thread_count();
    std::vector<std::size_t> offset(out.size() + 1, 0);
    for (std::size_t w = 0; w < out.size(); ++w) offset[w + 1] = offset[w] + out[w].values.size();
    std::vector<std::vector<double>> acc(static_cast<std::size_t>(threads));
    for (auto& a : acc) a.assign(offset.back(), 0.0);
    detail::for_each_emitted_ray(
        lum, rays, seed, threads, "ground truth", [&](int t, const Ray& ray) {
            auto& a = acc[std::size_t(t)];
            for (std::size_t w = 0; w < out.size(); ++w) {
                const WallMap& wm = out[w];
                const double k = (wm.distance_m - ray.origin.z) / ray.direction.z;
                if (!(k > 0)) continue;
                const double px = ray.origin.x + k * ray.direction.x,
                             py = ray.origin.y + k * ray.direction.y;
                const int ix = int(
                    std::floor((px - wm.extent_m[0]) / (wm.extent_m[2] - wm.extent_m[0]) * wm.nx));
                const int iy = int(
                    std::floor((wm.extent_m[3] - py) / (wm.extent_m[3] - wm.extent_m[1]) * wm.ny));
                if (ix < 0 || iy < 0 || ix >= wm.nx || iy >= wm.ny) continue;
                a[offset[w] + std::size_t(iy) * std::size_t(wm.nx) + std::size_t(ix)] += 1.0;
            }
        });
    for (std::size_t w = 0; w < out.size(); ++w) {
        WallMap& wm = out[w];
        const double area =
            (wm.extent_m[2] - wm.extent_m[0]) / wm.nx * (wm.extent_m[3] - wm.extent_m[1]) / wm.ny;
        const double per_ray = lum.flux() / double(rays) / area;
        for (std::size_t i = 0; i < wm.values.size(); ++i) {
            double s = 0;
            for (int t = 0; t < threads; ++t) s += acc[std::size_t(t)][offset[w] + i];
            wm.values[i] = s * per_ray;
        }
    }
    return out;
}

WallMap disk_closed_form_wall(const WallMap& wall, double radius_m, double radiance) {
    WallMap out = wall;
    const auto xs = wall.xs(), ys = wall.ys();
    for (int y = 0; y < wall.ny; ++y)
        for (int x = 0; x < wall.nx; ++x)
            out.values[std::size_t(y) * std::size_t(wall.nx) + std::size_t(x)] =
                disk_irradiance_closed_form(radius_m, radiance, wall.distance_m,
                                            std::hypot(xs[std::size_t(x)], ys[std::size_t(y)]));
    return out;
}

LuminanceImage ground_truth_view(const Luminaire& lum, const PinholeCamera& cam,
                                 int samples_per_side) {
    if (!lum.has_radiance())
        throw Error("ground truth view: the luminaire has no geometry to look at (" +
                    lum.describe_json() + ")");
    if (samples_per_side < 1 || samples_per_side > 16)
        throw InvalidArgument("samples_per_side", "1 to 16", std::to_string(samples_per_side));
    const CameraFrame c =
        camera_frame(cam.position, cam.look_at, cam.up, cam.fov_deg, cam.width, cam.height);
    const std::uint64_t pixels = std::uint64_t(c.width) * std::uint64_t(c.height);
    check_array_size("camera.width x camera.height", pixels, sizeof(double), "pixels");
    LuminanceImage img;
    img.width = c.width;
    img.height = c.height;
    img.values.assign(std::size_t(pixels), 0.0);
    const int n = samples_per_side;
    Progress progress("ground truth view", std::uint64_t(c.height), "rows");
    parallel_chunks(std::uint64_t(c.height), 0, [&](int, std::uint64_t y) {
        for (int x = 0; x < c.width; ++x) {
            double sum = 0;
            for (int j = 0; j < n; ++j)
                for (int i = 0; i < n; ++i) {
                    // The point (i + ½)/n, (j + ½)/n of the pixel (pixel_direction's centre
                    // is ½, ½): one pixel spans 2·tan_half / width in the image plane.
                    const double sx = (2 * (x + (i + 0.5) / n) / c.width - 1) * c.tan_half_x,
                                 sy = (1 - 2 * (double(y) + (j + 0.5) / n) / c.height) *
                                      c.tan_half_y;
                    sum += lum.radiance_seen(c.position, c.forward + sx * c.right + sy * c.up);
                }
            img.values[y * std::uint64_t(c.width) + std::uint64_t(x)] = sum / (n * n);
        }
        progress.add(1);
    });
    progress.finish();
    return img;
}

}  // namespace nearfield
