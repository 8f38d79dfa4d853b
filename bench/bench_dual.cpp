// What accuracy costs in time, first row: the exact banded dual against the report's K-tap
// duals (K = 5, 9, 14, 21, plain and renormalised), time per line for N = 23, 345, 10000,
// and the error of each on a constant and on a random signal, relative to a long-double
// banded solve of the same system. Usage: bench_dual [--min-seconds S] [--degree P]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "nearfield/banded_cholesky.h"
#include "nearfield/dual.h"
#include "nearfield/gram.h"

using namespace nearfield;

namespace {

double max_rel_error(const std::vector<double>& x, const std::vector<long double>& ref) {
    long double num = 0, den = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
        num = std::max(num, std::fabs((long double)x[i] - ref[i]));
        den = std::max(den, std::fabs(ref[i]));
    }
    return double(num / den);
}

// Seconds per line of length n, applying `op` to batches of lines until min_seconds pass.
double seconds_per_line(const DualOperator& op, std::size_t n, double min_seconds) {
    const std::size_t lines = std::max<std::size_t>(1, 400000 / n);
    std::vector<double> data(lines * n, 1.0), work;
    std::size_t done = 0;
    const auto t0 = std::chrono::steady_clock::now();
    double elapsed = 0;
    do {
        work = data;
        op.apply_blocked(work.data(), lines, 1);
        done += lines;
        elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    } while (elapsed < min_seconds);
    // Subtract the copy: measured separately with the same batch.
    const auto c0 = std::chrono::steady_clock::now();
    std::size_t copies = 0;
    double celapsed = 0;
    do {
        work = data;
        copies += lines;
        celapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();
    } while (celapsed < 0.2 * min_seconds);
    return std::max(0.0, elapsed / done - celapsed / copies);
}

}  // namespace

int main(int argc, char** argv) {
    double min_seconds = 0.3;
    int degree = 2;
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--min-seconds") && i + 1 < argc)
            min_seconds = std::atof(argv[++i]);
        else if (!std::strcmp(argv[i], "--degree") && i + 1 < argc)
            degree = std::atoi(argv[++i]);
        else {
            std::fprintf(stderr, "usage: bench_dual [--min-seconds S] [--degree P]\n");
            return 2;
        }
    }
    const double h = 0.0455;
    std::printf("# dual: exact banded Cholesky vs K-tap, degree %d, spacing %g m\n", degree, h);
    std::printf("# time per line of N values (in place); error = max|L-L_ref|/max|L_ref|,\n");
    std::printf("# L_ref = long-double banded solve; 'ratio' = time / exact time, same run\n");
    std::printf("%-22s %7s %14s %8s %14s %14s\n", "method", "N", "time/line", "ratio", "err const",
                "err random");
    for (std::size_t n : {std::size_t(23), std::size_t(345), std::size_t(10000)}) {
        std::vector<double> constant(n, h), random(n);
        std::mt19937_64 rng(n);
        std::uniform_real_distribution<double> u(0.0, h);
        for (auto& e : random) e = u(rng);
        BandedCholesky<long double> ref_chol(gram_matrix<long double>(degree, h, n));
        std::vector<long double> ref_c(constant.begin(), constant.end());
        std::vector<long double> ref_r(random.begin(), random.end());
        ref_chol.solve(ref_c.data());
        ref_chol.solve(ref_r.data());

        std::vector<std::string> methods = {"exact"};
        for (int k : {5, 9, 14, 21}) {
            methods.push_back("taps=" + std::to_string(k));
            methods.push_back("taps=" + std::to_string(k) + ",renormalised");
        }
        double exact_time = 0;
        for (const std::string& m : methods) {
            auto op = make_dual(m, degree, h, n);
            std::vector<double> c = constant, r = random;
            op->apply_blocked(c.data(), 1, 1);
            op->apply_blocked(r.data(), 1, 1);
            const double t = seconds_per_line(*op, n, min_seconds);
            if (m == "exact") exact_time = t;
            std::printf("%-22s %7zu %11.3f us %8.2f %14.3e %14.3e\n", m.c_str(), n, t * 1e6,
                        t / exact_time, max_rel_error(c, ref_c), max_rel_error(r, ref_r));
            std::fflush(stdout);
        }
    }
    return 0;
}
