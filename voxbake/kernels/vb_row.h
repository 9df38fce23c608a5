// vb_row.h: the basis noises on a row of VB_W voxels of a grid that share x and y and step along
// z (a run of voxels of a dense or brick bake), in explicit vectors. Rows are located in the
// lattice exactly from their voxel indices (vb_octave_lattice, vb_params.h), as the per-voxel
// lattice functions (vb_voxel_lattice) locate single voxels.
// What depends on x and y alone, the first two levels of Perlin's hash, is computed once per
// row; each lane reads only the last level, several consecutive table entries per load
// (vb_tables' pair and quad tables). Each function performs the arithmetic of its scalar twin
// in vb_perlin.h / vb_value.h operation for operation, so rows and points agree bit for bit
// (Perlin 2002's float points in warped and off-lattice builds take Perlin's own order:
// vb_perlin.h).
// The _row_d forms give value and gradient (vb_row_dual) for every basis. Small
// fixed loops are unrolled: rolled, their corner values went through the stack (737 vs 618 M samples/s).
#pragma once
// 8 lanes of ulong (periodic rows) are wider than an AVX2 register: clang warns that passing
// them changes the call ABI, but every function here is inlined, so no call passes them.
#pragma clang diagnostic ignored "-Wpsabi"
#include "vb_inline.h"
#include "vb_interp.h"
#include "vb_lattice.h"

#ifndef VB_W
#define VB_W 16
#endif
#define vb_fw VB_CAT(float, VB_W)
#define vb_iw VB_CAT(int, VB_W)
#define vb_load_w VB_CAT(vload, VB_W)
#define vb_store_w VB_CAT(vstore, VB_W)
#define vb_convert_fw VB_CAT(convert_float, VB_W)
#define vb_convert_iw VB_CAT(convert_int, VB_W)

#define vb_ulw VB_CAT(ulong, VB_W)
#define vb_uw VB_CAT(uint, VB_W)
#define vb_convert_ulw VB_CAT(convert_ulong, VB_W)
#define vb_convert_uw VB_CAT(convert_uint, VB_W)
#define vb_as_uw VB_CAT(as_uint, VB_W)
#if VB_W == 16
#define VB_LANE_IDS ((vb_iw)(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15))
#elif VB_W == 8
#define VB_LANE_IDS ((vb_iw)(0, 1, 2, 3, 4, 5, 6, 7))
#endif

// The first `lanes` values of a row at out + at: one vector store when the row is whole.
VB_INLINE void vb_store_row(vb_fw v, __global float* out, size_t at, int lanes) {
    if (lanes == VB_W) {
        vb_store_w(v, 0, out + at);
    } else {
        float values[VB_W];
        vb_store_w(v, 0, values);
        for (int l = 0; l < lanes; ++l) out[at + l] = values[l];
    }
}
// The same for triples (x, y, z), interleaved: 3 floats per voxel from out + 3 at. An 8-lane
// row is interleaved in registers and stored as three vectors (spotted 1.11x, a gradient
// octave 1.05x, the other textures unchanged on Zen 2, in-process A/Bs); a part row and 16
// lanes go through private arrays, a voxel at a time.
VB_INLINE void vb_store_row3(vb_fw x, vb_fw y, vb_fw z, __global float* out, size_t at, int lanes) {
#if VB_W == 8
    if (lanes == VB_W) {
        float16 xy = (float16)(x, y), zz = (float16)(z, z);  // x: 0-7, y: 8-15, z: 16-23
        __global float* o = out + 3 * at;
        vstore8(shuffle2(xy, zz, (uint8)(0, 8, 16, 1, 9, 17, 2, 10)), 0, o);
        vstore8(shuffle2(xy, zz, (uint8)(18, 3, 11, 19, 4, 12, 20, 5)), 1, o);
        vstore8(shuffle2(xy, zz, (uint8)(13, 21, 6, 14, 22, 7, 15, 23)), 2, o);
        return;
    }
#endif
    float a[VB_W], b[VB_W], c[VB_W];
    vb_store_w(x, 0, a); vb_store_w(y, 0, b); vb_store_w(z, 0, c);
    for (int l = 0; l < lanes; ++l) vstore3((float3)(a[l], b[l], c[l]), at + l, out);
}

typedef struct {
    int x, y;  // voxel indices shared by the row
    int z;     // voxel index of lane 0; lane l is z + l
    __global const vb_octave_lattice* lattice;  // per octave: the grid's lattice coordinates
} vb_row;

// The row of a row kernel's work-item. Dense rows run on global size (ceil(nz / VB_W) and ny,
// each padded to whole groups, nx) in groups of (Gz, Gy, 1) (voxbake.opencl.tuning.row_launch):
// work-item (r, y, x) is the row at voxel (x, y, r VB_W) of a block whose first voxel is
// `index_min` in the grid; `*at` is its first voxel's offset in the block's [x, y, z] output and
// `*lanes` how many of its lanes lie in the block (fewer than VB_W in the last row). A padding
// item past the block (in z or y) gets a row of the block and no lanes: it stores nothing (an
// early return instead cost the row kernels 15-20% of their one-octave rate, AMD Zen 2, as it
// had on Intel).
VB_INLINE vb_row vb_dense_row(int4 index_min, int4 dims, __global const vb_octave_lattice* lattice,
                              size_t* at, int* lanes) {
    int z = get_global_id(0) * VB_W, y = get_global_id(1), x = get_global_id(2);
    *lanes = y < dims.y ? min(VB_W, dims.z - z) : 0;
    y = min(y, dims.y - 1);
    z = min(z, (dims.z - 1) & -VB_W);
    *at = ((size_t)x * dims.y + y) * dims.z + z;
    vb_row p = {index_min.x + x, index_min.y + y, index_min.z + z, lattice};
    return p;
}
// Brick rows (VB_W = 8) run on global size (8, 8, bricks): work-item (y, x, b) is the row (x, y)
// of brick b (brick_origins[b] its first voxel, a multiple of 8); `*at` is the row's offset in
// the [brick, x, y, z] output, ((b*8 + x)*8 + y)*8.
VB_INLINE vb_row vb_brick_row(__global const int4* brick_origins, __global const vb_octave_lattice* lattice,
                              size_t* at) {
    int y = get_global_id(0), x = get_global_id(1), b = get_global_id(2);
    int4 o = brick_origins[b];
    *at = (((size_t)b * 8 + x) * 8 + y) * 8;
    vb_row p = {o.x + x, o.y + y, o.z, lattice};
    return p;
}

// Vector twins of vb_wrap, the fades and the lerp.
// vb_floor_int lane-wise (a true comparison is -1 in a vector, 1 in a scalar).
VB_INLINE vb_iw vb_floor_int_w(vb_fw x) {
#ifdef VB_FLOOR_BUILTIN
    return vb_convert_iw(VB_FLOOR(x));
#else
    vb_iw i = vb_convert_iw(x);
    return i + (x < vb_convert_fw(i));
#endif
}
// With a period, the float quotient corrected by one period either way: a vector integer
// division has no instruction and runs lane by lane (periodic lanes were no faster than the
// scalar kernel with it). Exact for |c| < 2^24: float points are held to that
// (NoiseSpec.check_float_lattice), row cells lie within one period of [0, period).
#ifdef VB_PERIODIC
VB_INLINE vb_iw vb_wrap_w(vb_iw c, int period) {
    vb_iw m = c - vb_floor_int_w(vb_convert_fw(c) / (float)period) * period;
    m = select(m, m + period, m < 0);
    m = select(m, m - period, m >= period);
    return m & 255;
}
#else
VB_INLINE vb_iw vb_wrap_w(vb_iw c, int period) { return c & 255; }
#endif
VB_INLINE vb_fw vb_fade_quintic_w(vb_fw t) {
    vb_fw m = select(1.0f - t, t, t < 0.5f);
    vb_fw s = m * m * m * (m * (m * 6.0f - 15.0f) + 10.0f);
    return select(1.0f - s, s, t < 0.5f);
}
VB_INLINE vb_fw vb_fade_hermite_w(vb_fw t) {
    vb_fw m = select(1.0f - t, t, t < 0.5f);
    vb_fw s = m * m * (3.0f - 2.0f * m);
    return select(1.0f - s, s, t < 0.5f);
}
VB_INLINE vb_fw vb_fade_quintic_d_w(vb_fw t) { return 30.0f * t * t * (t * (t - 2.0f) + 1.0f); }
VB_INLINE vb_fw vb_fade_hermite_d_w(vb_fw t) { return 6.0f * t * (1.0f - t); }
VB_INLINE vb_fw vb_lerp_w(vb_fw t, vb_fw a, vb_fw b) { return fma(t, b - a, a); }  // as vb_lerp

// Lane-wise table reads. Built as one vector literal of per-lane loads, which LLVM turns into
// loads and inserts; going through a private array instead cost 40% of the bake.
#if VB_W == 16
#define VB_LANEWISE(T, t, i, f)                                                                \
    (T)(t[i.s0]f, t[i.s1]f, t[i.s2]f, t[i.s3]f, t[i.s4]f, t[i.s5]f, t[i.s6]f, t[i.s7]f,        \
        t[i.s8]f, t[i.s9]f, t[i.sa]f, t[i.sb]f, t[i.sc]f, t[i.sd]f, t[i.se]f, t[i.sf]f)
#elif VB_W == 8
#define VB_LANEWISE(T, t, i, f) \
    (T)(t[i.s0]f, t[i.s1]f, t[i.s2]f, t[i.s3]f, t[i.s4]f, t[i.s5]f, t[i.s6]f, t[i.s7]f)
#else
#error "VB_W must be 8 or 16"
#endif
#define VB_NOTHING
VB_INLINE vb_iw vb_gather_int(__global const int* t, vb_iw i) { return VB_LANEWISE(vb_iw, t, i, VB_NOTHING); }
VB_INLINE vb_fw vb_gather_float(__global const float* t, vb_iw i) { return VB_LANEWISE(vb_fw, t, i, VB_NOTHING); }
// The four components of t[i] as four vectors.
VB_INLINE void vb_gather_float4(__global const float4* t, vb_iw i, vb_fw out[4]) {
    out[0] = VB_LANEWISE(vb_fw, t, i, .x);
    out[1] = VB_LANEWISE(vb_fw, t, i, .y);
    out[2] = VB_LANEWISE(vb_fw, t, i, .z);
    out[3] = VB_LANEWISE(vb_fw, t, i, .w);
}

#define vb_as_fw VB_CAT(as_float, VB_W)
#define vb_as_iw VB_CAT(as_int, VB_W)

