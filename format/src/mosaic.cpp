#include "nearfield/format/mosaic.h"

#include <string>

#include "nearfield/error.h"

namespace nearfield {

BlockCounts block_counts(const NflHeader& h) {
    return {h.basis_s.count[0], h.basis_s.count[1], h.basis_m.count[0], h.basis_m.count[1]};
}

namespace {

// Calls f(block index, mosaic index without the channel) for every coefficient.
template <typename F>
void for_each_coefficient(const BlockCounts& b, std::int64_t width, F f) {
    std::size_t block = 0;
    for (std::int64_t m = 0; m < b.nm; ++m)
        for (std::int64_t n = 0; n < b.nn; ++n)
            for (std::int64_t k = 0; k < b.nk; ++k)
                for (std::int64_t l = 0; l < b.nl; ++l, ++block)
                    f(block, std::size_t((n * b.nl + l) * width + m * b.nk + k));
}

}  // namespace

NflCoefficients mosaic_from_blocks(const NflHeader& h, const double* blocks, int channels) {
    const BlockCounts b = block_counts(h);
    NflCoefficients co;
    co.width = h.mosaic_width();
    co.height = h.mosaic_height();
    co.channels = channels;
    co.data.resize(std::size_t(co.width) * std::size_t(co.height) * std::size_t(channels));
    const std::size_t C = std::size_t(channels), per = std::size_t(b.per_channel());
    for (std::size_t c = 0; c < C; ++c)
        for_each_coefficient(b, co.width, [&](std::size_t block, std::size_t pixel) {
            co.data[pixel * C + c] = float(blocks[c * per + block]);
        });
    return co;
}

void blocks_from_mosaic_rows(const NflHeader& h, const float* rows, std::int64_t y0,
                             std::int64_t y1, float* const* out) {
    const BlockCounts b = block_counts(h);
    const std::size_t C = h.channels.size(), width = std::size_t(h.mosaic_width());
    for (std::int64_t y = y0; y < y1; ++y) {
        // Row y = n·nl + l holds (m, k) at x = m·nk + k.
        const std::int64_t n = y / b.nl, l = y % b.nl;
        const float* row = rows + std::size_t(y - y0) * width * C;
        for (std::int64_t m = 0; m < b.nm; ++m)
            for (std::int64_t k = 0; k < b.nk; ++k) {
                const std::size_t block = std::size_t(((m * b.nn + n) * b.nk + k) * b.nl + l);
                const float* px = row + std::size_t(m * b.nk + k) * C;
                for (std::size_t c = 0; c < C; ++c) out[c][block] = px[c];
            }
    }
}

void blocks_from_mosaic(const NflHeader& h, const NflCoefficients& co, int c, float* out) {
    const BlockCounts b = block_counts(h);
    if (co.width != h.mosaic_width() || co.height != h.mosaic_height() ||
        co.data.size() != std::size_t(co.width) * std::size_t(co.height) * std::size_t(co.channels))
        throw InvalidArgument("coefficients",
                              "a mosaic of " + std::to_string(h.mosaic_width()) + "x" +
                                  std::to_string(h.mosaic_height()) + " pixels",
                              std::to_string(co.width) + "x" + std::to_string(co.height));
    if (c < 0 || c >= co.channels)
        throw InvalidArgument("channel", "0 … " + std::to_string(co.channels - 1),
                              std::to_string(c));
    const std::size_t C = std::size_t(co.channels);
    for_each_coefficient(b, co.width, [&](std::size_t block, std::size_t pixel) {
        out[block] = co.data[pixel * C + std::size_t(c)];
    });
}

}  // namespace nearfield
