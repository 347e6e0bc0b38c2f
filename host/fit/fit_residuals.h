#pragma once
// The fit's residuals as Ceres cost functions with analytic Jacobians. Each residual block
// belongs to one sample and touches only the nodes whose (padded) support reaches it; per
// node it takes three parameter blocks: centre (3), log R (1) and strength s (1).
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

class SurfaceSampleCost : public ceres::CostFunction {
 public:
  SurfaceSampleCost(const ResidualContext* ctx, glm::dvec3 point, glm::dvec3 normal, int node_count);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  const ResidualContext* ctx_;
  glm::dvec3 point_, normal_;
  int nodes_;
};

class VolumeSampleCost : public ceres::CostFunction {
 public:
  // margin: m for this sample (in units of L); weight: w_v for this sample
  VolumeSampleCost(const ResidualContext* ctx, glm::dvec3 point, int side, int node_count, double margin, double weight);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  const ResidualContext* ctx_;
  glm::dvec3 point_;
  int side_;
  int nodes_;
  double margin_, weight_;
};

}  // namespace bc::fit
