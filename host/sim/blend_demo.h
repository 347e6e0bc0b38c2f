#pragma once
// The poster's figure 4: three nodes blending under pairwise attraction (long range),
// repulsion (short range), gravity and a floor. Three nodes need no device: the dynamics run
// on the host (semi-implicit Euler, fixed sub-steps: deterministic), and each step uploads
// the nodes to a device buffer with the same interface as SphTank::render_nodes().
// docs/simulation.md.
#include <array>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "cl/cl_runtime.h"
#include "scene/scene.h"

namespace bc {

struct BlendConfig {
  float node_radius = 1;    // R of each node (blob kernel)
  float node_strength = 1;
  float threshold = 0.5f;   // the rendered iso-value
  // Pair force along the line of centres, positive = attraction:
  // f(r) = spring * (r - rest_distance) * (1 - r / cutoff)^2 for r < cutoff, else 0,
  // so nodes closer than rest_distance repel and farther ones (up to cutoff) attract.
  float rest_distance = 0.9f;
  float cutoff = 3.0f;
  float spring = 40;        // 1/s^2 (unit masses)
  float damping = 1.5f;     // 1/s, on the relative velocity of each interacting pair
  glm::vec3 gravity{0, -9.81f, 0};
  float floor_y = 0;        // the floor plane; a node's centre stays floor_y + contact_radius above it
  float contact_radius = 0; // 0: the solo surface radius of one node at threshold
  float floor_restitution = 0.35f;
  float floor_friction = 1.0f;  // 1/s: drag on the tangential velocity of a node on the floor
  float time_step = 1.0f / 60;  // one step(); sub-stepped in substeps equal parts
  int substeps = 16;
  std::array<glm::vec3, 3> start{glm::vec3(-1.3f, 1.6f, 0.2f), glm::vec3(1.2f, 2.6f, -0.3f),
                                 glm::vec3(0.1f, 3.6f, 1.0f)};
};

// Fails naming the field when a value is not finite or out of range.
void validate_blend_config(const BlendConfig& config);

class BlendDemo {
 public:
  BlendDemo(ClRuntime& runtime, const BlendConfig& config = {});
  BlendDemo(const BlendDemo&) = delete;
  BlendDemo& operator=(const BlendDemo&) = delete;

  void step(int n = 1);
  void reset();
  uint32_t particle_count() const { return 3; }
  double time() const { return time_; }
  const BlendConfig& config() const { return config_; }

  // Three world-space Node records: centre_radius = (x, y, z, R), strength_hull = (s, 0, 0, 0).
  cl_mem render_nodes() const { return nodes_buffer_.h; }
  std::vector<glm::vec3> positions() const;
  std::vector<glm::vec3> velocities() const;

 private:
  void upload();
  ClRuntime& runtime_;
  BlendConfig config_;
  float contact_ = 0;
  std::array<glm::dvec3, 3> x_{}, v_{};
  double time_ = 0;
  ClBuffer nodes_buffer_;
};

// A scene for the demo: no nodes (they come from render_nodes()), kernel blob, mode sum,
// config.threshold, a camera that frames the nodes' range of motion, default lights.
Scene blend_scene(const BlendConfig& config);

}  // namespace bc
