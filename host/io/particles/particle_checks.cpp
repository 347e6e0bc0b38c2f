#include "core/error.h"
#include "io/particles/particle_formats.h"

namespace bc::particles {

std::string printable(std::string_view s)
{
  std::string out = "'";
  for (char c : s.substr(0, 40)) out += (c >= 32 && c < 127) ? c : '?';
  if (s.size() > 40) out += "...";
  return out + "'";
}

Attr attribute_of(std::string_view name)
{
  std::string n = lower(name);
  if (n == "radius" || n == "radii" || n == "pscale" || n == "particle_radius") return Attr::Radius;
  if (n == "strength") return Attr::Strength;
  if (n == "velocity" || n == "velocities" || n == "vel" || n == "v") return Attr::Velocity;
  return Attr::None;
}

void bad_position(const std::string& src, const std::string& where, size_t i, const glm::dvec3& p)
{
  fail(src, ": ", where, ": particle ", i, ": position (", p.x, ", ", p.y, ", ", p.z, ") is not finite (NaN or inf)");
}

void bad_radius(const std::string& src, const std::string& where, size_t i, double r)
{
  fail(src, ": ", where, ": particle ", i, ": radius ", r, " must be finite and > 0");
}

void bad_strength(const std::string& src, const std::string& where, size_t i, double s)
{
  fail(src, ": ", where, ": particle ", i, ": strength ", s, " is not finite");
}

void check_count(const std::string& src, const std::string& where, uint64_t n)
{
  if (n > kMaxParticles) fail(src, ": ", where, ": ", n, " particles exceed the limit of ", kMaxParticles);
}

}  // namespace bc::particles
