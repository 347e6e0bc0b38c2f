// VTK XML (.vtu, .vtp), NumPy .npy and ParaView's CSV: every encoding reads the known particles,
// the same as a legacy .vtk holding them; bad inputs fail naming the file, the array and the
// cause; damaged copies never crash; the command line renders them as it renders the .vtk.
#include <zlib.h>

#include <cstdint>
#include <string>
#include <vector>

#include "cli_runner.h"
#include "core/error.h"
#include "io/exr_file.h"
#include "io/particle_reader.h"
#include "particle_test_files.h"

namespace bc::test {
namespace {

ParticleSet known_set()
{
  ParticleSet p;
  p.positions = kPos;
  p.radius = kRad;
  p.strength = kStr;
  p.velocity = kVel;
  return p;
}

void expect_same(const ParticleSet& a, const ParticleSet& b)
{
  EXPECT_EQ(a.positions, b.positions) << a.source << " vs " << b.source;
  EXPECT_EQ(a.radius, b.radius) << a.source << " vs " << b.source;
  EXPECT_EQ(a.strength, b.strength) << a.source << " vs " << b.source;
  EXPECT_EQ(a.velocity, b.velocity) << a.source << " vs " << b.source;
}

// A legacy VTK ASCII file of the same particles, the reference the new formats must match.
std::string legacy_vtk(const ParticleSet& p)
{
  std::string s = "# vtk DataFile Version 3.0\nreference\nASCII\nDATASET POLYDATA\nPOINTS " +
                  std::to_string(p.positions.size()) + " double\n";
  for (const glm::dvec3& x : p.positions) s += num(x.x) + " " + num(x.y) + " " + num(x.z) + "\n";
  s += "POINT_DATA " + std::to_string(p.positions.size()) + "\n";
  auto scalars = [&](const char* name, const std::vector<double>& v) {
    if (v.empty()) return;
    s += std::string("SCALARS ") + name + " double 1\nLOOKUP_TABLE default\n";
    for (double x : v) s += num(x) + "\n";
  };
  scalars("radius", p.radius);
  scalars("strength", p.strength);
  if (!p.velocity.empty()) s += "VECTORS velocity double\n";
  for (const glm::dvec3& v : p.velocity) s += num(v.x) + " " + num(v.y) + " " + num(v.z) + "\n";
  return s;
}

std::string base64(const std::string& bytes)
{
  static const char* digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < bytes.size(); i += 3) {
    uint32_t v = uint32_t(uint8_t(bytes[i])) << 16;
    if (i + 1 < bytes.size()) v |= uint32_t(uint8_t(bytes[i + 1])) << 8;
    if (i + 2 < bytes.size()) v |= uint32_t(uint8_t(bytes[i + 2]));
    out += digits[v >> 18 & 63];
    out += digits[v >> 12 & 63];
    out += i + 1 < bytes.size() ? digits[v >> 6 & 63] : '=';
    out += i + 2 < bytes.size() ? digits[v & 63] : '=';
  }
  return out;
}

std::string zlib_block(const std::string& data)
{
  uLongf size = compressBound(data.size());
  std::string out(size, '\0');
  EXPECT_EQ(compress2(reinterpret_cast<Bytef*>(out.data()), &size, reinterpret_cast<const Bytef*>(data.data()), data.size(), 6),
            Z_OK);
  out.resize(size);
  return out;
}

// How a VTK XML test file stores its arrays.
struct XmlLayout {
  std::string format = "ascii";      // ascii | binary | appended
  std::string appended = "raw";      // the <AppendedData> encoding: raw | base64
  bool zlib = false, big_endian = false, header64 = false;
  bool header_apart = true;          // base64 without zlib: the header encoded on its own
  std::string dataset = "UnstructuredGrid";
  size_t block_size = 16;            // zlib: small, so that arrays span several blocks
  std::string points_type = "Float32";
  size_t pieces = 1;
};

class VtkXmlWriter {
 public:
  explicit VtkXmlWriter(XmlLayout layout) : o_(std::move(layout)) {}

