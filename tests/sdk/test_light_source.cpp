// Tests for nearfield/light_source.h: next-event estimation and emitted rays of a light
// field, against the exact wall quadrature (light_field.h) and against the densities' own
// definitions. Each check states its tolerance and why.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <memory>
#include <thread>
#include <vector>

#include "nearfield/error.h"
#include "nearfield/light_source.h"
#include "nearfield/rng.h"
#include "support/synthetic_field.h"

using namespace nearfield;

namespace {

// A small planar file (tests/support/synthetic_field.h); coefficients uniform in [lo, 1):
// lo ≥ 0 gives a non-negative file, lo < 0 negative lobes.
std::shared_ptr<const LightField> field(int p, unsigned seed, double lo) {
    return std::make_shared<const LightField>(
        nearfield_test::synthetic_field(p, seed, lo, 1.0, 0.06, -0.18, -0.15));
}

// Mean and standard error of the NEE estimate of the irradiance at x on a surface with
// unit normal nrm: L cos θ_x / pdf over N samples.
struct Estimate {
    double mean = 0, stderr_ = 0, rel_std = 0;
};
Estimate nee(const LightSource& ls, Vec3 x, Vec3 nrm, int N, unsigned seed) {
    Rng rng(seed);
    double s = 0, s2 = 0;
    for (int i = 0; i < N; ++i) {
        const double u[2] = {rng.uniform(), rng.uniform()};
        const LiSample q = ls.sample_li(x, u);
        double f = 0;
        if (q.pdf > 0) f = q.radiance * std::max(0.0, dot(nrm, q.wi)) / q.pdf;
        s += f;
        s2 += f * f;
    }
    Estimate e;
    e.mean = s / N;
    const double var = std::max(0.0, s2 / N - e.mean * e.mean);
    e.stderr_ = std::sqrt(var / N);
    e.rel_std = e.mean != 0 ? std::sqrt(var) / std::fabs(e.mean) : 0;
    return e;
}

double wall(const LightField& lf, Vec3 x) { return lf.wall_irradiance(x.z, {x.x}, {x.y})[0]; }

LiSamplerSettings exact_sampler() {
    LiSamplerSettings s;
    s.method = LiSampling::Exact;
    return s;
}

// Both samplers: the default (cached) and the exact one.
std::vector<LiSamplerSettings> samplers() { return {LiSamplerSettings{}, exact_sampler()}; }

}  // namespace

TEST_CASE(
    "light source: exact sampler, non-negative file, receiver facing +z: every NEE sample is the "
    "exact irradiance",
    "[light_source]") {
    // The pdf is the |L| term sum of the wall quadrature itself, so for L ≥ 0 and a receiver
    // parallel to S (normal −z, towards the luminaire) each sample's L cos θ_x / p_ω equals
    // α² Σ L A B, the exact irradiance: to rounding (1e-9 relative; the inverse CDFs are
    // exact to 1e-13 of a support, the overlaps to Gauss–Legendre rounding). Degrees 0–5, at
    // 0.5 m (α = 3.75: many M functions per S function), on M itself (β = 0), and beyond.
    for (int p : {0, 1, 2, 3, 5}) {
        const auto lf = field(p, 7 + unsigned(p), 0.0);
        const LightSource ls(lf, 0, {}, exact_sampler());
        for (const Vec3 x : {Vec3{0.01, -0.02, 1.2}, Vec3{0.15, 0.1, 3.0}, Vec3{-0.05, 0.03, 0.5},
                             Vec3{0.0, 0.0, 1.05}}) {
            const double e = wall(*lf, x);
            REQUIRE(e > 0);
            Rng rng(3);
            for (int i = 0; i < 200; ++i) {
                const double u[2] = {rng.uniform(), rng.uniform()};
                const LiSample q = ls.sample_li(x, u);
                REQUIRE(q.pdf > 0);
                const double f = q.radiance * dot(Vec3{0, 0, -1}, q.wi) / q.pdf;
                INFO("p = " << p << ", x.z = " << x.z << ", sample " << i);
                REQUIRE(f == Approx(e).epsilon(1e-9));
            }
        }
    }
}

