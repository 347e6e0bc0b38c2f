#include "render/ambient_render.h"

#include <algorithm>
#include <chrono>

#include "core/error.h"
#include "core/parallel_rows.h"

namespace bc {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

constexpr int kRowsPerDispatch = 128;  // short launches (GPU watchdogs), as render_tiles

}  // namespace

AmbientOptions ambient_options(const FrameSetup& frame, bool force)
{
  AmbientOptions o;
  o.k_largest = frame.k_largest;
  o.resolution = frame.ambient_resolution;
  o.force = force;
  return o;
}

RenderedImage render_on_ambient_grid(ClRuntime& rt, const FrameSetup& fs, const DeviceAmbientGrid& grid)
{
  if (!grid.built()) fail("render_on_ambient_grid: the ambient grid was not built (no cell over K)");
  const RenderParams& p = fs.params;
  auto t_build = Clock::now();
  cl_program program = rt.program("render_ambient.cl", ambient_defines(fs, grid.info().k_largest));
  double build_seconds = seconds_since(t_build);
  ClKernel kernel = make_kernel(program, "render_ambient");
  auto t0 = Clock::now();
  size_t pixels = size_t(p.width) * p.height;
  RenderedImage img;
  img.width = p.width;
  img.height = p.height;
  img.pixels.resize(pixels);
  ClBuffer out;
  size_t device_bytes = grid.device_bytes();
  make_buffer(rt, out, pixels * sizeof(PixelResult), nullptr, "pixel results",
              "render a smaller image (camera.width, camera.height)", device_bytes);
  set_args(kernel.h, "render_ambient", grid.params(), grid.info_buffer(), grid.nodes(), grid.cell_offset(),
           grid.cell_nodes(), grid.cell_slot(), grid.corners(), out.h);
  for (int row = 0; row < p.height; row += kRowsPerDispatch) {
    size_t rows = size_t(std::min(kRowsPerDispatch, p.height - row));
    size_t offset[2] = {0, size_t(row)};
    size_t global[2] = {size_t(p.width), rows};
    cl_check(clEnqueueNDRangeKernel(rt.queue(), kernel.h, 2, offset, global, nullptr, 0, nullptr, nullptr),
             "clEnqueueNDRangeKernel(render_ambient)");
  }
  read_buffer(rt, out.h, pixels * sizeof(PixelResult), img.pixels.data(), "render_ambient pixel results");
  double kernel_seconds = seconds_since(t0);
  img.stats = summarize(img.pixels);
  img.stats.kernel_seconds = kernel_seconds;
  img.stats.build_seconds = build_seconds;
  img.stats.binning_seconds = 0;  // the tile lists are not used: the grid is this path's binning
  img.stats.tile_entries = grid.entries();
  img.stats.ambient_build_seconds = grid.seconds();
  img.stats.ambient_summary = grid.summary();
  return img;
}

AmbientRender render_with_ambient_grid(ClRuntime& rt, const FrameSetup& fs, bool force)
{
  AmbientRender r;
  if (fs.k_largest <= 0 && !force) return r;
  // The grid is built from the host's camera-relative nodes and shades with the material's colour.
  if (fs.device_nodes)
    fail("render.k_largest: the ambient grid needs the nodes on the host; it does not support nodes that live on "
         "the device (set render.k_largest to 0)");
  if (fs.has_node_colors())
    fail("render.k_largest: the ambient grid shades with material.color only; it does not support per-node "
         "colours (material.color_by; set render.k_largest to 0)");
  DeviceAmbientGrid grid(rt, fs, ambient_options(fs, force));
  r.summary = grid.summary();
  r.grid_seconds = grid.seconds();
  if (!grid.built()) return r;
  r.used = true;
  r.image = render_on_ambient_grid(rt, fs, grid);
  return r;
}

ReferenceImage render_ambient_reference(const FrameSetup& fs, const AmbientGrid& grid, int threads)
{
  if (!grid.built) fail("render_ambient_reference: the ambient grid was not built (no cell over K)");
  const RenderParams& p = fs.params;
  ReferenceImage ref;
  ref.image.width = p.width;
  ref.image.height = p.height;
  size_t pixels = size_t(p.width) * p.height;
  ref.image.pixels.resize(pixels);
  ref.depth.resize(pixels);
  auto t0 = Clock::now();
  parallel_rows(static_cast<size_t>(p.height), threads, [&](size_t row) {
    const int j = static_cast<int>(row);
    for (int i = 0; i < p.width; ++i) {
      cpu32::vec3r dir = cpu32::camera_ray(&p, i, j);
      cpu32::RayResult r = cpu32::ambient_trace_ray(&p, &grid.info, fs.nodes.data(), grid.cell_offset.data(),
                                                    grid.cell_nodes.data(), grid.cell_slot.data(),
                                                    grid.corners.data(), dir);
      size_t k = size_t(j) * p.width + i;
      ref.image.pixels[k] = cpu32::pixel_result(r, cpu32::shade(&p, r, dir));
      ref.depth[k] = r.t;
    }
  });
  ref.image.stats = summarize(ref.image.pixels);
  ref.image.stats.kernel_seconds = seconds_since(t0);
  return ref;
}

double ambient_field_at(const FrameSetup& fs, const AmbientGrid& grid, glm::dvec3 x)
{
  if (!grid.built) fail("ambient_field_at: the ambient grid was not built (no cell over K)");
  return cpu32::ambient_field_value(&fs.params, &grid.info, fs.nodes.data(), grid.cell_offset.data(),
                                    grid.cell_nodes.data(), grid.cell_slot.data(), grid.corners.data(),
                                    cpu32::vec3r(float(x.x), float(x.y), float(x.z)));
}

RenderedImage render_host_reference(const FrameSetup& frame)
{
  if (frame.k_largest <= 0) return render_reference(frame, Precision::Double, false).image;
  AmbientGrid grid = build_ambient_grid_host(frame, ambient_options(frame));
  std::string line = "ambient grid (host reference): ";
  RenderedImage img;
  if (grid.built) {
    img = render_ambient_reference(frame, grid).image;
    line += std::to_string(grid.info.nx) + "x" + std::to_string(grid.info.ny) + "x" + std::to_string(grid.info.nz) +
            " cells, K = " + std::to_string(grid.info.k_largest) + ", " + std::to_string(grid.cells_over_k) +
            " cells over K (float)";
  } else {
    img = render_reference(frame, Precision::Double, false).image;
    line += "not needed (max overlap " + std::to_string(grid.max_overlap) + " <= K = " +
            std::to_string(grid.info.k_largest) + "): exact path";
  }
  img.stats.ambient_summary = line;
  return img;
}

}  // namespace bc
