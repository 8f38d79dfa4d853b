#include "nearfield/renderer/camera_view.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <unordered_map>

#include "embree_scene.h"
#include "nearfield/camera.h"
#include "nearfield/error.h"
#include "nearfield/parallel.h"
#include "nearfield/rng.h"
#include "nearfield/size_limit.h"

namespace nearfield {

namespace {

// Photons of every surface in a uniform 3D hash grid for k-nearest queries.
class PhotonGrid {
  public:
    // The cell follows the photons: first size/64, then resized so that an occupied cell
    // holds about k/2 photons on average (photons lie on surfaces: a cell's count grows as
    // its side squared). The k nearest then mostly lie in the first ring of cells, without
    // scanning thousands more (the demo's Cornell room, 2·10^7 photons at k = 400: 34 s
    // instead of 63 s, the same picture). The estimate does not depend on the cell: it is
    // the k nearest photons either way.
    PhotonGrid(const std::vector<PhotonRecord>& p, double size, int k) : m_p(p), m_cell(size / 64) {
        build();
        if (m_cells.empty()) return;
        const double mean = double(p.size()) / double(m_cells.size());
        const double cell =
            std::clamp(m_cell * std::sqrt(0.5 * double(k) / mean), size / 4096, size / 8);
        if (cell > 1.5 * m_cell || cell < m_cell / 1.5) {
            m_cell = cell;
            m_cells.clear();
            build();
        }
    }
    // Σ power / (π r²) over the k nearest photons of `surface` around q (r ≤ max_r).
    double irradiance(Vec3 q, int surface, int k, double max_r) const {
        std::vector<std::pair<double, float>> cand;
        const long cx = long(std::floor(q.x / m_cell)), cy = long(std::floor(q.y / m_cell)),
                   cz = long(std::floor(q.z / m_cell));
        for (int ring = 1; ring * m_cell <= 2 * max_r + m_cell; ++ring) {
            cand.clear();
            for (long x = cx - ring; x <= cx + ring; ++x)
                for (long y = cy - ring; y <= cy + ring; ++y)
                    for (long z = cz - ring; z <= cz + ring; ++z) {
                        auto it = m_cells.find(pack(x, y, z));
                        if (it == m_cells.end()) continue;
                        for (std::uint32_t i : it->second) {
                            const PhotonRecord& p = m_p[i];
                            if (p.surface != surface) continue;
                            const double dx = p.x - q.x, dy = p.y - q.y, dz = p.z - q.z;
                            cand.emplace_back(dx * dx + dy * dy + dz * dz, p.power);
                        }
                    }
            if (cand.size() >= std::size_t(k)) {
                std::nth_element(cand.begin(), cand.begin() + (k - 1), cand.end());
                if (cand[std::size_t(k - 1)].first <= double(ring * m_cell) * double(ring * m_cell))
                    break;
            }
        }
        if (cand.empty()) return 0.0;
        const std::size_t m = std::min(cand.size(), std::size_t(k));
        std::nth_element(cand.begin(), cand.begin() + std::ptrdiff_t(m - 1), cand.end());
        // Fewer than k photons within max_r: the disc of radius max_r and the photons in it
        // (counting the farther ones in a disc clipped to max_r would overestimate).
        double r2 = 0, sum = 0;
        const double max_r2 = max_r * max_r;
        for (std::size_t i = 0; i < m; ++i)
            if (cand[i].first <= max_r2) r2 = std::max(r2, cand[i].first), sum += cand[i].second;
        if (m < std::size_t(k) || r2 < cand[m - 1].first) r2 = max_r2;
        return r2 > 0 ? sum / (M_PI * r2) : 0.0;
    }

  private:
    void build() {
        for (std::size_t i = 0; i < m_p.size(); ++i)
            m_cells[key(m_p[i].x, m_p[i].y, m_p[i].z)].push_back(std::uint32_t(i));
    }
    static std::uint64_t pack(long x, long y, long z) {
        return (std::uint64_t(x & 0x1FFFFF) << 42) | (std::uint64_t(y & 0x1FFFFF) << 21) |
               std::uint64_t(z & 0x1FFFFF);
    }
    std::uint64_t key(double x, double y, double z) const {
        return pack(long(std::floor(x / m_cell)), long(std::floor(y / m_cell)),
                    long(std::floor(z / m_cell)));
    }
    const std::vector<PhotonRecord>& m_p;
    double m_cell;
    std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> m_cells;
};

// What both views start from: the camera's frame (its rule, camera.h), the image's size
// checked, the scene in Embree, and the scene's size (the photon grids' cell and the
// kernel's largest radius follow it).
struct ViewSetup {
    CameraFrame frame;
    std::uint64_t pixels;
    detail::EmbreeScene embree;
    double size;

