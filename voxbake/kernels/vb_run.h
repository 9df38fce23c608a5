// vb_run.h: Perlin noise (2002 and 1985), tricubic value noise and their sums on runs of up to
// VB_RUN_ROWS rows along z sharing x and y, each at its own z (consecutive rows of a dense
// grid; in sparse bakes, rows of the bricks of one column), the values of vb_row.h's rows bit
// for bit. Along such a run the blend of each lattice plane z = const (vb_improved_plane: a and
// b, the plane's value a + b (fz - dz)) depends on the plane alone, so where cells are at least
// 7/6 of a voxel wide (VB_PLANE_RUN_STEP; tricubic's slices: two voxels) the run keeps a window
// of VB_W consecutive planes, a plane per lane (vb_improved_window: one vector load of their
// hashes, no per-lane reads), for as many of its rows as fall in the window's VB_W - 1 cells (a
// row past it, or before it, takes a new one), and each voxel reads its two planes' blends from
// it by register permutes; the run locates its column and reads its hashes once. Octaves whose
// cells are narrower take the rows (which use a window of their own where their lanes share
// cells). Up to 6/7 of a cell per voxel rather than 1/2 (a row's lanes within 7 cells, not 4):
// spotted 1.08x, bumpy 1.05x, a Perlin fBm 4 whose last octave falls between 1.03x (Zen 2). Windows are
// the rule where shared cells are (VB_SHARE_CELLS: AVX2 without AVX-512); rows elsewhere. Only
// without a period: cells then repeat every 256, and the tables a window reads (pair_grad,
// grad_perm for Perlin 1985, value_perm for tricubic) run on past 256, so its loads need no wrap.
#pragma once
#include "vb_row.h"

#define VB_RUN_ROWS 8
// The largest z step (cells per voxel, fixed point) at which a run's windows of VB_W planes
// can serve its rows: 7 steps between a row's first and last lane stay within 6 cells.
#define VB_PLANE_RUN_STEP ((((ulong)6) << VB_FIX_BITS) / 7)

// The run of a run kernel's work-item. Global size (ceil(nz / (VB_RUN_ROWS VB_W)) and ny padded
// to whole groups, nx; voxbake.opencl.tuning.run_launch): work-item (r, y, x) is
// the run from voxel (x, y, *z = r VB_RUN_ROWS VB_W) of a block whose first voxel is
// `index_min` in the grid. Returns the run's first voxel in the grid; *at is its offset in the
// block's [x, y, z] output, *rows how many of its rows lie in the block (none in a padding
// item, past the block in z or y), vb_run_lanes the lanes of each, and row_z[r] row r's first
// voxel along z in the grid.
VB_INLINE int4 vb_dense_run(int4 index_min, int4 dims, size_t* at, int* rows, int* z, int row_z[VB_RUN_ROWS]) {
    int y = get_global_id(1), x = get_global_id(2);
    *z = get_global_id(0) * (VB_RUN_ROWS * VB_W);
    *rows = y < dims.y ? clamp((dims.z - *z + VB_W - 1) / VB_W, 0, VB_RUN_ROWS) : 0;
    y = min(y, dims.y - 1);
    *at = ((size_t)x * dims.y + y) * dims.z + *z;
    for (int r = 0; r < VB_RUN_ROWS; ++r) row_z[r] = index_min.z + *z + r * VB_W;
    return index_min + (int4)(x, y, *z, 0);
}
VB_INLINE int vb_run_lanes(int4 dims, int z, int r) { return min(VB_W, dims.z - z - r * VB_W); }

