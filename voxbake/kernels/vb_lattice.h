// vb_lattice.h: locating a point in the noise lattice and blending 8 corner values.
#pragma once
#include "vb_inline.h"
#include "vb_hash.h"

typedef struct {
    float3 f;                    // fraction inside the cell, each in [0, 1)
    int x0, x1, y0, y1, z0, z1;  // wrapped lattice coordinates of the cell's corners
} vb_cell;

VB_INLINE vb_cell vb_locate(float3 p, int4 period) {
    vb_cell c;
    int ix = vb_floor_int(p.x), iy = vb_floor_int(p.y), iz = vb_floor_int(p.z);
    c.f = (float3)(p.x - (float)ix, p.y - (float)iy, p.z - (float)iz);
    c.x0 = vb_wrap(ix, period.x); c.x1 = vb_wrap(ix + 1, period.x);
    c.y0 = vb_wrap(iy, period.y); c.y1 = vb_wrap(iy + 1, period.y);
    c.z0 = vb_wrap(iz, period.z); c.z1 = vb_wrap(iz + 1, period.z);
    return c;
}

// The cell of a point and its corner hashes, the start of every gradient and linear value noise.
VB_INLINE vb_cell vb_cell_hashes(float3 p, vb_tables_ptr T, int4 period, int h[8]) {
    vb_cell c = vb_locate(p, period);
    vb_corner_hashes(T, c.x0, c.x1, c.y0, c.y1, c.z0, c.z1, h);
    return c;
}

// T(u,v,w)=lerp(w, lerp(v, lerp(u,c0,c1), lerp(u,c2,c3)), lerp(v, lerp(u,c4,c5), lerp(u,c6,c7)))
// in Perlin's nesting order, so the rounding matches his reference.
VB_INLINE float vb_trilerp(const float c[8], float u, float v, float w) {
    return vb_lerp(w, vb_lerp(v, vb_lerp(u, c[0], c[1]), vb_lerp(u, c[2], c[3])),
                      vb_lerp(v, vb_lerp(u, c[4], c[5]), vb_lerp(u, c[6], c[7])));
}

// (T, dT/du, dT/dv, dT/dw) of the trilinear blend above.
VB_INLINE float4 vb_trilerp_d(const float c[8], float u, float v, float w) {
    float e00 = vb_lerp(u, c[0], c[1]), e10 = vb_lerp(u, c[2], c[3]);
    float e01 = vb_lerp(u, c[4], c[5]), e11 = vb_lerp(u, c[6], c[7]);
    float f0 = vb_lerp(v, e00, e10), f1 = vb_lerp(v, e01, e11);
    float du = vb_lerp(w, vb_lerp(v, c[1] - c[0], c[3] - c[2]), vb_lerp(v, c[5] - c[4], c[7] - c[6]));
    float dv = vb_lerp(w, e10 - e00, e11 - e01);
    return (float4)(vb_lerp(w, f0, f1), du, dv, f1 - f0);
}

// Offset from corner k (bit 0: +x, bit 1: +y, bit 2: +z) to the point.
VB_INLINE float3 vb_corner_offset(float3 f, int k) {
    return f - (float3)((float)(k & 1), (float)((k >> 1) & 1), (float)((k >> 2) & 1));
}
