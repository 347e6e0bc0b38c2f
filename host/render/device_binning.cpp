#include "render/device_binning.h"

#include <algorithm>
#include <chrono>
#include <vector>

namespace bc {
namespace {

using Clock = std::chrono::steady_clock;

cl_program binning_program(ClRuntime& rt, const RenderParams& p)
{
  return rt.program("bin_tiles.cl", binning_defines(p));
}

// The scan's block: a power of two the kernel can run as one work-group.
size_t scan_block(ClRuntime& rt, cl_kernel k)
{
  size_t kernel_max = 0;
  cl_check(clGetKernelWorkGroupInfo(k, rt.device(), CL_KERNEL_WORK_GROUP_SIZE, sizeof kernel_max, &kernel_max, nullptr),
           "clGetKernelWorkGroupInfo(CL_KERNEL_WORK_GROUP_SIZE)");
  size_t limit = std::min<size_t>({256, kernel_max, rt.max_work_group_size()});
  size_t b = 1;
  while (b * 2 <= limit) b *= 2;
  return b;
}

// Exclusive prefix sum of n values (uint or ulong) into `out` (ulong): block scans, then the
// block totals scanned the same way and added back, so any n works.
void exclusive_scan(ClRuntime& rt, cl_program program, cl_mem in, bool in_uint, uint32_t n, cl_mem out,
                    size_t& device_bytes)
{
  ClKernel scan = make_kernel(program, in_uint ? "scan_blocks_uint" : "scan_blocks_ulong");
  size_t block = scan_block(rt, scan.h);
  uint32_t blocks = static_cast<uint32_t>((n + block - 1) / block);
  const char* setting = "use a larger tile (render.tile) or a smaller image (camera.width, camera.height)";
  ClBuffer block_sum;
  make_buffer(rt, block_sum, blocks * sizeof(cl_ulong), nullptr, "binning scan block sums", setting, device_bytes, true);
  set_arg(scan.h, 0, in);
  set_arg(scan.h, 1, n);
  set_arg(scan.h, 2, out);
  set_arg(scan.h, 3, block_sum.h);
  cl_check(clSetKernelArg(scan.h, 4, block * sizeof(cl_ulong), nullptr), "clSetKernelArg(local scan memory)");
  enqueue_1d(rt, scan.h, n, block, "scan_blocks");
  if (blocks <= 1) return;
  ClBuffer block_offset;
  make_buffer(rt, block_offset, blocks * sizeof(cl_ulong), nullptr, "binning scan block offsets", setting, device_bytes,
              true);
  exclusive_scan(rt, program, block_sum.h, false, blocks, block_offset.h, device_bytes);
  ClKernel add = make_kernel(program, "add_block_offsets");
  set_arg(add.h, 0, out);
  set_arg(add.h, 1, n);
  set_arg(add.h, 2, block_offset.h);
  enqueue_1d(rt, add.h, n, block, "add_block_offsets");
  // The temporaries are released here; OpenCL keeps them until the queued commands finish.
}

void zero_fill(ClRuntime& rt, cl_mem buf, size_t bytes)
{
  cl_uint zero = 0;
  cl_check(clEnqueueFillBuffer(rt.queue(), buf, &zero, sizeof zero, 0, bytes, 0, nullptr, nullptr),
           "clEnqueueFillBuffer");
}

}  // namespace

std::map<std::string, std::string> binning_defines(const RenderParams& p)
{
  return {{"BC_KERNEL", std::to_string(p.kernel_family)}, {"BC_MODE", std::to_string(p.field_mode)}};
}

DeviceTileBins bin_on_device(ClRuntime& rt, const RenderParams& p, cl_mem params, cl_mem nodes, uint32_t count,
                             size_t& device_bytes)
{
  cl_program program = binning_program(rt, p);
  ClKernel count_k = make_kernel(program, "bin_count"), finish_k = make_kernel(program, "finish_offsets");
  ClKernel fill_k = make_kernel(program, "bin_fill"), sort_k = make_kernel(program, "bin_sort");
  auto t0 = Clock::now();
  const uint32_t tiles = static_cast<uint32_t>(p.tiles_x) * static_cast<uint32_t>(p.tiles_y);
  const char* fewer_nodes = "use fewer nodes (the scene's nodes and nodes_file, or the particle file)";
  const char* tiles_setting = "use a larger tile (render.tile) or a smaller image (camera.width, camera.height)";
  ClBuffer rect, key, tile_count, scanned, cursor, summary;
  DeviceTileBins bins;
  make_buffer(rt, rect, size_t(count) * sizeof(cl_int4), nullptr, "binning node rectangles", fewer_nodes, device_bytes,
              true);
  make_buffer(rt, key, size_t(count) * sizeof(cl_float), nullptr, "binning depth keys", fewer_nodes, device_bytes, true);
  make_buffer(rt, tile_count, size_t(tiles) * sizeof(cl_uint), nullptr, "binning tile counts", tiles_setting,
              device_bytes, true);
  make_buffer(rt, scanned, size_t(tiles) * sizeof(cl_ulong), nullptr, "binning prefix sums", tiles_setting,
              device_bytes, true);
  make_buffer(rt, cursor, size_t(tiles) * sizeof(cl_uint), nullptr, "binning fill cursors", tiles_setting,
              device_bytes, true);
  make_buffer(rt, bins.offsets, (size_t(tiles) + 1) * sizeof(cl_uint), nullptr, "tile offsets", tiles_setting,
              device_bytes, true);
  make_buffer(rt, summary, 3 * sizeof(cl_uint), nullptr, "binning summary", "(a fixed size)", device_bytes, true);
  zero_fill(rt, tile_count.h, size_t(tiles) * sizeof(cl_uint));
  zero_fill(rt, summary.h, 3 * sizeof(cl_uint));

  set_arg(count_k.h, 0, params);
  set_arg(count_k.h, 1, nodes);
  set_arg(count_k.h, 2, count);
  set_arg(count_k.h, 3, rect.h);
  set_arg(count_k.h, 4, key.h);
  set_arg(count_k.h, 5, tile_count.h);
  enqueue_1d(rt, count_k.h, count, 0, "bin_count");
  exclusive_scan(rt, program, tile_count.h, true, tiles, scanned.h, device_bytes);
  set_arg(finish_k.h, 0, scanned.h);
  set_arg(finish_k.h, 1, tile_count.h);
  set_arg(finish_k.h, 2, tiles);
  set_arg(finish_k.h, 3, bins.offsets.h);
  set_arg(finish_k.h, 4, cursor.h);
  set_arg(finish_k.h, 5, summary.h);
  enqueue_1d(rt, finish_k.h, tiles, 0, "finish_offsets");
  // Only the total and the longest list come back: they size the lists and the ray cache.
  cl_uint sum[3] = {0, 0, 0};
  cl_check(clEnqueueReadBuffer(rt.queue(), summary.h, CL_TRUE, 0, sizeof sum, sum, 0, nullptr, nullptr),
           "clEnqueueReadBuffer(binning summary)");
  bins.total = uint64_t(sum[0]) | (uint64_t(sum[1]) << 32);
  bins.longest = sum[2];
  if (bins.total > UINT32_MAX)
    fail("tile binning: ", bins.total, " node-tile entries exceed 2^32; use a larger render.tile (now ", p.tile_size,
         "), fewer or smaller nodes, or a smaller image (camera.width, camera.height)");
  make_buffer(rt, bins.node_index, bins.total * sizeof(cl_uint), nullptr, "tile node lists",
              "use a larger tile (render.tile), fewer or smaller nodes, or a smaller image "
              "(camera.width, camera.height)",
              device_bytes, true);
  if (bins.total > 0) {
    set_arg(fill_k.h, 0, params);
    set_arg(fill_k.h, 1, count);
    set_arg(fill_k.h, 2, rect.h);
    set_arg(fill_k.h, 3, cursor.h);
    set_arg(fill_k.h, 4, bins.node_index.h);
    enqueue_1d(rt, fill_k.h, count, 0, "bin_fill");
    set_arg(sort_k.h, 0, bins.offsets.h);
    set_arg(sort_k.h, 1, tiles);
    set_arg(sort_k.h, 2, key.h);
    set_arg(sort_k.h, 3, bins.node_index.h);
    enqueue_1d(rt, sort_k.h, tiles, 0, "bin_sort");
  }
  cl_check(clFinish(rt.queue()), "clFinish(binning)");
  bins.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return bins;
}

TileBins read_device_bins(ClRuntime& rt, const DeviceTileBins& d, const RenderParams& p)
{
  TileBins bins;
  bins.tiles_x = p.tiles_x;
  bins.tiles_y = p.tiles_y;
  bins.offset.resize(size_t(p.tiles_x) * p.tiles_y + 1);
  bins.node_index.resize(d.total);
  cl_check(clEnqueueReadBuffer(rt.queue(), d.offsets.h, CL_TRUE, 0, bins.offset.size() * sizeof(uint32_t),
                               bins.offset.data(), 0, nullptr, nullptr),
           "clEnqueueReadBuffer(tile offsets)");
  if (d.total)
    cl_check(clEnqueueReadBuffer(rt.queue(), d.node_index.h, CL_TRUE, 0, d.total * sizeof(uint32_t),
                                 bins.node_index.data(), 0, nullptr, nullptr),
             "clEnqueueReadBuffer(tile node lists)");
  return bins;
}

void prepare_device_nodes(ClRuntime& rt, const RenderParams& p, cl_mem params, cl_mem world, uint32_t count,
                          glm::dvec3 camera_position, cl_mem out)
{
  cl_program program = binning_program(rt, p);
  ClKernel k = make_kernel(program, "prepare_device_nodes");
  cl_float4 cam = {{static_cast<float>(camera_position.x), static_cast<float>(camera_position.y),
                    static_cast<float>(camera_position.z), 0.0f}};
  set_arg(k.h, 0, params);
  set_arg(k.h, 1, world);
  set_arg(k.h, 2, count);
  set_arg(k.h, 3, cam);
  set_arg(k.h, 4, out);
  enqueue_1d(rt, k.h, count, 0, "prepare_device_nodes");
}

}  // namespace bc
