#include "nearfield/renderer/direct_light.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "embree_scene.h"
#include "nearfield/error.h"
#include "nearfield/parallel.h"
#include "nearfield/rng.h"

namespace nearfield {

namespace {

// Points on a surface drawn cell by cell: each triangle's unit square of the area-uniform
// warp x = (1 − r)a + r(1 − v)b + r·v·c, r = √w (Shirley 1991; uniform (w, v) gives uniform
// x), cut into kCells × kCells cells. A cell is drawn with its weight, (w, v) uniformly in
// it, so x has the density weight / (cell area) per unit area.
constexpr int kCells = 16;

struct CellTable {
    std::vector<std::size_t> triangles;  // the surface's (diffuse) triangles
    std::vector<double> area;            // of each
    std::vector<double> cdf;             // running weight of the cells, [triangle][wi][vi]
    double total_area = 0;
};

double triangle_area(const Triangle& t) noexcept {
    return 0.5 * length(cross(t.b - t.a, t.c - t.a));
}

// (w, v) of the warp for a point p on (or within float rounding of) triangle t: its
// barycentric coordinates in the triangle's plane; false if p lies off the plane by more
// than `slack` times the triangle's size (a photon of a neighbouring face of a box
// projects onto this face's edge) or outside it by more than `slack` (barycentric units).
bool warp_coordinates(const Triangle& t, Vec3 p, double slack, double& w, double& v) noexcept {
    const Vec3 e1 = t.b - t.a, e2 = t.c - t.a, d = p - t.a;
    const double a11 = dot(e1, e1), a12 = dot(e1, e2), a22 = dot(e2, e2);
    const double det = a11 * a22 - a12 * a12;
    if (!(det > 0)) return false;
    const Vec3 n = cross(e1, e2);  // |n|² = det
    if (std::fabs(dot(d, n)) > slack * std::sqrt(det) * std::sqrt(std::max(a11, a22))) return false;
    const double lb = (a22 * dot(d, e1) - a12 * dot(d, e2)) / det;
    const double lc = (a11 * dot(d, e2) - a12 * dot(d, e1)) / det;
    if (lb < -slack || lc < -slack || lb + lc > 1 + slack) return false;
    const double r = std::clamp(lb + lc, 0.0, 1.0);
    w = r * r;
    v = r > 0 ? std::clamp(lc / r, 0.0, 1.0) : 0.5;
    return true;
}

}  // namespace

std::vector<SurfaceFlux> direct_surface_flux(const Scene& scene, const LightSource& light,
                                             std::uint64_t samples, std::uint64_t seed, int threads,
                                             const std::vector<PhotonRecord>* guide) {
    if (samples == 0 || samples > (std::uint64_t(1) << 32))
        throw InvalidArgument("samples", "1 … 2^32 points a surface", std::to_string(samples));
    const std::size_t ns = scene.surfaces.size();
    std::vector<CellTable> tables(ns);
    for (std::size_t i = 0; i < scene.triangles.size(); ++i) {
        const Triangle& t = scene.triangles[i];
        if (t.surface < 0 || std::size_t(t.surface) >= ns) continue;
        if (scene.materials.at(std::size_t(t.material)).mirror) continue;
        const double a = triangle_area(t);
        if (!(a > 0) || !std::isfinite(a)) continue;
        CellTable& tab = tables[std::size_t(t.surface)];
        tab.triangles.push_back(i);
        tab.area.push_back(a);
        tab.total_area += a;
    }
    // The guide: where the photons straight from the lamp landed (at most ~10⁶ of them),
    // counted by cell; each cell's weight mixes that share (90%) with its share of the area
    // (10%), so that every point of the surface can be drawn and the estimate stays
    // unbiased whatever the guide — which only decides where the points go, never what
    // they find.
    constexpr double kUniformShare = 0.1;
    std::vector<std::vector<double>> counts(ns);
    for (std::size_t s = 0; s < ns; ++s)
        counts[s].assign(tables[s].triangles.size() * kCells * kCells, 0.0);
    std::vector<double> guided(ns, 0.0);
    if (guide && !guide->empty()) {
        const std::size_t stride = std::max<std::size_t>(1, guide->size() / 1'000'000);
        for (std::size_t i = 0; i < guide->size(); i += stride) {
            const PhotonRecord& r = (*guide)[i];
            if (r.diffuse != 0 || r.surface < 0 || std::size_t(r.surface) >= ns) continue;
            const CellTable& tab = tables[std::size_t(r.surface)];
            const Vec3 p{r.x, r.y, r.z};
            for (std::size_t j = 0; j < tab.triangles.size(); ++j) {
                double w = 0, v = 0;
                if (!warp_coordinates(scene.triangles[tab.triangles[j]], p, 1e-4, w, v)) continue;
                const int iw = std::min(kCells - 1, int(w * kCells)),
                          iv = std::min(kCells - 1, int(v * kCells));
                counts[std::size_t(r.surface)]
                      [(j * kCells + std::size_t(iw)) * kCells + std::size_t(iv)] += 1;
                guided[std::size_t(r.surface)] += 1;
                break;
            }
        }
    }
    for (std::size_t s = 0; s < ns; ++s) {
        CellTable& tab = tables[s];
        const double share = guided[s] > 0 ? kUniformShare : 1.0;
        double run = 0;
        tab.cdf.resize(counts[s].size());
        for (std::size_t c = 0; c < counts[s].size(); ++c) {
            const double area_share =
                tab.area[c / (kCells * kCells)] / tab.total_area / (kCells * kCells);
            run +=
                share * area_share + (guided[s] > 0 ? (1 - share) * counts[s][c] / guided[s] : 0.0);
            tab.cdf[c] = run;
        }
    }
    const detail::EmbreeScene rs(scene);
    // The surface offset of a shadow ray, as the path tracer's (camera_view.cpp).
    constexpr float kEps = 1e-5f;
    constexpr std::uint64_t kChunk = 4096;
    std::vector<SurfaceFlux> out(ns);
    for (std::size_t s = 0; s < ns; ++s) {
        const CellTable& tab = tables[s];
        if (!(tab.total_area > 0)) continue;
        const double total = tab.cdf.back();
        const std::uint64_t chunks = (samples + kChunk - 1) / kChunk;
        std::vector<double> sum(chunks, 0.0), sum2(chunks, 0.0);
        parallel_chunks(chunks, threads, [&](int, std::uint64_t c) {
            // One stream per (surface, chunk): the result does not depend on the threads.
            Rng rng(seed, std::uint64_t(s) << 32 | c);
            const std::uint64_t end = std::min(samples, (c + 1) * kChunk);
            for (std::uint64_t k = c * kChunk; k < end; ++k) {
                const double pick = rng.uniform() * total;
                const std::size_t cell =
                    std::min(tab.cdf.size() - 1,
                             std::size_t(std::upper_bound(tab.cdf.begin(), tab.cdf.end(), pick) -
                                         tab.cdf.begin()));
                const double weight = (tab.cdf[cell] - (cell ? tab.cdf[cell - 1] : 0.0)) / total;
                const std::size_t j = cell / (kCells * kCells);
                const double w = (double((cell / kCells) % kCells) + rng.uniform()) / kCells,
                             v = (double(cell % kCells) + rng.uniform()) / kCells;
                const Triangle& t = scene.triangles[tab.triangles[j]];
                const double r = std::sqrt(w);
                const Vec3 x = (1 - r) * t.a + r * (1 - v) * t.b + r * v * t.c;
                // The point's density per unit area: the cell's weight over its area.
                const double q = weight / (tab.area[j] / (kCells * kCells));
                const Vec3 n = normalize(cross(t.b - t.a, t.c - t.a));
                const double u[2] = {rng.uniform(), rng.uniform()};
                const LiSample ls = light.sample_li(x, u);
                if (!(ls.pdf > 0) || ls.radiance == 0 || !(q > 0)) continue;
                const double cos = std::fabs(dot(n, ls.wi));
                if (!(cos > 0)) continue;
                unsigned blocker = 0;
                double tb = 0;
                if (rs.intersect(x, ls.wi, kEps, blocker, tb) && tb < ls.distance * (1 - 1e-6))
                    continue;
                const double f = ls.radiance * cos / ls.pdf / q;  // E(x) / q(x)
                sum[c] += f;
                sum2[c] += f * f;
            }
        });
        rs.check("tracing the shadow rays of the surfaces' direct light");
        double s1 = 0, s2 = 0;
        for (std::uint64_t c = 0; c < chunks; ++c) {
            s1 += sum[c];
            s2 += sum2[c];
        }
        const double n = double(samples), mean = s1 / n;
        const double var = std::max(0.0, s2 / n - mean * mean);
        out[s] = {mean, std::sqrt(var / n), samples};
    }
    return out;
}

std::vector<double> direct_photon_flux(const Scene& scene,
                                       const std::vector<PhotonRecord>& photons) {
    std::vector<double> per(scene.surfaces.size(), 0.0);
    for (const PhotonRecord& r : photons)
        if (r.diffuse == 0 && r.surface >= 0 && std::size_t(r.surface) < per.size())
            per[std::size_t(r.surface)] += r.power;
    return per;
}

}  // namespace nearfield
