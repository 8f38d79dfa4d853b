// The cached sampler of sample_li (light_source.h's comment): the exact per-point
// distribution built at the nodes of a grid over receiver space, kept in a sharded map, and
// mixed bilinearly (the nearest α layer) with the S marginal as the defensive part.
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <mutex>
#include <shared_mutex>
#include <unordered_map>

#include "li_terms.h"
#include "nearfield/light_source.h"

namespace nearfield {

namespace {

// The exact distribution at one node, compacted: the S pairs that receive light and, for the
// S functions they use, the overlaps with the M functions.
struct LiNode {
    Vec3 x;  // the node's point (luminaire frame)
    double alpha = 0, beta = 0, gamma_u = 0, gamma_v = 0;
    double z = 0;                      // Σ W_mn; 0: the node receives no light
    std::vector<std::uint32_t> pairs;  // m·nn + n with W_mn > 0, increasing
    std::vector<double> cdf;           // running Σ W_mn over `pairs`
    // The guide table of `cdf` (Chen & Asau 1974): guide[k] = the first pair whose cdf exceeds
    // guide_level(k), so that a draw starts there and steps forward (O(1) expected) instead
    // of a binary search over thousands of pairs — with the same result.
    std::vector<std::uint32_t> guide;
    std::size_t m_lo = 0, n_lo = 0;  // the first S functions that `first_a`, `first_b` hold
    std::vector<std::uint32_t> first_a, first_b;  // CSR offsets, index m − m_lo (n − n_lo)
    std::vector<OverlapEntry> a, b;

    std::size_t bytes() const noexcept {
        return sizeof(LiNode) + pairs.capacity() * sizeof(std::uint32_t) +
               cdf.capacity() * sizeof(double) + guide.capacity() * sizeof(std::uint32_t) +
               (first_a.capacity() + first_b.capacity()) * sizeof(std::uint32_t) +
               (a.capacity() + b.capacity()) * sizeof(OverlapEntry);
    }
};

// The level of guide entry k of a node with `count` pairs and total z.
double guide_level(const LiNode& node, std::size_t k) noexcept {
    return node.z * double(k) / double(node.pairs.size());
}

// The first pair p whose cdf exceeds `target` (std::upper_bound's answer) through the guide.
std::size_t find_pair(const LiNode& node, double u0, double target) noexcept {
    const std::size_t count = node.pairs.size();
    std::size_t k = std::min(count - 1, std::size_t(u0 * double(count)));
    while (k > 0 && guide_level(node, k) > target) --k;  // rounding of u0·count
    std::size_t p = node.guide[k];
    while (p < count && node.cdf[p] <= target) ++p;
    return p;
}

// The CSR rows lo … hi of `first`/`e` as a compact copy.
void slice(const std::vector<std::size_t>& first, const std::vector<OverlapEntry>& e,
           std::size_t lo, std::size_t hi, std::vector<std::uint32_t>& out_first,
           std::vector<OverlapEntry>& out) {
    out_first.resize(hi - lo + 2);
    const std::size_t base = first[lo];
    for (std::size_t i = lo; i <= hi + 1; ++i) out_first[i - lo] = std::uint32_t(first[i] - base);
    out.assign(e.begin() + std::ptrdiff_t(base), e.begin() + std::ptrdiff_t(first[hi + 1]));
}

void build_node(const LightField& lf, int channel, const LitPairs& lit, Vec3 x, LiNode& node) {
    node.x = x;
    LightSource::Terms t;
    if (!li_terms(lf, channel, x, t, lit)) return;  // dark (z = 0)
    node.alpha = t.alpha;
    node.beta = t.beta;
    node.gamma_u = t.alpha * x.x;
    node.gamma_v = t.alpha * x.y;
    const std::size_t nn = lf.basis(1).count();
    std::size_t m_lo = SIZE_MAX, m_hi = 0, n_lo = SIZE_MAX, n_hi = 0;
    double run = 0;
    for (std::size_t mn = 0; mn < t.w.size(); ++mn) {
        if (!(t.w[mn] > 0)) continue;
        node.pairs.push_back(std::uint32_t(mn));
        node.cdf.push_back(run += t.w[mn]);
        m_lo = std::min(m_lo, mn / nn);
        m_hi = std::max(m_hi, mn / nn);
        n_lo = std::min(n_lo, mn % nn);
        n_hi = std::max(n_hi, mn % nn);
    }
    if (node.pairs.empty() || !(run > 0) || !std::isfinite(run)) return;
    node.m_lo = m_lo;
    node.n_lo = n_lo;
    slice(t.first_a, t.a, m_lo, m_hi, node.first_a, node.a);
    slice(t.first_b, t.b, n_lo, n_hi, node.first_b, node.b);
    node.z = run;
    node.guide.resize(node.pairs.size());
    for (std::size_t k = 0; k < node.guide.size(); ++k)
        node.guide[k] =
            std::uint32_t(std::upper_bound(node.cdf.begin(), node.cdf.end(), guide_level(node, k)) -
                          node.cdf.begin());
}

constexpr int kShards = 64;
// Node indices packed in 64 bits: the α layer in 22, each transverse index in 21 (signed,
// offset by 2^20). A node beyond them receives no light of any file (|αx| > 2^20 cells).
constexpr std::int64_t kLayers = std::int64_t(1) << 22, kHalf = std::int64_t(1) << 20;

// A thread's memo of the nodes it found last, (cache, key) → node, direct-mapped: a node this
// thread has seen is found without the shard's lock (8 shared locks a sample, when the corners were
// eight, were a tenth of its time). Caches are told apart by a serial number, never reused (an
// address may be); a kept node lives as long as its cache, which the calling LightSource holds, so
// an entry that matches is never dangling. Transient nodes (a full cache) are not memoised.
struct MemoEntry {
    std::uint64_t cache = 0, key = 0;
    const LiNode* node = nullptr;
};
constexpr std::size_t kMemo = 4096;  // 96 kB a thread
thread_local std::array<MemoEntry, kMemo> t_memo;
std::atomic<std::uint64_t> g_cache_serial{1};

}  // namespace

class LightSource::Cache {
  public:
    Cache(std::shared_ptr<const LightField> lf, int channel, const LiSamplerSettings& s,
          std::vector<double> pair_mass)
        : m_lf(std::move(lf)),
          m_channel(channel),
          m_settings(s),
          m_pair_mass(std::move(pair_mass)),
          m_lit(lit_pairs(m_pair_mass, m_lf->basis(0).count(), m_lf->basis(1).count())) {
        const UniformBSpline &bu = m_lf->basis(0), &bv = m_lf->basis(1);
        const double hm = std::min(m_lf->basis(2).spacing(), m_lf->basis(3).spacing());
        const double reach = std::max({std::fabs(bu.domain().lo), std::fabs(bu.domain().hi),
                                       std::fabs(bv.domain().lo), std::fabs(bv.domain().hi), hm});
        m_dp = s.cell * hm;
        m_dalpha = s.cell * hm / reach;
    }