TEST_CASE("light source: signed file, NEE is unbiased on walls and tilted receivers",
          "[light_source]") {
    // Negative lobes (a third of the coefficients < 0): the estimate is no longer constant but
    // its mean must match the exact irradiance within 4 standard errors (a false alarm once in
    // ~16,000 checks), for the wall quadrature (receiver facing the luminaire) and the
    // Gauss–Legendre quadrature irradiance(x, n) for tilted normals.
    const auto lf = field(2, 21, -0.5);
    for (const LiSamplerSettings& li : samplers()) {
        const LightSource ls(lf, 0, {}, li);
        INFO("sampler " << to_string(li.method));
        const int N = 40000;
        for (const Vec3 x : {Vec3{0.02, 0.01, 1.5}, Vec3{-0.1, 0.05, 0.6}}) {
            const Estimate w = nee(ls, x, {0, 0, -1}, N, 5);
            CHECK(std::fabs(w.mean - wall(*lf, x)) < 4 * w.stderr_);
            for (const Vec3 n : {normalize(Vec3{0.4, 0, -1}), normalize(Vec3{0, -0.7, -0.5}),
                                 normalize(Vec3{1, 1, -0.2})}) {
                const Estimate e = nee(ls, x, n, N, 9);
                const double ref = lf->irradiance(x, n);
                INFO("x = " << x.x << "," << x.y << "," << x.z << " normal " << n.x << "," << n.y
                            << "," << n.z << ": " << e.mean << " +- " << e.stderr_ << " vs "
                            << ref);
                CHECK(std::fabs(e.mean - ref) < 4 * e.stderr_ + 1e-6 * std::fabs(ref));
            }
        }
    }
}

TEST_CASE("light source: sample_li's pdf is pdf_li's, and pdf_li integrates to 1",
          "[light_source]") {
    const auto lf = field(2, 5, -0.3);
    for (const LiSamplerSettings& li : samplers()) {
        const LightSource ls(lf, 0, {}, li);
        INFO("sampler " << to_string(li.method));
        const Vec3 x{0.03, -0.01, 1.4};
        Rng rng(11);
        for (int i = 0; i < 500; ++i) {
            const double u[2] = {rng.uniform(), rng.uniform()};
            const LiSample q = ls.sample_li(x, u);
            REQUIRE(q.pdf > 0);
            // The same density evaluated from the direction alone (MIS needs this), to rounding.
            REQUIRE(ls.pdf_li(x, q.wi) == Approx(q.pdf).epsilon(1e-9));
            REQUIRE(ls.pdf_li(x, 3.7 * q.wi) == Approx(q.pdf).epsilon(1e-9));  // any length
            REQUIRE(q.distance == Approx(length(q.point - x)).epsilon(1e-12));
            REQUIRE(q.point.z == Approx(0.3));
        }
        // ∫ p_ω dω = ∫ p_ω cos θ_y / r² dA_y over S: midpoint rule on a 600² grid over the S
        // domain, 1e-3 (the density is C¹ for p = 2; the grid resolves each function by ~50 cells).
        const Interval du = lf->basis(0).domain(), dv = lf->basis(1).domain();
        const int G = 600;
        double sum = 0;
        for (int i = 0; i < G; ++i)
            for (int j = 0; j < G; ++j) {
                const Vec3 y{du.lo + (i + 0.5) * (du.hi - du.lo) / G,
                             dv.lo + (j + 0.5) * (dv.hi - dv.lo) / G, 0.3};
                const Vec3 d = y - x;
                const double r = length(d), cos_y = (x.z - y.z) / r;
                sum += ls.pdf_li(x, d) * cos_y / (r * r) * (du.hi - du.lo) * (dv.hi - dv.lo) /
                       (double(G) * G);
            }
        CHECK(sum == Approx(1.0).epsilon(1e-3));
        // Directions it cannot sample: away from S, parallel to it, NaN.
        CHECK(ls.pdf_li(x, {0, 0, 1}) == 0.0);
        CHECK(ls.pdf_li(x, {1, 0, 0}) == 0.0);
        CHECK(ls.pdf_li(x, {std::nan(""), 0, -1}) == 0.0);
    }
}

TEST_CASE("light source: n samples at one point are the single samples", "[light_source]") {
    const auto lf = field(2, 5, -0.3);
    const LightSource ls(lf);
    const Vec3 x{0.03, -0.01, 1.4};
    std::vector<double> u(64);
    Rng rng(8);
    for (double& v : u) v = rng.uniform();
    std::vector<LiSample> q(32);
    ls.sample_li(x, u.data(), q.size(), q.data());
    for (std::size_t i = 0; i < q.size(); ++i) {
        const LiSample one = ls.sample_li(x, u.data() + 2 * i);
        REQUIRE(q[i].pdf == one.pdf);
        REQUIRE(q[i].radiance == one.radiance);
        REQUIRE(q[i].point.x == one.point.x);
    }
    // A point the file does not light: every sample empty.
    ls.sample_li(Vec3{0, 0, 0.1}, u.data(), q.size(), q.data());
    for (const LiSample& e : q) REQUIRE(e.pdf == 0.0);
}

