#pragma once
// What the particle format readers (io/particles/*.cpp) share: their entry points, the
// attribute names they recognise, and the checks of every value read, so that every format
// refuses bad values the same way. io/particle_reader.h is the public side.
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include "io/particle_reader.h"
#include "io/text_tokens.h"

namespace bc::particles {

// Each parses the whole file held in `data` into `out`; `source` names it in messages.
void read_vtk(std::string_view data, const std::string& source, ParticleSet& out);
void read_bgeo(std::string_view data, const std::string& source, ParticleSet& out);
void read_ply(std::string_view data, const std::string& source, ParticleSet& out);
void read_xyz(std::string_view data, const std::string& source, ParticleSet& out);
void read_csv(std::string_view data, const std::string& source, ParticleSet& out);
void read_vtk_xml(std::string_view data, const std::string& source, ParticleSet& out);
void read_npy(std::string_view data, const std::string& source, ParticleSet& out);

// ---- text helpers ----------------------------------------------------------------------

using text::is_space;
using text::parse_number;

inline std::string lower(std::string_view s)
{
  std::string out(s);
  for (char& c : out)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return out;
}

inline std::string upper(std::string_view s)
{
  std::string out(s);
  for (char& c : out)
    if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
  return out;
}

inline std::string_view trim(std::string_view s)
{
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

inline std::vector<std::string_view> split_ws(std::string_view line) { return text::split_whitespace(line); }

// A short, printable rendering of a token taken from untrusted input, for messages.
std::string printable(std::string_view s);

// ---- attribute names and checks --------------------------------------------------------

enum class Attr { None, Radius, Strength, Velocity };

Attr attribute_of(std::string_view name);

inline bool finite3(const glm::dvec3& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }

// The checks run once per value of large files: the test inline, the message out of line.
[[noreturn, gnu::noinline, gnu::cold]] void bad_position(const std::string& src, const std::string& where, size_t i,
                                                         const glm::dvec3& p);
[[noreturn, gnu::noinline, gnu::cold]] void bad_radius(const std::string& src, const std::string& where, size_t i,
                                                       double r);
[[noreturn, gnu::noinline, gnu::cold]] void bad_strength(const std::string& src, const std::string& where, size_t i,
                                                         double s);

// `where()` says where value i was read ("line 12", "byte offset 640"), built only on failure.
template <typename Where>
void check_position(const std::string& src, size_t i, const glm::dvec3& p, Where where)
{
  if (!finite3(p)) [[unlikely]] bad_position(src, where(), i, p);
}

template <typename Where>
void check_radius(const std::string& src, size_t i, double r, Where where)
{
  if (!std::isfinite(r) || !(r > 0)) [[unlikely]] bad_radius(src, where(), i, r);
}

template <typename Where>
void check_strength(const std::string& src, size_t i, double s, Where where)
{
  if (!std::isfinite(s)) [[unlikely]] bad_strength(src, where(), i, s);
}

// Fails when a file claims more than kMaxParticles particles.
void check_count(const std::string& src, const std::string& where, uint64_t n);

}  // namespace bc::particles