  std::string file(const ParticleSet& p)
  {
    std::string s = "<?xml version=\"1.0\"?>\n<!-- written by the blobcast tests -->\n<VTKFile type='" + o_.dataset +
                    "' version=\"1.0\" byte_order=\"" + (o_.big_endian ? "BigEndian" : "LittleEndian") +
                    "\" header_type=\"" + (o_.header64 ? "UInt64" : "UInt32") + "\"" +
                    (o_.zlib ? " compressor=\"vtkZLibDataCompressor\"" : "") + ">\n  <" + o_.dataset + ">\n";
    const size_t n = p.positions.size();
    for (size_t k = 0; k < o_.pieces; ++k) {
      size_t lo = n * k / o_.pieces, hi = n * (k + 1) / o_.pieces;
      s += "    <Piece NumberOfPoints=\"" + std::to_string(hi - lo) + "\" NumberOfCells=\"0\">\n      <PointData Scalars=\"radius\">\n";
      std::vector<double> ids;
      for (size_t i = lo; i < hi; ++i) ids.push_back(double(i));
      s += array("id", "Int32", 1, ids);  // not used: never read
      auto part = [&](const std::vector<double>& v) { return std::vector<double>(v.begin() + lo, v.begin() + hi); };
      auto part3 = [&](const std::vector<glm::dvec3>& v) {
        std::vector<double> out;
        for (size_t i = lo; i < hi; ++i) out.insert(out.end(), {v[i].x, v[i].y, v[i].z});
        return out;
      };
      if (!p.radius.empty()) s += array("radius", "Float32", 1, part(p.radius));
      if (!p.strength.empty()) s += array("strength", "Float64", 1, part(p.strength));
      if (!p.velocity.empty()) s += array("velocity", "Float32", 3, part3(p.velocity));
      s += "      </PointData>\n      <CellData>\n" + array("radius", "Float32", 1, {}) + "      </CellData>\n      <Points>\n";
      // ParaView writes an information key inside the points array: its text is not data.
      s += array("Points", o_.points_type, 3, part3(p.positions),
                 "<InformationKey name=\"L2_NORM_RANGE\" location=\"vtkDataArray\" length=\"2\">"
                 "<Value index=\"0\">\n 7 \n</Value></InformationKey>");
      s += "      </Points>\n";
      s += o_.dataset == "PolyData" ? "      <Verts>\n" : "      <Cells>\n";
      s += array("connectivity", "Int64", 1, {});
      s += o_.dataset == "PolyData" ? "      </Verts>\n" : "      </Cells>\n";
      s += "    </Piece>\n";
    }
    s += "  </" + o_.dataset + ">\n";
    if (o_.format == "appended") s += "  <AppendedData encoding=\"" + o_.appended + "\">\n   _" + appended_ + "\n  </AppendedData>\n";
    return s + "</VTKFile>\n";
  }

 private:
  std::string header_value(uint64_t v) const
  {
    std::string s;
    if (o_.header64) put<uint64_t>(s, v, o_.big_endian);
    else put<uint32_t>(s, uint32_t(v), o_.big_endian);
    return s;
  }

  std::string values(const std::string& type, const std::vector<double>& v) const
  {
    std::string s;
    for (double x : v) {
      if (type == "Float32") put<float>(s, float(x), o_.big_endian);
      else if (type == "Float64") put<double>(s, x, o_.big_endian);
      else if (type == "Int32") put<int32_t>(s, int32_t(x), o_.big_endian);
      else if (type == "Int64") put<int64_t>(s, int64_t(x), o_.big_endian);
      else ADD_FAILURE() << "no writer for " << type;
    }
    return s;
  }

  // The array's encoded payload: header and data (base64 in one piece or two, as VTK does).
  std::string payload(const std::string& data, bool base64_text) const
  {
    std::string header, body;
    if (!o_.zlib) {
      header = header_value(data.size());
      body = data;
    } else {
      const size_t blocks = (data.size() + o_.block_size - 1) / o_.block_size;
      header = header_value(blocks) + header_value(o_.block_size) + header_value(data.size() % o_.block_size);
      for (size_t b = 0; b < blocks; ++b) {
        std::string z = zlib_block(data.substr(b * o_.block_size, o_.block_size));
        header += header_value(z.size());
        body += z;
      }
    }
    if (!base64_text) return header + body;
    if (o_.zlib || o_.header_apart) return base64(header) + base64(body);
    return base64(header + body);
  }

  std::string array(const std::string& name, const std::string& type, int components, const std::vector<double>& v,
                    const std::string& inside = "")
  {
    std::string tag = "        <DataArray type=\"" + type + "\" Name=\"" + name + "\" NumberOfComponents=\"" +
                      std::to_string(components) + "\" format=\"" + o_.format + "\"";
    if (o_.format == "appended") {
      tag += " offset=\"" + std::to_string(appended_.size()) + "\"";
      appended_ += payload(values(type, v), o_.appended == "base64");
      return tag + (inside.empty() ? "/>\n" : ">" + inside + "</DataArray>\n");
    }
    std::string text;
    if (o_.format == "ascii")
      for (size_t i = 0; i < v.size(); ++i) text += num(v[i]) + (i % 6 == 5 ? "\n" : " ");
    else
      text = payload(values(type, v), true);
    return tag + ">\n" + inside + "\n          " + text + "\n        </DataArray>\n";
  }

