// vb_zrows.h: the kernel that fills a lattice buffer's tables of z rows (vb_zrow_at, vb_row.h),
// in every program whose grid kernels read them.
#pragma once
#include "vb_row.h"

// Work-item (b, k): block b (voxels 8 b .. 8 b + 15 along z, 16 lanes) of lattice entry k's
// table, where the entry has one (z_table: voxbake.fields.noise.NoiseSpec.lattice_buffer); its
// fields as vb_zrow_make makes them for the rows from 8 b (and from 8 b + 8 where rows are 8
// wide), field f in floats 16 f .. 16 f + 15 of the entry.
__kernel void vb_fill_z_rows(__global vb_octave_lattice* lattice, int entries) {
    int b = get_global_id(0), k = get_global_id(1);
    if (k >= entries) return;
    __global vb_octave_lattice* L = lattice + k;
    int4 t = L->z_table;
    if (t.x <= 0 || b >= t.y) return;
    __global float* e = (__global float*)L + t.x + (size_t)b * VB_ZROW_FLOATS;
    for (int part = 0; part < 16 / VB_W; ++part) {
        vb_zrow r = vb_zrow_make((__global const vb_octave_lattice*)L, 8 * b + part * VB_W);
        VB_CAT(vstore, VB_W)(vb_as_fw(r.iz), part, e);
        VB_CAT(vstore, VB_W)(r.fz, part, e + 16);
        VB_CAT(vstore, VB_W)(r.wq, part, e + 32);
        VB_CAT(vstore, VB_W)(r.dwq, part, e + 48);
        VB_CAT(vstore, VB_W)(r.wh, part, e + 64);
        VB_CAT(vstore, VB_W)(r.dwh, part, e + 80);
    }
}
