#pragma once
// Test support: a small planar light field built in memory (S at 0.3 m, M at 1.05 m, 6 × 5 S
// and 7 × 6 M functions of degree p), coefficients lo + u·(hi − lo) from Rng(seed): lo ≥ 0 a
// non-negative file, lo < 0 negative lobes. The M basis's spacing and origin are the caller's.
#include "nearfield/light_field.h"
#include "nearfield/rng.h"

namespace nearfield_test {

inline nearfield::LightField synthetic_field(int p, unsigned seed, double lo, double hi,
                                             double m_spacing, double m_origin_s,
                                             double m_origin_t) {
    nearfield::NflFile file;
    nearfield::NflHeader& h = file.header;
    h.planar = {0.3, 1.05};
    h.basis_s = {p, {{0.05, 0.05}}, {{-0.125, -0.1}}, {{6, 5}}};
    h.basis_m = {p, {{m_spacing, m_spacing}}, {{m_origin_s, m_origin_t}}, {{7, 6}}};
    nearfield::NflCoefficients& c = file.coefficients;
    c.width = h.mosaic_width();
    c.height = h.mosaic_height();
    c.channels = 1;
    c.data.resize(std::size_t(c.width * c.height));
    nearfield::Rng rng(seed);
    for (float& v : c.data) v = float(lo + rng.uniform() * (hi - lo));
    return nearfield::LightField(std::move(file));
}

}  // namespace nearfield_test
