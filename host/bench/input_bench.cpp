#include "bench/input_bench.h"

#include <sys/resource.h>
#include <unistd.h>

#include <bit>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "bench/scale_bench.h"
#include "bench/split_mix.h"
#include "core/error.h"
#include "io/atomic_file.h"
#include "io/particle_reader.h"
#include "scene/scene.h"
#include "scene/scene_writer.h"

namespace bc {
namespace {

namespace fs = std::filesystem;

double seconds_since(std::chrono::steady_clock::time_point t0)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double process_cpu_seconds()
{
  rusage r{};
  getrusage(RUSAGE_SELF, &r);
  return r.ru_utime.tv_sec + r.ru_stime.tv_sec + 1e-6 * (r.ru_utime.tv_usec + r.ru_stime.tv_usec);
}

// Runs read() `repeats` times, keeping the fastest wall time and the least CPU time in `row`;
// check() gets each result, untimed (as is freeing it).
template <typename Read, typename Check>
void time_reads(int repeats, InputBenchRow& row, Read read, Check check)
{
  row.seconds = row.cpu_seconds = 1e30;
  for (int r = 0; r < repeats; ++r) {
    double cpu0 = process_cpu_seconds();
    auto t0 = std::chrono::steady_clock::now();
    auto result = read();
    row.seconds = std::min(row.seconds, seconds_since(t0));
    row.cpu_seconds = std::min(row.cpu_seconds, process_cpu_seconds() - cpu0);
    check(result);
  }
}

// The particles every particle file holds, in float32 as the files store them.
struct GeneratedParticles {
  std::vector<float> xyz, radius, velocity;  // 3, 1 and 3 per particle
};

GeneratedParticles generate_particles(size_t n)
{
  GeneratedParticles p;
  p.xyz.resize(3 * n);
  p.radius.resize(n);
  p.velocity.resize(3 * n);
  SplitMix rng{14};
  const double side = 0.55 * std::cbrt(static_cast<double>(n));  // bench scale's dense spacing
  for (size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) {
      p.xyz[3 * i + k] = static_cast<float>(side * rng.uniform());
      p.velocity[3 * i + k] = static_cast<float>(2 * rng.symmetric());
    }
    p.radius[i] = static_cast<float>(0.5 + 0.1 * rng.uniform());
  }
  return p;
}

void put_float(std::string& out, float v, bool big_endian)
{
  uint32_t bits = std::bit_cast<uint32_t>(v);
  if (big_endian != (std::endian::native == std::endian::big)) bits = __builtin_bswap32(bits);
  out.append(reinterpret_cast<const char*>(&bits), 4);
}

void put_int32_be(std::string& out, int32_t v)
{
  uint32_t bits = static_cast<uint32_t>(v);
  if (std::endian::native == std::endian::little) bits = __builtin_bswap32(bits);
  out.append(reinterpret_cast<const char*>(&bits), 4);
}

void put_floats(std::string& out, const std::vector<float>& v, bool big_endian)
{
  for (float x : v) put_float(out, x, big_endian);
}

// VTK legacy BINARY (big-endian) as SPlisHSPlasH writes frames: points, radius, velocity.
std::string vtk_file(const GeneratedParticles& p)
{
  const size_t n = p.radius.size();
  std::string s = "# vtk DataFile Version 4.1\nblobcast bench input\nBINARY\nDATASET UNSTRUCTURED_GRID\nPOINTS " +
                  std::to_string(n) + " float\n";
  s.reserve(s.size() + 28 * n + 200);
  put_floats(s, p.xyz, true);
  s += "\nPOINT_DATA " + std::to_string(n) + "\nSCALARS radius float 1\nLOOKUP_TABLE default\n";
  put_floats(s, p.radius, true);
  s += "\nVECTORS velocity float\n";
  put_floats(s, p.velocity, true);
  return s + "\n";
}

// Classic BGEO V5 (big-endian): x y z w, pscale, v per point.
std::string bgeo_file(const GeneratedParticles& p)
{
  const size_t n = p.radius.size();
  std::string s = "BgeoV";
  put_int32_be(s, 5);
  for (int32_t c : {static_cast<int32_t>(n), 0, 0, 0, 2, 0, 0, 0}) put_int32_be(s, c);
  auto attribute = [&](const char* name, int size, int type) {
    s += static_cast<char>(0);
    s += static_cast<char>(std::strlen(name));
    s += name;
    s += static_cast<char>(0);
    s += static_cast<char>(size);
    put_int32_be(s, type);
    for (int k = 0; k < size; ++k) put_int32_be(s, 0);  // defaults
  };
  attribute("pscale", 1, 0);
  attribute("v", 3, 5);
  s.reserve(s.size() + 32 * n + 2);
  for (size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) put_float(s, p.xyz[3 * i + k], true);
    put_float(s, 1.0f, true);
    put_float(s, p.radius[i], true);
    for (int k = 0; k < 3; ++k) put_float(s, p.velocity[3 * i + k], true);
  }
  return s + std::string("\x00\xff", 2);
}