    // Nodes built for one call when the cache is full (allocated only then).
    using Spare = std::array<std::unique_ptr<LiNode>, 4>;

    struct Corner {
        const LiNode* node = nullptr;
        double w = 0;
    };

    // The lit corners of x's cell with weights summing to 1: the nearest α layer, bilinear
    // in (αx, αy) there. (Trilinear, with the next layer too, was measured no less noisy —
    // the median relative std within 3% on every file and wall of bench_light_source — at
    // twice the densities: 1.2–2× the time a sample.) `spare` holds nodes built for this
    // call when the cache is full. Returns their count (0: no corner receives light).
    int corners(Vec3 x, Corner out[4], Spare& spare) const noexcept {
        const double alpha = m_lf->rig().gap() / (x.z - m_lf->rig().z_s());
        const double qa = alpha / m_dalpha;
        if (!(qa < double(kLayers - 2))) return 0;  // closer to S than any layer
        // Beyond the first layer: that layer.
        const std::int64_t i0 = std::max<std::int64_t>(1, std::int64_t(std::floor(qa + 0.5)));
        const double qx = alpha * x.x / m_dp, qy = alpha * x.y / m_dp;
        if (!(std::fabs(qx) < double(kHalf - 2)) || !(std::fabs(qy) < double(kHalf - 2))) return 0;
        const std::int64_t j0 = std::int64_t(std::floor(qx)), k0 = std::int64_t(std::floor(qy));
        const double fx = qx - double(j0), fy = qy - double(k0);
        int n = 0;
        double sum = 0;
        for (int c = 0; c < 4; ++c) {
            const int dj = c >> 1, dk = c & 1;
            const double w = (dj ? fx : 1 - fx) * (dk ? fy : 1 - fy);
            if (!(w > 0)) continue;
            const LiNode* node = get(i0, j0 + dj, k0 + dk, spare[std::size_t(c)]);
            if (!node || !(node->z > 0)) continue;
            out[n++] = {node, w};
            sum += w;
        }
        for (int c = 0; c < n; ++c) out[c].w /= sum;
        return n;
    }

    LiCacheStats stats() const noexcept {
        LiCacheStats s;
        for (const Shard& shard : m_shards) {
            std::shared_lock<std::shared_mutex> lock(shard.mutex);
            s.nodes += shard.nodes.size();
            for (const auto& kv : shard.nodes) s.lit_nodes += kv.second->z > 0;
        }
        s.bytes = m_bytes.load();
        s.transient = m_transient.load();
        return s;
    }

    const LightField& light_field() const noexcept { return *m_lf; }

