#pragma once
// What the particle reader tests share (particle_reader_test.cpp,
// particle_formats_xml_npy_test.cpp): byte builders, the known particles every format's test
// file holds, a folder per test, and the loops that check bad and damaged files.
#include <gtest/gtest.h>
#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/error.h"
#include "io/particle_reader.h"

namespace bc::test {

namespace fs = std::filesystem;

// ---- building files in memory ------------------------------------------------------------

template <typename T>
inline void put(std::string& s, T v, bool big_endian)
{
  unsigned char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (big_endian != (std::endian::native == std::endian::big)) std::reverse(b, b + sizeof(T));
  s.append(reinterpret_cast<const char*>(b), sizeof(T));
}
template <typename T> inline void be(std::string& s, T v) { put<T>(s, v, true); }
template <typename T> inline void le(std::string& s, T v) { put<T>(s, v, false); }

inline std::string gzip(const std::string& data)
{
  z_stream zs{};
  EXPECT_EQ(deflateInit2(&zs, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY), Z_OK);
  std::string out(deflateBound(&zs, data.size()) + 64, '\0');
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  zs.avail_in = static_cast<uInt>(data.size());
  zs.next_out = reinterpret_cast<Bytef*>(out.data());
  zs.avail_out = static_cast<uInt>(out.size());
  EXPECT_EQ(deflate(&zs, Z_FINISH), Z_STREAM_END);
  out.resize(zs.total_out);
  deflateEnd(&zs);
  return out;
}

// Known particles, all exactly representable in float.
inline const std::vector<glm::dvec3> kPos = {{0.5, -1.25, 2}, {1e-3f, 3.5, -7}, {-2.75, 0, 0.125}, {100.5, -0.0625, 9}};
inline const std::vector<double> kRad = {0.5, 0.25, 1.5, 2};
inline const std::vector<double> kStr = {1, -0.5, 2.25, 0.75};
inline const std::vector<glm::dvec3> kVel = {{1, 2, 3}, {-1, 0.5, 0}, {0, 0, -9.75}, {4, -4, 0.25}};

inline std::string num(double v)
{
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

inline void expect_known(const ParticleSet& p, bool radius, bool strength, bool velocity)
{
  ASSERT_EQ(p.positions.size(), kPos.size()) << p.source;
  for (size_t i = 0; i < kPos.size(); ++i) {
    EXPECT_DOUBLE_EQ(p.positions[i].x, kPos[i].x) << p.source << " particle " << i;
    EXPECT_DOUBLE_EQ(p.positions[i].y, kPos[i].y) << p.source << " particle " << i;
    EXPECT_DOUBLE_EQ(p.positions[i].z, kPos[i].z) << p.source << " particle " << i;
  }
  ASSERT_EQ(p.radius.size(), radius ? kPos.size() : 0u) << p.source;
  ASSERT_EQ(p.strength.size(), strength ? kPos.size() : 0u) << p.source;
  ASSERT_EQ(p.velocity.size(), velocity ? kPos.size() : 0u) << p.source;
  for (size_t i = 0; i < p.radius.size(); ++i) EXPECT_DOUBLE_EQ(p.radius[i], kRad[i]) << p.source << " radius " << i;
  for (size_t i = 0; i < p.strength.size(); ++i) EXPECT_DOUBLE_EQ(p.strength[i], kStr[i]) << p.source << " strength " << i;
  for (size_t i = 0; i < p.velocity.size(); ++i) EXPECT_EQ(p.velocity[i], kVel[i]) << p.source << " velocity " << i;
}

// A fresh folder for the running test (tests run in parallel processes).
inline fs::path test_dir()
{
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = std::string(info->test_suite_name()) + "_" + info->name();
  for (char& c : name)
    if (c == '/') c = '_';
  fs::path d = fs::path(BLOBCAST_TEST_OUTPUT_DIR) / "particles" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

inline std::string write(const fs::path& dir, const std::string& name, const std::string& bytes)
{
  fs::path p = dir / name;
  std::ofstream(p, std::ios::binary) << bytes;
  return p.string();
}

template <typename T>
std::vector<T> random_values(size_t n, uint64_t seed)
{
  std::mt19937_64 rng(seed);
  std::vector<T> v;
  while (v.size() < n) {
    uint64_t bits = rng();
    if constexpr (std::is_floating_point_v<T>) {
      using U = std::conditional_t<sizeof(T) == 4, uint32_t, uint64_t>;
      T x = std::bit_cast<T>(static_cast<U>(v.size() % 7 == 0 ? bits & 0x800fffff : bits));  // some subnormals
      if (std::isfinite(x)) v.push_back(x);
    } else {
      v.push_back(static_cast<T>(bits));
    }
  }
  v[0] = std::numeric_limits<T>::lowest();
  v[1] = std::numeric_limits<T>::max();
  return v;
}

template <typename T>
void expect_exact(const ParticleSet& p, const std::vector<T>& v, const std::string& what)
{
  ASSERT_EQ(p.positions.size(), v.size() / 3) << what;
  for (size_t i = 0; i < p.positions.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      double want = static_cast<double>(v[3 * i + k]);
      ASSERT_EQ(std::memcmp(&p.positions[i][k], &want, sizeof want), 0)
          << what << ": particle " << i << "[" << k << "] = " << p.positions[i][k] << ", wrote " << want;
    }
}

// ---- bad and damaged files ------------------------------------------------------------------

struct BadFile {
  const char* name;
  std::string file;   // its name decides the format
  std::string bytes;
  std::vector<std::string> expected;  // substrings of the message
};

// Each file fails to read with a bc::Error whose message names the file and holds every expected part.
inline void expect_errors(const std::vector<BadFile>& bad_files, const fs::path& d)
{
  for (const BadFile& b : bad_files) {
    SCOPED_TRACE(b.name);
    std::string path = write(d, b.file, b.bytes);
    std::string msg;
    try {
      read_particles(path);
      ADD_FAILURE() << b.name << ": read without error: " << path;
    } catch (const Error& e) {
      msg = e.what();
    }
    EXPECT_NE(msg.find(path + ": "), std::string::npos) << msg;
    for (const std::string& s : b.expected) EXPECT_NE(msg.find(s), std::string::npos) << "'" << s << "' not in: " << msg;
  }
}

struct DamageCounts {
  size_t errors = 0, reads = 0;
};

// Truncated and corrupted copies of every file: each either reads or fails with bc::Error;
// nothing crashes, hangs or throws anything else.
inline DamageCounts damage(const std::vector<std::pair<std::string, std::string>>& files)
{
  std::mt19937 rng(12345);
  size_t errors = 0, reads = 0;
  auto attempt = [&](const std::string& bytes, const std::string& name) {
    try {
      ParticleSet p = parse_particles(bytes, name);
      ++reads;
      EXPECT_LE(p.positions.size(), 1000u) << name;
    } catch (const Error&) {
      ++errors;
    } catch (const std::exception& e) {
      ADD_FAILURE() << name << ": not a bc::Error: " << e.what();
    }
  };
  for (const auto& [name, bytes] : files) {
    for (size_t n = 0; n < bytes.size(); ++n) attempt(bytes.substr(0, n), name);
    for (int k = 0; k < 300; ++k) {
      std::string b = bytes;
      int flips = 1 + static_cast<int>(rng() % 4);
      for (int f = 0; f < flips; ++f) {
        size_t at = rng() % b.size();
        uint32_t r = rng();
        b[at] = static_cast<char>(r % 3 == 0 ? (r >> 8) & 0xff : r % 3 == 1 ? 0xff : '9');
      }
      attempt(b, name);
    }
  }
  return {errors, reads};
}

}  // namespace bc::test