// The run of a brick-run kernel's work-item (y, x, r), global size (8, 8, runs): runs[r] =
// (first, count) names count <= VB_RUN_ROWS consecutive bricks of brick_origins sharing x and
// y, z ascending (voxbake.bake.sparse.brick_runs), and the item bakes row (x, y) of each. Returns
// that pair; *xy is the rows' x and y in the grid, row_z[r] row r's first voxel along z.
// vb_brick_run_at gives row r's offset in the [brick, x, y, z] output, as vb_brick_row's.
VB_INLINE int2 vb_brick_run(__global const int4* brick_origins, __global const int2* runs, int2* xy,
                            int row_z[VB_RUN_ROWS]) {
    int2 run = runs[get_global_id(2)];
    *xy = brick_origins[run.x].xy + (int2)(get_global_id(1), get_global_id(0));
    for (int r = 0; r < VB_RUN_ROWS; ++r) row_z[r] = brick_origins[run.x + min(r, run.y - 1)].z;
    return run;
}
VB_INLINE size_t vb_brick_run_at(int2 run, int r) {
    return (((size_t)(run.x + r) * 8 + get_global_id(1)) * 8 + get_global_id(0)) * 8;
}

// Whether a row whose lanes lie in cells iz (rising along z) leaves the window that serves
// `cells` cells from `start` (none yet: start < 0): the run then takes a new window. A macro,
// the test written in place: as an inline function PoCL compiled the run kernels otherwise
// (Perlin fBm 4 0.985-0.99x).
#define VB_RUN_LEAVES_WINDOW(iz, start, cells) \
    ((start) < 0 || (((iz).s0 - (start)) & 255) >= (cells) || (((iz).s7 - (start)) & 255) >= (cells))

// More than 8/7 of a cell per voxel along z: a row's 8 lanes span more than 8 cells and read
// lane by lane (only a wrap of the tables' 256 cells could bring them within 8, and lane by
// lane reads the same entries), so runs give their rows the z parts without testing for shared
// cells, and the columns once (Perlin's fBm 8 1.03-1.08x at 128^3 and 256^3, Zen 2).
#define VB_ROWS_APART_STEP ((((ulong)8) << VB_FIX_BITS) / 7)

