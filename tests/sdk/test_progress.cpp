// Progress reports go to the installed handler, never to the terminal by themselves.
#include <atomic>
#include <catch2/catch.hpp>
#include <chrono>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include "nearfield/cancel.h"
#include "nearfield/parallel.h"
#include "nearfield/progress.h"

using namespace nearfield;

namespace {

// Installs a handler for one test and puts the previous one back.
struct HandlerScope {
    explicit HandlerScope(ProgressHandler h) : previous(set_progress_handler(std::move(h))) {}
    ~HandlerScope() { set_progress_handler(previous); }
    ProgressHandler previous;
};

}  // namespace

TEST_CASE("progress: reports from several threads reach the handler, the last one final",
          "[progress][threads]") {
    std::mutex mutex;
    std::vector<ProgressReport> seen;
    const HandlerScope scope([&](const ProgressReport& r) {
        const std::lock_guard<std::mutex> lock(mutex);
        seen.push_back(r);
    });
    {
        Progress p("count", 4000, "units");
        std::vector<std::thread> threads;
        for (int t = 0; t < 4; ++t)
            threads.emplace_back([&] {
                for (int i = 0; i < 1000; ++i) p.add(1);
            });
        for (auto& t : threads) t.join();
    }  // the destructor sends the final report
    REQUIRE_FALSE(seen.empty());
    const ProgressReport& last = seen.back();
    CHECK(last.final);
    CHECK(last.done == 4000u);
    CHECK(last.total == 4000u);
    CHECK(last.what == "count");
    CHECK(last.unit == "units");
    CHECK(last.seconds >= 0);
    // Exactly one final report, and no report counts past the total.
    int finals = 0;
    for (const ProgressReport& r : seen) {
        finals += r.final ? 1 : 0;
        CHECK(r.done <= r.total);
    }
    CHECK(finals == 1);
}

TEST_CASE(
    "progress: no handler gives no reports, and a throwing handler stops the work with its own "
    "exception",
    "[progress]") {
    int calls = 0;
    {
        const HandlerScope scope({});  // the library's default: silent
        Progress p("quiet", 10, "units");
        p.add(10);
        p.finish();
    }
    {
        // Issue 33: a Python handler's KeyboardInterrupt was swallowed here; now what the
        // handler throws leaves add() (the first report is at t = 0), as it was thrown.
        const HandlerScope scope([&](const ProgressReport&) {
            ++calls;
            throw std::runtime_error("the handler fails");
        });
        Progress p("failing", 10, "units");
        CHECK_THROWS_WITH(p.add(5), "the handler fails");
        CHECK_NOTHROW(p.add(5));  // its reports have ended
        CHECK_NOTHROW(p.finish());
        CHECK(calls == 1);
    }
    {
        // From parallel work: the hand-out stops and the handler's exception reaches the
        // caller (parallel.h rethrows the first), not a Cancelled or a wrapped copy.
        std::atomic<int> reports{0};
        const HandlerScope scope([&](const ProgressReport& r) {
            if (!r.final && ++reports == 1) throw std::logic_error("stop from the handler");
        });
        std::atomic<std::uint64_t> run{0};
        Progress p("parallel", 1000, "chunks");
        // Each chunk takes 0.2 ms, so the 1000 take 50 ms on the 4 threads: far longer than
        // the exception takes to stop the hand-out. (With chunks of no work the other threads
        // could finish all 999 while the throwing one was descheduled: a clean clone's run on
        // 2 busy cores saw run = 1000.)
        CHECK_THROWS_AS(
            parallel_chunks(1000, 4,
                            [&](int, std::uint64_t) {
                                ++run;
                                p.add(1);
                                std::this_thread::sleep_for(std::chrono::microseconds(200));
                            }),
            std::logic_error);
        CHECK(run < 1000);
    }
    {
        // The final report sent by a destructor cannot throw: dropped there.
        const HandlerScope scope([](const ProgressReport& r) {
            if (r.final) throw std::runtime_error("final");
        });
        CHECK_NOTHROW([] { Progress p("dropped", 1, "units"); }());
        Progress p("explicit", 1, "units");
        CHECK_THROWS_WITH(p.finish(), "final");
    }
    // set_progress_handler gives back the handler it replaces.
    int marks = 0;
    const ProgressHandler mark = [&](const ProgressReport&) { ++marks; };
    const HandlerScope scope(mark);
    const ProgressHandler previous = set_progress_handler({});
    REQUIRE(previous);
    previous(ProgressReport{});
    CHECK(marks == 1);
    set_progress_handler(previous);
}

TEST_CASE("cancel: a set flag stops parallel work with Cancelled, and only inside its scope",
          "[progress][cancel][threads]") {
    std::atomic<bool> flag{false};
    std::atomic<std::uint64_t> chunks_run{0};
    {
        const CancelScope scope(flag);
        Progress p("work", 1000, "chunks");
        // The flag is set by the work itself after 10 chunks: the hand-out stops at the
        // next add() of any thread (parallel.h rethrows the first exception after joining).
        CHECK_THROWS_AS(parallel_chunks(1000, 4,
                                        [&](int, std::uint64_t c) {
                                            if (c == 10) flag = true;
                                            ++chunks_run;
                                            p.add(1);
                                        }),
                        Cancelled);
        // At most the chunks already handed to the 4 threads ran after the flag was set.
        CHECK(chunks_run.load() < 10 + 8);
        CHECK_THROWS_AS(check_cancelled("loop"), Cancelled);
        try {
            check_cancelled("loop");
        } catch (const Cancelled& e) {
            CHECK(std::string(e.what()).find("loop") != std::string::npos);
        }
    }
    // Outside the scope nothing watches the flag, though it is still set.
    CHECK(current_cancel_flag() == nullptr);
    CHECK_NOTHROW(check_cancelled("loop"));
    Progress q("after", 10, "units");
    CHECK_NOTHROW(q.add(10));
    // Nested scopes: the innermost flag counts, the outer one again after it ends.
    std::atomic<bool> outer{false}, inner{true};
    const CancelScope a(outer);
    {
        const CancelScope b(inner);
        CHECK_THROWS_AS(check_cancelled("inner"), Cancelled);
    }
    CHECK_NOTHROW(check_cancelled("outer"));
}
