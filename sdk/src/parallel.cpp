#include "nearfield/parallel.h"

#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace nearfield {

int thread_count(int requested) {
    return requested > 0 ? requested : int(std::max(1u, std::thread::hardware_concurrency()));
}

void parallel_chunks(std::uint64_t chunks, int threads, const std::function<void(int, std::uint64_t)>& fn) {
    const int n = thread_count(threads);
    std::atomic<std::uint64_t> next{0};
    std::exception_ptr error;
    std::mutex lock;
    auto work = [&](int t) {
        for (std::uint64_t c; (c = next++) < chunks;) {
            try {
                fn(t, c);
            } catch (...) {
                std::lock_guard<std::mutex> g(lock);
                if (!error) error = std::current_exception();
                next = chunks;
            }
        }
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < n; ++t) pool.emplace_back(work, t);
    work(0);
    for (auto& th : pool) th.join();
    if (error) std::rethrow_exception(error);
}

void parallel_chunks_strided(std::uint64_t chunks, int threads, const std::function<void(int, std::uint64_t)>& fn) {
    const int n = thread_count(threads);
    std::atomic<bool> stop{false};
    std::exception_ptr error;
    std::mutex lock;
    auto work = [&](int t) {
        for (std::uint64_t c = std::uint64_t(t); c < chunks && !stop; c += std::uint64_t(n)) {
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
    for (int t = 1; t < n; ++t) pool.emplace_back(work, t);
    work(0);
    for (auto& th : pool) th.join();
    if (error) std::rethrow_exception(error);
}

}  // namespace nearfield
