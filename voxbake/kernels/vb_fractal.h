// vb_fractal.h: fractal sums over the basis noise chosen at build time, in value and
// value+gradient form, plus the controls (frequency, phase, amplitude) and domain warp.
// Build options: -DVB_BASIS=<value fn> -DVB_BASIS_D=<gradient fn>, optional -DVB_WARP,
// -DVB_PERIODIC and -DVB_SINGLE (the plain basis, no sum). The sum (vb_noise_params.fractal,
// VB_SUM_*) is a run-time parameter.
#pragma once
#include "vb_inline.h"
#include "vb_params.h"
#include "vb_perlin.h"
#include "vb_value.h"
#include "vb_row.h"
#include "vb_lanes.h"

#ifndef VB_BASIS
#define VB_BASIS vb_perlin_improved
#define VB_BASIS_D vb_perlin_improved_d
#endif
// `#if VB_CAT(VB_RUNS_, VB_BASIS)` holds in the builds of the bases that vb_run.h runs (an
// undefined name is 0 in #if): Perlin 2002 and 1985 and tricubic value noise.
#define VB_RUNS_vb_perlin_improved 1
#define VB_RUNS_vb_perlin_classic 1
#define VB_RUNS_vb_value_cubic 1
// and value and gradient on runs (vb_bake_dense_runs_d, vb_bake_brick_runs_d and the vector
// textures' vb_bake_texture_runs_vector): Perlin 2002's gradient 1.08x (one octave), 1.21x (fBm 6)
#define VB_RUNS_D_vb_value_cubic 1
#define VB_RUNS_D_vb_perlin_improved 1


// Dual numbers (f, grad f) as float4: product rule, constants, |.|, clamps.
VB_INLINE float4 vb_dual_mul(float4 a, float4 b) { return (float4)(a.x * b.x, a.x * b.yzw + b.x * a.yzw); }
VB_INLINE float4 vb_dual_abs(float4 a) { return a.x < 0.0f ? -a : a; }
VB_INLINE float4 vb_dual_clamp01(float4 a) {
    return a.x <= 0.0f ? (float4)(0.0f) : (a.x >= 1.0f ? (float4)(1.0f, 0.0f, 0.0f, 0.0f) : a);
}
VB_INLINE float4 vb_dual_min1(float4 a) { return a.x > 1.0f ? (float4)(1.0f, 0.0f, 0.0f, 0.0f) : a; }

// The octaves a sum (VB_SUM_*) evaluates: `whole` full ones, then one of weight `rest` where
// the count has a fraction (hetero terrain and ridged take at least one).
VB_INLINE int vb_sum_octaves(int kind, const vb_noise_params* P, int* whole, float* rest) {
    *whole = (int)P->octaves;
    *rest = P->octaves - (float)*whole;
    int count = kind == VB_SUM_SINGLE ? 1 : *whole + (*rest > 0.0f);
    if (kind == VB_SUM_HETERO_TERRAIN || kind == VB_SUM_RIDGED) count = max(1, count);
    return count;
}

// Mode 0: values at one point.
#define VB_MODE 0
#define VB_POINT float3
#define VB_NAME(f) f
#include "vb_fractal_scalar_ops.h"
#include "vb_fractal_body.h"
#include "vb_fractal_undef.h"

// Mode 1: value and gradient at one point, as dual numbers.
#define VB_MODE 1
#define VB_POINT float3
#define VB_NAME(f) VB_CAT(f, _d)
#include "vb_fractal_float4_ops.h"
#include "vb_fractal_body.h"
#include "vb_fractal_undef.h"

// Grid modes: voxels located by their indices in the exact lattice table (vb_octave_lattice).
// Mode 2: values on a row of VB_W voxels along z (vb_row.h); mode 3: values at one voxel;
// mode 4: value and gradient at one voxel. Frequency and phase are in the table.
typedef struct {
    int4 ijk;
    __global const vb_octave_lattice* lattice;
} vb_voxel;

