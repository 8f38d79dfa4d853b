#include "nearfield/light_field.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <string>

#include "contract_kernels.h"
#include "nearfield/error.h"
#include "nearfield/format/mosaic.h"
#include "nearfield/format/nfl_io.h"
#include "nearfield/overlap.h"
#include "nearfield/parallel.h"
#include "nearfield/quadrature.h"

namespace nearfield {

namespace {
// The nearest wall a wall call accepts, beyond S (near field) or from the origin (far field).
constexpr double kMinWallGap_m = 1e-6;
}  // namespace

LightField::LightField(NflFile file) : m_header(std::move(file.header)) {
    set_up();
    // The mosaic → [m][n][k][l] per channel (format/mosaic.h), so the innermost evaluation
    // loop reads contiguous l. kPad zero floats after the last coefficient: the AVX2 path
    // reads rows 4 floats wide.
    const NflCoefficients& co = file.coefficients;
    allocate_coefficients(std::size_t(co.channels));
    for (std::size_t c = 0; c < m_coef.size(); ++c)
        blocks_from_mosaic(m_header, co, int(c), m_coef[c].data());
    sign_figures();
}

void LightField::allocate_coefficients(std::size_t channels) {
    // Each channel allocated in place: assign(count, prototype) held a prototype array
    // beside the copies (600 MB more at the peak for the demo's non-negative headlight).
    m_coef.clear();
    m_coef.resize(channels);
    for (std::vector<float>& c : m_coef) c.assign(m_n[0] * m_n[1] * m_n[2] * m_n[3] + kPad, 0.0f);
}

void LightField::sign_figures() {
    // The sign figures of the header (SPEC §3), from the coefficients themselves: a header
    // made in memory may lack them.
    const std::size_t n = m_n[0] * m_n[1] * m_n[2] * m_n[3];
    double sum = 0, abs_sum = 0;
    m_min_coefficient = m_coef.empty() || n == 0 ? 0.0 : double(m_coef[0][0]);
    for (const std::vector<float>& co : m_coef)
        for (std::size_t i = 0; i < n; ++i) {
            const float v = co[i];
            sum += v;
            abs_sum += std::fabs(v);
            m_min_coefficient = std::min(m_min_coefficient, double(v));
        }
    m_abs_flux_ratio = sum > 0 ? abs_sum / sum : 0.0;
}

void LightField::set_up() {
    m_planar = m_header.configuration == Configuration::Planar;
    if (m_planar) {
        m_rig = PlanarRig(m_header.planar.s_z_m, m_header.planar.m_z_m);
    } else {
        const auto& c = m_header.cylindrical;
        auto v = [](const std::array<double, 3>& a) { return Vec3{a[0], a[1], a[2]}; };
        m_cyl = std::make_unique<CylindricalRig>(v(c.axis_origin_m), v(c.axis_direction),
                                                 v(c.angular_origin), c.radius_s_m, c.radius_m_m);
    }
    const BasisInfo& s = m_header.basis_s;
    const BasisInfo& m = m_header.basis_m;
    for (int a = 0; a < 2; ++a)
        m_basis.emplace_back(s.degree, s.spacing_m[std::size_t(a)], s.origin_m[std::size_t(a)],
                             std::size_t(s.count[std::size_t(a)]));
    for (int a = 0; a < 2; ++a)
        m_basis.emplace_back(m.degree, m.spacing_m[std::size_t(a)], m.origin_m[std::size_t(a)],
                             std::size_t(m.count[std::size_t(a)]));
    for (int a = 0; a < 4; ++a) {
        m_n[std::size_t(a)] = m_basis[std::size_t(a)].count();
        m_origin[a] = m_basis[std::size_t(a)].origin();
        m_inv_spacing[a] = 1.0 / m_basis[std::size_t(a)].spacing();
    }
    if (s.degree == m.degree) m_common_degree = s.degree;
    if (!m_planar) {
        m_period[0] = m_cyl->circumference_s();
        m_period[2] = m_cyl->circumference_m();
        for (int a : {0, 2}) {
            const double cover = double(m_n[std::size_t(a)]) * m_basis[std::size_t(a)].spacing();
            m_wrap[a] = std::fabs(cover - m_period[a]) <= 1e-9 * m_period[a];
        }
    }
    // Quadrature nodes over S: each S cell split into `sub`² sub-cells with (p + 2)²
    // Gauss–Legendre nodes each. The S factor is polynomial on the cell, but the M factor
    // has kinks (C^(p−1) at M knots) inside it, so low degrees get finer sub-cells (error
    // ~ H^(p+1) per kink): sub = ⌈4/p⌉. Measured against the exact planar formulas: below
    // 5e-4 of the peak for p = 1…3 (tests/sdk/test_light_field.cpp). A basis that wraps
    // around the cylinder covers the circle once.
    {
        const int p = m_basis[0].degree();
        const GaussRule& g = gauss_legendre(p + 2);
        const int sub = p == 0 ? 8 : (4 + p - 1) / p;
        Interval du = m_basis[0].domain(), dv = m_basis[1].domain();
        if (m_wrap[0]) du = {0.0, m_period[0]};
        const double hu = m_basis[0].spacing() / sub, hv = m_basis[1].spacing() / sub;
        const long cu = std::lround((du.hi - du.lo) / hu), cv = std::lround((dv.hi - dv.lo) / hv);
        m_s_nodes.reserve(std::size_t(cu * cv) * g.x.size() * g.x.size());
        for (long i = 0; i < cu; ++i)
            for (long j = 0; j < cv; ++j)
                for (std::size_t a = 0; a < g.x.size(); ++a)
                    for (std::size_t b = 0; b < g.x.size(); ++b) {
                        const double u = du.lo + hu * (double(i) + 0.5 * (1 + g.x[a]));
                        const double v = dv.lo + hv * (double(j) + 0.5 * (1 + g.x[b]));
                        const double w = 0.25 * hu * hv * g.w[a] * g.w[b];
                        if (m_planar)
                            m_s_nodes.push_back({{u, v, m_rig.z_s()}, {0, 0, 1}, w, u, v});
                        else
                            m_s_nodes.push_back(
                                {m_cyl->point_on_s(u, v), m_cyl->normal_on_s(u), w, u, v});
                    }
    }
}

LightField LightField::load(const std::string& path) {
    // The file's rows go straight into the [m][n][k][l] arrays (read_nfl_rows): the mosaic
    // is never whole in memory. Loading the demo's non-negative headlight (1.5·10⁸
    // coefficients) peaked at 1.87 GB resident through read_nfl (the mosaic beside the
    // arrays), for 0.76 GB once loaded.
    LightField lf{Empty{}};
    std::vector<float*> out;
    lf.m_header = read_nfl_rows(
        path,
        [&](const NflHeader& h) {
            lf.m_header = h;
            lf.set_up();
            lf.allocate_coefficients(h.channels.size());
            for (std::vector<float>& c : lf.m_coef) out.push_back(c.data());
        },
        [&](const float* v, std::int64_t y0, std::int64_t y1) {
            blocks_from_mosaic_rows(lf.m_header, v, y0, y1, out.data());
        });
    lf.sign_figures();
    return lf;
}

const PlanarRig& LightField::rig() const {
    if (!m_planar)
        throw Error("a cylindrical light field has no two-plane geometry", {},
                    "nearfield.configuration", "planar", "cylindrical");
    return m_rig;
}

const CylindricalRig& LightField::cylinders() const {
    if (m_planar)
        throw Error("a planar light field has no cylinders", {}, "nearfield.configuration",
                    "cylindrical", "planar");
    return *m_cyl;
}

Ray LightField::ray(double u, double v, double s, double t) const noexcept {
    return m_planar ? m_rig.ray(u, v, s, t) : m_cyl->ray(u, v, s, t);
}

bool LightField::crossing(const Ray& ray, double x[4], double& g) const noexcept {
    if (m_planar) {
        PlanarCrossing c;
        if (!m_rig.cross(ray, c)) return false;
        x[0] = c.u, x[1] = c.v, x[2] = c.s, x[3] = c.t, g = c.g;
        return true;
    }
    CylindricalCrossing c;
    if (!m_cyl->cross(ray, c)) return false;
    x[0] = c.u, x[1] = c.v, x[2] = c.s, x[3] = c.t, g = c.g;
    return true;
}

bool LightField::covers(const Ray& ray) const noexcept {
    double x[4], g = 0;
    if (!crossing(ray, x, g)) return false;
    for (int a = 0; a < 4; ++a) {
        const Interval d = m_basis[std::size_t(a)].domain();
        if (!(x[a] >= d.lo && x[a] <= d.hi)) return false;
    }
    return true;
}

bool LightField::covers_direction(Vec3 dir) const noexcept {
    if (!std::isfinite(dir.x) || !std::isfinite(dir.y) || !std::isfinite(dir.z)) return false;
    if (m_planar) {
        if (!(dir.z > 0)) return false;
        const double gap = m_rig.gap();
        const double t[2] = {gap * dir.x / dir.z, gap * dir.y / dir.z};
        for (int a = 0; a < 2; ++a) {
            const Interval s = m_basis[std::size_t(a)].domain(),
                           m = m_basis[std::size_t(a) + 2].domain();
            if (!(t[a] >= m.lo - s.hi && t[a] <= m.hi - s.lo)) return false;
        }
        return true;
    }
    const Interval du = m_basis[0].domain(), dv = m_basis[1].domain();
    constexpr int kSamples = 32;
    for (int i = 0; i < kSamples; ++i)
        for (int j = 0; j < kSamples; ++j) {
            const double u = du.lo + (du.hi - du.lo) * (i + 0.5) / kSamples,
                         v = dv.lo + (dv.hi - dv.lo) * (j + 0.5) / kSamples;
            // A point on S: the origin of the ray from (u, v) to any M point; step back along
            // `dir` so the ray starts inside S and crosses it.
            const Ray r = ray(u, v, m_basis[2].domain().lo, m_basis[3].domain().lo);
            const Vec3 d = normalize(dir);
            if (covers({r.origin - 1e-9 * d, d})) return true;
        }
    return false;
}

std::vector<float> LightField::wall_coverage(double D, const std::vector<double>& xs,
                                             const std::vector<double>& ys, bool far_field) const {
    if (!std::isfinite(D) || !(D > 0))
        throw InvalidArgument("distance_m", "a finite distance > 0", message_number(D));
    std::vector<float> out(xs.size() * ys.size(), 0.0f);
    if (far_field) {
        for (std::size_t iy = 0; iy < ys.size(); ++iy)
            for (std::size_t ix = 0; ix < xs.size(); ++ix)
                out[iy * xs.size() + ix] = covers_direction({xs[ix], ys[iy], D}) ? 1.0f : 0.0f;
        return out;
    }
    // Points of S spread over where the light leaves it: the ends and the middle of each
    // axis of the box holding 95% of Σ|L| (support_on_s(0.05)). The basis's own domain holds
    // the rig's dark margins, and the last 5% is the exact dual's ringing: with either, the
    // steep rays from the rim of S that no screen catches and a forward lamp does not send
    // would flag every near wall of the headlight as unmeasured (measured: the whole 0.5 m
    // wall), while a Lambertian disk, which does send them, would be flagged too little.
    const auto box = support_on_s(0.05);
    std::vector<Vec3> from;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            const double u = box[0] + 0.5 * i * (box[2] - box[0]),
                         v = box[1] + 0.5 * j * (box[3] - box[1]);
            from.push_back(ray(u, v, m_basis[2].domain().lo, m_basis[3].domain().lo).origin);
        }
    for (std::size_t iy = 0; iy < ys.size(); ++iy)
        for (std::size_t ix = 0; ix < xs.size(); ++ix) {
            const Vec3 x{xs[ix], ys[iy], D};
            int n = 0;
            for (const Vec3& q : from) {
                const Vec3 d = x - q;
                // Step back a hair so the ray starts before S and crosses it.
                n += covers({q - 1e-9 * d, d}) ? 1 : 0;
            }
            out[iy * xs.size() + ix] = float(n) / float(from.size());
        }
    return out;
}