  private:
    struct Shard {
        mutable std::shared_mutex mutex;
        std::unordered_map<std::uint64_t, std::unique_ptr<const LiNode>> nodes;
    };

    Vec3 node_point(std::int64_t i, std::int64_t j, std::int64_t k) const noexcept {
        const double alpha = double(i) * m_dalpha;
        return {double(j) * m_dp / alpha, double(k) * m_dp / alpha,
                m_lf->rig().z_s() + m_lf->rig().gap() / alpha};
    }

    // The node (i, j, k), built on first use. Two threads may build the same node at once;
    // the first to insert it wins and the other's copy is dropped (the same content).
    const LiNode* get(std::int64_t i, std::int64_t j, std::int64_t k,
                      std::unique_ptr<LiNode>& spare) const noexcept {
        const std::uint64_t key =
            std::uint64_t(i) << 42 | std::uint64_t(j + kHalf) << 21 | std::uint64_t(k + kHalf);
        const std::uint64_t hash = key * 0x9E3779B97F4A7C15ull;
        MemoEntry& memo = t_memo[std::size_t(hash >> 40) % kMemo];
        if (memo.cache == m_serial && memo.key == key) return memo.node;
        Shard& shard = m_shards[std::size_t(hash >> 58)];
        {
            std::shared_lock<std::shared_mutex> lock(shard.mutex);
            const auto it = shard.nodes.find(key);
            if (it != shard.nodes.end()) {
                memo = {m_serial, key, it->second.get()};
                return memo.node;
            }
        }
        try {
            auto node = std::make_unique<LiNode>();
            build_node(*m_lf, m_channel, m_lit, node_point(i, j, k), *node);
            const std::size_t bytes = node->bytes() + 3 * sizeof(void*) + sizeof(key);
            if (m_bytes.load(std::memory_order_relaxed) + bytes > m_settings.max_cache_bytes) {
                m_transient.fetch_add(1, std::memory_order_relaxed);
                spare = std::move(node);
                return spare.get();
            }
            std::unique_lock<std::shared_mutex> lock(shard.mutex);
            auto [it, inserted] = shard.nodes.emplace(key, std::move(node));
            if (inserted) m_bytes.fetch_add(bytes, std::memory_order_relaxed);
            memo = {m_serial, key, it->second.get()};
            return memo.node;
        } catch (...) {  // out of memory: the corner is left out (documented as dark)
            return nullptr;
        }
    }

