// vb_solid.cl: solid texture synthesis from 2D exemplars (Kopf et al. 2007), the two steps of
// one iteration: the neighbourhood search and the robust re-weighted average.
//
// Layouts (all sizes are run-time arguments; only VB_SOLID_DIMS, the PCA width, is a -D):
//   solid      float4 [x][y][z] (offset (x*ny + y)*nz + z), colour in .xyz, .w unused
//   exemplar   float4 [axis][row][column], one image of `ex.y` rows and `ex.x` columns per axis
//   candidate  m of an axis: the n x n window centred at row h + m / cand_w, column h + m % cand_w
//              (h = n / 2): every window lying wholly inside the exemplar
//   vectors    a window as n*n*3 floats, j = ((dr + h) * n + (dc + h)) * 3 + channel
//   mean       float [axis][dfull];  basis  float [axis][dfull][VB_SOLID_DIMS] (PCA, zero-padded)
//   coeff      float [axis][m][VB_SOLID_DIMS] (candidate windows projected), norm2 [axis][m]
//   kset       int [axis][m][k]: the k candidates most like m (m first), for the coherent search
//   match, d2  int / float [voxel][axis]: the chosen candidate (-1: no window there) and the
//              full-space squared distance of the window to it
// Slices: the slice of normal `axis` through a voxel is seen from the positive side of the
// normal: column +1 steps vb_solid_col(axis), row +1 steps vb_solid_row(axis) (rows run down).
#include "vb_inline.h"

#ifndef VB_SOLID_DIMS
#error "VB_SOLID_DIMS (PCA dimensions, a multiple of 8) must be defined"
#endif

// axis 0 (normal x): column -z, row -y;  axis 1 (normal y): column +x, row +z;
// axis 2 (normal z): column +x, row -y.  y is up on the slices of x and z (the EXR convention).
VB_INLINE int4 vb_solid_col(int axis) {
    return axis == 0 ? (int4)(0, 0, -1, 0) : (int4)(1, 0, 0, 0);
}

VB_INLINE int4 vb_solid_row(int axis) {
    return axis == 1 ? (int4)(0, 0, 1, 0) : (int4)(0, -1, 0, 0);
}

VB_INLINE int vb_solid_wrap(int i, int n) {
    int r = i % n;
    return r < 0 ? r + n : r;
}

// Offset of voxel p, wrapped on a periodic solid; -1 outside a non-periodic one.
VB_INLINE int vb_solid_at(int4 p, int4 dims, int periodic) {
    if (periodic) {
        p.x = vb_solid_wrap(p.x, dims.x);
        p.y = vb_solid_wrap(p.y, dims.y);
        p.z = vb_solid_wrap(p.z, dims.z);
    } else if (p.x < 0 || p.y < 0 || p.z < 0 || p.x >= dims.x || p.y >= dims.y || p.z >= dims.z) {
        return -1;
    }
    return (p.x * dims.y + p.y) * dims.z + p.z;
}

// Whether a window of half size h centred at v lies in the solid (always, when periodic).
VB_INLINE int vb_solid_window_inside(int4 v, int4 dims, int periodic, int axis, int h) {
    if (periodic) return 1;
    int4 a = v + h * (vb_solid_col(axis) + vb_solid_row(axis));
    int4 b = v - h * (vb_solid_col(axis) + vb_solid_row(axis));
    return vb_solid_at(a, dims, 0) >= 0 && vb_solid_at(b, dims, 0) >= 0;
}

VB_INLINE int4 vb_solid_voxel(int index, int4 dims) {
    int z = index % dims.z, rest = index / dims.z;
    return (int4)(rest / dims.y, rest % dims.y, z, 0);
}

// Squared distance between the solid's window at v (slice `axis`) and the exemplar window
// centred at (row r0, column c0): sum over the n*n pixels of |s - e|^2.
VB_INLINE float vb_solid_full_d2(__global const float4* solid, int4 v, int4 dims, int periodic, int axis,
                                 int h, __global const float4* ex_axis, int ex_w, int r0, int c0) {
    int4 col = vb_solid_col(axis), row = vb_solid_row(axis);
    float sum = 0.0f;
    for (int dr = -h; dr <= h; ++dr) {
        for (int dc = -h; dc <= h; ++dc) {
            float4 s = solid[vb_solid_at(v + dc * col + dr * row, dims, periodic)];
            float4 e = ex_axis[(r0 + dr) * ex_w + c0 + dc];
            float3 d = s.xyz - e.xyz;
            sum += dot(d, d);
        }
    }
    return sum;
}