  XmlLayout o_;
  std::string appended_;
};

std::string vtu(const ParticleSet& p, const XmlLayout& layout) { return VtkXmlWriter(layout).file(p); }

// A .npy file of positions, and radii as a 4th column when asked.
std::string npy(const ParticleSet& p, const std::string& descr, bool fortran, bool with_radius, int version = 1,
                std::string shape = "")
{
  const size_t n = p.positions.size(), columns = with_radius ? 4 : 3;
  if (shape.empty()) shape = "(" + std::to_string(n) + ", " + std::to_string(columns) + ")";
  std::string dict = "{'descr': '" + descr + "', 'fortran_order': " + (fortran ? "True" : "False") + ", 'shape': " + shape + ", }";
  const size_t prefix = version == 1 ? 10 : 12;
  while ((prefix + dict.size() + 1) % 64) dict += ' ';
  dict += '\n';
  std::string s = "\x93NUMPY";
  s += char(version);
  s += char(0);
  if (version == 1) put<uint16_t>(s, uint16_t(dict.size()), false);
  else put<uint32_t>(s, uint32_t(dict.size()), false);
  s += dict;
  const bool big = descr[0] == '>';
  auto value = [&](size_t i, size_t k) { return k < 3 ? p.positions[i][int(k)] : p.radius[i]; };
  for (size_t a = 0; a < (fortran ? columns : n); ++a)
    for (size_t b = 0; b < (fortran ? n : columns); ++b) {
      double v = fortran ? value(b, a) : value(a, b);
      if (descr[2] == '4') put<float>(s, float(v), big);
      else put<double>(s, v, big);
    }
  return s;
}

// ---- round trips -------------------------------------------------------------------------

TEST(ParticleFormatsXml, EveryEncodingReadsTheKnownParticles)
{
  fs::path d = test_dir();
  const ParticleSet reference = read_particles(write(d, "reference.vtk", legacy_vtk(known_set())));
  expect_known(reference, true, true, true);
  struct Case {
    const char* name;
    XmlLayout layout;
  };
  auto with = [](auto change) {
    XmlLayout l;
    change(l);
    return l;
  };
  const std::vector<Case> cases = {
      {"ascii.vtu", XmlLayout{}},
      {"ascii_two_pieces.vtp", with([](XmlLayout& l) { l.dataset = "PolyData", l.pieces = 2; })},
      {"binary_apart.vtu", with([](XmlLayout& l) { l.format = "binary"; })},
      {"binary_together_be64.vtu",
       with([](XmlLayout& l) { l.format = "binary", l.header_apart = false, l.big_endian = true, l.header64 = true; })},
      {"binary_together_f64.vtp",
       with([](XmlLayout& l) { l.format = "binary", l.header_apart = false, l.points_type = "Float64", l.dataset = "PolyData"; })},
      {"binary_zlib.vtu", with([](XmlLayout& l) { l.format = "binary", l.zlib = true; })},
      {"binary_zlib_be64_full_blocks.vtu",  // 48 bytes of points in 16-byte blocks: the last block is full
       with([](XmlLayout& l) { l.format = "binary", l.zlib = true, l.big_endian = true, l.header64 = true; })},
      {"binary_zlib_one_block.vtu", with([](XmlLayout& l) { l.format = "binary", l.zlib = true, l.block_size = 32768; })},
      {"appended_raw.vtu", with([](XmlLayout& l) { l.format = "appended"; })},
      {"appended_raw_be64_pieces.vtp",
       with([](XmlLayout& l) { l.format = "appended", l.big_endian = true, l.header64 = true, l.pieces = 3, l.dataset = "PolyData"; })},
      {"appended_raw_zlib.vtu", with([](XmlLayout& l) { l.format = "appended", l.zlib = true; })},
      {"appended_raw_zlib64_f64.vtu",
       with([](XmlLayout& l) { l.format = "appended", l.zlib = true, l.header64 = true, l.points_type = "Float64"; })},
      {"appended_base64.vtu", with([](XmlLayout& l) { l.format = "appended", l.appended = "base64"; })},
      {"appended_base64_zlib_be.vtp",
       with([](XmlLayout& l) { l.format = "appended", l.appended = "base64", l.zlib = true, l.big_endian = true, l.dataset = "PolyData"; })},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    ParticleSet p = read_particles(write(d, c.name, vtu(known_set(), c.layout)));
    expect_known(p, true, true, true);
    expect_same(p, reference);
  }
  // Integer points are tolerated; positions only, no attributes.
  ParticleSet lattice;
  for (int i = 0; i < 8; ++i) lattice.positions.push_back({i % 2, i / 2 % 2 - 5, i / 4 * 1000});
  for (const char* format : {"ascii", "binary", "appended"}) {
    SCOPED_TRACE(format);
    ParticleSet p = read_particles(write(d, std::string("ints_") + format + ".vtu",
                                         vtu(lattice, with([&](XmlLayout& l) { l.format = format, l.points_type = "Int32"; }))));
    EXPECT_EQ(p.positions, lattice.positions);
    EXPECT_TRUE(p.radius.empty() && p.strength.empty() && p.velocity.empty());
  }
}

// Random bit patterns of every float type, both byte orders, through appended raw data: exact.
TEST(ParticleFormatsXml, FloatArraysRoundTripExactly)
{
  fs::path d = test_dir();
  const std::vector<float> f = random_values<float>(3 * 700, 71);
  const std::vector<double> g = random_values<double>(3 * 700, 72);
  for (bool big : {false, true}) {
    auto file = [&](const std::string& type, const std::string& bytes, size_t n) {
      std::string order = big ? "BigEndian" : "LittleEndian";
      std::string head;
      put<uint32_t>(head, uint32_t(bytes.size()), big);
      return "<VTKFile type=\"PolyData\" byte_order=\"" + order + "\"><PolyData><Piece NumberOfPoints=\"" + std::to_string(n) +
             "\"><Points><DataArray type=\"" + type + "\" NumberOfComponents=\"3\" format=\"appended\" offset=\"0\"/></Points>"
             "</Piece></PolyData><AppendedData encoding=\"raw\">_" + head + bytes + "</AppendedData></VTKFile>";
    };
    std::string fb, gb;
    for (float x : f) put<float>(fb, x, big);
    for (double x : g) put<double>(gb, x, big);
    expect_exact(read_particles(write(d, big ? "f32_be.vtp" : "f32_le.vtp", file("Float32", fb, f.size() / 3))), f, "Float32");
    expect_exact(read_particles(write(d, big ? "f64_be.vtp" : "f64_le.vtp", file("Float64", gb, g.size() / 3))), g, "Float64");
  }
}

// Files VTK 9.1's own writers wrote (scripts/make_vtk_xml_samples.py): every data mode, zlib
// and LZ4, UInt32 and UInt64 headers, big-endian; 1 or 300 copies of the known particles, copy
// k moved by 200 k along x (300 copies: arrays of several compression blocks).
TEST(ParticleFormatsXml, VtkWrittenFilesRead)
{
  const fs::path dir = fs::path(BLOBCAST_SOURCE_DIR) / "tests" / "data" / "vtk_xml";
  size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    SCOPED_TRACE(name);
    const size_t copies = std::stoul(name.substr(name.rfind('_') + 1));
    ParticleSet p = read_particles(e.path().string());
    ASSERT_EQ(p.positions.size(), 4 * copies);
    ASSERT_EQ(p.radius.size(), 4 * copies);
    ASSERT_EQ(p.strength.size(), 4 * copies);
    ASSERT_EQ(p.velocity.size(), 4 * copies);
    size_t wrong = 0;
    for (size_t i = 0; i < p.positions.size(); ++i) {
      const glm::dvec3 want(double(float(kPos[i % 4].x + 200.0 * double(i / 4))), kPos[i % 4].y, kPos[i % 4].z);
      wrong += p.positions[i] != want || p.radius[i] != kRad[i % 4] || p.strength[i] != kStr[i % 4] || p.velocity[i] != kVel[i % 4];
    }
    EXPECT_EQ(wrong, 0u) << "particles that differ from those written";
    ++files;
  }
  EXPECT_EQ(files, 12u) << "the files scripts/make_vtk_xml_samples.py writes";
}

