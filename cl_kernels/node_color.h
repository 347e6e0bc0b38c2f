/* Per-node colour (BC_FEATURE_NODE_COLOR, e.g. colouring particles by speed): the surface
 * colour at a point is the field-weighted blend sum K_i c_i / sum K_i of the nodes' colours.
 * Only positive contributions weigh in (a subtractive node carves, it does not tint), so the
 * blend stays inside the colours' hull. Evaluated once per hit, over the tile's list.
 * No include guard: the C++ side includes it once per precision namespace. */

BC_FN vec3r node_color_at(BC_CONSTANT const RenderParams* p, BC_GLOBAL const NodeT* nodes,
                          BC_GLOBAL const float4* colors, BC_GLOBAL const uint* list, uint count, vec3r x,
                          vec3r fallback)
{
  real weight = 0;
  vec3r sum = make_vec3r(0, 0, 0);
  for (uint i = 0; i < count; ++i) {
    uint n = list[i];
    vec3r d = x - node_centre(&nodes[n]);
    real q = dot_xyz(d, d) * nodes[n].strength_hull.w;
    if (q >= 1) continue;
    real k = nodes[n].strength_hull.x * kernel_value(p, q);
    if (!(k > 0)) continue;
    weight += k;
    sum = sum + k * make_vec3r(colors[n].x, colors[n].y, colors[n].z);
  }
  if (!(weight > 0)) return fallback;
  return (1 / weight) * sum;
}