// Lane i of the result is table[index[i]], index[i] < VB_W: one register permute (vpermd,
// vpermps) where the target has it, OpenCL's shuffle elsewhere.
#if defined(__AVX512F__) && VB_W == 16
VB_INLINE vb_iw vb_permute_int(vb_iw table, vb_iw index) { return __builtin_ia32_permvarsi512(table, index); }
VB_INLINE vb_fw vb_permute_float(vb_fw table, vb_iw index) { return __builtin_ia32_permvarsf512(table, index); }
#elif defined(__AVX2__) && VB_W == 8
VB_INLINE vb_iw vb_permute_int(vb_iw table, vb_iw index) { return __builtin_ia32_permvarsi256(table, index); }
VB_INLINE vb_fw vb_permute_float(vb_fw table, vb_iw index) { return __builtin_ia32_permvarsf256(table, index); }
#else
VB_INLINE vb_iw vb_permute_int(vb_iw table, vb_iw index) { return shuffle(table, vb_as_uw(index)); }
VB_INLINE vb_fw vb_permute_float(vb_fw table, vb_iw index) { return shuffle(table, vb_as_uw(index)); }
#endif

// vb_store_row3 of a triple of equal values (a gray colour): each of the three vectors one
// register permute of v.
VB_INLINE void vb_store_row3_same(vb_fw v, __global float* out, size_t at, int lanes) {
#if VB_W == 8
    if (lanes == VB_W) {
        __global float* o = out + 3 * at;
        vstore8(vb_permute_float(v, (int8)(0, 0, 0, 1, 1, 1, 2, 2)), 0, o);
        vstore8(vb_permute_float(v, (int8)(2, 3, 3, 3, 4, 4, 4, 5)), 1, o);
        vstore8(vb_permute_float(v, (int8)(5, 5, 6, 6, 6, 7, 7, 7)), 2, o);
        return;
    }
#endif
    vb_store_row3(v, v, v, out, at, lanes);
}

// An 8-entry table looked up lane-wise by index (only bits 0-2 count): one register permute
// (vpermps on AVX2; on 16 lanes the table twice, so bit 3 picks the same entry). Rows look up
// their corners' gradient terms by gradient code this way (vb_improved_row_corner); the 16-entry
// lookups by hash before them cost two permutes and a blend each on AVX2.
#if VB_W == 16
VB_INLINE vb_fw vb_lookup8(float8 table, vb_iw index) { return vb_permute_float((float16)(table, table), index); }
#else
VB_INLINE vb_fw vb_lookup8(float8 table, vb_iw index) { return vb_permute_float(table, index); }
#endif

// The lattice cell of a row: shared x and y parts, per-lane z. Where the row's lanes fall in
// at most VB_W consecutive z cells (cells at least about a voxel wide), `shared` is set, and a
// lane's z cell is z_first + dz (mod 256): the tables indexed by the last hash level are then
// read as one vector load from z_first and a register permute by dz, not one load per lane.
// Measured per device where it was tuned (-DVB_TUNE_SHARE_CELLS=0 or 1: `voxbake bench
// --tune`, voxbake/opencl/tuning.py); elsewhere a rule per target, as measured: on AVX2
// without AVX-512 (AMD Zen 2) the shared reads made 1-octave Perlin rows 1.5x faster; on
// AVX-512 an earlier measurement found the per-lane reads (vpgatherdd) faster than a load and
// vpermd for Perlin's hashes (0.74-0.79x), and other devices (GPUs) gather well, so there rows
// keep reading per lane. Either way the same values.
#if defined(VB_TUNE_SHARE_CELLS)
#define VB_SHARE_CELLS VB_TUNE_SHARE_CELLS
#elif defined(__AVX2__) && !defined(__AVX512F__)
#define VB_SHARE_CELLS 1
#else
#define VB_SHARE_CELLS 0
#endif
typedef struct {
    float fx, fy;
    vb_fw fz;
    vb_fw wq, dwq, wh, dwh;  // the z fades of fz and their derivatives: quintic (2002), Hermite (1985)
    int ix, iy, x0, x1, y0, y1;
    vb_iw iz, z0;
    int z_first, shared;
    vb_iw dz;
} vb_row_cell;

// The fixed-point z coordinates of the row's lanes, the integers vb_lattice_coord gives voxel
// by voxel: lane 0's plus the lane offsets of the table, reduced modulo the repeat. Without a
// period the repeat is 2^64, and the coordinate's high 32 bits (cell and 24 fraction bits) are
// all a lane needs: 32-bit lanes, the low halves' carry added.
VB_INLINE void vb_row_z(__global const vb_octave_lattice* L, int z, vb_iw* cell, vb_fw* fraction) {
    ulong first = vb_lattice_coord(L, 2, z);
    vb_uw lo_off = VB_CAT(vload, VB_W)(0, L->lane_lo), hi_off = VB_CAT(vload, VB_W)(0, L->lane_hi);
#ifdef VB_PERIODIC
    ulong m = L->modulus[2];
    vb_ulw lanes = (vb_ulw)(first) + ((vb_convert_ulw(hi_off) << (ulong)32) | vb_convert_ulw(lo_off));
    lanes = select(lanes, lanes - m, lanes >= m);
    *cell = vb_convert_iw(lanes >> (ulong)VB_FIX_BITS);
    *fraction = vb_convert_fw(vb_convert_iw(vb_convert_uw(lanes >> (ulong)(VB_FIX_BITS - 24)) & 0xFFFFFFu)) * 0x1.0p-24f;
#else
    vb_uw lo = (vb_uw)((uint)first) + lo_off;
    vb_uw hi = (vb_uw)((uint)(first >> 32)) + hi_off - vb_as_uw(lo < lo_off);  // + carry
    *cell = vb_as_iw(hi >> 24u);                                                // VB_FIX_BITS 56
    *fraction = vb_convert_fw(vb_as_iw(hi & 0xFFFFFFu)) * 0x1.0p-24f;
#endif
}

// A row's z parts in one octave: its lanes' cells and fractions (vb_row_z) and the z fades
// of the fractions with their derivatives. They depend on the octave and the row's first voxel
// z alone, not on its x and y, so the grid kernels read them from a table of the grid's z rows
// made once per lattice (vb_fill_z_rows: the same operations) instead of making them again for
// every row of every column: they were about half of a row's work in a window of Perlin's
// planes. An entry per 8 voxels along z, each field 16 lanes wide (rows of 8 and of 16 lanes
// read the same table): VB_ZROW_FLOATS floats.
typedef struct {
    vb_iw iz;
    vb_fw fz, wq, dwq, wh, dwh;
} vb_zrow;
#define VB_ZROW_FLOATS 96
VB_INLINE vb_zrow vb_zrow_make(__global const vb_octave_lattice* L, int z) {
    vb_zrow r;
    vb_row_z(L, z, &r.iz, &r.fz);
    r.wq = vb_fade_quintic_w(r.fz); r.dwq = vb_fade_quintic_d_w(r.fz);
    r.wh = vb_fade_hermite_w(r.fz); r.dwh = vb_fade_hermite_d_w(r.fz);
    return r;
}
// The z parts of the row from voxel z (in the grid) in octave L: read off L's table where
// it holds them (a row from a multiple of 8 inside its blocks), else made. Each field is its own
// load, so a kernel reads only the fields it uses.
VB_INLINE vb_zrow vb_zrow_at(__global const vb_octave_lattice* L, int z) {
    int4 t = L->z_table;
    if (t.x > 0 && z >= 0 && (z & 7) == 0 && (z >> 3) < t.y) {
        __global const float* e = (__global const float*)L + t.x + (size_t)(z >> 3) * VB_ZROW_FLOATS;
        vb_zrow r;
        r.iz = vb_as_iw(VB_CAT(vload, VB_W)(0, e));
        r.fz = VB_CAT(vload, VB_W)(0, e + 16);
        r.wq = VB_CAT(vload, VB_W)(0, e + 32);
        r.dwq = VB_CAT(vload, VB_W)(0, e + 48);
        r.wh = VB_CAT(vload, VB_W)(0, e + 64);
        r.dwh = VB_CAT(vload, VB_W)(0, e + 80);
        return r;
    }
    return vb_zrow_make(L, z);
}

// The cell's z parts from a row's (the x and y parts kept: the rows of a run share them).
VB_INLINE void vb_row_cell_set_z(vb_row_cell* c, vb_zrow r, int4 period) {
    c->iz = r.iz; c->fz = r.fz;
    c->wq = r.wq; c->dwq = r.dwq; c->wh = r.wh; c->dwh = r.dwh;
    c->z0 = vb_wrap_w(c->iz, period.z);
#ifdef VB_PERIODIC
    c->z_first = 0; c->shared = 0;  // z wraps at the period inside a row: no run of consecutive cells
    c->dz = (vb_iw)(0);
#else
    c->z_first = c->z0.s0;
    c->dz = (c->z0 - c->z_first) & 255;
    c->shared = VB_SHARE_CELLS && all(c->dz < VB_W);
#endif
}

VB_INLINE vb_row_cell vb_row_locate(vb_row p, __global const vb_octave_lattice* L, int4 period) {
    vb_row_cell c;
    ulong x = vb_lattice_coord(L, 0, p.x), y = vb_lattice_coord(L, 1, p.y);
    c.ix = vb_fix_cell(x);
    c.iy = vb_fix_cell(y);
    c.fx = vb_fix_fraction(x);
    c.fy = vb_fix_fraction(y);
    c.x0 = vb_wrap(c.ix, period.x); c.x1 = vb_wrap(c.ix + 1, period.x);
    c.y0 = vb_wrap(c.iy, period.y); c.y1 = vb_wrap(c.iy + 1, period.y);
    vb_row_cell_set_z(&c, vb_zrow_at(L, p.z), period);
    return c;
}

// The row's cell `by` whole cells on (the lattice's repeat applied), its fractions the same.
VB_INLINE vb_row_cell vb_row_cell_moved(vb_row_cell c, int4 by, int4 period) {
    c.ix += by.x; c.iy += by.y; c.iz += by.z;
    c.x0 = vb_wrap(c.ix, period.x); c.x1 = vb_wrap(c.ix + 1, period.x);
    c.y0 = vb_wrap(c.iy, period.y); c.y1 = vb_wrap(c.iy + 1, period.y);
    c.z0 = vb_wrap_w(c.iz, period.z);
#ifndef VB_PERIODIC
    c.z_first = c.z0.s0;  // dz and shared stay: every lane's cell moved alike, modulo 256
#endif
    return c;
}

