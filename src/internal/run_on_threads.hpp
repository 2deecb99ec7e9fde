/// @file
/// One job per thread index on short-lived threads, the calling thread included.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "voxroad/error.hpp"

namespace voxroad {

/// The number of threads an options field asks for: `threads` when positive, else (0) every
/// hardware thread, at least 1.
inline int resolveThreads(int threads) {
  return threads > 0 ? threads : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

/// Calls job(t) for every t in [0, threads) (none if threads < 1), each on a thread of its own (t =
/// 0 on the caller; indices whose thread the system refuses to start run on the caller too) and
/// returns when all have returned. Rethrows the first exception a job threw; the other jobs still
/// run to their end, so a job that should stop early must be told so by the one that failed.
inline void runOnThreads(int threads, const std::function<void(int)>& job) {
  std::exception_ptr failure;
  std::mutex failure_mutex;
  const auto guarded = [&](int t) {
    try {
      job(t);
    } catch (...) {
      const std::lock_guard<std::mutex> lock(failure_mutex);
      if (!failure) failure = std::current_exception();
    }
  };
  if (threads < 1) return;
  std::vector<std::thread> workers;
  int started = 1;
  try {
    workers.reserve(static_cast<std::size_t>(threads - 1));
    for (; started < threads; ++started)
      workers.emplace_back(guarded, started);
  } catch (...) {
    // Fewer threads than asked for (no thread or no memory for one): the caller runs the rest.
  }
  guarded(0);
  for (int t = started; t < threads; ++t)
    guarded(t);
  for (std::thread& w : workers)
    w.join();
  if (failure) std::rethrow_exception(failure);
}

/// Number of parts runOnRanges splits `count` items into: min(threads, count), 0 if threads < 1.
inline int rangeParts(int threads, std::size_t count) {
  return threads < 1 ? 0 : static_cast<int>(std::min<std::size_t>(threads, count));
}

/// Splits [0, count) into rangeParts(threads, count) contiguous parts in increasing order and
/// calls part(t, begin, end) for part t on runOnThreads (same exception behaviour).
inline void runOnRanges(int threads, std::size_t count,
                        const std::function<void(int, std::size_t, std::size_t)>& part) {
  const int parts = rangeParts(threads, count);
  runOnThreads(parts, [&](int t) {
    const auto i = static_cast<std::size_t>(t), n = static_cast<std::size_t>(parts);
    part(t, count * i / n, count * (i + 1) / n);
  });
}

/// Calls job(i) for every i in [0, count) on rangeParts(threads, count) threads (at least one
/// thread when count > 0, whatever `threads`), each taking the next unclaimed item when it is
/// done with one (for items of unequal cost). Rethrows the first exception a job threw, once
/// every thread has stopped; a thread whose job threw takes no further item, so items may be
/// left unrun when jobs fail.
inline void runEach(int threads, std::size_t count, const std::function<void(std::size_t)>& job) {
  std::atomic<std::size_t> next{0};
  runOnThreads(rangeParts(std::max(1, threads), count), [&](int) {
    for (std::size_t i = next++; i < count; i = next++)
      job(i);
  });
}

/// Splits [0, count) into chunks of `chunk` items (the last one fewer) and calls part(begin, end)
/// once for each on runEach: for items whose cost varies along the range.
inline void runOnChunks(int threads, std::size_t count, std::size_t chunk,
                        const std::function<void(std::size_t, std::size_t)>& part) {
  VOXROAD_ASSERT(chunk > 0, "runOnChunks: chunks of at least one item");
  runEach(threads, (count + chunk - 1) / chunk,
          [&](std::size_t k) { part(k * chunk, std::min(count, (k + 1) * chunk)); });
}

}  // namespace voxroad
