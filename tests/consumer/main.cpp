// Links the installed SDK, projects a constant onto a quadratic B-spline basis through its
// exact dual and checks that the interior coefficients come back as 1.
#include <cmath>
#include <cstdio>
#include <vector>

#include <nearfield/bspline.h>
#include <nearfield/dual.h>

int main() {
    const std::size_t n = 200;
    const double h = 0.0455;
    std::vector<double> c(n, h);  // ⟨1, Φ_j⟩ = h
    nearfield::ExactDual(2, h, n).apply_blocked(c.data(), 1, 1);
    const double err = std::fabs(c[n / 2] - 1.0);
    std::printf("consumer: nearfield::sdk linked; constant through the exact dual: error %.2e\n", err);
    return err < 1e-12 ? 0 : 1;
}
