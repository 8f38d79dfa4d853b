#pragma once
// Gauss-Legendre rules for the tests: an independent way to compute inner products of
// B-splines (exact on each knot interval for polynomials of degree ≤ 2n−1).
#include <cmath>
#include <vector>

namespace nearfield_test {

struct GaussRule {
    std::vector<double> x, w;  // on [-1, 1]
};

inline GaussRule gauss_legendre(int n) {
    GaussRule r;
    r.x.resize(std::size_t(n));
    r.w.resize(std::size_t(n));
    const double pi = std::acos(-1.0);
    for (int i = 0; i < n; ++i) {
        double x = std::cos(pi * (i + 0.75) / (n + 0.5));
        for (int it = 0; it < 100; ++it) {
            double p0 = 1.0, p1 = x;
            for (int k = 2; k <= n; ++k) {
                const double p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k;
                p0 = p1;
                p1 = p2;
            }
            const double dp = n * (x * p1 - p0) / (x * x - 1.0);
            const double dx = p1 / dp;
            x -= dx;
            if (std::fabs(dx) < 1e-16) break;
        }
        double p0 = 1.0, p1 = x;
        for (int k = 2; k <= n; ++k) {
            const double p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k;
            p0 = p1;
            p1 = p2;
        }
        const double dp = n * (x * p1 - p0) / (x * x - 1.0);
        r.x[std::size_t(i)] = x;
        r.w[std::size_t(i)] = 2.0 / ((1.0 - x * x) * dp * dp);
    }
    return r;
}

}  // namespace nearfield_test
