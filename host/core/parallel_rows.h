#pragma once
// The one way independent rows of work (image rows, pixels, samples, grid slices) are spread
// over threads on the host.
#include <algorithm>
#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

namespace bc {

// Calls body(i) once for every i in [0, count), on `threads` threads (the calling thread one of
// them; at most one per index), interleaved: thread t takes t, t + threads, t + 2 threads, ...,
// so that costly neighbouring rows are shared out. Each index is one call: results written per
// index do not depend on the thread count. An exception from body is rethrown here once every
// thread has ended.
template <typename Body>
void parallel_rows(size_t count, int threads, Body&& body)
{
  const size_t n = std::min<size_t>(std::max(threads, 1), std::max<size_t>(count, 1));
  if (n == 1) {
    for (size_t i = 0; i < count; ++i) body(i);
    return;
  }
  std::vector<std::exception_ptr> errors(n);
  auto rows = [&](size_t first) {
    try {
      for (size_t i = first; i < count; i += n) body(i);
    } catch (...) {
      errors[first] = std::current_exception();
    }
  };
  std::vector<std::thread> pool;
  for (size_t t = 1; t < n; ++t) pool.emplace_back(rows, t);
  rows(0);
  for (std::thread& t : pool) t.join();
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace bc