// The window of voxel v on slice `axis` projected on the PCA basis: q = basis^T (s - mean).
// Scalar per work-item, so that PoCL vectorizes across work-items (one SIMD lane a query).
VB_INLINE void vb_solid_project(float* q, __global const float4* solid, int4 v, int4 dims, int periodic,
                                int axis, int h, __global const float* mean_a, __global const float* basis_a) {
    int4 col = vb_solid_col(axis), row = vb_solid_row(axis);
    for (int k = 0; k < VB_SOLID_DIMS; ++k) q[k] = 0.0f;
    int j = 0;
    for (int dr = -h; dr <= h; ++dr) {
        for (int dc = -h; dc <= h; ++dc) {
            float4 s = solid[vb_solid_at(v + dc * col + dr * row, dims, periodic)];
            float c3[3] = {s.x, s.y, s.z};
            for (int c = 0; c < 3; ++c, ++j) {
                float centred = c3[c] - mean_a[j];
                __global const float* b = basis_a + (size_t)j * VB_SOLID_DIMS;
                for (int k = 0; k < VB_SOLID_DIMS; ++k) q[k] += centred * b[k];
            }
        }
    }
}

// |c|^2 - 2 q.c: the squared PCA distance from q to candidate c, less |q|^2 (the same for all).
VB_INLINE float vb_solid_score(const float* q, __global const float* c, float norm2) {
    float dotqc = 0.0f;
#pragma unroll
    for (int k = 0; k < VB_SOLID_DIMS; ++k) dotqc += q[k] * c[k];
    return norm2 - 2.0f * dotqc;
}

// Keep the previous match instead of `best_m` where it is at least as near in the full space
// (so a search never raises the energy), then write the match and its full squared distance.
// (The IRLS weights |s - e|^(r - 2) are made from the distances on the host: a call to pow
// here, which PoCL does not inline, stops it vectorizing the whole kernel.)
VB_INLINE void vb_solid_finish(int best_m, __global const float4* solid, int4 v, int4 dims, int periodic,
                               int axis, int h, __global const float4* exemplar, int2 ex, int cand_w,
                               __global const int* prev, int use_prev, int out, __global int* match, __global float* d2_out) {
    __global const float4* ex_axis = exemplar + (size_t)axis * ex.x * ex.y;
    float d2 = vb_solid_full_d2(solid, v, dims, periodic, axis, h, ex_axis, ex.x,
                                h + best_m / cand_w, h + best_m % cand_w);
    if (use_prev) {
        int pm = prev[out];
        if (pm >= 0 && pm != best_m) {
            float dp = vb_solid_full_d2(solid, v, dims, periodic, axis, h, ex_axis, ex.x,
                                        h + pm / cand_w, h + pm % cand_w);
            if (dp <= d2) {
                d2 = dp;
                best_m = pm;
            }
        }
    }
    match[out] = best_m;
    d2_out[out] = d2;
}

VB_INLINE int vb_solid_skip(int4 v, int4 dims, int periodic, int axis, int h, int out,
                            __global int* match, __global float* d2_out) {
    if (vb_solid_window_inside(v, dims, periodic, axis, h)) return 0;
    match[out] = -1;
    d2_out[out] = 0.0f;
    return 1;
}

// Exact search (in the PCA space): one work-item per (voxel, axis); the nearest of all
// `cand_count` candidates by brute force (the first wins a tie).
__kernel void vb_solid_search(__global const float4* solid, int4 dims, int periodic, int n,
                              __global const float4* exemplar, int2 ex, int cand_w, int cand_count,
                              __global const float* mean, __global const float* basis,
                              __global const float* coeff, __global const float* norm2,
                              __global const int* prev, int use_prev, __global int* match,
                              __global float* d2_out) {
    int index = get_global_id(0), axis = get_global_id(1);
    if (index >= dims.x * dims.y * dims.z) return;  // padding: whole groups (padded_launch)
    int4 v = vb_solid_voxel(index, dims);
    int h = n / 2, dfull = n * n * 3, out = index * 3 + axis;
    if (vb_solid_skip(v, dims, periodic, axis, h, out, match, d2_out)) return;
    float q[VB_SOLID_DIMS];
    vb_solid_project(q, solid, v, dims, periodic, axis, h, mean + (size_t)axis * dfull,
                     basis + (size_t)axis * dfull * VB_SOLID_DIMS);
    __global const float* coeff_a = coeff + (size_t)axis * cand_count * VB_SOLID_DIMS;
    __global const float* norm2_a = norm2 + (size_t)axis * cand_count;
    float best = INFINITY;
    int best_m = 0;
    for (int m = 0; m < cand_count; ++m) {
        float score = vb_solid_score(q, coeff_a + (size_t)m * VB_SOLID_DIMS, norm2_a[m]);
        if (score < best) {
            best = score;
            best_m = m;
        }
    }
    vb_solid_finish(best_m, solid, v, dims, periodic, axis, h, exemplar, ex, cand_w, prev, use_prev, out,
                    match, d2_out);
}

