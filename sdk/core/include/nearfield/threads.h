#pragma once
/// \file threads.h
/// How many threads the library's parallel calls start. A call given a thread count uses
/// it; a call given 0 uses the process's default, which an application embedding the
/// library sets once (a renderer with its own pool, a server sharing its cores), and which
/// is otherwise the hardware concurrency.

namespace nearfield {

/// The most threads a call may ask for: far above any machine's cores, low enough that
/// per-thread buffers and stacks cannot exhaust memory (`--threads 40000` aborted once).
constexpr int kMaxThreads = 1024;

/// Sets the default thread count of calls given 0 threads; 0 restores the hardware
/// concurrency. Returns the previous setting. Throws InvalidArgument outside 0…kMaxThreads.
/// Safe to call from any thread; calls already running keep the count they started with.
int set_default_threads(int threads);

/// `requested` if > 0, else the default (set_default_threads, or the hardware concurrency,
/// at least 1). Throws InvalidArgument for a request above kMaxThreads or below 0.
int thread_count(int requested = 0);

}  // namespace nearfield
