#include "nearfield/nonnegative.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "nearfield/cancel.h"
#include "nearfield/error.h"
#include "nearfield/gram.h"
#include "nearfield/parallel.h"
#include "nearfield/progress.h"
#include "nearfield/refinement.h"
#include "nearfield/size_limit.h"
#include "nearfield/threads.h"

namespace nearfield {

namespace {

// y = G·x along the middle axis of a [outer][n][inner] array (G symmetric banded), the
// outer blocks and runs of inner columns shared out to the threads.
void band_multiply_blocked(const SymmetricBandMatrix<double>& g, const double* x, double* y,
                           std::size_t outer, std::size_t inner, int threads) {
    const std::size_t n = g.n;
    const int p = g.bandwidth;
    constexpr std::size_t kRun = 2048;
    const std::size_t runs = (inner + kRun - 1) / kRun;
    parallel_chunks(outer * runs, threads, [&](int, std::uint64_t task) {
        const std::size_t o = std::size_t(task) / runs, c0 = (std::size_t(task) % runs) * kRun;
        const std::size_t c1 = std::min(inner, c0 + kRun);
        const double* xb = x + o * n * inner;
        double* yb = y + o * n * inner;
        for (std::size_t i = 0; i < n; ++i) {
            double* row = yb + i * inner;
            const double d = g.at(i, 0);
            const double* xi = xb + i * inner;
            for (std::size_t c = c0; c < c1; ++c) row[c] = d * xi[c];
            for (int k = 1; k <= p; ++k) {
                if (i >= std::size_t(k)) {
                    const double w = g.at(i, k);
                    const double* xp = xb + (i - std::size_t(k)) * inner;
                    for (std::size_t c = c0; c < c1; ++c) row[c] += w * xp[c];
                }
                if (i + std::size_t(k) < n) {
                    const double w = g.at(i + std::size_t(k), k);
                    const double* xn = xb + (i + std::size_t(k)) * inner;
                    for (std::size_t c = c0; c < c1; ++c) row[c] += w * xn[c];
                }
            }
        }
    });
}

// Contiguous lines (the last axis): one band multiply per line.
void band_multiply_lines(const SymmetricBandMatrix<double>& g, const double* x, double* y,
                         std::size_t lines, int threads) {
    const std::size_t n = g.n;
    constexpr std::size_t kLines = 256;
    parallel_chunks((lines + kLines - 1) / kLines, threads, [&](int, std::uint64_t task) {
        const std::size_t l1 = std::min(lines, (std::size_t(task) + 1) * kLines);
        for (std::size_t l = std::size_t(task) * kLines; l < l1; ++l)
            g.multiply(x + l * n, y + l * n);
    });
}

double dot(const double* a, const double* b, std::size_t n) {
    double s[4] = {0, 0, 0, 0};
    std::size_t i = 0;
    for (; i + 4 <= n; i += 4)
        for (int k = 0; k < 4; ++k) s[k] += a[i + std::size_t(k)] * b[i + std::size_t(k)];
    for (; i < n; ++i) s[0] += a[i] * b[i];
    return (s[0] + s[1]) + (s[2] + s[3]);
}

}  // namespace

KroneckerGram::KroneckerGram(std::array<SymmetricBandMatrix<double>, 4> factors,
                             std::array<std::size_t, 4> shape, int threads)
    : m_factors(std::move(factors)), m_shape(shape), m_size(1), m_threads(threads) {
    for (int a = 0; a < 4; ++a) {
        if (m_factors[std::size_t(a)].n != shape[std::size_t(a)] || shape[std::size_t(a)] == 0)
            throw InvalidArgument("gram factor " + std::to_string(a),
                                  "order " + std::to_string(shape[std::size_t(a)]),
                                  std::to_string(m_factors[std::size_t(a)].n));
        m_size *= shape[std::size_t(a)];
    }
}

void KroneckerGram::multiply(const double* x, double* y, std::vector<double>& scratch) const {
    scratch.resize(m_size);
    const std::size_t n0 = m_shape[0], n1 = m_shape[1], n2 = m_shape[2], n3 = m_shape[3];
    // x →(axis 3) y →(axis 2) scratch →(axis 1) y →(axis 0) scratch, then scratch → y.
    band_multiply_lines(m_factors[3], x, y, n0 * n1 * n2, m_threads);
    band_multiply_blocked(m_factors[2], y, scratch.data(), n0 * n1, n3, m_threads);
    band_multiply_blocked(m_factors[1], scratch.data(), y, n0, n2 * n3, m_threads);
    band_multiply_blocked(m_factors[0], y, scratch.data(), 1, n1 * n2 * n3, m_threads);
    std::copy(scratch.begin(), scratch.end(), y);
}

double KroneckerGram::largest_eigenvalue() const {
    double product = 1.0;
    for (const auto& g : m_factors) {
        std::vector<double> v(g.n, 1.0), w(g.n);
        double lambda = 0.0;
        for (int it = 0; it < 10000; ++it) {
            g.multiply(v.data(), w.data());
            const double norm = std::sqrt(dot(w.data(), w.data(), g.n));
            const double next = norm / std::sqrt(dot(v.data(), v.data(), g.n));
            for (std::size_t i = 0; i < g.n; ++i) v[i] = w[i] / norm;
            const bool done = std::fabs(next - lambda) <= 1e-12 * next;
            lambda = next;
            if (done) break;
        }
        // The Rayleigh quotient of the last iterate never exceeds λ_max; 1e-9 above it
        // keeps the step 1/λ safe against the iteration's last digits.
        product *= lambda * (1.0 + 1e-9);
    }
    return product;
}

double project_nonnegative_sum(double* y, std::size_t n, double total) {
    if (!(total > 0) || !std::isfinite(total))
        throw InvalidArgument("total", "a finite sum > 0", std::to_string(total));
    // τ with Σ max(y_i − τ, 0) = total: start left of the root (τ₀ = (Σy − total)/n gives
    // Σ max(y − τ₀, 0) ≥ Σ(y − τ₀) = total), then Newton steps on the convex, decreasing,
    // piecewise-linear left side, τ ← (Σ_{y>τ} y − total)/#{y > τ}: τ grows monotonically
    // and stops when the set {y > τ} no longer changes (Michelot 1986).
    double sum = 0.0;
    for (std::size_t i = 0; i < n; ++i) sum += y[i];
    double tau = (sum - total) / double(n);
    for (int pass = 0; pass < 200; ++pass) {
        double s = 0.0;
        std::size_t k = 0;
        for (std::size_t i = 0; i < n; ++i)
            if (y[i] > tau) s += y[i], ++k;
        const double next = (s - total) / double(k);
        if (!(next > tau)) break;
        tau = next;
    }
    for (std::size_t i = 0; i < n; ++i) y[i] = std::max(y[i] - tau, 0.0);
    return tau;
}

NonnegativeReport nonnegative_projection(const KroneckerGram& g, const double* b, double* c,
                                         const NonnegativeSettings& s) {
    const auto t0 = std::chrono::steady_clock::now();
    check_nonnegative_settings(s);
    const std::size_t n = g.size();
    NonnegativeReport rep;
    rep.method = NonnegativeMethod::LeastSquares;
    double flux = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        flux += c[i];
        rep.min_exact = i ? std::min(rep.min_exact, c[i]) : c[i];
        rep.negative_exact += c[i] < 0;
    }
    if (s.keep_flux && !(flux > 0))
        throw InvalidArgument(
            "flux",
            "a light field whose exact projection has a positive flux (sum of coefficients > 0)",
            std::to_string(flux));
    const std::vector<double> exact(c, c + n);
    rep.objective_exact = -0.5 * dot(b, exact.data(), n);  // ½cᵀGc − bᵀc with Gc = b
    auto project = [&](double* v) {
        if (s.keep_flux)
            project_nonnegative_sum(v, n, flux);
        else
            for (std::size_t i = 0; i < n; ++i) v[i] = std::max(v[i], 0.0);
    };
    const double step = 1.0 / g.largest_eigenvalue();
    // The start: the exact dual clipped at 0 and, with keep_flux, scaled to the flux. (Its
    // Euclidean projection onto the feasible set is a poor start for a signed field: the
    // threshold τ that removes the negative lobes' share of the flux zeroes nearly every
    // coefficient, measured 1,602,791 of 1,603,080 for the headlight.)
    std::vector<double> x(exact), y, grad(n), next(n), scratch;
    double positive = 0.0;
    for (double& v : x) positive += (v = std::max(v, 0.0));
    if (s.keep_flux)
        for (double& v : x) v *= flux / positive;
    y = x;
    double t = 1.0, residual = 0.0;
    int it = 0;
    // The residual at y, ‖P(y − step·∇f(y)) − y‖ / ‖y‖, costs nothing extra: next is that point.
    // Progress per iteration (the cap: a converged solve ends early); Ctrl-C and other
    // cancellations (cancel.h) stop the solve between iterations.
    Progress bar("non-negative projection", std::uint64_t(s.iterations), "iterations");
    const std::atomic<bool>* cancel = current_cancel_flag();
    for (; it < s.iterations; ++it, bar.add(1)) {
        check_cancelled(cancel, "non-negative projection");
        g.multiply(y.data(), grad.data(), scratch);
        for (std::size_t i = 0; i < n; ++i) next[i] = y[i] - step * (grad[i] - b[i]);
        project(next.data());
        double moved = 0.0, restart = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
            const double d = next[i] - y[i];
            moved += d * d;
            restart += (y[i] - next[i]) * (next[i] - x[i]);
        }
        residual = std::sqrt(moved / std::max(dot(next.data(), next.data(), n), 1e-300));
        // Adaptive restart: when the momentum points against the gradient step, drop it.
        if (restart > 0) t = 1.0;
        const double t_next = 0.5 * (1.0 + std::sqrt(1.0 + 4.0 * t * t));
        const double beta = restart > 0 ? 0.0 : (t - 1.0) / t_next;
        for (std::size_t i = 0; i < n; ++i) {
            const double xi = next[i];
            y[i] = xi + beta * (xi - x[i]);
            x[i] = xi;
        }
        // The extrapolated y may leave the feasible set; the gradient step projects again.
        t = t_next;
        if (s.on_progress && (it % 10 == 0)) s.on_progress(it, residual);
        if (residual <= s.tolerance) {
            ++it;
            break;
        }
    }
    // The residual of the returned point x itself, and the figures of the report.
    g.multiply(x.data(), grad.data(), scratch);
    for (std::size_t i = 0; i < n; ++i) next[i] = x[i] - step * (grad[i] - b[i]);
    project(next.data());
    double moved = 0.0;
    for (std::size_t i = 0; i < n; ++i) moved += (next[i] - x[i]) * (next[i] - x[i]);
    rep.residual = std::sqrt(moved / std::max(dot(x.data(), x.data(), n), 1e-300));
    rep.converged = rep.residual <= s.tolerance;
    rep.iterations = it;
    rep.objective = 0.5 * dot(x.data(), grad.data(), n) - dot(b, x.data(), n);
    for (std::size_t i = 0; i < n; ++i) next[i] = x[i] - exact[i];
    g.multiply(next.data(), grad.data(), scratch);
    const double norm_exact = dot(b, exact.data(), n);
    rep.distance_l2 = norm_exact > 0
                          ? std::sqrt(std::max(dot(next.data(), grad.data(), n), 0.0) / norm_exact)
                          : 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        c[i] = x[i];
        rep.zero += x[i] == 0.0;
    }
    if (s.on_progress) s.on_progress(it, rep.residual);
    rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return rep;
}

