// The fit's field math: the Taylor-number kernels agree with the renderer's, and the
// residuals' analytic Jacobians agree with central differences, for every kernel and mode.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/error.h"
#include "core/ray_math_cpu.h"
#include "fit/blob_field.h"
#include "fit/fit_residuals.h"
#include "fit/kernel_taylor.h"

namespace bc::fit {
namespace {

FieldSettings settings(int kernel, int mode, double threshold = 0.5)
{
  FieldSettings f;
  f.kernel = kernel;
  f.mode = mode;
  f.threshold = threshold;
  f.sharpness = 3.5;
  return f;
}

TEST(FitKernelTaylor, MatchesTheRendererKernelsForAllFive)
{
  for (int kernel = 0; kernel < 5; ++kernel) {
    RenderParams p = kernel_params(settings(kernel, BC_MODE_SUM));
    for (int i = 0; i <= 1000; ++i) {
      double q = i / 1000.0 * 1.05;
      Taylor2 v = taylor_kernels::kernel_value(&p, Taylor2::variable(std::max(q, 1e-12)));
      double q_used = std::max(q, 1e-12);
      ASSERT_NEAR(v.v, cpu64::kernel_value(&p, q_used), 1e-12) << kernel_name(kernel) << " q=" << q;
      if (q_used < 1) {
        ASSERT_NEAR(v.d, cpu64::kernel_slope(&p, q_used), 1e-9 * (1 + std::fabs(v.d))) << kernel_name(kernel) << " q=" << q;
      }
      KernelDerivatives kd = kernel_derivatives(p, q);
      ASSERT_NEAR(kd.k, cpu64::kernel_value(&p, q), 1e-12);
      ASSERT_NEAR(kd.k1, cpu64::kernel_slope(&p, q), 1e-12);
      // The second derivative against a central difference of the renderer's slope.
      if (q > 0.01 && q < 0.99 && std::fabs(q - 0.25) > 0.01) {  // cubic switches branch at q = 1/4
        double h = 1e-6;
        double fd = (cpu64::kernel_slope(&p, q + h) - cpu64::kernel_slope(&p, q - h)) / (2 * h);
        ASSERT_NEAR(kd.k2, fd, 1e-5 * (1 + std::fabs(fd))) << kernel_name(kernel) << " q=" << q;
      }
    }
  }
}

// A context with weights and a floor that make every term of the Jacobians matter.
ResidualContext test_context(int kernel, int mode, double threshold)
{
  FieldSettings f = settings(kernel, mode, threshold);
  ResidualContext ctx;
  ctx.params = kernel_params(f);
  ctx.mode = mode;
  ctx.threshold = f.threshold;
  ctx.gradient_floor = 0.05;
  ctx.inv_diagonal = 1 / 3.0;
  ctx.normal_weight = 0.3;
  return ctx;
}

struct NodeBlocks {
  double centre[3];
  double log_radius;
  double strength;
};

// Analytic Jacobians of one cost function against central differences.
void check_jacobians(const ceres::CostFunction& cost, std::vector<NodeBlocks>& nodes, const std::string& label)
{
  std::vector<double*> params;
  for (NodeBlocks& n : nodes) {
    params.push_back(n.centre);
    params.push_back(&n.log_radius);
    params.push_back(&n.strength);
  }
  int rows = cost.num_residuals();
  std::vector<double> r(rows), rp(rows), rm(rows);
  std::vector<std::vector<double>> jac(params.size());
  std::vector<double*> jp(params.size());
  for (size_t b = 0; b < params.size(); ++b) {
    jac[b].assign(rows * cost.parameter_block_sizes()[b], 0);
    jp[b] = jac[b].data();
  }
  ASSERT_TRUE(cost.Evaluate(params.data(), r.data(), jp.data()));
  for (size_t b = 0; b < params.size(); ++b) {
    int size = cost.parameter_block_sizes()[b];
    for (int k = 0; k < size; ++k) {
      double saved = params[b][k];
      double h = 1e-6 * std::max(1.0, std::fabs(saved));
      params[b][k] = saved + h;
      cost.Evaluate(params.data(), rp.data(), nullptr);
      params[b][k] = saved - h;
      cost.Evaluate(params.data(), rm.data(), nullptr);
      params[b][k] = saved;
      for (int row = 0; row < rows; ++row) {
        double fd = (rp[row] - rm[row]) / (2 * h);
        double an = jac[b][row * size + k];
        ASSERT_NEAR(an, fd, 2e-5 * (1 + std::fabs(fd))) << label << " block " << b << " param " << k << " row " << row;
      }
    }
  }
}

TEST(FitResiduals, AnalyticJacobiansMatchCentralDifferences)
{
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  for (int mode : {BC_MODE_SUM, BC_MODE_RATIO})
    for (int kernel = 0; kernel < 5; ++kernel) {
      ResidualContext ctx = test_context(kernel, mode, mode == BC_MODE_SUM ? 0.4 : 0.3);
      const double margin = 0.05;  // keeps the hinge active at these points
      for (int trial = 0; trial < 4; ++trial) {
        std::vector<NodeBlocks> nodes;
        for (int m = 0; m < 4; ++m)
          nodes.push_back({{u(rng), u(rng), u(rng)}, std::log(0.9 + u(rng)), 1 + u(rng)});
        glm::dvec3 x(u(rng), u(rng), u(rng));
        glm::dvec3 n = glm::normalize(glm::dvec3(u(rng), u(rng), 1));
        std::string label = std::string(kernel_name(kernel)) + "/" + mode_name(mode) + " trial " + std::to_string(trial);
        check_jacobians(SurfaceSampleCost(&ctx, x, n, 4), nodes, "surface " + label);
        check_jacobians(VolumeSampleCost(&ctx, x, 1, 4, margin, 0.7), nodes, "volume inside " + label);
        check_jacobians(VolumeSampleCost(&ctx, x, -1, 4, margin, 0.7), nodes, "volume outside " + label);
      }
    }
}

TEST(FitResiduals, ConstantBlocksComeFromStorageAndMatchTheFullLayout)
{
  // Radii only (or radii + strengths): Ceres passes only the fitted blocks, the cost reads
  // centres (and strengths) from the nodes' storage. Residuals and the fitted blocks'
  // Jacobians must equal the all-blocks layout's.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  for (int mode : {BC_MODE_SUM, BC_MODE_RATIO})
    for (FittedBlocks fitted : {FittedBlocks{false, false}, FittedBlocks{false, true}, FittedBlocks{true, false}}) {
      ResidualContext ctx = test_context(0, mode, 0.4);
      std::vector<NodeBlocks> nodes;
      for (int m = 0; m < 4; ++m) nodes.push_back({{u(rng), u(rng), u(rng)}, std::log(0.9 + u(rng)), 1 + u(rng)});
      glm::dvec3 x(u(rng) * 0.3, u(rng) * 0.3, u(rng) * 0.3);
      glm::dvec3 n = glm::normalize(glm::dvec3(u(rng), u(rng), 1));
      SampleNodes subset{4, fitted, {}};
      std::vector<double*> all_params, fitted_params;
      for (NodeBlocks& b : nodes) {
        for (double* p : {b.centre, &b.log_radius, &b.strength}) {
          all_params.push_back(p);
          subset.stored.push_back(p);
        }
        if (fitted.centre) fitted_params.push_back(b.centre);
        fitted_params.push_back(&b.log_radius);
        if (fitted.strength) fitted_params.push_back(&b.strength);
      }
      SurfaceSampleCost full_cost(&ctx, x, n, 4), subset_cost(&ctx, x, n, subset);
      ASSERT_EQ(subset_cost.parameter_block_sizes().size(), fitted_params.size());
      std::vector<std::vector<double>> full_jac(all_params.size()), sub_jac(fitted_params.size());
      std::vector<double*> fj, sj;
      for (size_t b = 0; b < all_params.size(); ++b) {
        full_jac[b].assign(4 * full_cost.parameter_block_sizes()[b], 0);
        fj.push_back(full_jac[b].data());
      }
      for (size_t b = 0; b < fitted_params.size(); ++b) {
        sub_jac[b].assign(4 * subset_cost.parameter_block_sizes()[b], 7);  // 7: must be overwritten
        sj.push_back(sub_jac[b].data());
      }
      double rf[4], rs[4];
      ASSERT_TRUE(full_cost.Evaluate(all_params.data(), rf, fj.data()));
      ASSERT_TRUE(subset_cost.Evaluate(fitted_params.data(), rs, sj.data()));
      for (int r = 0; r < 4; ++r) EXPECT_DOUBLE_EQ(rs[r], rf[r]);
      size_t k = 0;
      for (size_t b = 0; b < all_params.size(); ++b) {
        int kind = static_cast<int>(b % 3);
        if (kind == 0 && !fitted.centre) continue;
        if (kind == 2 && !fitted.strength) continue;
        ASSERT_EQ(sub_jac[k].size(), full_jac[b].size());
        for (size_t e = 0; e < full_jac[b].size(); ++e) EXPECT_DOUBLE_EQ(sub_jac[k][e], full_jac[b][e]) << "block " << b;
        ++k;
      }
      // A subset without the constants' storage is refused, not read out of bounds.
      EXPECT_THROW(SurfaceSampleCost(&ctx, x, n, SampleNodes{4, fitted, {}}), Error);
    }
}

TEST(FitResiduals, FieldMatchesBlobFieldAndTheRenderersNormal)
{
  // The residuals' F and grad F equal BlobField's (the field the metrics and renderer use).
  for (int mode : {BC_MODE_SUM, BC_MODE_RATIO})
    for (int kernel = 0; kernel < 5; ++kernel) {
      FieldSettings f = settings(kernel, mode);
      std::vector<SceneNode> scene_nodes = {{{0, 0, 0}, 1.0, 1.0}, {{0.5, 0.1, 0}, 0.8, 1.3}, {{-0.2, 0.4, 0.3}, 0.6, 0.7}};
      std::vector<NodeBlocks> nodes;
      for (const SceneNode& n : scene_nodes)
        nodes.push_back({{n.centre.x, n.centre.y, n.centre.z}, std::log(n.radius), n.strength});
      std::vector<const double*> params;
      for (NodeBlocks& n : nodes) {
        params.push_back(n.centre);
        params.push_back(&n.log_radius);
        params.push_back(&n.strength);
      }
      ResidualContext ctx;
      ctx.params = kernel_params(f);
      ctx.mode = mode;
      BlobField field(f, scene_nodes);
      SampleField sf;
      for (glm::dvec3 x : {glm::dvec3(0.1, 0.2, 0.05), glm::dvec3(0.3, -0.1, 0.2), glm::dvec3(-0.1, 0.3, 0.4)}) {
        evaluate_sample_field(ctx, x, params.data(), 3, false, sf);
        glm::dvec3 g;
        double v = field.value_gradient(x, g);
        EXPECT_NEAR(sf.f, v, 1e-12);
        EXPECT_NEAR(glm::length(sf.g - g), 0, 1e-12);
      }
    }
}

}  // namespace
}  // namespace bc::fit
