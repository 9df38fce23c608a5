// vb_lattice.h: locating a point in the noise lattice and blending 8 corner values.
#pragma once
#include "vb_inline.h"
#include "vb_hash.h"
#include "vb_params.h"

typedef struct {
    float3 f;                    // fraction inside the cell, each in [0, 1)
    int x0, x1, y0, y1, z0, z1;  // wrapped lattice coordinates of the cell's corners
} vb_cell;

// A point given by its lattice cell (any integer congruent to it modulo the lattice's repeat)
// and its fraction in the cell, each in [0, 1).
typedef struct {
    int4 i;
    float3 f;
} vb_lpoint;

VB_INLINE vb_cell vb_locate_cell(int4 i, float3 f, int4 period) {
    vb_cell c;
    c.f = f;
    c.x0 = vb_wrap(i.x, period.x); c.x1 = vb_wrap(i.x + 1, period.x);
    c.y0 = vb_wrap(i.y, period.y); c.y1 = vb_wrap(i.y + 1, period.y);
    c.z0 = vb_wrap(i.z, period.z); c.z1 = vb_wrap(i.z + 1, period.z);
    return c;
}

// The lattice point of a float point: exact for |p| < 2^31 (the fraction of a float is exact).
VB_INLINE vb_lpoint vb_lattice_point(float3 p) {
    vb_lpoint q;
    q.i = (int4)(vb_floor_int(p.x), vb_floor_int(p.y), vb_floor_int(p.z), 0);
    q.f = (float3)(p.x - (float)q.i.x, p.y - (float)q.i.y, p.z - (float)q.i.z);
    return q;
}

VB_INLINE vb_cell vb_locate(float3 p, int4 period) {
    vb_lpoint q = vb_lattice_point(p);
    return vb_locate_cell(q.i, q.f, period);
}

// The corner hashes of a located cell, the start of every gradient and linear value noise.
VB_INLINE vb_cell vb_hash_cell(vb_cell c, vb_tables_ptr T, int h[8]) {
    vb_corner_hashes(T, c.x0, c.x1, c.y0, c.y1, c.z0, c.z1, h);
    return c;
}

// Fixed-point lattice coordinates (vb_params.h, vb_octave_lattice) of grid voxels. The cell is
// the coordinate's integer part (already reduced modulo the repeat), the fraction its next 24
// bits, exactly representable as a float in [0, 1).
VB_INLINE ulong vb_addmod(ulong a, ulong b, ulong m) { ulong s = a + b; return s >= m ? s - m : s; }

// base + i step, reduced: without a period ulong arithmetic wraps modulo 2^64 = 256 cells; with
// one, the sum of (2^b step) mod modulus over the set bits b of i, so nothing overflows.
VB_INLINE ulong vb_lattice_coord(__global const vb_octave_lattice* L, int axis, int i) {
#ifdef VB_PERIODIC
    ulong acc = L->base[axis];
    for (int b = 0; b < VB_INDEX_BITS; ++b)
        if ((i >> b) & 1) acc = vb_addmod(acc, L->step_pow2[b][axis], L->modulus[axis]);
    return acc;
#else
    return L->base[axis] + (ulong)(uint)i * L->step[axis];
#endif
}

VB_INLINE int vb_fix_cell(ulong x) { return (int)(x >> VB_FIX_BITS); }
VB_INLINE float vb_fix_fraction(ulong x) {
    return (float)((uint)(x >> (VB_FIX_BITS - 24)) & 0xFFFFFFu) * 0x1.0p-24f;
}

// The lattice point of voxel `ijk` in the octave `L`.
VB_INLINE vb_lpoint vb_voxel_lattice(int4 ijk, __global const vb_octave_lattice* L) {
    ulong x = vb_lattice_coord(L, 0, ijk.x), y = vb_lattice_coord(L, 1, ijk.y), z = vb_lattice_coord(L, 2, ijk.z);
    vb_lpoint q;
    q.i = (int4)(vb_fix_cell(x), vb_fix_cell(y), vb_fix_cell(z), 0);
    q.f = (float3)(vb_fix_fraction(x), vb_fix_fraction(y), vb_fix_fraction(z));
    return q;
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