double LightField::radiance(const Ray& ray, int channel) const noexcept {
    return evaluate<false>(ray, channel);
}

double LightField::mixture_radiance(const Ray& ray, int channel) const noexcept {
    return evaluate<true>(ray, channel);
}

namespace {

// The P + 1 non-zero centred B-splines of degree P at local coordinate t ∈ [0, 1), in the
// order of increasing function index (the closed forms of cardinal_bspline_local, reversed).
template <int P>
inline void weights(double t, double* w) noexcept {
    if constexpr (P == 1) {
        w[0] = 1.0 - t;
        w[1] = t;
    } else if constexpr (P == 2) {
        const double s = 1.0 - t;
        w[0] = 0.5 * s * s;
        w[1] = 0.5 + t * s;
        w[2] = 0.5 * t * t;
    } else {
        const double s = 1.0 - t, t2 = t * t, t3 = t2 * t;
        w[0] = s * s * s * (1.0 / 6.0);
        w[1] = (4.0 - 6.0 * t2 + 3.0 * t3) * (1.0 / 6.0);
        w[2] = (1.0 + 3.0 * (t + t2 - t3)) * (1.0 / 6.0);
        w[3] = t3 * (1.0 / 6.0);
    }
}

}  // namespace

void set_portable_evaluation(bool portable) noexcept {
#ifdef NEARFIELD_AVX2_CONTRACT
    detail::g_portable.store(portable, std::memory_order_relaxed);
#else
    (void)portable;  // the portable path is the only one here
#endif
}

