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
// (vb_texture.cl, with the lattice and parameters of TextureSpec.term_noise; planet's at the
// voxel centres in lanes) and shade the row's voxels at their centres, VB_W at once
// (vb_shade_X_w); points evaluate both here, one point per work-item.
#pragma once
#include "vb_fractal.h"

typedef struct {
    float pattern, coord, density, temperature, flame;
} vb_texel;
typedef struct {  // VB_W texels, a voxel per lane
    vb_fw pattern, coord, density, temperature, flame;
} vb_texel_w;

// The shades, colormap and vector shades, for one point and for VB_W points at once.
#define VB_TX float
#define VB_TX3 float3
#define VB_TX3_MAKE(x, y, z) ((float3)((x), (y), (z)))
#define VB_TEXEL vb_texel
#define VB_TXNAME(f) f
#define VB_TX_ANY(c) (c)
#define VB_TXFMA(a, b, c) vb_fmaf(a, b, c)
#include "vb_texture_shades.h"
#undef VB_TX
#undef VB_TX3
#undef VB_TX3_MAKE
#undef VB_TEXEL
#undef VB_TXNAME
#undef VB_TX_ANY
#undef VB_TXFMA
#define VB_TX vb_fw
#define VB_TX3 vb_pw
#define VB_TX3_MAKE(x, y, z) ((vb_pw){(x), (y), (z)})
#define VB_TEXEL vb_texel_w
#define VB_TXNAME(f) VB_CAT(f, _w)
#define VB_TX_ANY(c) any(c)
#define VB_TXFMA(a, b, c) fma(a, b, c)
#include "vb_texture_shades.h"
#undef VB_TX
#undef VB_TX3
#undef VB_TX3_MAKE
#undef VB_TEXEL
#undef VB_TXNAME
#undef VB_TX_ANY
#undef VB_TXFMA

VB_INLINE float3 vb_texture_q(float3 p, const vb_noise_params* P) {
    return vb_mul_add3(p, P->frequency.xyz, P->phase.xyz);
}
VB_INLINE float vb_texture_noise(float3 p, const vb_noise_params* P, vb_tables_ptr T) {
    return P->amplitude * VB_BASIS(vb_texture_q(p, P), T, P->period);
}
VB_INLINE float vb_texture_sum(float3 p, const vb_noise_params* P, vb_tables_ptr T) {
    return P->amplitude * vb_fbm(vb_texture_q(p, P), P, T);
}
// The same at VB_W points at once (vb_lanes.h), lane by lane the same operations.
VB_INLINE vb_fw vb_texture_noise_w(vb_pw p, const vb_noise_params* P, vb_tables_ptr T) {
    return P->amplitude * VB_CAT(VB_BASIS, _lanes)(vb_noise_space_w(p, P), T, P->period);
}
VB_INLINE vb_fw vb_texture_sum_w(vb_pw p, const vb_noise_params* P, vb_tables_ptr T) {
    return P->amplitude * vb_fbm_lanes(vb_noise_space_w(p, P), P, T);
}

