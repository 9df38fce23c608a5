// vb_lanes.h: the basis noises at VB_W float points at once, each lane its own point (x, y and
// z per lane): the lane-wise twins of the float-point functions of vb_perlin.h and vb_value.h,
// operation for operation, so that a lane equals the scalar function at its point bit for bit.
// Point evaluations and warped bakes' sums use them: the warp moves every voxel off the lattice
// rows of vb_row.h (the warp itself is read on them, vb_fractal.h), so nothing is shared between
// lanes but the arithmetic, which runs in vectors
// instead of one work-item per point (PoCL does not vectorize the scalar kernels across
// work-items: their table reads defeat it). Table reads are per lane; without a period one
// read of xy_columns gives a cell's four (x, y) columns and each pair table read
// (p[i] | p[i+1] << 8) both corners along z: 5 reads for Perlin's 14 lookups.
#pragma once
#include "vb_perlin.h"  // VB_POINTS_OWN_ORDER
#include "vb_row.h"

// m(l) for each lane's component name l (0 .. 7, or 0 .. f on 16 lanes): per-lane code written
// with OpenCL C's component names (vector subscripts are a clang extension).
#if VB_W == 16
#define VB_EACH_LANE(m) \
    m(0); m(1); m(2); m(3); m(4); m(5); m(6); m(7); m(8); m(9); m(a); m(b); m(c); m(d); m(e); m(f)
#else
#define VB_EACH_LANE(m) m(0); m(1); m(2); m(3); m(4); m(5); m(6); m(7)
#endif

// VB_W points, by coordinate.
typedef struct {
    vb_fw x, y, z;
} vb_pw;

VB_INLINE vb_pw vb_pw_scale(vb_pw p, float s) {  // p * s, as float3 * float
    vb_pw r = {p.x * s, p.y * s, p.z * s};
    return r;
}
VB_INLINE vb_pw vb_pw_offset(vb_pw p, float3 o) {  // p + o
    vb_pw r = {p.x + o.x, p.y + o.y, p.z + o.z};
    return r;
}

// A located lane cell, as vb_cell: fraction and wrapped corner coordinates per lane.
typedef struct {
    vb_fw fx, fy, fz;
    vb_iw x0, x1, y0, y1, z0, z1;
} vb_lane_cell;

// vb_locate lane-wise.
VB_INLINE vb_lane_cell vb_lanes_locate(vb_pw p, int4 period) {
    vb_lane_cell c;
    vb_iw ix = vb_floor_int_w(p.x), iy = vb_floor_int_w(p.y), iz = vb_floor_int_w(p.z);
    c.fx = p.x - vb_convert_fw(ix); c.fy = p.y - vb_convert_fw(iy); c.fz = p.z - vb_convert_fw(iz);
    c.x0 = vb_wrap_w(ix, period.x); c.x1 = vb_wrap_w(ix + 1, period.x);
    c.y0 = vb_wrap_w(iy, period.y); c.y1 = vb_wrap_w(iy + 1, period.y);
    c.z0 = vb_wrap_w(iz, period.z); c.z1 = vb_wrap_w(iz + 1, period.z);
    return c;
}

// p[p[x] + y] of the 4 (x, y) columns of each lane's cell, k = dy*2 + dx. Without a period
// x1 = x0 + 1 and y1 = y0 + 1 up to the table's repeat, so one read of xy_columns gives all
// four (its three reads before, pair tables level by level, had cost warped and off-lattice
// sums a fifth of their rate: planet 1.21-1.24x, a warped fBm 8 1.15x on Zen 2).
VB_INLINE void vb_lanes_columns(vb_tables_ptr T, const vb_lane_cell* c, vb_iw base[4]) {
#ifdef VB_PERIODIC
    __global const int* p = T->perm;
    vb_iw px0 = vb_gather_int(p, c->x0), px1 = vb_gather_int(p, c->x1);
    base[0] = vb_gather_int(p, px0 + c->y0); base[1] = vb_gather_int(p, px1 + c->y0);
    base[2] = vb_gather_int(p, px0 + c->y1); base[3] = vb_gather_int(p, px1 + c->y1);
#else
    vb_iw q = vb_gather_int(T->xy_columns, (c->x0 << 8) | c->y0);
    base[0] = q & 255; base[1] = (q >> 8) & 255; base[2] = (q >> 16) & 255; base[3] = (q >> 24) & 255;
#endif
}

