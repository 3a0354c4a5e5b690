#include "facecap/pipeline/parallel_for.h"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <thread>
#include <vector>

namespace facecap {
namespace {

TEST(ParallelFor, CallsEveryIndexOnceOnEveryRun) {
  ParallelFor parallel(3);
  for (int run = 0; run < 200; ++run) {
    const int count = 1 + run % 7;
    std::vector<std::atomic<int>> calls(count);
    parallel.Run(count, [&](int i) { ++calls[i]; });
    for (int i = 0; i < count; ++i)
      ASSERT_EQ(calls[i].load(), 1) << "run " << run << " index " << i;
  }
}

TEST(ParallelFor, RethrowsATasksExceptionAfterTheOthersReturn) {
  ParallelFor parallel(2);
  std::atomic<int> finished = 0;
  EXPECT_THROW(parallel.Run(4,
                            [&](int i) {
                              if (i == 2) throw std::runtime_error("task 2");
                              ++finished;
                            }),
               std::runtime_error);
  EXPECT_EQ(finished.load(), 3);
  // The pool still works afterwards.
  std::atomic<int> calls = 0;
  parallel.Run(5, [&](int) { ++calls; });
  EXPECT_EQ(calls.load(), 5);
}

TEST(ParallelFor, ThreadsForTasksAreAtMostTheTasksAndTheCores) {
  const int cores = static_cast<int>(std::thread::hardware_concurrency());
  for (int tasks = 1; tasks <= 16; ++tasks) {
    const int threads = ThreadsForTasks(tasks);
    EXPECT_GE(threads, 1);
    EXPECT_LE(threads, tasks);
    if (cores > 0) {
      EXPECT_EQ(threads, std::min(tasks, cores));
    }
  }
  EXPECT_EQ(ThreadsForTasks(0), 1);
}

}  // namespace
}  // namespace facecap
