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
    if (!(s.tolerance > 0) || !std::isfinite(s.tolerance))
        throw InvalidArgument("tolerance", "a finite value > 0", std::to_string(s.tolerance));
    if (s.iterations < 0)
        throw InvalidArgument("max_iterations", ">= 0", std::to_string(s.iterations));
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
    throw InvalidArgument("method", "'rl' (Richardson-Lucy) or 'l2' (least squares)",
                          "'" + name + "'");
}

const char* to_string(NonnegativeMethod m) noexcept {
    return m == NonnegativeMethod::RichardsonLucy ? "rl" : "l2";
}

void set_refinement(NonnegativeSettings& s, const std::string& which) {
    if (which != "all" && which != "s" && which != "m" && which != "none")
        throw InvalidArgument("refine", "'all', 's', 'm' or 'none'", "'" + which + "'");
    s.refine_s = which == "all" || which == "s";
    s.refine_m = which == "all" || which == "m";
}

std::string refinement_name(const NonnegativeSettings& s) {
    return s.refine_s ? (s.refine_m ? "all" : "s") : (s.refine_m ? "m" : "none");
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
    auto count = [&](bool rs, bool rm) {
        std::size_t n = 1;
        for (int a = 0; a < 4; ++a) {
            const bool r = a < 2 ? rs : rm;
            const std::size_t c = bases[std::size_t(a)].count();
            n *= r ? 2 * c + std::size_t(bases[std::size_t(a)].degree()) : c;
        }
        return n;
    };
    bool rs = s.refine_s, rm = s.refine_m;
    if (rm && count(rs, rm) > s.max_coefficients) rm = false;
    if (rs && count(rs, rm) > s.max_coefficients) rs = false;
    Refinement r{{{rs, rs, rm, rm}}, bases, {{}}, {{}}};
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

// Richardson–Lucy on the fine basis with A = R·G_f: c ← c · Aᵀ(b / A·c) / Aᵀ1.
NonnegativeField richardson_lucy(const std::array<UniformBSpline, 4>& bases, const double* b_in,
                                 const double* exact, double flux, const NonnegativeSettings& s) {
    const Refinement ref = make_refinement(bases, s);
    const KroneckerGram coarse = gram_of(bases, s.threads);
    std::array<AxisOperator, 4> down, up;  // A = ⊗ down_a (fine → coarse), Aᵀ = ⊗ up_a
    for (int a = 0; a < 4; ++a) {
        down[std::size_t(a)] = measurement_axis(bases[std::size_t(a)], ref.fine[std::size_t(a)],
                                                ref.axis[std::size_t(a)]);
        up[std::size_t(a)] = down[std::size_t(a)].transposed();
    }
    const std::size_t n = coarse.size();
    std::size_t nf = 1;
    for (std::size_t e : ref.fine_shape) nf *= e;
    std::vector<double> scratch, g1(n), ones(n, 1.0), b(b_in, b_in + n);
    // Negative measurements (camera noise) are no light: RL models b as non-negative.
    for (double& v : b) v = std::max(v, 0.0);
    double b2 = 0.0;
    for (double v : b) b2 += v * v;
    // The start: the exact dual put on the fine basis (Rᵀ·c, the same function) and clipped
    // at 0. It keeps the exact dual's sharpness where it is positive, and a coefficient
    // that starts at 0 stays 0 (RL is multiplicative): the ringing's negative lobes become
    // zeros, not light. Measured on the headlight (docs/NONNEGATIVE.md) against the earlier
    // start b / G·1 (the measurements as coefficients, positive and blurred): at 1.2 m the
    // lit-region maximum 9.17% instead of 10.3% (the exact dual 8.94%), at 3 m 48.9%
    // instead of 50.2%, from the same 20 iterations. A field whose clipped dual is empty
    // everywhere (nothing positive) starts from b / G·1 instead.
    std::vector<double> start = ref.up(std::vector<double>(exact, exact + n));
    double positive = 0.0;
    for (double& v : start) v = std::max(v, 0.0), positive += v;
    if (!(positive > 0)) {
        coarse.multiply(ones.data(), g1.data(), scratch);
        start.assign(n, 0.0);
        for (std::size_t i = 0; i < n; ++i) start[i] = g1[i] > 0 ? b[i] / g1[i] : 0.0;
        start = ref.up(std::move(start));
    }
    // Fine → coarse from the last axis (each step shrinks the array), coarse → fine from the
    // first (each step grows it last), ping-ponging between two buffers sized for the
    // largest intermediate (allocated once: fresh 10^8-byte arrays each step cost as much
    // in page faults as the arithmetic). Measured on the demo's headlight (35M coefficients, 2
    // cores): 20 iterations in 50 s before, 27 s after, the same coefficients bit for bit.
    std::size_t largest = std::max(n, nf);
    {
        std::array<std::size_t, 4> shape = ref.fine_shape;
        for (int a = 3; a >= 0; --a) {
            shape[std::size_t(a)] = down[std::size_t(a)].rows.size();
            largest = std::max(largest, shape[0] * shape[1] * shape[2] * shape[3]);
        }
        shape = ref.coarse_shape;
        for (int a = 0; a < 4; ++a) {
            shape[std::size_t(a)] = up[std::size_t(a)].rows.size();
            largest = std::max(largest, shape[0] * shape[1] * shape[2] * shape[3]);
        }
    }
    std::vector<double> ping(largest), pong(largest);
    // Each returns the buffer that holds its result (ping or pong).
    auto A = [&](const double* x) -> std::vector<double>& {
        std::array<std::size_t, 4> shape = ref.fine_shape;
        down[3].apply(x, ping.data(), shape, 3, s.threads);
        std::vector<double>*from = &ping, *to = &pong;
        for (int a = 2; a >= 0; --a) {
            down[std::size_t(a)].apply(from->data(), to->data(), shape, a, s.threads);
            std::swap(from, to);
        }
        return *from;
    };
    auto At = [&](const double* y) -> std::vector<double>& {
        std::array<std::size_t, 4> shape = ref.coarse_shape;
        up[0].apply(y, ping.data(), shape, 0, s.threads);
        std::vector<double>*from = &ping, *to = &pong;
        for (int a = 1; a < 4; ++a) {
            up[std::size_t(a)].apply(from->data(), to->data(), shape, a, s.threads);
            std::swap(from, to);
        }
        return *from;
    };
    NonnegativeField out{ref.fine, std::move(start), {}};
    const std::vector<double>& all_ones = At(ones.data());
    const std::vector<double> at1(all_ones.begin(), all_ones.begin() + std::ptrdiff_t(nf));
    std::vector<double>& x = out.coefficients;
    NonnegativeReport& rep = out.report;
    rep.method = NonnegativeMethod::RichardsonLucy;
    std::vector<double> ratio(n);
    Progress bar("non-negative projection", std::uint64_t(s.iterations), "iterations");
    const std::atomic<bool>* cancel = current_cancel_flag();  // checked each iteration
    for (int it = 0; it < s.iterations; ++it, bar.add(1)) {
        check_cancelled(cancel, "non-negative projection");
        const std::vector<double>& t = A(x.data());
        double r2 = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
            r2 += (t[i] - b[i]) * (t[i] - b[i]);
            ratio[i] = t[i] > 0 ? b[i] / t[i] : 0.0;
        }
        const double residual = b2 > 0 ? std::sqrt(r2 / b2) : 0.0;
        const std::vector<double>& q = At(ratio.data());
        for (std::size_t i = 0; i < nf; ++i) x[i] = at1[i] > 0 ? x[i] * q[i] / at1[i] : 0.0;
        rep.iterations = it + 1;
        if (s.on_progress && it % 5 == 0) s.on_progress(it, residual);
    }
    {
        const std::vector<double>& t = A(x.data());
        double r2 = 0.0;
        for (std::size_t i = 0; i < n; ++i) r2 += (t[i] - b[i]) * (t[i] - b[i]);
        rep.residual = b2 > 0 ? std::sqrt(r2 / b2) : 0.0;
    }
    // RL keeps Σ (Aᵀ1)·c = Σ b, which is the flux only where A·1 is uniform; one factor sets
    // the exact projection's flux.
    double sum = 0.0;
    for (double v : x) sum += v;
    rep.flux_scale = sum > 0 ? flux / (sum * h4(ref.fine)) : 0.0;
    for (double& v : x) {
        v *= rep.flux_scale;
        rep.zero += v == 0.0;
    }
    rep.converged = true;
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
    if (s.iterations < 0) throw InvalidArgument("iterations", ">= 0", std::to_string(s.iterations));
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
                               : least_squares(bases, exact, s);
    out.report.refined_s = out.bases[0].count() != bases[0].count();
    out.report.refined_m = out.bases[2].count() != bases[2].count();
    out.report.min_exact = lo;
    out.report.negative_exact = negative;
    if (s.on_progress) s.on_progress(out.report.iterations, out.report.residual);
    out.report.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

}  // namespace nearfield
