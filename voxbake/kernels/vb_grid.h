// vb_grid.h: voxel centres. Shared by every bake so that dense, sparse and streamed bakes of
// noises and textures agree bit for bit.
#pragma once
#include "vb_inline.h"

// World position of the centre of voxel `ijk`: ijk * voxel_size + origin, per axis.
VB_INLINE float3 vb_voxel_center(int4 ijk, float4 origin, float voxel_size) {
    return vb_mul_add3(convert_float3(ijk.xyz), (float3)(voxel_size), origin.xyz);
}
