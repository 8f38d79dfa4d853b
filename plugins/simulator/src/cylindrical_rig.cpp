#include "nearfield/simulator/cylindrical_rig.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "emit_rays.h"
#include "nearfield/bspline.h"
#include "nearfield/error.h"
#include "nearfield/manifest.h"
#include "nearfield/output_file.h"
#include "nearfield/parallel.h"
#include "rig_grid.h"
#include "rig_images.h"

namespace nearfield {

namespace {

// The horizontal frame of filter position m at luminaire angle φ: outward normal n (the
// direction of the tangent point) and tangential direction e (increasing φ).
struct Frame {
    double nx, nz, ex, ez;
};
Frame frame(double phi) { return {std::sin(phi), std::cos(phi), std::cos(phi), -std::sin(phi)}; }

}  // namespace

double slide_arc(const std::string& projection, double radius_s, double plane_r, double x) {
    // radial: the cylinder point on the horizontal line from the axis through the slide
    // point; perpendicular: the cylinder point straight behind it (same tangential offset);
    // unprojected: the flat slide of the planar rig, arc length = offset.
    if (projection == "radial") return radius_s * std::atan2(x, plane_r);
    if (projection == "perpendicular")
        return std::fabs(x) < radius_s ? radius_s * std::asin(x / radius_s) : HUGE_VAL;
    if (projection == "unprojected") return x;
    throw InvalidArgument("projection", "'radial', 'perpendicular' or 'unprojected'",
                          "'" + projection + "'");
}

namespace {

double plane_distance(const std::string& position, double radius_s, double aperture_rad) {
    if (position == "tangent") return radius_s;
    if (position == "inner")
        return radius_s * std::cos(0.5 * aperture_rad);  // the slide's ends on S
    throw InvalidArgument("position", "'tangent' or 'inner'", "'" + position + "'");
}

}  // namespace

std::array<int, 2> cylindrical_grid(const CylindricalRigSettings& s, const Luminaire& lum) {
    if (!(s.filter_spacing_m > 0))
        throw InvalidArgument("filter_spacing_m", "a spacing > 0",
                              std::to_string(s.filter_spacing_m));
    const double h = s.filter_spacing_m, R = lum.radius();
    // Angles: rays from the source towards ±half_angle leave S within R_S·θ + R of the
    // axis' arc origin; the basis must be complete there (as the planar rig's grid).
    const double U = s.radius_s_m * s.half_angle_deg * M_PI / 180 + R;
    // Heights: the planar rig's footprint rule with the screen at R_M.
    const double V = R + (0.5 * s.screen_size_m[1] + R) * s.radius_s_m / s.radius_m_m;
    return {detail::positions_covering(U, h, s.filter_degree, s.filter_margin),
            detail::positions_covering(V, h, s.filter_degree, s.filter_margin)};
}

CylindricalRigSettings cylindrical_preset(const std::string& name, const Luminaire& lum) {
    CylindricalRigSettings s;
    s.preset = name;
    if (name == "small") {
        // A 90 mm slide (h = 30 mm). Without a filter margin the planar rig's 136.5 mm one
        // gave the disk 1.19% RMS of the peak at 3 m (the finite basis's edge, not the
        // resolution: 0.30% with the margin); 30 mm with the margin gives 0.23%
        // (docs/CYLINDRICAL.md).
        s.filter_spacing_m = 0.03;
        s.pixels = {160, 160};
        s.rays = 40'000'000;
    } else if (name == "paper") {
        // §6: the 136.5 mm filter, 9 × 7 (angle × height) positions, the paper's camera.
        s.pixels = {960, 840};
        s.grid = {9, 7};
        s.rays = 400'000'000;
    } else {
        throw InvalidArgument("preset", "'small' or 'paper'", "'" + name + "'");
    }
    if (s.grid[0] == 0) s.grid = cylindrical_grid(s, lum);
    return s;
}

SimulationReport simulate_cylindrical(const Luminaire& lum, const CylindricalRigSettings& s,
                                      const std::string& dir) {
    const int gu = s.grid[0], gv = s.grid[1], W = s.pixels[0], H = s.pixels[1];
    if (gu < 1 || gv < 1 || W < 1 || H < 1)
        throw InvalidArgument("rig", "a grid and pixels > 0", "empty");
    if (!(s.radius_m_m > s.radius_s_m) || !(s.radius_s_m > lum.radius()))
        throw InvalidArgument("cylinders", "luminaire radius < R_S < R_M",
                              std::to_string(s.radius_s_m) + ", " + std::to_string(s.radius_m_m));
    // Made after the settings are checked; removed again if the run fails before it writes.
    const OutputFolder folder(dir);
    const double h = s.filter_spacing_m, RS = s.radius_s_m, RM = s.radius_m_m;
    const int p = s.filter_degree;
    const UniformBSpline fu(p, h, -0.5 * (gu - 1) * h, std::size_t(gu));  // arc length on S
    const UniformBSpline fv(p, h, -0.5 * (gv - 1) * h, std::size_t(gv));  // height
    const UniformBSpline slide(p, h, 0.0, 1);                             // one slide, centred at 0
    const double aperture = (p + 1) * h / RS;
    const double plane_r = plane_distance(s.position, RS, aperture);
    const bool curved = s.projection == "curved";  // the ideal filter on S itself (Fig. 4)
    if (s.screen != "planar" && s.screen != "curved")
        throw InvalidArgument("screen", "'planar' or 'curved'", "'" + s.screen + "'");
    const bool curved_screen = s.screen == "curved";
    if (!curved) slide_arc(s.projection, RS, plane_r, 0.0);  // validates the projection name
    // The slide's plane offsets whose arc can fall inside the filter's support, |a| <
    // half_support: each projection's arc grows with |x|, so |x| < its inverse at
    // half_support (radial: plane_r·tan, perpendicular: R_S·sin; past a quarter turn, any x).
    // Most of the positions a ray is tried against lie far from it; this rejects them
    // without slide_arc's string compares and atan2 (85% of the simulation's time: 53 s for
    // the disk's small preset, 9 s for the planar rig's). The loosened bound (1 + 1e-9)
    // keeps every ray the exact test below would keep, so the images are unchanged.
    const double half_support = 0.5 * (p + 1) * h;
    double x_reach = HUGE_VAL;
    if (!curved) {
        const double turn = half_support / RS;
        if (s.projection == "radial" && turn < 0.5 * M_PI) x_reach = plane_r * std::tan(turn);
        if (s.projection == "perpendicular" && turn < 0.5 * M_PI) x_reach = RS * std::sin(turn);
        if (s.projection == "unprojected") x_reach = half_support;
        x_reach *= 1 + 1e-9;
    }
    std::vector<Frame> fr(static_cast<std::size_t>(gu));
    for (int m = 0; m < gu; ++m) fr[std::size_t(m)] = frame(fu.centre(std::size_t(m)) / RS);
    const double s0 = -0.5 * s.screen_size_m[0], t1 = 0.5 * s.screen_size_m[1];
    const double dx = s.screen_size_m[0] / W, dy = s.screen_size_m[1] / H;
    const std::size_t image_px = std::size_t(W) * std::size_t(H);
    const std::uint64_t rays = s.rays ? s.rays : 10'000'000;
    const double weight = lum.flux() / double(rays) / (dx * dy);
    const float floor_t = s.slide_range > 0 ? float(1.0 / s.slide_range) : 0.0f;
    const int threads = thread_count(s.threads);

    std::vector<std::vector<float>> acc(static_cast<std::size_t>(threads));
    for (auto& img : acc) img.assign(std::size_t(gu) * std::size_t(gv) * image_px, 0.0f);
    const auto t_start = std::chrono::steady_clock::now();
    detail::for_each_emitted_ray(
        lum, rays, s.seed, threads, "simulate", [&](int t, const Ray& ray) {
            std::vector<float>& img = acc[std::size_t(t)];
            const Vec3 o = ray.origin, d = ray.direction;
            double wv[kMaxDegree + 1];
            for (int m = 0; m < gu; ++m) {
                const Frame& f = fr[std::size_t(m)];
                const double dn = d.x * f.nx + d.z * f.nz, on = o.x * f.nx + o.z * f.nz;
                if (!(dn > 0) || on >= plane_r) continue;  // not towards this position's slide
                // Where the ray meets the plane at distance r from the axis (offset along the
                // tangent, height), and where it leaves the cylinder of radius R (arc length from
                // φ_m, height).
                auto on_plane = [&](double r, double& x, double& y) {
                    const double k = (r - on) / dn;
                    x = (o.x + k * d.x) * f.ex + (o.z + k * d.z) * f.ez;
                    y = o.y + k * d.y;
                };
                auto on_cylinder = [&](double R, double& arc, double& y) {
                    const double A = d.x * d.x + d.z * d.z, B = o.x * d.x + o.z * d.z,
                                 C = o.x * o.x + o.z * o.z - R * R;
                    const double k = (-B + std::sqrt(B * B - A * C)) / A;
                    const double px = o.x + k * d.x, pz = o.z + k * d.z;
                    arc = R * std::atan2(px * f.ex + pz * f.ez, px * f.nx + pz * f.nz);
                    y = o.y + k * d.y;
                };
                // The slide: its plane at distance plane_r from the axis, transmittance the
                // cylinder's filter carried by the projection; or the curved filter on S.
                double a = 0, yf = 0;
                if (curved) {
                    on_cylinder(RS, a, yf);
                } else {
                    double xf = 0;
                    on_plane(plane_r, xf, yf);
                    if (!(std::fabs(xf) < x_reach)) continue;
                    a = slide_arc(s.projection, RS, plane_r, xf);
                }
                if (!(std::fabs(a) < half_support)) continue;
                const double wu = slide.value(0, a);
                // The screen: the plane tangent to M, or M itself.
                double xs = 0, ys = 0;
                if (curved_screen)
                    on_cylinder(RM, xs, ys);
                else
                    on_plane(RM, xs, ys);
                const int ix = int(std::floor((xs - s0) / dx)),
                          iy = int(std::floor((t1 - ys) / dy));
                if (ix < 0 || ix >= W || iy < 0 || iy >= H) continue;
                const std::ptrdiff_t n0 = fv.nonzero(yf, wv);
                const std::size_t pix = std::size_t(iy) * std::size_t(W) + std::size_t(ix);
                for (int j = 0; j <= p; ++j) {
                    const std::ptrdiff_t nn = n0 + j;
                    if (nn < 0 || nn >= gv) continue;
                    const float tr = std::max(float(wu * wv[j]), floor_t);
                    img[(std::size_t(m) * std::size_t(gv) + std::size_t(nn)) * image_px + pix] +=
                        float(weight) * tr;
                }
            }
        });
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    for (int t = 1; t < threads; ++t)
        for (std::size_t i = 0; i < acc[0].size(); ++i) acc[0][i] += acc[std::size_t(t)][i];

    Manifest man;
    man.configuration = "cylindrical";
    man.radius_s_m = RS;
    man.radius_m_m = RM;
    man.filter_projection = s.projection;
    man.filter_position = s.position;
    man.filter_degree = p;
    man.filter_spacing_m = {h, h};
    man.filter_origin_m = {fu.origin(), fv.origin()};
    man.filter_grid = {gu, gv};
    man.screen_shape = s.screen;
    man.screen_size_m = s.screen_size_m;
    man.screen_center_m = {0, 0};
    man.screen_pixels = {W, H};
    man.screen_degree = s.screen_degree;
    man.screen_spacing_m = {s.screen_spacing_m, s.screen_spacing_m};
    man.units = lum.photometric() ? "photometric" : "radiometric";
    for (int m = 0; m < gu; ++m)
        for (int n = 0; n < gv; ++n) {
            const std::string file = "img_" + std::to_string(m) + "_" + std::to_string(n) + ".exr";
            detail::write_rig_image(
                dir + "/" + file,
                acc[0].data() + (std::size_t(m) * std::size_t(gv) + std::size_t(n)) * image_px, W,
                H);
            man.images.push_back({{m, n}, file, 1.0});
        }
    man.luminaire_json = "{\"model\":" + lum.describe_json() + ",\"rays\":" + std::to_string(rays) +
                         ",\"seed\":" + std::to_string(s.seed) +
                         ",\"slide_range\":" + std::to_string(s.slide_range) + ",\"preset\":\"" +
                         s.preset + "\",\"rig\":\"cylindrical\"}";
    write_manifest(dir + "/manifest.json", man);
    SimulationReport rep;
    rep.rays = rays;
    rep.seconds = seconds;
    rep.images = gu * gv;
    rep.grid = {gu, gv};
    rep.flux_emitted_w = lum.flux();
    // The same camera bracket as the planar rig (this rig's images are noise-free, but a
    // lab's would be taken the same way); plus the rotation stage's step.
    rep.cost = acquisition_cost(rep.images, s.pixels, PlanarRigSettings{}.exposures_s);
    return rep;
}

double max_parallax_error(double radius_s, double aperture_rad, int degree,
                          const std::string& projection, const std::string& position,
                          double source_radius) {
    // The filter on S: one B-spline of degree p whose support (p+1)h spans the aperture.
    const double h = aperture_rad * radius_s / (degree + 1);
    const UniformBSpline f(degree, h, 0.0, 1);
    const double peak = f.value(0, 0.0);
    const double plane_r = plane_distance(position, radius_s, aperture_rad);
    slide_arc(projection, radius_s, plane_r, 0.0);
    // Rays from source points (polar grid within source_radius) through points of S
    // within the aperture and a margin (rays through the slide's support whose cylinder
    // crossing lies just outside the filter count too).
    const int nr = 40, nb = 96, nc = 400;
    double worst = 0;
    for (int ir = 0; ir <= nr; ++ir) {
        const double r = source_radius * ir / nr * (1 - 1e-9);  // strictly inside S
        for (int ib = 0; ib < (ir ? nb : 1); ++ib) {
            const double b = 2 * M_PI * ib / nb;
            const double x0 = r * std::sin(b), z0 = r * std::cos(b);
            for (int ic = 0; ic <= nc; ++ic) {
                const double phi = aperture_rad * (ic / double(nc) - 0.5) * 1.5;
                const double cx = radius_s * std::sin(phi), cz = radius_s * std::cos(phi);
                const double dxr = cx - x0, dzr = cz - z0;
                if (!(dzr > 0) || z0 >= plane_r) continue;  // never reaches the slide's plane
                const double k = (plane_r - z0) / dzr;
                const double xp = x0 + k * dxr;
                const double a_slide = slide_arc(projection, radius_s, plane_r, xp);
                const double v_true = f.value(0, radius_s * phi);
                const double v_slide = std::isfinite(a_slide) ? f.value(0, a_slide) : 0.0;
                worst = std::max(worst, std::fabs(v_true - v_slide) / peak);
            }
        }
    }
    return worst;
}

double max_reprojection_error(double radius_s, double distance, double aperture_rad,
                              double source_radius, double pixel_m) {
    const double RS = radius_s, RM = radius_s + distance;
    // Horizontal section; the filter centred at φ = 0, the screen the plane z = R_M.
    // g_plane/g_cyl for the ray from filter point y (on S) to screen point P: the line
    // meets M at q first; g ∝ cos θ / d² at the receiving surface (the S factor is common).
    auto ratio = [&](double yx, double yz, double px) {
        const double dxr = px - yx, dzr = RM - yz;
        // q: |y + k (P − y)| = R_M, the root in (0, 1].
        const double a = dxr * dxr + dzr * dzr, b = yx * dxr + yz * dzr,
                     c = yx * yx + yz * yz - RM * RM;
        const double k = (-b + std::sqrt(b * b - a * c)) / a;
        const double qx = yx + k * dxr, qz = yz + k * dzr;
        const double len = std::sqrt(a);
        const double cos1 = dzr / len, cosm = (dxr * qx + dzr * qz) / (len * RM);
        const double d1sq = a, dmsq = k * k * a;
        return (cos1 / d1sq) / (cosm / dmsq);  // g_plane / g_cyl
    };
    // The screen's extent: rays from the source (radius source_radius) through the filter.
    const double half_ap = 0.5 * aperture_rad;
    double xmax = 0;
    for (int i = -1; i <= 1; i += 2)
        for (int j = -1; j <= 1; j += 2) {
            const double yx = RS * std::sin(i * half_ap), yz = RS * std::cos(i * half_ap);
            const double sx = j * source_radius;  // source points at the extremes, z = 0
            const double k = (RM - 0.0) / (yz - 0.0);
            xmax = std::max(xmax, std::fabs(sx + k * (yx - sx)));
        }
    double worst = 0;
    const int ny = 81, nsub = 5;
    for (double pc = 0.5 * pixel_m; pc - 0.5 * pixel_m < xmax; pc += pixel_m) {
        const double lambda = 1.0 / ratio(0.0, RS, pc);  // Eq. 10: exact on the central ray
        for (int iy = 0; iy < ny; ++iy) {
            const double phi = aperture_rad * (iy / double(ny - 1) - 0.5);
            const double yx = RS * std::sin(phi), yz = RS * std::cos(phi);
            for (int is = 0; is < nsub; ++is) {
                const double px = pc + pixel_m * (is / double(nsub - 1) - 0.5);
                worst = std::max(worst, std::fabs(1.0 - lambda * ratio(yx, yz, px)));
            }
        }
    }
    return worst;
}

}  // namespace nearfield