#define VB_MODE 2
#define VB_POINT vb_row
#define VB_NAME(f) VB_CAT(f, _row)
#include "vb_fractal_lanes_ops.h"
#include "vb_fractal_body.h"
#include "vb_fractal_undef.h"

#define VB_MODE 3
#define VB_POINT vb_voxel
#define VB_NAME(f) VB_CAT(f, _lat)
#include "vb_fractal_scalar_ops.h"
#include "vb_fractal_body.h"
#include "vb_fractal_undef.h"

#define VB_MODE 4
#define VB_POINT vb_voxel
#define VB_NAME(f) VB_CAT(f, _lat_d)
#include "vb_fractal_float4_ops.h"
#include "vb_fractal_body.h"
#include "vb_fractal_undef.h"

#ifndef VB_WARP
// Mode 5: value and gradient on a row (vb_row_dual), the twin of mode 4 operation for
// operation (the dual numbers' + 0 and 0 - included, for the signs of zeros), through each
// basis's row gradient (vb_row.h: VB_BASIS ## _row_d); builds without a warp.
#define VB_MODE 5
#define VB_POINT vb_row
#define VB_NAME(f) VB_CAT(f, _row_d)
#include "vb_fractal_dual_ops.h"
#include "vb_fractal_body.h"
#include "vb_fractal_undef.h"

// (F, dF/dx, dF/dy, dF/dz) in world units on a row, as vb_noise_lat_d voxel by voxel.
// A fractal sum and its gradient (noise space) as the noise: amplitude times it, the gradient
// in world units.
VB_INLINE vb_row_dual vb_noise_of_sum_d(vb_row_dual f, const vb_noise_params* P) {
    float a = P->amplitude;
    f.v = a * f.v;
    f.x = a * (f.x * P->frequency.x); f.y = a * (f.y * P->frequency.y); f.z = a * (f.z * P->frequency.z);
    return f;
}
VB_INLINE vb_row_dual vb_noise_row_d(vb_row p, const vb_noise_params* P, vb_tables_ptr T) {
    return vb_noise_of_sum_d(vb_fractal_row_d(p, P, T), P);
}
#endif

// Mode 6: values at VB_W float points at once (vb_lanes.h), lane l as mode 0 at its point.
#define VB_MODE 6
#define VB_POINT vb_pw
#define VB_NAME(f) VB_CAT(f, _lanes)
#include "vb_fractal_lanes_ops.h"
#include "vb_fractal_body.h"
#include "vb_fractal_undef.h"

// Integer offsets decorrelate the three warp components and keep a periodic field periodic.
#define VB_WARP_OFFSET_1 ((float3)(101.0f, 37.0f, 211.0f))
#define VB_WARP_OFFSET_2 ((float3)(59.0f, 173.0f, 83.0f))
// The same in whole cells, for grid bakes: their warp's components share one lattice entry's
// fractions, its cells moved by these.
#define VB_WARP_CELLS(k) ((k) == 0 ? (int4)(0) : ((k) == 1 ? (int4)(101, 37, 211, 0) : (int4)(59, 173, 83, 0)))
// The warp's components are one rolled loop over k (component k at wq, wq + offset 1, wq +
// offset 2): one call of the basis, inlined and compiled once instead of three times.
#define VB_WARP_AT(wq, k, offset) ((k) == 0 ? (wq) : offset((wq), (k) == 1 ? VB_WARP_OFFSET_1 : VB_WARP_OFFSET_2))
VB_INLINE float3 vb_add3_offset(float3 p, float3 o) { return p + o; }

