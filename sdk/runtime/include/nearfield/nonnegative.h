#pragma once
/// \file nonnegative.h
/// The non-negative projection (docs/NONNEGATIVE.md): coefficients c ≥ 0 of a tensor
/// B-spline basis, so that the light field is ≥ 0 everywhere (the B-splines are), with the
/// flux of the exact projection. Three methods, chosen between by measurement:
///
/// - Richardson–Lucy (the default): the measurements b (inner products of the light field
///   with the primary basis, what the converter and the ray projection compute before the
///   dual) are modelled as b = A·c, A = R·G_f, for coefficients c on the basis refined
///   once on each chosen axis (refinement.h: R maps fine to coarse inner products, G_f is
///   the fine Gram matrix). The multiplicative update c ← c · Aᵀ(b / A·c) / Aᵀ1
///   (Richardson 1972, Lucy 1974) keeps c ≥ 0 and Σ(Aᵀ1)·c = Σb; it starts from the exact
///   dual on the fine basis clipped at 0 (its negative lobes become zeros, which the
///   multiplicative update keeps) and its iteration count is the regularisation. A
///   positive combination of B-splines cannot be sharper than one
///   of them, and the measured light fields are slanted sheets in (u, s) one or two
///   spacings wide: on the measurement basis itself positivity blurs the headlight's
///   cut-off; the refined basis holds it (docs/NONNEGATIVE.md has the numbers).
/// - Least squares: minimise ½·cᵀGc − bᵀc subject to c ≥ 0 and Σc = Σ G⁻¹b, the closest
///   non-negative field in L² to the exact projection, by accelerated projected gradient
///   (FISTA, Beck & Teboulle 2009) with the adaptive restart of O'Donoghue & Candès (2015),
///   step 1/λ_max(G). The projection onto {c ≥ 0, Σc = F} is c_i = max(y_i − τ, 0) with τ
///   by Newton's method on Σ max(y_i − τ, 0) = F (Michelot 1986). Measured: its optimum
///   concentrates the flux (1.6·10⁶ → 289 non-zero coefficients for the headlight) and
///   misses walls by 5–9% — the L² distance in 4-D is not what a wall sees.
/// - Projected gradient ("pg", issue 30): the model of RL, solved to optimality: minimise
///   ½(A·c − b)ᵀW(A·c − b), W = G_c⁻¹ (NonnegativeWeight::InverseGram) or 1, subject to
///   c ≥ 0 and the exact flux, by FISTA with adaptive restart from the clipped exact dual,
///   step 1/L, L = Π_a of per-axis Gershgorin bounds of A_aᵀW_aA_a (Kronecker), until the
///   relative projected-gradient residual reaches `tolerance`. It converges (80 iterations
///   on the small disk) and fits the measurements twice as closely as RL-20, but its optimum
///   on the refined basis is a worse light field at the walls (docs/NONNEGATIVE.md): the
///   fine basis has 18× the coefficients the measurements constrain, and the optimum puts
///   99% of them at 0.
///
/// All end with the flux equal to the exact projection's, Σ c·h⁴ = Σ G⁻¹b·h⁴ (LS and PG by
/// their constraint, RL by one final scale factor, measured within 1e-4 of 1).

#include <array>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "nearfield/banded_cholesky.h"
#include "nearfield/bspline.h"
#include "nearfield/format/header.h"

namespace nearfield {

/// The Gram matrix of a 4-D tensor basis, G = G_0 ⊗ G_1 ⊗ G_2 ⊗ G_3, applied without
/// forming it: one banded multiply along each axis of a row-major [n0][n1][n2][n3] array.
class KroneckerGram {
  public:
    /// Throws InvalidArgument when a factor's order differs from its axis extent.
    KroneckerGram(std::array<SymmetricBandMatrix<double>, 4> factors,
                  std::array<std::size_t, 4> shape, int threads = 0);
    std::size_t size() const noexcept { return m_size; }
    const std::array<std::size_t, 4>& shape() const noexcept { return m_shape; }
    /// y = G·x (both of size()); `scratch` is resized to size() and used as work space.
    void multiply(const double* x, double* y, std::vector<double>& scratch) const;
    /// λ_max(G) = Π λ_max(G_a), each by power iteration on the 1-D factor (relative
    /// accuracy 1e-10; the B-spline Gram matrices have non-negative entries, so the
    /// Perron vector is positive and the iteration converges from the all-ones vector).
    double largest_eigenvalue() const;

