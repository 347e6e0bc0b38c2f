#pragma once
// `blobcast fit` end to end: target mesh -> samples -> initial nodes -> Ceres fit -> scene,
// error measurement, report and side-by-side image.
#include <iosfwd>
#include <string>
#include <vector>

#include "fit/fit_metrics.h"
#include "fit/fit_problem.h"
#include "fit/fit_samples.h"
#include "fit/node_placement.h"
#include "fit/triangle_mesh.h"
#include "scene/scene.h"

namespace bc::fit {

struct FitRequest {
  std::string target;        // mesh file
  std::string scene_path;    // output scene (empty: not written)
  std::string report_path;   // output report (empty: none)
  std::string image_path;    // side-by-side PNG (empty: none)
  std::string centres_path;  // scene whose node centres are used (empty: placed automatically)
  int nodes = 0;             // 0 with centres_path: as many as the file has
  uint64_t seed = 1;
  double radius_scale = 0.9; // initial solo radius / distance to the surface
  double relative_tolerance = 0.5; // placement: cover tolerance cap, x the inscribed ball's radius
  bool axis_samples = true;  // the inscribed balls' centres join the inside samples
  double axis_spacing = 0.5; // ... at least this x their radius apart
  int calibration_sweeps = 40; // per-node radius calibration after the common factor (0: none)
  double join_margin = 1.05;  // after the fit, F >= this x T all along the medial axis (0: no repair)
  glm::dvec3 view{0.45, 0.3, 1.0};  // camera direction from the target's centre
  int image_size = 512;      // camera width and height of the written scene and of each image panel
  double error_full_scale = 0.01; // the error panel's red: this x the diagonal or more
  std::string device;        // OpenCL device selector for the image
  FitOptions fit;
  SamplingOptions sampling;
  MetricOptions metrics;
};

struct FitOutcome {
  MeshSummary mesh;
  size_t surface_samples = 0, interior_samples = 0, exterior_samples = 0;
  size_t surface_samples_raised_from = 0;  // the requested surface samples, when --nodes needed more (else 0)
  size_t candidates = 0;    // inscribed balls centres were chosen from
  size_t axis_samples = 0;  // inside samples on the medial axis (the candidates' centres)
  double balance_factor = 1;     // the common radius factor
  RadiusCalibration calibration; // the per-node calibration after it
  JoinRepair join_repair;        // after the fit (none with --centres or join_margin 0)
  size_t nodes_for_thin_parts = 0; // placement: nodes the thinnest parts need (0 with --centres)
  std::vector<std::string> warnings;
  FitResult result;
  FitError error;
  Scene scene;
  double sampling_seconds = 0, placement_seconds = 0, metric_seconds = 0, image_seconds = 0, total_seconds = 0;
};

// progress: stage and iteration lines (nullptr: none); warnings: each warning as a
// "blobcast: warning: " line as soon as it is known (nullptr: only in the outcome).
FitOutcome run_fit(const FitRequest& request, std::ostream* progress, std::ostream* warnings = nullptr);

std::string fit_report_json(const FitRequest& request, const FitOutcome& outcome);

}  // namespace bc::fit
