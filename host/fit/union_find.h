#pragma once
// Disjoint sets over 0..n-1 with path halving: the connected parts of a mesh, of the
// measurement grid's solid and of the medial axis.
#include <cstdint>
#include <vector>

namespace bc::fit {

class UnionFind {
 public:
  explicit UnionFind(size_t n) : parent_(n)
  {
    for (size_t i = 0; i < n; ++i) parent_[i] = static_cast<uint32_t>(i);
  }
  uint32_t root(uint32_t v)
  {
    while (parent_[v] != v) v = parent_[v] = parent_[parent_[v]];
    return v;
  }
  // Puts a's set under b's root; false when they were one set already.
  bool unite(uint32_t a, uint32_t b)
  {
    uint32_t ra = root(a), rb = root(b);
    if (ra == rb) return false;
    parent_[ra] = rb;
    return true;
  }

 private:
  std::vector<uint32_t> parent_;
};

}  // namespace bc::fit
