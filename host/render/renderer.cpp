#include "render/renderer.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <numeric>
#include <sstream>
#include <thread>

namespace bc {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Releases an OpenCL object on scope exit.
template <typename T, cl_int (*Release)(T)>
struct ClHandle {
  T h = nullptr;
  ~ClHandle()
  {
    if (h) Release(h);
  }
};
using ClBuffer = ClHandle<cl_mem, clReleaseMemObject>;
using ClKernel = ClHandle<cl_kernel, clReleaseKernel>;

// Creates a device buffer (data == nullptr: an output buffer). Before clCreateBuffer the size
// is checked against CL_DEVICE_MAX_MEM_ALLOC_SIZE, and `total` (this frame's buffers so far)
// against CL_DEVICE_GLOBAL_MEM_SIZE, so that a frame too big for the device fails naming the
// limit and `setting`, what shrinks the buffer. BLOBCAST_FAULT_INJECT is read here and only
// here (tests, docs/reliability.md): "alloc" makes clCreateBuffer itself fail (it asks for one
// byte more than CL_DEVICE_MAX_MEM_ALLOC_SIZE); "max-alloc=BYTES", "global-mem=BYTES" lower
// the limits the checks use; several are separated by commas.
void make_buffer(ClRuntime& rt, ClBuffer& buf, size_t bytes, const void* data, const char* what, const char* setting,
                 size_t& total)
{
  cl_ulong max_alloc = 0, global = 0;
  cl_check(clGetDeviceInfo(rt.device(), CL_DEVICE_MAX_MEM_ALLOC_SIZE, sizeof max_alloc, &max_alloc, nullptr),
           "clGetDeviceInfo(CL_DEVICE_MAX_MEM_ALLOC_SIZE)");
  cl_check(clGetDeviceInfo(rt.device(), CL_DEVICE_GLOBAL_MEM_SIZE, sizeof global, &global, nullptr),
           "clGetDeviceInfo(CL_DEVICE_GLOBAL_MEM_SIZE)");
  bool inject_alloc = false;
  if (const char* env = std::getenv("BLOBCAST_FAULT_INJECT")) {
    std::stringstream list(env);
    for (std::string f; std::getline(list, f, ',');) {
      auto limit = [&](const char* key, cl_ulong& value) {
        size_t n = std::strlen(key);
        if (f.compare(0, n, key) != 0) return false;
        char* end = nullptr;
        unsigned long long v = std::strtoull(f.c_str() + n, &end, 10);
        if (f.size() == n || *end) fail("BLOBCAST_FAULT_INJECT: '", f, "': expected ", key, "BYTES");
        value = std::min<cl_ulong>(value, v);
        return true;
      };
      if (f == "alloc") inject_alloc = true;
      else if (!limit("max-alloc=", max_alloc) && !limit("global-mem=", global) && !f.empty())
        fail("BLOBCAST_FAULT_INJECT: unknown fault '", f, "' (expected alloc, max-alloc=BYTES or global-mem=BYTES)");
    }
  }
  // An empty list still needs a valid buffer argument.
  static const uint32_t dummy[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  if (bytes == 0) {
    bytes = sizeof dummy;
    data = dummy;
  }
  const std::string& device = rt.device_info().name;
  if (bytes > max_alloc)
    fail("OpenCL: ", what, ": ", bytes, " bytes exceed the device's CL_DEVICE_MAX_MEM_ALLOC_SIZE of ", max_alloc,
         " bytes (", device, "); ", setting);
  total += bytes;
  if (total > global)
    fail("OpenCL: ", what, ": this frame's buffers need ", total, " bytes so far, more than the device's "
         "CL_DEVICE_GLOBAL_MEM_SIZE of ", global, " bytes (", device, "); ", setting);
  cl_int err = CL_SUCCESS;
  cl_mem_flags flags = data ? (CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR) : CL_MEM_WRITE_ONLY;
  if (inject_alloc) {  // a real failing call: more than the device allows in one buffer
    buf.h = clCreateBuffer(rt.context(), CL_MEM_READ_WRITE, max_alloc + 1, nullptr, &err);
    if (err == CL_SUCCESS) err = CL_MEM_OBJECT_ALLOCATION_FAILURE;  // a driver that does not check
    fail("OpenCL: clCreateBuffer for ", what, " (", bytes, " bytes) failed with ", cl_error_name(err), " (", err,
         ") [BLOBCAST_FAULT_INJECT=alloc asked for ", max_alloc + 1, " bytes]");
  }
  buf.h = clCreateBuffer(rt.context(), flags, bytes, const_cast<void*>(data), &err);
  if (err != CL_SUCCESS)
    fail("OpenCL: clCreateBuffer for ", what, " (", bytes, " bytes) failed with ", cl_error_name(err), " (", err, ")");
}

// One tile-row band per dispatch keeps each kernel launch short (GPU watchdogs).
constexpr int kTileRowsPerDispatch = 8;

}  // namespace

RenderStats summarize(const std::vector<PixelResult>& pixels)
{
  RenderStats s;
  s.rays = pixels.size();
  double evals = 0, iters = 0;
  for (const PixelResult& p : pixels) {
    s.hits += p.status == BC_STATUS_NEWTON || p.status == BC_STATUS_INTERVAL;
    s.newton_hits += p.status == BC_STATUS_NEWTON;
    s.interval_hits += p.status == BC_STATUS_INTERVAL;
    s.unresolved += p.status == BC_STATUS_UNRESOLVED;
    s.fell_back += (p.flags & BC_FLAG_FELL_BACK) != 0;
    s.streamed += (p.flags & BC_FLAG_STREAMED) != 0;
    evals += p.field_evaluations;
    iters += p.newton_iterations;
  }
  if (s.rays) {
    s.mean_evaluations = evals / s.rays;
    s.mean_iterations = iters / s.rays;
  }
  return s;
}

RenderedImage DeviceRenderer::render(const FrameSetup& fs)
{
  const RenderParams& p = fs.params;
  auto t_build = Clock::now();
  cl_program program = runtime_.program("render_tiles.cl", variant_defines(fs));
  double build_seconds = seconds_since(t_build);
  ClKernel kernel;
  cl_int err = CL_SUCCESS;
  kernel.h = clCreateKernel(program, "render_tiles", &err);
  cl_check(err, "clCreateKernel(render_tiles)");

  auto t0 = Clock::now();
  size_t pixels = static_cast<size_t>(p.width) * p.height;
  ClBuffer params, nodes, offsets, indices, out;
  size_t total = 0;
  const char* smaller_image = "render a smaller image (camera.width/height in the scene, or --width/--height)";
  const char* larger_tiles = "use a larger tile (render.tile in the scene, or --tile), fewer or smaller nodes, or a "
                             "smaller image (--width/--height)";
  make_buffer(runtime_, params, sizeof(RenderParams), &p, "render parameters", "(a fixed size)", total);
  make_buffer(runtime_, nodes, fs.nodes.size() * sizeof(Node), fs.nodes.data(), "nodes",
              "use fewer nodes (the scene's nodes and nodes_file, or the --particles file)", total);
  make_buffer(runtime_, offsets, fs.bins.offset.size() * sizeof(uint32_t), fs.bins.offset.data(), "tile offsets",
              "use a larger tile (render.tile in the scene, or --tile) or a smaller image (--width/--height)", total);
  make_buffer(runtime_, indices, fs.bins.node_index.size() * sizeof(uint32_t), fs.bins.node_index.data(),
              "tile node lists", larger_tiles, total);
  make_buffer(runtime_, out, pixels * sizeof(PixelResult), nullptr, "pixel results", smaller_image, total);  // pixels >= 1
  cl_mem args[] = {params.h, nodes.h, offsets.h, indices.h, out.h};
  for (cl_uint a = 0; a < 5; ++a) cl_check(clSetKernelArg(kernel.h, a, sizeof(cl_mem), &args[a]), "clSetKernelArg");

  size_t ts = static_cast<size_t>(p.tile_size);
  bool tile_groups = ts * ts <= runtime_.max_work_group_size();
  for (int row = 0; row < p.tiles_y; row += kTileRowsPerDispatch) {
    int rows = std::min(kTileRowsPerDispatch, p.tiles_y - row);
    size_t offset[2] = {0, static_cast<size_t>(row) * ts};
    size_t global[2] = {static_cast<size_t>(p.tiles_x) * ts, static_cast<size_t>(rows) * ts};
    size_t local[2] = {ts, ts};  // a work-group is a tile: its work-items share one node list
    cl_check(clEnqueueNDRangeKernel(runtime_.queue(), kernel.h, 2, offset, global, tile_groups ? local : nullptr, 0,
                                    nullptr, nullptr),
             "clEnqueueNDRangeKernel(render_tiles)");
  }
  RenderedImage img;
  img.width = p.width;
  img.height = p.height;
  img.pixels.resize(pixels);
  cl_check(clEnqueueReadBuffer(runtime_.queue(), out.h, CL_TRUE, 0, pixels * sizeof(PixelResult), img.pixels.data(), 0,
                               nullptr, nullptr),
           "clEnqueueReadBuffer(pixel results)");
  double kernel_seconds = seconds_since(t0);
  img.stats = summarize(img.pixels);
  img.stats.kernel_seconds = kernel_seconds;
  img.stats.build_seconds = build_seconds;
  img.stats.binning_seconds = fs.binning_seconds;
  img.stats.tile_entries = fs.bins.node_index.size();
  return img;
}

ReferenceImage render_reference(const FrameSetup& fs, Precision precision, bool brute_force, int threads)
{
  const RenderParams& p = fs.params;
  ReferenceImage ref;
  ref.image.width = p.width;
  ref.image.height = p.height;
  size_t pixels = static_cast<size_t>(p.width) * p.height;
  ref.image.pixels.resize(pixels);
  ref.depth.resize(pixels);
  // Brute force still needs the order the ray math relies on: front to back by the depth
  // where each support begins.
  std::vector<uint32_t> all = depth_order(p, fs.nodes64);

  auto t0 = Clock::now();
  auto work = [&](int first_row, int step) {
    for (int j = first_row; j < p.height; j += step)
      for (int i = 0; i < p.width; ++i) {
        const uint32_t* list = all.data();
        uint32_t count = static_cast<uint32_t>(all.size());
        if (!brute_force) {
          size_t tile = static_cast<size_t>(j / p.tile_size) * p.tiles_x + i / p.tile_size;
          list = fs.bins.node_index.data() + fs.bins.offset[tile];
          count = fs.bins.offset[tile + 1] - fs.bins.offset[tile];
        }
        size_t k = static_cast<size_t>(j) * p.width + i;
        PixelResult& px = ref.image.pixels[k];
        auto fill = [&](const auto& r, const auto& color, const auto& dir) {
          (void)dir;
          px.rgba = {static_cast<float>(color.x), static_cast<float>(color.y), static_cast<float>(color.z),
                     static_cast<float>(color.w)};
          px.normal_depth = {static_cast<float>(r.normal.x), static_cast<float>(r.normal.y),
                             static_cast<float>(r.normal.z), static_cast<float>(r.t)};
          px.status = static_cast<uint32_t>(r.status);
          px.newton_iterations = r.iterations;
          px.field_evaluations = r.evaluations;
          px.flags = r.flags;
          ref.depth[k] = r.t;
        };
        if (precision == Precision::Double) {
          cpu64::vec3r dir = cpu64::camera_ray(&p, i, j);
          cpu64::RayResult r = cpu64::trace_ray(&p, fs.nodes64.data(), list, count, dir);
          fill(r, cpu64::shade(&p, r, dir), dir);
        } else {
          cpu32::vec3r dir = cpu32::camera_ray(&p, i, j);
          cpu32::RayResult r = cpu32::trace_ray(&p, fs.nodes.data(), list, count, dir);
          fill(r, cpu32::shade(&p, r, dir), dir);
        }
      }
  };
  threads = std::max(1, threads);
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work, t, threads);
  work(0, threads);
  for (auto& th : pool) th.join();
  ref.image.stats = summarize(ref.image.pixels);
  ref.image.stats.kernel_seconds = seconds_since(t0);
  return ref;
}

}  // namespace bc
