// The host's view of the shared structs must match the device's byte for byte.
#include <cstddef>

#include "ray_math_cpu.h"

static_assert(sizeof(float4) == 16 && alignof(float4) == 16);
static_assert(sizeof(Node) == 32);
static_assert(offsetof(Node, strength_hull) == 16);
static_assert(sizeof(PixelResult) == 48);
static_assert(offsetof(PixelResult, normal_depth) == 16);
static_assert(offsetof(PixelResult, status) == 32);
static_assert(offsetof(PixelResult, flags) == 44);
static_assert(offsetof(RenderParams, light_direction) == 48);
static_assert(offsetof(RenderParams, base_color) == 48 + 32 * BC_MAX_LIGHTS);
static_assert(offsetof(RenderParams, tan_half_fov) == 48 + 32 * BC_MAX_LIGHTS + 64);
static_assert(offsetof(RenderParams, threshold) == offsetof(RenderParams, tan_half_fov) + 32);
static_assert(offsetof(RenderParams, kernel_family) == offsetof(RenderParams, threshold) + 16);
static_assert(offsetof(RenderParams, interval_budget) == offsetof(RenderParams, kernel_family) + 16);
static_assert(sizeof(RenderParams) == offsetof(RenderParams, interval_budget) + 16);
static_assert(sizeof(RenderParams) % 16 == 0);
static_assert(sizeof(bc::cpu32::ParticleGrid) == 32);  // a kernel argument of sph_volumes.cl
static_assert(offsetof(bc::cpu32::ParticleGrid, nx) == 16);
static_assert(sizeof(AmbientGridInfo) == 32);  // a __constant buffer of ambient_grid.cl and render_ambient.cl
static_assert(offsetof(AmbientGridInfo, nx) == 16 && offsetof(AmbientGridInfo, k_largest) == 28);