NonnegativeMethod nonnegative_method(const std::string& name) {
    if (name == "rl") return NonnegativeMethod::RichardsonLucy;
    if (name == "l2") return NonnegativeMethod::LeastSquares;
    if (name == "pg") return NonnegativeMethod::ProjectedGradient;
    throw InvalidArgument(
        "method", "'rl' (Richardson-Lucy), 'pg' (projected gradient) or 'l2' (least squares)",
        "'" + name + "'");
}

const char* to_string(NonnegativeMethod m) noexcept {
    switch (m) {
        case NonnegativeMethod::RichardsonLucy:
            return "rl";
        case NonnegativeMethod::ProjectedGradient:
            return "pg";
        case NonnegativeMethod::LeastSquares:
            break;
    }
    return "l2";
}

NonnegativeWeight nonnegative_weight(const std::string& name) {
    if (name == "gram") return NonnegativeWeight::InverseGram;
    if (name == "none") return NonnegativeWeight::None;
    throw InvalidArgument("weight", "'gram' (the coarse inverse Gram matrix) or 'none'",
                          "'" + name + "'");
}

const char* to_string(NonnegativeWeight w) noexcept {
    return w == NonnegativeWeight::InverseGram ? "gram" : "none";
}

namespace {
// The parts of a refinement's name and their axes (u, v, s, t), the planes first.
struct RefinePart {
    const char* name;
    std::array<bool, 4> axes;
};
constexpr RefinePart kRefineParts[] = {
    {"s", {{true, true, false, false}}},   {"m", {{false, false, true, true}}},
    {"su", {{true, false, false, false}}}, {"sv", {{false, true, false, false}}},
    {"ms", {{false, false, true, false}}}, {"mt", {{false, false, false, true}}},
};
}  // namespace

