#pragma once
/// \file dual.h
/// The dual step of the projection (the report's section 3.3): measurements taken through
/// the primary basis Φ are inner products c_j = ⟨f, Φ_j⟩; the basis coefficients are
/// L = G⁻¹·c. ExactDual solves with the banded Cholesky factor (O(N·p) per line, no
/// truncation). TapDual keeps the report's approximation: each row of G⁻¹ truncated to
/// its K largest taps, optionally rescaled so the taps sum to the exact row sum.

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "nearfield/banded_cholesky.h"
#include "nearfield/ndarray.h"

namespace nearfield {

/// A linear operator on lines of length size(), applied in place along the middle axis of
/// a [outer][n][inner] array.
class DualOperator {
  public:
    virtual ~DualOperator() = default;
    virtual std::size_t size() const noexcept = 0;
    /// Apply in place to `outer` blocks of size() rows of `inner` contiguous values.
    virtual void apply_blocked(double* data, std::size_t outer, std::size_t inner) const = 0;
    /// Short description for provenance: "exact", "taps=14", "taps=14,renormalised".
    virtual std::string description() const = 0;
};

/// G⁻¹ by banded Cholesky: exact to round-off.
class ExactDual : public DualOperator {
  public:
    ExactDual(int degree, double spacing, std::size_t count);
    std::size_t size() const noexcept override { return m_chol.size(); }
    void apply_blocked(double* data, std::size_t outer, std::size_t inner) const override;
    std::string description() const override { return "exact"; }
    const BandedCholesky<double>& factor() const noexcept { return m_chol; }

  private:
    BandedCholesky<double> m_chol;
};

/// One truncated row of G⁻¹: column indices and weights.
struct DualRow {
    std::vector<std::size_t> index;
    std::vector<double> weight;
};

/// Row i of G⁻¹ (all N entries) computed exactly; O(N·p). For tests and tap selection.
std::vector<double> exact_inverse_row(int degree, double spacing, std::size_t count,
                                      std::size_t row);

/// The report's K-tap dual: row i keeps the K entries of G⁻¹ of largest magnitude (ties
/// broken towards the smaller offset |i−j|, then the lower index); with `renormalise` the
/// kept taps are scaled so their sum equals the exact row sum, which makes the operator
/// exact on a constant signal away from the borders.
class TapDual : public DualOperator {
  public:
    TapDual(int degree, double spacing, std::size_t count, int taps, bool renormalise);
    std::size_t size() const noexcept override { return m_rows.size(); }
    void apply_blocked(double* data, std::size_t outer, std::size_t inner) const override;
    std::string description() const override;
    int taps() const noexcept { return m_taps; }
    const DualRow& row(std::size_t i) const { return m_rows.at(i); }

  private:
    std::vector<DualRow> m_rows;
    int m_taps;
    bool m_renormalise;
};

/// Build "exact" or "taps=K" (optionally ",renormalised") from its description string.
/// Throws InvalidArgument on anything else.
std::unique_ptr<DualOperator> make_dual(const std::string& method, int degree, double spacing,
                                        std::size_t count);

/// Apply `op` in place along axis `axis` of a row-major array of the given shape (rank
/// 1…4). Throws InvalidArgument when op.size() differs from the axis extent.
void apply_along_axis(const DualOperator& op, double* data, const std::vector<std::size_t>& shape,
                      int axis);

}  // namespace nearfield
