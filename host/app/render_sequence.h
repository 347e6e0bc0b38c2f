#pragma once
// blobcast render --frames: one session (device and kernels) for the whole sequence, a camera
// fixed from the first readable frame (unless the scene has one), every frame a render job of
// its own, failed frames reported without stopping the rest (docs/particles.md, "Sequences").
#include <cstdio>
#include <optional>

#include "app/frame_sequence.h"
#include "app/render_job.h"

namespace bc {

struct SequenceRequest {
  // The frames' input: source.particles_path, or source.scene_path whose nodes_file.path, holds
  // a frame pattern (frame_%04d.vtk); so does every output.
  RenderRequest render;
  FrameRange range;
  std::optional<Shard> shard;  // default: from $SLURM_ARRAY_TASK_ID / _COUNT when set
  bool force = false;          // render frames whose outputs exist too
};

// Renders the sequence, logging to `log` (and progress and errors to stderr). Returns the number
// of frames that failed.
size_t render_sequence(RenderSession& session, const SequenceRequest& request, std::FILE* log = stdout);

}  // namespace bc