void set_refinement(NonnegativeSettings& s, const std::string& which) {
    const char* expected =
        "'all', 'none', or parts joined by '+': 's', 'm', 'su', 'sv', 'ms', 'mt'";
    if (which == "all" || which == "none") {
        s.refine.fill(which == "all");
        return;
    }
    std::array<bool, 4> axes{};
    std::size_t start = 0;
    while (true) {
        const std::size_t end = std::min(which.find('+', start), which.size());
        const std::string part = which.substr(start, end - start);
        bool known = false;
        for (const RefinePart& p : kRefineParts)
            if (part == p.name) {
                known = true;
                for (int a = 0; a < 4; ++a) axes[std::size_t(a)] |= p.axes[std::size_t(a)];
            }
        if (!known) throw InvalidArgument("refine", expected, "'" + which + "'");
        if (end == which.size()) break;
        start = end + 1;
    }
    s.refine = axes;
}

std::string refinement_name(const std::array<bool, 4>& axes) {
    if (axes[0] && axes[1] && axes[2] && axes[3]) return "all";
    if (!axes[0] && !axes[1] && !axes[2] && !axes[3]) return "none";
    std::string name;
    auto add = [&name](const char* part) { name += (name.empty() ? "" : "+") + std::string(part); };
    if (axes[0] && axes[1])
        add("s");
    else if (axes[0] || axes[1])
        add(axes[0] ? "su" : "sv");
    if (axes[2] && axes[3])
        add("m");
    else if (axes[2] || axes[3])
        add(axes[2] ? "ms" : "mt");
    return name;
}

std::string refinement_name(const NonnegativeSettings& s) { return refinement_name(s.refine); }

void check_nonnegative_settings(const NonnegativeSettings& s) {
    // Every method's numbers, whichever method runs: a NaN tolerance given to the default
    // RL solver (which has no tolerance) was accepted and recorded.
    if (!(s.tolerance > 0) || !std::isfinite(s.tolerance))
        throw InvalidArgument("tolerance", "a finite value > 0", message_number(s.tolerance));
    if (s.iterations < 0) throw InvalidArgument("iterations", ">= 0", std::to_string(s.iterations));
    if (s.max_iterations < 0)
        throw InvalidArgument("max_iterations", ">= 0", std::to_string(s.max_iterations));
    thread_count(s.threads);  // refused outside 0…kMaxThreads
}

namespace {

KroneckerGram gram_of(const std::array<UniformBSpline, 4>& b, int threads) {
    std::array<std::size_t, 4> shape{};
    for (int a = 0; a < 4; ++a) shape[std::size_t(a)] = b[std::size_t(a)].count();
    return KroneckerGram({gram_matrix(b[0].degree(), b[0].spacing(), b[0].count()),
                          gram_matrix(b[1].degree(), b[1].spacing(), b[1].count()),
                          gram_matrix(b[2].degree(), b[2].spacing(), b[2].count()),
                          gram_matrix(b[3].degree(), b[3].spacing(), b[3].count())},
                         shape, threads);
}

double h4(const std::array<UniformBSpline, 4>& b) {
    return b[0].spacing() * b[1].spacing() * b[2].spacing() * b[3].spacing();
}

// The refinement of the chosen axes: which, the fine bases, and Rᵀ over all of them.
struct Refinement {
    std::array<bool, 4> axis{};
    std::array<UniformBSpline, 4> fine;
    std::array<std::size_t, 4> coarse_shape{}, fine_shape{};

    std::vector<double> up(std::vector<double> v) const {  // Rᵀ: coarse coefficients → fine
        std::array<std::size_t, 4> shape = coarse_shape;
        for (int a = 0; a < 4; ++a)
            if (axis[std::size_t(a)]) v = refine_axis(v, shape, a, fine[std::size_t(a)].degree());
        return v;
    }
};

Refinement make_refinement(const std::array<UniformBSpline, 4>& bases,
                           const NonnegativeSettings& s) {
    auto count = [&](const std::array<bool, 4>& axes) {
        std::size_t n = 1;
        for (int a = 0; a < 4; ++a) {
            const std::size_t c = bases[std::size_t(a)].count();
            n *= axes[std::size_t(a)] ? 2 * c + std::size_t(bases[std::size_t(a)].degree()) : c;
        }
        return n;
    };
    // Over the cap: M's axes are left out first (s before t, the cut-off's axis), then S's.
    std::array<bool, 4> axes = s.refine;
    for (int a : {2, 3, 1, 0})
        if (axes[std::size_t(a)] && count(axes) > s.max_coefficients) axes[std::size_t(a)] = false;
    Refinement r{axes, bases, {{}}, {{}}};
    for (int a = 0; a < 4; ++a) {
        const std::size_t i = std::size_t(a);
        if (r.axis[i]) r.fine[i] = refined_basis(bases[i]);
        r.coarse_shape[i] = bases[i].count();
        r.fine_shape[i] = r.fine[i].count();
    }
    return r;
}

// A matrix applied along one axis of a 4-D array, by rows of consecutive non-zeros.
struct AxisOperator {
    struct Row {
        std::size_t first = 0;
        std::vector<double> values;
    };
    std::vector<Row> rows;  // output index → the input indices first … first + size − 1
    std::size_t in = 0;

