#include "nearfield/parallel.h"

#include <atomic>
#include <exception>
#include <mutex>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "nearfield/error.h"

namespace nearfield {

namespace {

std::atomic<int> g_default_threads{0};  // 0: the hardware concurrency

void check_threads(int threads) {
    if (threads < 0 || threads > kMaxThreads)
        throw InvalidArgument("threads", "0 (all cores) … " + std::to_string(kMaxThreads),
                              std::to_string(threads));
}

}  // namespace

int set_default_threads(int threads) {
    check_threads(threads);
    return g_default_threads.exchange(threads);
}

int thread_count(int requested) {
    check_threads(requested);
    if (requested > 0) return requested;
    const int preset = g_default_threads.load();
    return preset > 0 ? preset : int(std::max(1u, std::thread::hardware_concurrency()));
}

namespace {

// Threads 0…n−1 (0 = the caller) each run fn(t, c) for the chunks next(t, c) hands them,
// starting from first(t); the first exception stops every thread's hand-out and is
// rethrown after all have joined.
template <typename First, typename Next>
void run(std::uint64_t chunks, int n, const std::function<void(int, std::uint64_t)>& fn,
         First first, Next next) {
    std::atomic<bool> stop{false};
    std::exception_ptr error;
    std::mutex lock;
    auto work = [&](int t) {
        for (std::uint64_t c = first(t); c < chunks && !stop; c = next(t, c)) {
            try {
                fn(t, c);
            } catch (...) {
                std::lock_guard<std::mutex> g(lock);
                if (!error) error = std::current_exception();
                stop = true;
            }
        }
    };
    std::vector<std::thread> pool;
    int started = 1;
    try {
        for (; started < n; ++started) pool.emplace_back(work, started);
    } catch (const std::system_error&) {
        // No more threads to be had (a process limit, memory): the caller takes the rest.
    }
    work(0);
    for (int t = started; t < n; ++t) work(t);
    for (auto& th : pool) th.join();
    if (error) std::rethrow_exception(error);
}

}  // namespace

void parallel_chunks(std::uint64_t chunks, int threads,
                     const std::function<void(int, std::uint64_t)>& fn) {
    std::atomic<std::uint64_t> counter{0};
    run(
        chunks, thread_count(threads), fn, [&](int) { return counter++; },
        [&](int, std::uint64_t) { return counter++; });
}

void parallel_chunks_strided(std::uint64_t chunks, int threads,
                             const std::function<void(int, std::uint64_t)>& fn) {
    const int n = thread_count(threads);
    run(
        chunks, n, fn, [](int t) { return std::uint64_t(t); },
        [n](int, std::uint64_t c) { return c + std::uint64_t(n); });
}

}  // namespace nearfield
