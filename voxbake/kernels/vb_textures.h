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

// fire: flames rising along z from `base`: h = (z - base) / height, the field
// f = h + turbulence * sum_i 2^-i n(2^i s, 0, 2^i r + phi) with (s, r) = q.(x, z) and phi = speed * time
// (the flame moves up through a noise flattened across y); colour fire(1 - f); density
// clamp(1 - f) * clamp(1 - h) inside a cone of `radius` at the base narrowing to 0.3 radius at
// the top, its edge pushed in and out by the same noise (the tongues of the flame). tp: time, speed, turbulence, height, base, radius.
VB_INLINE float2 vb_tex_fire(float3 p, const vb_noise_params* P, vb_tables_ptr T, __global const float* tp) {
    float3 q = vb_texture_q(p, P);
    float phi = tp[0] * tp[1], amp = 1.0f, scale = 1.0f, sum = 0.0f;
    int whole = (int)P->octaves;
    for (int i = 0; i < whole; ++i) {
        sum += amp * VB_BASIS((float3)(scale * q.x, 0.0f, scale * q.z - phi), T, P->period);
        amp *= 0.5f;
        scale *= 2.0f;
    }
    float h = (p.z - tp[4]) / tp[3];
    float f = h + tp[2] * P->amplitude * sum;
    float heat = clamp(1.0f - f, 0.0f, 1.0f);
    float reach = sqrt(p.x * p.x + p.y * p.y) + 0.5f * tp[2] * tp[5] * P->amplitude * sum;  // tongues
    float cone = clamp(1.0f - reach / (tp[5] * (1.0f - 0.7f * clamp(h, 0.0f, 1.0f))), 0.0f, 1.0f);
    return (float2)(heat * clamp(1.0f - h, 0.0f, 1.0f) * cone, heat);
}

// water: a height field over (x, y) at time t: height = S(q) with q = (x, y, speed * t) in
// noise space; colour by height. The vector field is the surface normal of z = height.
// tp: time, speed.
VB_INLINE float3 vb_water_point(float3 p, __global const float* tp) {
    return (float3)(p.x, p.y, 0.0f);
}
VB_INLINE float2 vb_tex_water(float3 p, const vb_noise_params* P, vb_tables_ptr T, __global const float* tp) {
    vb_noise_params Q = *P;
    Q.phase.z += tp[0] * tp[1];
    float h = vb_noise(vb_water_point(p, tp), &Q, T);
    return (float2)(h, clamp(0.5f + 0.5f * h, 0.0f, 1.0f));
}
// N = normalize(-dh/dx, -dh/dy, 1), the analytic gradient of the same height.
VB_INLINE float3 vb_texvec_water(float3 p, const vb_noise_params* P, vb_tables_ptr T, __global const float* tp) {
    vb_noise_params Q = *P;
    Q.phase.z += tp[0] * tp[1];
    float4 d = vb_noise_d(vb_water_point(p, tp), &Q, T);
    return normalize((float3)(-d.y, -d.z, 1.0f));
}

// planet: a sphere of `radius` around the origin; every point takes the elevation S(q) of the
// surface point beneath it (radius * p / |p|), so the field is constant along rays and the
// sphere's colour reads the same at any depth. Sea level; ice where the latitude's sine
// |z| / |p| passes ice_latitude. Colour coordinate 1/2 + (S - sea) / 2 through the planet map
// (sea below 1/2), snow at the poles. tp: sea_level, ice_latitude, radius.
VB_INLINE float2 vb_tex_planet(float3 p, const vb_noise_params* P, vb_tables_ptr T, __global const float* tp) {
    float len = length(p);
    float3 surface = len > 0.0f ? p * (tp[2] / len) : p;
    float s = vb_texture_sum(surface, P, T);
    float c = clamp(0.5f + 0.5f * (s - tp[0]), 0.0f, 1.0f);
    if (len > 0.0f && fabs(p.z) / len > tp[1]) c = 1.0f;
    return (float2)(s, c);
}

// bumpy: the spotted noise with DNoise: a perturbed normal normalize(n0 + bump * grad N) for
// bump mapping (vector field); scalar and colour as spotted. tp: bump, n0 x, y, z.
VB_INLINE float2 vb_tex_bumpy(float3 p, const vb_noise_params* P, vb_tables_ptr T, __global const float* tp) {
    return vb_tex_spotted(p, P, T, tp);
}
VB_INLINE float3 vb_texvec_bumpy(float3 p, const vb_noise_params* P, vb_tables_ptr T, __global const float* tp) {
    float4 d = vb_noise_d(p, P, T);
    return normalize((float3)(tp[1], tp[2], tp[3]) + tp[0] * d.yzw);
}

// stucco: Noise(q) * DNoise(q), noisy direction and noisy amplitude (vector field); the scalar
// is N, coloured 1/2 + N/2. fleshy is the same through the flesh colormap. tp: none.
VB_INLINE float2 vb_tex_stucco(float3 p, const vb_noise_params* P, vb_tables_ptr T, __global const float* tp) {
    return vb_tex_spotted(p, P, T, tp);
}
VB_INLINE float3 vb_texvec_stucco(float3 p, const vb_noise_params* P, vb_tables_ptr T, __global const float* tp) {
    float4 d = vb_noise_d(p, P, T);
    return d.x * d.yzw;
}

// swiss cheese: opacity 0 in the holes (N > threshold), 1 elsewhere. tp: threshold.
VB_INLINE float2 vb_tex_swiss_cheese(float3 p, const vb_noise_params* P, vb_tables_ptr T, __global const float* tp) {
    float f = vb_texture_noise(p, P, T) > tp[0] ? 0.0f : 1.0f;
    return (float2)(f, f);
}
