// The bad-input matrix: malformed files of every format (scene JSON, VTK, BGEO, PLY, XYZ,
// CSV, OBJ, PLY meshes) run through the real blobcast binary, as a user would. Each must
// exit non-zero with a message that names the file and the cause, leave no output file
// behind, finish quickly (absurd counts are refused before anything is allocated) and, in
// the sanitizer build (build-asan, docs/reliability.md), print no sanitizer report.
#include <zlib.h>

#include <bit>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include <gtest/gtest.h>

#include "cli_runner.h"

namespace {

namespace fs = std::filesystem;
using bc::test::CliRun;
using bc::test::run_blobcast_logged;

enum class Kind { Scene, Particles, Mesh };

struct BadInput {
  std::string file;                 // written into the case's folder
  std::string bytes;
  std::vector<std::string> causes;  // each must appear in the output
  std::string extra_args = {};      // appended to the command line
  std::vector<std::pair<std::string, std::string>> side_files = {};  // other files the input refers to
};

// ---- building files ------------------------------------------------------------------

template <typename T>
std::string bytes_of(T v, bool big_endian)
{
  unsigned char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (big_endian != (std::endian::native == std::endian::big)) std::reverse(b, b + sizeof(T));
  return std::string(reinterpret_cast<const char*>(b), sizeof(T));
}
template <typename T> std::string be(T v) { return bytes_of<T>(v, true); }
template <typename T> std::string le(T v) { return bytes_of<T>(v, false); }

std::string gzip(const std::string& data)
{
  z_stream zs{};
  deflateInit2(&zs, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY);
  std::string out(deflateBound(&zs, data.size()) + 64, '\0');
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  zs.avail_in = static_cast<uInt>(data.size());
  zs.next_out = reinterpret_cast<Bytef*>(out.data());
  zs.avail_out = static_cast<uInt>(out.size());
  deflate(&zs, Z_FINISH);
  out.resize(zs.total_out);
  deflateEnd(&zs);
  return out;
}

// Deterministic binary garbage (every byte value, NULs and high bytes included).
std::string garbage(size_t n, uint32_t seed = 7)
{
  std::string s(n, '\0');
  for (char& c : s) {
    seed = seed * 1664525u + 1013904223u;
    c = static_cast<char>(seed >> 24);
  }
  return s;
}

const float kNaN = std::numeric_limits<float>::quiet_NaN();
const float kInf = std::numeric_limits<float>::infinity();

std::string scene(const std::string& nodes, const std::string& camera_extra = "", const std::string& rest = "")
{
  return R"({"camera": {"position": [0, 0, 5], "look_at": [0, 0, 0])" + camera_extra + "},\n \"nodes\": " + nodes + rest +
         "}";
}
const std::string kScene = scene("[[0, 0, 0, 1], [0.5, 0, 0, 0.8]]");

const std::string kVtkAscii = "# vtk DataFile Version 3.0\nbad\nASCII\nDATASET POLYDATA\n";
const std::string kVtkBinary = "# vtk DataFile Version 3.0\nbad\nBINARY\nDATASET POLYDATA\n";

// Classic BGEO V5 with pscale; counts and values big-endian unless `little` (wrong endianness).
std::string bgeo(int32_t points, const std::vector<std::array<float, 4>>& rows, bool little = false)
{
  auto i32 = [&](int32_t v) { return little ? le(v) : be(v); };
  auto f32 = [&](float v) { return little ? le(v) : be(v); };
  std::string s = "BgeoV" + i32(5) + i32(points) + i32(0) + i32(0) + i32(0) + i32(1) + i32(0) + i32(0) + i32(0);
  s += (little ? le<uint16_t>(6) : be<uint16_t>(6)) + "pscale" + (little ? le<uint16_t>(1) : be<uint16_t>(1)) + i32(0) + i32(0);
  for (const auto& r : rows) s += f32(r[0]) + f32(r[1]) + f32(r[2]) + f32(1) + f32(r[3]);
  return s + std::string("\x00\xff", 2);
}
const std::vector<std::array<float, 4>> kRows = {{0, 0, 0, 0.5f}, {1, 0, 0, 0.5f}, {0, 1, 0, 0.5f}};

std::string ply_header(const std::string& format, int count, bool radius = true)
{
  return "ply\nformat " + format + " 1.0\nelement vertex " + std::to_string(count) +
         "\nproperty float x\nproperty float y\nproperty float z\n" + (radius ? "property float radius\n" : "") + "end_header\n";
}

std::string xyz(const std::vector<float>& v, bool big = false)
{
  std::string s;
  for (float x : v) s += big ? be(x) : le(x);
  return s;
}

const std::string kCubeObj =
    "v 0 0 0\nv 0 0 1\nv 0 1 0\nv 0 1 1\nv 1 0 0\nv 1 0 1\nv 1 1 0\nv 1 1 1\n"
    "f 1 2 4 3\nf 5 7 8 6\nf 1 5 6 2\nf 3 4 8 7\nf 1 3 7 5\nf 2 6 8 4\n";

// ---- running the binary -----------------------------------------------------------------

struct Outcome {
  int exit_code;
  std::string output;
  double seconds;
};

Outcome run_blobcast(const fs::path& dir, const std::string& args)
{
  auto t0 = std::chrono::steady_clock::now();
  CliRun r = run_blobcast_logged(args, dir / "blobcast.log");
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return {r.exit_code, r.output, s};
}

// Reports of AddressSanitizer, LeakSanitizer and UndefinedBehaviorSanitizer (build-asan).
bool has_sanitizer_report(const std::string& out)
{
  for (const char* s : {"AddressSanitizer", "LeakSanitizer", "UndefinedBehaviorSanitizer", "runtime error:"})
    if (out.find(s) != std::string::npos) return true;
  return false;
}

void run_matrix(Kind kind, const std::string& suite, const std::vector<BadInput>& inputs)
{
  fs::path root = fs::path(BLOBCAST_TEST_OUTPUT_DIR) / "bad_input_matrix" / suite;
  fs::remove_all(root);
  for (size_t i = 0; i < inputs.size(); ++i) {
    const BadInput& b = inputs[i];
    SCOPED_TRACE(b.file);
    fs::path dir = root / std::to_string(i);
    fs::create_directories(dir);
    fs::path file = dir / b.file;
    std::ofstream(file, std::ios::binary) << b.bytes;
    for (const auto& [name, bytes] : b.side_files) std::ofstream(dir / name, std::ios::binary) << bytes;
    fs::path out = dir / (kind == Kind::Mesh ? "out.json" : "out.png");
    std::string args = kind == Kind::Scene       ? "render " + file.string()
                       : kind == Kind::Particles ? "render --particles " + file.string() + " --radius 0.5"
                                                 : "fit " + file.string() + " --nodes 4 --quiet";
    Outcome r = run_blobcast(dir, args + " -o " + out.string() + " " + b.extra_args);
    std::printf("  %-26s exit %d in %5.2f s: %s", b.file.c_str(), r.exit_code, r.seconds,
                r.output.substr(r.output.rfind("blobcast: error: ") == std::string::npos ? 0 : r.output.rfind("blobcast: error: ")).c_str());
    EXPECT_NE(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("blobcast: error: "), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(file.string()), std::string::npos) << "the message should name " << file << ":\n" << r.output;
    for (const std::string& c : b.causes)
      EXPECT_NE(r.output.find(c), std::string::npos) << "'" << c << "' not in:\n" << r.output;
    EXPECT_FALSE(has_sanitizer_report(r.output)) << r.output;
    EXPECT_FALSE(fs::exists(out)) << "an output was left behind";
    for (auto& e : fs::directory_iterator(dir))
      EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
    EXPECT_LT(r.seconds, 20.0) << "refusing a bad input should be quick";
  }
}

// ---- the matrix ---------------------------------------------------------------------------

TEST(BadInputMatrix, SceneJson)
{
  std::string valid = kScene;
  run_matrix(Kind::Scene, "scene",
             {
                 {"empty.json", "", {"malformed JSON"}},
                 {"truncated.json", valid.substr(0, valid.size() / 2), {"malformed JSON"}},
                 {"deep_arrays.json", std::string(100000, '['), {"JSON nested deeper than 64 levels"}},
                 {"deep_objects.json", [] {
                    std::string s;
                    for (int i = 0; i < 100; ++i) s += "{\"a\": ";
                    return s + "1" + std::string(100, '}');
                  }(), {"JSON nested deeper than 64 levels"}},
                 {"nan.json", scene("[[0, NaN, 0, 1]]"), {"malformed JSON"}},
                 {"inf.json", scene("[[0, 1e999, 0, 1]]"), {"number overflow", "1e999"}},
                 {"zero_radius.json", scene("[[0, 0, 0, 1], [1, 0, 0, 0]]"), {"nodes[1][3]", "must be > 0"}},
                 {"negative_radius.json", scene("[[0, 0, 0, -2]]"), {"nodes[0][3]", "must be > 0"}},
                 {"huge_width.json", scene("[[0, 0, 0, 1]]", R"(, "width": 1000000000)"), {"camera.width", "outside 1..16384"}},
                 {"huge_image.json", scene("[[0, 0, 0, 1]]", R"(, "width": 16384, "height": 16384)"),
                  {"exceeds the limit of 67108864 pixels"}},
                 // finite in double, but beyond what the device's single precision can square
                 {"huge_coordinates.json", scene("[[0, 0, 0, 1], [0, 0, -1e30, 1]]"), {"nodes[1]: the node reaches 1e+30 from the camera", "single precision"}},
                 {"huge_radius.json", scene("[[0, 0, 0, 1e300]]"), {"nodes[0][3]: radius R = 1e+300 is outside"}},
                 {"tiny_radius.json", scene("[[0, 0, 0, 1], [0, 0, 0, 1e-300]]"), {"nodes[1][3]: radius R = 1e-300 is outside"}},
                 {"huge_strength.json", scene("[[0, 0, 0, 1, 1e300]]"), {"nodes[0][4]: strength 1e+300 is outside"}},
                 {"huge_integer.json", scene("[[0, 0, 0, 1]]", R"(, "height": 1e300)"), {"camera.height", "expected an integer"}},
                 {"garbage.json", garbage(2000), {"malformed JSON"}},
                 {"invalid_utf8.json", scene("[[0, 0, 0, 1]]", "", ", \"field\": {\"kernel\": \"po\xff\xfely6\"}"),
                  {"malformed JSON"}},
                 {"trailing_garbage.json", valid + "\n}}]", {"malformed JSON"}},
                 {"nodes_not_array.json", scene("\"many\""), {"nodes", "expected an array"}},
                 {"short_node.json", scene("[[0, 0, 1]]"), {"nodes[0]", "expected [x, y, z, R]"}},
                 {"string_number.json", scene("[[0, \"0\", 0, 1]]"), {"nodes[0][1]", "expected a number"}},
                 {"negative_threshold.json", scene("[[0, 0, 0, 1]]", "", ", \"field\": {\"threshold\": -0.5}"),
                  {"field.threshold", "must be > 0"}},
                 {"zero_tile.json", scene("[[0, 0, 0, 1]]", "", ", \"render\": {\"tile\": 0}"), {"render.tile", "outside 1..256"}},
                 {"fov_180.json", scene("[[0, 0, 0, 1]]", R"(, "fov_y": 180)"), {"camera.fov_y", "outside (0, 179)"}},
                 {"too_many_lights.json",
                  scene("[[0, 0, 0, 1]]", "", ", \"lights\": [" + [] {
                    std::string l;
                    for (int i = 0; i < 100; ++i) l += std::string(i ? ", " : "") + "{\"direction\": [0, 0, 1]}";
                    return l;
                  }() + "]"),
                  {"lights", "at most"}},
                 {"nodes_file_missing.json", R"({"nodes_file": {"path": "none.csv", "radius": 1}})", {"none.csv", "cannot open"}},
                 {"nodes_file_truncated.json", R"({"nodes_file": {"path": "cut.xyz", "radius": 1}})",
                  {"nodes_file: ", "cut.xyz: ", "not a multiple of 12"}, "", {{"cut.xyz", std::string(25, '\0')}}},
             });
}

TEST(BadInputMatrix, Vtk)
{
  std::string radius_lookup = "POINT_DATA 2\nSCALARS radius float 1\nLOOKUP_TABLE default\n";
  std::string wrong_endian = kVtkBinary + "POINTS 2 float\n" + le(1.0f) + le(2.0f) + le(1.0f) + le(1.0f) + le(1.0f) +
                             le(2.0f) + "\n" + radius_lookup + le(0.1f) + le(0.1f) + "\n";
  run_matrix(Kind::Particles, "vtk",
             {
                 {"empty.vtk", "", {"empty file"}},
                 {"garbage.vtk", garbage(3000), {"line 1", "not a VTK legacy file"}},
                 {"truncated_ascii.vtk", kVtkAscii + "POINTS 4 float\n0 0 0\n1 1 1\n", {"truncated", "POINTS"}},
                 {"truncated_binary.vtk", kVtkBinary + "POINTS 4 float\n" + std::string(20, '\x01'),
                  {"need 48 bytes but only 20 bytes are left"}},
                 {"huge_count.vtk", kVtkBinary + "POINTS 1000000000 float\n" + std::string(1000, '\0'),
                  {"3000000000 values need", "wrong count or truncated"}},
                 {"count_mismatch.vtk", kVtkAscii + "POINTS 2 float\n0 0 0 1 1 1\nPOINT_DATA 3\n", {"POINT_DATA 3 does not match POINTS 2"}},
                 // little-endian data in a (big-endian) VTK binary file: the radius 0.1 reads as -4.3e8
                 {"wrong_endianness.vtk", wrong_endian, {"radius -4", "must be finite and > 0"}},
                 {"nan.vtk", kVtkAscii + "POINTS 2 float\n0 0 0\n1 nan 2\n", {"particle 1", "not finite"}},
                 {"inf.vtk", kVtkAscii + "POINTS 2 float\n0 0 0\n1 -inf 2\n", {"particle 1", "not finite"}},
                 {"huge_value.vtk", kVtkAscii + "POINTS 1 float\n1e400 0 0\n", {"'1e400' is not a number"}},
                 {"negative_radius.vtk", kVtkAscii + "POINTS 2 float\n0 0 0 1 1 1\n" + radius_lookup + "0.5\n-1\n",
                  {"particle 1", "radius -1"}},
                 {"zero_radius.vtk", kVtkAscii + "POINTS 2 float\n0 0 0 1 1 1\n" + radius_lookup + "0\n0.5\n",
                  {"particle 0", "radius 0"}},
             });
}

TEST(BadInputMatrix, Bgeo)
{
  std::string nan = bgeo(3, {{0, 0, 0, 0.5f}, {1, kNaN, 0, 0.5f}, {0, 1, 0, 0.5f}});
  run_matrix(Kind::Particles, "bgeo",
             {
                 {"empty.bgeo", "", {"empty file"}},
                 {"garbage.bgeo", garbage(500), {"byte offset 0", "not a BGEO file"}},
                 {"truncated.bgeo", bgeo(3, kRows).substr(0, 80), {"claims 3 points", "file has only 80 bytes"}},
                 {"huge_count.bgeo", bgeo(1000000000, kRows), {"claims 1000000000 points", "wrong count or truncated"}},
                 {"huge_count_gzip.bgeo", gzip(bgeo(2000000000, kRows)), {"claims 2000000000 points", "more than a gzip file"}},
                 {"truncated_gzip.bgeo", gzip(bgeo(3, kRows)).substr(0, 40), {"truncated gzip data"}},
                 {"corrupt_gzip.bgeo.gz", [] {
                    std::string g = gzip(bgeo(3, kRows));
                    g[12] = '\xff', g[13] = '\xff';
                    return g;
                  }(), {"corrupt gzip data"}},
                 // little-endian data: the version 5 reads as 83886080
                 {"wrong_endianness.bgeo", bgeo(3, kRows, true), {"unsupported BGEO version"}},
                 {"nan.bgeo", nan, {"particle 1", "not finite"}},
                 {"inf.bgeo", bgeo(3, {{0, 0, 0, 0.5f}, {1, 0, 0, 0.5f}, {0, 1, kInf, 0.5f}}), {"particle 2", "not finite"}},
                 {"negative_radius.bgeo", bgeo(3, {{0, 0, 0, 0.5f}, {1, 0, 0, -0.5f}, {0, 1, 0, 0.5f}}), {"particle 1", "radius -0.5"}},
                 {"zero_radius.bgeo", bgeo(3, {{0, 0, 0, 0.0f}, {1, 0, 0, 0.5f}, {0, 1, 0, 0.5f}}), {"particle 0", "radius 0"}},
             });
}

TEST(BadInputMatrix, PlyParticles)
{
  std::string le_rows = le(1.0f) + le(2.0f) + le(1.0f) + le(0.1f) + le(1.0f) + le(1.0f) + le(2.0f) + le(0.1f);
  run_matrix(Kind::Particles, "ply",
             {
                 {"empty.ply", "", {"empty file"}},
                 {"garbage.ply", garbage(800), {"line 1", "not a PLY file"}},
                 {"huge_count.ply", ply_header("binary_little_endian", 1000000000) + std::string(1000, '\0'),
                  {"claims 1000000000 rows", "wrong count or truncated"}},
                 {"truncated_binary.ply", ply_header("binary_little_endian", 2) + le_rows.substr(0, 20),
                  {"claims 2 rows", "wrong count or truncated"}},
                 {"fewer_rows.ply", ply_header("ascii", 3) + "0.000000 0.000000 0.000000 1.000000\n1.000000 1.000000 1.000000 1.000000\n",
                  {"line 11", "truncated", "fewer rows than its count"}},
                 {"no_end_header.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n", {"no 'end_header'"}},
                 // little-endian rows in a file that says big-endian: the radius 0.1 reads as -4.3e8
                 {"wrong_endianness.ply", ply_header("binary_big_endian", 2) + le_rows, {"radius -4", "must be finite and > 0"}},
                 {"nan.ply", ply_header("ascii", 2) + "0 0 0 1\nnan 0 0 1\n", {"particle 1", "not finite"}},
                 {"inf.ply", ply_header("binary_little_endian", 1) + le(kInf) + le(0.0f) + le(0.0f) + le(1.0f),
                  {"particle 0", "not finite"}},
                 {"negative_radius.ply", ply_header("ascii", 2) + "0 0 0 1\n1 0 0 -3\n", {"particle 1", "radius -3"}},
                 {"zero_radius.ply", ply_header("ascii", 1) + "0 0 0 0\n", {"particle 0", "radius 0"}},
                 {"huge_value.ply", ply_header("ascii", 1) + "0 1e999 0 1\n", {"'1e999' is not a number"}},
             });
}

TEST(BadInputMatrix, Xyz)
{
  // 1.00783 (0x3f80ffff) written big-endian reads as NaN little-endian
  float odd = std::bit_cast<float>(0x3f80ffffu);
  run_matrix(Kind::Particles, "xyz",
             {
                 {"empty.xyz", "", {"empty file"}},
                 {"truncated.xyz", xyz({0, 0, 0, 1, 1}).substr(0, 19), {"19 bytes", "not a multiple of 12"}},
                 {"nan.xyz", xyz({0, 0, 0, 1, kNaN, 1}), {"particle 1", "not finite"}},
                 {"inf.xyz", xyz({0, 0, 0, 1, 1, -kInf}), {"particle 1", "not finite"}},
                 {"wrong_endianness.xyz", xyz({0, 0, 0, odd, odd, odd}, true), {"particle 1", "not finite"}},
                 {"garbage.xyz", std::string(48, '\xff'), {"particle 0", "not finite"}},
             });
}

TEST(BadInputMatrix, Csv)
{
  run_matrix(Kind::Particles, "csv",
             {
                 {"empty.csv", "", {"empty file"}},
                 {"header_only.csv", "x,y,z\n", {"no particles to render"}},
                 {"garbage.csv", garbage(600), {"no 'x' column"}},
                 {"field_count.csv", "x,y,z\n1,2,3\n1,2\n", {"line 3", "2 fields, but the header has 3"}},
                 {"nan.csv", "x,y,z\n1,2,3\nnan,2,3\n", {"line 3", "particle 1", "not finite"}},
                 {"inf.csv", "x,y,z\n1,2,inf\n", {"line 2", "particle 0", "not finite"}},
                 {"huge_value.csv", "x,y,z\n1,2,1e400\n", {"line 2", "'1e400' is not a number"}},
                 {"huge_coordinate.csv", "x,y,z\n1,2,3\n1e30,2,3\n", {"the node reaches", "from the camera, beyond 1e+18"}},
                 {"negative_radius.csv", "x,y,z,radius\n1,2,3,1\n1,2,3,-0.5\n", {"line 3", "radius -0.5"}},
                 {"zero_radius.csv", "x,y,z,radius\n1,2,3,0\n", {"line 2", "radius 0"}},
             });
}

// A VTK XML file of 2 points: positions and radii inline as ascii, or appended raw (little-endian, UInt32 headers).
std::string vtu(const std::string& points, const std::string& radius = "0.5 0.5")
{
  return "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" byte_order=\"LittleEndian\">\n<UnstructuredGrid>\n"
         "<Piece NumberOfPoints=\"2\">\n<PointData>\n<DataArray type=\"Float32\" Name=\"radius\" format=\"ascii\">" + radius +
         "</DataArray>\n</PointData>\n<Points>\n<DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"ascii\">" + points +
         "</DataArray>\n</Points>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
}

std::string vtu_appended(uint32_t claimed_bytes, const std::string& data, uint64_t offset = 0)
{
  return "<VTKFile type=\"PolyData\" byte_order=\"LittleEndian\"><PolyData><Piece NumberOfPoints=\"2\"><Points>"
         "<DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"appended\" offset=\"" + std::to_string(offset) +
         "\"/></Points></Piece></PolyData><AppendedData encoding=\"raw\">\n _" + le(claimed_bytes) + data + "\n</AppendedData></VTKFile>\n";
}

TEST(BadInputMatrix, VtkXml)
{
  std::string six;
  for (float v : {0.f, 0.f, 0.f, 1.f, 1.f, 1.f}) six += le(v);
  run_matrix(Kind::Particles, "vtk_xml",
             {
                 {"empty.vtu", "", {"empty file"}},
                 {"garbage.vtu", garbage(3000), {"not a VTK XML file"}},
                 {"truncated.vtu", vtu("0 0 0 1 1 1").substr(0, 150), {"truncated"}},
                 {"value_count.vtu", vtu("0 0 0 1 1 1", "0.5 0.5 0.5"), {"<DataArray Name=\"radius\"> in Piece 0: 3 values for 2 points"}},
                 {"nan.vtu", vtu("0 0 0 1 nan 1"), {"particle 1", "not finite"}},
                 {"zero_radius.vtu", vtu("0 0 0 1 1 1", "0.5 0"), {"particle 1", "radius 0", "must be finite and > 0"}},
                 {"two_components.vtp", [] {
                    std::string s = vtu("0 0 0 1 1 1");
                    return s.replace(s.find("NumberOfComponents=\"3\""), 22, "NumberOfComponents=\"2\"");
                  }(), {"<Points>", "has 2 components, expected 3"}},
                 {"truncated_appended.vtp", vtu_appended(24, six.substr(0, 10)), {"24 bytes are needed but at most"}},
                 {"huge_appended.vtp", vtu_appended(24u << 20, six), {"6291456 values for 2 points"}},
                 {"offset_past_end.vtp", vtu_appended(24, six, 5000), {"offset 5000 is past the end of the appended data"}},
                 {"lzma.vtu", [] {
                    std::string s = vtu("0 0 0 1 1 1");
                    return s.replace(s.find("byte_order"), 0, "compressor=\"vtkLZMADataCompressor\" ");
                  }(), {"vtkLZMADataCompressor", "not supported"}},
             });
}

// A .npy file: version 1.0, the header dict padded to 64 bytes, then the data as given.
std::string npy(const std::string& descr, const std::string& shape, const std::string& data)
{
  std::string dict = "{'descr': '" + descr + "', 'fortran_order': False, 'shape': " + shape + ", }";
  while ((10 + dict.size() + 1) % 64) dict += ' ';
  return std::string("\x93NUMPY\x01\x00", 8) + le(static_cast<uint16_t>(dict.size() + 1)) + dict + "\n" + data;
}

TEST(BadInputMatrix, Npy)
{
  std::string six, nan;
  for (float v : {0.f, 0.f, 0.f, 1.f, 1.f, 1.f}) six += le(v);
  for (float v : {0.f, 0.f, 0.f, 1.f, kNaN, 1.f}) nan += le(v);
  run_matrix(Kind::Particles, "npy",
             {
                 {"empty.npy", "", {"empty file"}},
                 {"garbage.npy", garbage(400), {"byte offset 0", "not a NumPy .npy file"}},
                 {"truncated.npy", npy("<f4", "(2, 3)", six.substr(0, 20)), {"needs 24 data bytes, the file has 20"}},
                 {"huge_shape.npy", npy("<f4", "(40000000, 3)", six), {"needs 480000000 data bytes, the file has 24"}},
                 {"wrong_shape.npy", npy("<f4", "(3, 2)", six), {"shape (3, 2) is not supported"}},
                 {"integers.npy", npy("<i8", "(2, 3)", six + six), {"'descr' '<i8' is not supported"}},
                 {"nan.npy", npy("<f4", "(2, 3)", nan), {"particle 1", "not finite"}},
                 {"zero_radius.npy", npy("<f4", "(1, 4)", six.substr(0, 12) + le(0.f)), {"particle 0", "radius 0"}},
             });
}

TEST(BadInputMatrix, MeshObjAndPly)
{
  std::string cube_ply = "ply\nformat binary_little_endian 1.0\nelement vertex 8\nproperty float x\nproperty float y\n"
                         "property float z\nelement face 6\nproperty list uchar int vertex_indices\nend_header\n";
  run_matrix(Kind::Mesh, "mesh",
             {
                 {"empty.obj", "", {"the mesh is empty"}},
                 {"garbage.obj", garbage(1500), {"the mesh is empty"}},
                 {"index_out_of_range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", {":4:", "refers to vertex 9"}},
                 {"huge_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999999999999\n", {":4:", "refers to vertex"}},
                 {"truncated_vertex.obj", kCubeObj.substr(0, 20), {":3:", "vertex needs 3 coordinates"}},
                 {"bad_number.obj", "v 0 0 0\nv 1 0x 0\n", {":2:", "'0x' is not a number"}},
                 {"nan_vertex.obj", "v nan 0 0\n" + kCubeObj.substr(8), {"vertex 1 is not finite"}},
                 {"inf_vertex.obj", "v 0 0 0\nv 0 0 inf\n" + kCubeObj.substr(16), {"vertex 2 is not finite"}},
                 {"huge_vertex.obj", "v 0 0 0\nv 0 0 1e999\n" + kCubeObj.substr(16), {"vertex 2 is not finite"}},
                 {"overflowing.obj", "v 0 0 0\nv 1e200 0 0\nv 0 1e200 0\nv 0 0 1e200\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
                  {"the mesh is too large for double precision"}},
                 {"non_manifold.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n", {"non-manifold"}},
                 {"open_sheet.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 4\nf 1 4 3\n", {"encloses no volume"}},
                 {"short_face.obj", "v 0 0 0\nv 1 0 0\nf 1 2\n", {":3:", "face needs at least 3 vertices"}},
                 {"empty.ply", "", {"empty file"}},
                 {"huge_count.ply", "ply\nformat ascii 1.0\nelement vertex 1000000000\nproperty float x\nproperty float y\n"
                                    "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n",
                  {"claims 1000000000 rows"}},
                 {"truncated.ply", cube_ply + std::string(40, '\0'), {"claims 8 rows", "wrong count or truncated"}},
                 {"no_faces.ply", ply_header("ascii", 1, false) + "0 0 0\n", {"no 'face' element"}},
                 // a valid cube, but a billion nodes asked for
                 {"cube_billion_nodes.obj", kCubeObj, {"--nodes"}, "--nodes 1000000000"},
             });
}

}  // namespace