// One octave (lattice entry L) on the run's first `rows` rows, row r from voxel (xy, z[r]) (z
// ascending), of Perlin 2002 or (`classic`) Perlin 1985: the same split into planes, their own
// windows and fades.
VB_INLINE void vb_plane_run_octave(int2 xy, int rows, const int z[VB_RUN_ROWS], __global const vb_octave_lattice* L,
                                   vb_tables_ptr T, int4 period, int classic, vb_fw n[VB_RUN_ROWS]) {
    vb_row first = {xy.x, xy.y, z[0], 0};
    vb_row_cell c = vb_row_locate(first, L, period);
#if VB_SHARE_CELLS && !defined(VB_PERIODIC)
    // at most 6/7 of a cell per voxel (step >= 0: cells rise along z), so a row's 8 lanes span
    // at most 7 cells and lie in a window of 8 planes exactly when its first and last lanes do
    if (L->step[2] <= VB_PLANE_RUN_STEP) {
        int base[4];
        vb_row_columns(T, &c, base);
        vb_fw a = (vb_fw)(0.0f), b = a;
        int window = -1;  // the window's first plane; none yet. It serves cells window .. + VB_W - 2
        for (int r = 0; r < rows; ++r) {
            vb_zrow zr = {c.iz, c.fz, c.wq, c.dwq, c.wh, c.dwh};
            if (r > 0) zr = vb_zrow_at(L, z[r]);
            if (VB_RUN_LEAVES_WINDOW(zr.iz, window, VB_W - 1)) {
                window = zr.iz.s0;
                if (classic)
                    vb_classic_window(&c, base, window, T, &a, &b);
                else
                    vb_improved_window(&c, base, window, T, &a, &b);
            }
            n[r] = vb_window_value_w(a, b, (zr.iz - window) & 255, zr.fz, classic ? zr.wh : zr.wq);
        }
        return;
    }
#endif
#ifndef VB_PERIODIC
    if (!classic && L->step[2] > VB_ROWS_APART_STEP) {
        // the rows' lanes read their corners' codes lane by lane from the run's columns, with
        // none of vb_row_cell_set_z's tests for shared cells and windows
        int base[4];
        vb_row_columns(T, &c, base);
        for (int r = 0; r < rows; ++r) {
            vb_row_cell rc = c;
            if (r > 0) {
                vb_zrow zr = vb_zrow_at(L, z[r]);
                rc.iz = zr.iz; rc.fz = zr.fz; rc.wq = zr.wq; rc.z0 = zr.iz & 255;
            }
            vb_iw h[8];  // vb_row_codes_apart written out: through it this loop ran 0.96x (twice)
            #pragma unroll
            for (int k = 0; k < 4; ++k) {
                vb_iw pair = vb_gather_int(T->pair_grad + base[k], rc.z0);
                h[k] = pair;
                h[k + 4] = pair >> 16;
            }
            n[r] = vb_perlin_improved_row_value(&rc, h);
        }
        return;
    }
#endif
    for (int r = 0; r < rows; ++r) {  // the run's rows share their x and y parts
        vb_row_cell rc = c;
        if (r > 0) vb_row_cell_set_z(&rc, vb_zrow_at(L, z[r]), period);
        n[r] = classic ? vb_perlin_classic_row(rc, T, period) : vb_perlin_improved_row(rc, T, period);
    }
}
VB_INLINE void vb_perlin_improved_run_octave(int2 xy, int rows, const int z[VB_RUN_ROWS],
                                             __global const vb_octave_lattice* L, vb_tables_ptr T, int4 period,
                                             vb_fw n[VB_RUN_ROWS]) {
    vb_plane_run_octave(xy, rows, z, L, T, period, 0, n);
}
VB_INLINE void vb_perlin_classic_run_octave(int2 xy, int rows, const int z[VB_RUN_ROWS],
                                            __global const vb_octave_lattice* L, vb_tables_ptr T, int4 period,
                                            vb_fw n[VB_RUN_ROWS]) {
    vb_plane_run_octave(xy, rows, z, L, T, period, 1, n);
}

