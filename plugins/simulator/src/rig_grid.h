#pragma once
// Private: how many filter positions the rigs need so that the basis is complete over a
// footprint ±half_width (shared by the planar and the cylindrical presets).
#include <cmath>
#include <string>

#include "nearfield/error.h"

namespace nearfield::detail {

// A degree-p basis of spacing h is complete on [c_0 + (p−1)h/2, c_(N−1) − (p−1)h/2]: the
// smallest centred N for which that holds ±half_width, plus `margin` positions on each side
// (the rigs' filter_margin; negative is refused by name).
inline int positions_covering(double half_width, double spacing, int degree, int margin) {
    if (margin < 0)
        throw InvalidArgument("filter_margin", "a number of positions >= 0",
                              std::to_string(margin));
    return int(std::ceil((2 * half_width + (degree - 1) * spacing) / spacing)) + 1 + 2 * margin;
}

}  // namespace nearfield::detail
