// vb_params.h: the run-time parameters of a noise evaluation. Mirrored field for field by
// NOISE_PARAMS_DTYPE in voxbake/fields/noise.py; keep the two in step.
#pragma once

typedef struct {
    float4 frequency;       // per-axis frequency (xyz), lattice cells per world unit
    float4 phase;           // per-axis phase (xyz), lattice units added after the frequency
    float4 warp_frequency;  // per-axis frequency of the warp field, relative to noise space
    int4 period;            // lattice period per axis (periodic builds only)
    float amplitude;        // a in a * F(frequency * p + phase)
    float octaves;          // fractal octave count; the fraction blends in the last octave
    float lacunarity;       // frequency ratio between octaves
    float octave_gain;      // amplitude ratio between octaves, lacunarity^-H, H = (beta-1)/2
    float offset;           // Musgrave's offset (hetero terrain, hybrid and ridged multifractal)
    float gain;             // Musgrave's gain (hybrid and ridged multifractal)
    float warp_amplitude;   // domain warp displacement, noise-space units
    int fractal;            // the sum over the octaves: VB_SUM_* below (vb_fractal_body.h)
} vb_noise_params;

// vb_noise_params.fractal: mirrored by Fractal.sum_id in voxbake/fields/registry.py.
#define VB_SUM_SINGLE 0
#define VB_SUM_FBM 1
#define VB_SUM_TURBULENCE 2
#define VB_SUM_MULTIFRACTAL 3
#define VB_SUM_HETERO_TERRAIN 4
#define VB_SUM_HYBRID 5
#define VB_SUM_RIDGED 6

// Grid bakes locate voxels in the lattice exactly (vb_lattice.h): per octave and axis the host
// computes, in exact rational arithmetic from the float64 grid origin and voxel size, the
// lattice coordinate of voxel 0 and the step per voxel index, both reduced modulo the lattice's
// repeat (256 cells, or the octave's period), as unsigned fixed point with VB_FIX_BITS fraction
// bits. Mirrored by LATTICE_DTYPE in voxbake/fields/noise.py; keep the two in step.
#define VB_LATTICE_OCTAVES 34  // octaves <= 32, plus the partial one, plus one spare
#define VB_WARP_LATTICE 34     // then the domain warp's entry (vb_fractal.h): 35 entries
#define VB_INDEX_BITS 21       // voxel indices < 2^21 (Grid.MAX_DIM is 2^20)
#ifdef VB_PERIODIC
#define VB_FIX_BITS 44         // coordinates < period * 2^44 <= 2^63: periods up to 2^19 cells
#else
#define VB_FIX_BITS 56         // 256 * 2^56 = 2^64: ulong arithmetic wraps exactly modulo 256 cells
#endif
typedef struct {
    ulong base[4];                         // x y z: lattice coordinate of voxel index 0
    ulong step[4];                         // per voxel index
    ulong modulus[4];                      // period << VB_FIX_BITS (periodic builds)
    ulong step_pow2[VB_INDEX_BITS][4];     // (2^b step) mod modulus (periodic builds)
    int4 period;                           // the octave's period in cells (periodic builds)
    uint lane_lo[16], lane_hi[16];         // (l step[2]) mod the repeat, low and high 32 bits:
                                           // lane l of a row along z (vb_row.h)
    int4 z_table;                          // this octave's table of z rows (vb_zrow_at): its
                                           // offset in floats from here (0: none) and its blocks
} vb_octave_lattice;
