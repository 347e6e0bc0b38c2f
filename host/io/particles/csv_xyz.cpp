// The two simplest particle formats: .xyz (raw little-endian float32 x y z triples) and .csv
// (a header line naming the columns, then rows separated by ',', ';' or tabs, as the header is;
// quoted fields, and ParaView's "Points:0" column names).
#include <algorithm>
#include <string_view>

#include "core/error.h"
#include "io/byte_order.h"
#include "io/particles/particle_formats.h"

namespace bc::particles {
namespace {

// Splits at `delimiter` outside double quotes; a field's surrounding spaces and quotes go
// (ParaView writes "Points:0"; a doubled quote inside stays doubled, which no number has).
void split_csv(std::string_view line, char delimiter, std::vector<std::string_view>& out)
{
  out.clear();
  size_t start = 0;
  bool quoted = false;
  for (size_t i = 0; i <= line.size(); ++i) {
    if (i < line.size() && line[i] == '"') quoted = !quoted;
    if (i == line.size() || (line[i] == delimiter && !quoted)) {
      std::string_view f = trim(line.substr(start, i - start));
      if (f.size() >= 2 && f.front() == '"' && f.back() == '"') f = trim(f.substr(1, f.size() - 2));
      out.push_back(f);
      start = i + 1;
    }
  }
}

// The header's delimiter: the first ',', ';' or tab outside quotes (',' when there is none).
char delimiter_of(std::string_view header)
{
  bool quoted = false;
  for (char c : header) {
    if (c == '"') quoted = !quoted;
    else if (!quoted && (c == ',' || c == ';' || c == '\t')) return c;
  }
  return ',';
}

enum Col { X, Y, Z, R, S, VX, VY, VZ, NCOLS };
const char* const kColumnNames[NCOLS] = {"x", "y", "z", "radius", "strength", "vx", "vy", "vz"};

// The column a header name stands for, or -1: x, y, z, vx, vy, vz; names attribute_of knows
// (radius, pscale, strength, ...); and components as ParaView names them, NAME:0 or NAME_0 (also
// NAME_X), for the points (Points, coordinates, position) and for velocity.
int column_of(std::string_view header_name)
{
  std::string n = lower(header_name);
  for (int c : {X, Y, Z, VX, VY, VZ})
    if (n == kColumnNames[c]) return c;
  Attr a = attribute_of(n);
  if (a == Attr::Radius) return R;
  if (a == Attr::Strength) return S;
  if (n.size() >= 3 && (n[n.size() - 2] == ':' || n[n.size() - 2] == '_')) {
    char k = n.back();
    int component = k >= '0' && k <= '2' ? k - '0' : k >= 'x' && k <= 'z' ? k - 'x' : -1;
    std::string base = n.substr(0, n.size() - 2);
    if (component < 0) return -1;
    if (base == "points" || base == "point" || base == "coordinates" || base == "position" || base == "positions")
      return X + component;
    if (attribute_of(base) == Attr::Velocity) return VX + component;
  }
  return -1;
}

// With ';' between fields, a number may use a decimal comma (what spreadsheets write in many
// locales): "1,5" reads as 1.5.
bool parse_field(std::string_view s, char delimiter, double& v)
{
  if (parse_number(s, v)) return true;
  size_t comma = s.find(',');
  if (delimiter == ',' || comma == std::string_view::npos || s.find(',', comma + 1) != std::string_view::npos) return false;
  std::string dotted(s);
  dotted[comma] = '.';
  return parse_number(dotted, v);
}

}  // namespace

void read_xyz(std::string_view data, const std::string& src, ParticleSet& out)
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

void read_csv(std::string_view data, const std::string& src, ParticleSet& out)
{
  const char* const* names = kColumnNames;
  int col[NCOLS];
  std::fill(col, col + NCOLS, -1);
  size_t fields = 0, pos = 0, line_no = 0;
  char delimiter = ',';
  if (data.compare(0, 3, "\xef\xbb\xbf") == 0) pos = 3;  // a UTF-8 byte order mark, as spreadsheets write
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
    if (!have_header) delimiter = delimiter_of(line);
    split_csv(line, delimiter, f);
    if (!have_header) {
      for (size_t k = 0; k < f.size(); ++k) {
        int c = column_of(f[k]);
        if (c < 0) continue;
        if (col[c] >= 0) bad("header names column '", names[c], "' twice (", printable(f[col[c]]), " and ", printable(f[k]), ")");
        col[c] = static_cast<int>(k);
      }
      for (int c : {X, Y, Z})
        if (col[c] < 0)
          bad("the header line names no '", names[c],
              "' column (it must name the columns: x,y,z or Points:0,Points:1,Points:2 [,radius,strength,vx,vy,vz])");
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
      if (!parse_field(s, delimiter, v[c])) bad("column '", names[c], "': ", printable(s), " is not a number");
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