// p[p[x] + y] of the row's 4 (x, y) lattice columns, k = dy*2 + dx: the hash levels a row shares.
VB_INLINE void vb_row_columns(vb_tables_ptr T, const vb_row_cell* c, int base[4]) {
    __global const int* p = T->perm;
    base[0] = p[p[c->x0] + c->y0]; base[1] = p[p[c->x1] + c->y0];
    base[2] = p[p[c->x0] + c->y1]; base[3] = p[p[c->x1] + c->y1];
}

// t[i + z0] for each lane where the row's cells are shared (i + z_first + VB_W <= the table's
// length): one load from the row's first cell and a register permute. Per-lane reads
// elsewhere take t + i as their base and z0 as their indices, so that the reads of a row's
// columns share one set of lane addresses (per column, adding i to the indices made them
// again: 11-14% of an 8-octave bake).
VB_INLINE vb_iw vb_row_shared_int(__global const int* t, int i, const vb_row_cell* c) {
    return vb_permute_int(VB_CAT(vload, VB_W)(0, t + i + c->z_first), c->dz);
}
VB_INLINE vb_fw vb_row_shared_float(__global const float* t, int i, const vb_row_cell* c) {
    return vb_permute_float(VB_CAT(vload, VB_W)(0, t + i + c->z_first), c->dz);
}

#ifdef VB_PERIODIC
// Hashes of the 8 corners, h[(dz*2 + dy)*2 + dx], as vb_corner_hashes computes them: periodic
// rows of the bases that read the hashes' tables (Perlin 1985, trilinear value noise), whose
// unperiodic rows read their corners' values by column instead.
VB_INLINE void vb_row_corner_hashes(vb_tables_ptr T, const vb_row_cell* c, int4 period, vb_iw h[8]) {
    int base[4];
    vb_row_columns(T, c, base);
    __global const int* p = T->perm;
    vb_iw z1 = vb_wrap_w(c->iz + 1, period.z);
    #pragma unroll
    for (int k = 0; k < 4; ++k) {
        h[k] = vb_gather_int(p + base[k], c->z0);
        h[k + 4] = vb_gather_int(p + base[k], z1);
    }
}
#endif

#ifndef VB_PERIODIC
// vb_row_corner_codes read lane by lane at the lanes' z cells z0 from the row's columns `base`
// (rows whose lanes do not share cells; the runs' rows apart, vb_run.h).
VB_INLINE void vb_row_codes_apart(vb_tables_ptr T, const int base[4], vb_iw z0, vb_iw h[8]) {
    #pragma unroll
    for (int k = 0; k < 4; ++k) {
        vb_iw pair = vb_gather_int(T->pair_grad + base[k], z0);
        h[k] = pair;
        h[k + 4] = pair >> 16;
    }
}
#endif
// Perlin 2002's gradient codes (tables.py GRAD_CODES) of the 8 corners, h[(dz*2 + dy)*2 + dx],
// of the hashes vb_corner_hashes computes. Without a period z1 = z0 + 1 (the table repeats),
// so one pair_grad read gives both z corners; the lower corner's entry keeps the upper's code
// in its bits 16-31, which vb_improved_row_corner never reads.
VB_INLINE void vb_row_corner_codes(vb_tables_ptr T, const vb_row_cell* c, int4 period, vb_iw h[8]) {
    int base[4];
    vb_row_columns(T, c, base);
#ifdef VB_PERIODIC
    vb_iw z1 = vb_wrap_w(c->iz + 1, period.z);
    #pragma unroll
    for (int k = 0; k < 4; ++k) {
        h[k] = vb_gather_int(T->perm_grad + base[k], c->z0);
        h[k + 4] = vb_gather_int(T->perm_grad + base[k], z1);
    }
#else
    if (c->shared) {  // one choice for the four reads
        #pragma unroll
        for (int k = 0; k < 4; ++k) {
            vb_iw pair = vb_row_shared_int(T->pair_grad, base[k], c);
            h[k] = pair;
            h[k + 4] = pair >> 16;
        }
    } else {
        vb_row_codes_apart(T, base, c->z0, h);
    }
#endif
}

// vb_trilerp lane-wise (rows broadcast their shared u and v).
VB_INLINE vb_fw vb_trilerp_w(const vb_fw c[8], vb_fw u, vb_fw v, vb_fw w) {
    return vb_lerp_w(w, vb_lerp_w(v, vb_lerp_w(u, c[0], c[1]), vb_lerp_w(u, c[2], c[3])),
                        vb_lerp_w(v, vb_lerp_w(u, c[4], c[5]), vb_lerp_w(u, c[6], c[7])));
}

// vb_improved_grad_xy and vb_improved_grad_z lane-wise, negation a flip of the sign bit.
VB_INLINE vb_fw vb_improved_grad_xy_w(vb_iw hash, vb_fw x, vb_fw y) {
    vb_iw h = hash & 15;
    vb_fw u = select(y, x, h < 8), v = select(x, y, h < 4);
    vb_fw sv = vb_as_fw(vb_as_iw(v) ^ ((h & 2) << 30));
    return vb_as_fw(vb_as_iw(u) ^ ((h & 1) << 31)) + select((vb_fw)(0.0f), sv, (h < 4) | ((h & 13) == 12));
}
VB_INLINE vb_fw vb_improved_grad_z_w(vb_iw hash) {
    vb_iw h = hash & 15;
    vb_fw one = vb_as_fw(vb_as_iw((vb_fw)(1.0f)) ^ ((h & 2) << 30));
    return select((vb_fw)(0.0f), one, (h >= 4) & ((h & 13) != 12));
}
// The x and y components lane-wise (vb_grad_sx, vb_grad_sy: +-1, or +0).
VB_INLINE void vb_improved_grad_xy_components_w(vb_iw hash, vb_fw* gx, vb_fw* gy) {
    vb_iw h = hash & 15, u_is_x = h < 8;
    vb_fw zero = (vb_fw)(0.0f), one = (vb_fw)(1.0f);
    vb_fw su = vb_as_fw(vb_as_iw(one) ^ (h << 31)), sv = vb_as_fw(vb_as_iw(one) ^ ((h & 2) << 30));
    *gx = select(select(zero, sv, (h & 13) == 12), su, u_is_x);
    *gy = select(su, select(zero, sv, h < 4), u_is_x);
}
// vb_improved_grad_xy_d and vb_improved_grad_z lane-wise at once: the x-y terms, *zc, *gx, *gy.
VB_INLINE vb_fw vb_improved_grad_parts_w(vb_iw hash, vb_fw x, vb_fw y, vb_fw* zc, vb_fw* gx, vb_fw* gy) {
    *zc = vb_improved_grad_z_w(hash);
    vb_improved_grad_xy_components_w(hash, gx, gy);
    return vb_improved_grad_xy_w(hash, x, y);
}
// The 8 distinct x-y terms of Perlin's gradients at a row's x and y, by gradient code (tables.py
// GRAD_CODES): x+y, -x+y, x-y, -x-y, x+0, -x+0, y+0, -y+0, each the sum vb_improved_grad_xy_w
// makes for the hashes of that code, so a lookup gives its value bit for bit.
VB_INLINE float8 vb_improved_xy_table(float x, float y) {
    return (float8)(x, -x, x, -x, x, -x, y, -y) + (float8)(y, y, -y, -y, 0.0f, 0.0f, 0.0f, 0.0f);
}
// vb_improved_plane lane-wise: a plane's blended x-y terms *a and z coefficients *b from its 4
// corner hashes, x0 = fx, x1 = fx - 1, y0 = fy, y1 = fy - 1 and the fades u, v.
VB_INLINE void vb_improved_plane_w(const vb_iw h[4], vb_fw x0, vb_fw x1, vb_fw y0, vb_fw y1, vb_fw u, vb_fw v,
                                   vb_fw* a, vb_fw* b) {
    vb_fw xy0 = vb_improved_grad_xy_w(h[0], x0, y0), xy1 = vb_improved_grad_xy_w(h[1], x1, y0);
    vb_fw xy2 = vb_improved_grad_xy_w(h[2], x0, y1), xy3 = vb_improved_grad_xy_w(h[3], x1, y1);
    vb_fw z0 = vb_improved_grad_z_w(h[0]), z1 = vb_improved_grad_z_w(h[1]);
    vb_fw z2 = vb_improved_grad_z_w(h[2]), z3 = vb_improved_grad_z_w(h[3]);
    *a = vb_lerp_w(v, vb_lerp_w(u, xy0, xy1), vb_lerp_w(u, xy2, xy3));
    *b = vb_lerp_w(v, vb_lerp_w(u, z0, z1), vb_lerp_w(u, z2, z3));
}
// A point's value from its planes' blends (lower: a0, b0; upper: a1, b1), as vb_perlin_improved_value.
VB_INLINE vb_fw vb_planes_value_w(vb_fw a0, vb_fw b0, vb_fw a1, vb_fw b1, vb_fw fz, vb_fw w) {  // as vb_planes_value
    return vb_lerp_w(w, fma(b0, fz, a0), fma(b1, fz - 1.0f, a1));
}
VB_INLINE vb_fw vb_improved_planes_value_w(vb_fw a0, vb_fw b0, vb_fw a1, vb_fw b1, vb_fw fz) {
    return vb_planes_value_w(a0, b0, a1, b1, fz, vb_fade_quintic_w(fz));
}
// vb_plane_blend lane-wise.
VB_INLINE void vb_plane_blend_w(const vb_fw xy[4], const vb_fw zc[4], vb_fw u, vb_fw v, vb_fw* a, vb_fw* b) {
    *a = vb_lerp_w(v, vb_lerp_w(u, xy[0], xy[1]), vb_lerp_w(u, xy[2], xy[3]));
    *b = vb_lerp_w(v, vb_lerp_w(u, zc[0], zc[1]), vb_lerp_w(u, zc[2], zc[3]));
}
// vb_perlin_improved_value lane-wise from the 8 corner hashes.
VB_INLINE vb_fw vb_perlin_improved_value_w(const vb_iw h[8], vb_fw fx, vb_fw fy, vb_fw fz, vb_fw u, vb_fw v) {
    vb_fw a0, b0, a1, b1, x1 = fx - 1.0f, y1 = fy - 1.0f;
    vb_improved_plane_w(h, fx, x1, fy, y1, u, v, &a0, &b0);
    vb_improved_plane_w(h + 4, fx, x1, fy, y1, u, v, &a1, &b1);
    return vb_improved_planes_value_w(a0, b0, a1, b1, fz);
}
// The x and y components by gradient code (its bits 0-2), as vb_improved_grad_xy_components_w
// gives them: +-1 or +0.
#define VB_GRAD_X8 ((float8)(1, -1, 1, -1, 1, -1, 0, 0))
#define VB_GRAD_Y8 ((float8)(1, 1, -1, -1, 0, 0, 1, -1))
// A row's corner k (k = dy*2 + dx) terms at gradient codes `code` (a pair_grad entry reads as
// its lower code: only bits 0-15 count): *xy, *zc and (with gx) the x and y components *gx,
// *gy, for the row's x and y. The x-y term and the components are one register lookup of 8
// each (vb_improved_xy_table: a table a corner and row), the z coefficient the float the
// code's bits 7-15 hold (sign and exponent), a shift and a mask: the lookups are register
// shuffles, and the shuffle units are what a row's lanes wait on (with the per-lane reads'
// inserts). Against the 16-entry lookups by hash before (two permutes and a blend each on
// AVX2, the z coefficient a lookup too, selects for gx and gy) Perlin's fBm 8 ran 1.28-1.35x
// at 128^3 with a lookup of 8 for the z coefficient, and its bits gave 1.10-1.13x more (the
// gradient's fBm 8 1.06x); one octave 1.10-1.17x (AMD Zen 2); the same bits.
VB_INLINE void vb_improved_row_corner(const vb_row_cell* c, vb_iw code, int k, vb_fw* xy, vb_fw* zc, vb_fw* gx,
                                      vb_fw* gy) {
    *xy = vb_lookup8(vb_improved_xy_table(c->fx - (float)(k & 1), c->fy - (float)(k >> 1)), code);
    *zc = vb_as_fw(vb_as_iw(vb_as_uw(code) << 16u) & (int)0xFF800000);
    if (gx) {
        *gx = vb_lookup8(VB_GRAD_X8, code);
        *gy = vb_lookup8(VB_GRAD_Y8, code);
    }
}
// A row's plane blends (a, b) as vb_improved_plane from the gradient codes h of the plane's 4
// corners (a vector of them: a lane's, or in a window a plane's per lane), the x-y terms from
// the row's tables.
VB_INLINE void vb_improved_row_plane(const vb_row_cell* c, const vb_iw h[4], vb_fw* a, vb_fw* b) {
    vb_fw u = (vb_fw)(vb_fade_quintic(c->fx)), v = (vb_fw)(vb_fade_quintic(c->fy)), xy[4], zc[4];
    #pragma unroll
    for (int k = 0; k < 4; ++k) vb_improved_row_corner(c, h[k], k, &xy[k], &zc[k], 0, 0);
    *a = vb_lerp_w(v, vb_lerp_w(u, xy[0], xy[1]), vb_lerp_w(u, xy[2], xy[3]));
    *b = vb_lerp_w(v, vb_lerp_w(u, zc[0], zc[1]), vb_lerp_w(u, zc[2], zc[3]));
}
// vb_perlin_improved_value on a row from its corners' gradient codes.
VB_INLINE vb_fw vb_perlin_improved_row_value(const vb_row_cell* c, const vb_iw h[8]) {
    vb_fw a0, b0, a1, b1;
    vb_improved_row_plane(c, h, &a0, &b0);
    vb_improved_row_plane(c, h + 4, &a1, &b1);
    return vb_planes_value_w(a0, b0, a1, b1, c->fz, c->wq);
}

