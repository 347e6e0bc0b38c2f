#pragma once
// fit's name for core/parallel_rows.h, at most 64 threads (fit's thread counts come from the user).
#include <algorithm>
#include <cstddef>

#include "core/parallel_rows.h"

namespace bc::fit {

template <typename Body>
void parallel_for(size_t n, int threads, Body body)
{
  parallel_rows(n, std::min(threads, 64), body);
}

}  // namespace bc::fit
