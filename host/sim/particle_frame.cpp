#include "sim/particle_frame.h"

#include <cstdint>
#include <cstring>

#include "core/error.h"
#include "io/atomic_file.h"

namespace bc {
namespace {

void put_float(std::string& out, float v)
{
  uint32_t bits;
  std::memcpy(&bits, &v, 4);
  for (int k = 0; k < 4; ++k) out.push_back(char((bits >> (8 * k)) & 0xff));  // little-endian on any host
}

}  // namespace

std::string particle_frame_ply(const ParticleFrame& f)
{
  const size_t n = f.positions.size();
  if (f.velocities.size() != n || (!f.densities.empty() && f.densities.size() != n))
    fail("particle frame: ", n, " positions but ", f.velocities.size(), " velocities and ", f.densities.size(),
         " densities");
  std::string comment = f.comment;
  for (char& c : comment)
    if (c == '\n' || c == '\r') c = ' ';
  std::string out = "ply\nformat binary_little_endian 1.0\n";
  if (!comment.empty()) out += "comment " + comment + "\n";
  out += "element vertex " + std::to_string(n) + "\n";
  for (const char* p : {"x", "y", "z", "vx", "vy", "vz", "radius", "strength"})
    out += std::string("property float ") + p + "\n";
  if (!f.densities.empty()) out += "property float density\n";
  out += "end_header\n";
  out.reserve(out.size() + n * 4 * (f.densities.empty() ? 8 : 9));
  for (size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) put_float(out, f.positions[i][k]);
    for (int k = 0; k < 3; ++k) put_float(out, f.velocities[i][k]);
    put_float(out, f.radius);
    put_float(out, f.strength);
    if (!f.densities.empty()) put_float(out, f.densities[i]);
  }
  return out;
}

void write_particle_frame(const ParticleFrame& frame, const std::string& path)
{
  write_file_atomically(path, particle_frame_ply(frame));
}

}  // namespace bc
