#pragma once
// The fit's residuals as Ceres cost functions with analytic Jacobians. Each residual block
// belongs to one sample and touches only the nodes whose (padded) support reaches it; per
// node it has three blocks: centre (3), log R (1) and strength s (1). Only the fitted ones
// are Ceres parameter blocks; the others are constants read from the nodes' storage.
//
//   surface sample x, normal n:  r0 = w_d (F - T) / (|G|~ L)        (first-order distance, x 1/L)
//                                r1..3 = w_n (G / |G|~ + n)          (G = grad F points inward)
//   volume sample x, side σ:     r = w_v max(0, m - σ (F - T) / (|G|~ L))   (hinge)
// with |G|~ = sqrt(|G|^2 + g0^2) (g0 keeps flat regions finite) and L the target's diagonal.
#include <array>
#include <vector>

#include <ceres/ceres.h>
#include <glm/glm.hpp>

#include "core/ray_math_cpu.h"

namespace bc::fit {

constexpr int kNodeBlocks = 3;  // centre, log radius, strength
constexpr int kNodeParameters = 5;

struct ResidualContext {
  RenderParams params{};     // kernel family, mode, sharpness as the renderer has them
  int mode = 0;              // BC_MODE_*
  double threshold = 0.5;
  double gradient_floor = 1; // g0
  double inv_diagonal = 1;   // 1 / L
  double distance_weight = 1, normal_weight = 0.02;
};

// F and grad F at x over `node_count` nodes, and their derivatives with respect to each
// node's (c_x, c_y, c_z, log R, s).
struct SampleField {
  double f = 0;
  glm::dvec3 g{0};
  std::vector<std::array<double, kNodeParameters>> df;
  std::vector<std::array<std::array<double, kNodeParameters>, 3>> dg;
};
void evaluate_sample_field(const ResidualContext& ctx, glm::dvec3 x, double const* const* parameters, int node_count,
                           bool derivatives, SampleField& out);

// Which of each node's blocks the solver varies (log R always). A radii-only fit hands Ceres
// one block per node instead of three: its per-block bookkeeping, not the field, was most of
// the Jacobian time.
struct FittedBlocks {
  bool centre = true, strength = true;
  int per_node() const { return 1 + centre + strength; }
};

// The nodes a sample reaches: with `fitted` all true, every block is a parameter and
// `stored` may be empty; otherwise `stored` holds each node's centre, log R and strength
// pointers (3 per node, the nodes' own storage) and the parameter blocks are the fitted ones
// of each node, in that order.
struct SampleNodes {
  int count = 0;
  FittedBlocks fitted;
  std::vector<const double*> stored;
};

class SampleCost : public ceres::CostFunction {
 protected:
  SampleCost(const ResidualContext* ctx, int residuals, SampleNodes nodes);
  // The field at x in the three-blocks-per-node layout; `full_jacobians` gets that layout's
  // Jacobian pointers (nullptr for a constant block), or is left empty when jacobians is null.
  void field_at(glm::dvec3 x, double const* const* parameters, double** jacobians, SampleField& out,
                std::vector<double*>& full_jacobians) const;
  const ResidualContext* ctx_;
  SampleNodes nodes_;
};

class SurfaceSampleCost : public SampleCost {
 public:
  SurfaceSampleCost(const ResidualContext* ctx, glm::dvec3 point, glm::dvec3 normal, SampleNodes nodes);
  SurfaceSampleCost(const ResidualContext* ctx, glm::dvec3 point, glm::dvec3 normal, int node_count)
      : SurfaceSampleCost(ctx, point, normal, SampleNodes{node_count, {}, {}}) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  glm::dvec3 point_, normal_;
};

class VolumeSampleCost : public SampleCost {
 public:
  // margin: m for this sample (in units of L); weight: w_v for this sample
  VolumeSampleCost(const ResidualContext* ctx, glm::dvec3 point, int side, SampleNodes nodes, double margin, double weight);
  VolumeSampleCost(const ResidualContext* ctx, glm::dvec3 point, int side, int node_count, double margin, double weight)
      : VolumeSampleCost(ctx, point, side, SampleNodes{node_count, {}, {}}, margin, weight) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  glm::dvec3 point_;
  int side_;
  double margin_, weight_;
};

}  // namespace bc::fit
