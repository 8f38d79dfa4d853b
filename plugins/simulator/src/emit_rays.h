#pragma once
// Private: the rig's and the ground truth's one emission loop. `rays` quasi-random draws
// from the luminaire, in chunks of 2^16 over the threads, each ray that leaves the
// luminaire towards +z handed to fn(thread, ray). Chunks go to threads by a fixed stride,
// so the callers' per-thread sums are bitwise reproducible for a seed and a thread count.
#include <cstdint>
#include <string>

#include "nearfield/parallel.h"
#include "nearfield/progress.h"
#include "nearfield/qmc.h"
#include "nearfield/simulator/luminaire.h"

namespace nearfield::detail {

template <typename Fn>
void for_each_emitted_ray(const Luminaire& lum, std::uint64_t rays, std::uint64_t seed, int threads,
                          const std::string& what, Fn&& fn) {
    const KroneckerSequence qmc(seed, lum.dimensions());
    const std::uint64_t chunk = 1 << 16, chunks = (rays + chunk - 1) / chunk;
    Progress bar(what, rays, "rays");
    parallel_chunks_strided(chunks, threads, [&](int t, std::uint64_t c) {
        double x[KroneckerSequence::kMaxDims];
        const std::uint64_t n = std::min(chunk, rays - c * chunk);
        for (std::uint64_t r = 0; r < n; ++r) {
            qmc.point(c * chunk + r, x);
            Ray ray;
            if (lum.emit(x, ray) && ray.direction.z > 0) fn(t, ray);
        }
        bar.add(n);
    });
    bar.finish();
}

}  // namespace nearfield::detail