// PLY binary_little_endian: x y z vx vy vz radius.
std::string ply_file(const GeneratedParticles& p)
{
  const size_t n = p.radius.size();
  std::string s = "ply\nformat binary_little_endian 1.0\ncomment blobcast bench input\nelement vertex " +
                  std::to_string(n) + "\n";
  for (const char* name : {"x", "y", "z", "vx", "vy", "vz", "radius"}) s += std::string("property float ") + name + "\n";
  s += "end_header\n";
  s.reserve(s.size() + 28 * n);
  for (size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) put_float(s, p.xyz[3 * i + k], false);
    for (int k = 0; k < 3; ++k) put_float(s, p.velocity[3 * i + k], false);
    put_float(s, p.radius[i], false);
  }
  return s;
}

// VTK XML UnstructuredGrid as ParaView saves it uncompressed: appended raw, little-endian,
// UInt64 headers; radius and velocity as point data, then the points.
std::string vtu_file(const GeneratedParticles& p)
{
  const size_t n = p.radius.size();
  uint64_t offset = 0;
  auto array = [&](const char* name, int components, size_t values) {
    std::string tag = std::string("        <DataArray type=\"Float32\" Name=\"") + name + "\" NumberOfComponents=\"" +
                      std::to_string(components) + "\" format=\"appended\" offset=\"" + std::to_string(offset) + "\"/>\n";
    offset += 8 + 4 * values;
    return tag;
  };
  std::string s = "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
                  "header_type=\"UInt64\">\n  <UnstructuredGrid>\n    <Piece NumberOfPoints=\"" + std::to_string(n) +
                  "\" NumberOfCells=\"0\">\n      <PointData>\n";
  s += array("radius", 1, n);  // one statement each: the offsets follow in this order
  s += array("velocity", 3, 3 * n);
  s += "      </PointData>\n      <Points>\n";
  s += array("Points", 3, 3 * n);
  s += "      </Points>\n    </Piece>\n  </UnstructuredGrid>\n  <AppendedData encoding=\"raw\">\n   _";
  s.reserve(s.size() + offset + 40);
  for (const std::vector<float>* v : {&p.radius, &p.velocity, &p.xyz}) {
    uint64_t bytes = 4 * v->size();
    for (int k = 0; k < 8; ++k) s += static_cast<char>(bytes >> (8 * k));  // the UInt64 header, little-endian
    put_floats(s, *v, false);
  }
  return s + "\n  </AppendedData>\n</VTKFile>\n";
}

// NumPy .npy, float32, shape (N, 4): x y z radius.
std::string npy_file(const GeneratedParticles& p)
{
  const size_t n = p.radius.size();
  std::string dict = "{'descr': '<f4', 'fortran_order': False, 'shape': (" + std::to_string(n) + ", 4), }";
  while ((10 + dict.size() + 1) % 64) dict += ' ';
  dict += '\n';
  std::string s = "\x93NUMPY\x01";
  s += '\0';
  s += static_cast<char>(dict.size() & 0xff);
  s += static_cast<char>(dict.size() >> 8);
  s += dict;
  s.reserve(s.size() + 16 * n);
  for (size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) put_float(s, p.xyz[3 * i + k], false);
    put_float(s, p.radius[i], false);
  }
  return s;
}

