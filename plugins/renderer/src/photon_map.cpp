#include "nearfield/renderer/photon_map.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <memory>

#include "embree_scene.h"
#include "nearfield/emission.h"
#include "nearfield/error.h"
#include "nearfield/parallel.h"
#include "nearfield/progress.h"
#include "nearfield/qmc.h"
#include "nearfield/transform.h"

namespace nearfield {

std::string RenderPlan::describe() const {
    std::string s =
        near_field ? "near-field emission from the light field" : "far-field point source";
    s += interreflection ? ", diffuse interreflection" : ", direct light only";
    s += specular ? ", specular paths" : ", no specular paths";
    if (specular && caustic_photons > 0)
        s += " (caustic map from " + std::to_string(caustic_photons) + " photons)";
    s += positive_photons ? ", positive photons" : ", signed photons";
    return s;
}

namespace {

Vec3 normal_of(const Triangle& t) {
    const Vec3 e1 = t.b - t.a, e2 = t.c - t.a;
    return normalize(
        Vec3{e1.y * e2.z - e1.z * e2.y, e1.z * e2.x - e1.x * e2.z, e1.x * e2.y - e1.y * e2.x});
}

// The point of triangle (a, b, c) closest to p, by the Voronoi regions of its vertices,
// edges and face (the method of Ericson, Real-Time Collision Detection, 2005, §5.1.5).
Vec3 closest_on_triangle(Vec3 p, Vec3 a, Vec3 b, Vec3 c) {
    const Vec3 ab = b - a, ac = c - a, ap = p - a;
    const double d1 = dot(ab, ap), d2 = dot(ac, ap);
    if (d1 <= 0 && d2 <= 0) return a;
    const Vec3 bp = p - b;
    const double d3 = dot(ab, bp), d4 = dot(ac, bp);
    if (d3 >= 0 && d4 <= d3) return b;
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + (d1 / (d1 - d3)) * ab;
    const Vec3 cp = p - c;
    const double d5 = dot(ab, cp), d6 = dot(ac, cp);
    if (d6 >= 0 && d5 <= d6) return c;
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + (d2 / (d2 - d6)) * ac;
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
        return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
    const double denom = 1.0 / (va + vb + vc);
    return a + (vb * denom) * ab + (vc * denom) * ac;
}

}  // namespace

RenderPlan analyse_scene(const Scene& scene, double far_distance_m) {
    RenderPlan p;
    for (const Triangle& t : scene.triangles)
        if (scene.materials.at(std::size_t(t.material)).mirror) p.specular = true;
    // Two surfaces see each other if some triangle of one lies in front of some triangle of
    // the other and vice versa (centroid test; conservative enough to decide the effect).
    const std::size_t n = scene.triangles.size();
    for (std::size_t i = 0; i < n && !p.interreflection; ++i) {
        const Triangle& a = scene.triangles[i];
        const Vec3 na = normal_of(a), ca = (1.0 / 3) * (a.a + a.b + a.c);
        for (std::size_t j = i + 1; j < n; ++j) {
            const Triangle& b = scene.triangles[j];
            if (b.surface == a.surface) continue;
            const Vec3 nb = normal_of(b), cb = (1.0 / 3) * (b.a + b.b + b.c);
            const Vec3 d = cb - ca;
            // Facing: each centroid lies on the other's lit side (either side: glTF walls
            // are often single-sided with either winding).
            if (std::fabs(dot(na, d)) > 1e-9 * length(d) &&
                std::fabs(dot(nb, d)) > 1e-9 * length(d) &&
                std::fabs(std::fabs(dot(na, nb)) - 1.0) > 1e-9) {
                p.interreflection = true;
                break;
            }
        }
    }
    double nearest = HUGE_VAL;
    const Vec3 o =
        LuminaireTransform::from_matrix(scene.luminaire_to_world).to_world_point({0, 0, 0});
    // The true distance to each surface, not to its nearest vertex: a large wall 0.52 m in
    // front of the lamp has its vertices metres away and once counted as far field.
    for (const Triangle& t : scene.triangles)
        nearest = std::min(nearest, length(closest_on_triangle(o, t.a, t.b, t.c) - o));
    p.near_field = nearest < far_distance_m;
    return p;
}

namespace {

// The caustic pass's emission: only coefficients whose rays may hit a mirror. A planar
// coefficient's rays run from the rectangle box[0]×box[1] on S through box[2]×box[3] on M;
// at height z each coordinate is u(1−τ) + sτ, τ = (z − z_S)/Δ, linear in τ for every
// corner, so over a mirror's z-range the rays lie within the corners' extremes at its two
// ends (conservative: a kept coefficient may still miss, a dropped one cannot hit).
std::function<bool(const EmissionSampler::SupportBox&)> may_hit_mirror(
    const LightField& lf, const Scene& scene, const LuminaireTransform& place) {
    std::vector<std::array<double, 6>>
        boxes;  // per mirror surface, luminaire frame: lo xyz, hi xyz
    std::vector<int> box_of(scene.surfaces.size(), -1);
    for (const Triangle& t : scene.triangles) {
        if (!scene.materials.at(std::size_t(t.material)).mirror) continue;
        int& b = box_of[std::size_t(t.surface)];
        if (b < 0) {
            b = int(boxes.size());
            boxes.push_back({HUGE_VAL, HUGE_VAL, HUGE_VAL, -HUGE_VAL, -HUGE_VAL, -HUGE_VAL});
        }
        auto& bx = boxes[std::size_t(b)];
        for (const Vec3& v : {t.a, t.b, t.c}) {
            const Vec3 q = place.to_luminaire_point(v);
            const double c[3] = {q.x, q.y, q.z};
            for (int a = 0; a < 3; ++a)
                bx[std::size_t(a)] = std::min(bx[std::size_t(a)], c[a]),
                bx[std::size_t(a) + 3] = std::max(bx[std::size_t(a) + 3], c[a]);
        }
    }
    const double zs = lf.rig().z_s(), gap = lf.rig().gap();
    return [boxes, zs, gap](const EmissionSampler::SupportBox& sb) {
        for (const auto& bx : boxes) {
            if (bx[5] < zs) continue;  // behind S: the emitted rays start on S going +z
            const double tau[2] = {std::max(0.0, (bx[2] - zs) / gap), (bx[5] - zs) / gap};
            bool overlap = true;
            for (int a = 0; a < 2 && overlap; ++a) {  // a = 0: x from (u, s); 1: y from (v, t)
                const Interval S = sb[std::size_t(a)], M = sb[std::size_t(a) + 2];
                double lo = HUGE_VAL, hi = -HUGE_VAL;
                for (double t : tau)
                    for (double us : {S.lo, S.hi})
                        for (double ms : {M.lo, M.hi}) {
                            const double x = us * (1 - t) + ms * t;
                            lo = std::min(lo, x), hi = std::max(hi, x);
                        }
                overlap = hi >= bx[std::size_t(a)] && lo <= bx[std::size_t(a) + 3];
            }
            if (overlap) return true;
        }
        return false;
    };
}

// Which photons a pass keeps: the global map (every diffuse hit, less the L S+ D ones when
// a caustic map holds them) or the caustic map (only those).
enum class Pass { global, caustic };

// A photon's path, traced in groups of 8: photons travel in groups, each bounce of the
// group one rtcIntersect8 call (measured 1.5x the single-ray rate on these incoherent rays
// in the Cornell room); a photon that ends leaves its lane idle until the group is done.
struct Path {
    Vec3 o, d;
    double power = 0;
    bool active = false, specular_only = true;  // the path so far is L S*
    int mirrors = 0, bounce = 0, diffuse = 0;
};

// What a pass draws its photons from.
struct PassSamplers {
    EmissionSampler all;  // signed photons from every coefficient
    // The positive sampler holds a table of its own (as large as the file): built only when
    // its photons are asked for.
    std::unique_ptr<const PositiveSampler> positive;
    // The caustic pass draws (signed photons) only from the coefficients that may reach a
    // mirror; the far-field point source and cylindrical files draw from all and reject.
    std::unique_ptr<EmissionSampler> toward_mirrors;

