#pragma once
/// \file ndarray.h
/// Row-major shapes of rank 1…4 and the [outer][n][inner] view of one axis, through which
/// every separable operation (duals, filters) is applied to 2D and 4D arrays.

#include <cstddef>
#include <vector>

namespace nearfield {

/// How an axis of a row-major array splits it: `outer` blocks of `n` rows of `inner`
/// contiguous elements.
struct AxisLayout {
    std::size_t outer = 1;
    std::size_t n = 1;
    std::size_t inner = 1;
};

/// Layout of axis `axis` of a row-major array of the given shape. Throws InvalidArgument
/// when axis is out of range or the shape is empty.
AxisLayout axis_layout(const std::vector<std::size_t>& shape, int axis);

/// Product of the shape's extents, checked for overflow (throws InvalidArgument).
std::size_t element_count(const std::vector<std::size_t>& shape);

}  // namespace nearfield
