// Particle files: every format round-trips known points, malformed inputs fail with the
// file, the place and the cause, the shared SPH frames read with their counts, and a scene
// with nodes_file renders.
#include <zlib.h>

#include <bit>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>

#include "core/error.h"
#include "io/image_output.h"
#include "cli_runner.h"
#include "io/particle_reader.h"
#include "io/ply_file.h"
#include "particle_test_files.h"
#include "scene/camera_framing.h"
#include "test_support.h"

namespace bc::test {
namespace {

namespace fs = std::filesystem;

// ---- the files of each format -------------------------------------------------------------

// VTK ASCII, UNSTRUCTURED_GRID, float points; radius as SCALARS, strength and velocity in a
// FIELD; an id array and CELL_DATA (with an array named radius) that must be skipped.
std::string vtk_ascii()
{
  std::string s = "# vtk DataFile Version 3.0\nknown particles\nASCII\n\nDATASET UNSTRUCTURED_GRID\nPOINTS 4 float\n";
  for (size_t i = 0; i < kPos.size(); ++i)
    s += num(kPos[i].x) + " " + num(kPos[i].y) + " " + num(kPos[i].z) + (i % 2 ? "\n" : "   ");
  s += "CELLS 4 8\n1 0\n1 1\n1 2\n1 3\nCELL_TYPES 4\n1 1 1 1\n\nPOINT_DATA 4\nSCALARS id int 1\nLOOKUP_TABLE default\n0 1 2 3\n";
  s += "SCALARS radius float\nLOOKUP_TABLE default\n";
  for (double r : kRad) s += num(r) + "\n";
  s += "FIELD FieldData 3\nstrength 1 4 double\n";
  for (double v : kStr) s += num(v) + " ";
  s += "\nvelocity 3 4 float\n";
  for (auto v : kVel) s += num(v.x) + " " + num(v.y) + " " + num(v.z) + "\n";
  s += "mass 1 4 float\n1 1 1 1\nCELL_DATA 4\nSCALARS radius float 1\nLOOKUP_TABLE default\n-9 -9 -9 -9\n";
  return s;
}

// VTK BINARY (big-endian), POLYDATA, double points, data bytes that look like whitespace,
// velocity as VECTORS, strength as SCALARS, radius in a FIELD, a METADATA block.
std::string vtk_binary()
{
  std::string s = "# vtk DataFile Version 4.1\nknown particles, binary\nBINARY\nDATASET POLYDATA\nPOINTS 4 double\n";
  for (auto p : kPos) be(s, p.x), be(s, p.y), be(s, p.z);
  s += "\nVERTICES 4 8\n";
  for (int i = 0; i < 4; ++i) be<int32_t>(s, 1), be<int32_t>(s, i);
  s += "\nPOINT_DATA 4\nSCALARS flags unsigned_char 1\nLOOKUP_TABLE default\n";
  s += std::string("\n \t\r", 4);  // must be read as data, not skipped as blank
  s += "\nVECTORS velocity float\n";
  for (auto v : kVel) be<float>(s, float(v.x)), be<float>(s, float(v.y)), be<float>(s, float(v.z));
  s += "\nMETADATA\nINFORMATION 0\n\nSCALARS strength double 1\nLOOKUP_TABLE default\n";
  for (double v : kStr) be(s, v);
  s += "\nFIELD FieldData 2\nmass 1 4 float\n";
  for (int i = 0; i < 4; ++i) be<float>(s, 1.0f);
  s += "\nradius 1 4 float\n";
  for (double r : kRad) be<float>(s, float(r));
  s += "\n";
  return s;
}

// VTK BINARY UNSTRUCTURED_GRID in the 5.x cell layout (OFFSETS / CONNECTIVITY), positions only.
std::string vtk_binary_v5()
{
  std::string s = "# vtk DataFile Version 5.1\nv5\nBINARY\nDATASET UNSTRUCTURED_GRID\nPOINTS 4 float\n";
  for (auto p : kPos) be<float>(s, float(p.x)), be<float>(s, float(p.y)), be<float>(s, float(p.z));
  s += "\nCELLS 5 4\nOFFSETS vtktypeint64\n";
  for (int64_t i = 0; i < 5; ++i) be<int64_t>(s, i);
  s += "\nCONNECTIVITY vtktypeint64\n";
  for (int64_t i = 0; i < 4; ++i) be<int64_t>(s, i);
  s += "\nCELL_TYPES 4\n";
  for (int i = 0; i < 4; ++i) be<int32_t>(s, 1);
  s += "\n";
  return s;
}

struct BgeoAttrDef {
  std::string name;
  int type;  // 0 float, 1 int, 5 vector
  int size;
};

// Classic BGEO V5 as splashsurf and SPlisHSPlasH write it; attributes from {id, pscale, strength, v, density}.
std::string bgeo(bool attributes, int version = 5, int32_t claimed_points = -1)
{
  std::vector<BgeoAttrDef> defs;
  if (attributes) defs = {{"id", 1, 1}, {"pscale", 0, 1}, {"v", 5, 3}, {"strength", 0, 1}, {"density", 0, 1}};
  std::string s = "BgeoV";
  be<int32_t>(s, version);
  int32_t counts[8] = {claimed_points >= 0 ? claimed_points : int32_t(kPos.size()), 0, 0, 0, int32_t(defs.size()), 0, 0, 0};
  for (int32_t c : counts) be(s, c);
  for (const BgeoAttrDef& d : defs) {
    be<uint16_t>(s, uint16_t(d.name.size()));
    s += d.name;
    be<uint16_t>(s, uint16_t(d.size));
    be<int32_t>(s, d.type);
    for (int k = 0; k < d.size; ++k) be<int32_t>(s, 0);
  }
  for (size_t i = 0; i < kPos.size(); ++i) {
    be<float>(s, float(kPos[i].x)), be<float>(s, float(kPos[i].y)), be<float>(s, float(kPos[i].z)), be<float>(s, 1.0f);
    if (!attributes) continue;
    be<int32_t>(s, int32_t(i));
    be<float>(s, float(kRad[i]));
    be<float>(s, float(kVel[i].x)), be<float>(s, float(kVel[i].y)), be<float>(s, float(kVel[i].z));
    be<float>(s, float(kStr[i]));
    be<float>(s, 1000.0f);
  }
  s += std::string("\x00\xff", 2);
  return s;
}

// PLY ASCII: a list and a colour inside the vertex element, faces after it.
std::string ply_ascii()
{
  std::string s =
      "ply\nformat ascii 1.0\ncomment known particles\nelement vertex 4\nproperty float x\nproperty float y\n"
      "property float z\nproperty uchar red\nproperty list uchar int extra\nproperty float radius\n"
      "property float strength\nproperty float vx\nproperty float vy\nproperty float vz\n"
      "element face 2\nproperty list uchar int vertex_indices\nend_header\n";
  for (size_t i = 0; i < kPos.size(); ++i)
    s += num(kPos[i].x) + " " + num(kPos[i].y) + " " + num(kPos[i].z) + " 255 " + (i % 2 ? "2 7 8" : "0") + " " +
         num(kRad[i]) + " " + num(kStr[i]) + " " + num(kVel[i].x) + " " + num(kVel[i].y) + " " + num(kVel[i].z) + "\n";
  s += "3 0 1 2\n3 1 2 3\n";
  return s;
}

// PLY binary: an element with a list before the vertices (must be skipped), double
// coordinates, a radius; faces after. Little- or big-endian.
std::string ply_binary(bool big)
{
  std::string s = std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
                  " 1.0\nelement material 2\nproperty list uchar short tags\nproperty double shine\n"
                  "element vertex 4\nproperty double x\nproperty double y\nproperty double z\nproperty short pad\n"
                  "property float radius\nelement face 1\nproperty list uchar uint vertex_indices\nend_header\n";
  for (int m = 0; m < 2; ++m) {
    put<uint8_t>(s, uint8_t(m + 1), big);
    for (int k = 0; k <= m; ++k) put<int16_t>(s, int16_t(k), big);
    put<double>(s, 0.5, big);
  }
  for (size_t i = 0; i < kPos.size(); ++i) {
    put(s, kPos[i].x, big), put(s, kPos[i].y, big), put(s, kPos[i].z, big);
    put<int16_t>(s, -1, big);
    put<float>(s, float(kRad[i]), big);
  }
  put<uint8_t>(s, 3, big);
  for (uint32_t k : {0u, 1u, 2u}) put(s, k, big);
  return s;
}

std::string xyz()
{
  std::string s;
  for (auto p : kPos) le<float>(s, float(p.x)), le<float>(s, float(p.y)), le<float>(s, float(p.z));
  return s;
}

// Reordered, mixed-case columns, an unknown column, a comment, CRLF line ends.
std::string csv()
{
  std::string s = "id, Z ,x,y,radius,strength,vx,vy,vz\r\n# a comment\r\n";
  for (size_t i = 0; i < kPos.size(); ++i)
    s += std::to_string(i) + "," + num(kPos[i].z) + "," + num(kPos[i].x) + "," + num(kPos[i].y) + "," + num(kRad[i]) +
         "," + num(kStr[i]) + "," + num(kVel[i].x) + "," + num(kVel[i].y) + "," + num(kVel[i].z) + "\r\n";
  return s;
}

// ---- round trips -------------------------------------------------------------------------

TEST(ParticleReader, VtkAsciiRoundTrip)
{
  expect_known(read_particles(write(test_dir(), "known.vtk", vtk_ascii())), true, true, true);
}

TEST(ParticleReader, VtkBinaryRoundTrip)
{
  fs::path d = test_dir();
  expect_known(read_particles(write(d, "known.vtk", vtk_binary())), true, true, true);
  expect_known(read_particles(write(d, "known_v5.VTK", vtk_binary_v5())), false, false, false);
}

TEST(ParticleReader, BgeoRoundTrip)
{
  fs::path d = test_dir();
  expect_known(read_particles(write(d, "known.bgeo", gzip(bgeo(true)))), true, true, true);
  expect_known(read_particles(write(d, "plain.bgeo", bgeo(false))), false, false, false);
  expect_known(read_particles(write(d, "two_members.bgeo.gz", gzip(bgeo(true).substr(0, 50)) + gzip(bgeo(true).substr(50)))),
               true, true, true);
}

TEST(ParticleReader, PlyRoundTrip)
{
  fs::path d = test_dir();
  expect_known(read_particles(write(d, "ascii.ply", ply_ascii())), true, true, true);
  expect_known(read_particles(write(d, "le.ply", ply_binary(false))), true, false, false);
  expect_known(read_particles(write(d, "be.ply", ply_binary(true))), true, false, false);
}

TEST(ParticleReader, XyzRoundTrip)
{
  expect_known(read_particles(write(test_dir(), "known.xyz", xyz())), false, false, false);
}

TEST(ParticleReader, CsvRoundTrip)
{
  fs::path d = test_dir();
  expect_known(read_particles(write(d, "known.csv", csv())), true, true, true);
  ParticleSet p = read_particles(write(d, "positions.csv", "x,y,z\n1,2,3\n\n-4,5e-1,+6\n"));
  ASSERT_EQ(p.positions.size(), 2u);
  EXPECT_EQ(p.positions[1], glm::dvec3(-4, 0.5, 6));
  EXPECT_TRUE(p.radius.empty());
}

// Every binary value type, in every byte order the format allows, reads back exactly: random
// bit patterns (floats: finite ones, subnormals and -0 among them), a few thousand values.
template <typename T>
void round_trip_type(const fs::path& d, const char* vtk_name, const char* ply_name)
{
  const std::vector<T> v = random_values<T>(3 * 1500, sizeof(T) * 31 + std::is_signed_v<T>);
  std::string vtk = std::string("# vtk DataFile Version 3.0\ntypes\nBINARY\nDATASET POLYDATA\nPOINTS ") +
                    std::to_string(v.size() / 3) + " " + vtk_name + "\n";
  for (T x : v) be<T>(vtk, x);
  expect_exact(read_particles(write(d, std::string("types_") + vtk_name + ".vtk", vtk + "\n")), v, vtk_name);
  for (bool big : {false, true}) {
    std::string ply = std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
                      " 1.0\nelement vertex " + std::to_string(v.size() / 3) + "\nproperty " + ply_name + " x\nproperty " +
                      ply_name + " y\nproperty " + ply_name + " z\nend_header\n";
    for (T x : v) put<T>(ply, x, big);
    std::string name = std::string("types_") + ply_name + (big ? "_be" : "_le") + ".ply";
    expect_exact(read_particles(write(d, name, ply)), v, name);
  }
}

TEST(ParticleReader, EveryBinaryTypeRoundTripsExactly)
{
  fs::path d = test_dir();
  round_trip_type<int8_t>(d, "char", "char");
  round_trip_type<uint8_t>(d, "unsigned_char", "uchar");
  round_trip_type<int16_t>(d, "short", "short");
  round_trip_type<uint16_t>(d, "unsigned_short", "ushort");
  round_trip_type<int32_t>(d, "int", "int");
  round_trip_type<uint32_t>(d, "unsigned_int", "uint");
  round_trip_type<float>(d, "float", "float");
  round_trip_type<double>(d, "double", "double");
  // VTK's 64-bit integers (PLY has none); their doubles round as static_cast does.
  const std::vector<int64_t> i64 = random_values<int64_t>(300, 5);
  const std::vector<uint64_t> u64 = random_values<uint64_t>(300, 6);
  for (const auto& [name, body] : {std::pair{"long", [&] { std::string s; for (int64_t x : i64) be(s, x); return s; }()},
                                   std::pair{"unsigned_long", [&] { std::string s; for (uint64_t x : u64) be(s, x); return s; }()}}) {
    std::string vtk = std::string("# vtk DataFile Version 3.0\nt\nBINARY\nDATASET POLYDATA\nPOINTS 100 ") + name + "\n" + body + "\n";
    ParticleSet p = read_particles(write(d, std::string("types_") + name + ".vtk", vtk));
    if (std::string(name) == "long") expect_exact(p, i64, name);
    else expect_exact(p, u64, name);
  }
  // Radius, strength and velocity arrays decode through the same loops.
  std::string vtk = "# vtk DataFile Version 3.0\nt\nBINARY\nDATASET POLYDATA\nPOINTS 2 float\n";
  for (float x : {1.f, 2.f, 3.f, 4.f, 5.f, 6.f}) be(vtk, x);
  vtk += "\nPOINT_DATA 2\nSCALARS radius double 1\nLOOKUP_TABLE default\n";
  be(vtk, 0.1), be(vtk, 1e-300);
  vtk += "\nSCALARS strength short 1\nLOOKUP_TABLE default\n";
  be<int16_t>(vtk, -7), be<int16_t>(vtk, 32767);
  vtk += "\nVECTORS velocity unsigned_char\n";
  for (uint8_t x : {1, 2, 3, 253, 254, 255}) be(vtk, x);
  ParticleSet p = read_particles(write(d, "attributes.vtk", vtk + "\n"));
  ASSERT_EQ(p.radius.size(), 2u);
  EXPECT_EQ(p.radius[0], 0.1);
  EXPECT_EQ(p.radius[1], 1e-300);
  EXPECT_EQ(p.strength, (std::vector<double>{-7, 32767}));
  ASSERT_EQ(p.velocity.size(), 2u);
  EXPECT_EQ(p.velocity[1], glm::dvec3(253, 254, 255));
  EXPECT_EQ(p.positions[1], glm::dvec3(4, 5, 6));
}

// The PLY layer on its own, as a mesh reader will use it: elements, properties, face lists.
TEST(ParticleReader, PlyFileGivesElementsAndFaceLists)
{
  for (bool big : {false, true}) {
    std::string data = ply_binary(big);
    ply::Header h = ply::parse_header(data, "mesh.ply");
    ASSERT_EQ(h.elements.size(), 3u);
    EXPECT_EQ(h.format, big ? ply::Format::BinaryBigEndian : ply::Format::BinaryLittleEndian);
    EXPECT_EQ(h.elements[1].name, "vertex");
    EXPECT_EQ(h.elements[1].count, 4u);
    EXPECT_EQ(h.elements[1].find("radius"), 4);
    ASSERT_EQ(h.find("face"), 2);
    EXPECT_TRUE(h.elements[2].properties[0].is_list());
    ply::BodyReader body(data, h, "mesh.ply");
    body.skip_rows(h.elements[0], h.elements[0].count);
    body.skip_rows(h.elements[1], h.elements[1].count);
    double scalar[1];
    std::vector<std::vector<double>> lists;
    body.read_row(h.elements[2], scalar, &lists);
    EXPECT_EQ(lists[0], (std::vector<double>{0, 1, 2}));
  }
}

// ---- malformed inputs --------------------------------------------------------------------

const std::string kVtkHead = "# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\n";
const std::string kVtkBinHead = "# vtk DataFile Version 3.0\nt\nBINARY\nDATASET POLYDATA\nPOINTS 4 float\n";
const std::string kPlyHead = "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n";

std::string with_byte(std::string s, size_t at, char c)
{
  s[at] = c;
  return s;
}

std::string bgeo_nan()
{
  std::string s = bgeo(false);
  std::string nan;
  be<float>(nan, std::numeric_limits<float>::quiet_NaN());
  return s.replace(41 + 16 + 4, 4, nan);  // particle 1, y
}

std::string xyz_inf()
{
  std::string s = xyz();
  std::string inf;
  le<float>(inf, std::numeric_limits<float>::infinity());
  return s.replace(12 + 8, 4, inf);  // particle 1, z
}

std::string ply_huge()
{
  return "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000\nproperty float x\nproperty float y\n"
         "property float z\nend_header\n" + std::string(1000, '\0');
}

// One test for all (each test is a process under ctest, and a process costs more than these checks).
TEST(ParticleReader, MalformedFilesNameFilePlaceAndCause)
{
  const std::vector<BadFile> bad_files = {
      BadFile{"EmptyVtk", "empty.vtk", "", {"empty file"}},
      BadFile{"EmptyXyz", "empty.xyz", "", {"empty file"}},
      BadFile{"UnknownFormat", "points.obj", "v 1 2 3\n", {"unknown particle format '.obj'"}},
      BadFile{"VtkGarbage", "garbage.vtk", "\x89PNG\r\n\x1a\n\x00\x01garbage", {"line 1", "not a VTK legacy file"}},
      BadFile{"VtkTruncatedBinary", "short.vtk", kVtkBinHead + std::string(20, '\x01'),
              {"byte offset " + std::to_string(kVtkBinHead.size()), "need 48 bytes but only 20 bytes are left"}},
      BadFile{"VtkHugeCount", "huge.vtk", kVtkHead + "POINTS 1000000000 float\n" + std::string(1000, '1'),
              {"line 5", "3000000000 values cannot fit", "wrong count or truncated"}},
      BadFile{"VtkNaNPosition", "nan.vtk", kVtkHead + "POINTS 2 float\n0 0 0\n1 nan 2\n",
              {"line 7", "particle 1", "not finite"}},
      BadFile{"VtkNegativeRadius", "negative.vtk",
                kVtkHead + "POINTS 2 float\n0 0 0 1 1 1\nPOINT_DATA 2\nSCALARS radius float 1\nLOOKUP_TABLE default\n0.5\n-1\n",
              {"line 11", "particle 1", "radius -1", "must be finite and > 0"}},
      BadFile{"VtkPointDataCount", "mismatch.vtk", kVtkHead + "POINTS 2 float\n0 0 0 1 1 1\nPOINT_DATA 3\n",
              {"line 7", "POINT_DATA 3 does not match POINTS 2"}},
      BadFile{"VtkUnsupportedDataset", "grid.vtk", "# vtk DataFile Version 3.0\nt\nASCII\nDATASET STRUCTURED_POINTS\n",
              {"line 4", "STRUCTURED_POINTS", "not supported"}},
      BadFile{"VtkNotANumber", "token.vtk", kVtkHead + "POINTS 2 float\n0 0 0\n1 abc 2\n", {"line 7", "'abc' is not a number"}},
      BadFile{"VtkRadiusComponents", "components.vtk",
                kVtkHead + "POINTS 1 float\n0 0 0\nPOINT_DATA 1\nSCALARS radius float 3\n1 2 3\n",
              {"line 8", "has 3 components, expected 1"}},
      BadFile{"VtkUnknownKeyword", "keyword.vtk", kVtkHead + "POINTS 1 float\n0 0 0\nBANANAS 3\n",
              {"line 7", "unknown keyword 'BANANAS'"}},
      BadFile{"BgeoGarbage", "garbage.bgeo", "hello, world", {"byte offset 0", "not a BGEO file"}},
      BadFile{"BgeoTruncatedGzip", "cut.bgeo", gzip(bgeo(true)).substr(0, 40), {"truncated gzip data"}},
      BadFile{"BgeoCorruptGzip", "corrupt.bgeo", with_byte(with_byte(gzip(bgeo(true)), 12, '\xff'), 13, '\xff'),
              {"corrupt gzip data"}},
      BadFile{"BgeoHugeCountGzip", "huge.bgeo", gzip(bgeo(true, 5, 1000000000)),
              {"(decompressed)", "claims 1000000000 points", "more than a gzip file"}},
      BadFile{"BgeoHugeCountRaw", "huge_raw.bgeo", bgeo(false, 5, 2000000000),
              {"byte offset 9", "claims 2000000000 points", "wrong count or truncated"}},
      BadFile{"BgeoTruncatedRaw", "short_raw.bgeo", bgeo(false).substr(0, 60), {"claims 4 points", "file has only 60 bytes"}},
      BadFile{"BgeoVersion", "v4.bgeo", bgeo(false, 4), {"byte offset 5", "unsupported BGEO version 4"}},
      BadFile{"BgeoNaN", "nan.bgeo", bgeo_nan(), {"byte offset 57", "particle 1", "not finite"}},
      BadFile{"PlyBadMagic", "magic.ply", "plx\nformat ascii 1.0\n", {"line 1", "not a PLY file"}},
      BadFile{"PlyNoEndHeader", "open.ply", kPlyHead, {"no 'end_header'"}},
      BadFile{"PlyHugeCount", "huge.ply", ply_huge(), {"line 3", "claims 1000000000 rows", "only 1000 bytes follow"}},
      BadFile{"PlyTruncatedAscii", "short.ply", kPlyHead + "end_header\n1.000000 2.000000 3.000000\n",
              {"line 9", "truncated", "fewer rows"}},
      BadFile{"PlyShortRow", "row.ply", kPlyHead + "end_header\n1.5 2.5 3.5\n4.5 5.5\n", {"line 9", "too few"}},
      BadFile{"PlyMissingZ", "noz.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n1 2\n",
              {"line 3", "no 'z' property"}},
      BadFile{"PlyZeroRadius", "zero.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                "property float z\nproperty float radius\nend_header\n1 2 3 0\n",
              {"line 9", "radius 0", "must be finite and > 0"}},
      BadFile{"PlyTruncatedBinaryList", "list.ply", "ply\nformat binary_little_endian 1.0\nelement face 1\n"
                "property list uchar int vertex_indices\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\n"
                "end_header\n" + std::string("\xc8\x01\x00\x00\x00", 5),
              {"byte offset", "truncated", "element 'face'"}},
      BadFile{"XyzNotMultipleOf12", "odd.xyz", xyz() + "\x01", {"49 bytes", "not a multiple of 12"}},
      BadFile{"XyzInf", "inf.xyz", xyz_inf(), {"byte offset 12", "particle 1", "not finite"}},
      BadFile{"CsvMissingColumn", "noz.csv", "x,y\n1,2\n", {"line 1", "no 'z' column"}},
      BadFile{"CsvNotANumber", "token.csv", "x,y,z\n1,2,3\n1,2,abc\n", {"line 3", "column 'z'", "'abc' is not a number"}},
      BadFile{"CsvFieldCount", "fields.csv", "x,y,z\n1,2\n", {"line 2", "2 fields, but the header has 3"}},
      BadFile{"CsvNegativeRadius", "radius.csv", "x,y,z,radius\n1,2,3,-0.5\n", {"line 2", "radius -0.5"}},
      BadFile{"CsvBinaryGarbage", "garbage.csv", std::string("\x00\x01\x02\xff\xfe,\x03\n\x04", 9), {"line 1", "no 'x' column"}}};
  EXPECT_GE(bad_files.size(), 15u);
  expect_errors(bad_files, test_dir());
}

TEST(ParticleReader, MissingFileAndFolder)
{
  fs::path d = test_dir();
  try {
    read_particles((d / "none.vtk").string());
    ADD_FAILURE() << "no error for a missing file";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find((d / "none.vtk").string() + ": cannot open the particle file (no such file)"),
              std::string::npos)
        << e.what();
  }
  fs::create_directories(d / "folder.vtk");
  try {
    read_particles((d / "folder.vtk").string());
    ADD_FAILURE() << "no error for a folder";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("is a folder"), std::string::npos) << e.what();
  }
}

