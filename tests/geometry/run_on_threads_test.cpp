#include "internal/run_on_threads.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

namespace voxroad {
namespace {

TEST(RunOnThreads, EveryIndexRunsOnceAndTheCallerTakesIndexZero) {
  for (const int threads : {1, 2, 5}) {
    std::vector<std::atomic<int>> runs(static_cast<std::size_t>(threads));
    std::thread::id zero;
    runOnThreads(threads, [&](int t) {
      ++runs[static_cast<std::size_t>(t)];
      if (t == 0) zero = std::this_thread::get_id();
    });
    for (const auto& r : runs)
      EXPECT_EQ(r.load(), 1) << threads << " threads";
    EXPECT_EQ(zero, std::this_thread::get_id());
  }
}

TEST(RunOnThreads, NoThreadsRunNoJob) {
  int runs = 0;
  runOnThreads(0, [&](int) { ++runs; });
  EXPECT_EQ(runs, 0);
}

TEST(RunOnThreads, RethrowsAJobsExceptionAfterAllJobsEnded) {
  std::atomic<int> finished{0};
  try {
    runOnThreads(3, [&](int t) {
      if (t == 2) throw std::runtime_error("job 2 failed");
      ++finished;
    });
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "job 2 failed");
  }
  EXPECT_EQ(finished.load(), 2);
}

TEST(RunOnRanges, PartsAreContiguousInOrderAndCoverEveryItemOnce) {
  for (const int threads : {1, 2, 3, 7}) {
    for (const std::size_t count :
         {std::size_t{0}, std::size_t{1}, std::size_t{5}, std::size_t{100}}) {
      const int parts = rangeParts(threads, count);
      EXPECT_EQ(parts, static_cast<int>(std::min<std::size_t>(threads, count)));
      std::vector<std::size_t> begins(static_cast<std::size_t>(parts)),
          ends(static_cast<std::size_t>(parts));
      std::vector<std::atomic<int>> seen(count);
      runOnRanges(threads, count, [&](int t, std::size_t begin, std::size_t end) {
        begins[static_cast<std::size_t>(t)] = begin;
        ends[static_cast<std::size_t>(t)] = end;
        for (std::size_t i = begin; i < end; ++i)
          ++seen[i];
      });
      for (const auto& s : seen)
        EXPECT_EQ(s.load(), 1) << threads << " threads, " << count << " items";
      for (int t = 0; t < parts; ++t) {
        EXPECT_LT(begins[static_cast<std::size_t>(t)], ends[static_cast<std::size_t>(t)]);
        if (t > 0) {
          EXPECT_EQ(begins[static_cast<std::size_t>(t)], ends[static_cast<std::size_t>(t) - 1]);
        }
      }
    }
  }
  EXPECT_EQ(rangeParts(0, 10), 0);
}

TEST(RunEach, EveryItemRunsOnceOnAtMostOneThreadPerItem) {
  for (const int threads : {1, 2, 3, 7}) {
    for (const std::size_t count :
         {std::size_t{0}, std::size_t{1}, std::size_t{5}, std::size_t{100}}) {
      std::vector<std::atomic<int>> seen(count);
      std::mutex ids_mutex;
      std::vector<std::thread::id> ids;
      runEach(threads, count, [&](std::size_t i) {
        ++seen[i];
        const std::lock_guard<std::mutex> lock(ids_mutex);
        if (std::find(ids.begin(), ids.end(), std::this_thread::get_id()) == ids.end())
          ids.push_back(std::this_thread::get_id());
      });
      for (const auto& s : seen)
        EXPECT_EQ(s.load(), 1) << threads << " threads, " << count << " items";
      EXPECT_LE(ids.size(), static_cast<std::size_t>(rangeParts(threads, count)));
    }
  }
}

TEST(RunEach, RethrowsAJobsExceptionAfterTheOtherItemsRan) {
  std::atomic<int> finished{0};
  try {
    runEach(2, 10, [&](std::size_t i) {
      if (i == 3) throw std::runtime_error("item 3 failed");
      ++finished;
    });
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "item 3 failed");
  }
  // The other thread runs every item the failed one did not claim.
  EXPECT_EQ(finished.load(), 9);
}

// Every item lies in exactly one chunk, a chunk is [k * chunk, min(count, (k + 1) * chunk)),
// and a thread that stops leaves the other chunks to the others.
TEST(RunOnChunks, EveryChunkRunsOnceAndTheSharesAreHelped) {
  for (const int threads : {-1, 0, 1, 2, 3, 7}) {
    for (const std::size_t count :
         {std::size_t{0}, std::size_t{1}, std::size_t{5}, std::size_t{100}, std::size_t{1001}}) {
      for (const std::size_t chunk : {std::size_t{1}, std::size_t{7}, std::size_t{256}}) {
        std::vector<std::atomic<int>> seen(count);
        std::atomic<int> calls{0};
        runOnChunks(threads, count, chunk, [&](std::size_t begin, std::size_t end) {
          ++calls;
          EXPECT_EQ(begin % chunk, 0u);
          EXPECT_EQ(end, std::min(count, begin + chunk));
          for (std::size_t i = begin; i < end; ++i)
            ++seen[i];
        });
        for (const auto& s : seen)
          EXPECT_EQ(s.load(), 1) << threads << " threads, " << count << " items";
        EXPECT_EQ(calls.load(), static_cast<int>((count + chunk - 1) / chunk));
      }
    }
  }
  // One thread stops at its first chunk: the other runs all the rest.
  std::atomic<int> finished{0};
  std::atomic<bool> failed{false};
  try {
    runOnChunks(2, 10, 1, [&](std::size_t begin, std::size_t) {
      if (begin == 0) {
        failed = true;
        throw std::runtime_error("chunk 0 failed");
      }
      ++finished;
    });
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "chunk 0 failed");
  }
  EXPECT_TRUE(failed.load());
  EXPECT_EQ(finished.load(), 9);
}

}  // namespace
}  // namespace voxroad
