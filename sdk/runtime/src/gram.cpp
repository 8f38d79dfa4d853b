#include "nearfield/gram.h"

#include <string>

#include "nearfield/bspline.h"
#include "nearfield/error.h"

namespace nearfield {

std::vector<double> gram_entries(int degree, double spacing) {
    if (degree < 0 || degree > kMaxDegree)
        throw InvalidArgument("degree", "0…9", std::to_string(degree));
    std::vector<double> e(std::size_t(degree) + 1);
    for (int k = 0; k <= degree; ++k)
        e[std::size_t(k)] = spacing * cardinal_bspline(2 * degree + 1, k);
    return e;
}

template <typename T>
SymmetricBandMatrix<T> gram_matrix(int degree, double spacing, std::size_t count) {
    const std::vector<double> e = gram_entries(degree, spacing);
    SymmetricBandMatrix<T> g;
    g.n = count;
    g.bandwidth = degree;
    g.band.assign(count * std::size_t(degree + 1), T(0));
    for (std::size_t i = 0; i < count; ++i)
        for (int k = 0; k <= degree && std::size_t(k) <= i; ++k) g.at(i, k) = T(e[std::size_t(k)]);
    return g;
}

template SymmetricBandMatrix<double> gram_matrix<double>(int, double, std::size_t);
template SymmetricBandMatrix<long double> gram_matrix<long double>(int, double, std::size_t);

double gram_condition_limit(int degree) {
    const std::vector<double> e = gram_entries(degree, 1.0);
    double at0 = e[0], atpi = e[0];
    for (int k = 1; k <= degree; ++k) {
        at0 += 2.0 * e[std::size_t(k)];
        atpi += (k % 2 ? -2.0 : 2.0) * e[std::size_t(k)];
    }
    return at0 / atpi;
}

}  // namespace nearfield
