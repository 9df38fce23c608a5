// vb_value.h: value noise, a pseudo-random value V[hash] at each lattice point, blended
// trilinearly or tricubically (Catmull-Rom), each beside its analytic gradient.
#pragma once
#include "vb_inline.h"
#include "vb_interp.h"
#include "vb_lattice.h"

// Trilinear: n = T(fx,fy,fz) over the 8 corner values. C0 only: the gradient jumps across
// cell faces. Bound: |n| <= 1.
VB_INLINE float vb_value_linear_c(vb_cell cell, vb_tables_ptr T) {
    int h[8];
    vb_cell c = vb_hash_cell(cell, T, h);
    float v[8];
    #pragma unroll
    for (int k = 0; k < 8; ++k) v[k] = T->value[h[k]];
    return vb_trilerp(v, c.f.x, c.f.y, c.f.z);
}
VB_INLINE float vb_value_linear(float3 p, vb_tables_ptr T, int4 period) {
    return vb_value_linear_c(vb_locate(p, period), T);
}
VB_INLINE float vb_value_linear_l(vb_lpoint q, vb_tables_ptr T, int4 period) {
    return vb_value_linear_c(vb_locate_cell(q.i, q.f, period), T);
}

// dn/dx_i = dT/du_i (the blend weights are the fractions themselves).
VB_INLINE float4 vb_value_linear_d_c(vb_cell cell, vb_tables_ptr T) {
    int h[8];
    vb_cell c = vb_hash_cell(cell, T, h);
    float v[8];
    #pragma unroll
    for (int k = 0; k < 8; ++k) v[k] = T->value[h[k]];
    return vb_trilerp_d(v, c.f.x, c.f.y, c.f.z);
}
VB_INLINE float4 vb_value_linear_d(float3 p, vb_tables_ptr T, int4 period) {
    return vb_value_linear_d_c(vb_locate(p, period), T);
}
VB_INLINE float4 vb_value_linear_d_l(vb_lpoint q, vb_tables_ptr T, int4 period) {
    return vb_value_linear_d_c(vb_locate_cell(q.i, q.f, period), T);
}

// Tricubic Catmull-Rom over the 4x4x4 lattice points around the cell: for each of the 4 z
// planes k the 16 values are blended in y (into 4 edges) and x (into the plane's S_k), then the
// 4 planes in z: n = sum_k wz_k S_k. z last, so that a row of points along z (vb_row.h) whose
// lanes share cells blends the planes once for all of them and weighs them per lane. The 16
// columns' and 4 slices' weighted sums are fused multiply-adds, one rounding a term, in every
// form (rows, lanes, points): half the rows' floating-point operations (fBm 8 1.05-1.08x at
// 128^3, 1.18x at 256^3, Zen 2). C1
// continuous; it overshoots, bound |n| <= 1.25^3 (sum of |w| is 1.25 at t=1/2).
// Sum weights w . (a, b, c, d) in a fixed order.
VB_INLINE float vb_weigh4(float4 w, float a, float b, float c, float d) {
    return w.x * a + w.y * b + w.z * c + w.w * d;
}

VB_INLINE float4 vb_value_cubic_impl(vb_lpoint q, vb_tables_ptr T, int4 period, bool want_gradient) {
    int ix = q.i.x, iy = q.i.y, iz = q.i.z;
    float3 f = q.f;
    float4 wx = vb_catmull_rom_weights(f.x), wy = vb_catmull_rom_weights(f.y),
           wz = vb_catmull_rom_weights(f.z);
    float4 dwx = want_gradient ? vb_catmull_rom_weights_d(f.x) : (float4)(0.0f);
    float4 dwy = want_gradient ? vb_catmull_rom_weights_d(f.y) : (float4)(0.0f);
    float4 dwz = want_gradient ? vb_catmull_rom_weights_d(f.z) : (float4)(0.0f);
    int zs[4];
    #pragma unroll
    for (int c = 0; c < 4; ++c) zs[c] = vb_wrap(iz + c - 1, period.z);
    float wxa[4] = {wx.x, wx.y, wx.z, wx.w}, wyb[4] = {wy.x, wy.y, wy.z, wy.w};
    float dwxa[4] = {dwx.x, dwx.y, dwx.z, dwx.w}, dwyb[4] = {dwy.x, dwy.y, dwy.z, dwy.w};
    // per z plane k: S_k, and for the gradient its x and y derivatives
    float s[4] = {0.0f, 0.0f, 0.0f, 0.0f}, sx[4] = {0.0f, 0.0f, 0.0f, 0.0f}, sy[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    #pragma unroll
    for (int a = 0; a < 4; ++a) {
        int x = vb_wrap(ix + a - 1, period.x);
        float face[4] = {0.0f, 0.0f, 0.0f, 0.0f}, face_dy[4] = {0.0f, 0.0f, 0.0f, 0.0f};
        #pragma unroll
        for (int b = 0; b < 4; ++b) {
            int y = vb_wrap(iy + b - 1, period.y);
            #pragma unroll
            for (int k = 0; k < 4; ++k) {
                float v = T->value[vb_hash3(T, x, y, zs[k])];
                face[k] = vb_fmaf(wyb[b], v, face[k]);
                if (want_gradient) face_dy[k] = vb_fmaf(dwyb[b], v, face_dy[k]);
            }
        }
        #pragma unroll
        for (int k = 0; k < 4; ++k) {
            s[k] = vb_fmaf(wxa[a], face[k], s[k]);
            if (want_gradient) {
                sx[k] = vb_fmaf(dwxa[a], face[k], sx[k]);
                sy[k] = vb_fmaf(wxa[a], face_dy[k], sy[k]);
            }
        }
    }
    float value = vb_weigh4(wz, s[0], s[1], s[2], s[3]);
    if (!want_gradient) return (float4)(value, 0.0f, 0.0f, 0.0f);
    return (float4)(value, vb_weigh4(wz, sx[0], sx[1], sx[2], sx[3]), vb_weigh4(wz, sy[0], sy[1], sy[2], sy[3]),
                    vb_weigh4(dwz, s[0], s[1], s[2], s[3]));
}

VB_INLINE float vb_value_cubic(float3 p, vb_tables_ptr T, int4 period) {
    return vb_value_cubic_impl(vb_lattice_point(p), T, period, false).x;
}
VB_INLINE float4 vb_value_cubic_d(float3 p, vb_tables_ptr T, int4 period) {
    return vb_value_cubic_impl(vb_lattice_point(p), T, period, true);
}
VB_INLINE float vb_value_cubic_l(vb_lpoint q, vb_tables_ptr T, int4 period) {
    return vb_value_cubic_impl(q, T, period, false).x;
}
VB_INLINE float4 vb_value_cubic_d_l(vb_lpoint q, vb_tables_ptr T, int4 period) {
    return vb_value_cubic_impl(q, T, period, true);
}
