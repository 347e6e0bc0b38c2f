#pragma once
// The `sph` field mode: splashsurf's level set of the SPH density. Each particle's strength
// becomes its normalised volume 1 / sum_j k(|x_i - x_j|^2 / R^2) (the cubic kernel's
// normalisation cancels), and the scene then renders in `sum` mode. docs/particles.md has
// the mapping from splashsurf's parameters.
#include "cl/cl_runtime.h"
#include "scene/scene.h"

namespace bc {

// On the OpenCL device when `runtime` is given, else by the host reference in double, on
// `host_threads` threads (the same volumes on any number). Returns the scene in `sum` mode with
// the volumes as strengths; a scene in another mode comes back unchanged. Needs one support
// radius for all particles.
Scene resolve_sph_volumes(const Scene& scene, ClRuntime* runtime, double* seconds = nullptr, int host_threads = 2);

}  // namespace bc