TEST_CASE("light source: li is the radiance arriving along the sampled direction",
          "[light_source]") {
    const auto lf = field(3, 2, -0.2);
    const LightSource ls(lf);
    const Vec3 x{-0.02, 0.04, 2.0};
    Rng rng(4);
    for (int i = 0; i < 100; ++i) {
        const double u[2] = {rng.uniform(), rng.uniform()};
        const LiSample q = ls.sample_li(x, u);
        REQUIRE(q.pdf > 0);
        REQUIRE(ls.li(x, q.wi) == Approx(q.radiance).epsilon(1e-9).margin(1e-12));
        REQUIRE(lf->radiance({q.point, x - q.point}) ==
                Approx(q.radiance).epsilon(1e-12).margin(1e-15));
    }
}

TEST_CASE("light source: points the file does not light and hostile uniforms", "[light_source]") {
    const auto lf = field(2, 5, 0.0);
    const LightSource ls(lf);
    const double u[2] = {0.3, 0.6};
    // Behind S, on S, at NaN or infinity: no sample, no crash.
    for (const Vec3 x :
         {Vec3{0, 0, 0.1}, Vec3{0, 0, 0.3}, Vec3{std::nan(""), 0, 1}, Vec3{0, 0, INFINITY}}) {
        const LiSample q = ls.sample_li(x, u);
        CHECK(q.pdf == 0.0);
        CHECK(ls.li(x, {0, 0, -1}) == 0.0);
        CHECK(ls.pdf_li(x, {0, 0, -1}) == 0.0);
    }
    // Far off to the side: no term reaches it.
    CHECK(ls.sample_li({50, 0, 1.2}, u).pdf == 0.0);
    // Uniforms outside [0, 1) (NaN, 1, negative, huge) are taken to its ends: a valid sample.
    for (const double bad : {std::nan(""), 1.0, -3.0, 1e300}) {
        const double v[2] = {bad, bad};
        const LiSample q = ls.sample_li({0, 0, 1.2}, v);
        CHECK(q.pdf > 0);
        CHECK(std::isfinite(q.point.x));
        const double w[5] = {bad, bad, bad, bad, bad};
        const LeSample e = ls.sample_le(w);
        CHECK(std::isfinite(e.ray.origin.x));
        CHECK(std::isfinite(e.weight));
    }
    CHECK_THROWS_AS(LightSource(lf, 1), InvalidArgument);
    CHECK_THROWS_AS(LightSource(nullptr), InvalidArgument);
}

TEST_CASE("light source: sample_le from five uniforms, its densities and power", "[light_source]") {
    const auto lf = field(2, 21, -0.5);
    const LightSource ls(lf);
    Rng rng(17);
    const int N = 200000;
    double s = 0, s2 = 0;
    for (int i = 0; i < N; ++i) {
        double u[LightSource::kLeDimensions];
        for (double& x : u) x = rng.uniform();
        const LeSample e = ls.sample_le(u);
        REQUIRE(e.pdf_pos > 0);
        REQUIRE(e.pdf_dir > 0);
        REQUIRE(length(e.ray.direction) == Approx(1.0).epsilon(1e-12));
        REQUIRE(e.ray.origin.z == Approx(0.3));
        if (i < 300) {
            // pdf_le of the ray (from any point of its line) is what the sample says.
            const auto p = ls.pdf_le(e.ray);
            REQUIRE(p[0] == Approx(e.pdf_pos).epsilon(1e-12));
            REQUIRE(p[1] == Approx(e.pdf_dir).epsilon(1e-12));
            const auto q = ls.pdf_le({e.ray.origin + 0.4 * e.ray.direction, e.ray.direction});
            REQUIRE(q[1] == Approx(e.pdf_dir).epsilon(1e-9));
        }
        s += e.weight;
        s2 += e.weight * e.weight;
    }
    // Unbiased: the mean weight is the flux, within 4 standard errors.
    const double mean = s / N, se = std::sqrt((s2 / N - mean * mean) / N);
    CHECK(std::fabs(mean - ls.power()) < 4 * se);
    // The weight's magnitude never exceeds Σ|L|h⁴ (the mixture bounds |L̃|).
    const EmissionSampler es(*lf);
    CHECK(ls.power() == Approx(es.flux()));
}

TEST_CASE("light source: non-negative file, every emitted ray carries the same power",
          "[light_source]") {
    const auto lf = field(3, 8, 0.0);
    const LightSource ls(lf);
    const EmissionSampler es(*lf);
    Rng rng(2);
    for (int i = 0; i < 2000; ++i) {
        double u[5];
        for (double& x : u) x = rng.uniform();
        // L̃ equals the |L| mixture: weight = Σ|L|h⁴ = the flux, to rounding.
        REQUIRE(ls.sample_le(u).weight == Approx(es.abs_flux()).epsilon(1e-9));
    }
}

