#pragma once
// Private: the mapping between NflHeader and OpenEXR attributes (names of SPEC.md §3).
#include <OpenEXR/ImfHeader.h>

#include <string>

#include "nearfield/format/header.h"

namespace nearfield::detail {

/// Fill `out` with the nearfield.* attributes, channels and compression of `h`.
void to_imf(const NflHeader& h, Imf::Header& out);

/// Parse the nearfield.* attributes of `in` (phase: version, unknown attributes,
/// presence and types). Sizes and values are validated afterwards by validate_header.
NflHeader from_imf(const Imf::Header& in, const std::string& file);

}  // namespace nearfield::detail