bool avx2_evaluation() noexcept {
#ifdef NEARFIELD_AVX2_CONTRACT
    return detail::cpu_has_avx2_fma();
#else
    return false;
#endif
}

template <int P>
bool LightField::locate_interior(const double coord[4], int channel, const float*& base,
                                 double (*w)[P + 1]) const noexcept {
    std::ptrdiff_t first[4];
    for (int a = 0; a < 4; ++a) {
        const double z = (coord[a] - m_origin[a]) * m_inv_spacing[a] + 0.5 * (P + 1);
        if (!(z >= double(P)) || !(z < double(m_n[std::size_t(a)])))
            return false;  // near an edge, or NaN
        // z > 0 here, so truncation is floor (std::floor is a library call on baseline x86-64,
        // without SSE4.1's roundsd: measured 25% of the time at p = 2).
        const std::ptrdiff_t j = std::ptrdiff_t(z);
        first[a] = j - P;
        weights<P>(z - double(j), w[a]);
    }
    const std::size_t sk = m_n[3], sn = m_n[2] * sk, sm = m_n[1] * sn;
    base = m_coef[std::size_t(channel)].data() + std::size_t(first[0]) * sm +
           std::size_t(first[1]) * sn + std::size_t(first[2]) * sk + std::size_t(first[3]);
    return true;
}

template <int P, bool Abs>
double LightField::contract_interior(const float* base, const double (*w)[P + 1]) const noexcept {
    const std::size_t sk = m_n[3], sn = m_n[2] * sk, sm = m_n[1] * sn;
    return detail::contract_rows<P, Abs>(base, sm, sn, sk, w);
}

template <int P, bool Abs>
bool LightField::evaluate_interior(const double coord[4], double inv_g, int channel,
                                   double& out) const noexcept {
    double w[4][P + 1];
    const float* base = nullptr;
    if (!locate_interior<P>(coord, channel, base, w)) return false;
    out = contract_interior<P, Abs>(base, w) * inv_g;
    return true;
}

template <int P>
void LightField::radiance_batch(const Ray* rays, std::size_t n, double* out,
                                int channel) const noexcept {
    // Software pipelining for rays in any order: locate a block of rays first (crossing,
    // weights, the first coefficient row), then contract each while the rows of a ray a
    // few places ahead are prefetched, so their cache misses overlap the arithmetic.
    constexpr std::size_t kBlock = 64, kAhead = 4;
    const std::size_t sk = m_n[3], sn = m_n[2] * sk, sm = m_n[1] * sn;
    const float* base[kBlock];
    double w[kBlock][4][P + 1], inv_g[kBlock];
    for (std::size_t start = 0; start < n; start += kBlock) {
        const std::size_t m = std::min(kBlock, n - start);
        for (std::size_t i = 0; i < m; ++i) {
            PlanarCrossing c;
            base[i] = nullptr;
            if (!m_rig.cross(rays[start + i], c)) continue;
            const double coord[4] = {c.u, c.v, c.s, c.t};
            if (locate_interior<P>(coord, channel, base[i], w[i]))
                inv_g[i] = c.inv_g;
            else
                base[i] = nullptr, inv_g[i] = -1.0;  // near an edge: the general path
        }
        for (std::size_t i = 0; i < m; ++i) {
            if (i + kAhead < m && base[i + kAhead])
                for (int a = 0; a <= P; ++a)
                    for (int b = 0; b <= P; ++b)
                        for (int k = 0; k <= P; ++k)
                            __builtin_prefetch(base[i + kAhead] + std::size_t(a) * sm +
                                               std::size_t(b) * sn + std::size_t(k) * sk);
            if (base[i])
                out[start + i] = contract_interior<P, false>(base[i], w[i]) * inv_g[i];
            else
                out[start + i] = inv_g[i] < 0 ? radiance(rays[start + i], channel) : 0.0;
        }
    }
}

