// vb_textures.h: the classic solid textures (Perlin 1985, Peachey 1985, Musgrave), built on
// the noise library. Each returns a vb_texel: the raw `pattern` (the texture's scalar field as
// its formula defines it, signed, baked as the grid "pattern"), the colour coordinate its
// colormap is read at, and a fog `density` >= 0 (the grid "density"; the mapping is stated
// beside each texture); fire also gives `temperature` and `flame`. `tp` holds the texture's own
// parameters in registry order (voxbake/fields/textures.py). N(q) below is the basis noise
// under the noise controls, amplitude * n(frequency * p + phase); S(q) is the sum
// sum_i 2^-i n(2^i q) over the texture's octaves (fBm with beta = 3).
// Each texture is a noise term, the costly part, and a shade of it at the point:
// vb_tex_X(p) = vb_shade_X(p, term). Grid bakes evaluate the term on rows of the exact lattice
// (vb_texture.cl, with the lattice and parameters of TextureSpec.term_noise) and shade each
// voxel; points evaluate both here.
#pragma once
#include "vb_fractal.h"

typedef struct {
    float pattern, coord, density, temperature, flame;
} vb_texel;

VB_INLINE vb_texel vb_texel3(float pattern, float coord, float density) {
    vb_texel t = {pattern, coord, density, 0.0f, 0.0f};
    return t;
}
// 1/2 - cos(2 pi f)/2: a fog density in [0, 1] from a banded pattern, 1 at f = 1/2 mod 1 (where
// the veins and rings of the colormaps sit), smooth across the wrap at whole f.
VB_INLINE float vb_band_density(float f) {
    return 0.5f - 0.5f * cospi(2.0f * f);
}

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
// density: vb_band_density(f), the rings. tp: rings, warp, axis.
VB_INLINE vb_texel vb_shade_wood(float3 p, float n, __global const float* tp) {
    float3 a = vb_axis_frame(p, (int)tp[2]);
    float f = tp[0] * (a.x * a.x + a.y * a.y);
    if (tp[1] != 0.0f) f += tp[1] * n;
    return vb_texel3(f, f - floor(f), vb_band_density(f));
}
VB_INLINE vb_texel vb_tex_wood(float3 p, const vb_noise_params* P, vb_tables_ptr T, __global const float* tp) {
    return vb_shade_wood(p, tp[1] != 0.0f ? vb_texture_noise(p, P, T) : 0.0f, tp);
}

// marble: f = veins * r + turbulence * S(q), r along the direction (unit vector); colour
// marble(f mod 1), veins where f crosses 1/2. density: vb_band_density(f), the veins.
// tp: veins, turbulence, direction x, y, z.
VB_INLINE vb_texel vb_shade_marble(float3 p, float s, __global const float* tp) {
    float3 dir = (float3)(tp[2], tp[3], tp[4]);
    float f = tp[0] * vb_dot3(p, dir) + tp[1] * s;
    return vb_texel3(f, f - floor(f), vb_band_density(f));
}
VB_INLINE vb_texel vb_tex_marble(float3 p, const vb_noise_params* P, vb_tables_ptr T, __global const float* tp) {
    return vb_shade_marble(p, vb_texture_sum(p, P, T), tp);
}

// spotted: Gray(N(40 p)), one high frequency (the default frequency) through a gray ramp;
// pattern N, colour coordinate 1/2 + N/2, density clamp(1/2 + N/2, 0, 1). tp: none. bumpy,
// stucco and fleshy share it.
VB_INLINE vb_texel vb_shade_spotted(float3 p, float n, __global const float* tp) {
    float f = 0.5f + 0.5f * n;
    return vb_texel3(n, f, clamp(f, 0.0f, 1.0f));
}
VB_INLINE vb_texel vb_tex_spotted(float3 p, const vb_noise_params* P, vb_tables_ptr T, __global const float* tp) {
    return vb_shade_spotted(p, vb_texture_noise(p, P, T), tp);
}

// bozo: Bozo(N(4 p)): smooth contours through a banded colormap; as spotted. tp: none.
#define vb_shade_bozo vb_shade_spotted
#define vb_tex_bozo vb_tex_spotted

// clouds: pattern sharpness * (S(q) - (1 - 2 coverage)), fog density and colour coordinate
// clamp(pattern, 0, 1): coverage 0 is clear sky, 1 overcast. tp: coverage, sharpness.
VB_INLINE vb_texel vb_shade_clouds(float3 p, float s, __global const float* tp) {
    float f = tp[1] * (s - (1.0f - 2.0f * tp[0]));
    float d = clamp(f, 0.0f, 1.0f);
    return vb_texel3(f, d, d);
}
VB_INLINE vb_texel vb_tex_clouds(float3 p, const vb_noise_params* P, vb_tables_ptr T, __global const float* tp) {
    return vb_shade_clouds(p, vb_texture_sum(p, P, T), tp);
}

