#pragma once
// A uniform grid over spheres (node supports) or points (radius 0): which of them can
// reach a query point. Each sphere is listed in every cell its bounding box overlaps.
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace bc::fit {

class SphereGrid {
 public:
  SphereGrid() = default;
  // cell: the cell side; 0 picks one from the radii (about the median) and the extent.
  SphereGrid(const std::vector<glm::dvec3>& centres, const std::vector<double>& radii, double cell = 0);

  // Indices of spheres whose cell lists hold p's cell: a superset of those containing p.
  const uint32_t* candidates(glm::dvec3 p, uint32_t& count) const;
  // Indices i with |p - c_i| < r_i, ascending.
  void containing(glm::dvec3 p, std::vector<uint32_t>& out) const;
  // Indices of points within `radius` of p (for a grid built with all radii 0 and a cell
  // not much smaller than `radius`; searches the cells the query ball overlaps).
  void within(glm::dvec3 p, double radius, std::vector<uint32_t>& out) const;
  // The nearest point of a point grid (radii 0), searching rings of cells outwards;
  // false when the grid is empty.
  bool nearest(glm::dvec3 p, uint32_t& index, double& distance) const;

  double cell() const { return cell_; }
  size_t size() const { return centres_.size(); }

 private:
  bool cell_of(glm::dvec3 p, int& i, int& j, int& k) const;
  size_t cell_index(int i, int j, int k) const { return (static_cast<size_t>(k) * ny_ + j) * nx_ + i; }

  std::vector<glm::dvec3> centres_;
  std::vector<double> radii_;
  glm::dvec3 origin_{0};
  double cell_ = 1;
  int nx_ = 0, ny_ = 0, nz_ = 0;
  std::vector<uint32_t> offset_, items_;
};

}  // namespace bc::fit
