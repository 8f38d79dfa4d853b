// Requests that size an array (size_limit.h): computed overflow-safe and refused by name
// before the allocation, where a 1e-6° intensity grid or 10^13 rays once threw a bare
// std::bad_alloc; the readers' limit is the same constant.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>

#include "nearfield/error.h"
#include "nearfield/far_field.h"
#include "nearfield/format/nfl_io.h"
#include "nearfield/size_limit.h"
#include "support/synthetic_field.h"

using namespace nearfield;

TEST_CASE("size limit: one limit for readers and requests, refusals name the request",
          "[size_limit][hostile]") {
    CHECK(ReadLimits{}.max_bytes == kMaxArrayBytes);
    CHECK(array_byte_limit() <= kMaxArrayBytes);
    CHECK(array_byte_limit() > 0);
    CHECK_NOTHROW(check_array_size("pixels", 1000, 8, "pixels"));
    CHECK_NOTHROW(check_array_size("pixels", 0, 8, "pixels"));
    const std::string limit = std::to_string(array_byte_limit());
    CHECK_THROWS_WITH(check_array_size("rays", 10'000'000'000'000ull, 28, "rays"),
                      "field 'rays': invalid argument: expected a request of at most " + limit +
                          " bytes (the limit of one array: 16 GiB or the physical memory), found "
                          "10000000000000 rays (280000000000000 bytes)");
    CHECK_THROWS_WITH(check_array_size("rays", UINT64_MAX, 28, "rays"),
                      Catch::Contains("found 18446744073709551615 rays (more than 2^64 bytes)"));
}

TEST_CASE("size limit: intensity grids are sized before their angles exist",
          "[size_limit][far_field][hostile]") {
    const LightField lf = nearfield_test::synthetic_field(2, 1, 0.1, 1.0, 0.2, -0.7, -0.6);
    // 1e-6°: 3.6e8 x 1.8e8 directions (5.8e17 bytes); 1e-300°: more than 64 bits count.
    CHECK_THROWS_WITH(intensity_grid(lf, 1e-6, 1e-6, 180),
                      Catch::Contains("field 'c_step_deg x gamma_step_deg'") &&
                          Catch::Contains("found 648000") && Catch::Contains(" directions ("));
    CHECK_THROWS_WITH(intensity_grid(lf, 1e-300, 1, 180),
                      Catch::Contains("found 18446744073709551615 directions"));
    CHECK_THROWS_WITH(intensity_grid(lf, NAN, 1, 180), Catch::Contains("field 'c_step_deg'"));
    CHECK_THROWS_WITH(intensity_grid(lf, 15, -1, 180), Catch::Contains("field 'gamma_step_deg'"));
    CHECK_THROWS_WITH(intensity_grid(lf, 15, 5, 181), Catch::Contains("field 'gamma_max_deg'"));
    FarFieldGridRequest q;
    q.c_step_deg = q.gamma_step_deg = 1e-6;
    q.format = "IES";
    CHECK_THROWS_WITH(far_field_grid(lf, q),
                      Catch::Contains("field 'IES grid'") && Catch::Contains("directions ("));
    // A grid that fits: the CLI's default 15° x 5° up to 90°, 24 x 19 directions.
    const IntensityTable t = intensity_grid(lf, 15, 5, 90);
    CHECK(t.c_deg.size() == 24);
    CHECK(t.gamma_deg.size() == 19);
    CHECK(t.c_deg.back() == 345);
    CHECK(t.gamma_deg.back() == 90);
}