template <bool Abs>
double LightField::evaluate(const Ray& ray, int channel) const noexcept {
    if (channel < 0 || channel >= channels()) return 0.0;
    if (m_planar && m_common_degree >= 1 && m_common_degree <= 3) {
        PlanarCrossing c;
        if (!m_rig.cross(ray, c)) return 0.0;
        const double coord[4] = {c.u, c.v, c.s, c.t};
        double out = 0.0;
        const bool done =
            m_common_degree == 1   ? evaluate_interior<1, Abs>(coord, c.inv_g, channel, out)
            : m_common_degree == 2 ? evaluate_interior<2, Abs>(coord, c.inv_g, channel, out)
                                   : evaluate_interior<3, Abs>(coord, c.inv_g, channel, out);
        if (done) return out;
    }
    if (!m_planar) {
        // Cylinders: u and s are periodic. A basis covering the whole circle wraps (indices
        // modulo count, so functions straddling the seam at φ = 0 are whole); a partial one
        // takes the representative of u nearest its centre.
        double x[4], g;
        if (!crossing(ray, x, g)) return 0.0;
        std::size_t idx[4][kMaxDegree + 1];
        double w[4][kMaxDegree + 1];
        int cnt[4];
        for (int a = 0; a < 4; ++a) {
            cnt[a] = axis_terms(a, x[a], idx[a], w[a]);
            if (cnt[a] == 0) return 0.0;
        }
        const float* L = m_coef[std::size_t(channel)].data();
        double sum = 0.0;
        for (int i = 0; i < cnt[0]; ++i)
            for (int j = 0; j < cnt[1]; ++j)
                for (int k = 0; k < cnt[2]; ++k) {
                    const float* row = L + index(int(idx[0][i]), int(idx[1][j]), int(idx[2][k]), 0);
                    double part = 0.0;
                    for (int l = 0; l < cnt[3]; ++l)
                        part += w[3][l] * (Abs ? std::fabs(row[idx[3][l]]) : row[idx[3][l]]);
                    sum += w[0][i] * w[1][j] * w[2][k] * part;
                }
        return sum / g;
    }
    PlanarCrossing c;
    if (!m_rig.cross(ray, c)) return 0.0;
    double w[4][kMaxDegree + 1];
    int lo[4], hi[4];
    std::ptrdiff_t first[4];
    const double coord[4] = {c.u, c.v, c.s, c.t};
    for (int a = 0; a < 4; ++a) {
        const UniformBSpline& b = m_basis[std::size_t(a)];
        first[a] = b.nonzero(coord[a], w[a]);
        // Only the terms inside the grid; none at all outside it (and then g, computed
        // outside the measured set, is never divided by). Compared as 64-bit indices before
        // any narrowing: a near-grazing ray puts first at -6.6e9, which as an int wrapped
        // into a read far outside the coefficients.
        if (first[a] + b.degree() < 0 || first[a] >= std::ptrdiff_t(m_n[std::size_t(a)]))
            return 0.0;
        lo[a] = int(std::max<std::ptrdiff_t>(0, -first[a]));
        hi[a] = int(std::min<std::ptrdiff_t>(b.degree(),
                                             std::ptrdiff_t(m_n[std::size_t(a)]) - 1 - first[a]));
        if (lo[a] > hi[a]) return 0.0;
    }
    const float* L = m_coef[std::size_t(channel)].data();
    const std::size_t sk = m_n[3], sn = m_n[2] * sk, sm = m_n[1] * sn;
    // Offset of term (0,0,0,0); may point before the array when first < 0, so it is kept
    // as a signed offset and only in-grid terms (lo…hi) are ever read.
    const std::ptrdiff_t origin = first[0] * std::ptrdiff_t(sm) + first[1] * std::ptrdiff_t(sn) +
                                  first[2] * std::ptrdiff_t(sk) + first[3];
    double sum = 0.0;
    for (int i = lo[0]; i <= hi[0]; ++i) {
        double si = 0.0;
        for (int j = lo[1]; j <= hi[1]; ++j) {
            double sj = 0.0;
            for (int k = lo[2]; k <= hi[2]; ++k) {
                const float* row =
                    L + (origin + std::ptrdiff_t(std::size_t(i) * sm + std::size_t(j) * sn +
                                                 std::size_t(k) * sk));
                double sk_ = 0.0;
                for (int l = lo[3]; l <= hi[3]; ++l)
                    sk_ += w[3][l] * (Abs ? std::fabs(row[l]) : row[l]);
                sj += w[2][k] * sk_;
            }
            si += w[1][j] * sj;
        }
        sum += w[0][i] * si;
    }
    return sum / c.g;
}

void LightField::radiance(const Ray* rays, std::size_t n, double* out, int channel) const noexcept {
    if (channel < 0 || channel >= channels()) {
        std::fill(out, out + n, 0.0);
        return;
    }
    // (Grouping the rays by the S cell they cross, for the cache, was measured slower: 12.8
    // against 15.4 M/s at p = 2 for random rays, bench_runtime; prefetching is kept.)
    if (m_planar && m_common_degree == 1) return radiance_batch<1>(rays, n, out, channel);
    if (m_planar && m_common_degree == 2) return radiance_batch<2>(rays, n, out, channel);
    // p = 3: its 64 rows a ray outrun the prefetch (measured slower batched than one at a
    // time, 6.9 against 7.6 M/s), so the rays go one at a time.
    for (std::size_t i = 0; i < n; ++i) out[i] = radiance(rays[i], channel);
}

void LightField::check_channel(int channel) const {
    if (channel < 0 || channel >= channels())
        throw InvalidArgument("channel", "0 … " + std::to_string(channels() - 1),
                              std::to_string(channel));
}

double LightField::flux(int channel) const noexcept {
    if (channel < 0 || channel >= channels()) return 0.0;
    double s = 0.0;
    const std::vector<float>& co = m_coef[std::size_t(channel)];
    for (std::size_t i = 0; i + kPad < co.size(); ++i) s += co[i];
    return s * m_basis[0].spacing() * m_basis[1].spacing() * m_basis[2].spacing() *
           m_basis[3].spacing();
}

struct LightField::OverlapTables {
    std::vector<std::vector<OverlapEntry>> a;  // per column: (m, k) overlaps
    std::vector<std::vector<OverlapEntry>> b;  // per row: (n, l) overlaps
};

