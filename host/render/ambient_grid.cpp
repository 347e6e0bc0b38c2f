#include "render/ambient_grid.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "core/error.h"

namespace bc {
namespace {

const char* kShrink = "lower render.ambient_resolution";

}  // namespace

AmbientGridInfo ambient_grid_geometry(const FrameSetup& frame, const AmbientOptions& o)
{
  if (o.k_largest < 0 || o.k_largest > kMaxKLargest)
    fail("render.k_largest: ", o.k_largest, " is outside 0..", kMaxKLargest);
  if (o.resolution < 1 || o.resolution > kMaxAmbientResolution)
    fail("render.ambient_resolution: ", o.resolution, " is outside 1..", kMaxAmbientResolution);
  glm::dvec3 lo(HUGE_VAL), hi(-HUGE_VAL);
  for (const cpu64::NodeT& n : frame.nodes64) {
    glm::dvec3 c(n.centre_radius.x, n.centre_radius.y, n.centre_radius.z);
    lo = glm::min(lo, c - n.centre_radius.w);
    hi = glm::max(hi, c + n.centre_radius.w);
  }
  AmbientGridInfo g{};
  g.k_largest = o.k_largest;
  if (frame.nodes64.empty()) {
    g.origin_cell = {0, 0, 0, 1};
    g.nx = g.ny = g.nz = 1;
    return g;
  }
  glm::dvec3 extent = hi - lo;
  double longest = std::max(extent.x, std::max(extent.y, extent.z));
  float h = static_cast<float>(longest / o.resolution);
  g.origin_cell = {static_cast<float>(lo.x), static_cast<float>(lo.y), static_cast<float>(lo.z), h};
  // Cells per axis from the float origin and side the device uses, so the grid covers hi.
  auto cells = [&](double top, float origin) {
    return std::max(1, static_cast<int>(std::ceil((top - origin) / h)));
  };
  g.nx = cells(hi.x, g.origin_cell.x);
  g.ny = cells(hi.y, g.origin_cell.y);
  g.nz = cells(hi.z, g.origin_cell.z);
  size_t total = size_t(g.nx) * g.ny * g.nz;
  if (total > kMaxAmbientCells)
    fail("render.ambient_resolution: ", o.resolution, " gives ", g.nx, "x", g.ny, "x", g.nz, " = ", total,
         " cells, more than the limit of ", kMaxAmbientCells, "; ", kShrink);
  // Node-cell pairs are at most the cells each support's box covers: bounded before anything is allocated.
  double entries = 0;
  for (const cpu64::NodeT& n : frame.nodes64) {
    double span = std::min(2 * n.centre_radius.w / h + 2, double(std::max(g.nx, std::max(g.ny, g.nz))));
    entries += span * span * span;
  }
  if (entries > double(kMaxAmbientEntries)) {
    // The box bound is loose for large supports: count the covered boxes exactly.
    entries = 0;
    for (const Node& n : frame.nodes) {
      int a[3], b[3];
      cpu32::ambient_node_cell_range(&g, &n, a, b);
      entries += double(b[0] - a[0] + 1) * (b[1] - a[1] + 1) * (b[2] - a[2] + 1);
    }
    if (entries > double(kMaxAmbientEntries))
      fail("render.ambient_resolution: ", o.resolution, ": the nodes' supports would cover up to ", entries,
           " grid cells in all, more than the limit of ", kMaxAmbientEntries, "; ", kShrink);
  }
  return g;
}

AmbientGrid build_ambient_grid_host(const FrameSetup& frame, const AmbientOptions& o)
{
  AmbientGrid grid;
  grid.info = ambient_grid_geometry(frame, o);
  const AmbientGridInfo* g = &grid.info;
  const RenderParams* p = &frame.params;
  const Node* nodes = frame.nodes.data();
  size_t cells = grid.cells();
  grid.cell_offset.assign(cells + 1, 0);
  auto each_cell = [&](uint32_t n, auto&& f) {
    int a[3], b[3];
    cpu32::ambient_node_cell_range(g, &nodes[n], a, b);
    for (int z = a[2]; z <= b[2]; ++z)
      for (int y = a[1]; y <= b[1]; ++y)
        for (int x = a[0]; x <= b[0]; ++x)
          if (cpu32::ambient_node_meets_cell(g, &nodes[n], x, y, z)) f(cpu32::ambient_cell_index(g, x, y, z));
  };
  for (uint32_t n = 0; n < frame.nodes.size(); ++n) each_cell(n, [&](uint32_t c) { ++grid.cell_offset[c]; });
  for (size_t c = 0; c < cells; ++c) grid.max_overlap = std::max(grid.max_overlap, grid.cell_offset[c]);
  if (grid.max_overlap <= uint32_t(o.k_largest) && !o.force) return grid;
  grid.built = true;
  uint32_t sum = 0;
  for (size_t c = 0; c <= cells; ++c) {
    uint32_t v = grid.cell_offset[c];
    grid.cell_offset[c] = sum;
    sum += v;
  }
  grid.cell_nodes.resize(sum);
  std::vector<uint32_t> cursor(grid.cell_offset.begin(), grid.cell_offset.end() - 1);
  for (uint32_t n = 0; n < frame.nodes.size(); ++n) each_cell(n, [&](uint32_t c) { grid.cell_nodes[cursor[c]++] = n; });
  grid.cell_slot.assign(cells + 1, 0);
  for (size_t c = 0; c < cells; ++c) {
    int x = int(c % g->nx), y = int((c / g->nx) % g->ny), z = int(c / (size_t(g->nx) * g->ny));
    uint32_t begin = grid.cell_offset[c];
    if (cpu32::ambient_select_cell(p, g, nodes, grid.cell_nodes.data() + begin, grid.cell_offset[c + 1] - begin, x, y, z)) {
      grid.cell_slot[c] = uint32_t(grid.cells_over_k++);
      grid.corners.resize(8 * grid.cells_over_k);
      cpu32::ambient_corner_values(p, g, nodes, grid.cell_nodes.data() + begin, grid.cell_offset[c + 1] - begin, x, y,
                                   z, grid.corners.data() + 8 * grid.cell_slot[c]);
    } else {
      grid.cell_slot[c] = BC_AMBIENT_NO_SLOT;
    }
  }
  grid.cell_slot[cells] = uint32_t(grid.cells_over_k);
  return grid;
}

std::map<std::string, std::string> ambient_defines(const FrameSetup& frame, int k_largest)
{
  std::map<std::string, std::string> d = variant_defines(frame);
  int capacity = 4;
  while (capacity < k_largest) capacity *= 2;
  d["BC_AMBIENT_CAPACITY"] = std::to_string(capacity);
  return d;
}

// ---- the device build ------------------------------------------------------------------

DeviceAmbientGrid::DeviceAmbientGrid(ClRuntime& rt, const FrameSetup& frame, const AmbientOptions& o) : rt_(rt)
{
  build(frame, o);
}

void DeviceAmbientGrid::build(const FrameSetup& frame, const AmbientOptions& o)
{
  ClRuntime& rt = rt_;
  info_ = ambient_grid_geometry(frame, o);
  if (!o.force && frame.nodes.size() <= size_t(o.k_largest)) {  // no cell can hold more than K: no device work
    max_overlap_ = uint32_t(frame.nodes.size());
    nodes_bound_ = true;
    return;
  }
  cl_program program = rt.program("ambient_grid.cl", ambient_defines(frame, o.k_largest));
  auto t0 = std::chrono::steady_clock::now();  // after the program build: a one-time cost, as the render kernel's
  // Kernels and scratch buffers go on every exit path, errors included.
  std::vector<ClKernel> kernels;
  std::vector<ClBuffer> scratch;
  size_t total = 0;  // this build's buffers, against the device's memory
  auto kernel = [&](const char* name) { return kernels.emplace_back(make_kernel(program, name)).h; };
  auto buffer = [&](ClBuffer& out, size_t bytes, const void* data, const char* what) {
    make_buffer(rt, out, bytes, data, what, kShrink, total, true);
    bytes_ += bytes;
    return out.h;
  };
  auto scratch_buffer = [&](size_t bytes, const char* what) {
    make_buffer(rt, scratch.emplace_back(), bytes, nullptr, what, kShrink, total, true);
    return scratch.back().h;
  };
  auto run = [&](cl_kernel k, size_t n, const char* what) { enqueue_1d_rounded(rt, k, std::max<size_t>(n, 1), 64, what); };
  auto read_uint = [&](cl_mem m, size_t index) {
    uint32_t v = 0;
    cl_check(clEnqueueReadBuffer(rt.queue(), m, CL_TRUE, index * 4, 4, &v, 0, nullptr, nullptr),
             "clEnqueueReadBuffer(ambient grid)");
    return v;
  };
  auto zero = [&](cl_mem m, size_t bytes) {
    const uint32_t z = 0;
    cl_check(clEnqueueFillBuffer(rt.queue(), m, &z, 4, 0, bytes, 0, nullptr, nullptr), "clEnqueueFillBuffer");
  };
  // Exclusive prefix sum of n uints in place (ambient_grid.cl's three passes).
  cl_kernel k_chunks = kernel("scan_chunks"), k_totals = kernel("scan_totals"), k_add = kernel("scan_add");
  auto scan = [&](cl_mem data, uint32_t n) {
    uint32_t chunk = std::max<uint32_t>(64, static_cast<uint32_t>(std::ceil(std::sqrt(double(n)))));
    uint32_t chunks = (n + chunk - 1) / chunk;
    cl_mem totals = scratch_buffer(size_t(chunks) * 4, "ambient grid scan totals");
    set_args(k_chunks, "scan_chunks", data, n, chunk, totals);
    run(k_chunks, chunks, "scan_chunks");
    set_args(k_totals, "scan_totals", totals, chunks);
    run(k_totals, 1, "scan_totals");
    set_args(k_add, "scan_add", data, n, chunk, totals);
    run(k_add, chunks, "scan_add");
  };

  const size_t cells = size_t(info_.nx) * info_.ny * info_.nz;
  const uint32_t ncells = uint32_t(cells), nnodes = uint32_t(frame.nodes.size());
  cl_mem params = buffer(params_, sizeof(RenderParams), &frame.params, "ambient grid render parameters");
  cl_mem info = buffer(info_buf_, sizeof(AmbientGridInfo), &info_, "ambient grid description");
  cl_mem nodes = buffer(nodes_, frame.nodes.size() * sizeof(Node), frame.nodes.data(), "ambient grid nodes");
  cl_mem offset = buffer(offset_, (cells + 1) * 4, nullptr, "ambient grid cell offsets");
  zero(offset, (cells + 1) * 4);
  cl_kernel k_count = kernel("ambient_count");
  set_args(k_count, "ambient_count", info, nodes, nnodes, offset);
  run(k_count, nnodes, "ambient_count");
  cl_mem max_buf = scratch_buffer(4, "ambient grid max overlap");
  zero(max_buf, 4);
  cl_kernel k_max = kernel("ambient_max_count");
  set_args(k_max, "ambient_max_count", offset, ncells, max_buf);
  run(k_max, cells, "ambient_max_count");
  max_overlap_ = read_uint(max_buf, 0);
  if (max_overlap_ <= uint32_t(o.k_largest) && !o.force) {
    seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return;
  }
  built_ = true;
  scan(offset, ncells + 1);
  entries_ = read_uint(offset, cells);
  cl_mem list = buffer(list_, entries_ * 4, nullptr, "ambient grid cell node lists");
  cl_mem cursor = scratch_buffer(cells * 4, "ambient grid fill cursors");
  cl_check(clEnqueueCopyBuffer(rt.queue(), offset, cursor, 0, 0, cells * 4, 0, nullptr, nullptr), "clEnqueueCopyBuffer");
  cl_kernel k_fill = kernel("ambient_fill");
  set_args(k_fill, "ambient_fill", info, nodes, nnodes, cursor, list);
  run(k_fill, nnodes, "ambient_fill");
  cl_mem over_k = scratch_buffer((cells + 1) * 4, "ambient grid over-K flags");
  zero(over_k, (cells + 1) * 4);
  cl_kernel k_select = kernel("ambient_select");
  set_args(k_select, "ambient_select", params, info, nodes, offset, list, over_k);
  run(k_select, cells, "ambient_select");
  cl_mem slot = buffer(slot_, (cells + 1) * 4, nullptr, "ambient grid cell slots");
  cl_check(clEnqueueCopyBuffer(rt.queue(), over_k, slot, 0, 0, (cells + 1) * 4, 0, nullptr, nullptr),
           "clEnqueueCopyBuffer");
  scan(slot, ncells + 1);
  cells_over_k_ = read_uint(slot, cells);
  cl_mem corners = buffer(corners_, cells_over_k_ * 8 * sizeof(float), nullptr, "ambient grid corner values");
  cl_kernel k_corners = kernel("ambient_corners");
  set_args(k_corners, "ambient_corners", params, info, nodes, offset, list, over_k, slot, corners);
  run(k_corners, cells, "ambient_corners");
  cl_check(clFinish(rt.queue()), "clFinish(ambient grid)");
  seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string DeviceAmbientGrid::summary() const
{
  std::ostringstream s;
  s.precision(3);
  if (!built_) {
    s << "ambient grid: not needed (max overlap " << max_overlap_ << " <= K = " << info_.k_largest;
    if (nodes_bound_) s << "; the frame has " << max_overlap_ << " nodes, nothing was counted): exact path";
    else s << "; count pass " << seconds_ * 1e3 << " ms): exact path";
    return s.str();
  }
  size_t cells = size_t(info_.nx) * info_.ny * info_.nz;
  s << "ambient grid: " << info_.nx << "x" << info_.ny << "x" << info_.nz << " cells of " << info_.origin_cell.w
    << ", K = " << info_.k_largest << ", max overlap " << max_overlap_ << ", " << cells_over_k_ << " cells over K ("
    << 100.0 * double(cells_over_k_) / double(cells) << "%), " << entries_ << " node-cell entries, "
    << double(bytes_) / (1 << 20) << " MiB on the device, built in " << seconds_ * 1e3 << " ms";
  return s.str();
}

AmbientGrid DeviceAmbientGrid::download() const
{
  AmbientGrid g;
  g.info = info_;
  g.built = built_;
  g.max_overlap = max_overlap_;
  g.cells_over_k = cells_over_k_;
  if (!built_) return g;
  size_t cells = g.cells();
  g.cell_offset.resize(cells + 1);
  g.cell_nodes.resize(entries_);
  g.cell_slot.resize(cells + 1);
  g.corners.resize(cells_over_k_ * 8);
  read_buffer(rt_, offset_.h, g.cell_offset.size() * 4, g.cell_offset.data(), "ambient grid cell offsets");
  read_buffer(rt_, list_.h, g.cell_nodes.size() * 4, g.cell_nodes.data(), "ambient grid cell node lists");
  read_buffer(rt_, slot_.h, g.cell_slot.size() * 4, g.cell_slot.data(), "ambient grid cell slots");
  read_buffer(rt_, corners_.h, g.corners.size() * 4, g.corners.data(), "ambient grid corner values");
  return g;
}

}  // namespace bc