    AxisOperator transposed() const {
        std::vector<std::vector<double>> dense(in, std::vector<double>(rows.size(), 0.0));
        for (std::size_t i = 0; i < rows.size(); ++i)
            for (std::size_t k = 0; k < rows[i].values.size(); ++k)
                dense[rows[i].first + k][i] = rows[i].values[k];
        return from_dense(dense, rows.size());
    }
    static AxisOperator from_dense(const std::vector<std::vector<double>>& dense, std::size_t in) {
        AxisOperator op;
        op.in = in;
        for (const auto& r : dense) {
            std::size_t lo = 0, hi = r.size();
            while (lo < hi && r[lo] == 0.0) ++lo;
            while (hi > lo && r[hi - 1] == 0.0) --hi;
            op.rows.push_back({lo, std::vector<double>(r.begin() + std::ptrdiff_t(lo),
                                                       r.begin() + std::ptrdiff_t(hi))});
        }
        return op;
    }
    // out = M·x along `axis` of `shape` (updated to the output extent); out holds at least
    // the output's size and is not x. Blocked over the axes after `axis`: each task makes
    // every output row of one (outer index, block of inner elements), so the block's input
    // rows (~in × 2 KB) stay in cache while the row's taps read them (issue 13's demo: the
    // unblocked loop read each input row once per tap from memory, 5× slower on 35M
    // coefficients). Each output element is written once, by assignment: no zeroing pass.
    void apply(const double* x, double* out, std::array<std::size_t, 4>& shape, int axis,
               int threads) const {
        std::size_t outer = 1, inner = 1;
        for (int a = 0; a < axis; ++a) outer *= shape[std::size_t(a)];
        for (int a = axis + 1; a < 4; ++a) inner *= shape[std::size_t(a)];
        const std::size_t n_out = rows.size(), block = std::min<std::size_t>(inner, 256);
        const std::size_t blocks = (inner + block - 1) / block, tasks = outer * blocks;
        // About 2^16 multiply-adds of output per chunk of tasks.
        const std::size_t group = std::max<std::size_t>(
            1, (std::size_t(1) << 16) / std::max<std::size_t>(1, n_out * block));
        parallel_chunks((tasks + group - 1) / group, threads, [&](int, std::uint64_t chunk) {
            const std::size_t end = std::min(tasks, (std::size_t(chunk) + 1) * group);
            for (std::size_t task = std::size_t(chunk) * group; task < end; ++task) {
                const std::size_t o = task / blocks, c0 = (task % blocks) * block,
                                  c1 = std::min(inner, c0 + block);
                const double* src = x + o * in * inner;
                for (std::size_t i = 0; i < n_out; ++i) {
                    const Row& r = rows[i];
                    double* dst = out + (o * n_out + i) * inner;
                    if (r.values.empty()) {
                        std::fill(dst + c0, dst + c1, 0.0);
                        continue;
                    }
                    const double* s0 = src + r.first * inner;
                    const double w0 = r.values[0];
                    for (std::size_t c = c0; c < c1; ++c) dst[c] = w0 * s0[c];
                    for (std::size_t k = 1; k < r.values.size(); ++k) {
                        const double w = r.values[k];
                        const double* sk = s0 + k * inner;
                        for (std::size_t c = c0; c < c1; ++c) dst[c] += w * sk[c];
                    }
                }
            }
        });
        shape[std::size_t(axis)] = n_out;
    }
};

// ⟨Φ_coarse,i, Φ_fine,j⟩ = Σ_k w_k·G_f[2i + k][j] on a refined axis, the Gram matrix on
// another: the measurement operator A = R·G_f, one axis at a time.
AxisOperator measurement_axis(const UniformBSpline& coarse, const UniformBSpline& fine,
                              bool refined) {
    const SymmetricBandMatrix<double> g = gram_matrix(fine.degree(), fine.spacing(), fine.count());
    const std::size_t nf = fine.count(), nc = coarse.count();
    auto gram = [&](std::size_t a, std::size_t b) {
        const std::size_t hi = std::max(a, b), d = hi - std::min(a, b);
        return d <= std::size_t(g.bandwidth) ? g.at(hi, int(d)) : 0.0;
    };
    const std::vector<double> w = refinement_weights(fine.degree());
    std::vector<std::vector<double>> dense(nc, std::vector<double>(nf, 0.0));
    for (std::size_t i = 0; i < nc; ++i)
        for (std::size_t j = 0; j < nf; ++j) {
            if (!refined) {
                dense[i][j] = gram(i, j);
                continue;
            }
            for (std::size_t k = 0; k < w.size(); ++k) dense[i][j] += w[k] * gram(2 * i + k, j);
        }
    return AxisOperator::from_dense(dense, nf);
}

// The measurement operator A = R·G_f (fine coefficients → coarse inner products) and its
// transpose, axis by axis, with the buffers they work in, and the start of both
// measurement-fitting methods.
struct Measurement {
    Refinement ref;
    std::array<AxisOperator, 4> down, up;  // A = ⊗ down_a (fine → coarse), Aᵀ = ⊗ up_a
    std::size_t n = 0, nf = 1;             // coarse and fine sizes
    std::array<int, 4> order{};            // the axes in the order A applies them
    int threads = 0;
    // Fine → coarse and coarse → fine one axis at a time, in `order` (the refined axes where
    // they shrink the array most), ping-ponging between two buffers sized for the
    // largest intermediate (allocated once: fresh 10^8-byte arrays each step cost as much
    // in page faults as the arithmetic). Measured on the demo's headlight (35M coefficients,
    // 2 cores): 20 RL iterations in 50 s before, 27 s after, the same coefficients bit for bit.
    std::vector<double> ping, pong;

