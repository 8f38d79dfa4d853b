#include "nearfield/simulator/luminaire_factory.h"

#include <algorithm>
#include <cmath>

#include "nearfield/error.h"

namespace nearfield {

namespace {

class RayFileLuminaire final : public Luminaire {
  public:
    RayFileLuminaire(const Tm25RaySet& r, std::string source)
        : m_rays(r), m_source(std::move(source)) {
        m_cdf.resize(std::size_t(r.n_rays));
        double s = 0;
        for (std::size_t i = 0; i < r.n_rays; ++i) {
            s += r.flux(i);
            m_cdf[i] = s;
            const float* v = r.ray(i);
            m_radius = std::max(
                m_radius,
                1e-3 * std::sqrt(double(v[0]) * v[0] + double(v[1]) * v[1] + double(v[2]) * v[2]));
        }
        if (!(s > 0)) throw Error("the ray set carries no flux", source, "rays", "flux > 0", "0");
        m_flux = s;
    }
    double flux() const override { return m_flux; }
    int dimensions() const override { return 1; }
    bool emit(const double* u, Ray& ray) const override {
        const double target = u[0] * m_flux;
        std::size_t i =
            std::size_t(std::upper_bound(m_cdf.begin(), m_cdf.end(), target) - m_cdf.begin());
        if (i >= m_cdf.size()) i = m_cdf.size() - 1;
        const float* v = m_rays.ray(i);
        ray.origin = {1e-3 * v[0], 1e-3 * v[1], 1e-3 * v[2]};
        ray.direction = normalize(Vec3{v[3], v[4], v[5]});
        return std::isfinite(ray.direction.x);
    }
    bool has_direct_irradiance() const override { return false; }
    double wall_irradiance(Vec3) const override {
        throw Error("a ray file has no direct irradiance; its ground truth is traced", m_source);
    }
    double radius() const override { return m_radius; }
    bool photometric() const override { return m_rays.photometric(); }
    std::string describe_json() const override {
        return "{\"type\":\"ray file\",\"file\":\"" + m_source +
               "\",\"rays\":" + std::to_string(m_rays.n_rays) +
               ",\"flux\":" + std::to_string(m_flux) + ",\"unit\":\"" +
               (m_rays.photometric() ? "lm" : "W") + "\"}";
    }

  private:
    Tm25RaySet m_rays;
    std::string m_source;
    std::vector<double> m_cdf;
    double m_flux = 0, m_radius = 0;
};

}  // namespace

std::unique_ptr<Luminaire> make_ray_file_luminaire(const Tm25RaySet& rays,
                                                   const std::string& source) {
    return std::make_unique<RayFileLuminaire>(rays, source);
}

std::unique_ptr<Luminaire> make_luminaire(const LuminaireSpec& spec,
                                          std::vector<std::string>* warnings) {
    if (spec.kind == "disk") return make_disk(spec.disk_radius_m, spec.radiance);
    if (spec.kind == "point") return make_point(spec.intensity_w_sr);
    if (spec.kind == "headlight") return make_headlight(spec.headlight_flux_w);
    if (spec.kind == "tm25") {
        if (spec.ray_file.empty())
            throw InvalidArgument("ray_file", "the path of a TM-25 ray file (kind 'tm25')", "none");
        const Tm25RaySet set = read_tm25(spec.ray_file);
        if (warnings) warnings->insert(warnings->end(), set.warnings.begin(), set.warnings.end());
        return make_ray_file_luminaire(set, spec.ray_file);
    }
    throw InvalidArgument("luminaire", "'disk', 'point', 'headlight' or 'tm25' (with a ray file)",
                          "'" + spec.kind + "'");
}

}  // namespace nearfield
