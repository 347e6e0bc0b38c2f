#pragma once
// The target mesh rendered on the CPU with the renderer's camera rays and shading
// (cpu64::camera_ray, cpu64::shade), so it can stand beside the fit's device rendering.
#include <vector>

#include "fit/mesh_bvh.h"
#include "render/frame_setup.h"
#include "render/renderer.h"

namespace bc::fit {

// frame: prepare_frame of the fit's scene (its camera, lights and material); camera_position
// in world coordinates (the frame's rays start there). hits (optional): each pixel's first
// hit point on the mesh (the camera position for a miss).
RenderedImage render_mesh(const MeshBvh& bvh, const FrameSetup& frame, glm::dvec3 camera_position, int threads,
                          std::vector<glm::dvec3>* hits = nullptr);

}  // namespace bc::fit
