#pragma once
// POV-Ray as a peer for `blobcast bench scale`: a sum-mode `blob` scene written as POV-Ray's
// `blob { threshold T sphere { <c>, R, strength s } ... }` (component density
// s (1 - r^2/R^2)^2, exactly our `blob` kernel), the same pinhole camera, flat white on black,
// rendered by the povray executable; its PNG is read back as a hit mask.
#include <cstdint>
#include <string>
#include <vector>

#include "scene/scene.h"

namespace bc {

// The povray executable on PATH, or "" when there is none.
std::string find_povray();

// The scene in POV-Ray's language. POV-Ray is left-handed: every point and vector is
// mirrored in x, and the camera is given by explicit vectors (no look_at), so each pixel's
// ray is the mirror image of ours: direction f, right 2 h (W/H) r, up 2 h u.
// Fails for kernels other than blob or modes other than sum.
std::string povray_scene_text(const Scene& scene);

struct PovrayRender {
  double seconds = 0;             // whole-process wall time
  std::vector<uint8_t> hit_mask;  // row-major, j from the top, 1 where the surface shows
};

// Writes scene.pov into `dir`, runs povray there with +WT2 (2 threads), no antialiasing,
// PNG output, and reads it back with OpenImageIO. Fails naming the command and its log.
PovrayRender render_with_povray(const std::string& povray, const Scene& scene, const std::string& dir,
                                int threads = 2);

}  // namespace bc
