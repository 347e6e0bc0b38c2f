/* Structs and enums shared by host and device, declared once.
 * Only 32-bit scalars and float4: float3 is 16 bytes on the device but 12 on the host.
 * host/core/shared_types_check.cpp static_asserts every size and offset. */
#ifndef BC_SHARED_TYPES_H
#define BC_SHARED_TYPES_H

/* The variant and status lists, each written once as X(ID, number, "name in scene files")
 * (statuses have no names): the enums below and the host's name tables (host/scene/scene.cpp)
 * are generated from them, and a switch over an enum lists every entry (-Werror=switch, no
 * default). The numbers are stable: build-time defines (BC_KERNEL, BC_MODE, BC_METHOD) and the
 * int and uint fields of RenderParams and PixelResult, which keep their 32-bit types. */

/* Kernel families, named in scene files. */
#define BC_KERNEL_LIST(X) \
  X(POLY6, 0, "poly6")    \
  X(BLOB, 1, "blob")      \
  X(WYVILL, 2, "wyvill")  \
  X(CUBIC, 3, "cubic")    \
  X(BLINN, 4, "blinn")

/* Field modes: F = sum K (poster eq. 1) or F = sum K^2 / sum K (eq. 2). sph is scene level
 * only: splashsurf's SPH level set, rendered as sum once each particle's strength is its
 * normalised volume (host/render/sph_volumes.h). */
#define BC_MODE_LIST(X) \
  X(SUM, 0, "sum")      \
  X(RATIO, 1, "ratio")  \
  X(SPH, 2, "sph")

/* Root-finding methods. */
#define BC_METHOD_LIST(X)                   \
  X(NEWTON, 0, "newton")                    \
  X(NEWTON_INTERVAL, 1, "newton+interval")  \
  X(INTERVAL, 2, "interval")

/* Per-pixel status (no names: it is a number in the EXR and the statistics). */
#define BC_STATUS_LIST(X) \
  X(MISS, 0)              \
  X(NEWTON, 1)     /* hit found by Newton (certified first when the method is newton+interval) */ \
  X(INTERVAL, 2)   /* hit isolated by the interval search */                                   \
  X(UNRESOLVED, 3) /* the interval search ran out of budget: counted, never hidden */

#define BC_KERNEL_ENUMERATOR(id, number, name) BC_KERNEL_##id = number,
#define BC_MODE_ENUMERATOR(id, number, name) BC_MODE_##id = number,
#define BC_METHOD_ENUMERATOR(id, number, name) BC_METHOD_##id = number,
#define BC_STATUS_ENUMERATOR(id, number) BC_STATUS_##id = number,
typedef enum { BC_KERNEL_LIST(BC_KERNEL_ENUMERATOR) } KernelFamily;
typedef enum { BC_MODE_LIST(BC_MODE_ENUMERATOR) } FieldMode;
typedef enum { BC_METHOD_LIST(BC_METHOD_ENUMERATOR) } RootMethod;
typedef enum { BC_STATUS_LIST(BC_STATUS_ENUMERATOR) } PixelStatus;
#undef BC_KERNEL_ENUMERATOR
#undef BC_MODE_ENUMERATOR
#undef BC_METHOD_ENUMERATOR
#undef BC_STATUS_ENUMERATOR

/* Pixel flags. */
#define BC_FLAG_FELL_BACK 1u   /* the ray left Newton for the interval search */
#define BC_FLAG_STREAMED 2u    /* more nodes on the ray than the ray cache holds: evaluated from the tile list */
#define BC_FLAG_UNCERTIFIED 4u /* the interval search skipped a segment at hit_tolerance it could not exclude */

#define BC_MAX_LIGHTS 4

typedef struct {
  float4 centre_radius; /* xyz: centre relative to the camera (the local origin), w: support radius R */
  float4 strength_hull; /* x: strength s, y: hull radius (the surface lies inside the hulls),
                           z: solo-surface radius where s*k(q) = T (0: none), w: 1/R^2 */
} Node;

typedef struct {
  float4 forward;  /* camera basis, unit vectors (w unused) */
  float4 right;
  float4 up;
  float4 light_direction[BC_MAX_LIGHTS]; /* unit, pointing towards the light */
  float4 light_color[BC_MAX_LIGHTS];
  float4 base_color;
  float4 ambient_color;
  float4 background_top;
  float4 background_bottom;

  float tan_half_fov;
  float aspect;
  int width;
  int height;

  int tile_size;
  int tiles_x;
  int tiles_y;
  int light_count;

  float threshold;        /* T */
  float sharpness;        /* a, for blinn */
  float newton_tolerance; /* absolute, in scene units: |dt| below it ends Newton */
  float hit_tolerance;    /* absolute: width of the bracket the interval search refines a root to */

  int kernel_family;      /* BC_KERNEL_* (the device uses the build-time define) */
  int field_mode;         /* BC_MODE_* */
  int method;             /* BC_METHOD_* */
  int max_newton_iterations;

  int interval_budget;    /* bound evaluations a ray may spend in the interval search */
  float specular;
  float shininess;
  float blinn_floor;      /* e^(-a): blinn's value at q = 1, subtracted so k(1) = 0 */
} RenderParams;

typedef struct {
  float4 rgba;         /* shaded colour, alpha = 1 on a hit */
  float4 normal_depth; /* xyz: unit outward world normal, w: distance t along the unit ray */
  uint status;         /* BC_STATUS_* */
  uint newton_iterations;
  uint field_evaluations; /* point evaluations plus interval-bound evaluations */
  uint flags;          /* BC_FLAG_* */
} PixelResult;

/* The ambient grid of render.k_largest (cl_kernels/ambient_field.h): a uniform grid over the
 * nodes' supports, camera-relative like the nodes. */
typedef struct {
  float4 origin_cell; /* xyz: the grid's lowest corner, w: the cell side h */
  int nx, ny, nz;     /* cells per axis */
  int k_largest;      /* K: each cell sums its K largest contributions exactly */
} AmbientGridInfo;

#endif