    std::shared_ptr<const LightField> m_lf;
    int m_channel;
    LiSamplerSettings m_settings;
    std::vector<double> m_pair_mass;  // Σ_kl|L_mnkl| per S pair (li_terms skips empty ones)
    LitPairs m_lit;                   // points into m_pair_mass
    double m_dp = 0, m_dalpha = 0;
    std::uint64_t m_serial = g_cache_serial.fetch_add(1);  // this cache's name in t_memo
    mutable std::array<Shard, kShards> m_shards;
    mutable std::atomic<std::size_t> m_bytes{0}, m_transient{0};
};

std::shared_ptr<LightSource::Cache> make_li_cache(std::shared_ptr<const LightField> lf, int channel,
                                                  const LiSamplerSettings& s,
                                                  std::vector<double> pair_mass) {
    return std::make_shared<LightSource::Cache>(std::move(lf), channel, s, std::move(pair_mass));
}

LiCacheStats LightSource::cache_stats() const noexcept {
    return m_cache ? m_cache->stats() : LiCacheStats{};
}

namespace {

// p_A(y) of the node's distribution: Σ|L|ΦΦΦΦ along y → x_node, over Z.
double node_density(const LightField& lf, int channel, const LiNode& node, Vec3 y) noexcept {
    const Ray r{y, node.x - y};
    double coords[4], g = 0;
    if (!lf.crossing(r, coords, g)) return 0.0;
    return lf.mixture_radiance(r, channel) * g / node.z;
}

// (u, v) on S from the node's distribution: the pair by W / Z, the term by |L|·A·B, then
// each coordinate by inverting the CDF of its overlap product.
void sample_node(const LightField& lf, int channel, const LiNode& node, double u0, double u1,
                 double& us, double& vs) noexcept {
    const double target = u0 * node.z;
    std::size_t p = find_pair(node, u0, target);
    if (p >= node.pairs.size()) p = node.pairs.size() - 1;
    const double below = p ? node.cdf[p - 1] : 0.0;
    const std::size_t nn = lf.basis(1).count(), nk = lf.basis(2).count(), nl = lf.basis(3).count();
    const std::size_t m = node.pairs[p] / nn, n = node.pairs[p] % nn;
    const std::size_t am = m - node.m_lo, bn = n - node.n_lo;
    const float* row0 = lf.coefficient_data(channel) + (m * nn + n) * nk * nl;
    const OverlapEntry* a = node.a.data() + node.first_a[am];
    const OverlapEntry* b = node.b.data() + node.first_b[bn];
    const TermPick pick =
        pick_term(row0, nl, a, node.first_a[am + 1] - node.first_a[am], b,
                  node.first_b[bn + 1] - node.first_b[bn], std::max(0.0, target - below));
    us = sample_bspline_product(lf.basis(0), std::ptrdiff_t(m), &lf.basis(2), a[pick.ia].j,
                                node.beta, node.gamma_u, pick.frac);
    vs = sample_bspline_product(lf.basis(1), std::ptrdiff_t(n), &lf.basis(3), b[pick.ib].j,
                                node.beta, node.gamma_v, u1);
}

}  // namespace

void LightSource::sample_marginal(const double u[2], double& us, double& vs) const noexcept {
    const double target = unit_interval(u[0]);
    std::size_t mn =
        std::size_t(std::upper_bound(m_marginal_cdf.begin(), m_marginal_cdf.end(), target) -
                    m_marginal_cdf.begin());
    while (mn > 0 && (mn >= m_marginal_s.size() || !(m_marginal_s[mn] > 0))) --mn;
    const double below = mn ? m_marginal_cdf[mn - 1] : 0.0;
    const double frac = m_marginal_s[mn] > 0
                            ? std::min(std::max((target - below) / m_marginal_s[mn], 0.0), 1.0)
                            : 0.5;
    const std::size_t nn = m_lf->basis(1).count();
    us =
        sample_bspline_product(m_lf->basis(0), std::ptrdiff_t(mn / nn), nullptr, 0, 0.0, 0.0, frac);
    vs = sample_bspline_product(m_lf->basis(1), std::ptrdiff_t(mn % nn), nullptr, 0, 0.0, 0.0,
                                unit_interval(u[1]));
}

namespace {

// The mixture's density at y (1/m² of S) for x's corners and the marginal's density there.
double mixture_density(const LightField& lf, int channel, const LightSource::Cache::Corner* c,
                       int n, Vec3 y, double defensive, double marginal) noexcept {
    if (n == 0) return marginal;
    double p = 0;
    for (int i = 0; i < n; ++i) p += c[i].w * node_density(lf, channel, *c[i].node, y);
    return (1 - defensive) * p + defensive * marginal;
}

}  // namespace

LiSample LightSource::sample_li_cached(Vec3 x, const double u_in[2]) const noexcept {
    const double gap = x.z - m_lf->rig().z_s();
    if (!std::isfinite(x.x) || !std::isfinite(x.y) || !std::isfinite(x.z) || !(gap >= kMinGap_m))
        return {};
    Cache::Corner c[4];
    Cache::Spare spare;
    const int n = m_cache->corners(x, c, spare);
    double u0 = unit_interval(u_in[0]);
    const double eps = m_li.defensive;
    double us = 0, vs = 0;
    // One uniform chooses the part (defensive or a corner) and, rescaled, the rest.
    if (n == 0 || u0 < eps) {
        const double u[2] = {n == 0 ? u0 : u0 / eps, u_in[1]};
        sample_marginal(u, us, vs);
    } else {
        u0 = (u0 - eps) / (1 - eps);
        int i = 0;
        while (i + 1 < n && u0 >= c[i].w) u0 -= c[i++].w;
        u0 = unit_interval(u0 / c[i].w);
        sample_node(*m_lf, m_channel, *c[i].node, u0, unit_interval(u_in[1]), us, vs);
    }
    const Vec3 y{us, vs, m_lf->rig().z_s()};
    const double radiance = m_lf->radiance({y, x - y}, m_channel);
    // No corner lit and no light along the drawn ray: no sample (the estimate is 0 either
    // way), so that a renderer traces no shadow ray where the file sends nothing.
    if (n == 0 && radiance == 0) return {};
    const double pa = mixture_density(*m_lf, m_channel, c, n, y, eps, pdf_pos_lum(us, vs));
    return finish_li(x, y, pa, radiance);
}

double LightSource::pdf_li_cached(Vec3 x, Vec3 wi) const noexcept {
    const double zs = m_lf->rig().z_s(), gap = x.z - zs;
    if (!std::isfinite(x.x) || !std::isfinite(x.y) || !(gap >= kMinGap_m)) return 0.0;
    const Vec3 y = x + ((zs - x.z) / wi.z) * wi;
    Cache::Corner c[4];
    Cache::Spare spare;
    const int n = m_cache->corners(x, c, spare);
    const double pa =
        mixture_density(*m_lf, m_channel, c, n, y, m_li.defensive, pdf_pos_lum(y.x, y.y));
    const double r = length(y - x), cos_y = gap / r;
    return pa > 0 && cos_y > 0 && std::isfinite(pa) ? pa * r * r / cos_y : 0.0;
}

}  // namespace nearfield
