#include "voxroad/run_on_threads.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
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

}  // namespace
}  // namespace voxroad