// A window of planes: lane j holds the blends (a, b) of the lattice plane `first` + j along the
// row's column, from one load of each column's gradient codes (pair_grad[column + first + j],
// read as its lower code). A voxel in cell first + dz reads its two
// planes' blends at dz and dz + 1 by register permutes.
VB_INLINE void vb_improved_window(const vb_row_cell* c, const int base[4], int first, vb_tables_ptr T, vb_fw* a,
                                  vb_fw* b) {
    vb_iw h[4];
    #pragma unroll
    for (int k = 0; k < 4; ++k) h[k] = VB_CAT(vload, VB_W)(0, T->pair_grad + base[k] + first);
    vb_improved_row_plane(c, h, a, b);
}
// A voxel's value from a window of planes (a, b; its cell dz from the window's first, w its z fade).
VB_INLINE vb_fw vb_window_value_w(vb_fw a, vb_fw b, vb_iw dz, vb_fw fz, vb_fw w) {
    vb_iw up = dz + 1;
    return vb_planes_value_w(vb_permute_float(a, dz), vb_permute_float(b, dz), vb_permute_float(a, up),
                             vb_permute_float(b, up), fz, w);
}

// Rows whose lanes fall in at most VB_W - 1 consecutive cells (VB_SHARE_CELLS rules) take their
// planes from one window: a plane's blend once per row instead of once per lane and plane.
VB_INLINE int vb_improved_row_windowed(const vb_row_cell* c) {
#ifdef VB_PERIODIC
    return 0;
#else
    return c->shared && all(c->dz < VB_W - 1);
#endif
}
VB_INLINE vb_fw vb_perlin_improved_row_windowed(const vb_row_cell* c, vb_tables_ptr T) {
    int base[4];
    vb_row_columns(T, c, base);
    vb_fw a, b;
    vb_improved_window(c, base, c->z_first, T, &a, &b);
    return vb_window_value_w(a, b, c->dz, c->fz, c->wq);
}

VB_INLINE vb_fw vb_perlin_improved_row(vb_row_cell c, vb_tables_ptr T, int4 period) {
    if (vb_improved_row_windowed(&c)) return vb_perlin_improved_row_windowed(&c, T);
    vb_iw h[8];
    vb_row_corner_codes(T, &c, period, h);
    return vb_perlin_improved_row_value(&c, h);
}

// t[i + z] of each lane's cell z, read `shared`: by one load and a permute (vb_row_shared_float),
// else per lane. Callers pass a constant. (Two loads and a 16-entry lookup where the lanes span
// at most 16 cells made classic rows there 1.22x faster but fBm 8 only 1.02x, and its third
// copy of the reads cost a classic program and its kernels 10% more compile time.)
VB_INLINE vb_fw vb_row_read(__global const float* t, int i, const vb_row_cell* c, int shared) {
    return shared ? vb_row_shared_float(t, i, c) : vb_gather_float(t + i, c->z0);
}
// G[p[column + z]] of a row's 8 corners by component (grad_perm: no hash values needed), read as
// vb_row_read.
VB_INLINE void vb_classic_row_read(vb_tables_ptr T, const vb_row_cell* c, int shared, vb_fw gx[8], vb_fw gy[8],
                                   vb_fw gz[8]) {
    int base[4];
    vb_row_columns(T, c, base);
    #pragma unroll
    for (int k = 0; k < 8; ++k) {
        int i = base[k & 3] + (k >> 2);
        gx[k] = vb_row_read(T->grad_perm[0], i, c, shared);
        gy[k] = vb_row_read(T->grad_perm[1], i, c, shared);
        gz[k] = vb_row_read(T->grad_perm[2], i, c, shared);
    }
}
// Perlin 1985's pair reads where they are measured faster (-DVB_TUNE_CLASSIC_PAIRS=0 or 1, as
// VB_TUNE_SHARE_CELLS), else by rule: where AVX has the transposes' builtins, but not on
// AVX-512 (not measured there); the same values either way.
#if defined(VB_TUNE_CLASSIC_PAIRS)
#define VB_CLASSIC_PAIRS_WANTED VB_TUNE_CLASSIC_PAIRS
#elif defined(__AVX512F__)
#define VB_CLASSIC_PAIRS_WANTED 0
#else
#define VB_CLASSIC_PAIRS_WANTED 1
#endif
#if VB_W == 8 && !defined(VB_PERIODIC) && defined(__AVX__) && VB_CLASSIC_PAIRS_WANTED
// Perlin 1985's corner gradients of 8 lanes from grad_pair: lane l's one 32-byte read l[l] =
// (G[p[i]], 0, G[p[i+1]], 0) holds a column's both z corners, and the 8 reads are transposed to
// components in registers (an 8 x 8 transpose of its 6 used rows: unpacks, shuffles within
// 128-bit halves, a cross of the halves), *lower = (gx, gy, gz) of the lower corner, *upper the
// upper's. 32 reads and 80 shuffles a row instead of 192 reads and their inserts (Perlin 1985's
// fBm 8 1.57x at 128^3, Zen 2). Each stage's results pass VB_KEEP (vb_inline.h): without it
// LLVM merged the stages into per-element broadcasts and blends that ran no faster. Measured on
// AVX2 without AVX-512 (Zen 2); the builtins need AVX, so AVX-only CPUs (not measured) take it
// too, and AVX-512 builds keep the per-lane reads unless tuned.
#define VB_UNPCKL(a, b) __builtin_shufflevector(a, b, 0, 8, 1, 9, 4, 12, 5, 13)
#define VB_UNPCKH(a, b) __builtin_shufflevector(a, b, 2, 10, 3, 11, 6, 14, 7, 15)
#define VB_CLASSIC_PAIRS 1
VB_INLINE void vb_classic_pairs_transpose(const float8 l[8], vb_fw lower[3], vb_fw upper[3]) {
    float8 a0 = VB_UNPCKL(l[0], l[1]), a1 = VB_UNPCKH(l[0], l[1]), a2 = VB_UNPCKL(l[2], l[3]), a3 = VB_UNPCKH(l[2], l[3]);
    float8 a4 = VB_UNPCKL(l[4], l[5]), a5 = VB_UNPCKH(l[4], l[5]), a6 = VB_UNPCKL(l[6], l[7]), a7 = VB_UNPCKH(l[6], l[7]);
    VB_KEEP(a0); VB_KEEP(a1); VB_KEEP(a2); VB_KEEP(a3); VB_KEEP(a4); VB_KEEP(a5); VB_KEEP(a6); VB_KEEP(a7);
    float8 b[3] = {__builtin_ia32_shufps256(a0, a2, 0x44), __builtin_ia32_shufps256(a0, a2, 0xEE),
                   __builtin_ia32_shufps256(a1, a3, 0x44)};
    float8 d[3] = {__builtin_ia32_shufps256(a4, a6, 0x44), __builtin_ia32_shufps256(a4, a6, 0xEE),
                   __builtin_ia32_shufps256(a5, a7, 0x44)};
    #pragma unroll
    for (int i = 0; i < 3; ++i) {
        VB_KEEP(b[i]); VB_KEEP(d[i]);
        lower[i] = __builtin_ia32_vperm2f128_ps256(b[i], d[i], 0x20);
        upper[i] = __builtin_ia32_vperm2f128_ps256(b[i], d[i], 0x31);
    }
}
// Corners k (lower) and k + 4 (upper) of 8 lanes by component from the lanes' pair reads l.
VB_INLINE void vb_classic_pairs_corners(const float8 l[8], int k, vb_fw gx[8], vb_fw gy[8], vb_fw gz[8]) {
    vb_fw lower[3], upper[3];
    vb_classic_pairs_transpose(l, lower, upper);
    gx[k] = lower[0]; gy[k] = lower[1]; gz[k] = lower[2];
    gx[k + 4] = upper[0]; gy[k + 4] = upper[1]; gz[k + 4] = upper[2];
}
// The same, lane l's pair read at t[i[l]].
VB_INLINE void vb_classic_pairs_column(__global const float8* t, vb_iw i, int k, vb_fw gx[8], vb_fw gy[8],
                                       vb_fw gz[8]) {
    float8 l[8] = {t[i.s0], t[i.s1], t[i.s2], t[i.s3], t[i.s4], t[i.s5], t[i.s6], t[i.s7]};
    vb_classic_pairs_corners(l, k, gx, gy, gz);
}
// A row's 8 corners' gradients by component, read per lane from grad_pair (as vb_classic_row_read
// per lane).
VB_INLINE void vb_classic_row_read_pairs(vb_tables_ptr T, const vb_row_cell* c, vb_fw gx[8], vb_fw gy[8],
                                         vb_fw gz[8]) {
    int base[4];
    vb_row_columns(T, c, base);
    #pragma unroll
    for (int k = 0; k < 4; ++k) vb_classic_pairs_column(T->grad_pair + base[k], c->z0, k, gx, gy, gz);
}
#endif
// The gradients G[h] of a row's 8 corners by component, k = (dz*2 + dy)*2 + dx: without a period
// from grad_perm, shared or per lane (per lane: 1.33x the hashes' two levels of per-lane
// reads), with one through the hashes.
VB_INLINE void vb_perlin_classic_row_gradients(const vb_row_cell* cell, vb_tables_ptr T, int4 period, vb_fw gx[8],
                                               vb_fw gy[8], vb_fw gz[8]) {
    vb_row_cell c = *cell;
#ifndef VB_PERIODIC
    if (c.shared)
        vb_classic_row_read(T, &c, 1, gx, gy, gz);
    else
#ifdef VB_CLASSIC_PAIRS
        vb_classic_row_read_pairs(T, &c, gx, gy, gz);
#else
        vb_classic_row_read(T, &c, 0, gx, gy, gz);
#endif
#else
    vb_iw h[8];
    vb_row_corner_hashes(T, &c, period, h);
    #pragma unroll
    for (int k = 0; k < 8; ++k) {
        vb_fw g[4];
        vb_gather_float4(T->grad, h[k], g);
        gx[k] = g[0]; gy[k] = g[1]; gz[k] = g[2];
    }
#endif
}
// A plane's terms of Perlin 1985 at the row's x and y from its 4 corners' gradient components, as
// vb_classic_plane_terms: xy = G.x (fx - dx) + G.y (fy - dy), zc = G.z.
VB_INLINE void vb_classic_row_terms(const vb_row_cell* c, const vb_fw gx[4], const vb_fw gy[4], const vb_fw gz[4],
                                    vb_fw xy[4], vb_fw zc[4]) {
    #pragma unroll
    for (int k = 0; k < 4; ++k) {
        xy[k] = gx[k] * (vb_fw)(c->fx - (float)(k & 1)) + gy[k] * (vb_fw)(c->fy - (float)(k >> 1));
        zc[k] = gz[k];
    }
}
// A window of Perlin 1985 planes (as vb_improved_window): lane j the plane `first` + j, its
// corners' gradients G[p[column + first + j]] by one load per component and column.
VB_INLINE void vb_classic_window_gradients(const int base[4], int first, vb_tables_ptr T, vb_fw gx[4], vb_fw gy[4],
                                           vb_fw gz[4]) {
    #pragma unroll
    for (int k = 0; k < 4; ++k) {
        gx[k] = VB_CAT(vload, VB_W)(0, T->grad_perm[0] + base[k] + first);
        gy[k] = VB_CAT(vload, VB_W)(0, T->grad_perm[1] + base[k] + first);
        gz[k] = VB_CAT(vload, VB_W)(0, T->grad_perm[2] + base[k] + first);
    }
}
VB_INLINE void vb_classic_window(const vb_row_cell* c, const int base[4], int first, vb_tables_ptr T, vb_fw* a,
                                 vb_fw* b) {
    vb_fw gx[4], gy[4], gz[4], xy[4], zc[4];
    vb_classic_window_gradients(base, first, T, gx, gy, gz);
    vb_classic_row_terms(c, gx, gy, gz, xy, zc);
    vb_plane_blend_w(xy, zc, (vb_fw)(vb_fade_hermite(c->fx)), (vb_fw)(vb_fade_hermite(c->fy)), a, b);
}