    PassSamplers(const LightField& lf, const Scene& scene, const RenderPlan& plan, Pass pass,
                 const LuminaireTransform& place)
        : all(lf) {
        if (plan.positive_photons && plan.near_field && pass == Pass::global)
            positive = std::make_unique<const PositiveSampler>(lf);
        if (pass == Pass::caustic && plan.near_field && lf.planar())
            toward_mirrors =
                std::make_unique<EmissionSampler>(lf, 0, may_hit_mirror(lf, scene, place));
    }
    const EmissionSampler& signed_sampler() const { return toward_mirrors ? *toward_mirrors : all; }
};

// What every chunk of a pass reads.
struct PassContext {
    const Scene& scene;
    const RenderPlan& plan;
    Pass pass;
    bool caustic_map;  // the L S+ D photons go to a caustic map, not the global one
    const detail::EmbreeScene& rs;
    const LuminaireTransform& place;
    const PassSamplers& samplers;
    // Quasi-random uniforms for the signed sampler (measured: several times less noise in
    // the wall estimate than independent samples for the same photon count).
    const KroneckerSequence& qmc;
};

// Start the group of photons first … first + group − 1 in path[0 … group − 1]; returns how
// many started (a positive photon may be rejected).
int emit_group(const PassContext& cx, Rng& rng, std::uint64_t first, int group, Path path[8]) {
    const bool positive = cx.samplers.positive != nullptr;
    // Signed photons of the near field: the group's uniforms first, then one batched draw
    // (its alias-table reads overlap).
    const bool batched = cx.plan.near_field && !positive;
    Photon drawn[8];
    if (batched) {
        double u[8][KroneckerSequence::kMaxDims];
        for (int k = 0; k < group; ++k) cx.qmc.point(first + std::uint64_t(k), u[k]);
        cx.samplers.signed_sampler().sample(&u[0][0], KroneckerSequence::kMaxDims,
                                            std::size_t(group), drawn);
    }
    int live = 0;
    for (int k = 0; k < group; ++k) {
        Photon ph;
        if (batched) {
            ph = drawn[k];
        } else if (!cx.plan.near_field) {
            // Far field: from the origin, direction drawn from the signed sampler's
            // directions (the same angular distribution integrated over S).
            ph = cx.samplers.all.sample(rng);
            ph.origin = {0, 0, 0};
        } else {
            if (!cx.samplers.positive->sample(rng, ph)) continue;
            ph.power = 1.0;  // rescaled at the end to the positive flux per photon
        }
        path[k].o = cx.place.to_world_point(ph.origin);
        path[k].d = normalize(cx.place.to_world_dir(ph.direction));
        path[k].power = ph.power;
        path[k].active = true;
        ++live;
    }
    return live;
}

// A cosine-weighted direction about `nrm` (Malley's method: a uniform point of the unit
// disk lifted to the hemisphere), the disk point by rejection, no trig.
Vec3 cosine_direction(Rng& rng, const Vec3& nrm) {
    double dx, dy, r2;
    do {
        dx = 2 * rng.uniform() - 1;
        dy = 2 * rng.uniform() - 1;
        r2 = dx * dx + dy * dy;
    } while (r2 >= 1.0);
    const Vec3 h = std::fabs(nrm.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    const Vec3 t1 = normalize(h - dot(h, nrm) * nrm);
    const Vec3 t2{nrm.y * t1.z - nrm.z * t1.y, nrm.z * t1.x - nrm.x * t1.z,
                  nrm.x * t1.y - nrm.y * t1.x};
    return dx * t1 + dy * t2 + std::sqrt(1 - r2) * nrm;
}

// One hit of a path: store it where the pass keeps it, then reflect (mirror), bounce
// diffusely (Russian roulette with the albedo: survivors keep their power) or end. Returns
// whether the path goes on.
bool scatter(const PassContext& cx, Rng& rng, std::vector<PhotonRecord>& mine, Path& q,
             const Triangle& tr, double t) {
    const Material& m = cx.scene.materials[std::size_t(tr.material)];
    const Vec3 p = q.o + t * q.d;
    Vec3 nrm = normal_of(tr);
    if (dot(nrm, q.d) > 0) nrm = -1.0 * nrm;
    q.o = p;
    if (m.mirror) {
        // A glTF metal reflects its baseColor (F0 = baseColor, glTF 2.0 spec, appendix B):
        // Russian roulette with it.
        if (!cx.plan.specular || rng.uniform() >= m.luminance_albedo()) return false;
        q.d = q.d - (2 * dot(q.d, nrm)) * nrm;
        ++q.mirrors;
        return true;
    }
    const bool caustic = q.specular_only && q.mirrors > 0;  // an L S+ D path
    q.specular_only = false;
    if (cx.pass == Pass::caustic) {
        if (caustic)
            mine.push_back({float(p.x), float(p.y), float(p.z), float(q.power), tr.surface, 0});
        return false;  // the caustic map ends at the first diffuse surface
    }
    if (!(caustic && cx.caustic_map))
        mine.push_back({float(p.x), float(p.y), float(p.z), float(q.power), tr.surface, q.diffuse});
    if (!cx.plan.interreflection || rng.uniform() >= m.luminance_albedo()) return false;
    q.d = cosine_direction(rng, nrm);
    ++q.diffuse;
    return true;
}

// Trace a started group until every path has ended; returns the rays cast.
std::uint64_t trace_group(const PassContext& cx, Rng& rng, std::vector<PhotonRecord>& mine,
                          Path path[8], int live) {
    std::uint64_t rays = 0;
    while (live > 0) {
        Vec3 o[8], d[8];
        float tnear[8];
        bool active[8], hit[8];
        unsigned tri[8];
        double th[8];
        for (int k = 0; k < 8; ++k) {
            o[k] = path[k].o, d[k] = path[k].d, active[k] = path[k].active;
            tnear[k] = path[k].bounce ? 1e-5f : 0.0f;
        }
        cx.rs.intersect8(o, d, tnear, active, tri, th, hit);
        rays += std::uint64_t(live);
        for (int k = 0; k < 8; ++k) {
            Path& q = path[k];
            if (!q.active) continue;
            // Score this hit; the photon goes on only if scattered, and at most max_bounces
            // times (max_bounces + 1 queries, as one photon at a time).
            if (!(hit[k] && scatter(cx, rng, mine, q, cx.scene.triangles[tri[k]], th[k])) ||
                ++q.bounce > cx.plan.max_bounces) {
                q.active = false;
                --live;
            }
        }
    }
    return rays;
}

// Time spent drawing and tracing, and rays cast: per chunk, added to the thread's slot once
// (no false sharing per photon).
struct Tally {
    double sampling = 0, tracing = 0;
    std::uint64_t rays = 0;
};

// The n photons of chunk c (the first at index first), into `mine`.
Tally trace_chunk(const PassContext& cx, std::uint64_t seed, std::uint64_t c, std::uint64_t first,
                  std::uint64_t n, std::vector<PhotonRecord>& mine) {
    using clk = std::chrono::steady_clock;
    mine.reserve(std::size_t(n));  // one per photon; bounces grow it
    Rng rng(seed, c);
    Tally tally;
    for (std::uint64_t i0 = 0; i0 < n; i0 += 8) {
        const auto s0 = clk::now();
        Path path[8];
        const int live =
            emit_group(cx, rng, first + i0, int(std::min<std::uint64_t>(8, n - i0)), path);
        const auto s1 = clk::now();
        tally.sampling += std::chrono::duration<double>(s1 - s0).count();
        tally.rays += trace_group(cx, rng, mine, path, live);
        tally.tracing += std::chrono::duration<double>(clk::now() - s1).count();
    }
    return tally;
}

// The chunks' photons joined in chunk order (each chunk's buffer released as it goes).
std::vector<PhotonRecord> join_chunks(std::vector<std::vector<PhotonRecord>>& out) {
    std::vector<PhotonRecord> all;
    std::size_t total = 0;
    for (auto& o : out) total += o.size();
    all.reserve(total);
    for (auto& o : out) {
        all.insert(all.end(), o.begin(), o.end());
        std::vector<PhotonRecord>().swap(o);
    }
    return all;
}

std::vector<PhotonRecord> trace_pass(const LightField& lf, const Scene& scene,
                                     const RenderPlan& plan, std::uint64_t photons,
                                     std::uint64_t seed, Pass pass, PhotonStats* stats) {
    const detail::EmbreeScene rs(scene);
    const LuminaireTransform place = LuminaireTransform::from_matrix(scene.luminaire_to_world);
    const PassSamplers samplers(lf, scene, plan, pass, place);
    if (samplers.toward_mirrors && samplers.toward_mirrors->empty()) {
        if (stats) {
            *stats = PhotonStats{};
            stats->emitted = photons;  // drawn from nothing: no coefficient's rays reach a mirror
        }
        return {};
    }
    const int threads = thread_count();
    const KroneckerSequence qmc(seed, samplers.all.dimensions());
    const PassContext cx{scene, plan,  pass,     plan.specular && plan.caustic_photons > 0,
                         rs,    place, samplers, qmc};
    const std::uint64_t chunk = 1 << 14, chunks = (photons + chunk - 1) / chunk;
    // One output per chunk, joined in chunk order: the map's photon order (and so every sum
    // over it) is the same whichever thread ran a chunk.
    std::vector<std::vector<PhotonRecord>> out(static_cast<std::size_t>(chunks));
    std::vector<Tally> tallies(static_cast<std::size_t>(threads));
    Progress bar(pass == Pass::caustic ? "caustic photons" : "photons", photons, "photons");
    parallel_chunks(chunks, threads, [&](int ti, std::uint64_t c) {
        const std::uint64_t n = std::min(chunk, photons - c * chunk);
        const Tally t = trace_chunk(cx, seed, c, c * chunk, n, out[std::size_t(c)]);
        Tally& mine = tallies[std::size_t(ti)];
        mine.sampling += t.sampling;
        mine.tracing += t.tracing;
        mine.rays += t.rays;
        bar.add(n);
    });
    bar.finish();
    rs.check("tracing photons");
    std::vector<PhotonRecord> all = join_chunks(out);
    // Photon power: each of the N emitted photons carries its sample's power / N.
    const double scale = samplers.positive ? samplers.positive->positive_flux() / double(photons)
                                           : 1.0 / double(photons);
    for (auto& p : all) p.power = float(p.power * scale);
    if (stats) {
        stats->emitted = photons;
        stats->stored = all.size();
        for (const Tally& t : tallies) {
            stats->seconds_sampling += t.sampling;
            stats->seconds_tracing += t.tracing;
            stats->rays += t.rays;
        }
    }
    return all;
}

}  // namespace

std::vector<PhotonRecord> trace_photons(const LightField& lf, const Scene& scene,
                                        const RenderPlan& plan, std::uint64_t photons,
                                        std::uint64_t seed, PhotonStats* stats) {
    return trace_pass(lf, scene, plan, photons, seed, Pass::global, stats);
}

std::vector<PhotonRecord> trace_caustic_photons(const LightField& lf, const Scene& scene,
                                                const RenderPlan& plan, std::uint64_t seed,
                                                PhotonStats* stats) {
    if (!plan.specular || plan.caustic_photons == 0) {
        if (stats) *stats = PhotonStats{};
        return {};
    }
    // Another stream of the sampler: the caustic photons are independent of the global ones.
    return trace_pass(lf, scene, plan, plan.caustic_photons, seed ^ 0xCA057'1C5ULL, Pass::caustic,
                      stats);
}

namespace {

// Summed-area tables of the photons on one surface, on a grid f× finer than the map: counts,
// powers and squared powers, so that any axis-aligned box of cells sums in O(1). The grid
// reaches beyond the map by up to a quarter of its size each side, as far as the photons
// do: a map that is a window of the lit surface estimates its edge pixels from centred
// boxes, not from boxes clipped at the window (one-sided, biased by the gradient: on the
// disk's ±14° window with 3·10⁷ photons 0.82% RMS against 0.40%). Where the map is the
// whole surface (render's wall) no photon lies beyond it and nothing changes.
struct PhotonGrid {
    static constexpr int f = 4;  // grid cells per map pixel, each axis
    int left = 0, top = 0;       // map pixels of margin left of and above the map
    int gx = 0, gy = 0;
    double cx = 0, cy = 0;  // cell size (m)
    std::size_t photons = 0;
    std::vector<double> count, power, power2;