std::string xyz_file(const GeneratedParticles& p)
{
  std::string s;
  s.reserve(4 * p.xyz.size());
  put_floats(s, p.xyz, false);
  return s;
}

// The dense block with 6 significant digits and no strength, as a script would write it
// (~36 bytes a node).
std::string compact_scene(const Scene& s)
{
  const Camera& c = s.camera;
  char line[256];
  std::string out;
  out.reserve(40 * s.nodes.size() + 400);
  std::snprintf(line, sizeof line,
                "{\n  \"camera\": {\"position\": [%.17g, %.17g, %.17g], \"look_at\": [%.17g, %.17g, %.17g], ",
                c.position.x, c.position.y, c.position.z, c.look_at.x, c.look_at.y, c.look_at.z);
  out += line;
  std::snprintf(line, sizeof line, "\"fov_y\": %.17g, \"width\": %d, \"height\": %d},\n", c.fov_y, c.width, c.height);
  out += line;
  out += std::string("  \"field\": {\"kernel\": \"") + kernel_name(s.field.kernel) + "\", \"threshold\": " +
         std::to_string(s.field.threshold) + "},\n  \"nodes\": [\n";
  for (size_t i = 0; i < s.nodes.size(); ++i) {
    const SceneNode& n = s.nodes[i];
    std::snprintf(line, sizeof line, "    [%.6g, %.6g, %.6g, %.6g]%s\n", n.centre.x, n.centre.y, n.centre.z, n.radius,
                  i + 1 < s.nodes.size() ? "," : "");
    out += line;
  }
  return out + "  ]\n}\n";
}

struct GeneratedFile {
  std::string label, path;
  size_t items;
};

// Writes `contents` to dir/name, logging its size and how long it took to make.
GeneratedFile generate(const fs::path& dir, const std::string& name, const std::string& label, size_t items,
                       const std::string& contents, double make_seconds, bool log)
{
  std::string path = (dir / name).string();
  write_file_atomically(path, contents);
  if (log)
    std::printf("bench input: wrote %s (%.1f MB, %zu items) in %.2f s\n", path.c_str(), contents.size() / 1e6, items,
                make_seconds);
  return {label, path, items};
}

std::string read_bytes(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The particles read back must be those written (a fast wrong reader is no result).
void check_particles(const ParticleSet& got, const GeneratedParticles& want, bool has_attributes)
{
  const size_t n = want.radius.size();
  if (got.positions.size() != n) fail(got.source, ": read ", got.positions.size(), " particles, wrote ", n);
  for (size_t i : {size_t(0), n / 2, n - 1}) {
    if (n == 0) break;
    glm::dvec3 p(want.xyz[3 * i], want.xyz[3 * i + 1], want.xyz[3 * i + 2]);
    if (got.positions[i] != p) fail(got.source, ": particle ", i, ": position differs from the one written");
    if (has_attributes && (got.radius.at(i) != want.radius[i] || got.velocity.at(i).z != want.velocity[3 * i + 2]))
      fail(got.source, ": particle ", i, ": radius or velocity differs from the one written");
  }
}

}  // namespace