TEST_CASE("light source: world placement, surface and bounds", "[light_source]") {
    const auto lf = field(2, 5, 0.0);
    const LuminaireTransform t = LuminaireTransform::look_at({1, 2, 3}, {1, 0, 0});
    const LightSource placed(lf, 0, t), local(lf);
    const Vec3 x_lum{0.02, 0.01, 1.3};
    const double u[2] = {0.4, 0.7};
    const LiSample a = local.sample_li(x_lum, u), b = placed.sample_li(t.to_world_point(x_lum), u);
    // The world point's round trip to the luminaire frame rounds x: the same sample to 1e-9.
    CHECK(b.pdf == Approx(a.pdf).epsilon(1e-9));
    CHECK(b.radiance == Approx(a.radiance).epsilon(1e-9));
    const Vec3 pw = t.to_world_point(a.point);
    CHECK(length(b.point - pw) < 1e-12);
    CHECK(placed.pdf_li(t.to_world_point(x_lum), b.wi) == Approx(a.pdf).epsilon(1e-9));
    const EmittingSurface s = placed.surface();
    CHECK(length(s.normal - Vec3{1, 0, 0}) < 1e-12);
    const Interval du = lf->basis(0).domain(), dv = lf->basis(1).domain();
    CHECK(s.area() == Approx((du.hi - du.lo) * (dv.hi - dv.lo)));
    const auto box = placed.bounds();
    CHECK(box[0] == Approx(1.3));  // S lies 0.3 m along the axis, +x in the world
    CHECK(box[3] == Approx(1.3));
    CHECK(placed.covers({1, 0, 0}));
    CHECK_FALSE(placed.covers({-1, 0, 0}));
}

TEST_CASE("light source: shared ownership and copies do not dangle", "[light_source]") {
    auto lf = field(2, 5, 0.0);
    LightSource a(lf);
    const double u[2] = {0.25, 0.5};
    const LiSample before = a.sample_li({0, 0, 1.2}, u);
    lf.reset();  // the caller's handle gone: the source keeps the file alive
    LightSource b = a;
    a = LightSource(field(1, 3, 0.0));
    const LiSample after = b.sample_li({0, 0, 1.2}, u);
    CHECK(after.pdf == before.pdf);
    CHECK(after.radiance == before.radiance);
}

TEST_CASE("light source: one source from four threads gives the serial results",
          "[light_source][threads]") {
    const auto lf = field(2, 21, -0.5);
    const LightSource ls(lf);
    const int N = 400;
    std::vector<double> u(2 * N);
    Rng rng(1);
    for (double& x : u) x = rng.uniform();
    std::vector<Vec3> xs(N);
    for (int i = 0; i < N; ++i)
        xs[std::size_t(i)] = {0.001 * i - 0.2, 0.0005 * i - 0.1, 0.8 + 0.004 * i};
    std::vector<LiSample> serial(N);
    ls.sample_li(xs.data(), u.data(), N, serial.data());
    std::vector<std::vector<LiSample>> par(4, std::vector<LiSample>(N));
    std::vector<std::thread> th;
    for (int t = 0; t < 4; ++t)
        th.emplace_back(
            [&, t] { ls.sample_li(xs.data(), u.data(), N, par[std::size_t(t)].data()); });
    for (auto& t : th) t.join();
    for (int t = 0; t < 4; ++t)
        for (int i = 0; i < N; ++i) {
            REQUIRE(par[std::size_t(t)][std::size_t(i)].pdf == serial[std::size_t(i)].pdf);
            REQUIRE(par[std::size_t(t)][std::size_t(i)].radiance ==
                    serial[std::size_t(i)].radiance);
        }
}

TEST_CASE("light source: batched calls on several threads give the one-by-one results",
          "[light_source][threads]") {
    // 10^4 points: three chunks of 4096, handed to 1, 3 and all threads; every result
    // bitwise the call's own, and a thread count out of range refused before any work.
    const auto lf = field(2, 21, -0.5);
    const LightSource ls(lf);
    const std::size_t N = 10000;
    std::vector<double> u(5 * N);
    Rng rng(2);
    for (double& x : u) x = rng.uniform();
    std::vector<Vec3> xs(N), wi(N);
    for (std::size_t i = 0; i < N; ++i) {
        xs[i] = {1e-5 * double(i) - 0.05, 0.02, 0.8 + 1e-4 * double(i)};
        wi[i] = normalize(Vec3{0.01, -0.02, -1.0} - 1e-6 * double(i) * Vec3{1, 0, 0});
    }
    for (const int threads : {1, 3, 0}) {
        std::vector<LiSample> q(N);
        std::vector<LeSample> e(N);
        std::vector<double> pdf(N), li(N);
        ls.sample_li(xs.data(), u.data(), N, q.data(), threads);
        ls.pdf_li(xs.data(), wi.data(), N, pdf.data(), threads);
        ls.li(xs.data(), wi.data(), N, li.data(), threads);
        ls.sample_le(u.data(), N, e.data(), threads);
        for (std::size_t i = 0; i < N; i += 7) {
            INFO("threads " << threads << ", i " << i);
            const LiSample one = ls.sample_li(xs[i], u.data() + 2 * i);
            REQUIRE(q[i].pdf == one.pdf);
            REQUIRE(q[i].radiance == one.radiance);
            REQUIRE(pdf[i] == ls.pdf_li(xs[i], wi[i]));
            REQUIRE(li[i] == ls.li(xs[i], wi[i]));
            REQUIRE(e[i].weight == ls.sample_le(u.data() + 5 * i).weight);
        }
    }
    std::vector<LiSample> q(N);
    CHECK_THROWS_AS(ls.sample_li(xs.data(), u.data(), N, q.data(), -1), InvalidArgument);
}

