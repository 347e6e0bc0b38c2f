/* The tile's node list staged in local memory by its work-group (render_tiles.cl with
 * BC_TILE_STAGE_CAPACITY, host/render/kernel_layout.cpp chooses it per device). Every
 * work-item copies a share of the list's nodes and their depth keys; then each
 * ray's entry scan and gathers (tile_scan.inc) read the copy. Where an implementation
 * vectorises across work-items, the rays of one vector walk the list in step, so the copy's
 * entry i is one load for them all, where the list in global memory costs a load of the index
 * and a gather of the node per ray; and the key is computed once per tile, not once per ray.
 * A list longer than the capacity is not staged: that tile's rays read the global list. */
#ifndef BC_TILE_STAGE_H
#define BC_TILE_STAGE_H

#if defined(__OPENCL_VERSION__) && defined(BC_TILE_STAGE_CAPACITY)
#define BC_TILE_STAGING 1

typedef struct {
  __local const Node* nodes;
  __local const float* key;   /* dot(centre, forward) - R: the depth where the support begins */
} TileStage;

/* Copies the list into the stage when it fits, with every work-item of the group taking part
 * (all of them must call this: it holds the barrier); returns whether it did. */
static inline int stage_tile(__global const Node* nodes, __global const uint* list, uint count, float3 forward,
                      __local Node* stage_nodes, __local float* stage_key, TileStage* stage)
{
  int fits = count <= BC_TILE_STAGE_CAPACITY;
  if (fits) {
    uint size = get_local_size(0) * get_local_size(1);
    for (uint k = get_local_id(1) * get_local_size(0) + get_local_id(0); k < count; k += size) {
      Node n = nodes[list[k]];
      stage_nodes[k] = n;
      stage_key[k] = dot_xyz(n.centre_radius.xyz, forward) - n.centre_radius.w;
    }
  }
  barrier(CLK_LOCAL_MEM_FENCE);
  stage->nodes = stage_nodes;
  stage->key = stage_key;
  return fits;
}
#endif

#endif