// LZ4 blocks damaged: every outcome is a read or a bc::Error (the seeds fuzz them further).
TEST(ParticleFormatsXml, DamagedLz4BlocksNeverCrash)
{
  const std::string path = (fs::path(BLOBCAST_SOURCE_DIR) / "tests" / "data" / "vtk_xml" / "appended_raw_lz4_uint32_300.vtp").string();
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t data = bytes.find("   _") + 4;
  ASSERT_LT(data, bytes.size());
  std::mt19937 rng(99);
  size_t errors = 0;
  for (int k = 0; k < 400; ++k) {
    std::string b = bytes;
    for (int f = 0; f < 1 + k % 3; ++f) b[data + rng() % (b.size() - data)] = static_cast<char>(rng());
    try {
      parse_particles(b, "damaged.vtp");
    } catch (const Error& e) {
      ++errors;
      EXPECT_NE(std::string(e.what()).find("damaged.vtp: "), std::string::npos) << e.what();
    }
  }
  EXPECT_GT(errors, 100u);
}

TEST(ParticleFormatsNpy, EveryLayoutReadsTheKnownParticles)
{
  fs::path d = test_dir();
  ParticleSet reference = read_particles(write(d, "reference.vtk", legacy_vtk(known_set())));
  for (const char* descr : {"<f4", "<f8", ">f4", ">f8"})
    for (bool fortran : {false, true})
      for (int version : {1, 2, 3}) {
        std::string name = std::string(descr[0] == '<' ? "le_" : "be_") + descr[1] + descr[2] + (fortran ? "_fortran" : "") + "_v" +
                           std::to_string(version) + ".npy";
        SCOPED_TRACE(name);
        ParticleSet p = read_particles(write(d, name, npy(known_set(), descr, fortran, true, version)));
        expect_known(p, true, false, false);
        EXPECT_EQ(p.positions, reference.positions);
        EXPECT_EQ(p.radius, reference.radius);
      }
  ParticleSet p = read_particles(write(d, "positions.NPY", npy(known_set(), "<f4", false, false)));
  expect_known(p, false, false, false);
}

