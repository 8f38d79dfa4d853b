#include "nearfield/simulator/luminaire.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>
#include <thread>
#include <vector>

#include "emit_rays.h"
#include "nearfield/error.h"
#include "nearfield/parallel.h"
#include "nearfield/progress.h"
#include "nearfield/quadrature.h"

namespace nearfield {

namespace {

class Point : public Luminaire {
  public:
    explicit Point(double i) : m_i(i) {}
    double flux() const override { return 4 * M_PI * m_i; }
    int dimensions() const override { return 2; }
    bool emit(const double* u, Ray& ray) const override {
        const double z = 1 - 2 * u[0], phi = 2 * M_PI * u[1];
        const double r = std::sqrt(std::max(0.0, 1 - z * z));
        ray = {{0, 0, 0}, {r * std::cos(phi), r * std::sin(phi), z}};
        return true;
    }
    double wall_irradiance(Vec3 p) const override {
        const double d2 = dot(p, p);
        return p.z > 0 ? m_i * (p.z / std::sqrt(d2)) / d2 : 0.0;
    }
    double radius() const override { return 0.0; }
    std::string describe_json() const override {
        return "{\"type\":\"point\",\"intensity_w_sr\":" + std::to_string(m_i) + "}";
    }

  private:
    double m_i;
};

class Disk : public Luminaire {
  public:
    Disk(double r, double l) : m_r(r), m_l(l) {}
    double flux() const override { return M_PI * m_r * m_r * M_PI * m_l; }
    int dimensions() const override { return 4; }
    bool emit(const double* x, Ray& ray) const override {
        // Uniform point on the disk, cosine-weighted direction (Lambertian).
        const double a = std::sqrt(x[0]) * m_r, pa = 2 * M_PI * x[1];
        const double u = x[2], pd = 2 * M_PI * x[3];
        const double s = std::sqrt(u);
        ray = {{a * std::cos(pa), a * std::sin(pa), 0},
               {s * std::cos(pd), s * std::sin(pd), std::sqrt(1 - u)}};
        return true;
    }
    double wall_irradiance(Vec3 p) const override {
        // E = L D² ∫_disk dA / d⁴ (both cosines are D/d). Polar Gauss–Legendre, 48 × 96
        // points: the integrand is smooth for D > 0 (relative error < 1e-9 at D ≥ 0.3 m).
        if (!(p.z > 0)) return 0.0;
        const GaussRule& rule = gauss_legendre(48);
        const GaussRule& rule_phi = gauss_legendre(96);
        double sum = 0;
        for (std::size_t i = 0; i < rule.x.size(); ++i) {
            const double r = 0.5 * m_r * (1 + rule.x[i]);
            double ring = 0;
            for (std::size_t j = 0; j < rule_phi.x.size(); ++j) {
                const double phi = M_PI * (1 + rule_phi.x[j]);
                const double dx = p.x - r * std::cos(phi), dy = p.y - r * std::sin(phi);
                const double d2 = dx * dx + dy * dy + p.z * p.z;
                ring += rule_phi.w[j] * M_PI / (d2 * d2);
            }
            sum += rule.w[i] * 0.5 * m_r * r * ring;
        }
        return m_l * p.z * p.z * sum;
    }
    double radius() const override { return m_r; }
    std::string describe_json() const override {
        return "{\"type\":\"disk\",\"radius_m\":" + std::to_string(m_r) +
               ",\"radiance_w_m2_sr\":" + std::to_string(m_l) + "}";
    }

  private:
    double m_r, m_l;
};

}  // namespace

std::unique_ptr<Luminaire> make_point(double i) {
    if (!(i > 0) || !std::isfinite(i))
        throw InvalidArgument("intensity", "finite value > 0 W/sr", std::to_string(i));
    return std::make_unique<Point>(i);
}

std::unique_ptr<Luminaire> make_disk(double r, double l) {
    if (!(r > 0) || !std::isfinite(r))
        throw InvalidArgument("disk radius", "finite value > 0 m", std::to_string(r));
    if (!(l > 0) || !std::isfinite(l))
        throw InvalidArgument("radiance", "finite value > 0", std::to_string(l));
    return std::make_unique<Disk>(r, l);
}

double disk_irradiance_closed_form(double r, double L, double D, double rho) {
    // docs/DESIGN.md §6: E(ρ) = (πL/2)(1 − (D² + ρ² − r²) / √((D² + ρ² + r²)² − 4r²ρ²)).
    const double a = D * D + rho * rho;
    return 0.5 * M_PI * L *
           (1 - (a - r * r) / std::sqrt((a + r * r) * (a + r * r) - 4 * r * r * rho * rho));
}

}  // namespace nearfield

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

}  // namespace nearfield