std::vector<InputBenchRow> run_input_bench(const InputBenchOptions& opt, bool log)
{
  const bool temporary = opt.dir.empty();
  fs::path dir = temporary ? fs::temp_directory_path() / ("blobcast-input-" + std::to_string(getpid())) : fs::path(opt.dir);
  fs::create_directories(dir);
  struct RemoveAfter {
    fs::path dir;
    bool on;
    ~RemoveAfter()
    {
      std::error_code ec;
      if (on) fs::remove_all(dir, ec);
    }
  } cleanup{dir, temporary};

  std::vector<InputBenchRow> rows;
  auto time_scene = [&](const GeneratedFile& f, const Scene* exact) {
    InputBenchRow row{f.label, f.items, fs::file_size(f.path)};
    time_reads(opt.repeats, row, [&] { return load_scene(f.path); }, [&](const Scene& s) {
      if (s.nodes.size() != f.items) fail(f.path, ": read ", s.nodes.size(), " nodes, wrote ", f.items);
      if (exact)
        for (size_t i = 0; i < s.nodes.size(); ++i)
          if (s.nodes[i].centre != exact->nodes[i].centre || s.nodes[i].radius != exact->nodes[i].radius ||
              s.nodes[i].strength != exact->nodes[i].strength)
            fail(f.path, ": nodes[", i, "] differs from the node written");
    });
    if (log) std::printf("bench input: %s: %.3f s\n", f.label.c_str(), row.seconds);
    rows.push_back(row);
  };

  if (opt.nodes > 0) {
    Scene block = scale_scene(ScaleLayout::Dense, opt.nodes, 384);
    auto t0 = std::chrono::steady_clock::now();
    std::string text = compact_scene(block);
    GeneratedFile compact = generate(dir, "scene_compact.json", "scene JSON, inline nodes, 6 digits, [x, y, z, R]",
                                     opt.nodes, text, seconds_since(t0), log);
    t0 = std::chrono::steady_clock::now();
    text = scene_to_json(block);
    GeneratedFile full = generate(dir, "scene_roundtrip.json", "scene JSON, inline nodes, scene_writer's 17 digits, [x, y, z, R, s]",
                                  opt.nodes, text, seconds_since(t0), log);
    text.clear();
    time_scene(compact, nullptr);
    time_scene(full, &block);
  }

  if (opt.particles > 0) {
    GeneratedParticles p = generate_particles(opt.particles);
    std::vector<std::pair<GeneratedFile, bool>> files;  // the file, whether it has radius and velocity
    auto add = [&](const char* name, const char* label, std::string (*make)(const GeneratedParticles&), bool attributes) {
      auto t0 = std::chrono::steady_clock::now();
      std::string contents = make(p);
      files.push_back({generate(dir, name, label, opt.particles, contents, seconds_since(t0), log), attributes});
    };
    add("particles.vtk", "VTK legacy BINARY, float32 points + radius + velocity", vtk_file, true);
    add("particles.bgeo", "BGEO V5, uncompressed, x y z w + pscale + v", bgeo_file, true);
    add("particles.ply", "PLY binary_little_endian, float32 x y z vx vy vz radius", ply_file, true);
    add("particles.xyz", "XYZ, raw float32 x y z", xyz_file, false);
    add("particles.vtu", "VTK XML .vtu, appended raw, float32 points + radius + velocity", vtu_file, true);
    add("particles.npy", "NumPy .npy, float32 (N, 4) x y z radius", npy_file, false);
    for (const auto& [f, attributes] : files) {
      InputBenchRow row{f.label, f.items, fs::file_size(f.path)};
      const std::string& path = f.path;
      const bool has_attributes = attributes;
      auto check = [&](const ParticleSet& got) { check_particles(got, p, has_attributes); };
      time_reads(opt.repeats, row, [&] { return read_particles(path); }, check);
      std::string bytes = read_bytes(path);
      InputBenchRow parse = row;
      time_reads(opt.repeats, parse, [&] { return parse_particles(bytes, path); }, check);
      row.parse_seconds = parse.seconds;
      if (log) std::printf("bench input: %s: %.3f s\n", f.label.c_str(), row.seconds);
      rows.push_back(row);
    }
  }
  return rows;
}

void print_input_bench_table(const std::vector<InputBenchRow>& rows)
{
  std::printf("| file | items | MB | read s | read MB/s | CPU s | MB per CPU s | parse only MB/s |\n"
              "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n");
  for (const InputBenchRow& r : rows) {
    std::printf("| %s | %zu | %.1f | %.3f | %.0f | %.3f | %.0f | ", r.file.c_str(), r.items, r.bytes / 1e6, r.seconds,
                r.mb_per_s(), r.cpu_seconds, r.mb_per_cpu_s());
    if (r.parse_seconds > 0) std::printf("%.0f |\n", r.parse_mb_per_s());
    else std::printf("– |\n");
  }
}

}  // namespace bc
