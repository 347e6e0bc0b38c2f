#pragma once
// The shared structs as the host sees them: float4 laid out as OpenCL's cl_float4.
#include "device_compat.h"

struct alignas(16) float4 {
  float x, y, z, w;
};

#include "shared_types.h"