// The 8 corner hashes, h[(dz*2 + dy)*2 + dx], as vb_corner_hashes. Without a period each
// lane's 4 pair reads are addressed in scalar registers from the lane's xy_columns word as it
// is read: built into a vector first (vb_lanes_columns), the words' columns were taken out of
// it again lane by lane for the reads' addresses, shuffles that the lanes' reads wait on with
// their inserts (a warped fBm 8 1.13-1.14x, planet 1.12-1.14x, Zen 2).
VB_INLINE void vb_lanes_corner_hashes(vb_tables_ptr T, const vb_lane_cell* c, vb_iw h[8]) {
#ifdef VB_PERIODIC
    vb_iw base[4];
    vb_lanes_columns(T, c, base);
    #pragma unroll
    for (int k = 0; k < 4; ++k) {
        h[k] = vb_gather_int(T->perm, base[k] + c->z0);
        h[k + 4] = vb_gather_int(T->perm, base[k] + c->z1);
    }
#else
    vb_iw xy = (c->x0 << 8) | c->y0, z0 = c->z0, pair[4];
#define VB_LANE_PAIRS(l)                                                                       \
    do {                                                                                      \
        uint q = (uint)T->xy_columns[xy.s##l];                                                \
        __global const int* t = T->pair_hash + z0.s##l;                                       \
        pair[0].s##l = t[q & 255u]; pair[1].s##l = t[(q >> 8) & 255u];                        \
        pair[2].s##l = t[(q >> 16) & 255u]; pair[3].s##l = t[q >> 24];                        \
    } while (0)
    VB_EACH_LANE(VB_LANE_PAIRS);
#undef VB_LANE_PAIRS
    #pragma unroll
    for (int k = 0; k < 4; ++k) {
        h[k] = pair[k] & 255;
        h[k + 4] = pair[k] >> 8;
    }
#endif
}

#ifdef VB_POINTS_OWN_ORDER
// vb_improved_grad_dot lane-wise, in fewer operations: h is 12 or 14 exactly when (h & 13) == 12,
// and negation is a flip of the sign bit (bit for bit the same, zeros included).
VB_INLINE vb_fw vb_improved_grad_dot_w(vb_iw hash, vb_fw x, vb_fw y, vb_fw z) {
    vb_iw h = hash & 15;
    vb_fw u = select(y, x, h < 8);
    vb_fw v = select(select(z, x, (h & 13) == 12), y, h < 4);
    return vb_as_fw(vb_as_iw(u) ^ ((h & 1) << 31)) + vb_as_fw(vb_as_iw(v) ^ ((h & 2) << 30));
}
// vb_improved_grad_vector lane-wise: su eu + sv ev, signed zeros as it makes them.
VB_INLINE void vb_improved_grad_vector_w(vb_iw hash, vb_fw* gx, vb_fw* gy, vb_fw* gz) {
    vb_iw h = hash & 15;
    vb_fw one = (vb_fw)(1.0f), zero = (vb_fw)(0.0f);
    vb_fw su = select(-one, one, (h & 1) == 0), sv = select(-one, one, (h & 2) == 0);
    vb_iw u_is_x = h < 8, v_is_y = h < 4, v_is_x = (h == 12) | (h == 14);
    vb_fw eux = select(zero, one, u_is_x), euy = select(one, zero, u_is_x);
    vb_fw evx = select(select(zero, one, v_is_x), zero, v_is_y);
    vb_fw evy = select(zero, one, v_is_y);
    vb_fw evz = select(select(one, zero, v_is_x), zero, v_is_y);
    *gx = su * eux + sv * evx;
    *gy = su * euy + sv * evy;
    *gz = su * zero + sv * evz;
}
// Perlin 2002 at each lane's point of a warped or off-lattice build: its corner hashes h and dot products
// v[k] = g(h[k]) . (f - k), then vb_perlin_improved_dots_c and _dots_d_c lane-wise (Perlin's
// order: vb_perlin.h says where).
VB_INLINE vb_lane_cell vb_perlin_improved_lanes_dots(vb_pw p, vb_tables_ptr T, int4 period, vb_iw h[8], vb_fw v[8]) {
    vb_lane_cell c = vb_lanes_locate(p, period);
    vb_lanes_corner_hashes(T, &c, h);
    #pragma unroll
    for (int k = 0; k < 8; ++k)
        v[k] = vb_improved_grad_dot_w(h[k], c.fx - (float)(k & 1), c.fy - (float)((k >> 1) & 1),
                                      c.fz - (float)((k >> 2) & 1));
    return c;
}
VB_INLINE vb_fw vb_perlin_improved_lanes(vb_pw p, vb_tables_ptr T, int4 period) {
    vb_iw h[8];
    vb_fw v[8];
    vb_lane_cell c = vb_perlin_improved_lanes_dots(p, T, period, h, v);
    return vb_trilerp_w(v, vb_fade_quintic_w(c.fx), vb_fade_quintic_w(c.fy), vb_fade_quintic_w(c.fz));
}
VB_INLINE vb_row_dual vb_perlin_improved_lanes_d(vb_pw p, vb_tables_ptr T, int4 period) {
    vb_iw h[8];
    vb_fw v[8], gx[8], gy[8], gz[8];
    vb_lane_cell c = vb_perlin_improved_lanes_dots(p, T, period, h, v);
    #pragma unroll
    for (int k = 0; k < 8; ++k) vb_improved_grad_vector_w(h[k], &gx[k], &gy[k], &gz[k]);
    vb_fw su = vb_fade_quintic_w(c.fx), sv = vb_fade_quintic_w(c.fy), sw = vb_fade_quintic_w(c.fz);
    vb_row_dual t = vb_trilerp_d_w(v, su, sv, sw), r;
    r.v = t.v;
    r.x = vb_trilerp_w(gx, su, sv, sw) + vb_fade_quintic_d_w(c.fx) * t.x;
    r.y = vb_trilerp_w(gy, su, sv, sw) + vb_fade_quintic_d_w(c.fy) * t.y;
    r.z = vb_trilerp_w(gz, su, sv, sw) + vb_fade_quintic_d_w(c.fz) * t.z;
    return r;
}
#else
// Perlin 2002 at each lane's point: its corner hashes, then vb_perlin_improved_value and
// vb_perlin_improved_d_c lane-wise.
VB_INLINE vb_fw vb_perlin_improved_lanes(vb_pw p, vb_tables_ptr T, int4 period) {
    vb_iw h[8];
    vb_lane_cell c = vb_lanes_locate(p, period);
    vb_lanes_corner_hashes(T, &c, h);
    return vb_perlin_improved_value_w(h, c.fx, c.fy, c.fz, vb_fade_quintic_w(c.fx), vb_fade_quintic_w(c.fy));
}
VB_INLINE vb_row_dual vb_perlin_improved_lanes_d(vb_pw p, vb_tables_ptr T, int4 period) {
    vb_iw h[8];
    vb_lane_cell c = vb_lanes_locate(p, period);
    vb_lanes_corner_hashes(T, &c, h);
    vb_fw u = vb_fade_quintic_w(c.fx), v = vb_fade_quintic_w(c.fy), du = vb_fade_quintic_d_w(c.fx);
    vb_fw dv = vb_fade_quintic_d_w(c.fy), x1 = c.fx - 1.0f, y1 = c.fy - 1.0f, lower[6], upper[6];
    vb_improved_plane_hashes_d_w(h, c.fx, x1, c.fy, y1, u, v, du, dv, lower);
    vb_improved_plane_hashes_d_w(h + 4, c.fx, x1, c.fy, y1, u, v, du, dv, upper);
    return vb_improved_planes_d_w(lower, upper, c.fz, vb_fade_quintic_w(c.fz), vb_fade_quintic_d_w(c.fz));
}
#endif

// Perlin 1985 at each lane's point: gradients G[h] by component, then vb_perlin_classic_c and _d
// lane-wise. Without a period G[p[column + z]] is read by component (grad_perm), skipping the
// last hash level.
VB_INLINE vb_lane_cell vb_perlin_classic_lanes_gradients(vb_pw p, vb_tables_ptr T, int4 period, vb_fw gx[8],
                                                         vb_fw gy[8], vb_fw gz[8]) {
    vb_lane_cell c = vb_lanes_locate(p, period);
#ifdef VB_PERIODIC
    vb_iw h[8];
    vb_lanes_corner_hashes(T, &c, h);
    #pragma unroll
    for (int k = 0; k < 8; ++k) {
        gx[k] = VB_LANEWISE(vb_fw, T->grad, h[k], .x);
        gy[k] = VB_LANEWISE(vb_fw, T->grad, h[k], .y);
        gz[k] = VB_LANEWISE(vb_fw, T->grad, h[k], .z);
    }
#elif defined(VB_CLASSIC_PAIRS)
    // one grad_pair read a lane and column, addressed in scalar registers from the lane's
    // xy_columns word (as vb_lanes_corner_hashes), transposed (vb_classic_pairs_transpose)
    vb_iw xy = (c.x0 << 8) | c.y0, z0 = c.z0;
    float8 l[4][8];
#define VB_LANE_GRADIENTS(n)                                                                   \
    do {                                                                                      \
        uint q = (uint)T->xy_columns[xy.s##n];                                                \
        __global const float8* t = T->grad_pair + z0.s##n;                                    \
        l[0][0x##n] = t[q & 255u]; l[1][0x##n] = t[(q >> 8) & 255u];                          \
        l[2][0x##n] = t[(q >> 16) & 255u]; l[3][0x##n] = t[q >> 24];                          \
    } while (0)
    VB_EACH_LANE(VB_LANE_GRADIENTS);
#undef VB_LANE_GRADIENTS
    #pragma unroll
    for (int k = 0; k < 4; ++k) vb_classic_pairs_corners(l[k], k, gx, gy, gz);
#else
    vb_iw base[4];
    vb_lanes_columns(T, &c, base);
    #pragma unroll
    for (int k = 0; k < 8; ++k) {
        vb_iw i = base[k & 3] + (k < 4 ? c.z0 : c.z0 + 1);
        gx[k] = vb_gather_float(T->grad_perm[0], i);
        gy[k] = vb_gather_float(T->grad_perm[1], i);
        gz[k] = vb_gather_float(T->grad_perm[2], i);
    }
#endif
    return c;
}
// A plane's terms lane-wise (as vb_classic_plane_terms) from its 4 corners' gradients.
VB_INLINE void vb_classic_lanes_terms(const vb_lane_cell* c, const vb_fw gx[4], const vb_fw gy[4], const vb_fw gz[4],
                                      vb_fw xy[4], vb_fw zc[4]) {
    #pragma unroll
    for (int k = 0; k < 4; ++k) {
        xy[k] = gx[k] * (c->fx - (float)(k & 1)) + gy[k] * (c->fy - (float)(k >> 1));
        zc[k] = gz[k];
    }
}
VB_INLINE vb_fw vb_perlin_classic_lanes(vb_pw p, vb_tables_ptr T, int4 period) {
    vb_fw gx[8], gy[8], gz[8], xy[4], zc[4], a0, b0, a1, b1;
    vb_lane_cell c = vb_perlin_classic_lanes_gradients(p, T, period, gx, gy, gz);
    vb_fw u = vb_fade_hermite_w(c.fx), v = vb_fade_hermite_w(c.fy);
    vb_classic_lanes_terms(&c, gx, gy, gz, xy, zc);
    vb_plane_blend_w(xy, zc, u, v, &a0, &b0);
    vb_classic_lanes_terms(&c, gx + 4, gy + 4, gz + 4, xy, zc);
    vb_plane_blend_w(xy, zc, u, v, &a1, &b1);
    return vb_planes_value_w(a0, b0, a1, b1, c.fz, vb_fade_hermite_w(c.fz));
}
VB_INLINE vb_row_dual vb_perlin_classic_lanes_d(vb_pw p, vb_tables_ptr T, int4 period) {
    vb_fw gx[8], gy[8], gz[8], xy[4], zc[4], lower[6], upper[6];
    vb_lane_cell c = vb_perlin_classic_lanes_gradients(p, T, period, gx, gy, gz);
    vb_fw u = vb_fade_hermite_w(c.fx), v = vb_fade_hermite_w(c.fy);
    vb_fw du = vb_fade_hermite_d_w(c.fx), dv = vb_fade_hermite_d_w(c.fy);
    vb_classic_lanes_terms(&c, gx, gy, gz, xy, zc);
    vb_improved_plane_d_w(xy, zc, gx, gy, u, v, du, dv, lower);
    vb_classic_lanes_terms(&c, gx + 4, gy + 4, gz + 4, xy, zc);
    vb_improved_plane_d_w(xy, zc, gx + 4, gy + 4, u, v, du, dv, upper);
    return vb_improved_planes_d_w(lower, upper, c.fz, vb_fade_hermite_w(c.fz), vb_fade_hermite_d_w(c.fz));
}

// Trilinear value noise at each lane's point: the corner values V[p[i]] (read as value_perm[i]),
// then vb_value_linear and _d.
VB_INLINE vb_lane_cell vb_value_linear_lanes_corners(vb_pw p, vb_tables_ptr T, int4 period, vb_fw v[8]) {
    vb_lane_cell c = vb_lanes_locate(p, period);
#ifdef VB_PERIODIC
    vb_iw base[4];
    vb_lanes_columns(T, &c, base);
    #pragma unroll
    for (int k = 0; k < 4; ++k) {
        v[k] = vb_gather_float(T->value_perm, base[k] + c.z0);
        v[k + 4] = vb_gather_float(T->value_perm, base[k] + c.z1);
    }
#else
    // each lane's reads addressed in scalar registers, as vb_lanes_corner_hashes (value_perm
    // runs on past 256: z0 + 1 reads what z1 = (z0 + 1) & 255 would; warped trilinear sums
    // 1.18-1.23x; Perlin 1985's 24 reads a lane ran 0.90-0.94x so)
    vb_iw xy = (c.x0 << 8) | c.y0, z0 = c.z0;
#define VB_LANE_CORNERS(l)                                                                     \
    do {                                                                                      \
        uint q = (uint)T->xy_columns[xy.s##l];                                                \
        __global const float* t = T->value_perm + z0.s##l;                                    \
        v[0].s##l = t[q & 255u]; v[4].s##l = t[(q & 255u) + 1];                               \
        v[1].s##l = t[(q >> 8) & 255u]; v[5].s##l = t[((q >> 8) & 255u) + 1];                 \
        v[2].s##l = t[(q >> 16) & 255u]; v[6].s##l = t[((q >> 16) & 255u) + 1];               \
        v[3].s##l = t[q >> 24]; v[7].s##l = t[(q >> 24) + 1];                                 \
    } while (0)
    VB_EACH_LANE(VB_LANE_CORNERS);
#undef VB_LANE_CORNERS
#endif
    return c;
}
VB_INLINE vb_fw vb_value_linear_lanes(vb_pw p, vb_tables_ptr T, int4 period) {
    vb_fw v[8];
    vb_lane_cell c = vb_value_linear_lanes_corners(p, T, period, v);
    return vb_trilerp_w(v, c.fx, c.fy, c.fz);
}
VB_INLINE vb_row_dual vb_value_linear_lanes_d(vb_pw p, vb_tables_ptr T, int4 period) {
    vb_fw v[8];
    vb_lane_cell c = vb_value_linear_lanes_corners(p, T, period, v);
    return vb_trilerp_d_w(v, c.fx, c.fy, c.fz);
}

// Tricubic value noise at each lane's point: vb_value_cubic_impl lane-wise, value and, with
// `want_gradient`, gradient.
VB_INLINE vb_row_dual vb_value_cubic_lanes_impl(vb_pw p, vb_tables_ptr T, int4 period, bool want_gradient) {
    vb_iw ix = vb_floor_int_w(p.x), iy = vb_floor_int_w(p.y), iz = vb_floor_int_w(p.z);
    vb_fw fx = p.x - vb_convert_fw(ix), fy = p.y - vb_convert_fw(iy), fz = p.z - vb_convert_fw(iz);
    vb_fw wx[4], wy[4], wz[4], dwx[4], dwy[4], dwz[4];
    vb_catmull_rom_weights_w(fx, wx); vb_catmull_rom_weights_w(fy, wy); vb_catmull_rom_weights_w(fz, wz);
    if (want_gradient) {
        vb_catmull_rom_weights_d_w(fx, dwx); vb_catmull_rom_weights_d_w(fy, dwy); vb_catmull_rom_weights_d_w(fz, dwz);
    }
#ifdef VB_PERIODIC
    __global const int* P = T->perm;
    vb_iw zs[4];
    #pragma unroll
    for (int k = 0; k < 4; ++k) zs[k] = vb_wrap_w(iz + k - 1, period.z);
#else
    vb_iw z_first = vb_wrap_w(iz - 1, period.z);  // the 4 z values V[p[column + z_first + k]] in one value4 read
#endif
    vb_fw s[4], sx[4], sy[4];
#ifndef VB_PERIODIC
    // As the rows' by-lane slices (vb_row.h): each lane's float4 of z values blended as read, two
    // lanes to a float8 (the weights spread to their lanes' halves), and the lanes gathered into
    // vectors once at the end instead of transposing every read.
    // The 4 x hashes p[x - 1 + a] are the bytes of one quad_hash read, and so are the 4 column
    // hashes p[p[x] + y - 1 + b] of each x slice (read at p[x] + wrapped y - 1 <= 510).
    float8 ps[VB_PAIRS], psx[VB_PAIRS], psy[VB_PAIRS];
    #pragma unroll
    for (int m = 0; m < VB_PAIRS; ++m) ps[m] = psx[m] = psy[m] = (float8)(0.0f);
    vb_iw x_hashes = vb_gather_int(T->quad_hash, vb_wrap_w(ix - 1, period.x)), y_first = vb_wrap_w(iy - 1, period.y);
    #pragma unroll 1  // rolled: a third of the compile time (37 -> 13 s for a warped program's kernels)
    for (int a = 0; a < 4; ++a) {
        // each lane's column hashes read and its 4 columns' value4 byte offsets made in scalar
        // registers, as vb_lanes_corner_hashes (VB_PAIR4 reads at byte offsets)
        vb_iw at[4];
#define VB_AT(h, zf) (((int)(h) + (zf)) * (int)sizeof(float4))
#define VB_LANE_COLUMNS(l)                                                                     \
    do {                                                                                      \
        uint q = (uint)T->quad_hash[((x_hashes.s##l >> (8 * a)) & 255) + y_first.s##l];       \
        int zf = z_first.s##l;                                                                \
        at[0].s##l = VB_AT(q & 255u, zf); at[1].s##l = VB_AT((q >> 8) & 255u, zf);            \
        at[2].s##l = VB_AT((q >> 16) & 255u, zf); at[3].s##l = VB_AT(q >> 24, zf);            \
    } while (0)
        VB_EACH_LANE(VB_LANE_COLUMNS);
#undef VB_LANE_COLUMNS
#undef VB_AT
        float8 face[VB_PAIRS], face_dy[VB_PAIRS], wxp[VB_PAIRS], dwxp[VB_PAIRS];
        vb_spread_pairs(wx[a], wxp);
        if (want_gradient) vb_spread_pairs(dwx[a], dwxp);
        #pragma unroll
        for (int m = 0; m < VB_PAIRS; ++m) face[m] = face_dy[m] = (float8)(0.0f);
        #pragma unroll
        for (int b = 0; b < 4; ++b) {
            float8 v[VB_PAIRS], wyp[VB_PAIRS], dwyp[VB_PAIRS];
            VB_PAIRWISE4(v, (__global const char*)T->value4, at[b]);
            vb_spread_pairs(wy[b], wyp);
            if (want_gradient) vb_spread_pairs(dwy[b], dwyp);
            vb_pairs_add_column(face, face_dy, v, wyp, dwyp, want_gradient);
        }
        vb_pairs_add_slice(ps, psx, psy, face, face_dy, wxp, dwxp, want_gradient);
    }
    vb_unpair_sums(ps, psx, psy, want_gradient, s, sx, sy);
#else
    #pragma unroll
    for (int k = 0; k < 4; ++k) s[k] = sx[k] = sy[k] = (vb_fw)(0.0f);
    #pragma unroll 1  // rolled: a third of the compile time (37 -> 13 s for a warped program's kernels)
    for (int a = 0; a < 4; ++a) {
        vb_iw px = vb_gather_int(P, vb_wrap_w(ix + a - 1, period.x));
        vb_fw face[4], face_dy[4];
        #pragma unroll
        for (int k = 0; k < 4; ++k) face[k] = face_dy[k] = (vb_fw)(0.0f);
        #pragma unroll
        for (int b = 0; b < 4; ++b) {
            vb_iw column = vb_gather_int(P, px + vb_wrap_w(iy + b - 1, period.y));
            vb_fw v[4];
            #pragma unroll
            for (int k = 0; k < 4; ++k) v[k] = vb_gather_float(T->value_perm, column + zs[k]);
            #pragma unroll
            for (int k = 0; k < 4; ++k) {
                face[k] = fma(wy[b], v[k], face[k]);
                if (want_gradient) face_dy[k] = fma(dwy[b], v[k], face_dy[k]);
            }
        }
        #pragma unroll
        for (int k = 0; k < 4; ++k) {
            s[k] = fma(wx[a], face[k], s[k]);
            if (want_gradient) {
                sx[k] = fma(dwx[a], face[k], sx[k]);
                sy[k] = fma(wx[a], face_dy[k], sy[k]);
            }
        }
    }
#endif
    vb_row_dual r = {vb_weigh4_w(wz, s), (vb_fw)(0.0f), (vb_fw)(0.0f), (vb_fw)(0.0f)};
    if (want_gradient) {
        r.x = vb_weigh4_w(wz, sx); r.y = vb_weigh4_w(wz, sy); r.z = vb_weigh4_w(dwz, s);
    }
    return r;
}
VB_INLINE vb_fw vb_value_cubic_lanes(vb_pw p, vb_tables_ptr T, int4 period) {
    return vb_value_cubic_lanes_impl(p, T, period, false).v;
}
VB_INLINE vb_row_dual vb_value_cubic_lanes_d(vb_pw p, vb_tables_ptr T, int4 period) {
    return vb_value_cubic_lanes_impl(p, T, period, true);
}

// The centres of a grid row's voxels (vb_row: x, y shared, z + lane), as vb_voxel_center.
VB_INLINE vb_pw vb_row_centers(vb_row r, float4 origin, float voxel_size) {
    vb_pw p;
    p.x = (vb_fw)((float)r.x * voxel_size + origin.x);
    p.y = (vb_fw)((float)r.y * voxel_size + origin.y);
    p.z = vb_convert_fw(r.z + VB_LANE_IDS) * voxel_size + origin.z;
    return p;
}

// Points xyz[3*i .. 3*i+2] (world units) in lanes: the point kernels evaluate VB_W
// consecutive points per work-item (global size ceil(count / VB_W), padded): the points from
// `first` (`*lanes` of them lie before `count`; the lanes past it repeat the last point and
// store nothing, and so does a padding item past the last point: no early return, which cost
// the row kernels 15-20%).
VB_INLINE vb_pw vb_point_lanes(__global const float* xyz, int first, int count, int* lanes) {
    *lanes = min(VB_W, count - first);
    first = min(first, count - 1);  // a padding item: the last point, so q stays in the buffer
    __global const float* q = xyz + (size_t)first * 3;  // in size_t: 3 * count may pass 2^31
    vb_iw at = 3 * min(VB_LANE_IDS, count - 1 - first);
    vb_pw p = {vb_gather_float(q, at), vb_gather_float(q, at + 1), vb_gather_float(q, at + 2)};
    return p;
}
