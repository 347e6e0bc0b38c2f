#pragma once
// Simulation frames as binary little-endian PLY (docs/particles.md reads them back):
// x y z vx vy vz radius strength [density], written atomically.
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace bc {

struct ParticleFrame {
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> velocities;  // one per particle
  std::vector<float> densities;       // empty, or one per particle
  float radius = 1;                   // every particle's render radius R
  float strength = 1;
  std::string comment;                // a header comment line (time, step)
};

std::string particle_frame_ply(const ParticleFrame& frame);
void write_particle_frame(const ParticleFrame& frame, const std::string& path);

}  // namespace bc