    Measurement(const std::array<UniformBSpline, 4>& bases, const NonnegativeSettings& s)
        : ref(make_refinement(bases, s)), threads(s.threads) {
        for (int a = 0; a < 4; ++a) {
            const std::size_t i = std::size_t(a);
            down[i] = measurement_axis(bases[i], ref.fine[i], ref.axis[i]);
            up[i] = down[i].transposed();
        }
        n = 1;
        for (std::size_t e : ref.coarse_shape) n *= e;
        for (std::size_t e : ref.fine_shape) nf *= e;
        // The solvers hold about five arrays of the fine size (the iterate, Aᵀ1 or the
        // gradient, the two work buffers, the start): checked before any is allocated.
        check_array_size("max_coefficients", nf, 5 * sizeof(double), "refined coefficients");
        // The refined axes first in A (each halves the array the later axes work on) and
        // last in Aᵀ (each doubles it): on the headlight preset refined on S (1.5·10⁸ fine,
        // 3.5·10⁷ coarse coefficients) the passes read 2.9·10⁸ values an A instead of
        // 5.2·10⁸ in the fixed order t, s, v, u.
        for (int a = 0; a < 4; ++a) order[std::size_t(a)] = a;
        std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
            return ref.axis[std::size_t(a)] && !ref.axis[std::size_t(b)];
        });
        std::size_t largest = std::max(n, nf);
        std::array<std::size_t, 4> shape = ref.fine_shape;
        for (int a : order) {
            shape[std::size_t(a)] = down[std::size_t(a)].rows.size();
            largest = std::max(largest, shape[0] * shape[1] * shape[2] * shape[3]);
        }
        shape = ref.coarse_shape;
        for (int k = 3; k >= 0; --k) {
            const int a = order[std::size_t(k)];
            shape[std::size_t(a)] = up[std::size_t(a)].rows.size();
            largest = std::max(largest, shape[0] * shape[1] * shape[2] * shape[3]);
        }
        ping.resize(largest);
        pong.resize(largest);
    }
    // Each returns the buffer that holds its result (ping or pong; the next call reuses it).
    std::vector<double>& A(const double* x) {
        std::array<std::size_t, 4> shape = ref.fine_shape;
        down[std::size_t(order[0])].apply(x, ping.data(), shape, order[0], threads);
        std::vector<double>*from = &ping, *to = &pong;
        for (std::size_t k = 1; k < 4; ++k) {
            const int a = order[k];
            down[std::size_t(a)].apply(from->data(), to->data(), shape, a, threads);
            std::swap(from, to);
        }
        return *from;
    }
    std::vector<double>& At(const double* y) {
        std::array<std::size_t, 4> shape = ref.coarse_shape;
        up[std::size_t(order[3])].apply(y, ping.data(), shape, order[3], threads);
        std::vector<double>*from = &ping, *to = &pong;
        for (int k = 2; k >= 0; --k) {
            const int a = order[std::size_t(k)];
            up[std::size_t(a)].apply(from->data(), to->data(), shape, a, threads);
            std::swap(from, to);
        }
        return *from;
    }
    // The start: the exact dual put on the fine basis (Rᵀ·c, the same function) and clipped
    // at 0. It keeps the exact dual's sharpness where it is positive, and for RL a
    // coefficient that starts at 0 stays 0 (the update is multiplicative): the ringing's
    // negative lobes become zeros, not light. Measured on the headlight (docs/NONNEGATIVE.md)
    // against the earlier start b / G·1 (the measurements as coefficients, positive and
    // blurred): at 1.2 m the lit-region maximum 9.17% instead of 10.3% (the exact dual
    // 8.94%), at 3 m 48.9% instead of 50.2%, from the same 20 RL iterations. A field whose
    // clipped dual is empty everywhere (nothing positive) starts from b / G·1 instead.
    std::vector<double> start(const std::array<UniformBSpline, 4>& bases, const double* b,
                              const double* exact) const {
        std::vector<double> x = ref.up(std::vector<double>(exact, exact + n));
        double positive = 0.0;
        for (double& v : x) v = std::max(v, 0.0), positive += v;
        if (positive > 0) return x;
        const KroneckerGram coarse = gram_of(bases, threads);
        std::vector<double> ones(n, 1.0), g1(n), scratch;
        coarse.multiply(ones.data(), g1.data(), scratch);
        x.assign(n, 0.0);
        for (std::size_t i = 0; i < n; ++i) x[i] = g1[i] > 0 ? std::max(b[i], 0.0) / g1[i] : 0.0;
        return ref.up(std::move(x));
    }
};

// Sums over n elements of f(i) in fixed chunks of 2^15, each chunk's partial sums stored by
// its index and added in chunk order: the same bits for any thread count (parallel.h).
// f(i, acc) adds to acc[0 … K−1].
template <std::size_t K, typename F>
std::array<double, K> chunked_sums(std::size_t n, int threads, F f) {
    constexpr std::size_t kChunk = std::size_t(1) << 15;
    const std::size_t chunks = (n + kChunk - 1) / kChunk;
    std::vector<std::array<double, K>> part(chunks);
    parallel_chunks(chunks, threads, [&](int, std::uint64_t c) {
        std::array<double, K> acc{};
        const std::size_t i1 = std::min(n, (std::size_t(c) + 1) * kChunk);
        for (std::size_t i = std::size_t(c) * kChunk; i < i1; ++i) f(i, acc);
        part[std::size_t(c)] = acc;
    });
    std::array<double, K> total{};
    for (const auto& p : part)
        for (std::size_t k = 0; k < K; ++k) total[k] += p[k];
    return total;
}

