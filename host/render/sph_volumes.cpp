#include "render/sph_volumes.h"

#include <chrono>
#include <cmath>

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

std::vector<double> volumes_on_host(const Scene& s, const SortedParticles& sp)
{
  RenderParams p = sph_kernel_params(s);
  std::vector<cpu64::real4> pos;
  for (const glm::dvec3& x : sp.local) pos.push_back({x.x, x.y, x.z, 0});
  std::vector<double> v(pos.size());
  for (uint32_t i = 0; i < pos.size(); ++i)
    v[i] = 1 / cpu64::particle_kernel_sum(&p, sp.grid, pos.data(), sp.cell_start.data(), sp.sorted.data(), i);
  return v;
}

std::vector<double> volumes_on_device(const Scene& s, const SortedParticles& sp, ClRuntime& rt)
{
  RenderParams p = sph_kernel_params(s);
  cl_program program = rt.program("sph_volumes.cl", {{"BC_KERNEL", std::to_string(p.kernel_family)},
                                                     {"BC_MODE", std::to_string(BC_MODE_SUM)},
                                                     {"BC_METHOD", std::to_string(BC_METHOD_NEWTON)}});
  cl_int err = CL_SUCCESS;
  cl_kernel kernel = clCreateKernel(program, "particle_volumes", &err);
  cl_check(err, "clCreateKernel(particle_volumes)");
  std::vector<float4> pos;
  for (const glm::dvec3& x : sp.local) pos.push_back({float(x.x), float(x.y), float(x.z), 0});
  cpu32::ParticleGrid g{float(sp.grid.ox), float(sp.grid.oy), float(sp.grid.oz), float(sp.grid.cell),
                        sp.grid.nx,        sp.grid.ny,        sp.grid.nz,        float(sp.grid.inv_r2)};
  uint32_t count = uint32_t(pos.size());
  std::vector<cl_mem> buffers;
  auto buffer = [&](size_t bytes, const void* data, const char* what) {
    cl_mem m = clCreateBuffer(rt.context(), data ? CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR : CL_MEM_WRITE_ONLY, bytes,
                              const_cast<void*>(data), &err);
    if (err != CL_SUCCESS) {
      for (cl_mem b : buffers) clReleaseMemObject(b);
      clReleaseKernel(kernel);
      fail("OpenCL: clCreateBuffer for ", what, " (", bytes, " bytes) failed with ", cl_error_name(err), " (", err, ")");
    }
    buffers.push_back(m);
    return m;
  };
  cl_mem b_params = buffer(sizeof p, &p, "SPH parameters");
  cl_mem b_pos = buffer(pos.size() * sizeof(float4), pos.data(), "particle positions");
  cl_mem b_start = buffer(sp.cell_start.size() * 4, sp.cell_start.data(), "particle grid cells");
  cl_mem b_sorted = buffer(sp.sorted.size() * 4, sp.sorted.data(), "sorted particles");
  cl_mem b_out = buffer(pos.size() * sizeof(float), nullptr, "particle volumes");
  std::vector<float> out(pos.size());
  cl_int status = CL_SUCCESS;
  status |= clSetKernelArg(kernel, 0, sizeof(cl_mem), &b_params);
  status |= clSetKernelArg(kernel, 1, sizeof(cl_mem), &b_pos);
  status |= clSetKernelArg(kernel, 2, sizeof(cl_mem), &b_start);
  status |= clSetKernelArg(kernel, 3, sizeof(cl_mem), &b_sorted);
  status |= clSetKernelArg(kernel, 4, sizeof(g), &g);
  status |= clSetKernelArg(kernel, 5, sizeof(count), &count);
  status |= clSetKernelArg(kernel, 6, sizeof(cl_mem), &b_out);
  size_t global = (pos.size() + 63) / 64 * 64;
  if (status == CL_SUCCESS)
    status = clEnqueueNDRangeKernel(rt.queue(), kernel, 1, nullptr, &global, nullptr, 0, nullptr, nullptr);
  if (status == CL_SUCCESS)
    status = clEnqueueReadBuffer(rt.queue(), b_out, CL_TRUE, 0, out.size() * sizeof(float), out.data(), 0, nullptr, nullptr);
  for (cl_mem b : buffers) clReleaseMemObject(b);
  clReleaseKernel(kernel);
  cl_check(status, "particle_volumes (set arguments, enqueue or read back)");
  return std::vector<double>(out.begin(), out.end());
}

}  // namespace

Scene resolve_sph_volumes(const Scene& scene, ClRuntime* runtime, double* seconds)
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
  std::vector<double> v = runtime ? volumes_on_device(s, sp, *runtime) : volumes_on_host(s, sp);
  for (size_t i = 0; i < s.nodes.size(); ++i) s.nodes[i].strength = v[i];
  if (seconds) *seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return s;
}

}  // namespace bc