std::vector<double> LightField::separable_sum(const OverlapTables& t, int channel) const {
    // E(row, column) = Σ_mk A_mk(column) T_mk(row), T_mk(row) = Σ_nl B_nl(row) L_mnkl.
    // A row's (n, l) overlaps come in runs of consecutive l for one n: each run is a short
    // dot product along l, contiguous in memory. T is formed for a block of rows at a time,
    // one S index m at a time: L's m-slab ([n][k][l], a few MB) then stays in cache while
    // every row of the block reads it, instead of coming from memory once per row
    // (measured on the demo's headlight, 35M coefficients, 2 threads: its 25 m wall of
    // 300 x 170 pixels in 0.49 s instead of 1.07 s, `render` with the far-field distance
    // search 7.6 s instead of 12.9 s). Each T and E value is one thread's sum in one order:
    // the same for any thread count.
    struct Run {
        int n, l;
        std::size_t first, len;
    };
    const float* L = m_coef[std::size_t(channel)].data();
    const std::size_t nx = t.a.size(), ny = t.b.size(), n0 = m_n[0], n2 = m_n[2], n3 = m_n[3];
    std::vector<std::vector<Run>> runs(ny);
    for (std::size_t iy = 0; iy < ny; ++iy) {
        const std::vector<OverlapEntry>& bs = t.b[iy];
        for (std::size_t r0 = 0; r0 < bs.size();) {
            std::size_t r1 = r0 + 1;
            while (r1 < bs.size() && bs[r1].i == bs[r0].i && bs[r1].j == bs[r1 - 1].j + 1) ++r1;
            runs[iy].push_back({bs[r0].i, bs[r0].j, r0, r1 - r0});
            r0 = r1;
        }
    }
    std::vector<double> out(nx * ny, 0.0);
    const int threads = thread_count();
    // Rows a block: T of the block at most ~16 MB.
    const std::size_t block = std::max<std::size_t>(
        1, std::min<std::size_t>(ny, (std::size_t(1) << 21) / std::max<std::size_t>(1, n0 * n2)));
    std::vector<double> T;
    for (std::size_t y0 = 0; y0 < ny; y0 += block) {
        const std::size_t y1 = std::min(ny, y0 + block);
        T.assign((y1 - y0) * n0 * n2, 0.0);  // [row][m][k]
        parallel_chunks(n0, threads, [&](int, std::uint64_t mm) {
            const std::size_t m = std::size_t(mm);
            for (std::size_t iy = y0; iy < y1; ++iy) {
                const std::vector<OverlapEntry>& bs = t.b[iy];
                double* trow = T.data() + ((iy - y0) * n0 + m) * n2;
                for (const Run& r : runs[iy]) {
                    const float* base = L + index(int(m), r.n, 0, r.l);
                    const OverlapEntry* w = bs.data() + r.first;
                    for (std::size_t k = 0; k < n2; ++k) {
                        const float* line = base + k * n3;
                        double sum = 0.0;
                        for (std::size_t q = 0; q < r.len; ++q) sum += w[q].value * line[q];
                        trow[k] += sum;
                    }
                }
            }
        });
        parallel_chunks(y1 - y0, threads, [&](int, std::uint64_t row) {
            const std::size_t iy = y0 + std::size_t(row);
            const double* Ty = T.data() + std::size_t(row) * n0 * n2;
            for (std::size_t ix = 0; ix < nx; ++ix) {
                double e = 0.0;
                for (const OverlapEntry& a : t.a[ix])
                    e += a.value * Ty[std::size_t(a.i) * n2 + std::size_t(a.j)];
                out[iy * nx + ix] = e;
            }
        });
    }
    return out;
}

namespace {

// out[iy·nx + ix] = f(x, y) for every point, rows shared out to the threads.
template <class F>
std::vector<double> per_point(const std::vector<double>& xs, const std::vector<double>& ys, F f) {
    std::vector<double> out(xs.size() * ys.size());
    parallel_chunks(ys.size(), 0, [&](int, std::uint64_t iy) {
        for (std::size_t ix = 0; ix < xs.size(); ++ix) out[iy * xs.size() + ix] = f(xs[ix], ys[iy]);
    });
    return out;
}

}  // namespace

int LightField::axis_terms(int a, double x, std::size_t* idx, double* w) const noexcept {
    const UniformBSpline& b = m_basis[std::size_t(a)];
    const int p = b.degree();
    if (m_period[a] > 0 && !m_wrap[a]) {
        const Interval d = b.domain();
        const double mid = 0.5 * (d.lo + d.hi);
        x -= m_period[a] * std::round((x - mid) / m_period[a]);
    }
    const double z = (x - b.origin()) / b.spacing() + 0.5 * (p + 1);
    if (!(std::fabs(z) < 4e15)) return 0;  // far outside the grid, or NaN
    const double jf = std::floor(z);
    double v[kMaxDegree + 1];
    cardinal_bspline_local(p, z - jf, v);
    int cnt = 0;
    const std::ptrdiff_t n = std::ptrdiff_t(m_n[std::size_t(a)]);
    for (int q = 0; q <= p; ++q) {
        std::ptrdiff_t i = std::ptrdiff_t(jf) - p + q;
        if (m_wrap[a]) i = ((i % n) + n) % n;
        if (i < 0 || i >= n) continue;
        idx[cnt] = std::size_t(i);
        w[cnt++] = v[p - q];
    }
    return cnt;
}

