/* The brute-force node-term loop, F(x) = sum_i s_i k(|x - c_i|^2 / R_i^2) over every node:
 * the yardstick `blobcast bench throughput` runs natively (C++, -O3 -march=native) and on the
 * device, against the render's hot loop (field_at over a ray's node cache, ray_math.h).
 * No include guard: the C++ side includes it once per namespace. */

BC_FN real brute_field(BC_CONSTANT const RenderParams* p, BC_GLOBAL const NodeT* nodes, uint count, vec3r x)
{
  real sum = 0;
  for (uint i = 0; i < count; ++i) {
    vec3r d = x - node_centre(&nodes[i]);
    real q = dot_xyz(d, d) * nodes[i].strength_hull.w;
    sum += nodes[i].strength_hull.x * kernel_value(p, q);
  }
  return sum;
}