TEST(ParticleFormatsCsv, ParaViewSemicolonAndTabCsvRead)
{
  fs::path d = test_dir();
  ParticleSet reference = read_particles(write(d, "reference.vtk", legacy_vtk(known_set())));
  auto rows = [&](const std::string& sep, bool quoted_numbers, bool decimal_comma) {
    std::string s;
    for (size_t i = 0; i < kPos.size(); ++i) {
      std::vector<double> v = {kStr[i], kPos[i].x, kPos[i].y, kPos[i].z, kVel[i].x, kVel[i].y, kVel[i].z, kRad[i], double(i)};
      for (size_t k = 0; k < v.size(); ++k) {
        std::string t = num(v[k]);
        if (decimal_comma && t.find('.') != std::string::npos) t[t.find('.')] = ',';
        s += (quoted_numbers ? "\"" + t + "\"" : t) + (k + 1 < v.size() ? sep : "\n");
      }
    }
    return s;
  };
  // As ParaView's "Save Data" writes point data: quoted names, components as NAME:k.
  std::string paraview = "\"strength\",\"Points:0\",\"Points:1\",\"Points:2\",\"velocity:0\",\"velocity:1\",\"velocity:2\","
                         "\"radius\",\"Point ID\"\n" + rows(",", false, false);
  // Newer ParaView: NAME_k; a spreadsheet: ';', a decimal comma, quoted numbers and a byte order mark.
  std::string underscore = "strength,Points_0,Points_1,Points_2,velocity_X,velocity_Y,velocity_Z,radius,id\n" + rows(",", true, false);
  std::string semicolon = "\xef\xbb\xbfstrength;x;y;z;vx;vy;vz;pscale;\"a;b\"\n" + rows(";", false, true);
  std::string tab = "strength\tcoordinates:0\tcoordinates:1\tcoordinates:2\tv:0\tv:1\tv:2\tradius\tid\n" + rows("\t", false, false);
  for (const auto& [name, text] : {std::pair{"paraview.csv", paraview}, std::pair{"underscore.csv", underscore},
                                   std::pair{"semicolon.csv", semicolon}, std::pair{"tab.csv", tab}}) {
    SCOPED_TRACE(name);
    ParticleSet p = read_particles(write(d, name, text));
    expect_known(p, true, true, true);
    expect_same(p, reference);
  }
}

// ---- bad inputs ----------------------------------------------------------------------------

// Replaces the first `from` after `after` (the start when empty).
std::string replace_once(std::string s, const std::string& from, const std::string& to, const std::string& after = "")
{
  size_t at = s.find(from, after.empty() ? 0 : s.find(after));
  EXPECT_NE(at, std::string::npos) << "'" << from << "' is not in the test file";
  return at == std::string::npos ? s : s.replace(at, from.size(), to);
}

// Where the points' bytes start in the appended data of a VtkXmlWriter file (after its "id",
// radius, strength and velocity arrays).
size_t appended_points_at(const std::string& f)
{
  size_t start = f.find(">\n   _") + 6;
  size_t offset = f.find("offset=\"", f.find("Name=\"Points\""));
  return start + std::stoul(f.substr(offset + 8));
}

// A minimal .vtu of two points with an inline ascii radius array.
std::string small_vtu(const std::string& points, const std::string& radius, const std::string& root_extra = "")
{
  return "<VTKFile type=\"UnstructuredGrid\" byte_order=\"LittleEndian\"" + root_extra +
         "><UnstructuredGrid><Piece NumberOfPoints=\"2\"><PointData><DataArray type=\"Float32\" Name=\"radius\" format=\"ascii\">" +
         radius + "</DataArray></PointData><Points><DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"ascii\">" + points +
         "</DataArray></Points></Piece></UnstructuredGrid></VTKFile>\n";
}

