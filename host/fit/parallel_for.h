#pragma once
// A static split of [0, n) over a few threads: each index is handled by exactly one call,
// so results written per index do not depend on the thread count.
#include <algorithm>
#include <cstddef>
#include <thread>
#include <vector>

namespace bc::fit {

template <typename Body>
void parallel_for(size_t n, int threads, Body body)
{
  threads = std::max(1, std::min<int>(threads, static_cast<int>(std::min<size_t>(n, 64))));
  if (threads == 1) {
    for (size_t i = 0; i < n; ++i) body(i);
    return;
  }
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t)
    pool.emplace_back([=, &body] {
      for (size_t i = n * t / threads; i < n * (t + 1) / threads; ++i) body(i);
    });
  for (auto& th : pool) th.join();
}

}  // namespace bc::fit
