// The light-source interface (light_source.h) on converted files of the disk and the
// headlight (small preset): chi-square tests of sample_li (the cached sampler, and the exact
// one at one point) against pdf_li and of sample_le's
// origins against pdf_le, at several shading points including oblique and grazing ones, and
// L cos θ / pdf against the irradiance quadrature. Significance 1e-3 per test (fixed seeds).
#include <catch2/catch.hpp>
#include <cmath>
#include <memory>
#include <vector>

#include "nearfield/light_source.h"
#include "nearfield/rng.h"
#include "support/converted.h"

using namespace nearfield;

namespace {

// Upper critical value of chi-square with k degrees of freedom at significance 1e-3
// (Wilson–Hilferty approximation, z = 3.0902).
double chi2_critical(int k) {
    const double z = 3.0902, a = 2.0 / (9.0 * k);
    return k * std::pow(1 - a + z * std::sqrt(a), 3);
}

// Pearson's statistic of observed against expected counts, cells with expectation < 5
// pooled into one; returns {statistic, degrees of freedom}.
std::pair<double, int> pearson(const std::vector<double>& obs, const std::vector<double>& expct) {
    double chi = 0, po = 0, pe = 0;
    int dof = -1;
    for (std::size_t i = 0; i < obs.size(); ++i) {
        if (expct[i] < 5) {
            po += obs[i];
            pe += expct[i];
            continue;
        }
        chi += (obs[i] - expct[i]) * (obs[i] - expct[i]) / expct[i];
        ++dof;
    }
    if (pe >= 5) {
        chi += (po - pe) * (po - pe) / pe;
        ++dof;
    } else {
        chi += po;  // observations where almost nothing is expected count in full
    }
    return {chi, dof};
}

LiSamplerSettings exact_sampler() {
    LiSamplerSettings s;
    s.method = LiSampling::Exact;
    return s;
}

std::shared_ptr<const LightField> file(const Luminaire& lum, const char* name) {
    PlanarRigSettings rig = planar_preset("small", lum);
    rig.rays = 8'000'000;
    return std::make_shared<const LightField>(nearfield_test::converted(lum, name, rig));
}

// sample_li at x binned on G × G cells of the box its samples cover on S against ∫ p_A over
// each cell (p_A = pdf_li · cos θ_y / r², midpoint rule on 10 × 10 points a cell). The box, not
// S's whole domain: near S the density varies over a few millimetres (an M function seen
// through x covers h_M/α of S), which a grid over the domain would not resolve.
void chi_square_li(const LightSource& ls, Vec3 x) {
    const LightField& lf = ls.light_field();
    const double zs = lf.rig().z_s();
    const int G = 12, S = 10, N = 200000;
    std::vector<double> u(2 * std::size_t(N));
    Rng rng(31);
    for (double& v : u) v = rng.uniform();
    std::vector<LiSample> q(static_cast<std::size_t>(N));
    ls.sample_li(x, u.data(), q.size(), q.data());
    Interval du{1e9, -1e9}, dv{1e9, -1e9};
    for (const LiSample& s : q)
        if (s.pdf > 0) {
            du = {std::min(du.lo, s.point.x), std::max(du.hi, s.point.x)};
            dv = {std::min(dv.lo, s.point.y), std::max(dv.hi, s.point.y)};
        }
    const double pu = 0.01 * (du.hi - du.lo), pv = 0.01 * (dv.hi - dv.lo);
    du = {du.lo - pu, du.hi + pu};
    dv = {dv.lo - pv, dv.hi + pv};
    std::vector<double> obs(G * G, 0.0), ex(G * G, 0.0);
    int drawn = 0;
    for (const LiSample& s : q) {
        if (!(s.pdf > 0)) continue;
        ++drawn;
        const int i = std::min(G - 1, int((s.point.x - du.lo) / (du.hi - du.lo) * G));
        const int j = std::min(G - 1, int((s.point.y - dv.lo) / (dv.hi - dv.lo) * G));
        obs[std::size_t(i * G + j)] += 1;
    }
    REQUIRE(drawn >= N - 5);  // a lit point: every sample valid (a few may land where the density
                              // is 0 to rounding)
    const double cu = (du.hi - du.lo) / (G * S), cv = (dv.hi - dv.lo) / (G * S);
    double total = 0;
    for (int i = 0; i < G * S; ++i)
        for (int j = 0; j < G * S; ++j) {
            const Vec3 y{du.lo + (i + 0.5) * cu, dv.lo + (j + 0.5) * cv, zs};
            const Vec3 d = y - x;
            const double r = length(d), cos_y = (x.z - zs) / r;
            const double p = ls.pdf_li(x, d) * cos_y / (r * r) * cu * cv;
            ex[std::size_t((i / S) * G + j / S)] += p;
            total += p;
        }
    // The density integrates to 1 over the box (midpoint rule: 3e-3).
    CHECK(total == Approx(1.0).epsilon(3e-3));
    for (double& e : ex) e *= N / total;
    const auto [chi, dof] = pearson(obs, ex);
    INFO("x = " << x.x << "," << x.y << "," << x.z << ": chi-square " << chi << " with " << dof
                << " dof, critical " << chi2_critical(dof));
    REQUIRE(dof >= 3);
    CHECK(chi < chi2_critical(dof));
}

// L cos θ_x / pdf at x for a receiver of normal n against irradiance(x, n): within 3 s.e.
void nee_matches(const LightSource& ls, Vec3 x, Vec3 n) {
    const int N = 100000;
    std::vector<double> u(2 * std::size_t(N));
    Rng rng(77);
    for (double& v : u) v = rng.uniform();
    std::vector<LiSample> q(static_cast<std::size_t>(N));
    ls.sample_li(x, u.data(), q.size(), q.data());
    double s = 0, s2 = 0;
    for (const LiSample& e : q) {
        const double f = e.pdf > 0 ? e.radiance * std::max(0.0, dot(n, e.wi)) / e.pdf : 0.0;
        s += f;
        s2 += f * f;
    }
    const double mean = s / N, se = std::sqrt(std::max(0.0, s2 / N - mean * mean) / N);
    const double ref = ls.light_field().irradiance(x, n);
    INFO("x = " << x.x << "," << x.y << "," << x.z << ", n = " << n.x << "," << n.y << "," << n.z
                << ": NEE " << mean << " +- " << se << ", quadrature " << ref);
    CHECK(std::fabs(mean - ref) < 3 * se + 1e-9 * std::fabs(ref));
}

// sample_le's origins binned on S against ∫ pdf_pos over each cell (pdf_pos from pdf_le of a
// ray from the point towards M's centre).
void chi_square_le(const LightSource& ls) {
    const LightField& lf = ls.light_field();
    const Interval du = lf.basis(0).domain(), dv = lf.basis(1).domain();
    const Interval ds = lf.basis(2).domain(), dt = lf.basis(3).domain();
    const double zs = lf.rig().z_s(), zm = zs + lf.rig().gap();
    const Vec3 m_centre{0.5 * (ds.lo + ds.hi), 0.5 * (dt.lo + dt.hi), zm};
    const int G = 12, S = 6, N = 200000;
    Rng rng(41);
    std::vector<double> obs(G * G, 0.0), ex(G * G, 0.0);
    for (int k = 0; k < N; ++k) {
        double u[5];
        for (double& v : u) v = rng.uniform();
        const LeSample e = ls.sample_le(u);
        const int i = std::min(G - 1, int((e.ray.origin.x - du.lo) / (du.hi - du.lo) * G));
        const int j = std::min(G - 1, int((e.ray.origin.y - dv.lo) / (dv.hi - dv.lo) * G));
        obs[std::size_t(i * G + j)] += 1;
    }
    const double cu = (du.hi - du.lo) / (G * S), cv = (dv.hi - dv.lo) / (G * S);
    double total = 0;
    for (int i = 0; i < G * S; ++i)
        for (int j = 0; j < G * S; ++j) {
            const Vec3 y{du.lo + (i + 0.5) * cu, dv.lo + (j + 0.5) * cv, zs};
            const double p = ls.pdf_le({y, m_centre - y})[0] * cu * cv;
            ex[std::size_t((i / S) * G + j / S)] += p;
            total += p;
        }
    CHECK(total == Approx(1.0).epsilon(2e-3));
    for (double& e : ex) e *= N / total;
    const auto [chi, dof] = pearson(obs, ex);
    INFO("sample_le origins: chi-square " << chi << " with " << dof << " dof, critical "
                                          << chi2_critical(dof));
    REQUIRE(dof >= 3);
    CHECK(chi < chi2_critical(dof));
}

}  // namespace

