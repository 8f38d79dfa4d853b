#pragma once
/// \file parallel.h
/// Internal: the one threading pattern of the project: chunks handed out in order by an atomic
/// counter to a few threads. Results must not depend on which thread ran a chunk (seed
/// random streams by chunk index, write each chunk's results to its own place), so every
/// run is deterministic; per-thread sums use parallel_chunks_strided instead.

#include <cstdint>
#include <functional>

#include "nearfield/threads.h"

namespace nearfield {

/// Run fn(thread, chunk) for every chunk in [0, chunks) on thread_count(threads) threads,
/// thread 0 being the caller. The first exception thrown by any call stops the hand-out of
/// further chunks and is rethrown here after all threads have joined. A thread the system
/// cannot start is not an error: the caller runs its share after its own (the results are
/// the same, only later).
void parallel_chunks(std::uint64_t chunks, int threads,
                     const std::function<void(int, std::uint64_t)>& fn);

/// The same with a fixed hand-out: thread t runs chunks t, t + T, t + 2T, … in increasing
/// order (T = thread_count(threads)). For work that accumulates into per-thread sums
/// (floating-point addition is not associative): each thread's sum then sees the same
/// chunks in the same order on every run, so the result is bitwise reproducible for a given
/// thread count. Exceptions as parallel_chunks.
void parallel_chunks_strided(std::uint64_t chunks, int threads,
                             const std::function<void(int, std::uint64_t)>& fn);

}  // namespace nearfield
