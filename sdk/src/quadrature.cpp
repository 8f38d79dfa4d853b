#include "nearfield/quadrature.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>
#include <string>

#include "nearfield/error.h"

namespace nearfield {

namespace {

GaussRule compute(int n) {
    GaussRule r;
    const double pi = std::acos(-1.0);
    for (int i = 0; i < n; ++i) {
        double x = n == 1 ? 0.0 : std::cos(pi * (i + 0.75) / (n + 0.5)), dp = 1.0;
        for (int it = 0; it < 100 && n > 1; ++it) {
            double p0 = 1, p1 = x;
            for (int k = 2; k <= n; ++k) {
                const double p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k;
                p0 = p1;
                p1 = p2;
            }
            dp = n * (x * p1 - p0) / (x * x - 1);
            const double dx = p1 / dp;
            x -= dx;
            if (std::fabs(dx) < 1e-16) break;
        }
        if (n > 1) {
            double p0 = 1, p1 = x;
            for (int k = 2; k <= n; ++k) {
                const double p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k;
                p0 = p1;
                p1 = p2;
            }
            dp = n * (x * p1 - p0) / (x * x - 1);
        }
        r.x.push_back(x);
        r.w.push_back(n == 1 ? 2.0 : 2.0 / ((1 - x * x) * dp * dp));
    }
    // Ascending order.
    std::reverse(r.x.begin(), r.x.end());
    std::reverse(r.w.begin(), r.w.end());
    return r;
}

}  // namespace

const GaussRule& gauss_legendre(int n) {
    if (n < 1 || n > 128) throw InvalidArgument("Gauss-Legendre points", "1…128", std::to_string(n));
    // Each rule is computed once, on first use; later calls cost an atomic load.
    static std::unique_ptr<GaussRule> cache[129];
    static std::once_flag once[129];
    std::call_once(once[n], [n] { cache[n] = std::make_unique<GaussRule>(compute(n)); });
    return *cache[n];
}

}  // namespace nearfield