// As vb_perlin_classic_c: from one window where the row's lanes share cells, else each lane's
// corners.
VB_INLINE vb_fw vb_perlin_classic_row(vb_row_cell c, vb_tables_ptr T, int4 period) {
    vb_fw w = c.wh;
    if (vb_improved_row_windowed(&c)) {
        int base[4];
        vb_row_columns(T, &c, base);
        vb_fw a, b;
        vb_classic_window(&c, base, c.z_first, T, &a, &b);
        return vb_window_value_w(a, b, c.dz, c.fz, w);
    }
    vb_fw gx[8], gy[8], gz[8], xy[4], zc[4], a0, b0, a1, b1;
    vb_fw u = (vb_fw)(vb_fade_hermite(c.fx)), v = (vb_fw)(vb_fade_hermite(c.fy));
    vb_perlin_classic_row_gradients(&c, T, period, gx, gy, gz);
    vb_classic_row_terms(&c, gx, gy, gz, xy, zc);
    vb_plane_blend_w(xy, zc, u, v, &a0, &b0);
    vb_classic_row_terms(&c, gx + 4, gy + 4, gz + 4, xy, zc);
    vb_plane_blend_w(xy, zc, u, v, &a1, &b1);
    return vb_planes_value_w(a0, b0, a1, b1, c.fz, w);
}

// The corner values V[h] of trilinear value noise on a row.
VB_INLINE void vb_value_linear_row_corners(const vb_row_cell* cell, vb_tables_ptr T, int4 period, vb_fw v[8]) {
    vb_row_cell c = *cell;
#ifndef VB_PERIODIC
    // V[p[column + z]], no hash values needed (per lane: 1.9x the hashes' two levels of reads)
    int base[4];
    vb_row_columns(T, &c, base);
    if (c.shared) {
        #pragma unroll
        for (int k = 0; k < 8; ++k) v[k] = vb_row_read(T->value_perm, base[k & 3] + (k >> 2), &c, 1);
    } else {
        #pragma unroll
        for (int k = 0; k < 8; ++k) v[k] = vb_row_read(T->value_perm, base[k & 3] + (k >> 2), &c, 0);
    }
#else
    vb_iw h[8];
    vb_row_corner_hashes(T, &c, period, h);
    #pragma unroll
    for (int k = 0; k < 8; ++k) v[k] = vb_gather_float(T->value, h[k]);
#endif
}

VB_INLINE vb_fw vb_value_linear_row(vb_row_cell c, vb_tables_ptr T, int4 period) {
    vb_fw v[8];
    vb_value_linear_row_corners(&c, T, period, v);
    return vb_trilerp_w(v, (vb_fw)(c.fx), (vb_fw)(c.fy), c.fz);
}

// --- value and gradient on rows: vb_row_dual, the lane-wise twins of the _d functions ---------

// (n, dn/dx, dn/dy, dn/dz) on a row, each a vector of its lanes.
typedef struct {
    vb_fw v, x, y, z;
} vb_row_dual;

// The dual-number operations of vb_fractal.h's mode 4 (float4), lane-wise and in the same
// order, so that a gradient row equals the voxel kernel's result bit for bit.
VB_INLINE vb_row_dual vb_rd_const(float c) {
    vb_row_dual r = {(vb_fw)(c), (vb_fw)(0.0f), (vb_fw)(0.0f), (vb_fw)(0.0f)};
    return r;
}
VB_INLINE vb_row_dual vb_rd_add(vb_row_dual a, vb_row_dual b) {
    vb_row_dual r = {a.v + b.v, a.x + b.x, a.y + b.y, a.z + b.z};
    return r;
}
VB_INLINE vb_row_dual vb_rd_scale(float s, vb_row_dual a) {
    vb_row_dual r = {s * a.v, s * a.x, s * a.y, s * a.z};
    return r;
}
VB_INLINE vb_row_dual vb_rd_mul(vb_row_dual a, vb_row_dual b) {  // as vb_dual_mul
    vb_row_dual r = {a.v * b.v, a.v * b.x + b.v * a.x, a.v * b.y + b.v * a.y, a.v * b.z + b.v * a.z};
    return r;
}
VB_INLINE vb_row_dual vb_rd_addc(vb_row_dual a, float c) {  // a + (c, 0, 0, 0)
    vb_row_dual r = {a.v + c, a.x + 0.0f, a.y + 0.0f, a.z + 0.0f};
    return r;
}
VB_INLINE vb_row_dual vb_rd_negc(vb_row_dual a, float c) {  // (c, 0, 0, 0) - a
    vb_row_dual r = {c - a.v, 0.0f - a.x, 0.0f - a.y, 0.0f - a.z};
    return r;
}
VB_INLINE vb_row_dual vb_rd_select(vb_row_dual a, vb_row_dual b, vb_iw m) {
    vb_row_dual r = {select(a.v, b.v, m), select(a.x, b.x, m), select(a.y, b.y, m), select(a.z, b.z, m)};
    return r;
}
VB_INLINE vb_row_dual vb_rd_abs(vb_row_dual a) {  // as vb_dual_abs: -a where a.v < 0
    vb_row_dual n = {-a.v, -a.x, -a.y, -a.z};
    return vb_rd_select(a, n, a.v < 0.0f);
}
VB_INLINE vb_row_dual vb_rd_clamp01(vb_row_dual a) {  // as vb_dual_clamp01
    return vb_rd_select(vb_rd_select(a, vb_rd_const(1.0f), a.v >= 1.0f), vb_rd_const(0.0f), a.v <= 0.0f);
}
VB_INLINE vb_row_dual vb_rd_min1(vb_row_dual a) {  // as vb_dual_min1
    return vb_rd_select(a, vb_rd_const(1.0f), a.v > 1.0f);
}

