#include "nearfield/dual.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "nearfield/error.h"
#include "nearfield/gram.h"

namespace nearfield {

ExactDual::ExactDual(int degree, double spacing, std::size_t count)
    : m_chol(gram_matrix<double>(degree, spacing, count)) {}

void ExactDual::apply_blocked(double* data, std::size_t outer, std::size_t inner) const {
    m_chol.solve_blocked(data, outer, inner);
}

std::vector<double> exact_inverse_row(int degree, double spacing, std::size_t count,
                                      std::size_t row) {
    if (row >= count) throw InvalidArgument("row", "< count", std::to_string(row));
    BandedCholesky<double> chol(gram_matrix<double>(degree, spacing, count));
    std::vector<double> e(count, 0.0);
    e[row] = 1.0;
    chol.solve(e.data());
    return e;
}

namespace {

// Half-width of the window of G around row i from which that row of G⁻¹ is computed.
// Entries of G⁻¹ decay geometrically away from the diagonal (≈0.43 per step for p = 2,
// ≈0.83 for p = 9); beyond the window they are below 1e-17 relative, so the windowed
// inverse equals the full one to round-off while costing O(W·p) instead of O(N·p).
std::size_t inverse_window(int degree, int taps) {
    return std::size_t(taps) + 40 + 30 * std::size_t(degree) * std::size_t(degree);
}

}  // namespace

TapDual::TapDual(int degree, double spacing, std::size_t count, int taps, bool renormalise)
    : m_taps(taps), m_renormalise(renormalise) {
    if (taps < 1) throw InvalidArgument("taps", ">= 1", std::to_string(taps));
    const std::size_t w = inverse_window(degree, taps);
    m_rows.resize(count);
    // Exact row sums of G⁻¹: G⁻¹·1.
    std::vector<double> rowsum(count, 1.0);
    BandedCholesky<double>(gram_matrix<double>(degree, spacing, count)).solve(rowsum.data());

    std::vector<std::size_t> order;
    for (std::size_t i = 0; i < count; ++i) {
        const std::size_t lo = i > w ? i - w : 0;
        const std::size_t hi = std::min(count - 1, i + w);
        const std::size_t n = hi - lo + 1;
        // Interior rows share their window's Gram matrix; factoring per row keeps the code
        // simple and costs O(W·p), well below the apply cost the benchmark measures.
        BandedCholesky<double> chol(gram_matrix<double>(degree, spacing, n));
        std::vector<double> e(n, 0.0);
        e[i - lo] = 1.0;
        chol.solve(e.data());

        order.resize(n);
        std::iota(order.begin(), order.end(), std::size_t(0));
        const std::size_t keep = std::min<std::size_t>(std::size_t(taps), n);
        auto offset = [&](std::size_t j) { return j > i - lo ? j - (i - lo) : (i - lo) - j; };
        std::partial_sort(order.begin(), order.begin() + std::ptrdiff_t(keep), order.end(),
                          [&](std::size_t a, std::size_t b) {
                              const double fa = std::fabs(e[a]), fb = std::fabs(e[b]);
                              if (fa != fb) return fa > fb;
                              if (offset(a) != offset(b)) return offset(a) < offset(b);
                              return a < b;
                          });
        DualRow& r = m_rows[i];
        double sum = 0.0;
        for (std::size_t q = 0; q < keep; ++q) {
            r.index.push_back(lo + order[q]);
            r.weight.push_back(e[order[q]]);
            sum += e[order[q]];
        }
        if (renormalise && sum != 0.0) {
            const double s = rowsum[i] / sum;
            for (double& x : r.weight) x *= s;
        }
    }
}

void TapDual::apply_blocked(double* data, std::size_t outer, std::size_t inner) const {
    const std::size_t n = m_rows.size();
    std::vector<double> in(n * inner);
    for (std::size_t o = 0; o < outer; ++o) {
        double* block = data + o * n * inner;
        std::copy(block, block + n * inner, in.begin());
        for (std::size_t i = 0; i < n; ++i) {
            const DualRow& r = m_rows[i];
            double* out = block + i * inner;
            if (inner == 1) {
                double s = 0.0;
                for (std::size_t q = 0; q < r.index.size(); ++q) s += r.weight[q] * in[r.index[q]];
                *out = s;
                continue;
            }
            std::fill(out, out + inner, 0.0);
            for (std::size_t q = 0; q < r.index.size(); ++q) {
                const double wq = r.weight[q];
                const double* src = in.data() + r.index[q] * inner;
                for (std::size_t c = 0; c < inner; ++c) out[c] += wq * src[c];
            }
        }
    }
}

std::string TapDual::description() const {
    return "taps=" + std::to_string(m_taps) + (m_renormalise ? ",renormalised" : "");
}

std::unique_ptr<DualOperator> make_dual(const std::string& method, int degree, double spacing,
                                        std::size_t count) {
    if (method == "exact") return std::make_unique<ExactDual>(degree, spacing, count);
    const std::string prefix = "taps=";
    if (method.compare(0, prefix.size(), prefix) == 0) {
        std::string rest = method.substr(prefix.size());
        bool renorm = false;
        const std::string suffix = ",renormalised";
        if (rest.size() > suffix.size() &&
            rest.compare(rest.size() - suffix.size(), suffix.size(), suffix) == 0) {
            renorm = true;
            rest.resize(rest.size() - suffix.size());
        }
        char* end = nullptr;
        const long k = std::strtol(rest.c_str(), &end, 10);
        if (!rest.empty() && end && *end == '\0' && k >= 1 && k <= 100000)
            return std::make_unique<TapDual>(degree, spacing, count, int(k), renorm);
    }
    throw InvalidArgument("dual", "'exact', 'taps=K' or 'taps=K,renormalised' with K >= 1",
                          "'" + method + "'");
}

void apply_along_axis(const DualOperator& op, double* data, const std::vector<std::size_t>& shape,
                      int axis) {
    const AxisLayout l = axis_layout(shape, axis);
    if (l.n != op.size())
        throw InvalidArgument("axis " + std::to_string(axis), "extent " + std::to_string(op.size()),
                              std::to_string(l.n));
    op.apply_blocked(data, l.outer, l.inner);
}

}  // namespace nearfield
