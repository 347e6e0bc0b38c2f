#include "render/renderer.h"

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <numeric>

#include "render/ambient_render.h"
#include "core/parallel_rows.h"
#include "core/srgb_encoding.h"
#include "render/device_binning.h"
#include "render/kernel_layout.h"
#include "pixel_counts.h"

namespace bc {
namespace {

using Clock = std::chrono::steady_clock;
const char* const kRenderProgram = "render_tiles.cl";
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// One tile-row band per dispatch keeps each kernel launch short (GPU watchdogs). A CPU has no
// watchdog: one dispatch, and PoCL then builds one work-group function instead of two (its
// binaries differ for a zero and a nonzero global offset), 5 ms of a small render.
int tile_rows_per_dispatch(const DeviceInfo& device, int tiles_y)
{
  return device.type == "CPU" ? std::max(tiles_y, 1) : 8;
}

// Waits for the queue when an exception leaves the scope: commands must not read host arrays
// that the unwinding frees.
struct FinishOnUnwind {
  cl_command_queue queue;
  int exceptions = std::uncaught_exceptions();
  ~FinishOnUnwind()
  {
    if (std::uncaught_exceptions() > exceptions) clFinish(queue);
  }
};

RenderStats stats_of_counts(const PixelCount* c, size_t rays)
{
  RenderStats s;
  s.rays = rays;
  s.hits = c[BC_COUNT_HITS];
  s.newton_hits = c[BC_COUNT_NEWTON_HITS];
  s.interval_hits = c[BC_COUNT_INTERVAL_HITS];
  s.unresolved = c[BC_COUNT_UNRESOLVED];
  s.fell_back = c[BC_COUNT_FELL_BACK];
  s.streamed = c[BC_COUNT_STREAMED];
  s.uncertified = c[BC_COUNT_UNCERTIFIED];
  if (rays) {
    s.mean_evaluations = static_cast<double>(c[BC_COUNT_EVALUATIONS]) / rays;
    s.mean_iterations = static_cast<double>(c[BC_COUNT_ITERATIONS]) / rays;
  }
  return s;
}

}  // namespace

RenderStats summarize(const PageAlignedVector<PixelResult>& pixels)
{
  PixelCount c[BC_PIXEL_COUNTS] = {};
  for (const PixelResult& p : pixels) count_pixel(p, c);
  return stats_of_counts(c, pixels.size());
}

std::map<std::string, std::string> render_program_defines(std::map<std::string, std::string> defines,
                                                          int tile_size, bool image_only, const ClRuntime& runtime)
{
  // The device's loop layout (kernel_layout.h): part of the variant, so it shows in the log.
  KernelLayout layout = kernel_layout(runtime.device_info());
  add_layout_defines(layout, defines);
  size_t ts = static_cast<size_t>(tile_size);
  // Staging needs a work-group per tile, which the kernel too must allow (a GPU's registers
  // can make its limit smaller than the device's: render drops it then).
  if (ts * ts <= runtime.max_work_group_size()) add_tile_staging_define(layout, defines);
  if (image_only) defines["BC_FEATURE_IMAGE_ONLY"] = "1";
  return defines;
}

bool load_cached_render_variant(ClRuntime& runtime, const std::map<std::string, std::string>& frame_defines,
                                int tile_size, bool image_only)
{
  return runtime.load_cached_program(kRenderProgram,
                                     render_program_defines(frame_defines, tile_size, image_only, runtime));
}

RenderedImage DeviceRenderer::render(const FrameSetup& fs, const RenderOutputs& outputs)
{
  // render.k_largest: the ambient grid's path where some cell holds more than K nodes.
  AmbientRender ambient = render_with_ambient_grid(runtime_, fs);
  if (ambient.used) {
    build_options_ = runtime_.last_build_options();
    if (outputs.gl_image)
      fail("render.k_largest: the ambient grid's path has no display image output (set render.k_largest to 0)");
    if (outputs.rgba8) *outputs.rgba8 = rgba8_of(ambient.image);
    return std::move(ambient.image);
  }
  const RenderParams& p = fs.params;
  const size_t pixels = static_cast<size_t>(p.width) * p.height;
  const uint32_t count = static_cast<uint32_t>(fs.node_count());
  const char* smaller_image = "render a smaller image (camera.width, camera.height)";
  const char* fewer_nodes = "use fewer nodes (the scene's nodes and nodes_file, or the particle file)";
  const char* larger_tiles = "use a larger tile (render.tile), fewer or smaller nodes, or a smaller image "
                             "(camera.width, camera.height)";
  size_t total = 0;
  ClBuffer params, nodes, colors, host_offsets, host_indices, host_masks, out;
  // The result; its pixels may be the output buffer itself (make_wrapping_output_buffer), so it is
  // made before the guard below, which then outlives it.
  RenderedImage img;
  img.width = p.width;
  img.height = p.height;
  PageAlignedVector<cl_uint> ray_records;  // the image-only render's per-ray counts, on a CPU device
  // Those buffers may wrap fs's arrays and img's (make_wrapping_buffer): every way out of here
  // waits for the commands that use them, a blocking read on return and this on an error.
  FinishOnUnwind finish_on_unwind{runtime_.queue()};
  RenderStats stats;

  auto t0 = Clock::now();
  make_buffer(runtime_, params, sizeof(RenderParams), &p, "render parameters", "(a fixed size)", total);
  if (fs.device_nodes) {
    // Camera-relative nodes from the caller's world-space buffer, on the device.
    make_buffer(runtime_, nodes, size_t(count) * sizeof(Node), nullptr, "camera-relative nodes", fewer_nodes, total,
                true);
    if (count) prepare_device_nodes(runtime_, p, params.h, fs.device_nodes->world_nodes, count, fs.camera_position, nodes.h);
  } else {
    make_wrapping_buffer(runtime_, nodes, fs.nodes.size() * sizeof(Node), fs.nodes.data(), "nodes", fewer_nodes, total);
  }
  if (fs.device_nodes && fs.device_nodes->colors) {
    colors = ClBuffer::shared(fs.device_nodes->colors);
  } else {
    make_wrapping_buffer(runtime_, colors, fs.node_colors.size() * sizeof(float4), fs.node_colors.data(),
                         "node colours", fewer_nodes, total);
  }
  double upload_seconds = seconds_since(t0);

  cl_mem offsets = nullptr, indices = nullptr, masks = nullptr;
  DeviceTileBins device_bins;
  if (fs.binning == Binning::Device || fs.device_nodes) {
    device_bins = bin_on_device(runtime_, p, params.h, nodes.h, count, total);
    offsets = device_bins.offsets.h;
    indices = device_bins.node_index.h;
    stats.device_binning = true;
    stats.binning_seconds = device_bins.seconds;
    stats.tile_entries = device_bins.total;
    stats.longest_list = device_bins.longest;
  } else {
    auto t_up = Clock::now();
    make_wrapping_buffer(runtime_, host_offsets, fs.bins.offset.size() * sizeof(uint32_t), fs.bins.offset.data(),
                         "tile offsets", "use a larger tile (render.tile) or a smaller image "
                         "(camera.width, camera.height)", total);
    make_wrapping_buffer(runtime_, host_indices, fs.bins.node_index.size() * sizeof(uint32_t),
                         fs.bins.node_index.data(), "tile node lists", larger_tiles, total);
    if (!fs.bins.pixel_mask.empty())
      make_wrapping_buffer(runtime_, host_masks, fs.bins.pixel_mask.size() * sizeof(uint64_t),
                           fs.bins.pixel_mask.data(), "tile pixel masks", larger_tiles, total);
    upload_seconds += seconds_since(t_up);
    offsets = host_offsets.h;
    indices = host_indices.h;
    masks = host_masks.h;
    stats.binning_seconds = fs.binning_seconds;
    stats.tile_entries = fs.bins.node_index.size();
    stats.longest_list = longest_list(fs.bins);
  }

  if (!masks) masks = indices;  // unread: the variant without BC_FEATURE_PIXEL_MASKS
  auto t_build = Clock::now();
  // Only the 8-bit image wanted: the variant that writes it and the counted fields directly.
  const bool image_only = outputs.rgba8 && !outputs.read_pixels && !outputs.gl_image;
  std::map<std::string, std::string> defines =
      render_program_defines(variant_defines(fs, stats.longest_list), p.tile_size, image_only, runtime_);
  size_t ts = static_cast<size_t>(p.tile_size);
  bool tile_groups = ts * ts <= runtime_.max_work_group_size();
  cl_program program = runtime_.program(kRenderProgram, defines);
  ClKernel kernel = make_kernel(program, "render_tiles");
  size_t kernel_max = 0;
  if (defines.count("BC_TILE_STAGE_CAPACITY") &&
      (clGetKernelWorkGroupInfo(kernel.h, runtime_.device(), CL_KERNEL_WORK_GROUP_SIZE, sizeof kernel_max, &kernel_max,
                                nullptr) != CL_SUCCESS ||
       ts * ts > kernel_max)) {
    defines.erase("BC_TILE_STAGE_CAPACITY");
    program = runtime_.program(kRenderProgram, defines);
    kernel = make_kernel(program, "render_tiles");
  }
  build_options_ = runtime_.last_build_options();
  double build_seconds = seconds_since(t_build);

  auto t_render = Clock::now();
  bool out_in_place = false;
  ClBuffer boundary, first_code, packed;
  if (outputs.rgba8 || outputs.gl_image) {
    const Srgb8Table& table = srgb8_table();
    make_buffer(runtime_, boundary, BC_SRGB8_BOUNDARIES * sizeof(float), table.boundary, "sRGB code boundaries",
                "(a fixed size)", total);
    make_buffer(runtime_, first_code, table.first_code.size(), table.first_code.data(), "sRGB code table",
                "(a fixed size)", total);
  }
  if (outputs.rgba8) make_buffer(runtime_, packed, pixels * 4, nullptr, "8-bit RGBA image", smaller_image, total);
  if (image_only) {
    // Read only by count_rays: on a CPU device in a host array of huge pages (4 MB at 512^2 that
    // the driver's allocation took in 1000 first-touch faults inside the kernel).
    ray_records.resize(pixels * 4);
    if (!make_wrapping_output_buffer(runtime_, out, pixels * 4 * sizeof(cl_uint), ray_records.data(), "ray records",
                                     smaller_image, total))
      PageAlignedVector<cl_uint>().swap(ray_records);  // the device's own buffer holds them
    cl_mem args[] = {params.h, nodes.h, offsets, indices, masks, colors.h, packed.h, out.h, boundary.h, first_code.h};
    for (cl_uint a = 0; a < 10; ++a) set_arg(kernel.h, a, args[a]);
  } else {
    // The pixels the caller reads: on a CPU device the kernel writes them into img.pixels itself.
    if (outputs.read_pixels) img.pixels.resize(pixels);
    out_in_place = make_wrapping_output_buffer(runtime_, out, pixels * sizeof(PixelResult),
                                               outputs.read_pixels ? img.pixels.data() : nullptr, "pixel results",
                                               smaller_image, total);
    cl_mem args[] = {params.h, nodes.h, offsets, indices, masks, colors.h, out.h};
    for (cl_uint a = 0; a < 7; ++a) set_arg(kernel.h, a, args[a]);
  }
  const int band = tile_rows_per_dispatch(runtime_.device_info(), p.tiles_y);
  for (int row = 0; row < p.tiles_y; row += band) {
    int rows = std::min(band, p.tiles_y - row);
    size_t offset[2] = {0, static_cast<size_t>(row) * ts};
    size_t global[2] = {static_cast<size_t>(p.tiles_x) * ts, static_cast<size_t>(rows) * ts};
    size_t local[2] = {ts, ts};  // a work-group is a tile: its work-items share one node list
    cl_check(clEnqueueNDRangeKernel(runtime_.queue(), kernel.h, 2, offset, global, tile_groups ? local : nullptr, 0,
                                    nullptr, nullptr),
             "clEnqueueNDRangeKernel(render_tiles)");
  }

  if (outputs.rgba8 || outputs.gl_image) {
    if (outputs.rgba8) {
      if (!image_only) {
        ClKernel pack = make_kernel(program, "pack_rgba8");
        set_arg(pack.h, 0, out.h);
        set_arg(pack.h, 1, boundary.h);
        set_arg(pack.h, 2, first_code.h);
        set_arg(pack.h, 3, static_cast<cl_uint>(pixels));
        set_arg(pack.h, 4, packed.h);
        enqueue_1d(runtime_, pack.h, pixels, 0, "pack_rgba8");
      }
      outputs.rgba8->resize(pixels * 4);
      cl_check(clEnqueueReadBuffer(runtime_.queue(), packed.h, CL_TRUE, 0, pixels * 4, outputs.rgba8->data(), 0,
                                   nullptr, nullptr),
               "clEnqueueReadBuffer(8-bit RGBA image)");
    }
    if (outputs.gl_image) {
      ClKernel write = make_kernel(runtime_.program("display_image.cl", {}), "write_display_image");
      set_arg(write.h, 0, out.h);
      set_arg(write.h, 1, boundary.h);
      set_arg(write.h, 2, first_code.h);
      set_arg(write.h, 3, static_cast<cl_int>(p.width));
      set_arg(write.h, 4, static_cast<cl_int>(p.height));
      set_arg(write.h, 5, outputs.gl_image);
      size_t global[2] = {static_cast<size_t>(p.width), static_cast<size_t>(p.height)};
      cl_check(clEnqueueNDRangeKernel(runtime_.queue(), write.h, 2, nullptr, global, nullptr, 0, nullptr, nullptr),
               "clEnqueueNDRangeKernel(write_display_image)");
      cl_check(clFinish(runtime_.queue()), "clFinish(display image)");
    }
  }
  RenderStats counted;
  if (outputs.read_pixels) {
    if (out_in_place) {
      read_wrapped_output(runtime_, out.h, pixels * sizeof(PixelResult), img.pixels.data(), "pixel results");
    } else {
      img.pixels.resize(pixels);
      cl_check(clEnqueueReadBuffer(runtime_.queue(), out.h, CL_TRUE, 0, pixels * sizeof(PixelResult),
                                   img.pixels.data(), 0, nullptr, nullptr),
               "clEnqueueReadBuffer(pixel results)");
    }
    counted = summarize(img.pixels);
  } else {
    // The counts on the device: the pixels stay there.
    ClBuffer row_counts;
    size_t count_bytes = static_cast<size_t>(p.height) * BC_PIXEL_COUNTS * sizeof(PixelCount);
    make_buffer(runtime_, row_counts, count_bytes, nullptr, "per-row pixel counts", smaller_image, total);
    // The ray records, or each PixelResult's last 16 bytes (its status, iterations, evaluations, flags).
    static_assert(sizeof(PixelResult) == 3 * 16 && offsetof(PixelResult, status) == 2 * 16 &&
                  offsetof(PixelResult, newton_iterations) == 2 * 16 + 4 &&
                  offsetof(PixelResult, field_evaluations) == 2 * 16 + 8 && offsetof(PixelResult, flags) == 2 * 16 + 12);
    ClKernel count_kernel = make_kernel(program, "count_rays");
    set_arg(count_kernel.h, 0, out.h);
    set_arg(count_kernel.h, 1, static_cast<cl_uint>(image_only ? 1 : 3));
    set_arg(count_kernel.h, 2, static_cast<cl_uint>(image_only ? 0 : 2));
    set_arg(count_kernel.h, 3, static_cast<cl_uint>(p.width));
    set_arg(count_kernel.h, 4, static_cast<cl_uint>(p.height));
    set_arg(count_kernel.h, 5, row_counts.h);
    enqueue_1d(runtime_, count_kernel.h, static_cast<size_t>(p.height), 0, "count_rays");
    std::vector<PixelCount> rows(static_cast<size_t>(p.height) * BC_PIXEL_COUNTS);
    read_buffer(runtime_, row_counts.h, count_bytes, rows.data(), "per-row pixel counts");
    PixelCount c[BC_PIXEL_COUNTS] = {};
    for (size_t r = 0; r < rows.size(); ++r) c[r % BC_PIXEL_COUNTS] += rows[r];
    counted = stats_of_counts(c, pixels);
  }
  double render_seconds = seconds_since(t_render);
  counted.binning_seconds = stats.binning_seconds;
  counted.device_binning = stats.device_binning;
  counted.tile_entries = stats.tile_entries;
  counted.longest_list = stats.longest_list;
  counted.kernel_seconds = upload_seconds + render_seconds;
  counted.build_seconds = build_seconds;
  counted.ambient_build_seconds = ambient.grid_seconds;
  counted.ambient_summary = ambient.summary;
  img.stats = counted;
  return img;
}

ReferenceImage render_reference(const FrameSetup& fs, Precision precision, bool brute_force, int threads)
{
  if (fs.device_nodes)
    fail("host reference: the frame's nodes live on the device (DeviceNodes); the reference needs them on the host");
  const RenderParams& p = fs.params;
  ReferenceImage ref;
  ref.image.width = p.width;
  ref.image.height = p.height;
  size_t pixels = static_cast<size_t>(p.width) * p.height;
  ref.image.pixels.resize(pixels);
  ref.depth.resize(pixels);
  // Brute force still needs the order the ray math relies on: front to back by the depth
  // where each support begins.
  std::vector<uint32_t> all = brute_force ? depth_order(p, fs.nodes64) : std::vector<uint32_t>{};
  TileBins host_bins;  // a frame prepared for device binning: the same lists, built here
  const TileBins& bins = fs.bins.offset.empty() && !brute_force ? (host_bins = bin_nodes(p, fs.nodes64)) : fs.bins;
  const float4* node_colors = fs.node_colors.empty() ? nullptr : fs.node_colors.data();

  auto t0 = Clock::now();
  parallel_rows(static_cast<size_t>(p.height), threads, [&](size_t row) {
    const int j = static_cast<int>(row);
    for (int i = 0; i < p.width; ++i) {
      const uint32_t* list = all.data();
      uint32_t count = static_cast<uint32_t>(all.size());
      if (!brute_force) {
        size_t tile = static_cast<size_t>(j / p.tile_size) * p.tiles_x + i / p.tile_size;
        list = bins.node_index.data() + bins.offset[tile];
        count = bins.offset[tile + 1] - bins.offset[tile];
      }
      size_t k = static_cast<size_t>(j) * p.width + i;
      auto store = [&](const auto& px) {  // a cpu32:: or cpu64::ReferencePixel
        ref.image.pixels[k] = px.pixel;
        ref.depth[k] = px.depth;
      };
      if (precision == Precision::Double)
        store(cpu64::reference_pixel(&p, fs.nodes64.data(), node_colors, list, count, i, j));
      else
        store(cpu32::reference_pixel(&p, fs.nodes.data(), node_colors, list, count, i, j));
    }
  });
  ref.image.stats = summarize(ref.image.pixels);
  ref.image.stats.kernel_seconds = seconds_since(t0);
  ref.image.stats.binning_seconds = fs.binning_seconds;
  ref.image.stats.tile_entries = bins.node_index.size();
  return ref;
}

}  // namespace bc