TEST(ParticleFormatsXml, BadFilesNameFileArrayAndCause)
{
  XmlLayout base64;
  base64.format = "binary";
  XmlLayout zlib = base64;
  zlib.zlib = true;
  XmlLayout raw;
  raw.format = "appended";
  XmlLayout raw_zlib = raw;
  raw_zlib.zlib = true;
  const std::string b64 = vtu(known_set(), base64), z = vtu(known_set(), zlib), r = vtu(known_set(), raw);
  const std::string rz = vtu(known_set(), raw_zlib);
  // The points' base64 text in the binary file, to damage it.
  size_t points_at = b64.find("</InformationKey>\n          ") + 28;
  std::string cut_base64 = b64;
  cut_base64.erase(points_at + 10, 7);  // 7 characters out of the middle of the points' data
  std::string bad_char = b64;
  bad_char[points_at + 5] = '!';
  // zlib header: [blocks, block size, last size, compressed sizes...]; 48 bytes of points in 16-byte blocks.
  std::string block_size_20 = rz, compressed_size_1 = rz;
  {
    const size_t at = appended_points_at(rz);
    std::string v;
    put<uint32_t>(v, 20, false);
    block_size_20.replace(at + 4, 4, v);
    v.clear();
    put<uint32_t>(v, 1, false);
    compressed_size_1.replace(at + 12, 4, v);
  }
  const std::vector<BadFile> bad_files = {
      BadFile{"NotXml", "garbage.vtu", "\x89PNG\r\n\x1a\n", {"not a VTK XML file", "no <VTKFile> element"}},
      BadFile{"WrongRoot", "html.vtu", "<html><body/></html>", {"line 1", "the first element is <html>"}},
      BadFile{"ImageData", "image.vti.vtu", "<VTKFile type=\"ImageData\"><ImageData/></VTKFile>",
              {"type='ImageData'", "not supported", "UnstructuredGrid or PolyData"}},
      BadFile{"Lzma", "lzma.vtu", small_vtu("0 0 0 1 1 1", "1 1", " compressor=\"vtkLZMADataCompressor\""),
              {"vtkLZMADataCompressor", "not supported"}},
      BadFile{"MismatchedTag", "tags.vtp", "<VTKFile type=\"PolyData\"><PolyData></UnstructuredGrid></VTKFile>",
              {"line 1", "</UnstructuredGrid> does not close <PolyData>"}},
      BadFile{"TruncatedXml", "cut.vtu", small_vtu("0 0 0 1 1 1", "1 1").substr(0, 120), {"truncated"}},
      BadFile{"RadiusCount", "count.vtu", small_vtu("0 0 0\n1 1 1", "0.5 0.5 0.5"),
              {"line 1: <DataArray Name=\"radius\"> in Piece 0: 3 values for 2 points"}},
      BadFile{"PointsComponents", "components.vtu",
              replace_once(small_vtu("0 0 0 1 1 1", "1 1"), "NumberOfComponents=\"3\"", "NumberOfComponents=\"2\""),
              {"<DataArray> in <Points> of Piece 0", "has 2 components, expected 3"}},
      BadFile{"NaNPosition", "nan.vtu", small_vtu("0 0 0\n1 nan 1", "1 1"), {"<Points> of Piece 0", "particle 1", "not finite"}},
      BadFile{"ZeroRadius", "zero.vtu", small_vtu("0 0 0 1 1 1", "0.5 0"),
              {"<DataArray Name=\"radius\"> in Piece 0", "particle 1", "radius 0", "must be finite and > 0"}},
      BadFile{"NotANumber", "token.vtu", small_vtu("0 0 0 1 x 1", "1 1"), {"value 4", "'x' is not a number"}},
      BadFile{"NoNumberOfPoints", "nopoints.vtu", replace_once(small_vtu("0 0 0 1 1 1", "1 1"), "NumberOfPoints", "NumberOfPuns"),
              {"<Piece> has no NumberOfPoints attribute"}},
      BadFile{"NoPiece", "nopiece.vtp", "<VTKFile type=\"PolyData\"><PolyData></PolyData></VTKFile>", {"<PolyData> has no <Piece>"}},
      BadFile{"TruncatedBase64", "cut64.vtu", cut_base64, {"<DataArray Name=\"Points\"> in <Points> of Piece 0", "truncated"}},
      BadFile{"InvalidBase64", "char64.vtu", bad_char, {"Name=\"Points\"", "invalid base64 character '!'"}},
      BadFile{"WrongBlockSize", "blocks.vtu", block_size_20, {"Name=\"Points\"", "values for 4 points"}},
      BadFile{"WrongCompressedSize", "zsize.vtu", compressed_size_1, {"Name=\"Points\"", "compressed block 0"}},
      BadFile{"CorruptZlib", "corrupt.vtu", replace_once(z, "eJ", "fJ", "Name=\"Points\""), {"compressed block 0", "corrupt zlib data"}},
      BadFile{"OffsetPastEnd", "offset.vtu", replace_once(r, "offset=\"", "offset=\"99999", "Name=\"Points\""),
              {"offset 99999", "is past the end of the appended data"}},
      BadFile{"TruncatedAppended", "short.vtu", r.substr(0, appended_points_at(r) + 4 + 20),
              {"bytes are needed but at most", "truncated data"}},
      BadFile{"NoAppendedData", "noappended.vtu", r.substr(0, r.find("<AppendedData")) + "</VTKFile>\n",
              {"format=\"appended\", but the file has no <AppendedData>"}},
      BadFile{"NoUnderscore", "nounderscore.vtu", replace_once(r, "\n   _", "\n   #"), {"the data must start with '_'"}},
      BadFile{"BadType", "type.vtu", replace_once(small_vtu("0 0 0 1 1 1", "1 1"), "type=\"Float32\" Name", "type=\"String\" Name"),
              {"type='String' is not supported"}},
      BadFile{"SecondRadius", "two.vtu",
              replace_once(small_vtu("0 0 0 1 1 1", "1 1"), "</PointData>",
                           "<DataArray type=\"Float32\" Name=\"pscale\" format=\"ascii\">1 1</DataArray></PointData>"),
              {"a second radius/strength/velocity array"}}};
  expect_errors(bad_files, test_dir());
}

