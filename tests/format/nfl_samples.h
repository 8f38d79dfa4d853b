#pragma once
// Small valid .nfl headers and coefficient arrays shared by the format tests and the
// corrupt-corpus generator.
#include <cmath>
#include <random>
#include <string>

#include "nearfield/format/header.h"

namespace nearfield_test {

inline nearfield::NflHeader planar_header(int ns_u = 3, int ns_v = 2, int nm_s = 4, int nm_t = 3) {
    nearfield::NflHeader h;
    h.configuration = nearfield::Configuration::Planar;
    h.planar = {0.30, 1.05};
    h.basis_s = {2, {{0.0455, 0.0455}}, {{-0.0455, -0.02275}}, {{ns_u, ns_v}}};
    h.basis_m = {2, {{0.01638, 0.01638}}, {{-0.6, -0.5}}, {{nm_s, nm_t}}};
    h.channels = {"Y"};
    h.units = nearfield::Units::Radiometric;
    h.provenance.software = "nearfield tests";
    h.provenance.dual_method = "exact";
    h.provenance.created_utc = "2026-01-01T00:00:00Z";  // fixed: the corpus is reproducible
    return h;
}

inline nearfield::NflHeader cylindrical_header() {
    nearfield::NflHeader h = planar_header(5, 3, 7, 2);
    h.configuration = nearfield::Configuration::Cylindrical;
    h.cylindrical.radius_s_m = 0.70;
    h.cylindrical.radius_m_m = 1.00;
    return h;
}

/// Coefficients with a 1:50,000 range, negative lobes and distinct values.
inline nearfield::NflCoefficients coefficients_for(const nearfield::NflHeader& h,
                                                   unsigned seed = 1) {
    nearfield::NflCoefficients c;
    c.width = h.mosaic_width();
    c.height = h.mosaic_height();
    c.channels = std::int64_t(h.channels.size());
    c.data.resize(std::size_t(c.width * c.height * c.channels));
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-0.3f, 1.0f);
    for (std::size_t i = 0; i < c.data.size(); ++i)
        c.data[i] = u(rng) * (i % 7 == 0 ? 2e-5f : 1.0f) * 3.7e4f;
    return c;
}

}  // namespace nearfield_test
