// vb_params.h: the run-time parameters of a noise evaluation. Mirrored field for field by
// NOISE_PARAMS_DTYPE in voxbake/baker/noise.py; keep the two in step.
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
    float pad_;
} vb_noise_params;
