// vb_bake.cl: entry kernels. Everything they evaluate comes from the headers and -D options.
// Output layout of dense bakes: out[(x*ny + y)*nz + z], i.e. a C-ordered numpy array indexed
// [x, y, z] (what OpenVDB's copyFromArray expects); gradients interleave 3 floats per voxel.
// Grid kernels locate voxels exactly through `lattice` (vb_octave_lattice per octave, made by
// the host from the float64 grid origin and voxel size); warped builds (-DVB_WARP) read the warp
// off the table's warp entries too, and evaluate the sum at the moved points, which leave the
// grid: the float voxel centres origin + index * voxel_size plus the warp, the row kernels VB_W
// of them at once (vb_lanes.h).
// -DVB_KERNELS=<mask> picks the kernels a program holds (PoCL compiles every kernel of a
// program): 1 dense rows (and runs), 2 and 4 one voxel per work-item, value and value+gradient (the
// scalar twins the tests hold the rows and lanes to), 8 float points, 16 brick rows (and runs)
// (-DVB_W=8), 32 dense gradient rows, 64 brick gradient rows (and runs; -DVB_W=8); default all. On a
// 16-lane device voxbake builds 80 at VB_W=8 and 47 at VB_W=16, so sparse and dense bakes
// share one build of the kernels that do not depend on VB_W; on an 8-lane device one program
// of all (127).
#ifndef VB_KERNELS
#define VB_KERNELS 127
#endif
#include "vb_fractal.h"

#include "vb_grid.h"
#include "vb_zrows.h"

// F (and with _d its gradient) at grid voxel ijk through the exact lattice table; in warped
// builds the warp is read off the table and the sum taken at the moved float point (the voxel's
// float centre plus the warp).
VB_INLINE float vb_grid_noise(int4 ijk, __global const vb_octave_lattice* lattice, float4 origin,
                              float voxel_size, const vb_noise_params* P, vb_tables_ptr T) {
    vb_voxel p = {ijk, lattice};
#ifdef VB_WARP
    return vb_noise_warped_lat(p, vb_voxel_center(ijk, origin, voxel_size), P, T);
#else
    return vb_noise_lat(p, P, T);
#endif
}
VB_INLINE float4 vb_grid_noise_d(int4 ijk, __global const vb_octave_lattice* lattice, float4 origin,
                                 float voxel_size, const vb_noise_params* P, vb_tables_ptr T) {
    vb_voxel p = {ijk, lattice};
#ifdef VB_WARP
    return vb_noise_warped_lat_d(p, vb_voxel_center(ijk, origin, voxel_size), P, T);
#else
    return vb_noise_lat_d(p, P, T);
#endif
}

// F on a row of grid voxels (vb_row): the lattice rows, in warped builds the warp's rows and
// the sum at the moved points, VB_W at once (vb_lanes.h); the values of vb_grid_noise voxel by
// voxel.
VB_INLINE vb_fw vb_grid_noise_row(vb_row p, float4 origin, float voxel_size, const vb_noise_params* P,
                                  vb_tables_ptr T) {
#ifdef VB_WARP
    return vb_noise_warped_row(p, vb_row_centers(p, origin, voxel_size), P, T);
#else
    return vb_noise_row(p, P, T);
#endif
}

#if VB_KERNELS & 2
__kernel void vb_bake_dense(__global float* out, __global const vb_noise_params* params,
                            vb_tables_ptr tables, __global const vb_octave_lattice* lattice,
                            float4 origin, float voxel_size, int4 index_min, int4 dims) {
    int z = get_global_id(0), y = get_global_id(1), x = get_global_id(2);
    if (z >= dims.z) return;  // padding: z padded to whole groups (voxel_launch)
    vb_noise_params P = *params;
    float v = vb_grid_noise(index_min + (int4)(x, y, z, 0), lattice, origin, voxel_size, &P, tables);
    out[((size_t)x * dims.y + y) * dims.z + z] = v;
}
#endif