// Headers claiming a billion points in a small file fail at once, before any allocation
// (an allocation of tens of GB would take seconds or throw std::bad_alloc, not bc::Error).
TEST(ParticleReader, HugeCountsFailFastWithoutAllocating)
{
  const std::vector<std::pair<std::string, std::string>> files = {
      {"huge.vtk", kVtkBinHead.substr(0, kVtkBinHead.size() - 15) + "POINTS 1000000000 double\n" + std::string(1000, '\0')},
      {"huge.ply", ply_huge()},
      {"huge.bgeo", gzip(bgeo(true, 5, 2000000000))},
      {"huge_raw.bgeo", bgeo(true, 5, 2000000000)}};
  for (const auto& [name, bytes] : files) {
    auto t0 = std::chrono::steady_clock::now();
    EXPECT_THROW(parse_particles(bytes, name), Error) << name;
    double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_LT(s, 0.5) << name << " took " << s << " s";
  }
}

// Truncated and corrupted copies of every valid file: each either reads or fails with
// bc::Error; nothing crashes, hangs or throws anything else.
TEST(ParticleReader, DamagedFilesNeverCrash)
{
  const std::vector<std::pair<std::string, std::string>> files = {
      {"a.vtk", vtk_ascii()}, {"b.vtk", vtk_binary()}, {"c.vtk", vtk_binary_v5()}, {"d.bgeo", gzip(bgeo(true))},
      {"e.bgeo", bgeo(true)}, {"f.ply", ply_ascii()},  {"g.ply", ply_binary(false)}, {"h.ply", ply_binary(true)},
      {"i.xyz", xyz()},       {"j.csv", csv()}};
  auto [errors, reads] = damage(files);
  EXPECT_GT(errors, 1000u);
  EXPECT_GT(reads, 10u);  // damage in ignored bytes still reads
}

