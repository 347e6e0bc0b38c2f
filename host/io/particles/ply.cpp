// PLY particle files: element vertex, ascii / binary_little_endian / binary_big_endian (io/ply_file.h).
#include "core/error.h"
#include "io/particles/particle_formats.h"
#include "io/ply_file.h"

namespace bc::particles {

void read_ply(std::string_view data, const std::string& src, ParticleSet& out)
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

  size_t n = v.count;
  out.positions.reserve(n);
  if (r >= 0) out.radius.reserve(n);
  if (s >= 0) out.strength.reserve(n);
  if (vx >= 0) out.velocity.reserve(n);
  // Particle i from its row: value(k) is property k's value, where() says where the row is.
  auto store = [&](size_t i, auto value, auto where) {
    glm::dvec3 pos(value(x), value(y), value(z));
    check_position(src, i, pos, where);
    out.positions.push_back(pos);
    if (r >= 0) {
      double radius = value(r);
      check_radius(src, i, radius, where);
      out.radius.push_back(radius);
    }
    if (s >= 0) {
      double strength = value(s);
      check_strength(src, i, strength, where);
      out.strength.push_back(strength);
    }
    if (vx >= 0) out.velocity.push_back({value(vx), value(vy), value(vz)});
  };
  if (vi == 0 && h.format != ply::Format::Ascii && !v.has_lists()) {
    // The usual particle file: binary rows of fixed size from the body's first byte. Each
    // value is read at its offset in the row, without the generic reader's row of every
    // property (parse_header checked that the rows fit).
    std::vector<size_t> offset(v.properties.size());
    size_t row_bytes = 0;
    for (size_t k = 0; k < v.properties.size(); ++k) offset[k] = row_bytes, row_bytes += ply::type_size(v.properties[k].type);
    const bool big = h.format == ply::Format::BinaryBigEndian;
    bool all_float = true;  // the common case gets one branch-free load per value
    for (const ply::Property& prop : v.properties) all_float &= prop.type == ply::Type::Float32;
    const char* base = data.data() + h.body_offset;
    for (size_t i = 0; i < n; ++i) {
      const char* row = base + i * row_bytes;
      store(
          i,
          [&](int k) {
            const char* p = row + offset[k];
            return all_float ? load_bytes<float>(p, big) : ply::load_value(v.properties[k].type, p, big);
          },
          [&] { return "byte offset " + std::to_string(h.body_offset + i * row_bytes); });
    }
    return;
  }
  ply::BodyReader body(data, h, src);
  for (int e = 0; e < vi; ++e) body.skip_rows(h.elements[e], h.elements[e].count);
  std::vector<double> row(v.properties.size());
  for (size_t i = 0; i < n; ++i) {
    body.read_row(v, row.data());
    store(i, [&](int k) { return row[k]; }, [&] { return body.row_where(); });
  }
  // Elements after the vertices (faces, ...) are not needed.
}

}  // namespace bc::particles