// F(p) = amplitude * fractal(q'), q = frequency*p + phase, q' = q + warp_amplitude*W(warp_frequency*q),
// W a vector of three decorrelated basis noises.
VB_INLINE float vb_noise(float3 p, const vb_noise_params* P, vb_tables_ptr T) {
    float3 q = vb_mul_add3(p, P->frequency.xyz, P->phase.xyz);
#ifdef VB_WARP
    float3 wq = q * P->warp_frequency.xyz;
    float w[3];
    #pragma unroll 1
    for (int k = 0; k < 3; ++k) w[k] = VB_BASIS(VB_WARP_AT(wq, k, vb_add3_offset), T, P->period);
    q += P->warp_amplitude * (float3)(w[0], w[1], w[2]);
#endif
    return P->amplitude * vb_fractal(q, P, T);
}

#ifdef VB_WARP
// Warped grid bakes take the warp's components W_k at the voxel's exact coordinates in the
// lattice table's warp entry (VB_WARP_LATTICE: warp_frequency (frequency p + phase), made by
// the host as the octaves' are), component k's cells moved by VB_WARP_CELLS(k), so the warp
// runs on the lattice rows; only the sum at the moved point q' = q + a W, off every grid, is
// evaluated at float points.
// The warp's period, from the grid's lattice table.
VB_INLINE int4 vb_warp_period(__global const vb_octave_lattice* lattice, const vb_noise_params* P) {
#ifdef VB_PERIODIC
    return lattice[VB_WARP_LATTICE].period;  // the base period
#else
    return P->period;
#endif
}
// The lattice point of the warp's component k at voxel p.
VB_INLINE vb_lpoint vb_warp_voxel(vb_voxel p, int k) {
    vb_lpoint at = vb_voxel_lattice(p.ijk, p.lattice + VB_WARP_LATTICE);
    at.i += VB_WARP_CELLS(k);
    return at;
}

// vb_noise at voxel p (its float centre `centre`), the warp read off the lattice.
VB_INLINE float vb_noise_warped_lat(vb_voxel p, float3 centre, const vb_noise_params* P, vb_tables_ptr T) {
    float3 q = vb_mul_add3(centre, P->frequency.xyz, P->phase.xyz);
    float w[3];
    #pragma unroll 1
    for (int k = 0; k < 3; ++k) w[k] = VB_CAT(VB_BASIS, _l)(vb_warp_voxel(p, k), T, vb_warp_period(p.lattice, P));
    q += P->warp_amplitude * (float3)(w[0], w[1], w[2]);
    return P->amplitude * vb_fractal(q, P, T);
}
#endif

// frequency * p + phase at VB_W points, lane by lane as vb_mul_add3.
VB_INLINE vb_pw vb_noise_space_w(vb_pw p, const vb_noise_params* P) {
    vb_pw q = {p.x * P->frequency.x + P->phase.x, p.y * P->frequency.y + P->phase.y,
               p.z * P->frequency.z + P->phase.z};
    return q;
}

// vb_noise at VB_W float points at once, lane by lane the same operations.
VB_INLINE vb_fw vb_noise_lanes(vb_pw p, const vb_noise_params* P, vb_tables_ptr T) {
    vb_pw q = vb_noise_space_w(p, P);
#ifdef VB_WARP
    vb_pw wq = {q.x * P->warp_frequency.x, q.y * P->warp_frequency.y, q.z * P->warp_frequency.z};
    float a = P->warp_amplitude;
    // three calls, unlike the scalar forms: rolled, one warped Perlin octave ran 25% slower
    q.x += a * VB_CAT(VB_BASIS, _lanes)(wq, T, P->period);
    q.y += a * VB_CAT(VB_BASIS, _lanes)(vb_pw_offset(wq, VB_WARP_OFFSET_1), T, P->period);
    q.z += a * VB_CAT(VB_BASIS, _lanes)(vb_pw_offset(wq, VB_WARP_OFFSET_2), T, P->period);
#endif
    return P->amplitude * vb_fractal_lanes(q, P, T);
}