// Richardson–Lucy on the fine basis with A = R·G_f: c ← c · Aᵀ(b / A·c) / Aᵀ1.
NonnegativeField richardson_lucy(const std::array<UniformBSpline, 4>& bases, const double* b_in,
                                 const double* exact, double flux, const NonnegativeSettings& s) {
    Measurement M(bases, s);
    const std::size_t n = M.n, nf = M.nf;
    std::vector<double> ones(n, 1.0), b(b_in, b_in + n);
    // Negative measurements (camera noise) are no light: RL models b as non-negative.
    for (double& v : b) v = std::max(v, 0.0);
    double b2 = 0.0;
    for (double v : b) b2 += v * v;
    NonnegativeField out{M.ref.fine, M.start(bases, b.data(), exact), {}};
    const std::vector<double>& all_ones = M.At(ones.data());
    const std::vector<double> at1(all_ones.begin(), all_ones.begin() + std::ptrdiff_t(nf));
    std::vector<double>& x = out.coefficients;
    NonnegativeReport& rep = out.report;
    rep.method = NonnegativeMethod::RichardsonLucy;
    std::vector<double> ratio(n);
    Progress bar("non-negative projection", std::uint64_t(s.iterations), "iterations");
    const std::atomic<bool>* cancel = current_cancel_flag();  // checked each iteration
    for (int it = 0; it < s.iterations; ++it, bar.add(1)) {
        check_cancelled(cancel, "non-negative projection");
        const std::vector<double>& t = M.A(x.data());
        // The element-wise passes on the threads too (serial, they were a third of an
        // iteration on 1.5·10⁸ coefficients); the residual's sum in fixed chunks.
        const double r2 = chunked_sums<1>(n, s.threads, [&](std::size_t i, auto& acc) {
            acc[0] += (t[i] - b[i]) * (t[i] - b[i]);
            ratio[i] = t[i] > 0 ? b[i] / t[i] : 0.0;
        })[0];
        const double residual = b2 > 0 ? std::sqrt(r2 / b2) : 0.0;
        const std::vector<double>& q = M.At(ratio.data());
        constexpr std::uint64_t kChunk = std::uint64_t(1) << 16;
        parallel_chunks((nf + kChunk - 1) / kChunk, s.threads, [&](int, std::uint64_t c) {
            const std::size_t i1 = std::min<std::size_t>(nf, (c + 1) * kChunk);
            for (std::size_t i = std::size_t(c * kChunk); i < i1; ++i)
                x[i] = at1[i] > 0 ? x[i] * q[i] / at1[i] : 0.0;
        });
        rep.iterations = it + 1;
        if (s.on_progress && it % 5 == 0) s.on_progress(it, residual);
    }
    {
        const std::vector<double>& t = M.A(x.data());
        double r2 = 0.0;
        for (std::size_t i = 0; i < n; ++i) r2 += (t[i] - b[i]) * (t[i] - b[i]);
        rep.residual = b2 > 0 ? std::sqrt(r2 / b2) : 0.0;
    }
    // RL keeps Σ (Aᵀ1)·c = Σ b, which is the flux only where A·1 is uniform; one factor sets
    // the exact projection's flux.
    double sum = 0.0;
    for (double v : x) sum += v;
    rep.flux_scale = sum > 0 ? flux / (sum * h4(M.ref.fine)) : 0.0;
    for (double& v : x) {
        v *= rep.flux_scale;
        rep.zero += v == 0.0;
    }
    rep.measurement_residual = rep.residual;
    rep.converged = true;
    return out;
}

// The banded Cholesky factors of the coarse Gram matrix, one per axis, applied as
// G_c⁻¹ = ⊗ G_a⁻¹ to a coarse array in place: each line's solve is independent, so the
// outer blocks are shared out to the threads without changing a bit.
struct CoarseInverse {
    std::vector<BandedCholesky<double>> chol;
    std::array<std::size_t, 4> shape{};
    int threads = 0;

    CoarseInverse(const std::array<UniformBSpline, 4>& b, int t) : threads(t) {
        for (int a = 0; a < 4; ++a) {
            const UniformBSpline& B = b[std::size_t(a)];
            chol.emplace_back(gram_matrix(B.degree(), B.spacing(), B.count()));
            shape[std::size_t(a)] = B.count();
        }
    }
    void solve(double* data) const {
        for (int a = 3; a >= 0; --a) {
            std::size_t outer = 1, inner = 1;
            for (int k = 0; k < a; ++k) outer *= shape[std::size_t(k)];
            for (int k = a + 1; k < 4; ++k) inner *= shape[std::size_t(k)];
            const std::size_t len = shape[std::size_t(a)] * inner;
            const BandedCholesky<double>& c = chol[std::size_t(a)];
            if (outer == 1) {
                c.solve_blocked(data, 1, inner);
                continue;
            }
            const std::size_t group = std::max<std::size_t>(1, (std::size_t(1) << 15) / len);
            parallel_chunks((outer + group - 1) / group, threads, [&](int, std::uint64_t task) {
                const std::size_t o1 = std::min(outer, (std::size_t(task) + 1) * group);
                for (std::size_t o = std::size_t(task) * group; o < o1; ++o)
                    c.solve_blocked(data + o * len, 1, inner);
            });
        }
    }
};

// An upper bound of λ_max(A_aᵀ W_a A_a) on one axis (W_a = G_a⁻¹ or 1): its largest absolute
// row sum (Gershgorin), from the dense nf × nf matrix (a few hundred functions an axis). For
// W = 1 the entries are ≥ 0 and the bound is the interior symbol at frequency 0, which is
// λ_max within the border's share.
double axis_lipschitz(const AxisOperator& down, const UniformBSpline& coarse, bool weighted) {
    const std::size_t nc = down.rows.size(), nf = down.in;
    std::vector<double> a(nc * nf, 0.0);  // dense A_a, row-major [coarse][fine]
    for (std::size_t i = 0; i < nc; ++i)
        for (std::size_t k = 0; k < down.rows[i].values.size(); ++k)
            a[i * nf + down.rows[i].first + k] = down.rows[i].values[k];
    std::vector<double> wa = a;
    if (weighted)
        BandedCholesky<double>(gram_matrix(coarse.degree(), coarse.spacing(), coarse.count()))
            .solve_blocked(wa.data(), 1, nf);
    double bound = 0.0;
    std::vector<double> row(nf);
    for (std::size_t i = 0; i < nf; ++i) {
        std::fill(row.begin(), row.end(), 0.0);
        for (std::size_t k = 0; k < nc; ++k) {
            const double v = a[k * nf + i];
            if (v == 0.0) continue;
            for (std::size_t j = 0; j < nf; ++j) row[j] += v * wa[k * nf + j];
        }
        double sum = 0.0;
        for (double v : row) sum += std::fabs(v);
        bound = std::max(bound, sum);
    }
    return bound;
}