#if VB_KERNELS & 1
// One work-item bakes VB_W voxels along z with the row functions; same values as vb_bake_dense.
__kernel void vb_bake_dense_rows(__global float* restrict out, __global const vb_noise_params* params,
                                 vb_tables_ptr tables, __global const vb_octave_lattice* lattice,
                                 float4 origin, float voxel_size, int4 index_min, int4 dims) {
    size_t at;
    int lanes;
    vb_row p = vb_dense_row(index_min, dims, lattice, &at, &lanes);
    vb_noise_params P = *params;
    vb_store_row(vb_grid_noise_row(p, origin, voxel_size, &P, tables), out, at, lanes);
}
#endif

// Perlin noise (2002, 1985), tricubic value noise and their sums on runs of rows (vb_run.h:
// vb_dense_run gives the launch), where rows share cells (VB_SHARE_CELLS); same values as
// vb_bake_dense_rows; without a period or warp, any sum (voxbake.bake.dense.takes_runs).
#if (VB_KERNELS & 1) && VB_W == 8 && !defined(VB_PERIODIC) && !defined(VB_WARP) && VB_CAT(VB_RUNS_, VB_BASIS) && \
    VB_SHARE_CELLS
#include "vb_run.h"
__kernel void vb_bake_dense_runs(__global float* restrict out, __global const vb_noise_params* params,
                                 vb_tables_ptr tables, __global const vb_octave_lattice* lattice,
                                 float4 origin, float voxel_size, int4 index_min, int4 dims) {
    size_t at;
    int rows, z;
    vb_noise_params P;
    vb_fw value[VB_RUN_ROWS];
    vb_run_noise(index_min, dims, params, tables, lattice, &at, &rows, &z, &P, value);
    for (int r = 0; r < rows; ++r) vb_store_row(P.amplitude * value[r], out, at + r * VB_W, vb_run_lanes(dims, z, r));
}
#endif

#if VB_KERNELS & 4
__kernel void vb_bake_dense_d(__global float* out, __global float* out_gradient,
                              __global const vb_noise_params* params, vb_tables_ptr tables,
                              __global const vb_octave_lattice* lattice,
                              float4 origin, float voxel_size, int4 index_min, int4 dims) {
    int z = get_global_id(0), y = get_global_id(1), x = get_global_id(2);
    if (z >= dims.z) return;  // padding, as vb_bake_dense
    vb_noise_params P = *params;
    float4 f = vb_grid_noise_d(index_min + (int4)(x, y, z, 0), lattice, origin, voxel_size, &P, tables);
    size_t at = ((size_t)x * dims.y + y) * dims.z + z;
    out[at] = f.x;
    vstore3(f.yzw, at, out_gradient);
}
#endif

// Value and gradient (3 floats per voxel, interleaved) of a row of VB_W voxels along z: the
// values of vb_bake_dense_d.
VB_INLINE void vb_store_dual_row(vb_row_dual f, __global float* out, __global float* out_gradient,
                                 size_t at, int lanes) {
    vb_store_row(f.v, out, at, lanes);
    vb_store_row3(f.x, f.y, f.z, out_gradient, at, lanes);
}

#if VB_KERNELS & 8
// Arbitrary points: xyz[3*i .. 3*i+2] in world units (float points, no lattice table), VB_W
// consecutive points per work-item (vb_point_lanes, vb_lanes.h).
__kernel void vb_eval_points(__global float* out, __global const float* xyz,
                             __global const vb_noise_params* params, vb_tables_ptr tables, int count) {
    int first = vb_point_item() * VB_W, lanes;
    vb_pw p = vb_point_lanes(xyz, first, count, &lanes);
    vb_noise_params P = *params;
    vb_store_row(vb_noise_lanes(p, &P, tables), out, first, lanes);
}

#ifdef VB_WARP
// One point per work-item (vb_noise; with `gradient`, vb_noise_d and its gradient too): the
// twin that warped point lanes (vb_eval_points, vb_eval_points_d) are held to bit for bit; no
// evaluation launches it. (Unwarped builds' vb_eval_points_d is this for them.)
__kernel void vb_eval_points_scalar(__global float* out, __global float* out_gradient, __global const float* xyz,
                                    __global const vb_noise_params* params, vb_tables_ptr tables, int count,
                                    int gradient) {
    int i = vb_point_item();
    if (i >= count) return;
    vb_noise_params P = *params;
    if (gradient) {
        float4 f = vb_noise_d(vload3(i, xyz), &P, tables);
        out[i] = f.x;
        vstore3(f.yzw, i, out_gradient);
    } else {
        out[i] = vb_noise(vload3(i, xyz), &P, tables);
    }
}
#endif