std::vector<double> LightField::cylindrical_wall(double D, const std::vector<double>& xs,
                                                 const std::vector<double>& ys, int channel,
                                                 bool far) const {
    // E(X) = Σ_nodes w · L(q → X) · cos θ_q cos θ_X / r² with L = Σ ΦΦΨΨ c / g, as
    // irradiance() sums it point by point; here the S factor Σ_mn Φ_m(u)Φ_n(v) c_mnkl of a
    // node is formed once (its M slice, skipped when it is all zero: S where no light
    // leaves), leaving (p+1)² M terms per node and point instead of (p+1)⁴. The same sum
    // in another order: equal to irradiance() to rounding (tests).
    const std::size_t nk = m_n[2], nl = m_n[3], npx = xs.size() * ys.size();
    if (npx == 0) return {};
    const auto ym = std::minmax_element(ys.begin(), ys.end());
    const std::pair<double, double> y_range{*ym.first, *ym.second};
    const float* L = m_coef[std::size_t(channel)].data();
    // The common rig: the cylinders' axis is the luminaire frame's y, the wall's vertical.
    const Vec3 axis = m_cyl->axis();
    const bool factored =
        std::fabs(axis.y - 1.0) < 1e-12 && std::fabs(axis.x) < 1e-12 && std::fabs(axis.z) < 1e-12;
    const int threads = thread_count(0);
    std::vector<std::vector<double>> acc(static_cast<std::size_t>(threads));
    const std::uint64_t chunk = 64, chunks = (m_s_nodes.size() + chunk - 1) / chunk;
    parallel_chunks_strided(chunks, threads, [&](int t, std::uint64_t c) {
        std::vector<double>& e = acc[std::size_t(t)];
        if (e.empty()) e.assign(npx, 0.0);
        std::vector<double> slice(nk * nl);
        std::vector<unsigned char> used_k(nk);
        struct Column {
            int ck = 0;
            std::size_t ik[kMaxDegree + 1];
            double wk[kMaxDegree + 1];
            double f = 0, km = 0;
        };
        std::vector<Column> cols(factored ? xs.size() : 0);
        const std::size_t end = std::min<std::size_t>(m_s_nodes.size(), (c + 1) * chunk);
        for (std::size_t ni = c * chunk; ni < end; ++ni) {
            const SNode& n = m_s_nodes[ni];
            std::size_t iu[kMaxDegree + 1], iv[kMaxDegree + 1];
            double wu[kMaxDegree + 1], wv[kMaxDegree + 1];
            const int cu = axis_terms(0, n.u, iu, wu), cv = axis_terms(1, n.v, iv, wv);
            if (cu == 0 || cv == 0) continue;
            // The node's M slice over the functions its rays to the wall can meet: all of
            // them in general, only the columns' arcs and the rows' heights when factored.
            std::fill(used_k.begin(), used_k.end(), 0);
            std::size_t l0 = 0, l1 = nl - 1;
            const double qa = factored ? dot(n.point - m_cyl->axis_origin(), axis) : 0.0;
            if (factored) {
                // The axis is the wall's vertical: per column, what does not depend on the
                // height (the arc on M and its functions, k, the cosines); per row only the
                // height on M and its functions. |d| cancels: L = Σ/g with g ∝ 1/|d|⁴ against
                // cos θ_X/r² · cos θ_q (near) or the far field's cos θ/r² (far).
                double t_lo = HUGE_VAL, t_hi = -HUGE_VAL;
                for (std::size_t ix = 0; ix < xs.size(); ++ix) {
                    Column& col = cols[ix];
                    col.ck = 0;
                    const Vec3 across =
                        far ? Vec3{xs[ix], 0.0, D} : Vec3{xs[ix] - n.point.x, 0.0, D - n.point.z};
                    const double cy = dot(n.normal, across), cx = across.z;
                    if (!(cy > 0) || !(cx > 0)) continue;
                    CylindricalRig::AcrossAxis cr;
                    if (!m_cyl->cross_across_axis(Ray{n.point, across}, cr)) continue;
                    const double gnum = cr.ns_d * cr.nm_d;
                    if (!(gnum > 0)) continue;
                    col.ck = axis_terms(2, cr.s, col.ik, col.wk);
                    if (col.ck == 0) continue;
                    const double dk = cr.km - cr.ks;
                    col.f = n.weight * dk * dk / gnum * (far ? cy * D : cy * cx);
                    col.km = cr.km;
                    for (int k = 0; k < col.ck; ++k) used_k[col.ik[k]] = 1;
                    for (double Y : {y_range.first, y_range.second}) {
                        const double t = qa + cr.km * (far ? Y : Y - n.point.y);
                        t_lo = std::min(t_lo, t), t_hi = std::max(t_hi, t);
                    }
                }
                if (!(t_hi >= t_lo)) continue;
                // The height functions over [t_lo, t_hi], one spacing wider each side (the
                // ends' own functions; beyond the grid, to its end).
                std::size_t ia[kMaxDegree + 1], ib[kMaxDegree + 1];
                double wa[kMaxDegree + 1], wb[kMaxDegree + 1];
                const double h = m_basis[3].spacing();
                const int a = axis_terms(3, t_lo - h, ia, wa), b = axis_terms(3, t_hi + h, ib, wb);
                l0 = a > 0 ? ia[0] : 0;
                l1 = b > 0 ? ib[b - 1] : nl - 1;
                if (l0 > l1) continue;
            } else {
                std::fill(used_k.begin(), used_k.end(), 1);
            }
            bool any = false;
            for (std::size_t k = 0; k < nk; ++k) {
                if (!used_k[k]) continue;
                double* srow = slice.data() + k * nl;
                std::fill(srow + l0, srow + l1 + 1, 0.0);
                for (int i = 0; i < cu; ++i)
                    for (int j = 0; j < cv; ++j) {
                        const double wij = wu[i] * wv[j];
                        const float* block = L + index(int(iu[i]), int(iv[j]), int(k), 0);
                        for (std::size_t l = l0; l <= l1; ++l) {
                            srow[l] += wij * double(block[l]);
                            any |= block[l] != 0.0f;
                        }
                    }
            }
            if (!any) continue;
            if (factored) {
                for (std::size_t ix = 0; ix < xs.size(); ++ix) {
                    const Column& col = cols[ix];
                    if (col.ck == 0) continue;
                    for (std::size_t iy = 0; iy < ys.size(); ++iy) {
                        const double da = far ? ys[iy] : ys[iy] - n.point.y;
                        std::size_t il[kMaxDegree + 1];
                        double wl[kMaxDegree + 1];
                        const int cl = axis_terms(3, qa + col.km * da, il, wl);
                        if (cl == 0) continue;
                        double sum = 0;
                        for (int k = 0; k < col.ck; ++k) {
                            const double* row = slice.data() + col.ik[k] * nl;
                            double part = 0;
                            for (int l = 0; l < cl; ++l) part += wl[l] * row[il[l]];
                            sum += col.wk[k] * part;
                        }
                        e[iy * xs.size() + ix] += col.f * sum;
                    }
                }
                continue;
            }
            for (std::size_t iy = 0; iy < ys.size(); ++iy)
                for (std::size_t ix = 0; ix < xs.size(); ++ix) {
                    const Vec3 x{xs[ix], ys[iy], D};
                    const Vec3 d = far ? normalize(x) : x - n.point;
                    const double r2 = dot(d, d), cy = dot(n.normal, d),
                                 cx = d.z;  // the wall faces −z
                    if (!(cy > 0) || !(cx > 0)) continue;
                    CylindricalCrossing cr;
                    if (!m_cyl->cross(Ray{n.point, d}, cr)) continue;
                    std::size_t ik[kMaxDegree + 1], il[kMaxDegree + 1];
                    double wk[kMaxDegree + 1], wl[kMaxDegree + 1];
                    const int ck = axis_terms(2, cr.s, ik, wk), cl = axis_terms(3, cr.t, il, wl);
                    if (ck == 0 || cl == 0) continue;
                    double sum = 0;
                    for (int k = 0; k < ck; ++k) {
                        const double* row = slice.data() + ik[k] * nl;
                        double part = 0;
                        for (int l = 0; l < cl; ++l) part += wl[l] * row[il[l]];
                        sum += wk[k] * part;
                    }
                    if (sum != 0.0)
                        e[iy * xs.size() + ix] +=
                            far ? n.weight * (sum / cr.g) * cy
                                : n.weight * (sum / cr.g) * cy * cx / (r2 * r2);
                }
        }
    });
    std::vector<double> out(npx, 0.0);
    for (const auto& e : acc)
        if (!e.empty())
            for (std::size_t i = 0; i < npx; ++i) out[i] += e[i];
    if (far && !factored)  // E = I cos θ / r², as far_field_wall() of a planar file (the factored
                           // sum has it)
        for (std::size_t iy = 0; iy < ys.size(); ++iy)
            for (std::size_t ix = 0; ix < xs.size(); ++ix) {
                const double r2 = xs[ix] * xs[ix] + ys[iy] * ys[iy] + D * D;
                out[iy * xs.size() + ix] *= (D / std::sqrt(r2)) / r2;
            }
    return out;
}