// (T, dT/du, dT/dv, dT/dw), as vb_trilerp_d, lane-wise.
VB_INLINE vb_row_dual vb_trilerp_d_w(const vb_fw c[8], vb_fw u, vb_fw v, vb_fw w) {
    vb_fw e00 = vb_lerp_w(u, c[0], c[1]), e10 = vb_lerp_w(u, c[2], c[3]);
    vb_fw e01 = vb_lerp_w(u, c[4], c[5]), e11 = vb_lerp_w(u, c[6], c[7]);
    vb_fw f0 = vb_lerp_w(v, e00, e10), f1 = vb_lerp_w(v, e01, e11);
    vb_row_dual t;
    t.v = vb_lerp_w(w, f0, f1);
    t.x = vb_lerp_w(w, vb_lerp_w(v, c[1] - c[0], c[3] - c[2]), vb_lerp_w(v, c[5] - c[4], c[7] - c[6]));
    t.y = vb_lerp_w(w, e10 - e00, e11 - e01);
    t.z = f1 - f0;
    return t;
}

// vb_improved_plane_d lane-wise, from the corners' terms (xy, zc, gx, gy by corner k = dy*2 + dx).
VB_INLINE void vb_improved_plane_d_w(const vb_fw xy[4], const vb_fw zc[4], const vb_fw gx[4], const vb_fw gy[4],
                                     vb_fw u, vb_fw v, vb_fw du, vb_fw dv, vb_fw out[6]) {
    vb_fw e0 = vb_lerp_w(u, xy[0], xy[1]), e1 = vb_lerp_w(u, xy[2], xy[3]);
    vb_fw z0 = vb_lerp_w(u, zc[0], zc[1]), z1 = vb_lerp_w(u, zc[2], zc[3]);
    out[0] = vb_lerp_w(v, e0, e1);
    out[1] = vb_lerp_w(v, z0, z1);
    out[2] = vb_lerp_w(v, vb_lerp_w(u, gx[0], gx[1]), vb_lerp_w(u, gx[2], gx[3])) +
             du * vb_lerp_w(v, xy[1] - xy[0], xy[3] - xy[2]);
    out[3] = du * vb_lerp_w(v, zc[1] - zc[0], zc[3] - zc[2]);
    out[4] = vb_lerp_w(v, vb_lerp_w(u, gy[0], gy[1]), vb_lerp_w(u, gy[2], gy[3])) + dv * (e1 - e0);
    out[5] = dv * (z1 - z0);
}
// The same from a plane's 4 corner hashes at lane-wise x0 = fx, x1 = fx - 1, y0 = fy, y1 = fy - 1.
VB_INLINE void vb_improved_plane_hashes_d_w(const vb_iw h[4], vb_fw x0, vb_fw x1, vb_fw y0, vb_fw y1, vb_fw u, vb_fw v,
                                            vb_fw du, vb_fw dv, vb_fw out[6]) {
    vb_fw xy[4], zc[4], gx[4], gy[4];
    #pragma unroll
    for (int k = 0; k < 4; ++k)
        xy[k] = vb_improved_grad_parts_w(h[k], k & 1 ? x1 : x0, k >> 1 ? y1 : y0, &zc[k], &gx[k], &gy[k]);
    vb_improved_plane_d_w(xy, zc, gx, gy, u, v, du, dv, out);
}
// vb_improved_planes_d lane-wise.
VB_INLINE vb_row_dual vb_improved_planes_d_w(const vb_fw p0[6], const vb_fw p1[6], vb_fw fz, vb_fw w, vb_fw dw) {
    vb_fw t1 = fz - 1.0f;
    vb_fw P0 = fma(p0[1], fz, p0[0]), P1 = fma(p1[1], t1, p1[0]);
    vb_row_dual r = {vb_lerp_w(w, P0, P1), vb_lerp_w(w, fma(p0[3], fz, p0[2]), fma(p1[3], t1, p1[2])),
                     vb_lerp_w(w, fma(p0[5], fz, p0[4]), fma(p1[5], t1, p1[4])),
                     vb_lerp_w(w, p0[1], p1[1]) + dw * (P1 - P0)};
    return r;
}

// A voxel's two planes' blends and derivatives (lower at dz, upper at dz + 1) from a window's.
VB_INLINE void vb_window_planes_d(const vb_fw window[6], vb_iw dz, vb_fw lower[6], vb_fw upper[6]) {
    vb_iw up = dz + 1;
    #pragma unroll
    for (int i = 0; i < 6; ++i) {
        lower[i] = vb_permute_float(window[i], dz);
        upper[i] = vb_permute_float(window[i], up);
    }
}

// A row's two planes' blends and derivatives (lower: dz = 0, upper: dz = 1) from its corners'
// gradient codes h, u and v the x and y fades, du and dv their derivatives.
VB_INLINE void vb_improved_row_planes_d(const vb_row_cell* c, const vb_iw h[8], vb_fw u, vb_fw v, vb_fw du, vb_fw dv,
                                        vb_fw lower[6], vb_fw upper[6]) {
    #pragma unroll
    for (int dz = 0; dz < 2; ++dz) {
        vb_fw xy[4], zc[4], gx[4], gy[4];
        #pragma unroll
        for (int k = 0; k < 4; ++k) vb_improved_row_corner(c, h[dz * 4 + k], k, &xy[k], &zc[k], &gx[k], &gy[k]);
        vb_improved_plane_d_w(xy, zc, gx, gy, u, v, du, dv, dz ? upper : lower);
    }
}

// As vb_perlin_improved_d_c: the two planes' blends and derivatives, from one window where the
// row's lanes share cells (vb_improved_row_windowed), else from each lane's corner hashes.
VB_INLINE vb_row_dual vb_perlin_improved_row_d(vb_row_cell c, vb_tables_ptr T, int4 period) {
    vb_fw u = (vb_fw)(vb_fade_quintic(c.fx)), v = (vb_fw)(vb_fade_quintic(c.fy));
    vb_fw du = (vb_fw)(vb_fade_quintic_d(c.fx)), dv = (vb_fw)(vb_fade_quintic_d(c.fy));
    vb_fw lower[6], upper[6];
    if (vb_improved_row_windowed(&c)) {
        int base[4];
        vb_row_columns(T, &c, base);
        vb_iw h[4];
        #pragma unroll
        for (int k = 0; k < 4; ++k) h[k] = VB_CAT(vload, VB_W)(0, T->pair_grad + base[k] + c.z_first);
        vb_fw window[6], xy[4], zc[4], gx[4], gy[4];
        #pragma unroll
        for (int k = 0; k < 4; ++k) vb_improved_row_corner(&c, h[k], k, &xy[k], &zc[k], &gx[k], &gy[k]);
        vb_improved_plane_d_w(xy, zc, gx, gy, u, v, du, dv, window);
        vb_window_planes_d(window, c.dz, lower, upper);
    } else {
        vb_iw h[8];
        vb_row_corner_codes(T, &c, period, h);
        vb_improved_row_planes_d(&c, h, u, v, du, dv, lower, upper);
    }
    return vb_improved_planes_d_w(lower, upper, c.fz, c.wq, c.dwq);
}

// As vb_perlin_classic_d_c (windows as vb_perlin_improved_row_d).
VB_INLINE vb_row_dual vb_perlin_classic_row_d(vb_row_cell c, vb_tables_ptr T, int4 period) {
    vb_fw u = (vb_fw)(vb_fade_hermite(c.fx)), v = (vb_fw)(vb_fade_hermite(c.fy));
    vb_fw du = (vb_fw)(vb_fade_hermite_d(c.fx)), dv = (vb_fw)(vb_fade_hermite_d(c.fy));
    vb_fw lower[6], upper[6], xy[4], zc[4];
    if (vb_improved_row_windowed(&c)) {
        int base[4];
        vb_row_columns(T, &c, base);
        vb_fw gx[4], gy[4], gz[4], window[6];
        vb_classic_window_gradients(base, c.z_first, T, gx, gy, gz);
        vb_classic_row_terms(&c, gx, gy, gz, xy, zc);
        vb_improved_plane_d_w(xy, zc, gx, gy, u, v, du, dv, window);
        vb_window_planes_d(window, c.dz, lower, upper);
    } else {
        vb_fw gx[8], gy[8], gz[8];
        vb_perlin_classic_row_gradients(&c, T, period, gx, gy, gz);
        vb_classic_row_terms(&c, gx, gy, gz, xy, zc);
        vb_improved_plane_d_w(xy, zc, gx, gy, u, v, du, dv, lower);
        vb_classic_row_terms(&c, gx + 4, gy + 4, gz + 4, xy, zc);
        vb_improved_plane_d_w(xy, zc, gx + 4, gy + 4, u, v, du, dv, upper);
    }
    return vb_improved_planes_d_w(lower, upper, c.fz, c.wh, c.dwh);
}

VB_INLINE vb_row_dual vb_value_linear_row_d(vb_row_cell c, vb_tables_ptr T, int4 period) {
    vb_fw v[8];
    vb_value_linear_row_corners(&c, T, period, v);
    return vb_trilerp_d_w(v, (vb_fw)(c.fx), (vb_fw)(c.fy), c.fz);
}

#ifdef VB_PERIODIC
// The 4 z values of a lattice column in each lane of a periodic row (its cells wrap, so never
// shared): lane l's cells zs[k] (k = 0..3, cell - 1 + k wrapped). The column moves the table's
// base, not the lanes' indices: those are the same for all 16 columns, so their extraction to
// addresses is done once (per column, it was half of the reads).
typedef struct {
    vb_iw zs[4];
} vb_cubic_z;

VB_INLINE void vb_cubic_row_z_values(vb_tables_ptr T, int column, const vb_cubic_z* z, vb_fw v[4]) {
    #pragma unroll
    for (int k = 0; k < 4; ++k) v[k] = vb_gather_float(T->value, vb_gather_int(T->perm + column, z->zs[k]));
}
#endif

// The row's Catmull-Rom weights in x and y (and their derivatives, with `want_gradient`), as
// vb_value_cubic_impl makes them.
VB_INLINE void vb_cubic_row_weights(const vb_row_cell* c, bool want_gradient, float wx[4], float wy[4], float dwx[4],
                                    float dwy[4]) {
    float4 x = vb_catmull_rom_weights(c->fx), y = vb_catmull_rom_weights(c->fy);
    float4 dx = want_gradient ? vb_catmull_rom_weights_d(c->fx) : (float4)(0.0f);
    float4 dy = want_gradient ? vb_catmull_rom_weights_d(c->fy) : (float4)(0.0f);
    wx[0] = x.x; wx[1] = x.y; wx[2] = x.z; wx[3] = x.w;
    wy[0] = y.x; wy[1] = y.y; wy[2] = y.z; wy[3] = y.w;
    dwx[0] = dx.x; dwx[1] = dx.y; dwx[2] = dx.z; dwx[3] = dx.w;
    dwy[0] = dy.x; dwy[1] = dy.y; dwy[2] = dy.z; dwy[3] = dy.w;
}