// ---- the shared SPH frames ---------------------------------------------------------------

const fs::path kShared = fs::path(BLOBCAST_SOURCE_DIR) / ".." / "shared" / "data" / "particles";

// Skips without the shared frames, except where the run promised them: .ci/run sets
// BLOBCAST_REQUIRE_SHARED_DATA=1 when ../shared/data/particles is there, and then a missing
// folder is a failure, not a skip that passes for a green run.
#define REQUIRE_SHARED_FRAMES()                                                                          \
  if (!fs::is_directory(kShared)) {                                                                      \
    const char* required = std::getenv("BLOBCAST_REQUIRE_SHARED_DATA");                                  \
    if (required && std::string(required) == "1")                                                        \
      FAIL() << "BLOBCAST_REQUIRE_SHARED_DATA=1 but the shared frames are missing: no folder " << kShared; \
    GTEST_SKIP() << "the shared data is missing: no folder " << kShared;                                 \
  }

TEST(ParticleFrames, SharedFramesHaveTheReadmeCounts)
{
  REQUIRE_SHARED_FRAMES();
  // The counts of README.md. bunny_frame_14: README and file name say 7705, but the file's
  // POINTS header, CELLS, POINT_DATA and its 7706 * 12 bytes of point data all say 7706.
  const std::vector<std::pair<std::string, size_t>> frames = {
      {"bunny_frame_14_7705_particles.vtk", 7706},          {"double_dam_break_frame_01_4732_particles.vtk", 4732},
      {"double_dam_break_frame_26_4732_particles.vtk", 4732}, {"hilbert2_7954_particles.vtk", 7954},
      {"cube_2366_particles.vtk", 2366},                     {"free_particles_1000_particles.vtk", 1000},
      {"dam_break_frame_9_6859_particles.bgeo", 6859},       {"dam_break_frame_23_24389_particles.bgeo", 24389}};
  for (const auto& [file, count] : frames) {
    auto t0 = std::chrono::steady_clock::now();
    ParticleSet p = read_particles((kShared / file).string());
    double ms = 1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cout << "  " << file << ": " << p.positions.size() << " particles in " << ms << " ms" << (p.velocity.empty() ? "" : ", velocity")
              << "\n";
    EXPECT_EQ(p.positions.size(), count) << file;
    EXPECT_TRUE(p.velocity.empty() || p.velocity.size() == count) << file;
  }
}