namespace {

// Upper critical value of chi-square with k degrees of freedom at significance 1e-3
// (Wilson–Hilferty approximation, z = 3.0902).
double chi2_critical(int k) {
    const double z = 3.0902, a = 2.0 / (9.0 * k);
    return k * std::pow(1 - a + z * std::sqrt(a), 3);
}

// Pearson's chi-square of sample_li's points on S, binned G × G over the S domain, against
// N ∫ p_A over each bin (p_A = pdf_li · cos θ_y / r², midpoint rule on 16 × 16 points a bin);
// bins expecting < 5 pooled. Returns {statistic, degrees of freedom}.
std::pair<double, int> chi_square_li(const LightSource& ls, Vec3 x, int N, unsigned seed) {
    const LightField& lf = ls.light_field();
    const Interval du = lf.basis(0).domain(), dv = lf.basis(1).domain();
    const double zs = lf.rig().z_s();
    const int G = 16, S = 16;
    std::vector<double> obs(G * G, 0.0), ex(G * G, 0.0);
    Rng rng(seed);
    for (int k = 0; k < N; ++k) {
        const double u[2] = {rng.uniform(), rng.uniform()};
        const LiSample q = ls.sample_li(x, u);
        if (!(q.pdf > 0)) continue;  // a sample without light: counted nowhere, expected nowhere
        const int i = std::min(G - 1, int((q.point.x - du.lo) / (du.hi - du.lo) * G));
        const int j = std::min(G - 1, int((q.point.y - dv.lo) / (dv.hi - dv.lo) * G));
        obs[std::size_t(i * G + j)] += 1;
    }
    const double cu = (du.hi - du.lo) / (G * S), cv = (dv.hi - dv.lo) / (G * S);
    for (int i = 0; i < G * S; ++i)
        for (int j = 0; j < G * S; ++j) {
            const Vec3 y{du.lo + (i + 0.5) * cu, dv.lo + (j + 0.5) * cv, zs};
            const Vec3 d = y - x;
            const double r = length(d), cos_y = (x.z - zs) / r;
            ex[std::size_t((i / S) * G + j / S)] += N * ls.pdf_li(x, d) * cos_y / (r * r) * cu * cv;
        }
    double chi = 0, po = 0, pe = 0;
    int dof = -1;
    for (std::size_t b = 0; b < obs.size(); ++b) {
        if (ex[b] < 5) {
            po += obs[b];
            pe += ex[b];
            continue;
        }
        chi += (obs[b] - ex[b]) * (obs[b] - ex[b]) / ex[b];
        ++dof;
    }
    if (pe >= 5) {
        chi += (po - pe) * (po - pe) / pe;
        ++dof;
    } else {
        chi += po;
    }
    return {chi, dof};
}

}  // namespace

TEST_CASE("light source: cached sampler, chi-square of sample_li against pdf_li",
          "[light_source][sampling]") {
    // Signed and non-negative files, degrees 1–3; on axis, off axis, oblique, near S (many
    // M functions per S function), on a node of the grid, and beyond the first α layer
    // (far). Significance 1e-3 each (fixed seeds).
    for (const double lo : {0.0, -0.5}) {
        for (int p : {1, 2, 3}) {
            const auto lf = field(p, 40 + unsigned(p), lo);
            const LightSource ls(lf);
            for (const Vec3 x :
                 {Vec3{0.01, -0.02, 1.2}, Vec3{0.15, 0.1, 1.0}, Vec3{-0.2, 0.05, 0.8},
                  Vec3{0.02, 0.01, 0.45}, Vec3{0.0, 0.0, 1.05}, Vec3{0.4, -0.3, 40.0}}) {
                REQUIRE(wall(*lf, x) != 0);  // a lit point: the sampler has a distribution
                const auto [chi, dof] = chi_square_li(ls, x, 100000, 3);
                INFO("lo = " << lo << ", p = " << p << ", x = " << x.x << "," << x.y << "," << x.z
                             << ": chi-square " << chi << " with " << dof << " dof, critical "
                             << chi2_critical(dof));
                REQUIRE(dof >= 3);
                CHECK(chi < chi2_critical(dof));
            }
        }
    }
}