#ifdef VB_WARP
// vb_noise_warped_lat on a row (`centres` its voxels' float centres), lane by lane the same:
// the row located once in the warp's entry, three calls sharing its fractions (and fades).
VB_INLINE vb_fw vb_noise_warped_row(vb_row p, vb_pw centres, const vb_noise_params* P, vb_tables_ptr T) {
    vb_pw q = vb_noise_space_w(centres, P);
    __global const vb_octave_lattice* L = p.lattice + VB_WARP_LATTICE;
    int4 period = vb_warp_period(p.lattice, P);
    vb_row_cell c = vb_row_locate(p, L, period);
    float a = P->warp_amplitude;
    q.x += a * VB_CAT(VB_BASIS, _row)(c, T, period);
    q.y += a * VB_CAT(VB_BASIS, _row)(vb_row_cell_moved(c, VB_WARP_CELLS(1), period), T, period);
    q.z += a * VB_CAT(VB_BASIS, _row)(vb_row_cell_moved(c, VB_WARP_CELLS(2), period), T, period);
    return P->amplitude * vb_fractal_lanes(q, P, T);
}
#endif

#ifdef VB_WARP
// Mode 7: value and gradient at VB_W float points at once (vb_row_dual), lane l as mode 1 at
// its point: warped gradient bakes and point gradients.
#define VB_MODE 7
#define VB_POINT vb_pw
#define VB_NAME(f) VB_CAT(f, _lanes_d)
#include "vb_fractal_dual_ops.h"
#include "vb_fractal_body.h"
#include "vb_fractal_undef.h"

// The warped sum and its gradient at q + a (w0, w1, w2).v, lane-wise as vb_warped_sum_d.
VB_INLINE vb_row_dual vb_warped_sum_lanes_d(vb_pw q, vb_row_dual w0, vb_row_dual w1, vb_row_dual w2,
                                            const vb_noise_params* P, vb_tables_ptr T) {
    float3 wf = P->warp_frequency.xyz;
    float a = P->warp_amplitude;
    vb_pw moved = {q.x + a * w0.v, q.y + a * w1.v, q.z + a * w2.v};
    vb_row_dual f = vb_fractal_lanes_d(moved, P, T);
    // g = f' + a (f'_x W0' + f'_y W1' + f'_z W2') * wf, per component as the float3 expression
    vb_fw gx = f.x + a * (f.x * w0.x + f.y * w1.x + f.z * w2.x) * wf.x;
    vb_fw gy = f.y + a * (f.x * w0.y + f.y * w1.y + f.z * w2.y) * wf.y;
    vb_fw gz = f.z + a * (f.x * w0.z + f.y * w1.z + f.z * w2.z) * wf.z;
    float A = P->amplitude;
    vb_row_dual r = {A * f.v, A * (gx * P->frequency.x), A * (gy * P->frequency.y), A * (gz * P->frequency.z)};
    return r;
}

// vb_noise_d at VB_W float points at once, lane by lane the same operations.
VB_INLINE vb_row_dual vb_noise_lanes_d(vb_pw p, const vb_noise_params* P, vb_tables_ptr T) {
    vb_pw q = vb_noise_space_w(p, P);
    float3 wf = P->warp_frequency.xyz;
    vb_pw wq = {q.x * wf.x, q.y * wf.y, q.z * wf.z};
    vb_row_dual w[3];
    #pragma unroll 1
    for (int k = 0; k < 3; ++k) w[k] = VB_CAT(VB_BASIS, _lanes_d)(VB_WARP_AT(wq, k, vb_pw_offset), T, P->period);
    return vb_warped_sum_lanes_d(q, w[0], w[1], w[2], P, T);
}

