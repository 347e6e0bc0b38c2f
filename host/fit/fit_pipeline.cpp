#include "fit/fit_pipeline.h"

#include <chrono>
#include <cmath>
#include <ostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "app/render_job.h"
#include "core/error.h"
#include "fit/blob_field.h"
#include "fit/comparison_image.h"
#include "fit/fit_scene.h"
#include "fit/mesh_bvh.h"
#include "fit/mesh_preview.h"
#include "fit/node_placement.h"
#include "fit/parallel_for.h"
#include "fit/procedural_meshes.h"
#include "io/atomic_file.h"
#include "io/image_output.h"
#include "render/frame_setup.h"
#include "scene/scene_writer.h"

namespace bc::fit {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// At most this many times the requested surface samples are drawn to give the nodes enough
// inscribed balls to choose from; beyond it --nodes is refused (lower it or raise --samples).
constexpr size_t kMaxSampleRaise = 8;

}  // namespace

FitOutcome run_fit(const FitRequest& rq, std::ostream* progress, std::ostream* warnings)
{
  auto t_start = Clock::now();
  FitOutcome out;
  if (rq.nodes < 0) fail(rq.target, ": --nodes ", rq.nodes, " must be at least 1");
  if (rq.nodes == 0 && rq.centres_path.empty()) fail(rq.target, ": --nodes 0: at least one node is needed");
  if (!(rq.fit.field.threshold > 0)) fail(rq.target, ": --threshold ", rq.fit.field.threshold, " must be > 0");
  if (rq.fit.field.mode != BC_MODE_SUM && rq.fit.field.mode != BC_MODE_RATIO)
    fail(rq.target, ": --mode ", mode_name(rq.fit.field.mode), " cannot be fitted (use sum or ratio)");

  // Target.
  std::string procedural = procedural_name_of(rq.target);
  TriangleMesh mesh = procedural.empty() ? load_mesh(rq.target) : procedural_mesh(procedural_target(procedural));
  out.mesh = prepare_mesh(mesh);
  MeshBvh bvh(mesh);
  const double L = out.mesh.diagonal();
  if (progress)
    *progress << "fit: target " << rq.target << ": " << out.mesh.vertices << " vertices, " << out.mesh.triangles
              << " triangles, " << out.mesh.components << (out.mesh.components == 1 ? " component, " : " components, ") << out.mesh.boundary_edges << " boundary edges"
              << (out.mesh.flipped ? ", triangles reversed to face outward" : "") << ", diagonal " << L << "\n";

  auto t = Clock::now();
  SamplingOptions so = rq.sampling;
  so.seed = rq.seed;
  so.threads = rq.fit.threads;
  FitSamples samples = sample_target(bvh, out.mesh, so);
  out.surface_samples = samples.surface.size();
  out.interior_samples = samples.interior_count();
  out.exterior_samples = samples.volume.size() - out.interior_samples;
  out.sampling_seconds = since(t);

  // Initial nodes.
  t = Clock::now();
  std::vector<SceneNode> initial;
  std::vector<MedialBall> axis_balls;  // the spaced medial axis (not with --centres)
  std::vector<AxisLink> axis;
  if (!rq.centres_path.empty()) {
    Scene given = load_scene(rq.centres_path);
    if (given.nodes.empty()) fail(rq.centres_path, ": the scene has no nodes to take centres from");
    if (rq.nodes != 0 && static_cast<size_t>(rq.nodes) != given.nodes.size())
      fail(rq.centres_path, ": holds ", given.nodes.size(), " nodes but --nodes asks for ", rq.nodes);
    std::vector<glm::dvec3> centres;
    for (const SceneNode& n : given.nodes) centres.push_back(n.centre);
    initial = nodes_at_centres(rq.fit.field, bvh, centres, rq.radius_scale, 0.01 * L);
    out.candidates = centres.size();
  } else {
    size_t wanted = static_cast<size_t>(rq.nodes);
    std::vector<MedialBall> balls = medial_balls(bvh, samples, samples.surface.size(), rq.fit.threads);
    if (wanted > balls.size() && !balls.empty()) {
      // The nodes are chosen among the inscribed balls, at most one per surface sample:
      // more nodes than that need more surface samples, which a fit with that many nodes
      // can use anyway (the volume samples, including the interior ones, stay as asked).
      size_t asked = samples.surface.size();
      size_t needed = static_cast<size_t>(std::ceil(1.25 * static_cast<double>(asked) * wanted / balls.size()));
      so.surface_samples = static_cast<int>(std::min(needed, kMaxSampleRaise * asked));
      if (progress)
        *progress << "fit: --nodes " << wanted << " needs more than the " << balls.size() << " inscribed balls of "
                  << asked << " surface samples: sampling " << so.surface_samples << " surface samples\n";
      samples = sample_target(bvh, out.mesh, so);
      out.surface_samples_raised_from = asked;
      out.surface_samples = samples.surface.size();
      out.interior_samples = samples.interior_count();
      out.exterior_samples = samples.volume.size() - out.interior_samples;
      balls = medial_balls(bvh, samples, samples.surface.size(), rq.fit.threads);
    }
    out.candidates = balls.size();
    // The inscribed balls' centres lie on the medial axis, inside the target: as inside
    // samples they ask for F > T all along each thin part's axis, which keeps a leg one
    // piece where its surface samples alone would accept a string of beads; the links
    // between them are where the repair after the fit checks F.
    axis_balls = spaced_balls(balls, rq.axis_spacing);
    axis = axis_tree(bvh, axis_balls, L);
    if (rq.axis_samples) {
      std::vector<MedialBall> inside = axis_balls, bridges = bridge_balls(bvh, axis_balls, axis_links(axis_balls, L));
      inside.insert(inside.end(), bridges.begin(), bridges.end());
      for (const MedialBall& b : inside) samples.volume.push_back({b.centre, 1, b.radius, true});
      out.axis_samples = inside.size();
    }
    BallChoice choice = choose_covering_balls(balls, samples, wanted, rq.target, rq.relative_tolerance);
    out.nodes_for_thin_parts = choice.nodes_for_thin_parts;
    if (choice.nodes_for_thin_parts > wanted) {
      std::ostringstream w;
      w << rq.target << ": the thinnest part (near " << choice.thinnest_at.x << ", " << choice.thinnest_at.y << ", "
        << choice.thinnest_at.z << ", " << 200 * choice.thinnest_radius / L << "% of the diagonal across) needs about "
        << choice.nodes_for_thin_parts << " nodes to stay in one piece; with " << wanted
        << " the thin parts may break into separate blobs (raise --nodes)";
      out.warnings.push_back(w.str());
      if (warnings) *warnings << "blobcast: warning: " << w.str() << "\n";
    }
    for (const MedialBall& b : choice.balls)
      initial.push_back({b.centre, support_radius_for(rq.fit.field, 1.0, b.radius * rq.radius_scale), 1.0});
  }
  out.balance_factor = balance_radii(rq.fit.field, initial, samples);
  if (rq.calibration_sweeps > 0)
    out.calibration = calibrate_radii(rq.fit.field, initial, samples, rq.fit.min_radius * L, L, rq.calibration_sweeps);
  out.placement_seconds = since(t);
  if (progress)
    *progress << "fit: " << samples.surface.size() << " surface samples, " << out.interior_samples << " interior, "
              << out.exterior_samples << " exterior; " << initial.size() << " nodes ("
              << (rq.centres_path.empty() ? "placed on inscribed balls" : "centres from " + rq.centres_path)
              << "), radii balanced by a factor " << out.balance_factor << ", then calibrated per node in "
              << out.calibration.sweeps << " sweeps (last step " << out.calibration.last_step << ", "
              << out.calibration.unreached << " surface samples outside every support)\n";

  // Fit.
  out.result = fit_nodes(samples, initial, rq.fit, progress);
  if (rq.join_margin > 0 && !axis.empty()) {
    t = Clock::now();
    out.join_repair = repair_axis_joins(rq.fit.field, out.result.nodes, axis_balls, axis, rq.join_margin, L);
    if (progress)
      *progress << "fit: medial axis: " << out.join_repair.broken_links << " of " << axis.size()
                << " links broken (F < T) after the fit; " << out.join_repair.low_before << " points on and around them below "
                << rq.join_margin << " x T; " << out.join_repair.nodes_grown << " nodes grown in " << out.join_repair.sweeps
                << " sweeps, " << out.join_repair.low_after << " left (" << since(t) << " s)\n";
  }

  // Scene.
  Camera cam = framing_camera(out.mesh.lo, out.mesh.hi, rq.view, rq.image_size, rq.image_size);
  out.scene = fit_scene(rq.fit.field, out.result.nodes, cam, rq.scene_path.empty() ? "fit" : rq.scene_path);
  validate_scene(out.scene);
  if (!rq.scene_path.empty()) write_scene(out.scene, rq.scene_path);

  // Error.
  t = Clock::now();
  BlobField field(rq.fit.field, out.result.nodes);
  MetricOptions mo = rq.metrics;
  mo.threads = rq.fit.threads;
  MeasuredSurface measured;
  out.error = measure_fit(field, bvh, out.mesh.lo, out.mesh.hi, mo, &measured);
  out.metric_seconds = since(t);

  // Image: target (CPU ray caster) | fit (DeviceRenderer) | error on the target, same camera.
  if (!rq.image_path.empty()) {
    t = Clock::now();
    RenderSession session(rq.device);
    RenderRequest job;
    job.source.scene = out.scene;
    RenderResult fitted_job = run_render_job(session, job, nullptr);
    const RenderedImage& fitted = fitted_job.image;
    FrameSetup frame = prepare_frame(out.scene);  // the target's rays: the same camera
    std::vector<glm::dvec3> hits;
    RenderedImage target = render_mesh(bvh, frame, out.scene.camera.position, rq.fit.threads, &hits);
    FitDistance distance(field, measured.iso, measured.spacing, L);
    std::vector<double> error(hits.size(), -1);
    parallel_for(hits.size(), rq.fit.threads, [&](size_t k) {
      if (target.pixels[k].status == BC_STATUS_MISS) return;
      double d = distance(hits[k]);
      error[k] = std::isfinite(d) ? d / L : INFINITY;
    });
    ComparisonNumbers numbers{out.error, out.mesh.components, out.result.nodes.size(), rq.error_full_scale};
    write_image(rq.image_path, comparison_image(target, fitted, error_panel(target, error, rq.error_full_scale), numbers));
    out.image_seconds = since(t);
    if (progress)
      *progress << "fit: image " << rq.image_path << " (target | fit on " << fitted_job.device << " | error)\n";
  }
  out.total_seconds = since(t_start);
  if (!rq.report_path.empty()) write_file_atomically(rq.report_path, fit_report_json(rq, out));
  return out;
}