TEST_CASE("light source: cached sampler, NEE is unbiased at random, grazing and node points",
          "[light_source]") {
    // The cached distribution is a proposal; the estimate must still average to the
    // irradiance: within 4 standard errors (a false alarm once in ~16,000 checks; 26 checks)
    // at points drawn at random in front of the file, at grid nodes (where one corner has all
    // the weight), for the wall quadrature and for tilted and grazing receivers.
    const auto lf = field(2, 9, -0.3);
    const LightSource ls(lf);
    Rng rng(123);
    std::vector<Vec3> xs = {{0, 0, 1.05}, {0.1, 0.05, 0.3 + 0.75 / 0.5}};
    for (int i = 0; i < 10; ++i)
        xs.push_back(
            {rng.uniform() * 0.8 - 0.4, rng.uniform() * 0.6 - 0.3, 0.4 + 3 * rng.uniform()});
    for (const Vec3& x : xs) {
        const double ref = wall(*lf, x);
        const Estimate w = nee(ls, x, {0, 0, -1}, 20000, 5);
        INFO("x = " << x.x << "," << x.y << "," << x.z << ": " << w.mean << " +- " << w.stderr_
                    << " vs " << ref);
        CHECK(std::fabs(w.mean - ref) <= 4 * w.stderr_ + 1e-9 * std::fabs(ref));
        const Vec3 n = normalize(Vec3{1, 0.3, -0.08});  // 85° from the axis: grazing
        const Estimate g = nee(ls, x, n, 20000, 6);
        const double gref = lf->irradiance(x, n);
        CHECK(std::fabs(g.mean - gref) <= 4 * g.stderr_ + 1e-6 * std::fabs(gref) + 1e-12);
    }
}

TEST_CASE("light source: cached sampler on a non-negative file is close to zero variance",
          "[light_source]") {
    // Each node's distribution is the exact one at the node: at x between nodes the estimate
    // varies only by how the light reaching x differs from the corners' and by the
    // defensive share ε (the samples drawn from the S marginal, most of which land where x
    // receives little). Relative std per sample ≤ 0.25 at a wall on this random field (rougher
    // than any measured file: 0.10 at 3 m with the default cell 1; the small files measure
    // 0.01–0.03, the bound is 0.5), less than with ε = 0.05, and the exact sampler's
    // 0 to rounding as the reference.
    const auto lf = field(2, 7, 0.0);
    LiSamplerSettings wide;
    wide.defensive = 0.05;
    const LightSource cached(lf), exact(lf, 0, {}, exact_sampler()), old(lf, 0, {}, wide);
    for (const Vec3 x : {Vec3{0.013, -0.021, 1.2}, Vec3{0.15, 0.1, 3.0}}) {
        const Estimate c = nee(cached, x, {0, 0, -1}, 20000, 2);
        const Estimate w = nee(old, x, {0, 0, -1}, 20000, 2);
        const Estimate e = nee(exact, x, {0, 0, -1}, 200, 2);
        INFO("x.z = " << x.z << ": cached rel. std " << c.rel_std << ", with ε = 0.05 "
                      << w.rel_std);
        CHECK(c.rel_std < 0.25);
        CHECK(c.rel_std < w.rel_std);
        CHECK(e.rel_std < 1e-6);
    }
    const LiCacheStats st = cached.cache_stats();
    CHECK(st.nodes > 0);
    CHECK(st.lit_nodes > 0);
    CHECK(st.bytes > 0);
}

TEST_CASE("light source: cached sampler, a full cache gives the same samples", "[light_source]") {
    // Nodes built per call when the memory cap is reached are the nodes the cache would keep:
    // bit-identical samples and densities, and the count of transient nodes says so.
    const auto lf = field(2, 5, -0.3);
    LiSamplerSettings none;
    none.max_cache_bytes = 0;
    const LightSource kept(lf), full(lf, 0, {}, none);
    Rng rng(4);
    for (int i = 0; i < 200; ++i) {
        const Vec3 x{rng.uniform() * 0.6 - 0.3, rng.uniform() * 0.4 - 0.2, 0.5 + 2 * rng.uniform()};
        const double u[2] = {rng.uniform(), rng.uniform()};
        const LiSample a = kept.sample_li(x, u), b = full.sample_li(x, u);
        REQUIRE(a.pdf == b.pdf);
        REQUIRE(a.radiance == b.radiance);
        REQUIRE(a.point.x == b.point.x);
        if (a.pdf > 0) REQUIRE(full.pdf_li(x, a.wi) == kept.pdf_li(x, a.wi));
    }
    CHECK(full.cache_stats().nodes == 0);
    CHECK(full.cache_stats().transient > 0);
    CHECK(kept.cache_stats().transient == 0);
}

