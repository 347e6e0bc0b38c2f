// PLY particle files: element vertex, ascii / binary_little_endian / binary_big_endian (io/ply_file.h).
#include "core/error.h"
#include "io/particles/particle_formats.h"
#include "io/ply_file.h"

namespace bc::particles {

void read_ply(const std::string& data, const std::string& src, ParticleSet& out)
{
  ply::Header h = ply::parse_header(data, src);
  int vi = h.find("vertex");
  if (vi < 0) fail(src, ": no 'vertex' element in the header");
  const ply::Element& v = h.elements[vi];
  auto prop = [&](std::initializer_list<const char*> names, bool required) {
    for (const char* n : names) {
      int k = v.find(n);
      if (k < 0) continue;
      if (v.properties[k].is_list()) fail(src, ": line ", v.header_line, ": vertex property '", n, "' must not be a list");
      return k;
    }
    if (required) fail(src, ": line ", v.header_line, ": element 'vertex' has no '", *names.begin(), "' property");
    return -1;
  };
  int x = prop({"x"}, true), y = prop({"y"}, true), z = prop({"z"}, true);
  int r = prop({"radius", "pscale"}, false), s = prop({"strength"}, false);
  int vx = prop({"vx"}, false), vy = prop({"vy"}, false), vz = prop({"vz"}, false);
  if ((vx >= 0) != (vy >= 0) || (vx >= 0) != (vz >= 0))
    fail(src, ": line ", v.header_line, ": element 'vertex' has some but not all of vx, vy, vz");
  check_count(src, "line " + std::to_string(v.header_line), v.count);

  ply::BodyReader body(data, h, src);
  for (int e = 0; e < vi; ++e) body.skip_rows(h.elements[e], h.elements[e].count);
  size_t n = v.count;
  out.positions.resize(n);
  if (r >= 0) out.radius.resize(n);
  if (s >= 0) out.strength.resize(n);
  if (vx >= 0) out.velocity.resize(n);
  std::vector<double> row(v.properties.size());
  for (size_t i = 0; i < n; ++i) {
    body.read_row(v, row.data());
    auto where = [&] { return body.row_where(); };
    out.positions[i] = {row[x], row[y], row[z]};
    check_position(src, i, out.positions[i], where);
    if (r >= 0) {
      out.radius[i] = row[r];
      check_radius(src, i, row[r], where);
    }
    if (s >= 0) {
      out.strength[i] = row[s];
      check_strength(src, i, row[s], where);
    }
    if (vx >= 0) out.velocity[i] = {row[vx], row[vy], row[vz]};
  }
  // Elements after the vertices (faces, ...) are not needed.
}

}  // namespace bc::particles
