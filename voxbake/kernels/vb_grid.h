// vb_grid.h: voxel centres. Shared by every bake so that dense, sparse and streamed bakes of
// noises and textures agree bit for bit.
#pragma once
#include "vb_inline.h"

// World position of the centre of voxel `ijk`: ijk * voxel_size + origin, per axis.
VB_INLINE float3 vb_voxel_center(int4 ijk, float4 origin, float voxel_size) {
    return vb_mul_add3(convert_float3(ijk.xyz), (float3)(voxel_size), origin.xyz);
}

// Per-voxel brick kernels run on global size (8, 8, 8 * bricks): work-item (z, y, 8 b + x) is
// voxel (x, y, z) of brick b (brick_origins[b] its first voxel, a multiple of 8). Returns the
// voxel's grid index; `*at` is its offset in the [brick, x, y, z] output, ((b*8 + x)*8 + y)*8 + z.
VB_INLINE int4 vb_brick_voxel(__global const int4* brick_origins, size_t* at) {
    int z = get_global_id(0), y = get_global_id(1), xb = get_global_id(2);
    int b = xb >> 3, x = xb & 7;
    *at = (((size_t)b * 8 + x) * 8 + y) * 8 + z;
    return brick_origins[b] + (int4)(x, y, z, 0);
}

// The work-item of the point kernels, whose items run in rows of get_global_size(0) (a
// multiple of the group) along dimension 1 (voxbake.bake.points.point_launch): each dimension
// stays under 65,536 items, where PoCL compiled a second variant of each kernel (its
// "smallgrid" specialization holds only below).
VB_INLINE int vb_point_item(void) { return (int)(get_global_id(1) * get_global_size(0) + get_global_id(0)); }