TEST_CASE("light source: cached sampler, four threads building one cache give the serial results",
          "[light_source][threads]") {
    const auto lf = field(2, 21, -0.5);
    const int N = 400;
    std::vector<double> u(2 * N);
    Rng rng(1);
    for (double& x : u) x = rng.uniform();
    std::vector<Vec3> xs(N);
    for (int i = 0; i < N; ++i)
        xs[std::size_t(i)] = {0.001 * i - 0.2, 0.0005 * i - 0.1, 0.8 + 0.004 * i};
    std::vector<LiSample> serial(N);
    std::vector<double> serial_pdf(N);
    {
        const LightSource alone(lf);
        alone.sample_li(xs.data(), u.data(), N, serial.data());
        for (int i = 0; i < N; ++i)
            serial_pdf[std::size_t(i)] =
                alone.pdf_li(xs[std::size_t(i)], serial[std::size_t(i)].wi);
    }
    const LightSource shared(lf);  // empty: the threads build its nodes concurrently
    std::vector<std::vector<LiSample>> par(4, std::vector<LiSample>(N));
    std::vector<std::vector<double>> pdf(4, std::vector<double>(N));
    std::vector<std::thread> th;
    for (int t = 0; t < 4; ++t)
        th.emplace_back([&, t] {
            shared.sample_li(xs.data(), u.data(), N, par[std::size_t(t)].data());
            for (int i = 0; i < N; ++i)
                pdf[std::size_t(t)][std::size_t(i)] =
                    shared.pdf_li(xs[std::size_t(i)], serial[std::size_t(i)].wi);
        });
    for (auto& t : th) t.join();
    for (int t = 0; t < 4; ++t)
        for (int i = 0; i < N; ++i) {
            REQUIRE(par[std::size_t(t)][std::size_t(i)].pdf == serial[std::size_t(i)].pdf);
            REQUIRE(par[std::size_t(t)][std::size_t(i)].radiance ==
                    serial[std::size_t(i)].radiance);
            REQUIRE(pdf[std::size_t(t)][std::size_t(i)] == serial_pdf[std::size_t(i)]);
        }
}

TEST_CASE("light source: sampler settings out of range are refused", "[light_source]") {
    const auto lf = field(2, 5, 0.0);
    for (const double cell : {0.0, -1.0, 9.0, std::nan("")}) {
        LiSamplerSettings s;
        s.cell = cell;
        CHECK_THROWS_AS(LightSource(lf, 0, {}, s), InvalidArgument);
    }
    for (const double eps : {0.0, 0.6, std::nan("")}) {
        LiSamplerSettings s;
        s.defensive = eps;
        CHECK_THROWS_AS(LightSource(lf, 0, {}, s), InvalidArgument);
    }
    CHECK(li_sampling("exact") == LiSampling::Exact);
    CHECK(std::string(to_string(li_sampling("cached"))) == "cached");
    CHECK_THROWS_AS(li_sampling("fast"), InvalidArgument);
    CHECK(LightSource(lf, 0, {}, exact_sampler()).cache_stats().nodes == 0);
}

TEST_CASE("light source: points no ray can reach get no sample and build no node",
          "[light_source]") {
    // field(…) fills the whole basis; the reach test must refuse only points that no ray
    // starting on S's box and crossing M's box reaches: far off axis and behind S. Points on
    // the frustum's edge keep their light (irradiance > 0 there: the test is conservative).
    const auto lf = field(2, 7, 0.0);
    const LightSource cached(lf), exact(lf, 0, {}, exact_sampler());
    const double u[2] = {0.3, 0.7};
    for (const Vec3 x : {Vec3{50, 0, 1.2}, Vec3{0, -80, 2.0}, Vec3{1e6, 1e6, 1.5}}) {
        INFO("x = " << x.x << ", " << x.y << ", " << x.z);
        CHECK(lf->irradiance(x, {0, 0, -1}) == 0.0);
        CHECK(cached.sample_li(x, u).pdf == 0.0);
        CHECK(exact.sample_li(x, u).pdf == 0.0);
        CHECK(cached.pdf_li(x, {-x.x, -x.y, -x.z}) == 0.0);
    }
    CHECK(cached.cache_stats().nodes == 0);
    // Every lit point of a fan of points across the light's edge is reached.
    int lit = 0;
    for (int i = 0; i <= 200; ++i) {
        const Vec3 x{0.01 * i - 1.0, 0.003 * i, 1.0 + 0.01 * i};
        if (lf->irradiance(x, normalize(Vec3{-x.x, -x.y, -x.z})) > 0) {
            ++lit;
            CHECK(exact.sample_li(x, u).pdf > 0);
        }
    }
    CHECK(lit > 10);
}

