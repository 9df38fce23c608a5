// vb_run_sum_body.h: the sum over the octaves on a run of rows (vb_run.h), as vb_fractal_row
// (_d) takes it row by row, and the run kernels' prologue around it (a dense run's, a brick
// run's), written once for values and for value and gradient. The includer
// defines:
//   VB_RUN_NUM          vb_fw (values) or vb_row_dual (value and gradient);
//   VB_RUN_NAME(f)      the form's name of f (f, f ## _d);
//   VB_RUN_SUM(f)       the fractal mode's name of f (f ## _row, f ## _row_d: vb_fractal.h);
//   VB_RUN_OCTAVE       the basis's run octave (VB_BASIS ## _run_octave, ## _run_octave_d);
//   VB_RUN_VALUE(n)     n's value;
//   VB_RUN_SCALE(n, s)  n's gradient times the octave's scale s, as mode 5's vb_octave (nothing
//                       for values).
// The plain basis in -DVB_SINGLE builds, else the sum P->fractal, octave by octave for all the
// rows (vb_sum_step). A row whose lanes have all stopped (hybrid) still takes the later octaves,
// masked: its value stays. Deliberately no #pragma once: included once per form, and it undoes
// the includer's definitions at its end.
VB_INLINE void VB_RUN_NAME(vb_run_sum)(int2 xy, int rows, const int z[VB_RUN_ROWS],
                                       __global const vb_octave_lattice* lattice, const vb_noise_params* P,
                                       vb_tables_ptr T, VB_RUN_NUM value[VB_RUN_ROWS]) {
    int kind = P->fractal, whole;
    float rest, amp = 1.0f, scale = 1.0f;
#ifdef VB_SINGLE
    int count = 1;
#else
    int count = vb_sum_octaves(kind, P, &whole, &rest);
    VB_RUN_NUM carry[VB_RUN_ROWS];
    vb_iw live[VB_RUN_ROWS];
    for (int r = 0; r < VB_RUN_ROWS; ++r) {
        VB_RUN_SUM(vb_sum_start)(kind, &value[r], &carry[r]);
        live[r] = (vb_iw)(-1);
    }
#endif
    for (int i = 0; i < count; ++i) {
#ifndef VB_SINGLE
        if (kind == VB_SUM_HYBRID) {  // as vb_sum: a lane stops once its weight falls to 0.001
            int any_live = 0;
            for (int r = 0; r < rows; ++r) {
                live[r] = live[r] & (VB_RUN_VALUE(carry[r]) > 0.001f);
                any_live |= any(live[r]);
            }
            if (!any_live) break;
        }
#endif
        VB_RUN_NUM n[VB_RUN_ROWS];
        VB_RUN_OCTAVE(xy, rows, z, lattice + i, T, P->period, n);
        for (int r = 0; r < rows; ++r) {
            VB_RUN_SCALE(n[r], scale);
#ifdef VB_SINGLE
            value[r] = n[r];
#else
            VB_RUN_SUM(vb_sum_step)(kind, i, whole, rest, amp, n[r], P, &value[r], &carry[r], live[r]);
#endif
        }
        amp *= P->octave_gain;
        scale *= P->lacunarity;
    }
}

// The work-item's run (vb_dense_run: its first voxel returned, *at, *rows, *z) and the sum
// there, *P the noise's parameters. The caller takes row r's noise as it stores (as
// vb_noise_row and vb_noise_row_d row by row): P->amplitude times value[r], or
// vb_noise_of_sum_d(value[r], P) (a pass of its own cost one octave 4%).
VB_INLINE int4 VB_RUN_NAME(vb_run_noise)(int4 index_min, int4 dims, __global const vb_noise_params* params,
                                         vb_tables_ptr T, __global const vb_octave_lattice* lattice, size_t* at,
                                         int* rows, int* z, vb_noise_params* P, VB_RUN_NUM value[VB_RUN_ROWS]) {
    int row_z[VB_RUN_ROWS];
    int4 first = vb_dense_run(index_min, dims, at, rows, z, row_z);
    *P = *params;
    VB_RUN_NAME(vb_run_sum)(first.xy, *rows, row_z, lattice, P, T, value);
    return first;
}
// The same for a brick-run kernel's work-item (vb_brick_run: its pair returned, *xy, row_z).
VB_INLINE int2 VB_RUN_NAME(vb_brick_run_noise)(__global const int4* brick_origins, __global const int2* runs,
                                               __global const vb_noise_params* params, vb_tables_ptr T,
                                               __global const vb_octave_lattice* lattice, int2* xy,
                                               int row_z[VB_RUN_ROWS], vb_noise_params* P,
                                               VB_RUN_NUM value[VB_RUN_ROWS]) {
    int2 run = vb_brick_run(brick_origins, runs, xy, row_z);
    *P = *params;
    VB_RUN_NAME(vb_run_sum)(*xy, run.y, row_z, lattice, P, T, value);
    return run;
}

#undef VB_RUN_NUM
#undef VB_RUN_NAME
#undef VB_RUN_SUM
#undef VB_RUN_OCTAVE
#undef VB_RUN_VALUE
#undef VB_RUN_SCALE
