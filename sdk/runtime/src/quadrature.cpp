#include "nearfield/quadrature.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>
#include <string>

#include "nearfield/error.h"

namespace nearfield {

namespace {

// P_n(x) by the three-term recurrence, and its derivative P_n'(x) (|x| < 1, n ≥ 1).
void legendre(int n, double x, double& p, double& dp) {
    double p0 = 1, p1 = x;
    for (int k = 2; k <= n; ++k) {
        const double p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k;
        p0 = p1;
        p1 = p2;
    }
    p = p1;
    dp = n * (x * p1 - p0) / (x * x - 1);
}

GaussRule compute(int n) {
    GaussRule r;
    if (n == 1) {
        r.x = {0.0};
        r.w = {2.0};
        return r;
    }
    const double pi = std::acos(-1.0);
    for (int i = 0; i < n; ++i) {
        // Newton from the Chebyshev-like guess, then the weight from P_n' at the root.
        double x = std::cos(pi * (i + 0.75) / (n + 0.5)), p = 0, dp = 1;
        for (int it = 0; it < 100; ++it) {
            legendre(n, x, p, dp);
            const double dx = p / dp;
            x -= dx;
            if (std::fabs(dx) < 1e-16) break;
        }
        legendre(n, x, p, dp);
        r.x.push_back(x);
        r.w.push_back(2.0 / ((1 - x * x) * dp * dp));
    }
    // Ascending order.
    std::reverse(r.x.begin(), r.x.end());
    std::reverse(r.w.begin(), r.w.end());
    return r;
}

}  // namespace

const GaussRule& gauss_legendre(int n) {
    if (n < 1 || n > 128)
        throw InvalidArgument("Gauss-Legendre points", "1…128", std::to_string(n));
    // Each rule is computed once, on first use; later calls cost an atomic load.
    static std::unique_ptr<GaussRule> cache[129];
    static std::once_flag once[129];
    std::call_once(once[n], [n] { cache[n] = std::make_unique<GaussRule>(compute(n)); });
    return *cache[n];
}

}  // namespace nearfield