// Tricubic value noise likewise: a window is the 4 slices of 8 consecutive cells (the 16
// columns blended at planes window - 1 + j + k, vb_value_cubic_row_slices unpermuted; with
// `want_gradient` their x and y derivatives too), valid for the cells window .. + VB_W - 1; each
// voxel permutes them by its cell and weighs them in z, as vb_value_cubic_row (_d) row by row.
VB_INLINE void vb_value_cubic_run(int2 xy, int rows, const int z[VB_RUN_ROWS], __global const vb_octave_lattice* L,
                                  vb_tables_ptr T, int4 period, bool want_gradient, vb_row_dual n[VB_RUN_ROWS]) {
    vb_row first = {xy.x, xy.y, z[0], 0};
    vb_row_cell c = vb_row_locate(first, L, period);
#if VB_SHARE_CELLS && !defined(VB_PERIODIC)
    if (L->step[2] <= ((ulong)1 << (VB_FIX_BITS - 1))) {  // half a cell per voxel (Perlin's planes go to 6/7)
        vb_fw s[4], sx[4], sy[4];
        int window = -1;
        for (int r = 0; r < rows; ++r) {
            vb_iw iz = c.iz;
            vb_fw fz = c.fz;
            if (r > 0) {
                vb_zrow zr = vb_zrow_at(L, z[r]);
                iz = zr.iz; fz = zr.fz;
            }
            if (VB_RUN_LEAVES_WINDOW(iz, window, VB_W)) {
                window = iz.s0;
                vb_row_cell w = c;
                w.z_first = window;
                w.dz = VB_LANE_IDS;  // the identity: slot j stays in lane j
                vb_value_cubic_row_slices(&w, T, period, want_gradient, s, sx, sy);
            }
            vb_iw dz = (iz - window) & 255;
            vb_fw ls[4], lx[4], ly[4];
            #pragma unroll
            for (int k = 0; k < 4; ++k) {
                ls[k] = vb_permute_float(s[k], dz);
                if (want_gradient) {
                    lx[k] = vb_permute_float(sx[k], dz);
                    ly[k] = vb_permute_float(sy[k], dz);
                }
            }
            n[r] = vb_value_cubic_weigh(ls, lx, ly, fz, want_gradient);
        }
        return;
    }
#endif
    // rows whose lanes share cells blend their slots (vb_value_cubic_row_slices), the others read
    // lane by lane from the run's 16 columns with its x and y weights, made once for its rows
    // (each row made them again: fBm 8 1.04-1.05x, its gradient 1.07x; a loop of their own for
    // the rows apart, without the shared-cell tests, ran no faster and compiled a second copy)
    float wxa[4], wyb[4], dwxa[4], dwyb[4];
    int columns[16];
    vb_cubic_row_weights(&c, want_gradient, wxa, wyb, dwxa, dwyb);
    vb_value_cubic_row_columns(&c, T, period, columns);
    for (int r = 0; r < rows; ++r) {
        vb_row_cell rc = c;
        if (r > 0) vb_row_cell_set_z(&rc, vb_zrow_at(L, z[r]), period);
        vb_fw s[4], sx[4], sy[4];
        if (rc.shared)
            vb_value_cubic_row_slices(&rc, T, period, want_gradient, s, sx, sy);
        else
            vb_value_cubic_slices_by_lane(columns, wxa, wyb, dwxa, dwyb, (rc.iz - 1) & 255, T, want_gradient, s,
                                          sx, sy);
        n[r] = vb_value_cubic_weigh(s, sx, sy, rc.fz, want_gradient);
    }
}
VB_INLINE void vb_value_cubic_run_octave(int2 xy, int rows, const int z[VB_RUN_ROWS],
                                         __global const vb_octave_lattice* L, vb_tables_ptr T, int4 period,
                                         vb_fw n[VB_RUN_ROWS]) {
    vb_row_dual d[VB_RUN_ROWS];
    vb_value_cubic_run(xy, rows, z, L, T, period, false, d);
    for (int r = 0; r < rows; ++r) n[r] = d[r].v;
}

// The noise on the run (vb_run_sum), and with _d its gradient (vb_run_sum_d).
#define VB_RUN_NUM vb_fw
#define VB_RUN_NAME(f) f
#define VB_RUN_SUM(f) VB_CAT(f, _row)
#define VB_RUN_OCTAVE VB_CAT(VB_BASIS, _run_octave)
#define VB_RUN_VALUE(n) (n)
#define VB_RUN_SCALE(n, s)
#include "vb_run_sum_body.h"