TEST(ParticleFormatsNpy, BadFilesNameFileAndCause)
{
  const ParticleSet p = known_set();
  std::string nan = npy(p, "<f8", false, true);
  std::string q;
  put<double>(q, std::numeric_limits<double>::quiet_NaN(), false);
  const size_t nan_body = nan.size() - 4 * 4 * 8;
  nan.replace(nan_body + 8 * 5, 8, q);  // particle 1, y
  const std::string f4 = npy(p, "<f4", false, false);
  const std::string f4_body = "byte offset " + std::to_string(f4.size() - 48);
  ParticleSet zero = p;
  zero.radius[2] = 0;
  const std::vector<BadFile> bad_files = {
      BadFile{"Magic", "magic.npy", "PK\x03\x04 a zip file", {"byte offset 0", "not a NumPy .npy file"}},
      BadFile{"Version", "v4.npy", replace_once(npy(p, "<f4", false, false), std::string("NUMPY\x01", 6), std::string("NUMPY\x04", 6)),
              {"byte offset 6", "unsupported .npy format version 4.0"}},
      BadFile{"Descr", "int.npy", npy(p, "<i4", false, false), {"'descr' '<i4' is not supported", "'<f4'"}},
      BadFile{"ShapeColumns", "two.npy", npy(p, "<f4", false, false, 1, "(6, 2)"), {"shape (6, 2) is not supported", "(N, 3)"}},
      BadFile{"ShapeFlat", "flat.npy", npy(p, "<f4", false, false, 1, "(12,)"), {"shape (12,) is not supported"}},
      BadFile{"Truncated", "cut.npy", f4.substr(0, f4.size() - 8), {f4_body, "needs 48 data bytes, the file has 40 (truncated file)"}},
      BadFile{"Extra", "extra.npy", npy(p, "<f4", false, false) + "xx", {"the file has 50 (extra bytes after the array)"}},
      BadFile{"HeaderLength", "header.npy", npy(p, "<f4", false, false).substr(0, 30), {"byte offset 8", "runs past the end"}},
      BadFile{"Structured", "fields.npy", replace_once(npy(p, "<f4", false, false), "'<f4'", "[('x', '<f4')]"),
              {"structured type"}},
      BadFile{"NoShape", "noshape.npy", replace_once(npy(p, "<f4", false, false), "'shape'", "'shope'"), {"lacks 'shape'"}},
      BadFile{"HugeShape", "huge.npy", npy(p, "<f4", false, false, 1, "(1000000000, 3)"), {"exceed the limit"}},
      BadFile{"NaN", "nan.npy", nan, {"byte offset " + std::to_string(nan_body + 32), "particle 1", "not finite"}},
      BadFile{"ZeroRadius", "zero.npy", npy(zero, "<f4", false, true), {"particle 2", "radius 0", "must be finite and > 0"}}};
  expect_errors(bad_files, test_dir());
}

TEST(ParticleFormatsCsv, BadParaViewCsv)
{
  const std::vector<BadFile> bad_files = {
      BadFile{"Duplicate", "twice.csv", "\"Points:0\",\"Points:1\",\"Points:2\",x\n1,2,3,4\n",
              {"line 1", "names column 'x' twice ('Points:0' and 'x')"}},
      BadFile{"MissingZ", "noz.csv", "\"Points:0\";\"Points:1\"\n1;2\n", {"line 1", "no 'z' column", "Points:0"}},
      BadFile{"SemicolonFields", "fields.csv", "x;y;z\n1;2\n", {"line 2", "2 fields, but the header has 3"}},
      BadFile{"TwoCommas", "commas.csv", "x;y;z\n1;2;3,5,5\n", {"line 2", "column 'z'", "'3,5,5' is not a number"}}};
  expect_errors(bad_files, test_dir());
}

