// Tests for nearfield/emission.h: the signed and the positive photon samplers.
#include <atomic>
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "nearfield/emission.h"
#include "nearfield/error.h"
#include "nearfield/parallel.h"
#include "support/synthetic_field.h"

using namespace nearfield;

namespace {

// Heavy negative lobes: about a third of the coefficients negative.
LightField field(int p, unsigned seed) {
    return nearfield_test::synthetic_field(p, seed, -1.0, 2.0, 0.04, -0.12, -0.1);
}

// Upper critical value of chi-square with k degrees of freedom at significance 1e-3
// (Wilson–Hilferty approximation, z = 3.0902).
double chi2_critical(int k) {
    const double z = 3.0902, a = 2.0 / (9.0 * k);
    return k * std::pow(1 - a + z * std::sqrt(a), 3);
}

}  // namespace

TEST_CASE("emission: chi-square of sampled (u, s) against the |L| mixture, p = 1..3",
          "[emission][sampling]") {
    for (int p = 1; p <= 3; ++p) {
        const LightField lf = field(p, 11 + unsigned(p));
        const EmissionSampler es(lf);
        const auto du = lf.basis(0).domain(), ds = lf.basis(2).domain();
        const int bu = 12, bs = 12;
        std::vector<double> counts(bu * bs, 0.0), expect(bu * bs, 0.0);
        const int N = 400000;
        Rng rng(99);
        const PlanarRig& rig = lf.rig();
        for (int i = 0; i < N; ++i) {
            const Photon ph = es.sample(rng);
            PlanarCrossing c;
            REQUIRE(rig.cross({ph.origin, ph.direction}, c));
            const int iu = std::min(bu - 1, int((c.u - du.lo) / (du.hi - du.lo) * bu));
            const int is = std::min(bs - 1, int((c.s - ds.lo) / (ds.hi - ds.lo) * bs));
            counts[std::size_t(iu * bs + is)] += 1;
        }
        // Expected: Σ_i |L_i|/Σ|L| · P(u ∈ bin | m) · P(s ∈ bin | k), exact B-spline integrals.
        const std::size_t nm = lf.basis(0).count(), nn = lf.basis(1).count(),
                          nk = lf.basis(2).count(), nl = lf.basis(3).count();
        std::size_t idx = 0;
        for (std::size_t m = 0; m < nm; ++m)
            for (std::size_t n = 0; n < nn; ++n)
                for (std::size_t k = 0; k < nk; ++k)
                    for (std::size_t l = 0; l < nl; ++l, ++idx) {
                        const double w = es.index_pdf(idx);
                        if (w == 0) continue;
                        for (int a = 0; a < bu; ++a) {
                            const double pu =
                                lf.basis(0).integral(std::ptrdiff_t(m),
                                                     du.lo + a * (du.hi - du.lo) / bu,
                                                     du.lo + (a + 1) * (du.hi - du.lo) / bu) /
                                lf.basis(0).spacing();
                            if (pu == 0) continue;
                            for (int b = 0; b < bs; ++b) {
                                const double ps =
                                    lf.basis(2).integral(std::ptrdiff_t(k),
                                                         ds.lo + b * (ds.hi - ds.lo) / bs,
                                                         ds.lo + (b + 1) * (ds.hi - ds.lo) / bs) /
                                    lf.basis(2).spacing();
                                expect[std::size_t(a * bs + b)] += N * w * pu * ps;
                            }
                        }
                    }
        double chi2 = 0;
        int dof = -1;
        for (std::size_t b = 0; b < counts.size(); ++b)
            if (expect[b] > 5) {
                chi2 += (counts[b] - expect[b]) * (counts[b] - expect[b]) / expect[b];
                ++dof;
            }
        INFO("p = " << p << " chi2 = " << chi2 << " dof " << dof << " critical "
                    << chi2_critical(dof));
        CHECK(chi2 < chi2_critical(dof));
    }
}

TEST_CASE("emission: mean signed photon power over 10^7 samples equals the flux within 3 sigma",
          "[emission][sampling]") {
    const LightField lf = field(2, 5);
    const EmissionSampler es(lf);
    REQUIRE(es.flux() == Approx(lf.flux()).epsilon(1e-9));
    const int N = 10'000'000;
    Rng rng(123);
    double sum = 0;
    for (int i = 0; i < N; ++i) sum += es.sample(rng).power;
    const double mean = sum / N;
    // Each power is ±Σ|flux|: variance = Σ|flux|² − flux².
    const double sigma = std::sqrt((es.abs_flux() * es.abs_flux() - es.flux() * es.flux()) / N);
    INFO("mean " << mean << " flux " << es.flux() << " sigma " << sigma);
    CHECK(std::fabs(mean - es.flux()) < 3 * sigma);
    CHECK(es.flux() < es.abs_flux());  // negative lobes are really there
}

