// vb_textures.h: the classic solid textures (Perlin 1985, Peachey 1985, Musgrave), built on
// the noise library. Each returns (value, colour coordinate): the scalar field baked as the
// density grid, and the position its colormap is read at. `tp` holds the texture's own
// parameters in registry order (voxbake/baker/textures.py). N(q) below is the basis noise
// under the noise controls, amplitude * n(frequency * p + phase); S(q) is the sum
// sum_i 2^-i n(2^i q) over the texture's octaves (fBm with beta = 3).
#pragma once
#include "vb_fractal.h"

VB_INLINE float3 vb_texture_q(float3 p, const vb_noise_params* P) {
    return vb_mul_add3(p, P->frequency.xyz, P->phase.xyz);
}
VB_INLINE float vb_texture_noise(float3 p, const vb_noise_params* P, vb_tables_ptr T) {
    return P->amplitude * VB_BASIS(vb_texture_q(p, P), T, P->period);
}
VB_INLINE float vb_texture_sum(float3 p, const vb_noise_params* P, vb_tables_ptr T) {
    return P->amplitude * vb_fbm(vb_texture_q(p, P), P, T);
}
// Coordinates across (s, t) and along (r) an axis: 0 = x, 1 = y, 2 = z.
VB_INLINE float3 vb_axis_frame(float3 p, int axis) {
    return axis == 0 ? (float3)(p.y, p.z, p.x) : (axis == 1 ? (float3)(p.z, p.x, p.y) : p);
}

// wood: concentric shells f = rings * (s^2 + t^2) + warp * N around the axis through the
// origin; colour Woodmap(f mod 1). Rings sit at radius sqrt(k / rings): closer outwards.
// tp: rings, warp, axis.
VB_INLINE float2 vb_tex_wood(float3 p, const vb_noise_params* P, vb_tables_ptr T, __global const float* tp) {
    float3 a = vb_axis_frame(p, (int)tp[2]);
    float f = tp[0] * (a.x * a.x + a.y * a.y);
    if (tp[1] != 0.0f) f += tp[1] * vb_texture_noise(p, P, T);
    return (float2)(f, f - floor(f));
}

// marble: f = veins * r + turbulence * S(q), r along the direction (unit vector); colour
// marble(f mod 1), veins where f crosses 1/2. tp: veins, turbulence, direction x, y, z.
VB_INLINE float2 vb_tex_marble(float3 p, const vb_noise_params* P, vb_tables_ptr T, __global const float* tp) {
    float3 dir = (float3)(tp[2], tp[3], tp[4]);
    float f = tp[0] * vb_dot3(p, dir) + tp[1] * vb_texture_sum(p, P, T);
    return (float2)(f, f - floor(f));
}

// spotted: Gray(N(40 p)), one high frequency (the default frequency) through a gray ramp;
// f = 1/2 + N/2. tp: none.
VB_INLINE float2 vb_tex_spotted(float3 p, const vb_noise_params* P, vb_tables_ptr T, __global const float* tp) {
    float f = 0.5f + 0.5f * vb_texture_noise(p, P, T);
    return (float2)(f, f);
}

// bozo: Bozo(N(4 p)): smooth contours through a banded colormap; f = 1/2 + N/2. tp: none.
VB_INLINE float2 vb_tex_bozo(float3 p, const vb_noise_params* P, vb_tables_ptr T, __global const float* tp) {
    float f = 0.5f + 0.5f * vb_texture_noise(p, P, T);
    return (float2)(f, f);
}

// clouds: fog density clamp(sharpness * (S(q) - (1 - 2 coverage)), 0, 1): coverage 0 is
// clear sky, 1 overcast. tp: coverage, sharpness.
VB_INLINE float2 vb_tex_clouds(float3 p, const vb_noise_params* P, vb_tables_ptr T, __global const float* tp) {
    float f = clamp(tp[1] * (vb_texture_sum(p, P, T) - (1.0f - 2.0f * tp[0])), 0.0f, 1.0f);
    return (float2)(f, f);
}