// k-coherent search (Tong et al. 2002, as in GPU solid synthesis): the candidates of a voxel
// are, for every voxel u of its window at offset (dr, dc), the previous match of u shifted back
// by the offset (clamped into the candidate grid), and the k - 1 exemplar windows most like
// that one (kset[m * k + t], t = 0 being m itself). n^2 k candidates instead of all of them;
// the nearest in the PCA space wins (the first wins a tie). `prev` must hold a match for every
// voxel whose window fits.
__kernel void vb_solid_search_coherent(__global const float4* solid, int4 dims, int periodic, int n,
                                       __global const float4* exemplar, int2 ex, int cand_w, int cand_h,
                                       int cand_count, __global const float* mean,
                                       __global const float* basis, __global const float* coeff,
                                       __global const float* norm2, __global const int* kset, int k,
                                       __global const int* prev, __global int* match,
                                       __global float* d2_out) {
    int index = get_global_id(0), axis = get_global_id(1);
    if (index >= dims.x * dims.y * dims.z) return;  // padding: whole groups (padded_launch)
    int4 v = vb_solid_voxel(index, dims);
    int h = n / 2, dfull = n * n * 3, out = index * 3 + axis;
    if (vb_solid_skip(v, dims, periodic, axis, h, out, match, d2_out)) return;
    float q[VB_SOLID_DIMS];
    vb_solid_project(q, solid, v, dims, periodic, axis, h, mean + (size_t)axis * dfull,
                     basis + (size_t)axis * dfull * VB_SOLID_DIMS);
    __global const float* coeff_a = coeff + (size_t)axis * cand_count * VB_SOLID_DIMS;
    __global const float* norm2_a = norm2 + (size_t)axis * cand_count;
    __global const int* kset_a = kset + (size_t)axis * cand_count * k;
    int4 col = vb_solid_col(axis), row = vb_solid_row(axis);
    float best = INFINITY;
    int best_m = prev[out];
    for (int dr = -h; dr <= h; ++dr) {
        for (int dc = -h; dc <= h; ++dc) {
            int u = vb_solid_at(v + dc * col + dr * row, dims, periodic);
            if (u < 0) continue;
            int pm = prev[u * 3 + axis];
            if (pm < 0) continue;
            int cr = clamp(pm / cand_w - dr, 0, cand_h - 1), cc = clamp(pm % cand_w - dc, 0, cand_w - 1);
            int base = cr * cand_w + cc;
            for (int t = 0; t < k; ++t) {
                int m = kset_a[base * k + t];
                float score = vb_solid_score(q, coeff_a + (size_t)m * VB_SOLID_DIMS, norm2_a[m]);
                if (score < best) {
                    best = score;
                    best_m = m;
                }
            }
        }
    }
    vb_solid_finish(best_m, solid, v, dims, periodic, axis, h, exemplar, ex, cand_w, prev, 1, out, match,
                    d2_out);
}

// One work-item per voxel: the weighted average, over the three axes and every window of each
// that covers the voxel, of the colour that window's match puts on it (Kopf et al. eq. 3). Each
// contribution's weight is the window's IRLS weight divided by 1 + the histogram excess of its
// colour: excess[channel * bins + bin] = max(0, H_solid - H_exemplar) (in units of a uniform
// histogram's bin; bins span [hist_lo, hist_lo + bins / hist_scale) per channel, the
// exemplars' range), summed over the channels (Kopf et al. section 4), so colours the solid
// already has too many of count less. A voxel no window covers keeps its colour.
__kernel void vb_solid_update(__global const float4* solid, __global float4* solid_out, int4 dims,
                              int periodic, int n, __global const float4* exemplar, int2 ex, int cand_w,
                              __global const int* match, __global const float* weight,
                              __global const float* excess, int bins, float4 hist_lo, float4 hist_scale) {
    int index = get_global_id(0);
    if (index >= dims.x * dims.y * dims.z) return;  // padding, as vb_solid_search
    int4 v = vb_solid_voxel(index, dims);
    int h = n / 2;
    float3 acc = (float3)(0.0f);
    float wsum = 0.0f;
    for (int axis = 0; axis < 3; ++axis) {
        int4 col = vb_solid_col(axis), row = vb_solid_row(axis);
        __global const float4* ex_axis = exemplar + (size_t)axis * ex.x * ex.y;
        for (int dr = -h; dr <= h; ++dr) {
            for (int dc = -h; dc <= h; ++dc) {
                // the window centred at u = v - offset has v at offset (dr, dc)
                int u = vb_solid_at(v - dc * col - dr * row, dims, periodic);
                if (u < 0) continue;
                int m = match[u * 3 + axis];
                if (m < 0) continue;
                float3 e = ex_axis[(h + m / cand_w + dr) * ex.x + h + m % cand_w + dc].xyz;
                int3 b = clamp(convert_int3_rtz((e - hist_lo.xyz) * hist_scale.xyz), 0, bins - 1);
                float over = excess[b.x] + excess[bins + b.y] + excess[2 * bins + b.z];
                float w = weight[u * 3 + axis] / (1.0f + over);
                acc += w * e;
                wsum += w;
            }
        }
    }
    solid_out[index] = wsum > 0.0f ? (float4)(acc / wsum, 0.0f) : solid[index];
}
