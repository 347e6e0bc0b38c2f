#include "bench/scale_bench.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unordered_map>

#include <unistd.h>

#include "bench/povray_peer.h"
#include "bench/split_mix.h"
#include "core/error.h"
#include "io/atomic_file.h"
#include "render/device_binning.h"
#include "render/frame_setup.h"
#include "render/renderer.h"
#include "scene/camera_framing.h"

namespace bc {
namespace {

constexpr double kDenseSpacing = 0.55;   // x R
constexpr double kDenseJitter = 0.15;    // x spacing, per axis
constexpr double kSparseVolume = 80.0;   // ball volume per node, in (R)^3 (cube of the radius)

std::vector<uint8_t> hit_mask(const RenderedImage& img)
{
  std::vector<uint8_t> m(img.pixels.size());
  for (size_t k = 0; k < m.size(); ++k)
    m[k] = img.pixels[k].status == BC_STATUS_NEWTON || img.pixels[k].status == BC_STATUS_INTERVAL;
  return m;
}

size_t mask_diff(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b)
{
  size_t d = 0;
  for (size_t k = 0; k < a.size() && k < b.size(); ++k) d += a[k] != b[k];
  return d;
}

struct Timed {
  RenderedImage best;
  double binning_seconds = 0, device_binning_seconds = 0;
  size_t tile_entries = 0, device_bytes = 0;
};

// The frame's lists built on the device instead: fastest of `repeats` after a warm-up.
double time_device_binning(ClRuntime& rt, const FrameSetup& frame, int repeats)
{
  size_t bytes = 0;
  ClBuffer params, nodes;
  make_buffer(rt, params, sizeof(RenderParams), &frame.params, "render parameters", "(a fixed size)", bytes);
  make_buffer(rt, nodes, frame.nodes.size() * sizeof(Node), frame.nodes.data(), "nodes", "use a smaller N", bytes);
  double best = 0;
  for (int r = 0; r <= repeats; ++r) {
    size_t b = bytes;
    double s = bin_on_device(rt, frame.params, params.h, nodes.h, static_cast<uint32_t>(frame.nodes.size()), b).seconds;
    if (r == 1 || (r > 1 && s < best)) best = s;  // r == 0: the warm-up
  }
  return best;
}

// brute_tile > 0: re-bin into tiles of that side (past render.tile's limit of 256; one tile
// covering the image puts every node in its list), the binning timed the same way.
Timed time_frame(DeviceRenderer& renderer, const Scene& s, int repeats, int brute_tile = 0)
{
  FrameSetup frame = prepare_frame(s);
  if (brute_tile > 0) {
    RenderParams& p = frame.params;
    p.tile_size = brute_tile;
    p.tiles_x = (p.width + brute_tile - 1) / brute_tile;
    p.tiles_y = (p.height + brute_tile - 1) / brute_tile;
    auto t0 = std::chrono::steady_clock::now();
    frame.bins = bin_nodes(p, frame.nodes64);
    frame.binning_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  Timed t;
  t.binning_seconds = frame.binning_seconds;
  t.device_binning_seconds = time_device_binning(renderer.runtime(), frame, std::max(1, repeats));
  t.tile_entries = frame.bins.node_index.size();
  t.device_bytes = sizeof(RenderParams) + frame.nodes.size() * sizeof(Node) +
                   frame.bins.offset.size() * sizeof(uint32_t) + frame.bins.node_index.size() * sizeof(uint32_t) +
                   static_cast<size_t>(frame.params.width) * frame.params.height * sizeof(PixelResult);
  renderer.render(frame);  // warm-up: the first launch builds the variant and the work-group code
  for (int r = 0; r < repeats; ++r) {
    RenderedImage img = renderer.render(frame);
    if (r == 0 || img.stats.kernel_seconds < t.best.stats.kernel_seconds) t.best = std::move(img);
  }
  return t;
}

}  // namespace

const char* layout_name(ScaleLayout layout) { return layout == ScaleLayout::Dense ? "dense" : "sparse"; }

Scene scale_scene(ScaleLayout layout, size_t n, int size, uint64_t seed)
{
  if (n == 0 || n > kMaxNodes) fail("bench scale: N = ", n, " is outside 1..", kMaxNodes);
  if (size < 1 || size > kMaxImageSide) fail("bench scale: --size ", size, " is outside 1..", kMaxImageSide);
  SplitMix rng{seed * 0x2545F4914F6CDD1Dull + static_cast<uint64_t>(n) + (layout == ScaleLayout::Sparse ? 7 : 0)};
  Scene s;
  s.source = std::string("scale ") + layout_name(layout) + " N=" + std::to_string(n);
  s.field.kernel = BC_KERNEL_BLOB;
  s.field.mode = BC_MODE_SUM;
  s.field.threshold = 0.5;
  s.nodes.reserve(n);
  if (layout == ScaleLayout::Dense) {
    size_t nx = static_cast<size_t>(std::ceil(std::cbrt(static_cast<double>(n)) - 1e-9));
    size_t nz = (n + nx * nx - 1) / (nx * nx);
    glm::dvec3 mid = 0.5 * kDenseSpacing * glm::dvec3(nx - 1.0, nx - 1.0, nz - 1.0);
    for (size_t k = 0; k < n; ++k) {
      glm::dvec3 g(static_cast<double>(k % nx), static_cast<double>((k / nx) % nx), static_cast<double>(k / (nx * nx)));
      glm::dvec3 jitter(rng.symmetric(), rng.symmetric(), rng.symmetric());
      s.nodes.push_back({kDenseSpacing * (g + kDenseJitter * jitter) - mid, 1.0, 1.0});
    }
  } else {
    double ball = std::cbrt(kSparseVolume * static_cast<double>(n));
    while (s.nodes.size() < n) {
      glm::dvec3 p(rng.symmetric(), rng.symmetric(), rng.symmetric());
      if (glm::dot(p, p) <= 1) s.nodes.push_back({ball * p, 1.0, 1.0});
    }
  }
  s.camera = frame_nodes(s.nodes);
  s.camera.width = s.camera.height = size;
  validate_scene(s);
  return s;
}

LayoutOverlap layout_overlap(const std::vector<SceneNode>& nodes, size_t samples)
{
  LayoutOverlap o;
  if (nodes.empty()) return o;
  double rmax = 0;
  for (const SceneNode& n : nodes) rmax = std::max(rmax, n.radius);
  double cell = 2 * rmax;
  auto key = [&](glm::dvec3 p, int dx, int dy, int dz) {
    auto c = [&](double v, int d) { return static_cast<uint64_t>(static_cast<int64_t>(std::floor(v / cell)) + d + (1 << 20)); };
    return (c(p.x, dx) << 42) ^ (c(p.y, dy) << 21) ^ c(p.z, dz);
  };
  std::unordered_map<uint64_t, std::vector<uint32_t>> grid;
  for (size_t i = 0; i < nodes.size(); ++i) grid[key(nodes[i].centre, 0, 0, 0)].push_back(static_cast<uint32_t>(i));
  size_t step = std::max<size_t>(1, nodes.size() / std::max<size_t>(1, samples));
  std::vector<double> cover;
  size_t overlapping = 0;
  for (size_t i = 0; i < nodes.size(); i += step) {
    const SceneNode& a = nodes[i];
    size_t covered = 0;
    bool overlaps = false;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          auto it = grid.find(key(a.centre, dx, dy, dz));
          if (it == grid.end()) continue;
          for (uint32_t j : it->second) {
            double d = glm::length(nodes[j].centre - a.centre);
            covered += d < nodes[j].radius;
            overlaps |= j != i && d < a.radius + nodes[j].radius;
          }
        }
    cover.push_back(static_cast<double>(covered));
    overlapping += overlaps;
  }
  double sum = 0;
  for (double c : cover) sum += c;
  o.mean_cover = sum / cover.size();
  std::nth_element(cover.begin(), cover.begin() + cover.size() / 2, cover.end());
  o.median_cover = cover[cover.size() / 2];
  o.overlapping_fraction = static_cast<double>(overlapping) / cover.size();
  return o;
}

double peak_resident_mib()
{
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmHWM:", 0) == 0) return std::strtod(line.c_str() + 6, nullptr) / 1024.0;
  return 0;
}

std::vector<ScaleRow> run_scale(ClRuntime& runtime, const ScaleOptions& opt)
{
  std::vector<ScaleRow> rows;
  DeviceRenderer renderer(runtime);
  std::string pov_dir = opt.povray_dir;
  if (!opt.povray.empty() && pov_dir.empty())
    pov_dir = (std::filesystem::temp_directory_path() / ("blobcast-scale-" + std::to_string(getpid()))).string();
  for (size_t n : opt.counts)
    for (ScaleLayout layout : opt.layouts) {
      Scene s = scale_scene(layout, n, opt.size);
      ScaleRow row;
      row.n = n;
      row.layout = layout;
      row.width = s.camera.width;
      row.height = s.camera.height;
      Timed tiled = time_frame(renderer, s, opt.repeats);
      const RenderStats& st = tiled.best.stats;
      row.render_ms = st.kernel_seconds * 1e3;
      row.binning_ms = tiled.binning_seconds * 1e3;
      row.device_binning_ms = tiled.device_binning_seconds * 1e3;
      row.mrays_per_s = st.rays / st.kernel_seconds * 1e-6;
      row.evaluations_per_ray = st.mean_evaluations;
      row.tile_entries = tiled.tile_entries;
      row.hits = st.hits;
      row.unresolved = st.unresolved;
      row.device_bytes = tiled.device_bytes;
      double tiled_frame_ms = row.render_ms + row.binning_ms;
      std::vector<uint8_t> mask = hit_mask(tiled.best);
      if (n <= opt.brute_max) {
        int side = std::max(s.camera.width, s.camera.height);
        Timed brute = time_frame(renderer, s, opt.repeats, (side + 15) / 16 * 16);
        row.brute = true;
        row.brute_render_ms = brute.best.stats.kernel_seconds * 1e3;
        row.brute_binning_ms = brute.binning_seconds * 1e3;
        row.brute_evaluations_per_ray = brute.best.stats.mean_evaluations;
        row.brute_ratio = (row.brute_render_ms + row.brute_binning_ms) / tiled_frame_ms;
        row.brute_mask_diff = mask_diff(mask, hit_mask(brute.best));
        row.device_bytes = std::max(row.device_bytes, brute.device_bytes);
      }
      if (!opt.povray.empty() && layout == ScaleLayout::Dense && n >= opt.povray_min) {
        if (opt.verbose) std::printf("bench scale: POV-Ray: %s...\n", s.source.c_str()), std::fflush(stdout);
        std::string dir = (std::filesystem::path(pov_dir) / (std::string(layout_name(layout)) + "_" + std::to_string(n))).string();
        PovrayRender pov = render_with_povray(opt.povray, s, dir, 2);
        row.povray = true;
        row.povray_seconds = pov.seconds;
        row.povray_ratio = pov.seconds * 1e3 / tiled_frame_ms;
        row.povray_mask_diff = mask_diff(mask, pov.hit_mask);
        for (uint8_t m : pov.hit_mask) row.povray_hits += m;
      }
      row.vm_hwm_mib = peak_resident_mib();
      if (opt.verbose) {
        std::printf("bench scale: %-6s N=%-8zu %9.2f ms  %7.2f Mrays/s  %7.2f evals/ray  binning %8.2f ms (device "
                    "%8.2f ms)  %10zu entries",
                    layout_name(layout), n, row.render_ms, row.mrays_per_s, row.evaluations_per_ray, row.binning_ms,
                    row.device_binning_ms, row.tile_entries);
        if (row.brute) std::printf("  brute %9.2f ms (x%.1f, mask diff %zu)", row.brute_render_ms + row.brute_binning_ms, row.brute_ratio, row.brute_mask_diff);
        if (row.povray) std::printf("  povray %.2f s (x%.1f, mask diff %zu)", row.povray_seconds, row.povray_ratio, row.povray_mask_diff);
        std::printf("\n");
        std::fflush(stdout);
      }
      rows.push_back(row);
    }
  return rows;
}

void print_scale_table(const std::vector<ScaleRow>& rows)
{
  std::printf("| N | layout | render ms | Mrays/s | evals/ray | binning ms | device binning ms | tile entries | VmHWM MiB | device MiB | "
              "brute ms | brute/tiled | brute mask diff | povray s | povray/blobcast | povray mask diff |\n");
  std::printf("| ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n");
  for (const ScaleRow& r : rows) {
    std::printf("| %zu | %s | %.2f | %.2f | %.2f | %.2f | %.2f | %zu | %.0f | %.1f | ", r.n, layout_name(r.layout),
                r.render_ms, r.mrays_per_s, r.evaluations_per_ray, r.binning_ms, r.device_binning_ms, r.tile_entries,
                r.vm_hwm_mib,
                r.device_bytes / (1024.0 * 1024.0));
    if (r.brute) std::printf("%.1f | %.1f | %zu | ", r.brute_render_ms + r.brute_binning_ms, r.brute_ratio, r.brute_mask_diff);
    else std::printf("– | – | – | ");
    if (r.povray) std::printf("%.2f | %.1f | %zu |\n", r.povray_seconds, r.povray_ratio, r.povray_mask_diff);
    else std::printf("– | – | – |\n");
  }
}

void write_scale_csv(const std::string& path, const std::vector<ScaleRow>& rows)
{
  std::ostringstream out;
  out << "n,layout,width,height,render_ms,mrays_per_s,evaluations_per_ray,binning_ms,device_binning_ms,tile_entries,hits,unresolved,"
         "vm_hwm_mib,device_bytes,brute_render_ms,brute_binning_ms,brute_evaluations_per_ray,brute_over_tiled,"
         "brute_mask_diff,povray_seconds,povray_over_blobcast,povray_mask_diff,povray_hits\n";
  for (const ScaleRow& r : rows) {
    out << r.n << ',' << layout_name(r.layout) << ',' << r.width << ',' << r.height << ',' << r.render_ms << ','
        << r.mrays_per_s << ',' << r.evaluations_per_ray << ',' << r.binning_ms << ',' << r.device_binning_ms << ',' << r.tile_entries << ','
        << r.hits << ',' << r.unresolved << ',' << r.vm_hwm_mib << ',' << r.device_bytes << ',';
    if (r.brute)
      out << r.brute_render_ms << ',' << r.brute_binning_ms << ',' << r.brute_evaluations_per_ray << ','
          << r.brute_ratio << ',' << r.brute_mask_diff << ',';
    else out << ",,,,,";
    if (r.povray) out << r.povray_seconds << ',' << r.povray_ratio << ',' << r.povray_mask_diff << ',' << r.povray_hits;
    else out << ",,,";
    out << '\n';
  }
  write_file_atomically(path, out.str());
}

}  // namespace bc