  private:
    std::array<SymmetricBandMatrix<double>, 4> m_factors;
    std::array<std::size_t, 4> m_shape;
    std::size_t m_size;
    int m_threads;
};

enum class NonnegativeMethod { RichardsonLucy, LeastSquares, ProjectedGradient };

/// "rl", "l2" or "pg" (InvalidArgument otherwise), and back.
NonnegativeMethod nonnegative_method(const std::string& name);
const char* to_string(NonnegativeMethod m) noexcept;

/// The projected gradient's misfit weight W in ½(A·c − b)ᵀW(A·c − b): the coarse inverse
/// Gram matrix ("gram": the L² distance between the field's projection onto the
/// measurement basis and the exact one) or none ("none": the measurements themselves).
enum class NonnegativeWeight { InverseGram, None };
/// "gram" or "none" (InvalidArgument otherwise), and back.
NonnegativeWeight nonnegative_weight(const std::string& name);
const char* to_string(NonnegativeWeight w) noexcept;

struct NonnegativeSettings;
/// The refinement by name into NonnegativeSettings::refine, and back: "all", "none", or
/// parts joined by '+' — "s" (both S axes, u and v), "m" (both M axes, s and t), or one
/// axis: "su", "sv", "ms", "mt" (e.g. "s+mt": S and M's t axis, the vertical one across a
/// headlight's cut-off). InvalidArgument for any other name. refinement_name gives the
/// shortest name of a set of axes ("s+mt", not "su+sv+mt").
void set_refinement(NonnegativeSettings& s, const std::string& which);
std::string refinement_name(const NonnegativeSettings& s);
/// The same name for a set of axes (u, v, s, t).
std::string refinement_name(const std::array<bool, 4>& axes);

/// The non-negative projection's solver and its stopping rules (docs/NONNEGATIVE.md).
struct NonnegativeSettings {
    /// Richardson–Lucy ("rl", the default: sharper, the paper's choice) or projected least
    /// squares ("l2").
    NonnegativeMethod method = NonnegativeMethod::RichardsonLucy;
    /// The axes (u, v on S; s, t on M) refined once (half the spacing) for the
    /// non-negative field: about 2× the coefficients per refined axis. set_refinement()
    /// sets them by name.
    std::array<bool, 4> refine{{true, true, true, true}};
    /// A refinement that would make more coefficients than this is left out an axis at a
    /// time (M's s, then t, then S's v, then u), and the report says so (its `refined`).
    /// 2^28: the small and paper presets and a TM-25 import
    /// refine all axes, the headlight preset S only (1.5·10⁸ coefficients; a solver working
    /// set of 6 GB). S is the axis that matters (docs/NONNEGATIVE.md, the headlight preset:
    /// its walls 1.3–3.3× closer to the truth refined on S, no closer refined on M alone).
    /// The working set (five arrays of doubles of the refined size) is checked against the
    /// machine's memory before it is allocated: a smaller cap is the remedy.
    std::size_t max_coefficients = std::size_t(1) << 28;
    /// RL: the number of iterations (the regularisation: each sharpens). LS: the cap.
    int iterations = 20;
    /// PG: the iteration cap (a converged solve stops earlier, on the tolerance).
    int max_iterations = 300;
    /// LS and PG: stop when the relative projected-gradient residual
    /// ‖c − P(c − ∇f(c)/L)‖₂ / ‖c‖₂ of the returned c falls to this (one full gradient step,
    /// relative to the solution; P the projection onto the feasible set, L the step's
    /// Lipschitz bound).
    double tolerance = 1e-4;
    /// PG: the misfit's weight (NonnegativeWeight).
    NonnegativeWeight weight = NonnegativeWeight::InverseGram;
    bool keep_flux = true;  ///< LS: the equality Σc = Σ G⁻¹b (else c ≥ 0 alone)
    /// 0 = hardware concurrency. Within convert and import the call's own thread count
    /// (ConvertOptions, RayProjectionSettings) replaces it.
    int threads = 0;
    /// Called every few iterations and at the end with (iteration, residual: LS its
    /// optimality residual, RL the relative measurement residual ‖A·c − b‖ / ‖b‖); may
    /// throw to stop (the exception propagates, nothing is written).
    std::function<void(int, double)> on_progress;
};

/// What the non-negative projection did.
struct NonnegativeReport {
    NonnegativeMethod method = NonnegativeMethod::RichardsonLucy;  ///< "rl", "l2" or "pg"
    int iterations = 0;                                            ///< iterations run
    /// LS and PG: the optimality (projected-gradient) residual of the returned c, the one
    /// the tolerance is on; RL: ‖A·c − b‖₂ / ‖b‖₂ (it has no optimality test).
    double residual = 0;
    bool converged = false;  ///< LS and PG: residual ≤ tolerance; RL: true (a fixed count)
    /// RL and PG: the relative measurement residual ‖A·c − b‖₂ / ‖b‖₂ of the returned c.
    double measurement_residual = 0;
    /// PG: the relative weighted misfit √((A·c − b)ᵀW(A·c − b) / bᵀWb).
    double misfit = 0;
    double objective = 0;  ///< LS: ½cᵀGc − bᵀc at the solution; PG: ½(Ac − b)ᵀW(Ac − b)
    double objective_exact = 0;  ///< LS: the same at the exact dual (the unconstrained minimum)
    double distance_l2 = 0;      ///< LS: ‖Σ(c − c_exact)Φ‖_L² / ‖Σ c_exact Φ‖_L²
    double min_exact = 0;        ///< the exact dual's smallest coefficient
    std::size_t negative_exact = 0;  ///< the exact dual's negative coefficients
    std::size_t zero = 0;            ///< coefficients of the solution that are 0
    double flux_scale = 1;           ///< RL and PG: the final factor that sets the exact flux
    std::array<bool, 4> refined{};   ///< the axes refined (u, v, s, t)
    double seconds = 0;              ///< the solve (wall clock)
};

/// Throws InvalidArgument naming the first setting out of range (a tolerance not finite > 0,
/// negative iteration counts, a thread count outside 0…kMaxThreads), whichever method is
/// chosen: the converters check the settings given even when the projection is off.
void check_nonnegative_settings(const NonnegativeSettings& s);

/// The solver's record in a file's provenance (format/SPEC.md §3): method, iterations,
/// residual, convergence and measurement residual — what `convert` and `import` write.
void record_solver(const NonnegativeReport& r, Provenance& pv);

/// A non-negative light field for one channel: its bases (refined where asked) and its
/// coefficients, row-major [u][v][s][t].
struct NonnegativeField {
    std::array<UniformBSpline, 4> bases;
    std::vector<double> coefficients;
    NonnegativeReport report;
};

/// The non-negative field of one channel from its measurements `b` (inner products with
/// the tensor basis `bases`, row-major [u][v][s][t]) and its exact dual `exact` = G⁻¹b.
/// Throws InvalidArgument when Σ exact ≤ 0 (no non-negative field has that flux) or the
/// settings are out of range.
NonnegativeField nonnegative_field(const std::array<UniformBSpline, 4>& bases, const double* b,
                                   const double* exact, const NonnegativeSettings& settings = {});

/// The least-squares problem on one basis. `b`: the inner products (size g.size());
/// `c`: on entry the exact dual G⁻¹b, on return the non-negative solution. Throws
/// InvalidArgument when keep_flux is set and Σ G⁻¹b ≤ 0 (no non-negative field has that
/// flux) or the settings are out of range.
NonnegativeReport nonnegative_projection(const KroneckerGram& g, const double* b, double* c,
                                         const NonnegativeSettings& settings = {});

/// The Euclidean projection of y (n values) onto {x ≥ 0, Σx = total}, in place; returns the
/// threshold τ with x_i = max(y_i − τ, 0). Throws InvalidArgument unless total > 0, finite.
double project_nonnegative_sum(double* y, std::size_t n, double total);

}  // namespace nearfield
