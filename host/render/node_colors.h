#pragma once
// Per-node colours from the scene's material.color_by (docs/scene-format.md): each node's
// speed through a colormap, as linear RGB for the ray math's blend (cl_kernels/node_color.h).
#include <vector>

#include "core/page_aligned.h"
#include "core/shared_types_host.h"
#include "scene/scene.h"

namespace bc {

// Empty when material.color_by is "" (the scene pays nothing). Fails naming the particle
// file (or the inline nodes) when the nodes have no velocities. Page-aligned: the renderer
// wraps the frame's copy in place (FrameSetup::node_colors).
PageAlignedVector<float4> node_colors(const Scene& scene);

// A colormap ("viridis", "gray") at t in [0, 1] (clamped), as linear RGB.
glm::dvec3 colormap_linear(const std::string& name, double t);

}  // namespace bc
