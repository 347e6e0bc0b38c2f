#pragma once
// The target mesh rendered on the CPU with the renderer's camera rays and shading
// (cpu64::camera_ray, cpu64::shade), so it can stand beside the fit's device rendering.
#include "fit/mesh_bvh.h"
#include "render/frame_setup.h"
#include "render/renderer.h"

namespace bc::fit {

// frame: prepare_frame of the fit's scene (its camera, lights and material); camera_position
// in world coordinates (the frame's rays start there).
RenderedImage render_mesh(const MeshBvh& bvh, const FrameSetup& frame, glm::dvec3 camera_position, int threads);

// left | right, same height.
RenderedImage side_by_side(const RenderedImage& left, const RenderedImage& right);

}  // namespace bc::fit
