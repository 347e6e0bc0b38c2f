#include "fit/fit_problem.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <ostream>

#include <ceres/ceres.h>

#include "core/error.h"
#include "fit/fit_residuals.h"
#include "fit/kernel_taylor.h"
#include "fit/sphere_grid.h"

namespace bc::fit {
namespace {

struct NodeParameters {
  double centre[3];
  double log_radius;
  double strength;
};

class ProgressPrinter : public ceres::IterationCallback {
 public:
  ProgressPrinter(std::ostream* out, int round, int first_iteration) : out_(out), round_(round), first_(first_iteration) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override
  {
    if (out_) {
      char line[200];
      std::snprintf(line, sizeof line, "fit: round %d iteration %3d: cost %.6e  change %+.3e  |gradient| %.2e  |step| %.2e  %s  %.2f s\n",
                    round_, first_ + s.iteration, s.cost, -s.cost_change, s.gradient_max_norm, s.step_norm,
                    s.step_is_successful ? "accepted" : "rejected", s.cumulative_time_in_seconds);
      *out_ << line << std::flush;
    }
    return ceres::SOLVER_CONTINUE;
  }

 private:
  std::ostream* out_;
  int round_, first_;
};

}  // namespace

FitResult fit_nodes(const FitSamples& samples, const std::vector<SceneNode>& initial, const FitOptions& o,
                    std::ostream* progress)
{
  auto t0 = std::chrono::steady_clock::now();
  FitResult result;
  const double L = samples.diagonal;
  std::vector<NodeParameters> nodes(initial.size());
  for (size_t i = 0; i < initial.size(); ++i)
    nodes[i] = {{initial[i].centre.x, initial[i].centre.y, initial[i].centre.z}, std::log(initial[i].radius),
                initial[i].strength};

  std::vector<double> radii;
  for (const SceneNode& n : initial) radii.push_back(n.radius);
  std::nth_element(radii.begin(), radii.begin() + radii.size() / 2, radii.end());
  double median_radius = radii[radii.size() / 2];

  ResidualContext ctx;
  ctx.params = kernel_params(o.field);
  ctx.mode = o.field.mode;
  ctx.threshold = o.field.threshold;
  ctx.gradient_floor = o.gradient_floor * o.field.threshold / median_radius;
  ctx.inv_diagonal = 1 / L;
  ctx.distance_weight = o.distance_weight;
  ctx.normal_weight = o.normal_weight;

  int remaining = o.max_iterations;
  bool first_round = true;
  for (int round = 1; round <= o.rounds && remaining > 0; ++round) {
    // Padded supports for this round: the bounds below keep every node inside its pad.
    std::vector<glm::dvec3> centres(nodes.size());
    std::vector<double> reach(nodes.size()), pad_radius(nodes.size()), travel(nodes.size());
    for (size_t i = 0; i < nodes.size(); ++i) {
      double R = std::exp(nodes[i].log_radius);
      centres[i] = {nodes[i].centre[0], nodes[i].centre[1], nodes[i].centre[2]};
      pad_radius[i] = R * (1 + o.support_growth);
      travel[i] = o.fit_centres ? o.centre_travel * R : 0;
      reach[i] = pad_radius[i] + std::sqrt(3.0) * travel[i];
    }
    SphereGrid grid(centres, reach);

    ceres::Problem::Options problem_options;
    problem_options.cost_function_ownership = ceres::TAKE_OWNERSHIP;
    problem_options.loss_function_ownership = ceres::TAKE_OWNERSHIP;
    ceres::Problem problem(problem_options);
    std::vector<uint32_t> reached;
    std::vector<double*> blocks;
    SampleNodes sample_nodes;
    sample_nodes.fitted = {o.fit_centres, o.fit_strengths};
    const bool all_fitted = o.fit_centres && o.fit_strengths;
    size_t unreached = 0, entries = 0, residual_blocks = 0;
    std::vector<ceres::ResidualBlockId> surface_ids, volume_ids;
    auto gather = [&](glm::dvec3 p) {
      grid.containing(p, reached);
      blocks.clear();
      sample_nodes.count = static_cast<int>(reached.size());
      sample_nodes.stored.clear();
      for (uint32_t n : reached) {
        if (o.fit_centres) blocks.push_back(nodes[n].centre);
        blocks.push_back(&nodes[n].log_radius);
        if (o.fit_strengths) blocks.push_back(&nodes[n].strength);
        if (!all_fitted) {
          sample_nodes.stored.push_back(nodes[n].centre);
          sample_nodes.stored.push_back(&nodes[n].log_radius);
          sample_nodes.stored.push_back(&nodes[n].strength);
        }
      }
      entries += reached.size();
      return !reached.empty();
    };
    for (const SurfaceSample& s : samples.surface) {
      if (!gather(s.point)) {
        ++unreached;
        continue;
      }
      surface_ids.push_back(
          problem.AddResidualBlock(new SurfaceSampleCost(&ctx, s.point, s.normal, sample_nodes),
                                   new ceres::HuberLoss(o.loss_scale), blocks));
      ++residual_blocks;
    }
    for (const VolumeSample& v : samples.volume) {
      if (!gather(v.point)) {
        if (v.side > 0) ++unreached;  // an exterior sample no node reaches is satisfied
        continue;
      }
      volume_ids.push_back(
          problem.AddResidualBlock(new VolumeSampleCost(&ctx, v.point, v.side, sample_nodes,
                                                        v.on_axis ? o.axis_margin * v.depth / L : o.margin,
                                                        v.on_axis ? o.axis_weight : o.volume_weight),
                                   // The axis samples lie inside by construction (no outliers to
                                   // be robust against), and under Huber a badly violated one,
                                   // a thin part breaking, would pull no harder than a small one.
                                   v.on_axis ? nullptr : new ceres::HuberLoss(o.loss_scale), blocks));
      ++residual_blocks;
    }
    if (residual_blocks == 0) fail("fit: no sample lies inside any node's support (the nodes miss the target)");

    double log_min = std::log(o.min_radius * L);
    for (size_t i = 0; i < nodes.size(); ++i) {
      NodeParameters& n = nodes[i];
      if (!problem.HasParameterBlock(&n.log_radius)) continue;
      problem.SetParameterLowerBound(&n.log_radius, 0, std::min(log_min, n.log_radius));
      problem.SetParameterUpperBound(&n.log_radius, 0, std::log(pad_radius[i]));
      if (o.fit_centres) {
        for (int a = 0; a < 3; ++a) {
          problem.SetParameterLowerBound(n.centre, a, n.centre[a] - travel[i]);
          problem.SetParameterUpperBound(n.centre, a, n.centre[a] + travel[i]);
        }
      }
      if (o.fit_strengths) {
        problem.SetParameterLowerBound(&n.strength, 0, std::min(o.min_strength, n.strength));
        problem.SetParameterUpperBound(&n.strength, 0, std::max(o.max_strength, n.strength));
      }
    }

    ceres::Solver::Options so;
    so.minimizer_type = ceres::TRUST_REGION;
    so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
    so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    so.max_num_iterations = round == o.rounds ? remaining : std::min(remaining, o.round_iterations);
    so.num_threads = o.threads;
    so.function_tolerance = o.function_tolerance;
    so.gradient_tolerance = 1e-12;
    so.parameter_tolerance = 1e-9;
    so.logging_type = ceres::SILENT;
    ProgressPrinter printer(progress, round, result.iterations);
    so.callbacks.push_back(&printer);
    ceres::Solver::Summary summary;
    if (progress)
      *progress << "fit: round " << round << ": " << residual_blocks << " residual blocks, "
                << (residual_blocks ? static_cast<double>(entries) / (samples.surface.size() + samples.volume.size()) : 0)
                << " nodes per sample, " << unreached << " samples unreached\n";
    ceres::Solve(so, &problem, &summary);
    if (summary.termination_type == ceres::FAILURE)
      fail("fit: the solver failed in round ", round, ": ", summary.message);
    int used = static_cast<int>(summary.iterations.size()) - 1;  // iteration 0 is the initial state
    result.iterations += std::max(used, 0);
    remaining -= std::max(used, 1);
    if (first_round) result.initial_cost = summary.initial_cost;
    first_round = false;
    result.final_cost = summary.final_cost;
    result.termination = summary.message;
    result.rounds = round;
    result.residual_blocks = residual_blocks;
    result.unreached_samples = unreached;
    result.mean_nodes_per_residual = static_cast<double>(entries) / std::max<size_t>(1, samples.surface.size() + samples.volume.size());

    ceres::Problem::EvaluateOptions eval;
    eval.num_threads = o.threads;
    eval.residual_blocks = surface_ids;
    problem.Evaluate(eval, &result.surface_cost, nullptr, nullptr, nullptr);
    eval.residual_blocks = volume_ids;
    problem.Evaluate(eval, &result.volume_cost, nullptr, nullptr, nullptr);
    if (progress)
      *progress << "fit: round " << round << " cost: surface " << result.surface_cost << ", volume " << result.volume_cost
                << "; seconds: residuals " << summary.residual_evaluation_time_in_seconds << ", jacobians "
                << summary.jacobian_evaluation_time_in_seconds << ", linear solver " << summary.linear_solver_time_in_seconds
                << "\n";

    // Another round only if a pad bound is active: otherwise the bounds did not matter.
    bool bound_active = false;
    for (size_t i = 0; i < nodes.size(); ++i) {
      if (std::exp(nodes[i].log_radius) > pad_radius[i] * (1 - 1e-3)) bound_active = true;
      if (o.fit_centres)
        for (int a = 0; a < 3; ++a)
          if (std::fabs(nodes[i].centre[a] - centres[i][a]) > travel[i] * (1 - 1e-3)) bound_active = true;
    }
    if (progress)
      *progress << "fit: round " << round << " done: " << summary.message << (bound_active ? " (a support bound is active: re-binning)" : "") << "\n";
    if (!bound_active && summary.termination_type == ceres::CONVERGENCE) break;
  }

  result.nodes.resize(nodes.size());
  for (size_t i = 0; i < nodes.size(); ++i)
    result.nodes[i] = {{nodes[i].centre[0], nodes[i].centre[1], nodes[i].centre[2]}, std::exp(nodes[i].log_radius),
                       nodes[i].strength};
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace bc::fit
