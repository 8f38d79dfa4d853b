#include "nearfield/simulator/luminaire.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "nearfield/error.h"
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
    bool has_radiance() const override { return true; }
    double radiance_seen(Vec3 eye, Vec3 view) const override {
        // The disk z = 0, |p| < r, emitting towards +z: seen from z > 0 looking towards it.
        if (!(eye.z > 0) || !(view.z < 0)) return 0.0;
        const double k = -eye.z / view.z;
        const double x = eye.x + k * view.x, y = eye.y + k * view.y;
        return x * x + y * y < m_r * m_r ? m_l : 0.0;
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

double Luminaire::radiance_seen(Vec3, Vec3) const {
    throw Error(
        "this luminaire cannot be looked at: it has no geometry to trace a camera ray "
        "into (a point source, or a set of rays)");
}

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
    if (!(r > 0) || !std::isfinite(r))
        throw InvalidArgument("disk radius", "a finite value > 0 m", message_number(r));
    if (!(L >= 0) || !std::isfinite(L))
        throw InvalidArgument("radiance", "a finite value >= 0", message_number(L));
    if (!(D > 0) || !std::isfinite(D))
        throw InvalidArgument("distance", "a finite value > 0 m", message_number(D));
    if (!std::isfinite(rho))
        throw InvalidArgument("rho", "a finite offset (m)", message_number(rho));
    // E depends on the ratios of the lengths only: scaled by a power of two (exact) to the
    // largest near 1, so that their squares neither overflow (a radius of 1e300 m gave NaN)
    // nor underflow.
    const int e = std::ilogb(std::max({r, D, std::abs(rho)}));
    r = std::ldexp(r, -e), D = std::ldexp(D, -e), rho = std::ldexp(rho, -e);
    // docs/DESIGN.md §6: E(ρ) = (πL/2)(1 − (D² + ρ² − r²) / √((D² + ρ² + r²)² − 4r²ρ²)).
    const double a = D * D + rho * rho;
    return 0.5 * M_PI * L *
           (1 - (a - r * r) / std::sqrt((a + r * r) * (a + r * r) - 4 * r * r * rho * rho));
}

}  // namespace nearfield
