// vb_value.h: value noise, a pseudo-random value V[hash] at each lattice point, blended
// trilinearly or tricubically (Catmull-Rom), each beside its analytic gradient.
#pragma once
#include "vb_interp.h"
#include "vb_lattice.h"

// Trilinear: n = T(fx,fy,fz) over the 8 corner values. C0 only: the gradient jumps across
// cell faces. Bound: |n| <= 1.
inline float vb_value_linear(float3 p, vb_tables_ptr T, int4 period) {
    vb_cell c = vb_locate(p, period);
    int h[8];
    vb_corner_hashes(T, c.x0, c.x1, c.y0, c.y1, c.z0, c.z1, h);
    float v[8];
    for (int k = 0; k < 8; ++k) v[k] = T->value[h[k]];
    return vb_trilerp(v, c.f.x, c.f.y, c.f.z);
}

// dn/dx_i = dT/du_i (the blend weights are the fractions themselves).
inline float4 vb_value_linear_d(float3 p, vb_tables_ptr T, int4 period) {
    vb_cell c = vb_locate(p, period);
    int h[8];
    vb_corner_hashes(T, c.x0, c.x1, c.y0, c.y1, c.z0, c.z1, h);
    float v[8];
    for (int k = 0; k < 8; ++k) v[k] = T->value[h[k]];
    return vb_trilerp_d(v, c.f.x, c.f.y, c.f.z);
}

// Tricubic Catmull-Rom over the 4x4x4 lattice points around the cell: 16 interpolations
// along x (corners into edges), 4 along y (edges into faces), 1 along z (faces into the
// interior). C1 continuous; it overshoots, bound |n| <= 1.25^3 (sum of |w| is 1.25 at t=1/2).
inline float4 vb_value_cubic_impl(float3 p, vb_tables_ptr T, int4 period, bool want_gradient) {
    int ix = vb_floor_int(p.x), iy = vb_floor_int(p.y), iz = vb_floor_int(p.z);
    float3 f = (float3)(p.x - (float)ix, p.y - (float)iy, p.z - (float)iz);
    float4 wx = vb_catmull_rom_weights(f.x), wy = vb_catmull_rom_weights(f.y),
           wz = vb_catmull_rom_weights(f.z);
    float4 dwx = want_gradient ? vb_catmull_rom_weights_d(f.x) : (float4)(0.0f);
    float4 dwy = want_gradient ? vb_catmull_rom_weights_d(f.y) : (float4)(0.0f);
    float4 dwz = want_gradient ? vb_catmull_rom_weights_d(f.z) : (float4)(0.0f);
    int xs[4];
    for (int a = 0; a < 4; ++a) xs[a] = vb_wrap(ix + a - 1, period.x);
    float4 acc = (float4)(0.0f);  // (value, d/dx, d/dy, d/dz)
    for (int cz = 0; cz < 4; ++cz) {
        int z = vb_wrap(iz + cz - 1, period.z);
        float face = 0.0f, face_dx = 0.0f, face_dy = 0.0f;
        for (int by = 0; by < 4; ++by) {
            int y = vb_wrap(iy + by - 1, period.y);
            float4 row = (float4)(T->value[vb_hash3(T, xs[0], y, z)], T->value[vb_hash3(T, xs[1], y, z)],
                                  T->value[vb_hash3(T, xs[2], y, z)], T->value[vb_hash3(T, xs[3], y, z)]);
            float edge = dot(wx, row);
            float wyb = ((float*)&wy)[by];
            face += wyb * edge;
            if (want_gradient) {
                face_dx += wyb * dot(dwx, row);
                face_dy += ((float*)&dwy)[by] * edge;
            }
        }
        float wzc = ((float*)&wz)[cz];
        acc.x += wzc * face;
        if (want_gradient) {
            acc.y += wzc * face_dx;
            acc.z += wzc * face_dy;
            acc.w += ((float*)&dwz)[cz] * face;
        }
    }
    return acc;
}

inline float vb_value_cubic(float3 p, vb_tables_ptr T, int4 period) {
    return vb_value_cubic_impl(p, T, period, false).x;
}
inline float4 vb_value_cubic_d(float3 p, vb_tables_ptr T, int4 period) {
    return vb_value_cubic_impl(p, T, period, true);
}