// The dam-break frames: a block of fluid on the floor (y >= 0) inside the tank, at SPH spacing.
TEST(ParticleFrames, SharedBgeoPositionsArePlausible)
{
  REQUIRE_SHARED_FRAMES();
  for (const auto& [file, count] : {std::pair<std::string, size_t>{"dam_break_frame_9_6859_particles.bgeo", 6859},
                                    {"dam_break_frame_23_24389_particles.bgeo", 24389}}) {
    ParticleSet p = read_particles((kShared / file).string());
    ASSERT_EQ(p.positions.size(), count) << file;
    glm::dvec3 lo(1e30), hi(-1e30);
    for (const glm::dvec3& x : p.positions) lo = glm::min(lo, x), hi = glm::max(hi, x);
    EXPECT_GE(lo.y, 0.0) << file;
    EXPECT_LT(lo.y, 0.1) << file << ": the fluid rests on the floor";
    for (int a = 0; a < 3; ++a) {
      EXPECT_GT(lo[a], -2.5) << file;
      EXPECT_LT(hi[a], 4.5) << file;
      EXPECT_GT(hi[a] - lo[a], 0.5) << file << ": a block, not a point";
    }
    glm::dvec3 e = hi - lo;
    double spacing = std::cbrt(e.x * e.y * e.z / count);  // particle radius 0.025: spacing ~0.05
    EXPECT_GT(spacing, 0.03) << file;
    EXPECT_LT(spacing, 0.15) << file;
  }
  ParticleSet p9 = read_particles((kShared / "dam_break_frame_9_6859_particles.bgeo").string());
  ASSERT_EQ(p9.velocity.size(), 6859u);
  for (const glm::dvec3& v : p9.velocity) ASSERT_LT(glm::length(v), 50.0);
}