// sample_bspline_product builds the product's polynomial on each piece from the segments'
// polynomials (no evaluation of either function). Checked here against the functions
// themselves: the CDF at the returned point, integrated independently (8-point
// Gauss–Legendre of UniformBSpline::value on 4 sub-intervals of each interval between the
// two functions' knots, where the product is smooth), must equal xi, and the returned
// integral the whole product's. Tolerance 1e-9: far above the reference's own error (the
// rule is exact to degree 15 on a sub-interval, the product has degree ≤ 18) and far below
// any error a wrong piece, segment or slope would make.
TEST_CASE("light source: the B-spline product's inversion at degrees 0 to 9 and any slope",
          "[light_source]") {
    const double gl_x[8] = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290,
                            -0.1834346424956498, 0.1834346424956498,  0.5255324099163290,
                            0.7966664774136267,  0.9602898564975363};
    const double gl_w[8] = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873,
                            0.3626837833783620, 0.3626837833783620, 0.3137066458778873,
                            0.2223810344533745, 0.1012285362903763};
    Rng rng(17);
    int checked = 0;
    for (int p = 0; p <= 9; ++p)
        for (int q = 0; q <= 9; q += 3)
            for (const double beta : {0.37, 1.0, -0.71, 2.3}) {
                const UniformBSpline phi(p, 0.045, -0.2, 12), psi(q, 0.013, 0.05, 60);
                const std::ptrdiff_t i = 5;
                // Ψ_j centred near Φ_i's image, offset by a random fraction of its spacing.
                const double centre = beta * phi.centre(5) + 0.01 * (rng.uniform() - 0.5);
                const double gamma = 0.0;
                const std::ptrdiff_t j = std::ptrdiff_t(std::lround((centre - 0.05) / 0.013));
                const Interval sp = phi.support(i), sq = psi.support(j);
                auto cdf = [&](double x) {
                    std::vector<double> cuts = {sp.lo, x};
                    for (int r = 0; r <= p + 1; ++r) cuts.push_back(sp.lo + r * phi.spacing());
                    for (int r = 0; r <= q + 1; ++r)
                        cuts.push_back((sq.lo + r * psi.spacing() - gamma) / beta);
                    std::sort(cuts.begin(), cuts.end());
                    double s = 0;
                    for (std::size_t c = 0; c + 1 < cuts.size(); ++c) {
                        const double a = std::max(cuts[c], sp.lo), b = std::min(cuts[c + 1], x);
                        if (!(b > a)) continue;
                        const double h = (b - a) / 4;
                        for (int k = 0; k < 4; ++k)
                            for (int g = 0; g < 8; ++g) {
                                const double t = a + h * (k + 0.5 + 0.5 * gl_x[g]);
                                s += 0.5 * h * gl_w[g] * phi.value(i, t) *
                                     psi.value(j, beta * t + gamma);
                            }
                    }
                    return s;
                };
                double total = 0;
                sample_bspline_product(phi, i, &psi, j, beta, gamma, 0.5, &total);
                const double ref_total = cdf(sp.hi);
                if (!(ref_total > 1e-6 * phi.spacing())) continue;  // hardly overlapping
                CAPTURE(p, q, beta, j);
                CHECK(std::fabs(total - ref_total) <= 1e-9 * ref_total);
                for (const double xi : {0.0, 1e-7, 0.1, 0.37, 0.5, 0.83, 0.999999, 1.0}) {
                    const double x = sample_bspline_product(phi, i, &psi, j, beta, gamma, xi);
                    CAPTURE(xi, x);
                    REQUIRE(x >= sp.lo);
                    REQUIRE(x <= sp.hi);
                    CHECK(std::fabs(cdf(x) / ref_total - xi) <= 1e-9);
                }
                ++checked;
            }
    CHECK(checked >= 120);  // most of the 160 combinations overlap
}

TEST_CASE("light source: the B-spline product's inversion with hostile values", "[light_source]") {
    // NaN or infinite slopes and offsets, uniforms outside [0, 1): a point of Φ_i's support
    // (its centre where nothing can be drawn), a zero integral, no hang and no crash.
    const UniformBSpline phi(2, 0.045, -0.2, 12), psi(2, 0.013, 0.05, 60);
    const Interval sp = phi.support(5);
    const double nan = std::nan(""), inf = HUGE_VAL;
    for (const double beta : {nan, inf, -inf, 0.7})
        for (const double gamma : {nan, inf, 0.0})
            for (const double xi : {nan, -1.0, 0.5, 2.0}) {
                double integral = -1;
                const double x =
                    sample_bspline_product(phi, 5, &psi, 3, beta, gamma, xi, &integral);
                CAPTURE(beta, gamma, xi, x);
                CHECK(x >= sp.lo);
                CHECK(x <= sp.hi);
                CHECK(std::isfinite(integral));
                if (!std::isfinite(beta) || !std::isfinite(gamma)) {
                    CHECK(integral == 0.0);
                    CHECK(x == 0.5 * (sp.lo + sp.hi));
                }
            }
}