TEST_CASE("emission: the sampler is deterministic for a seed and uses any uniform source",
          "[emission]") {
    const LightField lf = field(2, 5);
    const EmissionSampler es(lf);
    Rng a(7), b(7);
    for (int i = 0; i < 100; ++i) {
        const Photon p = es.sample(a), q = es.sample(b);
        CHECK(p.origin.x == q.origin.x);
        CHECK(p.direction.z == q.direction.z);
        CHECK(p.power == q.power);
    }
    std::vector<double> u(std::size_t(es.dimensions()), 0.5);
    const Photon c = es.sample(u.data());
    CHECK(std::fabs(c.origin.z - 0.3) < 1e-15);
    CHECK(length(c.direction) == Approx(1.0).epsilon(1e-15));
}

TEST_CASE(
    "emission: a batched draw gives the photons of one draw each, bit for bit, signs included",
    "[emission]") {
    // The signed field (coefficients in [-1, 2]) puts both signs in the alias table's
    // entries and alternatives; 1,000 draws hit both. Batches of 1, 7 (a partial group), 16
    // and 1,000 (several groups) must all equal sample() one at a time.
    const LightField lf = field(3, 11);
    const EmissionSampler es(lf);
    const std::size_t dims = std::size_t(es.dimensions()), n = 1000;
    Rng rng(3);
    std::vector<double> u(n * dims);
    for (double& x : u) x = rng.uniform();
    std::vector<Photon> one(n);
    std::size_t negative = 0;
    for (std::size_t i = 0; i < n; ++i) {
        one[i] = es.sample(&u[i * dims]);
        negative += one[i].power < 0;
    }
    CHECK(negative > 0);
    CHECK(negative < n);
    for (std::size_t batch : {std::size_t(1), std::size_t(7), std::size_t(16), n}) {
        INFO("batch " << batch);
        std::vector<Photon> got(n);
        for (std::size_t i = 0; i < n; i += batch)
            es.sample(&u[i * dims], dims, std::min(batch, n - i), &got[i]);
        std::size_t same = 0;
        for (std::size_t i = 0; i < n; ++i)
            same += got[i].origin.x == one[i].origin.x && got[i].origin.y == one[i].origin.y &&
                    got[i].direction.x == one[i].direction.x &&
                    got[i].direction.z == one[i].direction.z && got[i].power == one[i].power;
        CHECK(same == n);
    }
}
TEST_CASE("emission: positive sampler matches max(L,0) (weighted mixture draws)",
          "[emission][sampling]") {
    // Two estimates of the histogram in u of rays distributed as max(L̃,0)·g: accepted rays
    // of the positive sampler, and mixture draws weighted by max(L̃,0)/M. They must agree
    // within their combined statistical error (chi-square two-sample, significance 1e-3).
    const LightField lf = field(2, 21);
    const PositiveSampler ps(lf);
    const EmissionSampler es(lf);
    const auto du = lf.basis(0).domain();
    const int bins = 20, N = 300000;
    std::vector<double> acc(bins, 0.0), wsum(bins, 0.0), w2(bins, 0.0);
    Rng rng(3), rng2(4);
    for (int i = 0; i < N; ++i) {
        Photon p;
        REQUIRE(ps.sample(rng, p));
        const int b = std::min(bins - 1, int((p.origin.x - du.lo) / (du.hi - du.lo) * bins));
        acc[std::size_t(b)] += 1;
    }
    const int M = 1'000'000;
    double total_w = 0;
    for (int i = 0; i < M; ++i) {
        const Photon p = es.sample(rng2);
        const Ray r{p.origin, p.direction};
        const double w = std::max(lf.radiance(r), 0.0) / lf.mixture_radiance(r);
        const int b = std::min(bins - 1, int((p.origin.x - du.lo) / (du.hi - du.lo) * bins));
        wsum[std::size_t(b)] += w;
        w2[std::size_t(b)] += w * w;
        total_w += w;
    }
    double chi2 = 0;
    int dof = -1;
    for (int b = 0; b < bins; ++b) {
        const double pa = acc[std::size_t(b)] / N, pb = wsum[std::size_t(b)] / total_w;
        const double var = pa / N + w2[std::size_t(b)] / (total_w * total_w);
        if (var <= 0 || acc[std::size_t(b)] < 10) continue;
        chi2 += (pa - pb) * (pa - pb) / var;
        ++dof;
    }
    INFO("chi2 " << chi2 << " dof " << dof << " acceptance " << ps.acceptance_rate());
    CHECK(chi2 < chi2_critical(dof));
    // The acceptance rate is the positive flux over Σ|L|h⁴.
    CHECK(ps.acceptance_rate() == Approx(total_w / M).epsilon(0.02));
    CHECK(ps.acceptance_rate() > 0.2);
    CHECK(ps.acceptance_rate() < 1.0);
}