// A column's `count` vectors v into its x slice: face += w v (face_dy += dw v), and a slice's
// into the sums: s += wx face (sx += dwx face, sy += wx face_dy); tricubic's y, then x, blend.
VB_INLINE void vb_cubic_add_column(const int count, const vb_fw v[], float w, float dw, bool want_gradient,
                                   vb_fw face[], vb_fw face_dy[]) {
    #pragma unroll
    for (int k = 0; k < count; ++k) {
        face[k] = fma((vb_fw)(w), v[k], face[k]);
        if (want_gradient) face_dy[k] = fma((vb_fw)(dw), v[k], face_dy[k]);
    }
}
VB_INLINE void vb_cubic_add_slice(const int count, const vb_fw face[], const vb_fw face_dy[], float wx, float dwx,
                                  bool want_gradient, vb_fw s[], vb_fw sx[], vb_fw sy[]) {
    #pragma unroll
    for (int k = 0; k < count; ++k) {
        s[k] = fma((vb_fw)(wx), face[k], s[k]);
        if (want_gradient) {
            sx[k] = fma((vb_fw)(dwx), face[k], sx[k]);
            sy[k] = fma((vb_fw)(wx), face_dy[k], sy[k]);
        }
    }
}

// As vb_value_cubic_impl: the 16 (x, y) columns blended into the 4 z planes' S_k (and, with
// `want_gradient`, their x and y derivatives), to be weighed per lane in z. Where the row's
// lanes share cells, the planes are blended once per cell slot on the loaded runs
// V[p[column + z]] (unpermuted: slot j is cell z_first + j) and permuted to the lanes after: the
// same operations on the same numbers as lane by lane. Plane k at slot j reads the columns at
// z_first - 1 + j + k, so the 4 planes are one blend T(m) = sum_ab wx_a wy_b V[p[column_ab +
// z_first - 1 + m]] at m = j + k: T is blended over 2 VB_W slots (m < VB_W + 3 is read) and each
// lane takes T(dz + k), half the loads and fmas of blending each plane (periodic rows, whose
// cells wrap, blend the planes per lane).
VB_INLINE void vb_value_cubic_row_slices(const vb_row_cell* cell, vb_tables_ptr T, int4 period, bool want_gradient,
                                         vb_fw s[4], vb_fw sx[4], vb_fw sy[4]) {
    vb_row_cell c = *cell;
    int ix = c.ix, iy = c.iy;
    float wxa[4], wyb[4], dwxa[4], dwyb[4];
    vb_cubic_row_weights(&c, want_gradient, wxa, wyb, dwxa, dwyb);
    __global const int* P = T->perm;
#ifdef VB_PERIODIC
    vb_cubic_z z;
    #pragma unroll
    for (int k = 0; k < 4; ++k) z.zs[k] = vb_wrap_w(c.iz + k - 1, period.z);
    #pragma unroll
    for (int k = 0; k < 4; ++k) s[k] = sx[k] = sy[k] = (vb_fw)(0.0f);
    // rolled: a quarter of the code to compile, and gradient rows faster (fewer live registers)
    #pragma unroll 1
    for (int a = 0; a < 4; ++a) {  // the x slice a: its 4 columns blended in y into face (and face_dy)
        int x = vb_wrap(ix + a - 1, period.x);
        vb_fw face[4] = {(vb_fw)(0.0f), (vb_fw)(0.0f), (vb_fw)(0.0f), (vb_fw)(0.0f)};
        vb_fw face_dy[4] = {(vb_fw)(0.0f), (vb_fw)(0.0f), (vb_fw)(0.0f), (vb_fw)(0.0f)};
        #pragma unroll
        for (int b = 0; b < 4; ++b) {
            vb_fw v[4];
            vb_cubic_row_z_values(T, P[P[x] + vb_wrap(iy + b - 1, period.y)], &z, v);
            vb_cubic_add_column(4, v, wyb[b], dwyb[b], want_gradient, face, face_dy);
        }
        vb_cubic_add_slice(4, face, face_dy, wxa[a], dwxa[a], want_gradient, s, sx, sy);
    }
#else
    __global const float* run = T->value_perm + ((c.z_first - 1) & 255);
    vb_fw t[2], tx[2], ty[2];
    t[0] = t[1] = tx[0] = tx[1] = ty[0] = ty[1] = (vb_fw)(0.0f);
    #pragma unroll 1
    for (int a = 0; a < 4; ++a) {  // the x slice a: its 4 columns blended in y into face (and face_dy)
        int x = vb_wrap(ix + a - 1, period.x);
        vb_fw face[2] = {(vb_fw)(0.0f), (vb_fw)(0.0f)}, face_dy[2] = {(vb_fw)(0.0f), (vb_fw)(0.0f)};
        #pragma unroll
        for (int b = 0; b < 4; ++b) {
            __global const float* column = run + P[P[x] + vb_wrap(iy + b - 1, period.y)];
            vb_fw v[2] = {VB_CAT(vload, VB_W)(0, column), VB_CAT(vload, VB_W)(1, column)};
            vb_cubic_add_column(2, v, wyb[b], dwyb[b], want_gradient, face, face_dy);
        }
        vb_cubic_add_slice(2, face, face_dy, wxa[a], dwxa[a], want_gradient, t, tx, ty);
    }
    #pragma unroll
    for (int k = 0; k < 4; ++k) {  // lane l's plane k: T(dz_l + k), from the first run or the second
        vb_iw m = c.dz + k;
        vb_iw second = m >= VB_W;
        m &= VB_W - 1;
        s[k] = select(vb_permute_float(t[0], m), vb_permute_float(t[1], m), second);
        if (want_gradient) {
            sx[k] = select(vb_permute_float(tx[0], m), vb_permute_float(tx[1], m), second);
            sy[k] = select(vb_permute_float(ty[0], m), vb_permute_float(ty[1], m), second);
        }
    }
#endif
}

#ifndef VB_PERIODIC
// Two lanes' float4 reads as one float8 each (lane pairs (0, 1), (2, 3), ... on 16 lanes,
// (m, m + 4) on 8: VB_PAIRWISE4): from t, a byte pointer, at the lanes' byte offsets i.a, i.b.
// Offsets in bytes, scaled where they are made:
// with float4 indices each of the 16 columns reloaded the 8 lanes' indices from the stack and
// shifted them (tricubic's fine octaves 1.19x, fBm 8 1.04-1.10x at 128^3, its gradient
// 1.03-1.10x, Zen 2).
#define VB_PAIRS (VB_W / 2)
#define VB_PAIR4(t, i, a, b) \
    ((float8)(*(__global const float4*)((t) + (i).a), *(__global const float4*)((t) + (i).b)))
#if VB_W == 16
#define VB_PAIRWISE4(out, t, i)                                                                  \
    do {                                                                                         \
        out[0] = VB_PAIR4(t, i, s0, s1); out[1] = VB_PAIR4(t, i, s2, s3);                        \
        out[2] = VB_PAIR4(t, i, s4, s5); out[3] = VB_PAIR4(t, i, s6, s7);                        \
        out[4] = VB_PAIR4(t, i, s8, s9); out[5] = VB_PAIR4(t, i, sa, sb);                        \
        out[6] = VB_PAIR4(t, i, sc, sd); out[7] = VB_PAIR4(t, i, se, sf);                        \
    } while (0)
// Component k of every lane (a, b: k and 4 + k of a pair) as one vector.
#define VB_UNPAIR(q, a, b)                                                                        \
    ((vb_fw)(q[0].a, q[0].b, q[1].a, q[1].b, q[2].a, q[2].b, q[3].a, q[3].b,                       \
             q[4].a, q[4].b, q[5].a, q[5].b, q[6].a, q[6].b, q[7].a, q[7].b))
#else
// 8 lanes pair lane m with lane m + 4, so that each 128-bit half of the pairs holds 4 lanes in
// order and their planes come out by a 4 x 4 transpose within the halves (8 in-lane shuffles);
// pairs (2m, 2m + 1) took 32 shuffles, permutes and blends across the halves (Zen 2).
#define VB_PAIRWISE4(out, t, i)                                                                  \
    do {                                                                                         \
        out[0] = VB_PAIR4(t, i, s0, s4); out[1] = VB_PAIR4(t, i, s1, s5);                        \
        out[2] = VB_PAIR4(t, i, s2, s6); out[3] = VB_PAIR4(t, i, s3, s7);                        \
    } while (0)
