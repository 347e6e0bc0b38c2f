#pragma once
// The parsers under fuzzing, one entry per target, shared by the libFuzzer mains
// (tests/fuzz/fuzz_main.cpp, built with -DBLOBCAST_FUZZ=ON) and by the regression test that
// replays tests/fuzz/regressions/ and the seed corpus in every build (fuzz_regression_test.cpp).
//
// An input passes when it parses, or when it fails with a bc::Error whose message names the
// input. Everything else is a finding: another exception type escapes, and a broken
// invariant (a message without the file name, a parse result that breaks the parser's own
// promises) returns a description. Sanitizer reports and allocations above libFuzzer's
// -malloc_limit_mb are findings of the fuzz build itself.
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "core/error.h"
#include "fit/triangle_mesh.h"
#include "io/particle_reader.h"
#include "scene/scene.h"

namespace bc::fuzz {

struct Target {
  const char* name;    // the folder under tests/fuzz/corpus/ and tests/fuzz/regressions/
  const char* source;  // the file name given to the parser (its extension picks the format)
};

inline const std::vector<Target>& targets()
{
  static const std::vector<Target> all = {
      {"scene", "fuzz_scene.json"},          {"particles_vtk", "fuzz_particles.vtk"},
      {"particles_bgeo", "fuzz_particles.bgeo"}, {"particles_ply", "fuzz_particles.ply"},
      {"particles_xyz", "fuzz_particles.xyz"}, {"particles_csv", "fuzz_particles.csv"},
      {"particles_vtu", "fuzz_particles.vtu"}, {"particles_npy", "fuzz_particles.npy"},
      {"mesh_obj", "fuzz_mesh.obj"},         {"mesh_ply", "fuzz_mesh.ply"}};
  return all;
}

inline const Target* find_target(const std::string& name)
{
  for (const Target& t : targets())
    if (name == t.name) return &t;
  return nullptr;
}

namespace detail {

inline bool finite3(const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

inline std::string check_particles(const ParticleSet& p)
{
  const size_t n = p.positions.size();
  if (n > kMaxParticles) return "more particles than kMaxParticles";
  if (!(p.radius.empty() || p.radius.size() == n)) return "radius count differs from the particle count";
  if (!(p.strength.empty() || p.strength.size() == n)) return "strength count differs from the particle count";
  if (!(p.velocity.empty() || p.velocity.size() == n)) return "velocity count differs from the particle count";
  for (size_t i = 0; i < n; ++i)
    if (!finite3(p.positions[i])) return "a non-finite position was accepted";
  for (double r : p.radius)
    if (!(std::isfinite(r) && r > 0)) return "a radius that is not finite and > 0 was accepted";
  for (double s : p.strength)
    if (!std::isfinite(s)) return "a non-finite strength was accepted";
  return {};
}

inline std::string check_mesh(const fit::TriangleMesh& m)
{
  for (const auto& t : m.triangles)
    for (uint32_t v : t)
      if (v >= m.vertices.size()) return "a triangle refers to a vertex that does not exist";
  return {};
}

}  // namespace detail

// Runs one input through the target's parser. Returns "" when the input passes (parsed, or
// failed with a bc::Error naming the input; `message` then gets the error's text), else a
// description of the finding. Exceptions other than bc::Error propagate.
inline std::string run_one(const Target& target, const std::string& bytes, std::string* message = nullptr)
{
  const std::string name = target.name, source = target.source;
  try {
    if (name == "scene") {
      Scene s = parse_scene(bytes, source);
      validate_scene(s);  // parse_scene validates; a scene it returns must pass again
      if (s.nodes.size() > kMaxNodes) return "more nodes than kMaxNodes";
    } else if (name.rfind("particles_", 0) == 0) {
      ParticleSet p = parse_particles(bytes, source);
      if (std::string bad = detail::check_particles(p); !bad.empty()) return bad;
    } else if (name == "mesh_obj" || name == "mesh_ply") {
      fit::TriangleMesh m = name == "mesh_obj" ? fit::parse_obj(bytes, source) : fit::parse_ply_mesh(bytes, source);
      if (std::string bad = detail::check_mesh(m); !bad.empty()) return bad;
      if (m.triangles.size() <= 20000) {  // the checks the fit applies next (edge map, volume)
        fit::MeshSummary summary = fit::prepare_mesh(m);
        if (std::string bad = detail::check_mesh(m); !bad.empty()) return bad;
        if (!(summary.volume > 0 && std::isfinite(summary.volume) && std::isfinite(summary.area)))
          return "prepare_mesh accepted a mesh without a positive, finite volume and a finite area";
      }
    } else {
      return "unknown fuzz target '" + name + "'";
    }
  } catch (const Error& e) {
    std::string what = e.what();
    if (message) *message = what;
    if (what.find(source) == std::string::npos) return "the error message does not name the input: " + what;
  }
  return {};
}

}  // namespace bc::fuzz
