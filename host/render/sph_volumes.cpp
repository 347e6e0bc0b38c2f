#include "render/sph_volumes.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/parallel_rows.h"
#include "core/ray_math_cpu.h"

namespace bc {
namespace {

constexpr size_t kMaxGridCells = size_t(1) << 26;

// Particles sorted into a uniform grid of cell size R (counting sort), positions relative
// to the centroid so float keeps its precision far from the world origin.
struct SortedParticles {
  cpu64::ParticleGrid grid;
  std::vector<glm::dvec3> local;
  std::vector<uint32_t> cell_start, sorted;
};

SortedParticles sort_particles(const Scene& s)
{
  SortedParticles sp;
  const double R = s.nodes.front().radius;
  glm::dvec3 centroid(0), lo(HUGE_VAL), hi(-HUGE_VAL);
  for (const SceneNode& n : s.nodes) centroid += n.centre / double(s.nodes.size());
  for (const SceneNode& n : s.nodes) {
    glm::dvec3 x = n.centre - centroid;
    sp.local.push_back(x);
    lo = glm::min(lo, x);
    hi = glm::max(hi, x);
  }
  glm::dvec3 extent = (hi - lo) / R;
  double cells = (std::floor(extent.x) + 1) * (std::floor(extent.y) + 1) * (std::floor(extent.z) + 1);
  if (cells > double(kMaxGridCells))
    fail(s.source, ": field.mode sph: the particles span ", cells, " grid cells of the support radius ", R,
         " (limit ", kMaxGridCells, "); is the radius far too small?");
  sp.grid = {lo.x, lo.y, lo.z, R, int(extent.x) + 1, int(extent.y) + 1, int(extent.z) + 1, 1 / (R * R)};
  size_t ncells = size_t(sp.grid.nx) * sp.grid.ny * sp.grid.nz;
  std::vector<uint32_t> cell_of(sp.local.size());
  sp.cell_start.assign(ncells + 1, 0);
  for (size_t i = 0; i < sp.local.size(); ++i) {
    glm::ivec3 c = glm::clamp(glm::ivec3(glm::floor((sp.local[i] - lo) / R)), glm::ivec3(0),
                              glm::ivec3(sp.grid.nx - 1, sp.grid.ny - 1, sp.grid.nz - 1));
    cell_of[i] = uint32_t((c.z * sp.grid.ny + c.y) * sp.grid.nx + c.x);
    ++sp.cell_start[cell_of[i] + 1];
  }
  for (size_t c = 0; c < ncells; ++c) sp.cell_start[c + 1] += sp.cell_start[c];
  std::vector<uint32_t> cursor(sp.cell_start.begin(), sp.cell_start.end() - 1);
  sp.sorted.resize(sp.local.size());
  for (size_t i = 0; i < sp.local.size(); ++i) sp.sorted[cursor[cell_of[i]]++] = uint32_t(i);
  return sp;
}

RenderParams sph_kernel_params(const Scene& s)
{
  RenderParams p{};
  p.kernel_family = s.field.kernel;
  p.sharpness = float(s.field.sharpness);
  p.blinn_floor = float(std::exp(-s.field.sharpness));
  return p;
}

std::vector<double> volumes_on_host(const Scene& s, const SortedParticles& sp, int threads)
{
  RenderParams p = sph_kernel_params(s);
  std::vector<cpu64::real4> pos;
  for (const glm::dvec3& x : sp.local) pos.push_back({x.x, x.y, x.z, 0});
  std::vector<double> v(pos.size());
  constexpr size_t kBlock = 1024;  // particles a call
  parallel_rows((pos.size() + kBlock - 1) / kBlock, threads, [&](size_t block) {
    for (size_t i = block * kBlock; i < std::min(pos.size(), (block + 1) * kBlock); ++i)
      v[i] = 1 / cpu64::particle_kernel_sum(&p, sp.grid, pos.data(), sp.cell_start.data(), sp.sorted.data(),
                                            static_cast<uint32_t>(i));
  });
  return v;
}

std::vector<double> volumes_on_device(const Scene& s, const SortedParticles& sp, ClRuntime& rt)
{
  RenderParams p = sph_kernel_params(s);
  cl_program program = rt.program("sph_volumes.cl", {{"BC_KERNEL", std::to_string(p.kernel_family)},
                                                     {"BC_MODE", std::to_string(BC_MODE_SUM)},
                                                     {"BC_METHOD", std::to_string(BC_METHOD_NEWTON)}});
  ClKernel kernel = make_kernel(program, "particle_volumes");
  std::vector<float4> pos;
  for (const glm::dvec3& x : sp.local) pos.push_back({float(x.x), float(x.y), float(x.z), 0});
  cpu32::ParticleGrid g{float(sp.grid.ox), float(sp.grid.oy), float(sp.grid.oz), float(sp.grid.cell),
                        sp.grid.nx,        sp.grid.ny,        sp.grid.nz,        float(sp.grid.inv_r2)};
  uint32_t count = uint32_t(pos.size());
  const char* fewer = "use fewer particles (the scene's nodes and nodes_file, or the --particles file)";
  size_t total = 0;
  ClBuffer b_params, b_pos, b_start, b_sorted, b_out;
  make_buffer(rt, b_params, sizeof p, &p, "SPH parameters", "(a fixed size)", total);
  make_buffer(rt, b_pos, pos.size() * sizeof(float4), pos.data(), "particle positions", fewer, total);
  make_buffer(rt, b_start, sp.cell_start.size() * 4, sp.cell_start.data(), "particle grid cells", fewer, total);
  make_buffer(rt, b_sorted, sp.sorted.size() * 4, sp.sorted.data(), "sorted particles", fewer, total);
  make_buffer(rt, b_out, pos.size() * sizeof(float), nullptr, "particle volumes", fewer, total);
  set_args(kernel.h, "particle_volumes", b_params.h, b_pos.h, b_start.h, b_sorted.h, g, count, b_out.h);
  enqueue_1d_rounded(rt, kernel.h, pos.size(), 64, "particle_volumes");
  std::vector<float> out(pos.size());
  read_buffer(rt, b_out.h, out.size() * sizeof(float), out.data(), "particle volumes");
  return std::vector<double>(out.begin(), out.end());
}

}  // namespace

Scene resolve_sph_volumes(const Scene& scene, ClRuntime* runtime, double* seconds, int host_threads)
{
  if (scene.field.mode != BC_MODE_SPH) return scene;
  Scene s = scene;
  s.field.mode = BC_MODE_SUM;
  if (s.nodes.empty()) return s;
  const double R = s.nodes.front().radius;
  for (size_t i = 0; i < s.nodes.size(); ++i)
    if (std::fabs(s.nodes[i].radius - R) > 1e-9 * R)
      fail(s.source, ": nodes[", i, "]: radius ", s.nodes[i].radius, " differs from ", R,
           "; field.mode sph needs one support radius for all particles");
  auto t0 = std::chrono::steady_clock::now();
  SortedParticles sp = sort_particles(s);
  std::vector<double> v = runtime ? volumes_on_device(s, sp, *runtime) : volumes_on_host(s, sp, host_threads);
  for (size_t i = 0; i < s.nodes.size(); ++i) s.nodes[i].strength = v[i];
  if (seconds) *seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return s;
}

}  // namespace bc