#endif
// Each lane's weight over its pair's half: pair m is (w[2m] x4, w[2m+1] x4) on 16 lanes,
// (w[m] x4, w[m+4] x4) on 8.
VB_INLINE void vb_spread_pairs(vb_fw w, float8 out[VB_PAIRS]) {
    #pragma unroll
    for (int m = 0; m < VB_PAIRS; ++m) {
#if VB_W == 16
        out[m] = vb_permute_float(w, ((vb_iw)(2 * m) + (VB_LANE_IDS >> 2)) & (VB_W - 1)).lo;
#else
        out[m] = vb_permute_float(w, (vb_iw)(m) + ((VB_LANE_IDS >> 2) << 2));
#endif
    }
}
VB_INLINE void vb_unpair4(const float8 q[VB_PAIRS], vb_fw s[4]) {
#if VB_W == 16
    s[0] = VB_UNPAIR(q, s0, s4); s[1] = VB_UNPAIR(q, s1, s5);
    s[2] = VB_UNPAIR(q, s2, s6); s[3] = VB_UNPAIR(q, s3, s7);
#else
    // q[m] = (lane m's 4 values | lane m + 4's): unpack pairs of pairs, then gather each plane
    const uint8 lo = (uint8)(0, 8, 1, 9, 4, 12, 5, 13), hi = (uint8)(2, 10, 3, 11, 6, 14, 7, 15);
    float8 t0 = shuffle2(q[0], q[1], lo), t1 = shuffle2(q[0], q[1], hi);
    float8 t2 = shuffle2(q[2], q[3], lo), t3 = shuffle2(q[2], q[3], hi);
    VB_KEEP(t0); VB_KEEP(t1); VB_KEEP(t2); VB_KEEP(t3);  // else LLVM merges the two stages
    const uint8 even = (uint8)(0, 1, 8, 9, 4, 5, 12, 13), odd = (uint8)(2, 3, 10, 11, 6, 7, 14, 15);
    s[0] = shuffle2(t0, t2, even); s[1] = shuffle2(t0, t2, odd);
    s[2] = shuffle2(t1, t3, even); s[3] = shuffle2(t1, t3, odd);
#endif
}
// The sums' planes (and, with `want_gradient`, their derivatives') to the lanes' vectors.
VB_INLINE void vb_unpair_sums(const float8 ps[VB_PAIRS], const float8 psx[VB_PAIRS], const float8 psy[VB_PAIRS],
                              bool want_gradient, vb_fw s[4], vb_fw sx[4], vb_fw sy[4]) {
    vb_unpair4(ps, s);
    if (want_gradient) {
        vb_unpair4(psx, sx);
        vb_unpair4(psy, sy);
    }
}
// A column's z values v into its x slice, lane pair by pair: face += w v (face_dy += dw v).
VB_INLINE void vb_pairs_add_column(float8 face[VB_PAIRS], float8 face_dy[VB_PAIRS], const float8 v[VB_PAIRS],
                                   const float8 w[VB_PAIRS], const float8 dw[VB_PAIRS], bool want_gradient) {
    #pragma unroll
    for (int m = 0; m < VB_PAIRS; ++m) {
        face[m] = fma(w[m], v[m], face[m]);
        if (want_gradient) face_dy[m] = fma(dw[m], v[m], face_dy[m]);
    }
}
// An x slice into the sums: s += w face (sx += dw face, sy += w face_dy); then the planes to
// the lanes' vectors (vb_unpair4) once the 4 slices are in.
VB_INLINE void vb_pairs_add_slice(float8 s[VB_PAIRS], float8 sx[VB_PAIRS], float8 sy[VB_PAIRS],
                                  const float8 face[VB_PAIRS], const float8 face_dy[VB_PAIRS],
                                  const float8 w[VB_PAIRS], const float8 dw[VB_PAIRS], bool want_gradient) {
    #pragma unroll
    for (int m = 0; m < VB_PAIRS; ++m) {
        s[m] = fma(w[m], face[m], s[m]);
        if (want_gradient) {
            sx[m] = fma(dw[m], face[m], sx[m]);
            sy[m] = fma(w[m], face_dy[m], sy[m]);
        }
    }
}
// The row's weight w in every pair (the same for all lanes).
VB_INLINE void vb_broadcast_pairs(float w, float8 out[VB_PAIRS]) {
    #pragma unroll
    for (int m = 0; m < VB_PAIRS; ++m) out[m] = (float8)(w);
}

// vb_value_cubic_row_slices where each lane reads its own cells (no period): a lane's 4 z values
// of a column are one float4 (value4) and the x and y weights are the row's, so the blend runs
// on the float4s as read, two lanes to a float8, and its planes go to the lanes' vectors once
// per octave instead of once per column (transposing 16 float4 reads per octave bound the
// high octaves). The same operations on the same numbers.
// The row's 16 (x, y) columns' hashes p[p[x - 1 + a] + y - 1 + b], [a*4 + b], as byte offsets
// into value4 (the hash times sizeof(float4)): where their z values start, less the lanes' z
// cells (the same for every row of a run).
VB_INLINE void vb_value_cubic_row_columns(const vb_row_cell* c, vb_tables_ptr T, int4 period, int columns[16]) {
    __global const int* P = T->perm;
    #pragma unroll
    for (int a = 0; a < 4; ++a) {
        int px = P[vb_wrap(c->ix + a - 1, period.x)];
        #pragma unroll
        for (int b = 0; b < 4; ++b) columns[a * 4 + b] = P[px + vb_wrap(c->iy + b - 1, period.y)] * (int)sizeof(float4);
    }
}
// The slices from the row's columns, its x and y weights (vb_cubic_row_weights) and its lanes'
// first z cells z_first (cell - 1).
VB_INLINE void vb_value_cubic_slices_by_lane(const int columns[16], const float wxa[4], const float wyb[4],
                                             const float dwxa[4], const float dwyb[4], vb_iw z_first,
                                             vb_tables_ptr T, bool want_gradient, vb_fw s[4], vb_fw sx[4],
                                             vb_fw sy[4]) {
    float8 ps[VB_PAIRS], psx[VB_PAIRS], psy[VB_PAIRS];
    vb_iw z_bytes = z_first * (int)sizeof(float4);  // scaled once, not once per column
    #pragma unroll
    for (int m = 0; m < VB_PAIRS; ++m) ps[m] = psx[m] = psy[m] = (float8)(0.0f);
    #pragma unroll 1
    for (int a = 0; a < 4; ++a) {
        float8 face[VB_PAIRS], face_dy[VB_PAIRS];
        #pragma unroll
        for (int m = 0; m < VB_PAIRS; ++m) face[m] = face_dy[m] = (float8)(0.0f);
        #pragma unroll
        for (int b = 0; b < 4; ++b) {
            __global const char* t = (__global const char*)T->value4 + columns[a * 4 + b];
            float8 v[VB_PAIRS], w[VB_PAIRS], dw[VB_PAIRS];
            VB_PAIRWISE4(v, t, z_bytes);
            vb_broadcast_pairs(wyb[b], w);
            vb_broadcast_pairs(dwyb[b], dw);
            vb_pairs_add_column(face, face_dy, v, w, dw, want_gradient);
        }
        float8 w[VB_PAIRS], dw[VB_PAIRS];
        vb_broadcast_pairs(wxa[a], w);
        vb_broadcast_pairs(dwxa[a], dw);
        vb_pairs_add_slice(ps, psx, psy, face, face_dy, w, dw, want_gradient);
    }
    vb_unpair_sums(ps, psx, psy, want_gradient, s, sx, sy);
}
VB_INLINE void vb_value_cubic_row_slices_by_lane(const vb_row_cell* cell, vb_tables_ptr T, int4 period,
                                                 bool want_gradient, vb_fw s[4], vb_fw sx[4], vb_fw sy[4]) {
    float wxa[4], wyb[4], dwxa[4], dwyb[4];
    vb_cubic_row_weights(cell, want_gradient, wxa, wyb, dwxa, dwyb);
    int columns[16];
    vb_value_cubic_row_columns(cell, T, period, columns);
    vb_value_cubic_slices_by_lane(columns, wxa, wyb, dwxa, dwyb, vb_wrap_w(cell->iz - 1, period.z), T, want_gradient,
                                  s, sx, sy);
}
#endif

// The slices' loop specialised for the ways of reading (the choice is the row's, made once):
// through one loop choosing per column, the per-lane reads' addresses, hoisted for all
// columns, cost the shared reads 13% of a 1-octave bake.
VB_INLINE void vb_value_cubic_row_planes(const vb_row_cell* cell, vb_tables_ptr T, int4 period, bool want_gradient,
                                         vb_fw s[4], vb_fw sx[4], vb_fw sy[4]) {
#ifdef VB_PERIODIC  // periodic rows never share cells: one copy to compile
    vb_value_cubic_row_slices(cell, T, period, want_gradient, s, sx, sy);
#else
    if (cell->shared)
        vb_value_cubic_row_slices(cell, T, period, want_gradient, s, sx, sy);
    else
        vb_value_cubic_row_slices_by_lane(cell, T, period, want_gradient, s, sx, sy);
#endif
}

VB_INLINE vb_fw vb_weigh4_w(const vb_fw w[4], const vb_fw v[4]) {  // as vb_weigh4
    return w[0] * v[0] + w[1] * v[1] + w[2] * v[2] + w[3] * v[3];
}

// Catmull-Rom weights of t lane-wise, as vb_catmull_rom_weights and _d.
VB_INLINE void vb_catmull_rom_weights_w(vb_fw t, vb_fw w[4]) {
    vb_fw t2 = t * t, t3 = t2 * t;
    w[0] = (-t3 + 2.0f * t2 - t) * 0.5f;
    w[1] = (3.0f * t3 - 5.0f * t2 + 2.0f) * 0.5f;
    w[2] = (-3.0f * t3 + 4.0f * t2 + t) * 0.5f;
    w[3] = (t3 - t2) * 0.5f;
}
VB_INLINE void vb_catmull_rom_weights_d_w(vb_fw t, vb_fw w[4]) {
    vb_fw t2 = t * t;
    w[0] = (-3.0f * t2 + 4.0f * t - 1.0f) * 0.5f;
    w[1] = (9.0f * t2 - 10.0f * t) * 0.5f;
    w[2] = (-9.0f * t2 + 8.0f * t + 1.0f) * 0.5f;
    w[3] = (3.0f * t2 - 2.0f * t) * 0.5f;
}

// A row's value from its lanes' 4 planes S_k and z fractions fz, and with `want_gradient` its
// gradient, as vb_value_cubic_impl: (sum wz S, sum wz S_x, sum wz S_y, sum wz' S).
VB_INLINE vb_row_dual vb_value_cubic_weigh(const vb_fw s[4], const vb_fw sx[4], const vb_fw sy[4], vb_fw fz,
                                           bool want_gradient) {
    vb_fw wz[4];
    vb_catmull_rom_weights_w(fz, wz);
    vb_row_dual r = {vb_weigh4_w(wz, s), (vb_fw)(0.0f), (vb_fw)(0.0f), (vb_fw)(0.0f)};
    if (want_gradient) {
        vb_fw dwz[4];
        vb_catmull_rom_weights_d_w(fz, dwz);
        r.x = vb_weigh4_w(wz, sx); r.y = vb_weigh4_w(wz, sy); r.z = vb_weigh4_w(dwz, s);
    }
    return r;
}

VB_INLINE vb_fw vb_value_cubic_row(vb_row_cell c, vb_tables_ptr T, int4 period) {
    vb_fw s[4], sx[4], sy[4];
    vb_value_cubic_row_planes(&c, T, period, false, s, sx, sy);
    return vb_value_cubic_weigh(s, sx, sy, c.fz, false).v;
}

// Value and gradient, as vb_value_cubic_impl with want_gradient.
VB_INLINE vb_row_dual vb_value_cubic_row_d(vb_row_cell c, vb_tables_ptr T, int4 period) {
    vb_fw s[4], sx[4], sy[4];
    vb_value_cubic_row_planes(&c, T, period, true, s, sx, sy);
    return vb_value_cubic_weigh(s, sx, sy, c.fz, true);
}