// vb_noise_warped_lat_d on a row, lane by lane the same.
VB_INLINE vb_row_dual vb_noise_warped_row_d(vb_row p, vb_pw centres, const vb_noise_params* P, vb_tables_ptr T) {
    vb_pw q = vb_noise_space_w(centres, P);
    __global const vb_octave_lattice* L = p.lattice + VB_WARP_LATTICE;
    int4 period = vb_warp_period(p.lattice, P);
    vb_row_dual w[3];
    // located in each turn: carried across the rolled loop, the located cell cost Perlin 9%
    #pragma unroll 1
    for (int k = 0; k < 3; ++k)
        w[k] = VB_CAT(VB_BASIS, _row_d)(vb_row_cell_moved(vb_row_locate(p, L, period), VB_WARP_CELLS(k), period), T,
                                        period);
    return vb_warped_sum_lanes_d(q, w[0], w[1], w[2], P, T);
}
#endif

#ifdef VB_WARP
// The warped sum and its gradient in world units at q + a (w0.x, w1.x, w2.x), the w_k the warp's
// components with their gradients: dF/dq_j = sum_k dF/dq'_k (d_kj + a dW_k/dq_j).
VB_INLINE float4 vb_warped_sum_d(float3 q, float4 w0, float4 w1, float4 w2, const vb_noise_params* P,
                                 vb_tables_ptr T) {
    float3 wf = P->warp_frequency.xyz;
    float a = P->warp_amplitude;
    float4 f = vb_fractal_d(q + a * (float3)(w0.x, w1.x, w2.x), P, T);
    float3 g = f.yzw + a * (f.y * w0.yzw + f.z * w1.yzw + f.w * w2.yzw) * wf;
    return P->amplitude * (float4)(f.x, g * P->frequency.xyz);
}
#endif

// (F, dF/dx, dF/dy, dF/dz) in world units, the warp's chain rule in vb_warped_sum_d.
VB_INLINE float4 vb_noise_d(float3 p, const vb_noise_params* P, vb_tables_ptr T) {
    float3 q = vb_mul_add3(p, P->frequency.xyz, P->phase.xyz);
#ifdef VB_WARP
    float3 wq = q * P->warp_frequency.xyz;
    float4 w[3];
    #pragma unroll 1
    for (int k = 0; k < 3; ++k) w[k] = VB_BASIS_D(VB_WARP_AT(wq, k, vb_add3_offset), T, P->period);
    return vb_warped_sum_d(q, w[0], w[1], w[2], P, T);
#else
    float4 f = vb_fractal_d(q, P, T);
    return P->amplitude * (float4)(f.x, f.yzw * P->frequency.xyz);
#endif
}

#ifdef VB_WARP
// vb_noise_d at voxel p (its float centre `centre`), the warp and its gradient read off the lattice.
VB_INLINE float4 vb_noise_warped_lat_d(vb_voxel p, float3 centre, const vb_noise_params* P, vb_tables_ptr T) {
    float3 q = vb_mul_add3(centre, P->frequency.xyz, P->phase.xyz);
    float4 w[3];
    #pragma unroll 1
    for (int k = 0; k < 3; ++k) w[k] = VB_CAT(VB_BASIS_D, _l)(vb_warp_voxel(p, k), T, vb_warp_period(p.lattice, P));
    return vb_warped_sum_d(q, w[0], w[1], w[2], P, T);
}
#endif

// F on a row of grid voxels along z, and at one voxel, unwarped (warped: vb_noise_warped_row and
// vb_noise_warped_lat).
VB_INLINE vb_fw vb_noise_row(vb_row p, const vb_noise_params* P, vb_tables_ptr T) {
    return P->amplitude * vb_fractal_row(p, P, T);
}
VB_INLINE float vb_noise_lat(vb_voxel p, const vb_noise_params* P, vb_tables_ptr T) {
    return P->amplitude * vb_fractal_lat(p, P, T);
}
// (F, dF/dx, dF/dy, dF/dz) in world units at one voxel, as vb_noise_d.
VB_INLINE float4 vb_noise_lat_d(vb_voxel p, const vb_noise_params* P, vb_tables_ptr T) {
    float4 f = vb_fractal_lat_d(p, P, T);
    return P->amplitude * (float4)(f.x, f.yzw * P->frequency.xyz);
}