// fire: flames rising along z from `base`. With q = frequency p + phase and phi = speed * time,
// the turbulence n = amplitude * sum_i 2^-i N(2^i (q.x, q.y, (q.z - phi) / 2)) is 3D noise with
// features twice as tall as wide, carried up rigidly at speed / frequency.z world units per
// second (the grid vel). h = (z - base) / height, d = sqrt(x^2 + y^2) / w the distance from the
// axis over the cone's half-width w = radius (1 - 0.7 clamp(h, 0, 1)). The pattern
// F = 1 - d - h + turbulence * n * (1/4 + h) is > 0 inside the flame: a cone flickering more
// towards its tips (the tongues). flame = density = clamp(F, 0, 1) * clamp(1 - h, 0, 1) *
// clamp(1 + 8 h, 0, 1) (none above base + height, fading out just below the base);
// temperature = sqrt(flame) (0 ambient, 1 the hottest); colour fire(flame).
// tp: time, speed, turbulence, height, base, radius. The term is n, the whole octaves only: on
// the lattice, the fBm of frequency (f.x, f.y, f.z / 2) and phase (ph.x, ph.y, (ph.z - phi) / 2),
// its period (if any) scaled with each octave like every fractal sum's.
VB_INLINE float vb_term_fire(float3 p, const vb_noise_params* P, vb_tables_ptr T, __global const float* tp) {
    float3 q = vb_texture_q(p, P);
    float3 r = (float3)(q.x, q.y, 0.5f * (q.z - tp[0] * tp[1]));
    float amp = 1.0f, scale = 1.0f, sum = 0.0f;
    int whole = (int)P->octaves;
    for (int i = 0; i < whole; ++i) {
#ifdef VB_PERIODIC  // the period grows with the octave, as in every fractal sum (vb_fractal_body.h)
        int4 period = max(convert_int4_rte(convert_float4(P->period) * scale), (int4)(1));
#else
        int4 period = P->period;
#endif
        sum += amp * VB_BASIS(scale * r, T, period);
        amp *= 0.5f;
        scale *= 2.0f;
    }
    return P->amplitude * sum;
}
VB_INLINE vb_texel vb_shade_fire(float3 p, float n, __global const float* tp) {
    float h = (p.z - tp[4]) / tp[3];
    float w = tp[5] * (1.0f - 0.7f * clamp(h, 0.0f, 1.0f));
    float d = sqrt(p.x * p.x + p.y * p.y) / w;
    float F = 1.0f - d - h + tp[2] * n * (0.25f + h);
    float flame = clamp(F, 0.0f, 1.0f) * clamp(1.0f - h, 0.0f, 1.0f) * clamp(1.0f + 8.0f * h, 0.0f, 1.0f);
    vb_texel t = {F, flame, flame, sqrt(flame), flame};
    return t;
}
VB_INLINE vb_texel vb_tex_fire(float3 p, const vb_noise_params* P, vb_tables_ptr T, __global const float* tp) {
    return vb_shade_fire(p, vb_term_fire(p, P, T, tp), tp);
}
// vel: the analytic velocity of the flame's turbulence, (0, 0, speed / frequency.z) world
// units per second (0 for a zero frequency), the same at every point.
VB_INLINE float3 vb_texvec_fire(float3 p, const vb_noise_params* P, vb_tables_ptr T, __global const float* tp) {
    float fz = P->frequency.z;
    return (float3)(0.0f, 0.0f, fz != 0.0f ? tp[1] / fz : 0.0f);
}