// Value and gradient at points: one point per work-item, or in warped builds VB_W points per
// work-item as vb_eval_points (the lanes' dual numbers, vb_noise_lanes_d).
__kernel void vb_eval_points_d(__global float* out, __global float* out_gradient,
                               __global const float* xyz, __global const vb_noise_params* params,
                               vb_tables_ptr tables, int count) {
    vb_noise_params P = *params;
#ifdef VB_WARP
    int first = vb_point_item() * VB_W, lanes;
    vb_pw p = vb_point_lanes(xyz, first, count, &lanes);
    vb_store_dual_row(vb_noise_lanes_d(p, &P, tables), out, out_gradient, first, lanes);
#else
    int i = vb_point_item();
    if (i >= count) return;
    float4 f = vb_noise_d(vload3(i, xyz), &P, tables);
    out[i] = f.x;
    vstore3(f.yzw, i, out_gradient);
#endif
}
#endif

#if VB_KERNELS & 16
// Sparse bakes: 8^3 bricks aligned with OpenVDB leaf nodes. brick_origins[b] is the index of a
// brick's first voxel (a multiple of 8). Build with -DVB_W=8: one work-item is one 8-voxel row
// along z (vb_brick_row). Output: out[((b*8 + x)*8 + y)*8 + z], i.e. a C-ordered (bricks, 8, 8, 8) array
// indexed [brick, x, y, z]; same values as the dense kernels at the same voxel indices.
__kernel void vb_bake_bricks(__global float* restrict out, __global const int4* restrict brick_origins,
                             __global const vb_noise_params* params, vb_tables_ptr tables,
                             __global const vb_octave_lattice* lattice, float4 origin, float voxel_size) {
    size_t at;
    vb_row p = vb_brick_row(brick_origins, lattice, &at);
    vb_noise_params P = *params;
    vb_store_w(vb_grid_noise_row(p, origin, voxel_size, &P, tables), 0, out + at);
}
#endif

#if (VB_KERNELS & 16) && VB_W == 8 && !defined(VB_PERIODIC) && !defined(VB_WARP) && VB_CAT(VB_RUNS_, VB_BASIS) && \
    VB_SHARE_CELLS
// The bricks of a column on runs of rows (vb_run.h: vb_brick_run gives the launch), where
// vb_bake_dense_runs runs: a run's rows share the columns' hashes and a window of planes
// serves every brick it covers. Output and values as vb_bake_bricks.
#include "vb_run.h"
__kernel void vb_bake_brick_runs(__global float* restrict out, __global const int4* restrict brick_origins,
                                 __global const int2* restrict runs, __global const vb_noise_params* params,
                                 vb_tables_ptr tables, __global const vb_octave_lattice* lattice, float4 origin,
                                 float voxel_size) {
    int2 xy;
    int row_z[VB_RUN_ROWS];
    vb_noise_params P;
    vb_fw value[VB_RUN_ROWS];
    int2 run = vb_brick_run_noise(brick_origins, runs, params, tables, lattice, &xy, row_z, &P, value);
    for (int r = 0; r < run.y; ++r) vb_store_w(P.amplitude * value[r], 0, out + vb_brick_run_at(run, r));
}
#endif

// Value and gradient on a row of grid voxels, as vb_grid_noise_row; the values of
// vb_grid_noise_d voxel by voxel.
VB_INLINE vb_row_dual vb_grid_noise_row_d(vb_row p, float4 origin, float voxel_size, const vb_noise_params* P,
                                          vb_tables_ptr T) {
#ifdef VB_WARP
    return vb_noise_warped_row_d(p, vb_row_centers(p, origin, voxel_size), P, T);
#else
    return vb_noise_row_d(p, P, T);
#endif
}

#if VB_KERNELS & 32
__kernel void vb_bake_dense_rows_d(__global float* restrict out, __global float* restrict out_gradient,
                                   __global const vb_noise_params* params, vb_tables_ptr tables,
                                   __global const vb_octave_lattice* lattice,
                                   float4 origin, float voxel_size, int4 index_min, int4 dims) {
    size_t at;
    int lanes;
    vb_row p = vb_dense_row(index_min, dims, lattice, &at, &lanes);
    vb_noise_params P = *params;
    vb_store_dual_row(vb_grid_noise_row_d(p, origin, voxel_size, &P, tables), out, out_gradient, at, lanes);
}
#endif

