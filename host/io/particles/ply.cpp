// PLY particle files: element vertex, ascii / binary_little_endian / binary_big_endian (io/ply_file.h).
#include "core/error.h"
#include "io/particles/particle_formats.h"
#include "io/byte_order.h"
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
    auto value = [&](const char* row, int k) -> double {
      const char* p = row + offset[k];
      if (all_float) return load_bytes<float>(p, big);
      switch (v.properties[k].type) {
        case ply::Type::Int8: return load_bytes<int8_t>(p, big);
        case ply::Type::UInt8: return load_bytes<uint8_t>(p, big);
        case ply::Type::Int16: return load_bytes<int16_t>(p, big);
        case ply::Type::UInt16: return load_bytes<uint16_t>(p, big);
        case ply::Type::Int32: return load_bytes<int32_t>(p, big);
        case ply::Type::UInt32: return load_bytes<uint32_t>(p, big);
        case ply::Type::Float32: return load_bytes<float>(p, big);
        case ply::Type::Float64: return load_bytes<double>(p, big);
        case ply::Type::None: break;
      }
      return 0;
    };
    out.positions.reserve(n);
    if (r >= 0) out.radius.reserve(n);
    if (s >= 0) out.strength.reserve(n);
    if (vx >= 0) out.velocity.reserve(n);
    const char* base = data.data() + h.body_offset;
    for (size_t i = 0; i < n; ++i) {
      const char* row = base + i * row_bytes;
      auto where = [&] { return "byte offset " + std::to_string(h.body_offset + i * row_bytes); };
      glm::dvec3 pos(value(row, x), value(row, y), value(row, z));
      check_position(src, i, pos, where);
      out.positions.push_back(pos);
      if (r >= 0) {
        double radius = value(row, r);
        check_radius(src, i, radius, where);
        out.radius.push_back(radius);
      }
      if (s >= 0) {
        double strength = value(row, s);
        check_strength(src, i, strength, where);
        out.strength.push_back(strength);
      }
      if (vx >= 0) out.velocity.push_back({value(row, vx), value(row, vy), value(row, vz)});
    }
    return;
  }
  ply::BodyReader body(data, h, src);
  for (int e = 0; e < vi; ++e) body.skip_rows(h.elements[e], h.elements[e].count);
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
