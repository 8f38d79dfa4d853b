// The mosaic layout (format/mosaic.h) against SPEC.md §1's formula, written out here
// independently: x = m·nk + k, y = n·nl + l, value = data[(y·W + x)·C + c].
#include <catch2/catch.hpp>
#include <vector>

#include "nearfield/error.h"
#include "nearfield/format/mosaic.h"
#include "nfl_samples.h"

using namespace nearfield;
using nearfield_test::planar_header;

TEST_CASE(
    "mosaic: block order to mosaic and back is exact, and every value sits where SPEC §1 says",
    "[format][mosaic]") {
    // Unequal counts on every axis, so that a swapped pair of axes cannot pass.
    const NflHeader h = planar_header(3, 2, 4, 5);
    const BlockCounts b = block_counts(h);
    REQUIRE(b.nm == 3);
    REQUIRE(b.nn == 2);
    REQUIRE(b.nk == 4);
    REQUIRE(b.nl == 5);
    const int C = 3;
    std::vector<double> blocks(std::size_t(C * b.per_channel()));
    for (std::size_t i = 0; i < blocks.size(); ++i) blocks[i] = double(i) + 0.25;  // exact in float
    const NflCoefficients co = mosaic_from_blocks(h, blocks.data(), C);
    REQUIRE(co.width == 3 * 4);
    REQUIRE(co.height == 2 * 5);
    for (int c = 0; c < C; ++c)
        for (int m = 0; m < 3; ++m)
            for (int n = 0; n < 2; ++n)
                for (int k = 0; k < 4; ++k)
                    for (int l = 0; l < 5; ++l) {
                        const std::size_t block =
                            std::size_t(c * b.per_channel() + ((m * 2 + n) * 4 + k) * 5 + l);
                        const int x = m * 4 + k, y = n * 5 + l;
                        const std::size_t pixel = std::size_t((y * co.width + x) * C + c);
                        REQUIRE(co.data[pixel] == float(blocks[block]));
                        REQUIRE(co.index(m, n, k, l, c, 4, 5) == pixel);
                    }
    for (int c = 0; c < C; ++c) {
        std::vector<float> back(std::size_t(b.per_channel()));
        blocks_from_mosaic(h, co, c, back.data());
        for (std::size_t i = 0; i < back.size(); ++i)
            REQUIRE(back[i] == float(blocks[std::size_t(c * b.per_channel()) + i]));
    }
}

TEST_CASE("mosaic: a mosaic of the wrong size or a channel it lacks is refused by name",
          "[format][mosaic][hard]") {
    const NflHeader h = planar_header(3, 2, 4, 5);
    std::vector<double> blocks(std::size_t(block_counts(h).per_channel()), 1.0);
    NflCoefficients co = mosaic_from_blocks(h, blocks.data(), 1);
    std::vector<float> out(blocks.size());
    CHECK_THROWS_WITH(blocks_from_mosaic(h, co, 1, out.data()), Catch::Contains("channel"));
    CHECK_THROWS_AS(blocks_from_mosaic(h, co, -1, out.data()), InvalidArgument);
    co.width -= 1;
    CHECK_THROWS_WITH(blocks_from_mosaic(h, co, 0, out.data()),
                      Catch::Contains("coefficients") && Catch::Contains("12x10"));
}
