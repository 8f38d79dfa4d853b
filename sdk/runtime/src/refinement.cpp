#include "nearfield/refinement.h"

#include <cmath>
#include <string>

#include "nearfield/error.h"

namespace nearfield {

namespace {

struct Split {
    std::size_t outer = 1, inner = 1;
};

Split split(const std::array<std::size_t, 4>& shape, int axis) {
    if (axis < 0 || axis > 3) throw InvalidArgument("axis", "0 … 3", std::to_string(axis));
    Split s;
    for (int a = 0; a < axis; ++a) s.outer *= shape[std::size_t(a)];
    for (int a = axis + 1; a < 4; ++a) s.inner *= shape[std::size_t(a)];
    return s;
}

}  // namespace

UniformBSpline refined_basis(const UniformBSpline& c) {
    const int p = c.degree();
    return UniformBSpline(p, 0.5 * c.spacing(), c.origin() - 0.25 * (p + 1) * c.spacing(),
                          2 * c.count() + std::size_t(p));
}

std::vector<double> refinement_weights(int degree) {
    std::vector<double> w(std::size_t(degree) + 2);
    double binomial = 1.0;
    for (int k = 0; k <= degree + 1; ++k) {
        w[std::size_t(k)] = std::ldexp(binomial, -degree);
        binomial = binomial * (degree + 1 - k) / (k + 1);
    }
    return w;
}

std::vector<double> refine_axis(const std::vector<double>& coarse,
                                std::array<std::size_t, 4>& shape, int axis, int degree) {
    const Split s = split(shape, axis);
    const std::size_t n = shape[std::size_t(axis)], nf = 2 * n + std::size_t(degree);
    if (coarse.size() != s.outer * n * s.inner)
        throw InvalidArgument("coarse", "an array of the shape", std::to_string(coarse.size()));
    const std::vector<double> w = refinement_weights(degree);
    std::vector<double> fine(s.outer * nf * s.inner, 0.0);
    for (std::size_t o = 0; o < s.outer; ++o)
        for (std::size_t i = 0; i < n; ++i) {
            const double* src = coarse.data() + (o * n + i) * s.inner;
            for (std::size_t k = 0; k < w.size(); ++k) {
                double* dst = fine.data() + (o * nf + 2 * i + k) * s.inner;
                for (std::size_t r = 0; r < s.inner; ++r) dst[r] += w[k] * src[r];
            }
        }
    shape[std::size_t(axis)] = nf;
    return fine;
}

std::vector<double> restrict_axis(const std::vector<double>& fine,
                                  std::array<std::size_t, 4>& shape, int axis, int degree) {
    const Split s = split(shape, axis);
    const std::size_t nf = shape[std::size_t(axis)];
    if (nf < std::size_t(degree) + 2 || (nf - std::size_t(degree)) % 2 != 0)
        throw InvalidArgument("fine axis", "2N + degree functions", std::to_string(nf));
    const std::size_t n = (nf - std::size_t(degree)) / 2;
    if (fine.size() != s.outer * nf * s.inner)
        throw InvalidArgument("fine", "an array of the shape", std::to_string(fine.size()));
    const std::vector<double> w = refinement_weights(degree);
    std::vector<double> coarse(s.outer * n * s.inner, 0.0);
    for (std::size_t o = 0; o < s.outer; ++o)
        for (std::size_t i = 0; i < n; ++i) {
            double* dst = coarse.data() + (o * n + i) * s.inner;
            for (std::size_t k = 0; k < w.size(); ++k) {
                const double* src = fine.data() + (o * nf + 2 * i + k) * s.inner;
                for (std::size_t r = 0; r < s.inner; ++r) dst[r] += w[k] * src[r];
            }
        }
    shape[std::size_t(axis)] = n;
    return coarse;
}

}  // namespace nearfield