#ifndef VB_WARP
// Perlin 2002's value and gradient on a run, as vb_plane_run_octave: a window of the planes'
// blends and derivatives (vb_improved_plane_d_w) serves every row it covers; each voxel reads
// its two planes by permutes (vb_window_planes_d) and blends them as vb_perlin_improved_row_d.
VB_INLINE void vb_perlin_improved_run_octave_d(int2 xy, int rows, const int z[VB_RUN_ROWS],
                                               __global const vb_octave_lattice* L, vb_tables_ptr T, int4 period,
                                               vb_row_dual n[VB_RUN_ROWS]) {
    vb_row first = {xy.x, xy.y, z[0], 0};
    vb_row_cell c = vb_row_locate(first, L, period);
#if VB_SHARE_CELLS && !defined(VB_PERIODIC)
    if (L->step[2] <= VB_PLANE_RUN_STEP) {  // as vb_plane_run_octave
        vb_fw u = (vb_fw)(vb_fade_quintic(c.fx)), v = (vb_fw)(vb_fade_quintic(c.fy));
        vb_fw du = (vb_fw)(vb_fade_quintic_d(c.fx)), dv = (vb_fw)(vb_fade_quintic_d(c.fy));
        int base[4];
        vb_row_columns(T, &c, base);
        vb_fw window[6];
        int start = -1;  // the window's first plane; none yet
        for (int r = 0; r < rows; ++r) {
            vb_zrow zr = {c.iz, c.fz, c.wq, c.dwq, c.wh, c.dwh};
            if (r > 0) zr = vb_zrow_at(L, z[r]);
            if (VB_RUN_LEAVES_WINDOW(zr.iz, start, VB_W - 1)) {
                start = zr.iz.s0;
                vb_iw h[4];
                vb_fw xyt[4], zc[4], gx[4], gy[4];
                #pragma unroll
                for (int k = 0; k < 4; ++k) {
                    h[k] = VB_CAT(vload, VB_W)(0, T->pair_grad + base[k] + start);
                    vb_improved_row_corner(&c, h[k], k, &xyt[k], &zc[k], &gx[k], &gy[k]);
                }
                vb_improved_plane_d_w(xyt, zc, gx, gy, u, v, du, dv, window);
            }
            vb_fw lower[6], upper[6];
            vb_window_planes_d(window, (zr.iz - start) & 255, lower, upper);
            n[r] = vb_improved_planes_d_w(lower, upper, zr.fz, zr.wq, zr.dwq);
        }
        return;
    }
#endif
#ifndef VB_PERIODIC
    if (L->step[2] > VB_ROWS_APART_STEP) {  // lane by lane, as vb_plane_run_octave
        vb_fw u = (vb_fw)(vb_fade_quintic(c.fx)), v = (vb_fw)(vb_fade_quintic(c.fy));
        vb_fw du = (vb_fw)(vb_fade_quintic_d(c.fx)), dv = (vb_fw)(vb_fade_quintic_d(c.fy));
        int base[4];
        vb_row_columns(T, &c, base);
        for (int r = 0; r < rows; ++r) {
            vb_row_cell rc = c;
            if (r > 0) {
                vb_zrow zr = vb_zrow_at(L, z[r]);
                rc.iz = zr.iz; rc.fz = zr.fz; rc.wq = zr.wq; rc.dwq = zr.dwq; rc.z0 = zr.iz & 255;
            }
            vb_iw h[8];
            vb_row_codes_apart(T, base, rc.z0, h);
            vb_fw lower[6], upper[6];
            vb_improved_row_planes_d(&rc, h, u, v, du, dv, lower, upper);
            n[r] = vb_improved_planes_d_w(lower, upper, rc.fz, rc.wq, rc.dwq);
        }
        return;
    }
#endif
    for (int r = 0; r < rows; ++r) {  // the run's rows share their x and y parts
        vb_row_cell rc = c;
        if (r > 0) vb_row_cell_set_z(&rc, vb_zrow_at(L, z[r]), period);
        n[r] = vb_perlin_improved_row_d(rc, T, period);
    }
}
VB_INLINE void vb_value_cubic_run_octave_d(int2 xy, int rows, const int z[VB_RUN_ROWS],
                                           __global const vb_octave_lattice* L, vb_tables_ptr T, int4 period,
                                           vb_row_dual n[VB_RUN_ROWS]) {
    vb_value_cubic_run(xy, rows, z, L, T, period, true, n);
}

#if VB_CAT(VB_RUNS_D_, VB_BASIS)
#define VB_RUN_NUM vb_row_dual
#define VB_RUN_NAME(f) VB_CAT(f, _d)
#define VB_RUN_SUM(f) VB_CAT(f, _row_d)
#define VB_RUN_OCTAVE VB_CAT(VB_BASIS, _run_octave_d)
#define VB_RUN_VALUE(n) (n).v
#define VB_RUN_SCALE(n, s) ((n).x = (n).x * (s), (n).y = (n).y * (s), (n).z = (n).z * (s))
#include "vb_run_sum_body.h"
#endif
#endif