#if (VB_KERNELS & 32) && VB_W == 8 && !defined(VB_PERIODIC) && !defined(VB_WARP) && VB_CAT(VB_RUNS_D_, VB_BASIS) && \
    VB_SHARE_CELLS
// Value and gradient on runs of rows (vb_run.h), tricubic value noise and Perlin 2002: same
// values as vb_bake_dense_rows_d.
#include "vb_run.h"
__kernel void vb_bake_dense_runs_d(__global float* restrict out, __global float* restrict out_gradient,
                                   __global const vb_noise_params* params, vb_tables_ptr tables,
                                   __global const vb_octave_lattice* lattice,
                                   float4 origin, float voxel_size, int4 index_min, int4 dims) {
    size_t at;
    int rows, z;
    vb_noise_params P;
    vb_row_dual f[VB_RUN_ROWS];
    vb_run_noise_d(index_min, dims, params, tables, lattice, &at, &rows, &z, &P, f);
    for (int r = 0; r < rows; ++r)  // as vb_noise_row_d
        vb_store_dual_row(vb_noise_of_sum_d(f[r], &P), out, out_gradient, at + r * VB_W, vb_run_lanes(dims, z, r));
}
#endif

#if VB_KERNELS & 64
// Bricks as vb_bake_bricks (global size (8, 8, bricks)), value and gradient.
__kernel void vb_bake_bricks_rows_d(__global float* restrict out, __global float* restrict out_gradient,
                                    __global const int4* restrict brick_origins,
                                    __global const vb_noise_params* params, vb_tables_ptr tables,
                                    __global const vb_octave_lattice* lattice, float4 origin, float voxel_size) {
    size_t at;
    vb_row p = vb_brick_row(brick_origins, lattice, &at);
    vb_noise_params P = *params;
    vb_store_dual_row(vb_grid_noise_row_d(p, origin, voxel_size, &P, tables), out, out_gradient, at, 8);
}
#endif

#if (VB_KERNELS & 64) && VB_W == 8 && !defined(VB_PERIODIC) && !defined(VB_WARP) && VB_CAT(VB_RUNS_D_, VB_BASIS) && \
    VB_SHARE_CELLS
// Bricks as vb_bake_brick_runs, value and gradient (tricubic value noise and Perlin 2002): the
// values of vb_bake_bricks_rows_d.
#include "vb_run.h"
__kernel void vb_bake_brick_runs_d(__global float* restrict out, __global float* restrict out_gradient,
                                   __global const int4* restrict brick_origins, __global const int2* restrict runs,
                                   __global const vb_noise_params* params, vb_tables_ptr tables,
                                   __global const vb_octave_lattice* lattice, float4 origin, float voxel_size) {
    int2 xy;
    int row_z[VB_RUN_ROWS];
    vb_noise_params P;
    vb_row_dual f[VB_RUN_ROWS];
    int2 run = vb_brick_run_noise_d(brick_origins, runs, params, tables, lattice, &xy, row_z, &P, f);
    for (int r = 0; r < run.y; ++r)  // as vb_noise_row_d
        vb_store_dual_row(vb_noise_of_sum_d(f[r], &P), out, out_gradient, vb_brick_run_at(run, r), 8);
}
#endif

// The read rules this build took, for `voxbake bench --tune` (voxbake/opencl/tuning.py: a
// choice equal to its rule adds no option, so the programs built before stay valid): out[0]
// the shared-cell reads (VB_SHARE_CELLS), out[1] Perlin 1985's pair reads, out[2] whether
// this build can take the pair reads at all (8 lanes, AVX's builtins).
__kernel void vb_read_rules(__global int* out) {
    out[0] = VB_SHARE_CELLS;
#ifdef VB_CLASSIC_PAIRS
    out[1] = 1;
#else
    out[1] = 0;
#endif
#if VB_W == 8 && !defined(VB_PERIODIC) && defined(__AVX__)
    out[2] = 1;
#else
    out[2] = 0;
#endif
}
