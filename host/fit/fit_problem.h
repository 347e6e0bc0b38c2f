#pragma once
// Builds the Ceres problem over the samples and nodes, and solves it in a few rounds: each
// round bounds every radius (and centre) to a padded support, so the sparsity computed from
// a spatial grid at the start of the round stays exact; the next round re-bins.
#include <iosfwd>
#include <string>
#include <vector>

#include "fit/fit_samples.h"
#include "scene/scene.h"

namespace bc::fit {

struct FitOptions {
  FieldSettings field;
  bool fit_centres = false;
  bool fit_strengths = false;
  int max_iterations = 100;     // over all rounds
  int rounds = 8;
  int round_iterations = 15;    // at most per round, so the supports are re-binned often
  // A round ends when an iteration lowers the cost by less than this fraction: on the bunny
  // the iterations past 1e-4 (half of 100) moved the RMS by 0.001% of the diagonal.
  double function_tolerance = 1e-4;
  double distance_weight = 1;
  double normal_weight = 0.02;
  double volume_weight = 1;
  double margin = 0;            // hinge margin for volume samples, x diagonal
  double axis_margin = 0.5;     // medial-axis samples: hinge margin, x their depth
  // medial-axis samples: hinge weight. At 10 the hinges, unreachable in the corners of the
  // table top's sharp rim, inflated the whole top and its legs (target->fit p99 1.09%); at 3
  // the five procedural targets stay in one piece at 300 nodes with p99 <= 0.93%.
  double axis_weight = 3;
  double loss_scale = 0.01;     // Huber scale, x diagonal
  double support_growth = 0.2;  // a radius may grow by this fraction per round
  double centre_travel = 0.1;   // a centre may move this fraction of its radius per round
  double gradient_floor = 0.05; // g0 = this x T / median initial R
  double min_radius = 1e-3;     // x diagonal
  double min_strength = 0.05, max_strength = 20;
  int threads = 2;
};

struct FitResult {
  std::vector<SceneNode> nodes;
  int iterations = 0;
  int rounds = 0;
  double seconds = 0;
  double initial_cost = 0, final_cost = 0;
  std::string termination;
  size_t residual_blocks = 0;
  size_t unreached_samples = 0;   // in the last round: samples no node's support can reach
  double mean_nodes_per_residual = 0;
  double surface_cost = 0, volume_cost = 0;  // final cost split by residual kind
};

// progress: one line per iteration, or nullptr for silence.
FitResult fit_nodes(const FitSamples& samples, const std::vector<SceneNode>& initial, const FitOptions& options,
                    std::ostream* progress);

}  // namespace bc::fit