// ---- scenes with nodes_file, the framing camera, the command line ----------------------------

// A 3 x 3 x 3 lattice of particles, spacing 0.5, around (1, 2, 3).
std::string lattice_csv(bool with_radius)
{
  std::string s = with_radius ? "x,y,z,radius\n" : "x,y,z\n";
  for (int i = 0; i < 27; ++i)
    s += num(1 + 0.5 * (i % 3 - 1)) + "," + num(2 + 0.5 * (i / 3 % 3 - 1)) + "," + num(3 + 0.5 * (i / 9 - 1)) +
         (with_radius ? ",0.7\n" : "\n");
  return s;
}

TEST(ParticleScene, NodesFileAppendsParticlesAfterNodes)
{
  fs::path d = test_dir();
  write(d, "lattice.csv", lattice_csv(false));
  std::string scene = write(d, "scene.json", R"({"camera": {"position": [0, 0, 9], "look_at": [0, 0, 0]},
    "nodes": [[0, 0, 0, 1]], "nodes_file": {"path": "lattice.csv", "radius": 0.6, "strength": 0.8}})");
  Scene s = load_scene(scene);
  ASSERT_EQ(s.nodes.size(), 28u);
  EXPECT_EQ(s.nodes[0].radius, 1.0);
  EXPECT_EQ(s.nodes[1].centre, glm::dvec3(0.5, 1.5, 2.5));
  EXPECT_EQ(s.nodes[27].centre, glm::dvec3(1.5, 2.5, 3.5));
  EXPECT_DOUBLE_EQ(s.nodes[5].radius, 0.6);
  EXPECT_DOUBLE_EQ(s.nodes[5].strength, 0.8);
  EXPECT_EQ(s.camera.position, glm::dvec3(0, 0, 9));  // the scene's camera is kept

  // The file's own radius wins over the key.
  write(d, "own.csv", lattice_csv(true));
  Scene t = parse_scene(R"({"nodes_file": {"path": "own.csv", "radius": 0.2}})", (d / "t.json").string());
  ASSERT_EQ(t.nodes.size(), 27u);
  EXPECT_DOUBLE_EQ(t.nodes[3].radius, 0.7);
  EXPECT_DOUBLE_EQ(t.nodes[3].strength, 1.0);
}