// Headers claiming 4*10^7 points (within the particle limit) in small files fail with the
// checks that run before the ~1 GB of positions is allocated (each message is that check's).
TEST(ParticleFormatsXml, HugeCountsFailFastWithoutAllocating)
{
  const std::string head = "<VTKFile type=\"PolyData\" byte_order=\"LittleEndian\"";
  const std::string piece = "><PolyData><Piece NumberOfPoints=\"40000000\"><Points><DataArray type=\"Float64\" "
                            "NumberOfComponents=\"3\" format=\"";
  const std::string tail = "</Points></Piece></PolyData>";
  std::string raw_header, zlib_header;
  put<uint32_t>(raw_header, 960000000u, false);
  for (uint32_t v : {1u, 960000000u, 0u, 20u}) put<uint32_t>(zlib_header, v, false);
  struct Huge {
    std::string name, bytes, cause;
  };
  const std::vector<Huge> files = {
      {"raw.vtp", head + piece + "appended\" offset=\"0\"/>" + tail + "<AppendedData encoding=\"raw\">_" + raw_header +
                      std::string(1000, '\0') + "</AppendedData></VTKFile>",
       "960000000 bytes are needed but at most"},
      {"zlib.vtp", head + " compressor=\"vtkZLibDataCompressor\"" + piece + "binary\">" + base64(zlib_header) +
                       base64(std::string(20, 'x')) + "</DataArray>" + tail + "</VTKFile>",
       "claims 960000000 bytes from 20 compressed bytes, more than zlib can produce"},
      {"ascii.vtp", head + piece + "ascii\">" + std::string(10000, '1') + "</DataArray>" + tail + "</VTKFile>",
       "1 values for 40000000 points of 3 components"},
      {"huge.npy", npy(known_set(), "<f8", false, false, 1, "(40000000, 3)"), "needs 960000000 data bytes, the file has 96"}};
  for (const Huge& f : files) {
    std::string msg;
    try {
      parse_particles(f.bytes, f.name);
      ADD_FAILURE() << f.name << ": read without error";
    } catch (const Error& e) {
      msg = e.what();
    }
    EXPECT_NE(msg.find(f.name + ": "), std::string::npos) << msg;
    EXPECT_NE(msg.find(f.cause), std::string::npos) << "'" << f.cause << "' not in: " << msg;
  }
}

TEST(ParticleFormatsXml, DamagedFilesNeverCrash)
{
  auto layout = [](const char* format, bool zlib, const char* appended) {
    XmlLayout l;
    l.format = format, l.zlib = zlib, l.appended = appended;
    return l;
  };
  const ParticleSet p = known_set();
  const std::vector<std::pair<std::string, std::string>> files = {
      {"a.vtu", vtu(p, layout("ascii", false, "raw"))},        {"b.vtu", vtu(p, layout("binary", false, "raw"))},
      {"c.vtp", vtu(p, layout("binary", true, "raw"))},        {"d.vtu", vtu(p, layout("appended", false, "raw"))},
      {"e.vtu", vtu(p, layout("appended", true, "raw"))},      {"f.vtp", vtu(p, layout("appended", true, "base64"))},
      {"g.npy", npy(p, "<f4", false, true)},                   {"h.npy", npy(p, ">f8", true, false, 2)}};
  auto [errors, reads] = damage(files);
  EXPECT_GT(errors, 1000u);
  EXPECT_GT(reads, 10u);  // damage in ignored bytes still reads
}

// ---- the command line ----------------------------------------------------------------------

// The same lattice as a legacy .vtk, a .vtu (appended, zlib) and a .npy renders the same image.
TEST(ParticleFormatsCli, VtuAndNpyRenderAsTheVtk)
{
  fs::path d = test_dir();
  ParticleSet lattice;
  for (int i = 0; i < 27; ++i) {
    lattice.positions.push_back({1 + 0.5 * (i % 3 - 1), 2 + 0.5 * (i / 3 % 3 - 1), 3 + 0.5 * (i / 9 - 1)});
    lattice.radius.push_back(i % 2 ? 0.75 : 0.625);
  }
  XmlLayout layout;
  layout.format = "appended", layout.zlib = true, layout.pieces = 2;
  const std::vector<std::pair<std::string, std::string>> files = {{"lattice.vtk", legacy_vtk(lattice)},
                                                                  {"lattice.vtu", vtu(lattice, layout)},
                                                                  {"lattice.npy", npy(lattice, "<f4", false, true)}};
  std::vector<RenderedImage> images;
  for (const auto& [name, bytes] : files) {
    std::string file = write(d, name, bytes), out = (d / (name + ".exr")).string();
    CliRun r = run_blobcast_logged("render --particles " + file + " --width 40 --height 30 -o " + out, d / (name + ".log"));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("read 27 particles"), std::string::npos) << r.output;
    images.push_back(read_exr(out));
  }
  size_t hits = 0;
  for (const PixelResult& p : images[0].pixels) hits += p.rgba.w == 1.0f;
  EXPECT_GT(hits, 50u) << "the lattice is in view";
  for (size_t k = 1; k < images.size(); ++k) {
    ASSERT_EQ(images[k].pixels.size(), images[0].pixels.size()) << files[k].first;
    size_t differ = 0;
    for (size_t i = 0; i < images[0].pixels.size(); ++i) {
      const float4 &a = images[k].pixels[i].rgba, &b = images[0].pixels[i].rgba;
      differ += a.x != b.x || a.y != b.y || a.z != b.z || a.w != b.w;
    }
    EXPECT_EQ(differ, 0u) << files[k].first << ": pixels that differ from the .vtk's image";
  }
}

}  // namespace
}  // namespace bc::test