    PhotonGrid(const std::vector<PhotonRecord>& photons, int surface, const WallMap& w) {
        const double px = (w.extent_m[2] - w.extent_m[0]) / w.nx,
                     py = (w.extent_m[3] - w.extent_m[1]) / w.ny;
        // The photons' bounding box (finite positions only), and the whole pixels of it
        // beyond each edge of the map, at most a quarter of the map.
        double lo_x = HUGE_VAL, hi_x = -HUGE_VAL, lo_y = HUGE_VAL, hi_y = -HUGE_VAL;
        for (const auto& p : photons)
            if (p.surface == surface && std::isfinite(p.x) && std::isfinite(p.y)) {
                lo_x = std::min(lo_x, double(p.x)), hi_x = std::max(hi_x, double(p.x));
                lo_y = std::min(lo_y, double(p.y)), hi_y = std::max(hi_y, double(p.y));
            }
        auto margin = [](double room, double pixel, int pixels) {
            return room > 0 ? int(std::min(std::floor(room / pixel), double(pixels / 4))) : 0;
        };
        left = margin(w.extent_m[0] - lo_x, px, w.nx), top = margin(hi_y - w.extent_m[3], py, w.ny);
        const int right = margin(hi_x - w.extent_m[2], px, w.nx),
                  bottom = margin(w.extent_m[1] - lo_y, py, w.ny);
        gx = (w.nx + left + right) * f, gy = (w.ny + top + bottom) * f;
        const double x0 = w.extent_m[0] - left * px, y1 = w.extent_m[3] + top * py;
        cx = (w.extent_m[2] + right * px - x0) / gx, cy = (y1 - (w.extent_m[1] - bottom * py)) / gy;
        const std::size_t cells = std::size_t(gx + 1) * std::size_t(gy + 1);
        count.assign(cells, 0.0), power.assign(cells, 0.0), power2.assign(cells, 0.0);
        for (const auto& p : photons) {
            if (p.surface != surface) continue;
            const double fx = std::floor((p.x - x0) / cx), fy = std::floor((y1 - p.y) / cy);
            if (!(fx >= 0 && fy >= 0 && fx < gx && fy < gy)) continue;
            const int ix = int(fx), iy = int(fy);
            count[at(ix + 1, iy + 1)] += 1;
            power[at(ix + 1, iy + 1)] += p.power;
            power2[at(ix + 1, iy + 1)] += double(p.power) * double(p.power);
            ++this->photons;
        }
        for (std::vector<double>* t : {&count, &power, &power2})
            for (int y = 1; y <= gy; ++y)
                for (int x = 1; x <= gx; ++x)
                    (*t)[at(x, y)] +=
                        (*t)[at(x - 1, y)] + (*t)[at(x, y - 1)] - (*t)[at(x - 1, y - 1)];
    }
    std::size_t at(int x, int y) const {
        return std::size_t(y) * std::size_t(gx + 1) + std::size_t(x);
    }
    // The sum of table t over the cells [xa, xb) × [ya, yb).
    double box(const std::vector<double>& t, int xa, int ya, int xb, int yb) const {
        return t[at(xb, yb)] - t[at(xa, yb)] - t[at(xb, ya)] + t[at(xa, ya)];
    }
};

// The map for one k: per pixel the estimate, its variance (Poisson: Σp² / area²), the box's
// area on the wall and its half-width in grid cells (before clipping at the grid's edge).
struct KernelMap {
    std::vector<double> e, var, area;
    std::vector<int> half_cells;
};

KernelMap estimate_for_k(const PhotonGrid& g, const WallMap& w, int k) {
    const double need = double(std::min<std::size_t>(std::size_t(k), g.photons));
    const std::size_t n = std::size_t(w.nx) * std::size_t(w.ny);
    KernelMap m{std::vector<double>(n), std::vector<double>(n), std::vector<double>(n),
                std::vector<int>(n)};
    for (int py = 0; py < w.ny; ++py)
        for (int px = 0; px < w.nx; ++px) {
            // The pixel's centre on the grid.
            const int mx = (px + g.left) * g.f + g.f / 2, my = (py + g.top) * g.f + g.f / 2;
            auto counted = [&](int h) {
                return g.box(g.count, std::max(0, mx - h), std::max(0, my - h),
                             std::min(g.gx, mx + h), std::min(g.gy, my + h));
            };
            // The smallest half-width holding `need` photons, by bisection.
            int lo = 1, hi = std::max(g.gx, g.gy);
            if (counted(hi) < need) lo = hi;
            while (lo < hi) {
                const int mid = (lo + hi) / 2;
                if (counted(mid) >= need)
                    hi = mid;
                else
                    lo = mid + 1;
            }
            const int xa = std::max(0, mx - lo), ya = std::max(0, my - lo),
                      xb = std::min(g.gx, mx + lo), yb = std::min(g.gy, my + lo);
            // Area of the box on the wall; at the grid's edge only the part inside counts.
            const double area = double(xb - xa) * g.cx * double(yb - ya) * g.cy;
            const std::size_t i = std::size_t(py) * std::size_t(w.nx) + std::size_t(px);
            m.e[i] = g.box(g.power, xa, ya, xb, yb) / area;
            m.var[i] = g.box(g.power2, xa, ya, xb, yb) / (area * area);
            m.area[i] = area;
            m.half_cells[i] = lo;
        }
    return m;
}

// Per pixel, the mean of `v` (a map of nx × ny) over the square of half-width half[i]
// pixels around it (clipped at the map's edge), through one summed-area table.
std::vector<double> local_mean(const std::vector<double>& v, int nx, int ny,
                               const std::vector<int>& half) {
    std::vector<double> sat(std::size_t(nx + 1) * std::size_t(ny + 1), 0.0);
    auto at = [&](int x, int y) { return std::size_t(y) * std::size_t(nx + 1) + std::size_t(x); };
    for (int y = 1; y <= ny; ++y)
        for (int x = 1; x <= nx; ++x)
            sat[at(x, y)] = v[std::size_t(y - 1) * std::size_t(nx) + std::size_t(x - 1)] +
                            sat[at(x - 1, y)] + sat[at(x, y - 1)] - sat[at(x - 1, y - 1)];
    std::vector<double> out(v.size());
    for (int y = 0; y < ny; ++y)
        for (int x = 0; x < nx; ++x) {
            const std::size_t i = std::size_t(y) * std::size_t(nx) + std::size_t(x);
            const int xa = std::max(0, x - half[i]), ya = std::max(0, y - half[i]),
                      xb = std::min(nx, x + half[i] + 1), yb = std::min(ny, y + half[i] + 1);
            out[i] = (sat[at(xb, yb)] - sat[at(xa, yb)] - sat[at(xb, ya)] + sat[at(xa, ya)]) /
                     double((xb - xa) * (yb - ya));
        }
    return out;
}

// The window of the local error estimate, in multiples of the candidate box's half-width.
// Measured with 0.5, 1, 2 and 3 on the disk's wall and the headlight's 3 and 25 m walls
// (docs/PHOTONS.md): 2 is within 2% of the best of them on each; 0.5 is 7% worse on the disk
// (a noisier choice), 3 3% worse on the exact dual's headlight at 25 m (a less local one).
constexpr int kWindowPerHalfWidth = 2;

// The median of the pixels' k over those whose estimate exceeds 5% of the map's peak (the
// lit region, where the errors are read), or over all pixels where none does.
int median_lit_k(const std::vector<double>& e, const std::vector<int>& k_of) {
    double peak = 0;
    for (double v : e)
        if (std::isfinite(v)) peak = std::max(peak, v);
    std::vector<int> lit;
    for (std::size_t i = 0; i < e.size(); ++i)
        if (e[i] > 0.05 * peak) lit.push_back(k_of[i]);
    if (lit.empty()) lit = k_of;
    std::nth_element(lit.begin(), lit.begin() + std::ptrdiff_t(lit.size() / 2), lit.end());
    return lit[lit.size() / 2];
}

}  // namespace

int estimate_wall(const std::vector<PhotonRecord>& photons, int surface, int k, WallMap& w,
                  std::vector<int>* k_per_pixel) {
    std::fill(w.values.begin(), w.values.end(), 0.0);
    if (k < 0)
        throw InvalidArgument("k", ">= 1, or 0 to choose it from the photons", std::to_string(k));
    const std::size_t n = std::size_t(w.nx) * std::size_t(w.ny);
    // For each pixel the smallest square (half-width in grid cells, by bisection) holding at
    // least k photons gives the k nearest in the L∞ norm, E ≈ Σ power / area, and its
    // variance Σ power² / area², in O(log) per pixel.
    const PhotonGrid grid(photons, surface, w);
    auto fixed = [&](int kk) {
        if (k_per_pixel) k_per_pixel->assign(n, kk);
        return kk;
    };
    if (grid.photons == 0) return fixed(std::max(k, 1));
    if (k > 0) {
        w.values = estimate_for_k(grid, w, k).e;
        return fixed(k);
    }
    // k chosen from the photons, per pixel: of the candidates k_j = 16·2^j (up to an eighth
    // of the photons on the grid), the one whose estimated squared error, averaged over a window
    // around the pixel, is least. The box's bias grows about linearly with its area, i.e. with k,
    // so E_2k − E_k ≈ bias(k); its expected square is bias(k)² + Var(E_2k − E_k), where the
    // larger box holds the smaller, so their covariance is Var(E_k)·A_k/A_2k and
    // Var(E_2k − E_k) = V_k + V_2k − 2 V_k A_k/A_2k (0 where both boxes are the same). So
    //   MSE_k ≈ (E_2k − E_k)² − Var(E_2k − E_k) + V_k,
    // each variance from the photons' own powers (Σp² / area²: signed photons' larger noise
    // included). One pixel's estimate is too noisy to choose by; one sum over the whole map
    // (the rule before) let a wall's sharp parts (a headlight's cut-off, the edge of what a
    // file measured) set the k of its smooth ones. The window, kWindowPerHalfWidth times the
    // candidate box's half-width around the pixel, is local at small k and wide at large k,
    // where the boxes of neighbouring pixels overlap anyway. docs/PHOTONS.md has the
    // measurements.
    std::vector<int> ks;
    for (double c = 16; c <= std::max(16.0, double(grid.photons) / 8) && c < 1e9; c *= 2)
        ks.push_back(int(c));
    KernelMap prev = estimate_for_k(grid, w, ks[0]);
    // The first candidate everywhere, should no estimated error be finite (hostile powers).
    std::vector<double> best_mse(n, std::numeric_limits<double>::infinity());
    w.values = prev.e;
    std::vector<int> k_of(n, ks[0]);
    for (std::size_t j = 0; j + 1 < ks.size(); ++j) {
        KernelMap next = estimate_for_k(grid, w, ks[j + 1]);
        std::vector<double> mse(n);
        std::vector<int> window(n);
        for (std::size_t i = 0; i < n; ++i) {
            const double d = next.e[i] - prev.e[i];
            const double var_d =
                prev.var[i] + next.var[i] - 2 * prev.var[i] * prev.area[i] / next.area[i];
            mse[i] = d * d - var_d + prev.var[i];
            // Grid cells to pixels, rounded; at least the 3 × 3 pixels around.
            window[i] = std::max(
                1, (kWindowPerHalfWidth * prev.half_cells[i] + PhotonGrid::f / 2) / PhotonGrid::f);
        }
        const std::vector<double> local = local_mean(mse, w.nx, w.ny, window);
        for (std::size_t i = 0; i < n; ++i)
            if (local[i] < best_mse[i]) {
                best_mse[i] = local[i];
                w.values[i] = prev.e[i];
                k_of[i] = ks[j];
            }
        prev = std::move(next);
    }
    const int median = median_lit_k(w.values, k_of);
    if (k_per_pixel) *k_per_pixel = std::move(k_of);
    return median;
}

}  // namespace nearfield
