#include "fit/sphere_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace bc::fit {
namespace {
constexpr size_t kMaxCells = 1u << 21;
}

SphereGrid::SphereGrid(const std::vector<glm::dvec3>& centres, const std::vector<double>& radii, double cell)
    : centres_(centres), radii_(radii)
{
  if (centres_.empty()) return;
  glm::dvec3 lo(INFINITY), hi(-INFINITY);
  for (size_t n = 0; n < centres_.size(); ++n) {
    lo = glm::min(lo, centres_[n] - radii_[n]);
    hi = glm::max(hi, centres_[n] + radii_[n]);
  }
  glm::dvec3 ext = hi - lo;
  double longest = std::max(std::max(ext.x, ext.y), std::max(ext.z, 1e-300));
  if (!(cell > 0)) {
    std::vector<double> r(radii_);
    std::nth_element(r.begin(), r.begin() + r.size() / 2, r.end());
    cell = r[r.size() / 2] > 0 ? r[r.size() / 2] : longest / 64;
  }
  cell = std::max(cell, longest / 256);
  // Keep the cell count bounded for flat or elongated sets.
  auto count = [&](double c) {
    return static_cast<double>(std::floor(ext.x / c) + 1) * (std::floor(ext.y / c) + 1) * (std::floor(ext.z / c) + 1);
  };
  while (count(cell) > kMaxCells) cell *= 1.25;
  cell_ = cell;
  origin_ = lo;
  nx_ = static_cast<int>(std::floor(ext.x / cell)) + 1;
  ny_ = static_cast<int>(std::floor(ext.y / cell)) + 1;
  nz_ = static_cast<int>(std::floor(ext.z / cell)) + 1;
  size_t cells = static_cast<size_t>(nx_) * ny_ * nz_;
  std::vector<uint32_t> count_per(cells + 1, 0);
  auto range = [&](size_t n, int lo3[3], int hi3[3]) {
    for (int a = 0; a < 3; ++a) {
      lo3[a] = std::clamp(static_cast<int>(std::floor((centres_[n][a] - radii_[n] - origin_[a]) / cell_)), 0,
                          (a == 0 ? nx_ : a == 1 ? ny_ : nz_) - 1);
      hi3[a] = std::clamp(static_cast<int>(std::floor((centres_[n][a] + radii_[n] - origin_[a]) / cell_)), 0,
                          (a == 0 ? nx_ : a == 1 ? ny_ : nz_) - 1);
    }
  };
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<uint32_t> cursor;
    if (pass == 1) {
      for (size_t c = 0; c < cells; ++c) count_per[c + 1] += count_per[c];
      offset_ = count_per;
      items_.resize(offset_[cells]);
      cursor.assign(offset_.begin(), offset_.end() - 1);
    }
    for (size_t n = 0; n < centres_.size(); ++n) {
      int l[3], h[3];
      range(n, l, h);
      for (int k = l[2]; k <= h[2]; ++k)
        for (int j = l[1]; j <= h[1]; ++j)
          for (int i = l[0]; i <= h[0]; ++i) {
            if (pass == 0) ++count_per[cell_index(i, j, k) + 1];
            else items_[cursor[cell_index(i, j, k)]++] = static_cast<uint32_t>(n);
          }
    }
  }
}

bool SphereGrid::cell_of(glm::dvec3 p, int& i, int& j, int& k) const
{
  if (centres_.empty()) return false;
  glm::dvec3 g = (p - origin_) / cell_;
  if (!(g.x >= 0 && g.y >= 0 && g.z >= 0)) return false;
  if (!(g.x < nx_ && g.y < ny_ && g.z < nz_)) return false;
  i = static_cast<int>(g.x), j = static_cast<int>(g.y), k = static_cast<int>(g.z);
  return true;
}

const uint32_t* SphereGrid::candidates(glm::dvec3 p, uint32_t& count) const
{
  int i, j, k;
  count = 0;
  if (!cell_of(p, i, j, k)) return nullptr;
  size_t c = cell_index(i, j, k);
  count = offset_[c + 1] - offset_[c];
  return items_.data() + offset_[c];
}

void SphereGrid::containing(glm::dvec3 p, std::vector<uint32_t>& out) const
{
  out.clear();
  uint32_t count;
  const uint32_t* list = candidates(p, count);
  for (uint32_t m = 0; m < count; ++m) {
    uint32_t n = list[m];
    glm::dvec3 d = p - centres_[n];
    if (glm::dot(d, d) < radii_[n] * radii_[n]) out.push_back(n);
  }
  std::sort(out.begin(), out.end());
}

void SphereGrid::within(glm::dvec3 p, double radius, std::vector<uint32_t>& out) const
{
  out.clear();
  if (centres_.empty()) return;
  int l[3], h[3], n3[3] = {nx_, ny_, nz_};
  for (int a = 0; a < 3; ++a) {
    l[a] = std::max(0, static_cast<int>(std::floor((p[a] - radius - origin_[a]) / cell_)));
    h[a] = std::min(n3[a] - 1, static_cast<int>(std::floor((p[a] + radius - origin_[a]) / cell_)));
    if (l[a] > h[a]) return;
  }
  double r2 = radius * radius;
  for (int k = l[2]; k <= h[2]; ++k)
    for (int j = l[1]; j <= h[1]; ++j)
      for (int i = l[0]; i <= h[0]; ++i) {
        size_t c = cell_index(i, j, k);
        for (uint32_t m = offset_[c]; m < offset_[c + 1]; ++m) {
          glm::dvec3 d = p - centres_[items_[m]];
          if (glm::dot(d, d) <= r2) out.push_back(items_[m]);
        }
      }
}

bool SphereGrid::nearest(glm::dvec3 p, uint32_t& index, double& distance) const
{
  if (centres_.empty()) return false;
  glm::dvec3 g = (p - origin_) / cell_;
  int c3[3] = {static_cast<int>(std::floor(g.x)), static_cast<int>(std::floor(g.y)), static_cast<int>(std::floor(g.z))};
  int n3[3] = {nx_, ny_, nz_};
  double best2 = std::numeric_limits<double>::infinity();
  int max_ring = std::max(std::max(nx_, ny_), nz_) + 2 +
                 std::max(std::max(std::abs(c3[0]), std::abs(c3[1])), std::abs(c3[2]));
  for (int ring = 0; ring <= max_ring; ++ring) {
    // Every point in ring `ring` is at least (ring - 1) cells away.
    double reach = (ring - 1) * cell_;
    if (ring > 0 && reach > 0 && reach * reach > best2) break;
    for (int k = c3[2] - ring; k <= c3[2] + ring; ++k) {
      if (k < 0 || k >= n3[2]) continue;
      for (int j = c3[1] - ring; j <= c3[1] + ring; ++j) {
        if (j < 0 || j >= n3[1]) continue;
        for (int i = c3[0] - ring; i <= c3[0] + ring; ++i) {
          if (i < 0 || i >= n3[0]) continue;
          if (std::max(std::max(std::abs(i - c3[0]), std::abs(j - c3[1])), std::abs(k - c3[2])) != ring) continue;
          size_t c = cell_index(i, j, k);
          for (uint32_t m = offset_[c]; m < offset_[c + 1]; ++m) {
            glm::dvec3 d = p - centres_[items_[m]];
            double d2 = glm::dot(d, d);
            if (d2 < best2) {
              best2 = d2;
              index = items_[m];
            }
          }
        }
      }
    }
  }
  distance = std::sqrt(best2);
  return std::isfinite(best2);
}

}  // namespace bc::fit