TEST_CASE("emission: an all-zero light field is refused, not divided by zero", "[emission][hard]") {
    NflFile file;
    file.header.planar = {0.3, 1.05};
    file.header.basis_s = {2, {{0.05, 0.05}}, {{0, 0}}, {{2, 2}}};
    file.header.basis_m = {2, {{0.05, 0.05}}, {{0, 0}}, {{2, 2}}};
    file.coefficients.width = 4;
    file.coefficients.height = 4;
    file.coefficients.channels = 1;
    file.coefficients.data.assign(16, 0.0f);
    const LightField lf(std::move(file));
    CHECK_THROWS_WITH(EmissionSampler(lf), Catch::Contains("emits nothing"));
}

TEST_CASE(
    "emission: a sampler restricted to some coefficients draws only from them, unbiased for them",
    "[emission][sampling]") {
    const LightField lf = field(2, 5);
    // Keep the coefficients whose S support lies in u > -0.05 m and whose M support reaches t > 0.
    const auto keep = [](const EmissionSampler::SupportBox& b) {
        return b[0].lo > -0.05 && b[3].hi > 0.0;
    };
    const EmissionSampler all(lf), part(lf, 0, keep);
    REQUIRE_FALSE(part.empty());
    // Its |L| share and its mean power: the sums over the kept coefficients, computed here.
    double kept_abs = 0, kept = 0, total_abs = 0;
    for (int m = 0; m < 6; ++m)
        for (int n = 0; n < 5; ++n)
            for (int k = 0; k < 7; ++k)
                for (int l = 0; l < 6; ++l) {
                    const double c = lf.coefficient(m, n, k, l);
                    total_abs += std::fabs(c);
                    const EmissionSampler::SupportBox b{
                        lf.basis(0).support(m), lf.basis(1).support(n), lf.basis(2).support(k),
                        lf.basis(3).support(l)};
                    if (keep(b)) kept_abs += std::fabs(c), kept += c;
                }
    const double h4 = 0.05 * 0.05 * 0.04 * 0.04;
    CHECK(part.kept_fraction() == Approx(kept_abs / total_abs).epsilon(1e-6));
    CHECK(part.abs_flux() == Approx(kept_abs * h4).epsilon(1e-6));
    CHECK(part.flux() == Approx(kept * h4).epsilon(1e-6));
    CHECK(all.kept_fraction() == 1.0);
    // Every draw comes from a kept coefficient, and its S coordinate from that support:
    // u > -0.05 m always (the dropped coefficients' supports start below).
    Rng rng(3);
    double sum = 0, sum2 = 0;
    const int N = 400'000;
    for (int i = 0; i < N; ++i) {
        const Photon ph = part.sample(rng);
        const double u = ph.origin.x;
        REQUIRE(u > -0.05 - 1e-12);
        sum += ph.power, sum2 += ph.power * ph.power;
    }
    // Mean power = the kept coefficients' flux within 3 sigma.
    const double mean = sum / N, sigma = std::sqrt((sum2 / N - mean * mean) / N);
    CHECK(std::fabs(mean - part.flux()) < 3 * sigma);
    // The density: the kept mixture, 0 where only dropped functions are non-zero.
    // u = -0.12: S functions 0…2 (all dropped) are the non-zero ones there.
    CHECK(all.pdf(-0.12, 0.0, 0.0, 0.05) > 0.0);
    CHECK(part.pdf(-0.12, 0.0, 0.0, 0.05) == 0.0);
    const double pa = part.pdf(0.05, 0.0, 0.0, 0.05), pf = all.pdf(0.05, 0.0, 0.0, 0.05);
    CHECK(pa > pf);  // the same mass spread over fewer coefficients
    // Nothing kept: empty, never a division by zero.
    const EmissionSampler none(lf, 0, [](const EmissionSampler::SupportBox&) { return false; });
    CHECK(none.empty());
    CHECK(none.kept_fraction() == 0.0);
}

