#include "nearfield/ndarray.h"

#include <limits>
#include <string>

#include "nearfield/error.h"

namespace nearfield {

AxisLayout axis_layout(const std::vector<std::size_t>& shape, int axis) {
    if (shape.empty()) throw InvalidArgument("shape", "rank >= 1", "rank 0");
    if (axis < 0 || std::size_t(axis) >= shape.size())
        throw InvalidArgument("axis", "0…" + std::to_string(shape.size() - 1),
                              std::to_string(axis));
    AxisLayout l;
    for (int a = 0; a < axis; ++a) l.outer *= shape[std::size_t(a)];
    l.n = shape[std::size_t(axis)];
    for (std::size_t a = std::size_t(axis) + 1; a < shape.size(); ++a) l.inner *= shape[a];
    return l;
}

std::size_t element_count(const std::vector<std::size_t>& shape) {
    std::size_t n = 1;
    for (std::size_t e : shape) {
        if (e != 0 && n > std::numeric_limits<std::size_t>::max() / e)
            throw InvalidArgument("shape", "element count below 2^64", "overflow");
        n *= e;
    }
    return n;
}

}  // namespace nearfield
