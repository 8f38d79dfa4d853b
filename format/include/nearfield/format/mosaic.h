#pragma once
/// \file mosaic.h
/// The one place that knows how a .nfl file lays out its coefficients (SPEC.md §1): a
/// mosaic of nm × nn tiles, one per filter basis function (m, n), each tile nk × nl pixels,
/// one per screen basis function (k, l), channels interleaved:
///     x = m·nk + k,  y = n·nl + l,  value = data[(y·W + x)·C + c],  W = nm·nk.
/// Computations work in block order instead, per channel [m][n][k][l] with l fastest
/// (the runtime's evaluation reads contiguous l); these convert between the two.

#include <cstdint>

#include "nearfield/format/header.h"

namespace nearfield {

/// The counts (nm, nn, nk, nl) of `h`: basis_s (u, v on the plane S), then basis_m (s, t on M).
struct BlockCounts {
    std::int64_t nm = 0, nn = 0, nk = 0, nl = 0;
    std::int64_t per_channel() const { return nm * nn * nk * nl; }
};
BlockCounts block_counts(const NflHeader& h);

/// A mosaic sized for `h` from `channels` blocks of per_channel() values each, channel
/// after channel (value of channel c at block index ((m·nn + n)·nk + k)·nl + l). Values are
/// rounded to float.
NflCoefficients mosaic_from_blocks(const NflHeader& h, const double* blocks, int channels);

/// Mosaic rows y0 … y1 − 1 of a file with header `h` (`rows`: its channels interleaved, as
/// read_nfl_rows hands them) into `out[c]` (per_channel() floats each, block order) for
/// every channel c. Indices unchecked: y0 ≤ y1 ≤ mosaic_height().
void blocks_from_mosaic_rows(const NflHeader& h, const float* rows, std::int64_t y0,
                             std::int64_t y1, float* const* out);

/// Channel `c` of a mosaic sized for `h` into `out` (per_channel() floats) in block order.
/// Throws InvalidArgument if the mosaic's sizes do not match `h` or `c` is not a channel.
void blocks_from_mosaic(const NflHeader& h, const NflCoefficients& co, int c, float* out);

}  // namespace nearfield