double LightField::irradiance(Vec3 x, Vec3 normal, int channel) const {
    check_channel(channel);
    // A normal of infinities made each term inf · 0 = NaN.
    if (!std::isfinite(normal.x) || !std::isfinite(normal.y) || !std::isfinite(normal.z))
        throw InvalidArgument("normal", "a finite unit vector",
                              "(" + message_number(normal.x) + ", " + message_number(normal.y) +
                                  ", " + message_number(normal.z) + ")");
    double e = 0.0;
    for (const SNode& n : m_s_nodes) {
        Vec3 d = x - n.point;
        double r2 = dot(d, d), cy = dot(n.normal, d), cx = -dot(normal, d);
        if (!(r2 * r2 < HUGE_VAL)) {
            // Far (|d| beyond ~1e77 m: r⁴ overflows, and the term was inf/inf = NaN at z =
            // 1e300): the same term in the unit direction, which underflows to its value.
            const double r = std::hypot(d.x, d.y, d.z);
            if (!(r < HUGE_VAL)) continue;  // x not finite, or beyond double range
            d = (1 / r) * d;
            cy = dot(n.normal, d), cx = -dot(normal, d);
            r2 = r * r;
            if (!(cy > 0) || !(cx > 0)) continue;
            const double L = radiance(Ray{n.point, d}, channel);
            if (L != 0.0) e += n.weight * L * cy * cx / r2;
            continue;
        }
        if (!(cy > 0) || !(cx > 0)) continue;
        const double L = radiance(Ray{n.point, d}, channel);
        if (L != 0.0) e += n.weight * L * cy * cx / (r2 * r2);
    }
    return e;
}

double LightField::intensity_quadrature(Vec3 dir, int channel) const {
    check_channel(channel);
    const double len = std::hypot(dir.x, dir.y, dir.z);  // length() overflows beyond ~1e154
    if (!(len > 0) || !std::isfinite(len)) return 0.0;
    const Vec3 w = (1.0 / len) * dir;
    double I = 0.0;
    for (const SNode& n : m_s_nodes) {
        const double c = dot(n.normal, w);
        if (!(c > 0)) continue;
        const double L = radiance(Ray{n.point, w}, channel);
        if (L != 0.0) I += n.weight * L * c;
    }
    return I;
}

double LightField::radiance_through(Vec3 p, Vec3 dir, int channel) const noexcept {
    if (m_planar)
        return radiance(Ray{p, dir}, channel);  // the planar crossings depend on the line only
    return radiance(Ray{m_cyl->closest_to_axis(p, dir), dir}, channel);
}

