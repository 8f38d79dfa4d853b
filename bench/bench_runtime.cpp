// Runtime throughput on one core: radiance evaluations per second (scalar calls and the
// batched call) for p = 1, 2, 3, and photons sampled per second (signed and positive), with
// the coherent and batched rates as ratios to the random one-at-a-time rate of the same run.
// --portable runs the portable (non-AVX2) path for comparison.
// Usage: bench_runtime [--seconds S] [--portable]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "nearfield/emission.h"
#include "nearfield/light_field.h"

using namespace nearfield;
using clk = std::chrono::steady_clock;

namespace {

LightField field(int p) {
    // The size of the small-preset headlight file: 16 x 14 x 73 x 61.
    NflFile file;
    NflHeader& h = file.header;
    h.planar = {0.3, 1.05};
    h.basis_s = {p, {{0.0455, 0.0455}}, {{-0.34, -0.3}}, {{16, 14}}};
    h.basis_m = {p, {{0.01638, 0.01638}}, {{-0.59, -0.49}}, {{73, 61}}};
    NflCoefficients& c = file.coefficients;
    c.width = h.mosaic_width();
    c.height = h.mosaic_height();
    c.channels = 1;
    c.data.resize(std::size_t(c.width * c.height));
    Rng rng(1);
    for (float& v : c.data) v = float(rng.uniform() * 2 - 0.5);
    return LightField(std::move(file));
}

double seconds_since(clk::time_point t) {
    return std::chrono::duration<double>(clk::now() - t).count();
}

}  // namespace

int main(int argc, char** argv) {
    double secs = 0.5;
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--seconds") && i + 1 < argc)
            secs = std::atof(argv[++i]);
        else if (!std::strcmp(argv[i], "--portable"))
            set_portable_evaluation(true);
        else {
            std::fprintf(stderr, "usage: bench_runtime [--seconds S] [--portable]\n");
            return 2;
        }
    }
    std::printf(
        "# runtime, one core: a 16x14x73x61 light field (the small-preset headlight's size), "
        "%s evaluation\n",
        avx2_evaluation() ? "AVX2+FMA" : "portable");
    std::printf("%-3s %20s %20s %20s %18s %20s %12s %12s\n", "p", "radiance random M/s",
                "radiance coherent", "radiance batched", "signed photons M/s",
                "positive photons M/s", "coh/random", "batch/random");
    for (int p = 1; p <= 3; ++p) {
        const LightField lf = field(p);
        // Rays through the measured region (random crossings of S and M).
        std::vector<Ray> rays(1 << 16);
        Rng rng(2);
        for (auto& r : rays)
            r = lf.rig().ray(-0.25 + 0.5 * rng.uniform(), -0.2 + 0.4 * rng.uniform(),
                             -0.5 + rng.uniform(), -0.4 + 0.8 * rng.uniform());
        double sink = 0;
        std::uint64_t n = 0;
        auto t0 = clk::now();
        do {
            for (const Ray& r : rays) sink += lf.radiance(r);
            n += rays.size();
        } while (seconds_since(t0) < secs);
        const double scalar = double(n) / seconds_since(t0);
        // Coherent rays (a pencil through a 2 cm square on S towards a 2 cm square on M, as
        // neighbouring camera or photon rays are): the same arithmetic, cache-resident data.
        std::vector<Ray> pencil(rays.size());
        for (auto& r : pencil)
            r = lf.rig().ray(0.01 + 0.02 * rng.uniform(), 0.02 * rng.uniform(),
                             0.1 + 0.02 * rng.uniform(), 0.02 * rng.uniform());
        n = 0;
        t0 = clk::now();
        do {
            for (const Ray& r : pencil) sink += lf.radiance(r);
            n += pencil.size();
        } while (seconds_since(t0) < secs);
        const double coherent = double(n) / seconds_since(t0);
        std::vector<double> out(rays.size());
        n = 0;
        t0 = clk::now();
        do {
            lf.radiance(rays.data(), rays.size(), out.data());
            sink += out[7];
            n += rays.size();
        } while (seconds_since(t0) < secs);
        const double batched = double(n) / seconds_since(t0);
        const EmissionSampler es(lf);
        n = 0;
        t0 = clk::now();
        do {
            for (int i = 0; i < 65536; ++i) sink += es.sample(rng).power;
            n += 65536;
        } while (seconds_since(t0) < secs);
        const double sig = double(n) / seconds_since(t0);
        const PositiveSampler ps(lf);
        n = 0;
        t0 = clk::now();
        Photon ph;
        do {
            for (int i = 0; i < 16384; ++i) sink += ps.sample(rng, ph) ? ph.origin.x : 0;
            n += 16384;
        } while (seconds_since(t0) < secs);
        const double pos = double(n) / seconds_since(t0);
        std::printf("%-3d %20.2f %20.2f %20.2f %18.2f %20.2f %12.2f %12.2f   (acceptance %.2f)%s\n",
                    p, scalar / 1e6, coherent / 1e6, batched / 1e6, sig / 1e6, pos / 1e6,
                    coherent / scalar, batched / scalar, ps.acceptance_rate(),
                    sink == 42 ? " " : "");
        std::fflush(stdout);
    }
    return 0;
}