std::string scene_error(const std::string& text, const fs::path& file)
{
  try {
    parse_scene(text, file.string());
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "parsed without error:\n" << text;
  return {};
}

TEST(ParticleScene, NodesFileErrorsNameSceneKeyAndFile)
{
  fs::path d = test_dir();
  write(d, "lattice.csv", lattice_csv(false));
  write(d, "broken.xyz", "12345");
  fs::path scene = d / "scene.json";
  std::string msg = scene_error(R"({"nodes_file": {"path": "lattice.csv"}})", scene);
  EXPECT_NE(msg.find(scene.string() + ": nodes_file.radius: missing"), std::string::npos) << msg;
  EXPECT_NE(msg.find("lattice.csv has no per-particle radius"), std::string::npos) << msg;
  msg = scene_error(R"({"nodes_file": {"path": "broken.xyz", "radius": 1}})", scene);
  EXPECT_NE(msg.find(scene.string() + ": nodes_file: "), std::string::npos) << msg;
  EXPECT_NE(msg.find((d / "broken.xyz").string() + ": "), std::string::npos) << msg;
  EXPECT_NE(msg.find("not a multiple of 12"), std::string::npos) << msg;
  msg = scene_error(R"({"nodes_file": {"path": "none.vtk", "radius": 1}})", scene);
  EXPECT_NE(msg.find((d / "none.vtk").string() + ": cannot open"), std::string::npos) << msg;
  msg = scene_error(R"({"nodes_file": {"radius": 1}})", scene);
  EXPECT_NE(msg.find("nodes_file.path: missing"), std::string::npos) << msg;
  msg = scene_error(R"({"nodes_file": {"path": "lattice.csv", "radius": -1}})", scene);
  EXPECT_NE(msg.find("nodes_file.radius: -1 must be > 0"), std::string::npos) << msg;
  msg = scene_error(R"({"nodes_file": {"path": "lattice.csv", "radius": 1, "scale": 2}})", scene);
  EXPECT_NE(msg.find("nodes_file.scale: unknown key"), std::string::npos) << msg;
  msg = scene_error(R"({"nodes": []})", scene);  // without nodes_file a camera is still required
  EXPECT_NE(msg.find("camera: missing"), std::string::npos) << msg;
  write(d, "none.csv", "x,y,z\n");
  msg = scene_error(R"({"nodes_file": {"path": "none.csv", "radius": 1}})", scene);
  EXPECT_NE(msg.find("camera: missing, and there are no nodes to frame"), std::string::npos) << msg;
}

// The framing camera sees every node sphere inside its vertical field of view.
TEST(ParticleScene, FramingCameraHoldsAllNodes)
{
  std::vector<SceneNode> nodes = {{{-1, 0, 0}, 1, 1}, {{1, 0, 0}, 1, 1}, {{0, 10, 0}, 0.5, 1}, {{0, 0, -3}, 0.25, 1}};
  Camera c = frame_nodes(nodes);
  EXPECT_EQ(c.up, glm::dvec3(0, 1, 0));
  EXPECT_EQ(c.fov_y, 40);
  glm::dvec3 f = glm::normalize(c.look_at - c.position);
  EXPECT_NEAR(glm::dot(-f, framing_direction()), 1.0, 1e-12);
  EXPECT_GT(framing_direction().x, 0.3);  // a 3/4 view: from the side, above and in front
  EXPECT_GT(framing_direction().y, 0.3);
  EXPECT_GT(framing_direction().z, 0.3);
  double half = 20 * M_PI / 180, tightest = 0;
  for (const SceneNode& n : nodes) {
    glm::dvec3 v = n.centre - c.position;
    double angle = std::acos(glm::dot(glm::normalize(v), f)) + std::asin(n.radius / glm::length(v));
    EXPECT_LT(angle, half) << "node at " << n.centre.x << ", " << n.centre.y << ", " << n.centre.z;
    tightest = std::max(tightest, angle);
  }
  EXPECT_GT(tightest, 0.6 * half);  // and it is not framed from far away
  EXPECT_THROW(frame_nodes({}), Error);
}

TEST(ParticleScene, NodesFileWithoutCameraRendersOnTheDevice)
{
  fs::path d = test_dir();
  write(d, "lattice.ply", [] {
    std::string s = "ply\nformat binary_little_endian 1.0\nelement vertex 27\nproperty float x\nproperty float y\n"
                    "property float z\nend_header\n";
    for (int i = 0; i < 27; ++i)
      le<float>(s, 1 + 0.5f * (i % 3 - 1)), le<float>(s, 2 + 0.5f * (i / 3 % 3 - 1)), le<float>(s, 3 + 0.5f * (i / 9 - 1));
    return s;
  }());
  Scene s = load_scene(write(d, "scene.json", R"({"field": {"kernel": "cubic", "threshold": 0.5},
    "nodes_file": {"path": "lattice.ply", "radius": 0.6}})"));
  ASSERT_EQ(s.nodes.size(), 27u);
  EXPECT_NEAR(glm::distance(s.camera.look_at, glm::dvec3(1, 2, 3)), 0, 1e-9);
  s.camera.width = s.camera.height = 41;
  validate_scene(s);
  RenderedImage img = render_device(s);
  size_t hits = 0;
  for (const PixelResult& p : img.pixels) hits += is_hit(p);
  EXPECT_GT(hits, 100u);
  EXPECT_TRUE(is_hit(img.pixels[20 * 41 + 20])) << "the centre pixel sees the lattice";
  EXPECT_FALSE(is_hit(img.pixels[0])) << "a corner pixel sees the background";
  EXPECT_LT(hits, 41u * 41u);
}

using CliResult = CliRun;

CliResult run_blobcast(const fs::path& dir, const std::string& args) { return run_blobcast_logged(args, dir / "blobcast.log"); }

TEST(ParticleCli, RenderParticlesWithoutAScene)
{
  fs::path d = test_dir();
  std::string file = write(d, "lattice.csv", lattice_csv(true));
  CliResult r = run_blobcast(d, "render --particles " + file + " --reference --width 40 --height 30 -o " + (d / "p.exr").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("read 27 particles"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("cubic/sum, T = 0.5"), std::string::npos) << r.output;
  RenderedImage img = read_exr((d / "p.exr").string());
  ASSERT_EQ(img.width, 40);
  size_t hits = 0;
  for (const PixelResult& p : img.pixels) hits += p.rgba.w == 1.0f;
  EXPECT_GT(hits, 50u);
}

TEST(ParticleCli, ClearErrors)
{
  fs::path d = test_dir();
  std::string file = write(d, "lattice.csv", lattice_csv(false));
  std::string out = " -o " + (d / "p.png").string();
  CliResult r = run_blobcast(d, "render --particles " + file + out);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("--radius: missing (" + file + " has no per-particle radius"), std::string::npos) << r.output;
  r = run_blobcast(d, "render " + std::string(BLOBCAST_SOURCE_DIR) + "/data/default.json --radius 1" + out);
  EXPECT_EQ(r.exit_code, 2) << r.output;  // a usage error
  EXPECT_NE(r.output.find("--radius and --strength need --particles"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "p.png"));
  r = run_blobcast(d, "render --help");
  EXPECT_NE(r.output.find("--particles FILE"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("kernel cubic, mode sum, threshold 0.5"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace bc::test