// water: a height field over (x, y) at time t: height = S(q) with q = (x, y, speed * t) in
// noise space (world units of height); colour by height. density: the water below the
// surface, 1 where z <= height, else 0. The vector field is the surface normal of z = height.
// tp: time, speed. On the lattice the term is the noise of frequency (f.x, f.y, 0) and phase
// (ph.x, ph.y, ph.z + speed t): constant along z.
VB_INLINE float3 vb_water_point(float3 p, __global const float* tp) {
    return (float3)(p.x, p.y, 0.0f);
}
VB_INLINE vb_texel vb_shade_water(float3 p, float h, __global const float* tp) {
    return vb_texel3(h, clamp(0.5f + 0.5f * h, 0.0f, 1.0f), p.z <= h ? 1.0f : 0.0f);
}
VB_INLINE vb_texel vb_tex_water(float3 p, const vb_noise_params* P, vb_tables_ptr T, __global const float* tp) {
    vb_noise_params Q = *P;
    Q.phase.z += tp[0] * tp[1];
    return vb_shade_water(p, vb_noise(vb_water_point(p, tp), &Q, T), tp);
}
// N = normalize(-dh/dx, -dh/dy, 1), the analytic gradient of the same height. Vector fields
// read on the lattice are likewise shaded from the term's (value, gradient): vb_vecshade_X(d).
VB_INLINE float3 vb_vecshade_water(float4 d, __global const float* tp) {
    return normalize((float3)(-d.y, -d.z, 1.0f));
}
VB_INLINE float3 vb_texvec_water(float3 p, const vb_noise_params* P, vb_tables_ptr T, __global const float* tp) {
    vb_noise_params Q = *P;
    Q.phase.z += tp[0] * tp[1];
    return vb_vecshade_water(vb_noise_d(vb_water_point(p, tp), &Q, T), tp);
}

// planet: a sphere of `radius` around the origin; every point takes the elevation S(q) of the
// surface point beneath it (radius * p / |p|), so the field is constant along rays and the
// sphere's colour reads the same at any depth. Sea level; ice where the latitude's sine
// |z| / |p| passes ice_latitude. Colour coordinate 1/2 + (S - sea) / 2 through the planet map
// (sea below 1/2), snow at the poles. pattern: the elevation S; density: the solid planet, 1
// where |p| <= radius, else 0. tp: sea_level, ice_latitude, radius. The term is read at the
// surface point, not on the grid's lattice: planet bakes evaluate it per voxel.
VB_INLINE vb_texel vb_shade_planet(float3 p, float s, __global const float* tp) {
    float len = length(p);
    float c = clamp(0.5f + 0.5f * (s - tp[0]), 0.0f, 1.0f);
    if (len > 0.0f && fabs(p.z) / len > tp[1]) c = 1.0f;
    return vb_texel3(s, c, len <= tp[2] ? 1.0f : 0.0f);
}
VB_INLINE vb_texel vb_tex_planet(float3 p, const vb_noise_params* P, vb_tables_ptr T, __global const float* tp) {
    float len = length(p);
    float3 surface = len > 0.0f ? p * (tp[2] / len) : p;
    return vb_shade_planet(p, vb_texture_sum(surface, P, T), tp);
}

// bumpy: the spotted noise with DNoise: a perturbed normal normalize(n0 + bump * grad N) for
// bump mapping (vector field); pattern, colour and density as spotted. tp: bump, n0 x, y, z.
#define vb_shade_bumpy vb_shade_spotted
#define vb_tex_bumpy vb_tex_spotted
VB_INLINE float3 vb_vecshade_bumpy(float4 d, __global const float* tp) {
    return normalize((float3)(tp[1], tp[2], tp[3]) + tp[0] * d.yzw);
}
VB_INLINE float3 vb_texvec_bumpy(float3 p, const vb_noise_params* P, vb_tables_ptr T, __global const float* tp) {
    return vb_vecshade_bumpy(vb_noise_d(p, P, T), tp);
}

// stucco: Noise(q) * DNoise(q), noisy direction and noisy amplitude (vector field); pattern,
// colour and density as spotted. fleshy is the same through the flesh colormap. tp: none.
#define vb_shade_stucco vb_shade_spotted
#define vb_tex_stucco vb_tex_spotted
VB_INLINE float3 vb_vecshade_stucco(float4 d, __global const float* tp) { return d.x * d.yzw; }
VB_INLINE float3 vb_texvec_stucco(float3 p, const vb_noise_params* P, vb_tables_ptr T, __global const float* tp) {
    return vb_vecshade_stucco(vb_noise_d(p, P, T), tp);
}

// swiss cheese: pattern N; opacity (density and colour coordinate) 0 in the holes
// (N > threshold), 1 elsewhere. tp: threshold.
VB_INLINE vb_texel vb_shade_swiss_cheese(float3 p, float n, __global const float* tp) {
    float f = n > tp[0] ? 0.0f : 1.0f;
    return vb_texel3(n, f, f);
}
VB_INLINE vb_texel vb_tex_swiss_cheese(float3 p, const vb_noise_params* P, vb_tables_ptr T, __global const float* tp) {
    return vb_shade_swiss_cheese(p, vb_texture_noise(p, P, T), tp);
}
