#include "app/render_sequence.h"

#include <filesystem>
#include <string>
#include <vector>

#include <unistd.h>

#include "core/error.h"
#include "io/image_output.h"

namespace bc {

size_t render_sequence(RenderSession& session, const SequenceRequest& q, std::FILE* log)
{
  namespace fs = std::filesystem;
  const SceneSource& source = q.render.source;
  // The input pattern: the particle files', or the scene's nodes_file.path.
  std::string pattern;
  std::optional<Scene> scene_template;  // the scene file without its nodes file
  if (!source.particles_path.empty()) {
    pattern = source.particles_path;
    check_frame_pattern(pattern, "--particles");
  } else {
    scene_template = parse_scene_settings(read_scene_text(source.scene_path), source.scene_path);
    if (!scene_template->nodes_file)
      fail(source.scene_path,
           ": --frames needs nodes_file.path in the scene, with the frame number in it (frame_%04d.vtk)");
    pattern = scene_template->nodes_file->path;
    check_frame_pattern(pattern, source.scene_path + ": nodes_file.path");
  }
  for (const std::string& o : q.render.outputs) {
    check_frame_pattern(o, "-o");
    check_image_format(o);  // the frame number is in the name, not the extension
  }
  Shard shard = q.shard ? *q.shard : shard_from_slurm().value_or(Shard{});
  std::vector<int> all = range_frames(q.range);
  std::vector<int> mine = shard_frames(all, shard);

  auto input_of = [&](int frame) {
    std::string path = expand_frame_pattern(pattern, frame, "--particles");
    if (scene_template && fs::path(path).is_relative()) path = (fs::path(source.scene_path).parent_path() / path).string();
    return path;
  };
  // One frame's source: its particle file, or the scene with its frame's nodes file.
  auto frame_source = [&](int frame) {
    SceneSource s;
    if (!scene_template) {
      s.particles_path = input_of(frame);
      s.radius = source.radius;
      s.strength = source.strength;
      return s;
    }
    s.scene = *scene_template;
    s.scene->nodes_file->path = expand_frame_pattern(pattern, frame, "nodes_file.path");
    return s;
  };
  std::vector<FrameJob> jobs;
  for (int f : mine) {
    FrameJob job{f, input_of(f), {}};
    for (const std::string& o : q.render.outputs) job.outputs.push_back(expand_frame_pattern(o, f, "-o"));
    jobs.push_back(job);
  }
  if (log) {
    std::fprintf(log, "blobcast: sequence: frames %s of %s (%zu frames)", range_text(q.range).c_str(),
                 pattern.c_str(), all.size());
    if (shard.count > 1 || !shard.origin.empty())
      std::fprintf(log, ", shard %d/%d (%s): %zu frames", shard.index, shard.count, shard.origin.c_str(), mine.size());
    std::fprintf(log, "\n");
  }
  if (jobs.empty()) {
    if (log) std::fprintf(log, "blobcast: no frames in this shard\n");
    return 0;
  }
  size_t pending = 0;
  for (const FrameJob& j : jobs) pending += q.force || !frame_complete(j);

  std::optional<Camera> camera;
  const bool on_device = q.render.engine == RenderEngine::Device;
  if (pending) {
    // Fail early, not once per frame, on a missing output folder.
    for (const FrameJob& j : jobs) {
      if (!q.force && frame_complete(j)) continue;
      for (const std::string& o : j.outputs) check_image_output(o);
      break;
    }
    if (!(scene_template && scene_template->camera_given)) {
      // The first readable frame of the whole range (not of this shard), so all shards agree.
      std::string first_error;
      for (int f : all) {
        try {
          camera = load_patched_scene(frame_source(f), {}).camera;
        } catch (const std::exception& e) {
          if (first_error.empty()) first_error = e.what();
          std::fprintf(stderr, "blobcast: warning: camera: frame %d cannot be read (%s); framing from the next\n", f,
                       e.what());
          continue;
        }
        if (log)
          std::fprintf(log,
                       "blobcast: camera framed from frame %d, fixed for the sequence: position [%g, %g, %g], "
                       "look_at [%g, %g, %g], fov_y %g\n",
                       f, camera->position.x, camera->position.y, camera->position.z, camera->look_at.x,
                       camera->look_at.y, camera->look_at.z, camera->fov_y);
        break;
      }
      if (!camera)
        fail("--frames ", range_text(q.range), ": no frame could be read to frame the camera; the first: ", first_error);
    }
    if (log)
      std::fprintf(log, "blobcast: device: %s\n",
                   on_device ? session.runtime().description().c_str() : host_engine_description(q.render.engine));
  }
  if (log) std::fflush(log);

  bool first_render = true;
  size_t unresolved_frames = 0;
  auto render_one = [&](const FrameJob& job) -> std::string {
    RenderRequest request = q.render;
    request.source = frame_source(job.frame);
    request.outputs = job.outputs;
    if (camera) request.patch.camera = *camera;  // then the patch's width and height, if any
    RenderResult r = run_render_job(session, request, nullptr);
    if (first_render && on_device && log)
      std::fprintf(log, "blobcast: kernel variant: %s (%s)\n", r.build_options.c_str(),
                   kernel_variant_origin(r).c_str());
    first_render = false;
    const RenderStats& s = r.image.stats;
    std::string wrote;
    for (const std::string& out : r.written) wrote += (wrote.empty() ? "" : ", ") + out;
    if (log)
      std::fprintf(log,
                   "blobcast: frame %d: %zu nodes from %s, %dx%d, render %.4f s, %zu hits, %zu unresolved; wrote %s\n",
                   job.frame, r.scene.nodes.size(), job.input.c_str(), r.params.width, r.params.height,
                   s.binning_seconds + s.kernel_seconds, s.hits, s.unresolved, wrote.c_str());
    if (s.unresolved) ++unresolved_frames;
    return std::to_string(r.scene.nodes.size()) + " nodes";
  };

  SequenceSummary sum = run_sequence(jobs, q.force, render_one, stderr, isatty(fileno(stderr)));
  if (log) {
    std::fprintf(log, "blobcast: sequence done in %.2f s: %zu rendered, %zu skipped%s, %zu failed (of %zu frames)\n",
                 sum.seconds, sum.rendered, sum.skipped,
                 sum.skipped ? " (their outputs exist; --force renders them again)" : "", sum.failed.size(),
                 jobs.size());
    std::fflush(log);
  }
  if (unresolved_frames)
    std::fprintf(stderr, "blobcast: warning: %zu frames have unresolved pixels (status 3 in the EXR)\n",
                 unresolved_frames);
  if (sum.failed.empty()) return 0;
  std::fprintf(stderr, "blobcast: error: %zu of %zu frames failed:", sum.failed.size(), jobs.size());
  for (const auto& [job, why] : sum.failed) std::fprintf(stderr, " %d", job.frame);
  std::fprintf(stderr, "\n");
  for (const auto& [job, why] : sum.failed) std::fprintf(stderr, "  frame %d: %s\n", job.frame, why.c_str());
  return sum.failed.size();
}

}  // namespace bc
