// core/parallel_rows.h: every index once, whatever the thread count; errors reach the caller.
#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <vector>

#include "core/parallel_rows.h"

namespace bc::test {
namespace {

TEST(ParallelRows, EachIndexIsOneCallForAnyThreadCount)
{
  for (size_t count : {size_t(0), size_t(1), size_t(7), size_t(1000)})
    for (int threads : {-1, 0, 1, 3, 16, 2000}) {
      std::vector<std::atomic<int>> calls(count);
      parallel_rows(count, threads, [&](size_t i) { calls[i]++; });
      for (size_t i = 0; i < count; ++i) EXPECT_EQ(calls[i].load(), 1) << "index " << i << " of " << count << ", " << threads << " threads";
    }
}

TEST(ParallelRows, AnExceptionIsRethrownAfterEveryThreadEnds)
{
  std::atomic<int> done{0};
  EXPECT_THROW(parallel_rows(100, 4,
                             [&](size_t i) {
                               if (i == 42) throw std::runtime_error("row 42");
                               done++;
                             }),
               std::runtime_error);
  // Thread 2 (42 = 2 mod 4) stops at its failing row; the other threads finish theirs.
  EXPECT_EQ(done.load(), 75 + 10);
}

}  // namespace
}  // namespace bc::test
