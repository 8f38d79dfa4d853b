// Links the installed SDK: projects a constant onto a quadratic B-spline basis through its
// exact dual (the interior coefficients must come back as 1), then does next-event
// estimation at a shading point through the public light-source API and checks it against
// the SDK's own irradiance quadrature within 3 standard errors.
#include <nearfield/bspline.h>
#include <nearfield/dual.h>
#include <nearfield/light_source.h>
#include <nearfield/rng.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

namespace {

// A small planar light field with negative lobes, built in memory.
std::shared_ptr<const nearfield::LightField> small_field() {
    nearfield::NflFile file;
    nearfield::NflHeader& h = file.header;
    h.planar = {0.3, 1.05};
    h.basis_s = {2, {{0.05, 0.05}}, {{-0.125, -0.1}}, {{6, 5}}};
    h.basis_m = {2, {{0.06, 0.06}}, {{-0.18, -0.15}}, {{7, 6}}};
    file.coefficients.width = h.mosaic_width();
    file.coefficients.height = h.mosaic_height();
    file.coefficients.channels = 1;
    file.coefficients.data.resize(std::size_t(file.coefficients.width * file.coefficients.height));
    nearfield::Rng rng(21);
    for (float& v : file.coefficients.data) v = float(rng.uniform() * 1.5 - 0.5);
    return std::make_shared<const nearfield::LightField>(std::move(file));
}

}  // namespace

int main() {
    const std::size_t n = 200;
    const double h = 0.0455;
    std::vector<double> c(n, h);  // ⟨1, Φ_j⟩ = h
    nearfield::ExactDual(2, h, n).apply_blocked(c.data(), 1, 1);
    const double err = std::fabs(c[n / 2] - 1.0);
    std::printf(
        "consumer: nearfield::runtime linked; constant through the exact dual: error %.2e\n", err);

    // NEE at x on a tilted surface: mean of L cos θ / pdf over N samples.
    const auto lf = small_field();
    const nearfield::LightSource light(lf);
    const nearfield::Vec3 x{0.02, 0.01, 1.5}, normal = nearfield::normalize({0.3, 0.0, -1.0});
    nearfield::Rng rng(5);
    const int N = 20000;
    double s = 0, s2 = 0;
    for (int i = 0; i < N; ++i) {
        const double u[2] = {rng.uniform(), rng.uniform()};
        const nearfield::LiSample q = light.sample_li(x, u);
        const double f =
            q.pdf > 0 ? q.radiance * std::max(0.0, nearfield::dot(normal, q.wi)) / q.pdf : 0.0;
        s += f;
        s2 += f * f;
    }
    const double mean = s / N, se = std::sqrt((s2 / N - mean * mean) / N),
                 ref = lf->irradiance(x, normal);
    const bool nee_ok = std::fabs(mean - ref) < 3 * se;
    std::printf("consumer: NEE at a shading point: %.6g +- %.2g (1 s.e.), quadrature %.6g: %s\n",
                mean, se, ref, nee_ok ? "within 3 s.e." : "OUTSIDE 3 s.e.");
    return err < 1e-12 && nee_ok ? 0 : 1;
}
