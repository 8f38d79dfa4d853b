#pragma once
// Private to light_field.cpp: the innermost sum of radiance() — the (P+1)^4 coefficients
// around a point contracted with the four axes' B-spline weights — as a portable kernel and
// an AVX2+FMA one, and the one place that chooses between them (the CPU's features and
// set_portable_evaluation(), light_field.h). Both run in double precision; they agree to
// rounding. Included by the one file that evaluates, so each call site inlines the chosen
// kernel's branch as before.
#include <atomic>
#include <cmath>
#include <cstddef>

namespace nearfield::detail {

// Σ_ijkl w0_i w1_j w2_k w3_l L[i·sm + j·sn + k·sk + l] in double precision, fully
// unrolled ((P+1)⁴ terms; GCC at -O2 would otherwise keep the inner loops). Measured faster
// than 4-wide vector loads of each row, with or without AVX2 (bench_runtime).
template <int P, bool Abs>
inline double contract(const float* base, std::size_t sm, std::size_t sn, std::size_t sk,
                       const double (*w)[P + 1]) noexcept {
    double sum = 0.0;
#pragma GCC unroll 4
    for (int i = 0; i <= P; ++i) {
        double si = 0.0;
#pragma GCC unroll 4
        for (int j = 0; j <= P; ++j) {
            double sj = 0.0;
            const float* rowj = base + std::size_t(i) * sm + std::size_t(j) * sn;
#pragma GCC unroll 4
            for (int k = 0; k <= P; ++k) {
                const float* row = rowj + std::size_t(k) * sk;
                double sl = 0.0;
#pragma GCC unroll 4
                for (int l = 0; l <= P; ++l)
                    sl += w[3][l] * double(Abs ? std::fabs(row[l]) : row[l]);
                sj += w[2][k] * sl;
            }
            si += w[1][j] * sj;
        }
        sum += w[0][i] * si;
    }
    return sum;
}

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define NEARFIELD_AVX2_CONTRACT 1
// The same sum on CPUs with AVX2 and FMA (picked at run time): each row of P+1 floats is
// loaded as 4 (the weights past P are 0; LightField pads its arrays by kPad floats so the
// last row can be read so), widened to 4 doubles and multiply-added at once, so a row costs
// two instructions instead of 3(P+1). Double precision throughout, as the scalar path.
typedef double v4d __attribute__((vector_size(32)));
typedef float v4f __attribute__((vector_size(16)));
typedef int v4i __attribute__((vector_size(16)));

template <int P, bool Abs>
__attribute__((target("avx2,fma"))) double contract_avx2(const float* base, std::size_t sm,
                                                         std::size_t sn, std::size_t sk,
                                                         const double (*w)[P + 1]) noexcept {
    v4d wl = {0, 0, 0, 0};
    for (int l = 0; l <= P; ++l) wl[l] = w[3][l];
    // One accumulator per i: the (P+1)² row sums then form P+1 independent chains of
    // multiply-adds instead of one (the chain's latency, not the loads, bounded coherent rays).
    v4d part[P + 1];
#pragma GCC unroll 4
    for (int i = 0; i <= P; ++i) {
        part[i] = v4d{0, 0, 0, 0};
#pragma GCC unroll 4
        for (int j = 0; j <= P; ++j) {
            const float* rowj = base + std::size_t(i) * sm + std::size_t(j) * sn;
            v4d acc = {0, 0, 0, 0};
#pragma GCC unroll 4
            for (int k = 0; k <= P; ++k) {
                v4f f;
                std::memcpy(&f, rowj + std::size_t(k) * sk, sizeof f);
                if constexpr (Abs) f = (v4f)((v4i)f & 0x7fffffff);
                acc += w[2][k] * __builtin_convertvector(f, v4d);
            }
            part[i] += w[1][j] * acc;
        }
    }
    v4d total = w[0][0] * part[0];
#pragma GCC unroll 4
    for (int i = 1; i <= P; ++i) total += w[0][i] * part[i];
    total *= wl;
    return (total[0] + total[1]) + (total[2] + total[3]);
}

// set_portable_evaluation(true) forces the portable path (the tests run both).
inline std::atomic<bool> g_portable{false};
inline bool cpu_has_avx2_fma() noexcept {
    static const bool cpu = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    return cpu && !g_portable.load(std::memory_order_relaxed);
}
#endif

// The kernel the CPU and the setting choose, for the rows at `base` (strides sm, sn, sk).
template <int P, bool Abs>
inline double contract_rows(const float* base, std::size_t sm, std::size_t sn, std::size_t sk,
                            const double (*w)[P + 1]) noexcept {
#ifdef NEARFIELD_AVX2_CONTRACT
    return cpu_has_avx2_fma() ? contract_avx2<P, Abs>(base, sm, sn, sk, w)
                              : contract<P, Abs>(base, sm, sn, sk, w);
#else
    return contract<P, Abs>(base, sm, sn, sk, w);
#endif
}

}  // namespace nearfield::detail