std::string fit_report_json(const FitRequest& rq, const FitOutcome& o)
{
  using nlohmann::json;
  auto pct = [](double x) { return 100 * x; };
  auto stats = [&](const DistanceStats& d) {
    return json{{"rms_percent", pct(d.rms)},
                {"mean_percent", pct(d.mean)},
                {"max_percent", pct(d.max)},
                {"p99_percent", pct(d.p99)},
                {"max_at", {d.max_at.x, d.max_at.y, d.max_at.z}},
                {"samples", d.samples}};
  };
  json points = json::array();
  for (const glm::dvec3& p : o.error.component_at) points.push_back({p.x, p.y, p.z});
  json j;
  j["target"] = rq.target;
  j["scene"] = rq.scene_path;
  j["mesh"] = {{"vertices", o.mesh.vertices},
               {"triangles", o.mesh.triangles},
               {"boundary_edges", o.mesh.boundary_edges},
               {"components", o.mesh.components},
               {"bounding_box", {{o.mesh.lo.x, o.mesh.lo.y, o.mesh.lo.z}, {o.mesh.hi.x, o.mesh.hi.y, o.mesh.hi.z}}},
               {"diagonal", o.mesh.diagonal()}};
  j["field"] = {{"kernel", kernel_name(rq.fit.field.kernel)},
                {"mode", mode_name(rq.fit.field.mode)},
                {"threshold", rq.fit.field.threshold},
                {"sharpness", rq.fit.field.sharpness}};
  j["nodes"] = o.result.nodes.size();
  j["node_centres"] = rq.centres_path.empty() ? "inscribed balls (automatic)" : rq.centres_path;
  j["fitted"] = {{"radii", true}, {"centres", rq.fit.fit_centres}, {"strengths", rq.fit.fit_strengths}};
  j["seed"] = rq.seed;
  j["warnings"] = o.warnings;
  j["nodes_for_thin_parts"] = o.nodes_for_thin_parts;
  j["samples"] = {{"surface", o.surface_samples},
                  {"surface_raised_from", o.surface_samples_raised_from},
                  {"interior", o.interior_samples},
                  {"exterior", o.exterior_samples},
                  {"medial_axis", o.axis_samples}};
  j["solver"] = {{"iterations", o.result.iterations},
                 {"rounds", o.result.rounds},
                 {"residual_blocks", o.result.residual_blocks},
                 {"mean_nodes_per_sample", o.result.mean_nodes_per_residual},
                 {"initial_cost", o.result.initial_cost},
                 {"final_cost", o.result.final_cost},
                 {"termination", o.result.termination},
                 {"threads", rq.fit.threads}};
  j["error"] = {{"rms_percent_of_diagonal", pct(o.error.rms)},
                {"hausdorff_percent_of_diagonal", pct(o.error.hausdorff)},
                {"target_to_fit", stats(o.error.target_to_fit)},
                {"fit_to_target", stats(o.error.fit_to_target)},
                {"target_points_without_fit", o.error.unreached},
                {"fit_components", o.error.components},
                {"fit_component_points", points},
                {"fit_component_grid_points", o.error.component_cells},
                {"target_components", o.mesh.components},
                {"normal_mean_degrees", o.error.normal_mean_degrees},
                {"grid_resolution", o.error.grid_resolution}};
  const JoinRepair& jr = o.join_repair;
  j["join_repair"] = {{"margin", rq.join_margin}, {"broken_links", jr.broken_links},
                      {"points", {{"on_links", jr.points}, {"below_margin_before", jr.low_before}, {"below_margin_after", jr.low_after}}},
                      {"nodes_grown", jr.nodes_grown}, {"sweeps", jr.sweeps}};
  j["seconds"] = {{"sampling", o.sampling_seconds},
                  {"placement", o.placement_seconds},
                  {"solve", o.result.seconds},
                  {"error_measurement", o.metric_seconds},
                  {"image", o.image_seconds},
                  {"total", o.total_seconds}};
  return j.dump(2) + "\n";
}

}  // namespace bc::fit