// The threshold τ of the projection onto {x ≥ 0, Σx = total}, x_i = max(y_i − τ, 0), as
// project_nonnegative_sum finds it (Michelot's monotone Newton steps from the left of the
// root) but on a shrinking copy: τ only grows, so a value at or below τ never counts
// again, and after the first full pass each step reads only the values still above τ
// (the few passes over 10⁷ fine coefficients would cost as much as the gradient).
double simplex_threshold(const std::vector<double>& y, double total, std::vector<double>& keep) {
    double sum = 0.0;
    for (double v : y) sum += v;
    double tau = (sum - total) / double(y.size());
    keep.clear();
    for (double v : y)
        if (v > tau) keep.push_back(v);
    for (int pass = 0; pass < 200 && !keep.empty(); ++pass) {
        double s = 0.0;
        for (double v : keep) s += v;
        const double next = (s - total) / double(keep.size());
        if (!(next > tau)) break;
        tau = next;
        std::size_t k = 0;
        for (double v : keep)
            if (v > tau) keep[k++] = v;
        keep.resize(k);
    }
    return tau;
}

// Projected gradient on the fine basis: minimise f(c) = ½(A·c − b)ᵀW(A·c − b) subject to
// c ≥ 0 and Σc·h_f⁴ = the exact projection's flux, W = G_c⁻¹ (the L² distance between the
// field's coarse projection and the exact one) or 1 (the measurements), by FISTA with
// adaptive restart, step 1/L with L = Π_a λ_max-bound(A_aᵀW_aA_a) (A and W are Kronecker
// products). Stops when the projected-gradient residual ‖c − P(c − ∇f(c)/L)‖₂ / ‖c‖₂ of
// the iterate it returns is at most the tolerance (P the projection onto the feasible set),
// or at the iteration cap. The flux is a constraint, not a final factor: the measurements
// fix it only up to the border functions (the coarse basis is no partition of unity
// there), and a factor after convergence undid the optimality (measured on the small
// disk: the residual 1e-4 at the solution, 6.5e-3 after the factor 0.98).
//
// The set {c ≥ 0, Σc = F} is not a box, so its projection is a threshold τ, found in
// serial sums (simplex_threshold): the result does not depend on the threads.
NonnegativeField projected_gradient(const std::array<UniformBSpline, 4>& bases, const double* b,
                                    const double* exact, double flux,
                                    const NonnegativeSettings& s) {
    // The settings are checked by nonnegative_field, the only caller.
    Measurement M(bases, s);
    const std::size_t n = M.n, nf = M.nf;
    const int threads = s.threads;
    const bool weighted = s.weight == NonnegativeWeight::InverseGram;
    const CoarseInverse W(bases, threads);
    double lipschitz = 1.0;
    for (int a = 0; a < 4; ++a)
        lipschitz *= axis_lipschitz(M.down[std::size_t(a)], bases[std::size_t(a)], weighted);
    const double step = 1.0 / lipschitz;
    // bᵀWb: W·b is the exact dual itself when weighted.
    double bwb = 0.0, b2 = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        bwb += b[i] * (weighted ? exact[i] : b[i]);
        b2 += b[i] * b[i];
    }
    NonnegativeField out{M.ref.fine, M.start(bases, b, exact), {}};
    NonnegativeReport& rep = out.report;
    rep.method = NonnegativeMethod::ProjectedGradient;
    std::vector<double>& x = out.coefficients;
    // Σc on the fine basis for the exact flux; the start (the clipped dual) scaled to it.
    const double total = flux / h4(M.ref.fine);
    {
        double sum = 0.0;
        for (double v : x) sum += v;
        for (double& v : x) v = sum > 0 ? v * total / sum : total / double(nf);
    }
    std::vector<double> y = x, z(nf), r(n), keep;
    keep.reserve(nf);
    // z = P(v − step·g) in place of z (v, g, z of size nf): the threshold, then max(· − τ, 0).
    auto project_step = [&](const std::vector<double>& v, const std::vector<double>& g) {
        parallel_chunks((nf + 32767) / 32768, threads, [&](int, std::uint64_t c) {
            const std::size_t i1 = std::min(nf, (std::size_t(c) + 1) * 32768);
            for (std::size_t i = std::size_t(c) * 32768; i < i1; ++i) z[i] = v[i] - step * g[i];
        });
        const double tau = simplex_threshold(z, total, keep);
        parallel_chunks((nf + 32767) / 32768, threads, [&](int, std::uint64_t c) {
            const std::size_t i1 = std::min(nf, (std::size_t(c) + 1) * 32768);
            for (std::size_t i = std::size_t(c) * 32768; i < i1; ++i)
                z[i] = std::max(z[i] - tau, 0.0);
        });
    };
    // ∇f at v into the buffer returned (M's ping or pong); r holds W·(A·v − b) and the
    // misfit's ‖A·v − b‖² and (A·v − b)ᵀW(A·v − b) come back in *sq.
    auto gradient = [&](const double* v, std::array<double, 2>* sq) -> std::vector<double>& {
        const std::vector<double>& av = M.A(v);
        for (std::size_t i = 0; i < n; ++i) r[i] = av[i] - b[i];
        double rr = 0.0;
        for (std::size_t i = 0; i < n; ++i) rr += r[i] * r[i];
        if (weighted) W.solve(r.data());
        if (sq) {
            double rwr = 0.0;
            const std::vector<double>& a2 = av;  // A·v is still there: r = W(Av − b)
            for (std::size_t i = 0; i < n; ++i) rwr += (a2[i] - b[i]) * r[i];
            *sq = {rr, rwr};
        }
        return M.At(r.data());
    };
    // The stated residual at x itself (one more gradient), and the misfit there.
    auto state = [&](const std::vector<double>& v) {
        std::array<double, 2> sq{};
        project_step(v, gradient(v.data(), &sq));
        const auto m = chunked_sums<2>(nf, threads, [&](std::size_t i, std::array<double, 2>& a) {
            const double d = z[i] - v[i];
            a[0] += d * d;
            a[1] += v[i] * v[i];
        });
        rep.residual = std::sqrt(m[0] / std::max(m[1], 1e-300));
        rep.measurement_residual = b2 > 0 ? std::sqrt(sq[0] / b2) : 0.0;
        rep.objective = 0.5 * sq[1];
        rep.objective_exact = 0.0;  // the exact dual fits: A·Rᵀc_exact = b
        rep.misfit = bwb > 0 ? std::sqrt(std::max(sq[1], 0.0) / bwb) : 0.0;
    };
    double t = 1.0;
    int it = 0;
    bool done = false;
    Progress bar("non-negative projection", std::uint64_t(s.max_iterations), "iterations");
    const std::atomic<bool>* cancel = current_cancel_flag();
    for (; it < s.max_iterations && !done; ++it, bar.add(1)) {
        check_cancelled(cancel, "non-negative projection");
        // z = P(y − step·∇f(y)); the residual at y comes free (z is its step), and
        // O'Donoghue & Candès's gradient restart: momentum against the step is dropped.
        project_step(y, gradient(y.data(), nullptr));
        const auto m = chunked_sums<3>(nf, threads, [&](std::size_t i, std::array<double, 3>& a) {
            const double zi = z[i];
            const double d = zi - y[i];
            a[0] += d * d;
            a[1] += zi * zi;
            a[2] += -d * (zi - x[i]);
        });
        const double residual = std::sqrt(m[0] / std::max(m[1], 1e-300));
        if (m[2] > 0) t = 1.0;
        const double t_next = 0.5 * (1.0 + std::sqrt(1.0 + 4.0 * t * t));
        const double beta = m[2] > 0 ? 0.0 : (t - 1.0) / t_next;
        t = t_next;
        parallel_chunks((nf + 32767) / 32768, threads, [&](int, std::uint64_t c) {
            const std::size_t i1 = std::min(nf, (std::size_t(c) + 1) * 32768);
            for (std::size_t i = std::size_t(c) * 32768; i < i1; ++i) {
                y[i] = z[i] + beta * (z[i] - x[i]);
                x[i] = z[i];
            }
        });
        if (s.on_progress && it % 5 == 0) s.on_progress(it, residual);
        // Near the tolerance at y, the residual of x itself decides (x is what is returned).
        if (residual <= s.tolerance) {
            state(x);
            done = rep.residual <= s.tolerance;
        }
    }
    // The report of the point returned; its flux is the constraint's (the factor is 1 to
    // rounding, applied so that Σc·h⁴ is the exact flux to the last digits, as RL's).
    double sum = 0.0;
    for (double v : x) sum += v;
    rep.flux_scale = sum > 0 ? flux / (sum * h4(M.ref.fine)) : 0.0;
    for (double& v : x) v *= rep.flux_scale;
    state(x);
    for (double v : x) rep.zero += v == 0.0;
    rep.iterations = it;
    rep.converged = rep.residual <= s.tolerance;
    return out;
}

