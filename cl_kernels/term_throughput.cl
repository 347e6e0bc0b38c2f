/* `blobcast bench throughput`: node-kernel terms per second of (a) the brute-force loop
 * (term_loop.h) and (b) the render's hot loop, field_at over a ray's node cache (ray_math.h),
 * the same source the native C++ side compiles. BC_KERNEL/BC_MODE/BC_METHOD/BC_RAY_CAPACITY
 * as for render_tiles.cl. */
#include "device_compat.h"
#include "shared_types.h"
typedef Node NodeT;
#include "field_kernels.h"
#include "ray_math.h"
#include "term_loop.h"

__kernel void brute_terms(__constant RenderParams* params, __global const float4* points,
                          __global const Node* nodes, uint node_count, __global float* out)
{
  uint i = get_global_id(0);
  float4 x = points[i];
  out[i] = brute_field(params, nodes, node_count, x.xyz);
}

/* Each ray's cache, as ray_gather fills it: the nodes whose support the ray meets. */
__kernel void gather_rays(__global const Node* nodes, uint node_count, __global const float4* dirs,
                          __global RayNode* caches, __global uint* counts)
{
  uint r = get_global_id(0);
  vec3r dir = dirs[r].xyz;
  uint n = 0;
  for (uint i = 0; i < node_count && n < BC_RAY_CAPACITY; ++i) {
    RayNode rec;
    real h;
    if (ray_node_make(&nodes[i], dir, 0, &rec, &h)) caches[r * BC_RAY_CAPACITY + n++] = rec;
  }
  counts[r] = n;
}

/* The ray's cache from gather_rays' output, as trace_ray holds it. */
void load_cache(__global const RayNode* caches, __global const uint* counts, uint r, RaySet* rs)
{
  rs->count = (int)counts[r];
  rs->streaming = 0;
  rs->evaluations = 0;
  for (int i = 0; i < rs->count; ++i) ray_cache_put(rs, i, caches[r * BC_RAY_CAPACITY + i]);
  ray_cache_mark_all_blocks(rs); /* bench throughput counts every cached term */
}

/* `evaluations` interval bounds of the field over consecutive segments of [t0, t1]. */
__kernel BC_RAY_KERNEL_ATTRIBUTES void hot_bounds(__constant RenderParams* params, __global const RayNode* caches,
                         __global const uint* counts, __global const float2* spans, uint evaluations,
                         __global float* out)
{
  uint r = get_global_id(0);
  RaySet rs;
  load_cache(caches, counts, r, &rs);
  float2 span = spans[r];
  real step = (span.y - span.x) / (real)evaluations, acc = 0;
  for (uint e = 0; e < evaluations; ++e) {
    SegmentBound b = segment_bound(params, &rs, span.x + step * (real)e, span.x + step * (real)(e + 1));
    acc += b.fhi - b.flo + 0.001f * (b.dhi - b.dlo);
  }
  out[r] = acc;
}

/* `evaluations` point evaluations of the field along each ray, spread over [t0, t1]. */
__kernel BC_RAY_KERNEL_ATTRIBUTES void hot_terms(__constant RenderParams* params, __global const RayNode* caches,
                        __global const uint* counts, __global const float2* spans, uint evaluations,
                        __global float* out)
{
  uint r = get_global_id(0);
  RaySet rs;
  load_cache(caches, counts, r, &rs);
  float2 span = spans[r];
  real step = (span.y - span.x) / (real)evaluations, acc = 0;
  for (uint e = 0; e < evaluations; ++e) {
    real g, dg;
    field_at(params, &rs, span.x + step * ((real)e + 0.5f), &g, &dg);
    acc += g + 0.001f * dg;
  }
  out[r] = acc;
}