std::vector<double> LightField::wall_irradiance(double D, const std::vector<double>& xs,
                                                const std::vector<double>& ys, int channel) const {
    check_channel(channel);
    if (!m_planar) {
        if (!std::isfinite(D) || !(D > 0))
            throw InvalidArgument("distance_m", "a finite distance > 0", std::to_string(D));
        return cylindrical_wall(D, xs, ys, channel);
    }
    const double zs = rig().z_s(), gap = rig().gap();
    // At least a micrometre beyond S: closer, α = Δ/(D − z_S) overflows (a wall 1e-300 m
    // past S gave NaN).
    if (!std::isfinite(D) || !(D - zs >= kMinWallGap_m))
        throw InvalidArgument(
            "distance_m",
            "a wall at least 1e-6 m beyond the S plane (z = " + message_number(zs) + " m)",
            message_number(D));
    // A ray from (u, v) on S to the wall point (X, Y) crosses M at s = (1−α)u + αX with
    // α = Δ/(D − z_S). The cos⁴θ of g cancels the one of the wall's solid angle, leaving
    // E(X,Y) = α² Σ L_mnkl A_mk(X) B_nl(Y), A_mk(X) = ∫Φ_m(u) Φ_k((1−α)u + αX) du.
    // On the M plane itself (|β| below rounding) the overlaps take their β = 0 form.
    const double alpha = gap / (D - zs), beta = std::fabs(1.0 - alpha) < 1e-12 ? 0.0 : 1.0 - alpha;
    OverlapTables t;
    for (double X : xs) t.a.push_back(overlap_matrix(m_basis[0], m_basis[2], beta, alpha * X));
    for (double Y : ys) t.b.push_back(overlap_matrix(m_basis[1], m_basis[3], beta, alpha * Y));
    std::vector<double> out = separable_sum(t, channel);
    for (double& e : out) e *= alpha * alpha;
    return out;
}

std::vector<double> LightField::far_field_wall(double D, const std::vector<double>& xs,
                                               const std::vector<double>& ys, int channel) const {
    check_channel(channel);
    // E = I/D² overflows for walls nearer than a micrometre (1e-300 m gave inf and NaN).
    if (!std::isfinite(D) || !(D >= kMinWallGap_m))
        throw InvalidArgument("distance_m", "a finite distance >= 1e-6 m", message_number(D));
    if (!m_planar) return cylindrical_wall(D, xs, ys, channel, true);
    // Direction to (X, Y, D) from the origin has tan θx = X/D, tan θy = Y/D: the intensity's
    // A and B tables depend on the column and the row only (see intensity()).
    const double gap = rig().gap();
    OverlapTables t;
    for (double X : xs) t.a.push_back(overlap_matrix(m_basis[0], m_basis[2], 1.0, gap * X / D));
    for (double Y : ys) t.b.push_back(overlap_matrix(m_basis[1], m_basis[3], 1.0, gap * Y / D));
    std::vector<double> out = separable_sum(t, channel);
    for (std::size_t iy = 0; iy < ys.size(); ++iy)
        for (std::size_t ix = 0; ix < xs.size(); ++ix) {
            // I = Δ²/cos³θ · Σ and E = I cos θ / r² = Δ² Σ / (cos²θ r²) = Δ² Σ / D² (cos θ = D/r):
            // no cos θ to underflow for points far off the axis (where Σ is 0 anyway).
            out[iy * xs.size() + ix] *= gap * gap / (D * D);
        }
    return out;
}

double LightField::intensity(Vec3 dir, int channel) const {
    check_channel(channel);
    if (!m_planar) return intensity_quadrature(dir, channel);
    const double gap = rig().gap();
    if (!(dir.z > 0.0) || !std::isfinite(dir.x) || !std::isfinite(dir.y) || !std::isfinite(dir.z))
        return 0.0;
    const double tx = dir.x / dir.z, ty = dir.y / dir.z;
    // hypot: length() overflows beyond ~1e154, and cos θ = 0 made the intensity inf.
    const double cos_t = dir.z / std::hypot(dir.x, dir.y, dir.z);
    // I = Δ²/cos³θ · Σ L A_mk B_nl with A_mk = ∫Φ_m(u) Φ_k(u + Δ·tan θx) du.
    const auto A = overlap_matrix(m_basis[0], m_basis[2], 1.0, gap * tx);
    const auto B = overlap_matrix(m_basis[1], m_basis[3], 1.0, gap * ty);
    const float* L = m_coef[std::size_t(channel)].data();
    double sum = 0.0;
    for (const OverlapEntry& a : A)
        for (const OverlapEntry& b : B) sum += a.value * b.value * L[index(a.i, b.i, a.j, b.j)];
    // No overlap (a direction the file does not hold, grazing ones included) is 0, not
    // 0 / cos³θ with cos θ underflowed to 0.
    return sum == 0.0 ? 0.0 : gap * gap / (cos_t * cos_t * cos_t) * sum;
}

std::array<double, 4> LightField::extent_on_s() const noexcept {
    const Interval u = m_basis[0].domain(), v = m_basis[1].domain();
    return {u.lo, v.lo, u.hi, v.hi};
}

std::array<double, 4> LightField::support_on_s(double share_left_out) const {
    if (!(share_left_out >= 0 && share_left_out < 1))
        throw InvalidArgument("share_left_out", "a share in [0, 1)",
                              std::to_string(share_left_out));
    // |L| summed per m and per n, then the narrowest central range on each axis that leaves
    // out at most half the share on each side.
    std::vector<double> mass_m(m_n[0], 0.0), mass_n(m_n[1], 0.0);
    const std::vector<float>& L = m_coef[0];
    const std::size_t block = m_n[2] * m_n[3];
    double total = 0;
    for (std::size_t m = 0; m < m_n[0]; ++m)
        for (std::size_t n = 0; n < m_n[1]; ++n) {
            double s = 0;
            const float* b = L.data() + (m * m_n[1] + n) * block;
            for (std::size_t i = 0; i < block; ++i) s += std::fabs(double(b[i]));
            mass_m[m] += s, mass_n[n] += s, total += s;
        }
    auto range = [&](const std::vector<double>& mass, const UniformBSpline& b) {
        std::size_t lo = 0, hi = mass.size() - 1;
        double left = 0, right = 0;
        const double limit = 0.5 * share_left_out * total;
        while (lo < hi && left + mass[lo] <= limit) left += mass[lo++];
        while (hi > lo && right + mass[hi] <= limit) right += mass[hi--];
        return std::make_pair(b.support(std::ptrdiff_t(lo)).lo, b.support(std::ptrdiff_t(hi)).hi);
    };
    if (!(total > 0)) return extent_on_s();
    const auto u = range(mass_m, m_basis[0]), v = range(mass_n, m_basis[1]);
    return {u.first, v.first, u.second, v.second};
}

}  // namespace nearfield