    ViewSetup(const Scene& scene, const ViewCamera& cam)
        : frame(
              camera_frame(cam.position, cam.look_at, cam.up, cam.fov_deg, cam.width, cam.height)),
          pixels(checked_pixels(frame)),
          embree(scene),
          size(extent(scene)) {}
    static std::uint64_t checked_pixels(const CameraFrame& c) {
        const std::uint64_t n = std::uint64_t(c.width) * std::uint64_t(c.height);
        check_array_size("camera.width x camera.height", n, sizeof(double), "pixels");
        return n;
    }
    static double extent(const Scene& scene) {
        const auto b = scene.bounds();
        return std::max({b[3] - b[0], b[4] - b[1], b[5] - b[2]});
    }
};

}  // namespace

std::vector<double> render_view(const Scene& scene, const std::vector<PhotonRecord>& photons,
                                const ViewCamera& cam, int k) {
    return render_view(scene, photons, {}, cam, k, 1);
}

std::vector<double> render_view(const Scene& scene, const std::vector<PhotonRecord>& photons,
                                const std::vector<PhotonRecord>& caustic, const ViewCamera& cam,
                                int k, int k_caustic) {
    if (k < 1 || k_caustic < 1)
        throw InvalidArgument("k", ">= 1", std::to_string(std::min(k, k_caustic)));
    const ViewSetup v(scene, cam);
    const CameraFrame& c = v.frame;
    const std::uint64_t pixels = v.pixels;
    const detail::EmbreeScene& rs = v.embree;
    const double size = v.size;
    const PhotonGrid grid(photons, size, k), caustic_grid(caustic, size, k_caustic);
    std::vector<double> img(std::size_t(pixels), 0.0);
    parallel_chunks(std::uint64_t(c.height), 0, [&](int, std::uint64_t y) {
        for (int x = 0; x < c.width; ++x) {
            Vec3 o = c.position, d = normalize(c.pixel_direction(x, int(y)));
            double value = 0;
            for (int bounce = 0; bounce < 8; ++bounce) {
                unsigned hit = 0;
                double th = 0;
                if (!rs.intersect(o, d, bounce ? 1e-5f : 0.0f, hit, th)) break;
                const Triangle& tr = scene.triangles[hit];
                const Material& m = scene.materials[std::size_t(tr.material)];
                const Vec3 p = o + th * d;
                if (m.mirror) {
                    Vec3 n = normalize(cross(tr.b - tr.a, tr.c - tr.a));
                    d = d - (2 * dot(d, n)) * n;
                    o = p;
                    continue;
                }
                double e = grid.irradiance(p, tr.surface, k, size / 8);
                if (!caustic.empty())
                    e += caustic_grid.irradiance(p, tr.surface, k_caustic, size / 8);
                value = m.luminance_albedo() / M_PI * e;
                break;
            }
            img[y * std::uint64_t(c.width) + std::uint64_t(x)] = value;
        }
    });
    rs.check("tracing the camera's rays");
    return img;
}

std::vector<double> path_trace_view(const Scene& scene, const LightSource& light,
                                    const std::vector<PhotonRecord>& photons,
                                    const std::vector<PhotonRecord>& caustic, const ViewCamera& cam,
                                    const PathTraceSettings& s, PathTraceStats* stats) {
    const auto t0 = std::chrono::steady_clock::now();
    if (s.samples_per_pixel < 1 || s.samples_per_pixel > (1 << 20))
        throw InvalidArgument("samples_per_pixel", "1 … 2^20", std::to_string(s.samples_per_pixel));
    if (s.max_bounces < 0 || s.max_bounces > 64)
        throw InvalidArgument("max_bounces", "0 … 64", std::to_string(s.max_bounces));
    if (s.k_caustic < 1) throw InvalidArgument("k_caustic", ">= 1", std::to_string(s.k_caustic));
    if (s.k < 1) throw InvalidArgument("k", ">= 1", std::to_string(s.k));
    const ViewSetup v(scene, cam);
    const CameraFrame& c = v.frame;
    const std::uint64_t pixels = v.pixels;
    const detail::EmbreeScene& rs = v.embree;
    const double size = v.size;
    const PhotonGrid caustic_grid(caustic, size, s.k_caustic);
    std::vector<PhotonRecord> bounced;  // the global map's photons after a diffuse bounce
    for (const PhotonRecord& r : photons)
        if (r.diffuse > 0) bounced.push_back(r);
    const bool map_indirect = !photons.empty();
    const PhotonGrid indirect_grid(bounced, size, s.k);
    // The surface offset of a ray leaving a hit, as render_view's (metres, the scene's unit
    // after unit_scale): below the triangles' size, above float round-off at a few metres.
    constexpr float kEps = 1e-5f;
    constexpr int kMirrorBounces = 8;
    std::vector<double> img(std::size_t(pixels), 0.0);
    std::atomic<std::uint64_t> light_samples{0}, shadow_rays{0};
    parallel_chunks(std::uint64_t(c.height), s.threads, [&](int, std::uint64_t y) {
        std::uint64_t n_light = 0, n_shadow = 0;
        for (int x = 0; x < c.width; ++x) {
            const std::uint64_t pixel = y * std::uint64_t(c.width) + std::uint64_t(x);
            double sum = 0;
            for (int k = 0; k < s.samples_per_pixel; ++k) {
                // One stream per (pixel, sample): the image does not depend on the threads.
                Rng rng(s.seed, pixel * std::uint64_t(s.samples_per_pixel) + std::uint64_t(k));
                const double sx = (2 * (x + rng.uniform()) / c.width - 1) * c.tan_half_x,
                             sy = (1 - 2 * (double(y) + rng.uniform()) / c.height) * c.tan_half_y;
                Vec3 o = c.position, d = normalize(c.forward + sx * c.right + sy * c.up);
                double beta = 1, value = 0;
                int diffuse = 0, mirror = 0;
                bool first = true;
                for (;;) {
                    unsigned hit = 0;
                    double th = 0;
                    if (!rs.intersect(o, d, first ? 0.0f : kEps, hit, th)) break;
                    first = false;
                    const Triangle& tr = scene.triangles[hit];
                    const Material& m = scene.materials[std::size_t(tr.material)];
                    const Vec3 p = o + th * d;
                    Vec3 n = normalize(cross(tr.b - tr.a, tr.c - tr.a));
                    if (dot(n, d) > 0) n = -1.0 * n;  // the side the path arrives on
                    if (m.mirror) {
                        if (++mirror > kMirrorBounces) break;
                        beta *= m.luminance_albedo();
                        d = d - (2 * dot(d, n)) * n;
                        o = p;
                        continue;
                    }
                    const double rho = m.luminance_albedo();
                    // Next-event estimation: f = ρ/π, the light's own pdf per solid angle.
                    const double u[2] = {rng.uniform(), rng.uniform()};
                    const LiSample ls = light.sample_li(p, u);
                    ++n_light;
                    const double cos = ls.pdf > 0 ? dot(n, ls.wi) : 0.0;
                    if (cos > 0 && ls.radiance != 0) {
                        ++n_shadow;
                        unsigned blocker = 0;
                        double tb = 0;
                        const bool blocked = rs.intersect(p, ls.wi, kEps, blocker, tb) &&
                                             tb < ls.distance * (1 - 1e-6);
                        if (!blocked) value += beta * rho / M_PI * ls.radiance * cos / ls.pdf;
                    }
                    if (!caustic.empty())
                        value += beta * rho / M_PI *
                                 caustic_grid.irradiance(p, tr.surface, s.k_caustic, size / 8);
                    if (map_indirect) {
                        if (!bounced.empty())
                            value += beta * rho / M_PI *
                                     indirect_grid.irradiance(p, tr.surface, s.k, size / 8);
                        break;
                    }
                    if (diffuse == s.max_bounces) break;
                    // Cosine sampling of the hemisphere around n (Malley's method).
                    beta *= rho;
                    if (diffuse >= 2) {  // Russian roulette: survive with q, weight 1/q
                        const double q = std::min(0.95, beta);
                        if (!(rng.uniform() < q)) break;
                        beta /= q;
                    }
                    const double r = std::sqrt(rng.uniform()), phi = 2 * M_PI * rng.uniform();
                    const Vec3 t = normalize(std::fabs(n.x) > 0.5 ? cross(n, Vec3{0, 1, 0})
                                                                  : cross(n, Vec3{1, 0, 0}));
                    const Vec3 bt = cross(n, t);
                    d = normalize(r * std::cos(phi) * t + r * std::sin(phi) * bt +
                                  std::sqrt(std::max(0.0, 1 - r * r)) * n);
                    o = p;
                    ++diffuse;
                }
                sum += value;
            }
            img[pixel] = sum / s.samples_per_pixel;
        }
        light_samples += n_light;
        shadow_rays += n_shadow;
    });
    rs.check("path tracing the camera's view");
    if (stats) {
        stats->paths = pixels * std::uint64_t(s.samples_per_pixel);
        stats->light_samples = light_samples;
        stats->shadow_rays = shadow_rays;
        stats->seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    return img;
}

}  // namespace nearfield
