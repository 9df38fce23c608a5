// vb_bake.cl: entry kernels. Everything they evaluate comes from the headers and -D options.
// Output layout of dense bakes: out[(x*ny + y)*nz + z], i.e. a C-ordered numpy array indexed
// [x, y, z] (what OpenVDB's copyFromArray expects); gradients interleave 3 floats per voxel.
#include "vb_fractal.h"

// World position of the centre of voxel `ijk`: origin + ijk * voxel_size, one rounding per axis,
// shared by every bake so that dense, sparse and streamed bakes agree bit for bit.
inline float3 vb_voxel_center(int4 ijk, float4 origin, float voxel_size) {
    return fma(convert_float3(ijk.xyz), (float3)(voxel_size), origin.xyz);
}

__kernel void vb_bake_dense(__global float* out, __global const vb_noise_params* params,
                            vb_tables_ptr tables, float4 origin, float voxel_size,
                            int4 index_min, int4 dims) {
    int z = get_global_id(0), y = get_global_id(1), x = get_global_id(2);
    vb_noise_params P = *params;
    float3 p = vb_voxel_center(index_min + (int4)(x, y, z, 0), origin, voxel_size);
    out[((size_t)x * dims.y + y) * dims.z + z] = vb_noise(p, &P, tables);
}

__kernel void vb_bake_dense_d(__global float* out, __global float* out_gradient,
                              __global const vb_noise_params* params, vb_tables_ptr tables,
                              float4 origin, float voxel_size, int4 index_min, int4 dims) {
    int z = get_global_id(0), y = get_global_id(1), x = get_global_id(2);
    vb_noise_params P = *params;
    float3 p = vb_voxel_center(index_min + (int4)(x, y, z, 0), origin, voxel_size);
    float4 f = vb_noise_d(p, &P, tables);
    size_t at = ((size_t)x * dims.y + y) * dims.z + z;
    out[at] = f.x;
    vstore3(f.yzw, at, out_gradient);
}

// Arbitrary points: xyz[3*i .. 3*i+2] in world units.
__kernel void vb_eval_points(__global float* out, __global const float* xyz,
                             __global const vb_noise_params* params, vb_tables_ptr tables, int count) {
    int i = get_global_id(0);
    if (i >= count) return;
    vb_noise_params P = *params;
    out[i] = vb_noise(vload3(i, xyz), &P, tables);
}

__kernel void vb_eval_points_d(__global float* out, __global float* out_gradient,
                               __global const float* xyz, __global const vb_noise_params* params,
                               vb_tables_ptr tables, int count) {
    int i = get_global_id(0);
    if (i >= count) return;
    vb_noise_params P = *params;
    float4 f = vb_noise_d(vload3(i, xyz), &P, tables);
    out[i] = f.x;
    vstore3(f.yzw, i, out_gradient);
}