TEST_CASE("emission: the positive sampler's counts are the same from many threads as from one",
          "[emission][threads]") {
    // Regression: sample() is const but counted draws in plain members, a data race
    // (ThreadSanitizer) that made positive_flux() — the weight of every exported ray —
    // differ from run to run. The same 16 chunks of draws (one Rng stream per chunk) on one
    // thread and on four: the totals, hence the acceptance rate, must agree exactly.
    const LightField lf = field(2, 21);
    auto run = [&](int threads) {
        const PositiveSampler ps(lf);
        parallel_chunks(16, threads, [&](int, std::uint64_t c) {
            Rng rng(99, c);
            Photon p;
            for (int i = 0; i < 2000; ++i) ps.sample(rng, p);
        });
        return std::make_pair(ps.acceptance_rate(), ps.positive_flux());
    };
    const auto one = run(1), four = run(4);
    CHECK(one.first > 0.2);
    CHECK(one.first == four.first);
    CHECK(one.second == four.second);
}

TEST_CASE("parallel: a thread count beyond the limit is refused by name, and every chunk runs",
          "[parallel][hard][threads]") {
    CHECK_THROWS_WITH(thread_count(40000), Catch::Contains("threads") && Catch::Contains("1024") &&
                                               Catch::Contains("40000"));
    CHECK_THROWS_AS(thread_count(-1), InvalidArgument);
    CHECK(thread_count(kMaxThreads) == kMaxThreads);
    // The most threads allowed: each of 5000 chunks runs exactly once, strided or not.
    for (bool strided : {false, true}) {
        std::vector<std::atomic<int>> hits(5000);
        auto fn = [&](int, std::uint64_t c) { hits[std::size_t(c)].fetch_add(1); };
        if (strided)
            parallel_chunks_strided(5000, 64, fn);
        else
            parallel_chunks(5000, 64, fn);
        for (const auto& h : hits) REQUIRE(h.load() == 1);
    }
}

TEST_CASE("parallel: the default thread count is the application's setting, and 0 restores it",
          "[parallel][threads]") {
    const int hardware = thread_count(0);
    CHECK(set_default_threads(3) == 0);
    CHECK(thread_count(0) == 3);
    CHECK(thread_count(5) == 5);  // an explicit count wins
    // The strided hand-out gives chunk c to thread c mod T: on the default, T = 3.
    std::vector<int> runner(30, -1);
    parallel_chunks_strided(30, 0, [&](int t, std::uint64_t c) { runner[std::size_t(c)] = t; });
    for (int c = 0; c < 30; ++c) CHECK(runner[std::size_t(c)] == c % 3);
    CHECK_THROWS_AS(set_default_threads(kMaxThreads + 1), InvalidArgument);
    CHECK(thread_count(0) == 3);  // a refused setting changes nothing
    CHECK(set_default_threads(0) == 3);
    CHECK(thread_count(0) == hardware);
}

TEST_CASE(
    "emission: any uniforms and any (u, v, s, t) give a finite photon, a valid index and a finite "
    "pdf",
    "[emission][hard]") {
    // Renderers pass what their samplers produce: 0, values rounding to 1, and by mistake
    // NaN or out-of-range numbers. None may index outside the tables or return NaN.
    const double hostile[] = {
        0.0, -0.0, std::nextafter(1.0, 0.0), 1.0, 1.5, -0.25, 1e300, -1e300, NAN, INFINITY};
    for (int p = 0; p <= 9; p += 3) {
        const LightField lf = field(p, 3);
        const EmissionSampler es(lf);
        const std::size_t n = 6 * 5 * 7 * 6;  // field()'s counts
        std::vector<double> u(std::size_t(es.dimensions()), 0.5);
        for (std::size_t d = 0; d < u.size(); ++d)
            for (double x : hostile) {
                u[d] = x;
                INFO("degree " << p << ", uniform " << d << " = " << x);
                CHECK(es.pick(u.data()) < n);
                const Photon ph = es.sample(u.data());
                CHECK(std::isfinite(ph.origin.x));
                CHECK(std::isfinite(ph.origin.y));
                CHECK(std::isfinite(ph.origin.z));
                CHECK(std::isfinite(ph.direction.x));
                CHECK(std::isfinite(ph.direction.y));
                CHECK(std::isfinite(ph.direction.z));
                CHECK(std::isfinite(ph.power));
                u[d] = 0.5;
            }
        CHECK(es.index_pdf(n) == 0.0);
        CHECK(es.index_pdf(~std::size_t(0)) == 0.0);
        for (double x : hostile) {
            INFO("degree " << p << ", pdf at " << x);
            CHECK(std::isfinite(es.pdf(x, 0, 0, 0)));
            CHECK(std::isfinite(es.pdf(0, 0, x, x)));
            CHECK(es.pdf(x, x, x, x) >= 0.0);
        }
    }
}