// Least squares on the (refined) basis: the exact field is Rᵀ·c there too, and its inner
// products with the fine basis are G_f·Rᵀ·c.
NonnegativeField least_squares(const std::array<UniformBSpline, 4>& bases, const double* exact,
                               const NonnegativeSettings& s) {
    const Refinement ref = make_refinement(bases, s);
    const KroneckerGram fine = gram_of(ref.fine, s.threads);
    std::size_t n = 1;
    for (const auto& basis : bases) n *= basis.count();
    NonnegativeField out{ref.fine, ref.up(std::vector<double>(exact, exact + n)), {}};
    std::vector<double> bf(out.coefficients.size()), scratch;
    fine.multiply(out.coefficients.data(), bf.data(), scratch);
    out.report = nonnegative_projection(fine, bf.data(), out.coefficients.data(), s);
    return out;
}

}  // namespace

NonnegativeField nonnegative_field(const std::array<UniformBSpline, 4>& bases, const double* b,
                                   const double* exact, const NonnegativeSettings& s) {
    const auto t0 = std::chrono::steady_clock::now();
    check_nonnegative_settings(s);
    std::size_t n = 1;
    for (const auto& basis : bases) n *= basis.count();
    double sum = 0.0, lo = n ? exact[0] : 0.0;
    std::size_t negative = 0;
    for (std::size_t i = 0; i < n; ++i) {
        sum += exact[i];
        lo = std::min(lo, exact[i]);
        negative += exact[i] < 0;
    }
    const double flux = sum * h4(bases);
    if (!(flux > 0))
        throw InvalidArgument(
            "flux",
            "a light field whose exact projection has a positive flux (sum of coefficients > 0)",
            std::to_string(flux));
    NonnegativeField out = s.method == NonnegativeMethod::RichardsonLucy
                               ? richardson_lucy(bases, b, exact, flux, s)
                           : s.method == NonnegativeMethod::ProjectedGradient
                               ? projected_gradient(bases, b, exact, flux, s)
                               : least_squares(bases, exact, s);
    for (std::size_t a = 0; a < 4; ++a)
        out.report.refined[a] = out.bases[a].count() != bases[a].count();
    out.report.min_exact = lo;
    out.report.negative_exact = negative;
    if (s.on_progress) s.on_progress(out.report.iterations, out.report.residual);
    out.report.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

void record_solver(const NonnegativeReport& r, Provenance& pv) {
    pv.nonnegative_method = to_string(r.method);
    pv.nonnegative_iterations = r.iterations;
    pv.nonnegative_residual = r.residual;
    pv.nonnegative_converged = r.converged;
    pv.nonnegative_measurement_residual = r.measurement_residual;
}

}  // namespace nearfield