// Each texture at a point: its shade (vb_texture_shades.h) of its noise term; vb_term_X_w is
// the term at VB_W points at once (the point kernels; planet's grid bakes too).
VB_INLINE vb_fw vb_term_wood_w(vb_pw p, const vb_noise_params* P, vb_tables_ptr T, __global const float* tp) {
    return tp[1] != 0.0f ? vb_texture_noise_w(p, P, T) : (vb_fw)(0.0f);
}
VB_INLINE vb_fw vb_term_spotted_w(vb_pw p, const vb_noise_params* P, vb_tables_ptr T, __global const float* tp) {
    return vb_texture_noise_w(p, P, T);
}
VB_INLINE vb_fw vb_term_marble_w(vb_pw p, const vb_noise_params* P, vb_tables_ptr T, __global const float* tp) {
    return vb_texture_sum_w(p, P, T);
}
#define vb_term_bozo_w vb_term_spotted_w
#define vb_term_bumpy_w vb_term_spotted_w
#define vb_term_stucco_w vb_term_spotted_w
#define vb_term_swiss_cheese_w vb_term_spotted_w
#define vb_term_clouds_w vb_term_marble_w
VB_INLINE vb_texel vb_tex_wood(float3 p, const vb_noise_params* P, vb_tables_ptr T, __global const float* tp) {
    return vb_shade_wood(p, tp[1] != 0.0f ? vb_texture_noise(p, P, T) : 0.0f, tp);
}
VB_INLINE vb_texel vb_tex_marble(float3 p, const vb_noise_params* P, vb_tables_ptr T, __global const float* tp) {
    return vb_shade_marble(p, vb_texture_sum(p, P, T), tp);
}
VB_INLINE vb_texel vb_tex_spotted(float3 p, const vb_noise_params* P, vb_tables_ptr T, __global const float* tp) {
    return vb_shade_spotted(p, vb_texture_noise(p, P, T), tp);
}
// bozo: Bozo(N(4 p)): smooth contours through a banded colormap; as spotted. tp: none.
#define vb_shade_bozo vb_shade_spotted
#define vb_tex_bozo vb_tex_spotted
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
VB_INLINE vb_fw vb_term_fire_w(vb_pw p, const vb_noise_params* P, vb_tables_ptr T, __global const float* tp) {
    vb_pw q = vb_noise_space_w(p, P);
    vb_pw r = {q.x, q.y, 0.5f * (q.z - tp[0] * tp[1])};
    float amp = 1.0f, scale = 1.0f;
    vb_fw sum = (vb_fw)(0.0f);
    int whole = (int)P->octaves;
    for (int i = 0; i < whole; ++i) {
#ifdef VB_PERIODIC
        int4 period = max(convert_int4_rte(convert_float4(P->period) * scale), (int4)(1));
#else
        int4 period = P->period;
#endif
        sum += amp * VB_CAT(VB_BASIS, _lanes)(vb_pw_scale(r, scale), T, period);
        amp *= 0.5f;
        scale *= 2.0f;
    }
    return P->amplitude * sum;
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
VB_INLINE vb_texel vb_tex_water(float3 p, const vb_noise_params* P, vb_tables_ptr T, __global const float* tp) {
    vb_noise_params Q = *P;
    Q.phase.z += tp[0] * tp[1];
    return vb_shade_water(p, vb_noise(vb_water_point(p, tp), &Q, T), tp);
}
VB_INLINE vb_fw vb_term_water_w(vb_pw p, const vb_noise_params* P, vb_tables_ptr T, __global const float* tp) {
    vb_noise_params Q = *P;
    Q.phase.z += tp[0] * tp[1];
    vb_pw at = {p.x, p.y, (vb_fw)(0.0f)};  // as vb_water_point
    return vb_noise_lanes(at, &Q, T);
}
// The normal from the analytic gradient of the same height. Vector fields read on the lattice
// are likewise shaded from the term's value and gradient: vb_vecshade_X(v, g).
VB_INLINE float3 vb_texvec_water(float3 p, const vb_noise_params* P, vb_tables_ptr T, __global const float* tp) {
    vb_noise_params Q = *P;
    Q.phase.z += tp[0] * tp[1];
    float4 d = vb_noise_d(vb_water_point(p, tp), &Q, T);
    return vb_vecshade_water(d.x, d.yzw, tp);
}

// planet: a sphere of `radius` around the origin; every point takes the elevation S(q) of the
// surface point beneath it (radius * p / |p|), so the field is constant along rays and the
// sphere's colour reads the same at any depth. Sea level; ice where the latitude's sine
// |z| / |p| passes ice_latitude (snow at the poles); sea below 1/2 of the planet map. The term
// is read at the surface point, off the grid's lattice: grid bakes evaluate it at each voxel
// centre's own point, VB_W at once (vb_term_planet_w).
VB_INLINE float vb_term_planet(float3 p, const vb_noise_params* P, vb_tables_ptr T, __global const float* tp) {
    return vb_texture_sum(vb_planet_surface(p, tp), P, T);
}
VB_INLINE vb_fw vb_term_planet_w(vb_pw p, const vb_noise_params* P, vb_tables_ptr T, __global const float* tp) {
    vb_pw s = vb_planet_surface_w(p, tp);
    return P->amplitude * vb_fbm_lanes(vb_noise_space_w(s, P), P, T);
}
VB_INLINE vb_texel vb_tex_planet(float3 p, const vb_noise_params* P, vb_tables_ptr T, __global const float* tp) {
    return vb_shade_planet(p, vb_term_planet(p, P, T, tp), tp);
}

// bumpy: the spotted noise with DNoise: a perturbed normal for bump mapping (vector field);
// pattern, colour and density as spotted.
#define vb_shade_bumpy vb_shade_spotted
#define vb_tex_bumpy vb_tex_spotted
VB_INLINE float3 vb_texvec_bumpy(float3 p, const vb_noise_params* P, vb_tables_ptr T, __global const float* tp) {
    float4 d = vb_noise_d(p, P, T);
    return vb_vecshade_bumpy(d.x, d.yzw, tp);
}

// stucco: Noise(q) * DNoise(q) (vector field); pattern, colour and density as spotted. fleshy
// is the same through the flesh colormap.
#define vb_shade_stucco vb_shade_spotted
#define vb_tex_stucco vb_tex_spotted
VB_INLINE float3 vb_texvec_stucco(float3 p, const vb_noise_params* P, vb_tables_ptr T, __global const float* tp) {
    float4 d = vb_noise_d(p, P, T);
    return vb_vecshade_stucco(d.x, d.yzw, tp);
}

VB_INLINE vb_texel vb_tex_swiss_cheese(float3 p, const vb_noise_params* P, vb_tables_ptr T, __global const float* tp) {
    return vb_shade_swiss_cheese(p, vb_texture_noise(p, P, T), tp);
}