TEST_CASE(
    "light source files: the disk, chi-square of sample_li and sample_le, NEE against the "
    "quadrature",
    "[light_source][slow]") {
    const auto disk = make_disk(0.05, 1.0);
    const LightSource ls(file(*disk, "light-source-disk"));
    // On axis, off axis, oblique (35° from S's normal), and close to S.
    for (const Vec3 x :
         {Vec3{0, 0, 1.2}, Vec3{0.2, -0.1, 1.2}, Vec3{0.35, 0.0, 0.8}, Vec3{0.05, 0.02, 0.45}})
        chi_square_li(ls, x);
    // The exact sampler (LiSampling::Exact) at one oblique point.
    chi_square_li(LightSource(ls.light_field_ptr(), 0, {}, exact_sampler()), {0.2, -0.1, 1.2});
    chi_square_le(ls);
    // Facing the lamp, tilted, and grazing (the receiver's normal 84° from the light).
    for (const Vec3 n :
         {Vec3{0, 0, -1}, normalize(Vec3{0.5, 0.2, -1}), normalize(Vec3{1, 0, -0.1})})
        nee_matches(ls, {0.1, 0.05, 1.2}, n);
}

TEST_CASE(
    "light source files: the headlight, chi-square of sample_li and sample_le, NEE against the "
    "quadrature",
    "[light_source][slow]") {
    const auto lamp = make_headlight(10.0);
    const LightSource ls(file(*lamp, "light-source-headlight"));
    for (const Vec3 x : {Vec3{0, -0.02, 1.2}, Vec3{0.25, -0.05, 1.2}, Vec3{-0.3, -0.1, 0.9}})
        chi_square_li(ls, x);
    chi_square_li(LightSource(ls.light_field_ptr(), 0, {}, exact_sampler()), {0.25, -0.05, 1.2});
    chi_square_le(ls);
    for (const Vec3 n :
         {Vec3{0, 0, -1}, normalize(Vec3{-0.4, 0.3, -1}), normalize(Vec3{0, 1, -0.12})})
        nee_matches(ls, {0.05, -0.03, 1.2}, n);
}
