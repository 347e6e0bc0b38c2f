// The two simplest particle formats: .xyz (raw little-endian float32 x y z triples) and .csv
// (a header line naming the columns, then comma-separated rows).
#include <algorithm>
#include <string_view>

#include "core/error.h"
#include "io/byte_order.h"
#include "io/particles/particle_formats.h"

namespace bc::particles {
namespace {

std::vector<std::string_view> split_csv(std::string_view line)
{
  std::vector<std::string_view> out;
  size_t start = 0;
  for (size_t i = 0; i <= line.size(); ++i)
    if (i == line.size() || line[i] == ',') {
      out.push_back(trim(line.substr(start, i - start)));
      start = i + 1;
    }
  return out;
}

}  // namespace

void read_xyz(const std::string& data, const std::string& src, ParticleSet& out)
{
  if (data.size() % 12 != 0)
    fail(src, ": byte offset ", data.size() / 12 * 12, ": file size ", data.size(),
         " bytes is not a multiple of 12 (x, y, z float32 per particle): truncated or not an .xyz file");
  size_t n = data.size() / 12;
  check_count(src, "file size", n);
  out.positions.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const char* p = data.data() + 12 * i;
    out.positions[i] = {load_bytes<float>(p, false), load_bytes<float>(p + 4, false), load_bytes<float>(p + 8, false)};
    check_position(src, i, out.positions[i], [&] { return "byte offset " + std::to_string(12 * i); });
  }
}

void read_csv(const std::string& data, const std::string& src, ParticleSet& out)
{
  enum Col { X, Y, Z, R, S, VX, VY, VZ, NCOLS };
  static const char* names[NCOLS] = {"x", "y", "z", "radius", "strength", "vx", "vy", "vz"};
  int col[NCOLS];
  std::fill(col, col + NCOLS, -1);
  size_t fields = 0, pos = 0, line_no = 0;
  bool have_header = false;
  std::vector<std::string_view> f;
  while (pos < data.size()) {
    size_t nl = data.find('\n', pos);
    size_t end = nl == std::string::npos ? data.size() : nl;
    std::string_view line = trim(std::string_view(data.data() + pos, end - pos));
    pos = nl == std::string::npos ? data.size() : nl + 1;
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    auto bad = [&](const auto&... parts) { fail(src, ": line ", line_no, ": ", parts...); };
    f = split_csv(line);
    if (!have_header) {
      for (size_t k = 0; k < f.size(); ++k) {
        std::string_view name = f[k];
        if (name.size() >= 2 && name.front() == '"' && name.back() == '"') name = name.substr(1, name.size() - 2);
        std::string n = lower(trim(name));
        for (int c = 0; c < NCOLS; ++c)
          if (n == names[c]) {
            if (col[c] >= 0) bad("header names column '", names[c], "' twice");
            col[c] = static_cast<int>(k);
          }
      }
      for (int c : {X, Y, Z})
        if (col[c] < 0)
          bad("the header line names no '", names[c], "' column (it must name the columns: x,y,z[,radius,strength,vx,vy,vz])");
      if ((col[VX] >= 0) != (col[VY] >= 0) || (col[VX] >= 0) != (col[VZ] >= 0))
        bad("the header names some but not all of vx, vy, vz");
      fields = f.size();
      have_header = true;
      continue;
    }
    if (f.size() != fields) bad(f.size(), " fields, but the header has ", fields);
    double v[NCOLS] = {0, 0, 0, 0, 0, 0, 0, 0};
    for (int c = 0; c < NCOLS; ++c) {
      if (col[c] < 0) continue;
      std::string_view s = f[col[c]];
      if (!parse_number(s, v[c])) bad("column '", names[c], "': ", printable(s), " is not a number");
    }
    size_t i = out.positions.size();
    check_count(src, "line " + std::to_string(line_no), i + 1);
    auto where = [&] { return "line " + std::to_string(line_no); };
    glm::dvec3 p(v[X], v[Y], v[Z]);
    check_position(src, i, p, where);
    out.positions.push_back(p);
    if (col[R] >= 0) {
      check_radius(src, i, v[R], where);
      out.radius.push_back(v[R]);
    }
    if (col[S] >= 0) {
      check_strength(src, i, v[S], where);
      out.strength.push_back(v[S]);
    }
    if (col[VX] >= 0) out.velocity.push_back({v[VX], v[VY], v[VZ]});
  }
  if (!have_header) fail(src, ": no header line (only blank or comment lines)");
}

}  // namespace bc::particles
