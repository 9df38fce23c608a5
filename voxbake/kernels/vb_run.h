// vb_run.h: Perlin 2002 noise and its fBm on runs of VB_RUN_ROWS consecutive rows of a dense
// grid (VB_RUN_ROWS * VB_W voxels along z sharing x and y), the values of vb_row.h's rows bit
// for bit. Along such a run the blend of each lattice plane z = const (vb_improved_plane: a
// and b, the plane's value a + b (fz - dz)) depends on the plane alone, so where cells are
// wider than a voxel the run computes the blends of 8 consecutive planes at once, a window
// with a plane per lane (one vector load of their hashes, no per-lane reads), and every voxel
// reads its two planes' blends from the window by a register permute. Octaves whose cells are
// narrower (more than half a cell per voxel) gain nothing from a window and take the rows.
// Windows are the rule where shared cells are (VB_SHARE_CELLS: AVX2 without AVX-512); rows
// elsewhere. Only without a period (cells then repeat every 256, and the pair table runs on
// past 256 so that a window's loads need no wrap).
#pragma once
#include "vb_row.h"

#define VB_RUN_ROWS 8

// Lane l of the result is window[dz[l]] for each of the four blends.
VB_INLINE vb_fw vb_run_plane_value(vb_fw a0, vb_fw b0, vb_fw a1, vb_fw b1, vb_iw dz, vb_fw fz) {
    return vb_improved_planes_value_w(vb_permute_float(a0, dz), vb_permute_float(b0, dz), vb_permute_float(a1, dz),
                                      vb_permute_float(b1, dz), fz);
}

// One octave (lattice entry L) on the run's first `rows` rows, row r at voxel v + (0, 0, r VB_W).
VB_INLINE void vb_perlin_improved_run_octave(int4 v, int rows, __global const vb_octave_lattice* L, vb_tables_ptr T,
                                             int4 period, vb_fw n[VB_RUN_ROWS]) {
    vb_row first = {v.x, v.y, v.z, 0};
    vb_row_cell c = vb_row_locate(first, L, period);
#if VB_SHARE_CELLS && !defined(VB_PERIODIC)
    // at most half a cell per voxel (step >= 0: cells rise along z), so a row spans at most 4
    // cells and lies in a window of 8 exactly when its first and last lanes do
    if (L->step[2] <= ((ulong)1 << (VB_FIX_BITS - 1))) {
        int base[4];
        vb_row_columns(T, &c, base);
        vb_fw x0 = (vb_fw)(c.fx), x1 = (vb_fw)(c.fx - 1.0f), y0 = (vb_fw)(c.fy), y1 = (vb_fw)(c.fy - 1.0f);
        vb_fw u = (vb_fw)(vb_fade_quintic(c.fx)), w = (vb_fw)(vb_fade_quintic(c.fy));
        vb_fw a0 = (vb_fw)(0.0f), b0 = a0, a1 = a0, b1 = a0;
        int window = -1;  // the window's first cell; none yet
        for (int r = 0; r < rows; ++r) {
            vb_iw iz = c.iz;
            vb_fw fz = c.fz;
            if (r > 0) vb_row_z(L, v.z + r * VB_W, &iz, &fz);
            if (window < 0 || ((iz.s0 - window) & 255) >= VB_W || ((iz.s7 - window) & 255) >= VB_W) {
                window = iz.s0;
                vb_iw lower[4], upper[4];
                #pragma unroll
                for (int k = 0; k < 4; ++k) {  // lane j: the hashes of planes window + j and + j + 1
                    vb_iw pair = VB_CAT(vload, VB_W)(0, T->pair_hash + base[k] + window);
                    lower[k] = pair & 255;
                    upper[k] = pair >> 8;
                }
                vb_improved_plane_w(lower, x0, x1, y0, y1, u, w, &a0, &b0);
                vb_improved_plane_w(upper, x0, x1, y0, y1, u, w, &a1, &b1);
            }
            n[r] = vb_run_plane_value(a0, b0, a1, b1, (iz - window) & 255, fz);
        }
        return;
    }
#endif
    for (int r = 0; r < rows; ++r) {
        vb_row p = {v.x, v.y, v.z + r * VB_W, 0};
        n[r] = vb_perlin_improved_row(vb_row_locate(p, L, period), T, period);
    }
}

// The noise on the run, as vb_fractal_row row by row: the plain basis in -DVB_SINGLE builds,
// else fBm (the host routes no other sum here).
VB_INLINE void vb_perlin_improved_run(int4 v, int rows, __global const vb_octave_lattice* lattice,
                                      const vb_noise_params* P, vb_tables_ptr T, vb_fw value[VB_RUN_ROWS]) {
#ifdef VB_SINGLE
    vb_perlin_improved_run_octave(v, rows, lattice, T, P->period, value);
#else
    int whole = (int)P->octaves;
    float rest = P->octaves - (float)whole, amp = 1.0f;
    int count = whole + (rest > 0.0f);
    for (int r = 0; r < VB_RUN_ROWS; ++r) value[r] = (vb_fw)(0.0f);
    for (int i = 0; i < count; ++i) {
        vb_fw n[VB_RUN_ROWS];
        vb_perlin_improved_run_octave(v, rows, lattice + i, T, P->period, n);
        float weight = i < whole ? amp : rest * amp;  // as vb_sum's fBm
        for (int r = 0; r < rows; ++r) value[r] = value[r] + weight * n[r];
        amp *= P->octave_gain;
    }
#endif
}
