#pragma once
// Particle files (SPH fluid frames and the like) read as point sets with optional
// per-particle attributes. Formats and attribute names: docs/particles.md.
#include <cstddef>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace bc {

struct ParticleSet {
  std::string source;                 // the file, for messages
  std::vector<glm::dvec3> positions;
  std::vector<double> radius;         // empty or one per particle
  std::vector<double> strength;       // empty or one per particle
  std::vector<glm::dvec3> velocity;   // empty or one per particle
};

// The most particles one file may hold (the scene's node limit).
inline constexpr size_t kMaxParticles = 50'000'000;

// Reads a particle file, the format chosen by the extension (case-insensitive):
//   .vtk   VTK legacy, ASCII or BINARY (big-endian), DATASET UNSTRUCTURED_GRID or POLYDATA
//   .bgeo  Houdini classic BGEO (V5), gzip-compressed or not (also .bgeo.gz)
//   .ply   PLY, ascii / binary_little_endian / binary_big_endian, element vertex
//   .xyz   raw little-endian float32 x y z triples
//   .vtu .vtp  VTK XML UnstructuredGrid / PolyData: ascii, binary (base64) or appended (raw or
//          base64), uncompressed or in zlib / LZ4 blocks
//   .csv   a header line naming the columns (x,y,z or ParaView's "Points:0",...), then rows
//          separated by ',', ';' or tabs (as the header is)
//   .npy   NumPy float32/float64 array of shape (N, 3) x y z or (N, 4) x y z radius
// Positions, radii and strengths are checked (finite; radius > 0). Errors are bc::Error
// naming the file, the line or byte offset, and the cause.
ParticleSet read_particles(const std::string& path);

// The same on bytes already in memory; `path` names the file and picks the format.
ParticleSet parse_particles(std::string_view data, const std::string& path);

}  // namespace bc
