// vb_texture_shades.h: each texture's shade of its noise term at a point, the colormap and the
// vector fields' shades, written once for two forms. The includer defines:
//   VB_TX          the number: float (one point: point evaluations) or vb_fw (VB_W points,
//                  a voxel per lane: the row kernels of vb_texture.cl);
//   VB_TX3         a point, colour or vector of three VB_TX (float3, or vb_pw by component);
//   VB_TX3_MAKE    builds one from three VB_TX;
//   VB_TEXEL       the texel type (vb_texel, vb_texel_w);
//   VB_TXNAME(f)   the form's name of f (f itself, f ## _w);
//   VB_TX_ANY(c)   whether any lane of the comparison c holds;
//   VB_TXFMA       the form's fused multiply-add (vb_fmaf for one point: PoCL's scalar fma()
//                  is a call it never inlines; fma() for lanes): one rounding in both.
// Both forms run the same operations in the same order, lane by lane; every choice is a
// select(), so a lane takes no branch of its own. Deliberately no #pragma once: included once
// per form by vb_textures.h.

#define VB_TXC(c) ((VB_TX)(c))

VB_INLINE VB_TEXEL VB_TXNAME(vb_texel3)(VB_TX pattern, VB_TX coord, VB_TX density) {
    VB_TEXEL t = {pattern, coord, density, VB_TXC(0.0f), VB_TXC(0.0f)};
    return t;
}
// 1/2 - cos(2 pi f)/2 = sin^2(pi f): a fog density in [0, 1] from a banded pattern, 1 at
// f = 1/2 mod 1 (where the veins and rings of the colormaps sit), smooth across the wrap at
// whole f. Not through cospi, PoCL's library routine (wood ran 1.13x, marble 1.00-1.05x
// without it). The fraction u of |f| (sin^2 is even; the fraction of a negative f would round) and
// its distance w = min(u, 1 - u) to a whole number are exact; t = min(w, 1/2 - w) in [0, 1/4]
// and s = sin(pi t), its Taylor polynomial to t^9 (truncation under 2e-9), give
// sin^2(pi w) = s^2 (w <= 1/4) or 1 - s^2 (one rounding each). Within 1.49e-7 of
// sin^2(pi f) for every float32 fraction (an exhaustive float64 emulation of these float32
// steps; tests/test_textures.py holds the kernels to 1.5e-7); 0 at whole f, 1 at half-whole
// f, NaN for NaN and inf.
VB_INLINE VB_TX VB_TXNAME(vb_band_density)(VB_TX f) {
    VB_TX a = fabs(f);
    VB_TX u = a - VB_FLOOR(a);
    VB_TX w = min(u, 1.0f - u);
    VB_TX t = min(w, 0.5f - w);
    VB_TX t2 = t * t;
    // pi, -pi^3/3!, pi^5/5!, -pi^7/7!, pi^9/9! in float32, by Horner in t^2
    VB_TX c = VB_TXFMA(t2, VB_TXC(0x1.507834p-4f), VB_TXC(-0x1.32d2ccp-1f));
    c = VB_TXFMA(t2, c, VB_TXC(0x1.466bc6p+1f));
    c = VB_TXFMA(t2, c, VB_TXC(-0x1.4abbcep+2f));
    VB_TX s = t * VB_TXFMA(t2, c, VB_TXC(0x1.921fb6p+1f));
    return select(s * s, VB_TXFMA(-s, s, VB_TXC(1.0f)), w > 0.25f);
}
// |p|, the squares summed in a fixed order (as vb_dot3); outside 2^-60 <= max |p_i| <= 2^60,
// where the squares would underflow or overflow (as OpenCL's length() guards against), p is
// first scaled by a power of two (exact), and the length scaled back.
VB_INLINE VB_TX VB_TXNAME(vb_length_scale)(VB_TX3 p) {
    VB_TX m = fmax(fmax(fabs(p.x), fabs(p.y)), fabs(p.z));
    return select(select(VB_TXC(1.0f), VB_TXC(0x1.0p-100f), m > 0x1.0p60f), VB_TXC(0x1.0p100f), m < 0x1.0p-60f);
}
VB_INLINE VB_TX VB_TXNAME(vb_length)(VB_TX3 p) {
    VB_TX s = VB_TXNAME(vb_length_scale)(p);
    VB_TX x = p.x * s, y = p.y * s, z = p.z * s;
    return sqrt(x * x + y * y + z * z) / s;
}
// v / |v|, and 0 for the zero vector (as OpenCL's normalize()). Where every lane's sum of
// squares lies in (3 2^-120, 2^120], every lane's max |v_i| lies in [2^-60, 2^60] (the squares
// round monotonically): vb_length's scale is 1 in each, and its length the square root of this
// very sum, taken as it stands without the scale's operations (bumpy 1.10x, the same bits). A
// NaN or a zero vector fails the test and goes vb_length's way.
VB_INLINE VB_TX3 VB_TXNAME(vb_normalize)(VB_TX3 v) {
    VB_TX sq = v.x * v.x + v.y * v.y + v.z * v.z;
    VB_TX len = VB_TX_ANY(!(sq > 0x1.8p-119f && sq <= 0x1.0p120f)) ? VB_TXNAME(vb_length)(v) : sqrt(sq);
    return VB_TX3_MAKE(select(v.x / len, VB_TXC(0.0f), len == 0.0f), select(v.y / len, VB_TXC(0.0f), len == 0.0f),
                       select(v.z / len, VB_TXC(0.0f), len == 0.0f));
}

// Colour ramps: `count` stops (position, r, g, b), positions strictly ascending in [0, 1],
// colours linear RGB, then the count - 1 segments' slopes (0, dr, dg, db per unit of position;
// voxbake/fields/colormaps.py: Colormap.device_stops, whose `evaluate` is the numpy twin).
// Linear between the stops around t, held beyond the ends, as a sum of hinges:
// c(t) = c_0 + sum_i slope_i (clamp(t, x_i, x_i+1) - x_i), no select or division per segment
// (a segment's selects had cost wood and bozo a third of their rate). Within float32 rounding
// of the interpolation, which grows slowly with the stops (at most 1.8e-7 from np.interp over
// the built-in maps and random 10-stop ramps, about 1e-6 at 1000 stops, 2.9e-6 at 100,000),
// and clamped to the colours' [0, 1]; the first colour exactly at or below the first stop, the last at or above
// the last stop and for a NaN t. `bands` > 0 quantizes t into that many steps first, each
// taking the colour at its middle (Bozo's map): the step's index plus 1/2 times the float32
// 1/bands.
VB_INLINE VB_TX3 VB_TXNAME(vb_colormap)(__global const float4* stops, int count, VB_TX t, int bands) {
    if (bands > 0) t = (VB_FLOOR(t * (float)bands) + 0.5f) * (1.0f / (float)bands);  // a product: no division a lane
    float4 first = stops[0], last = stops[count - 1];
    VB_TX r = VB_TXC(first.y), g = VB_TXC(first.z), b = VB_TXC(first.w);
    for (int i = 0; i < count - 1; ++i) {
        float lo = stops[i].x, hi = stops[i + 1].x;
        float4 slope = stops[count + i];
        // min and max, not fmin and fmax, whose NaN tests cost bozo and fleshy 4%: a NaN t takes
        // the last colour below whatever its hinges make
        VB_TX d = max(min(t, hi), lo) - lo;
        r = VB_TXFMA(d, slope.y, r); g = VB_TXFMA(d, slope.z, g); b = VB_TXFMA(d, slope.w, b);
    }
    r = clamp(r, 0.0f, 1.0f); g = clamp(g, 0.0f, 1.0f); b = clamp(b, 0.0f, 1.0f);  // a held colour's sum may drift past them
    return VB_TX3_MAKE(select(r, VB_TXC(last.y), !(t < last.x)), select(g, VB_TXC(last.z), !(t < last.x)),
                       select(b, VB_TXC(last.w), !(t < last.x)));
}

// wood: concentric shells f = rings * (s^2 + t^2) + warp * N around the axis through the
// origin; colour Woodmap(f mod 1). Rings sit at radius sqrt(k / rings): closer outwards.
// density: vb_band_density(f), the rings. tp: rings, warp, axis (0 = x, 1 = y, 2 = z).
VB_INLINE VB_TEXEL VB_TXNAME(vb_shade_wood)(VB_TX3 p, VB_TX n, __global const float* tp) {
    int axis = (int)tp[2];
    VB_TX s = axis == 0 ? p.y : (axis == 1 ? p.z : p.x);  // across the axis
    VB_TX t = axis == 0 ? p.z : (axis == 1 ? p.x : p.y);
    VB_TX f = tp[0] * (s * s + t * t);
    if (tp[1] != 0.0f) f += tp[1] * n;
    return VB_TXNAME(vb_texel3)(f, f - VB_FLOOR(f), VB_TXNAME(vb_band_density)(f));
}

// marble: f = veins * r + turbulence * S(q), r along the direction (unit vector); colour
// marble(f mod 1), veins where f crosses 1/2. density: vb_band_density(f), the veins.
// tp: veins, turbulence, direction x, y, z.
VB_INLINE VB_TEXEL VB_TXNAME(vb_shade_marble)(VB_TX3 p, VB_TX s, __global const float* tp) {
    VB_TX f = tp[0] * (p.x * tp[2] + p.y * tp[3] + p.z * tp[4]) + tp[1] * s;  // r as vb_dot3
    return VB_TXNAME(vb_texel3)(f, f - VB_FLOOR(f), VB_TXNAME(vb_band_density)(f));
}

// spotted: Gray(N(40 p)), one high frequency (the default frequency) through a gray ramp;
// pattern N, colour coordinate 1/2 + N/2, density clamp(1/2 + N/2, 0, 1). tp: none. bozo,
// bumpy, stucco and fleshy share it.
VB_INLINE VB_TEXEL VB_TXNAME(vb_shade_spotted)(VB_TX3 p, VB_TX n, __global const float* tp) {
    VB_TX f = 0.5f + 0.5f * n;
    return VB_TXNAME(vb_texel3)(n, f, clamp(f, 0.0f, 1.0f));
}

// clouds: pattern sharpness * (S(q) - (1 - 2 coverage)), fog density and colour coordinate
// clamp(pattern, 0, 1): coverage 0 is clear sky, 1 overcast. tp: coverage, sharpness.
VB_INLINE VB_TEXEL VB_TXNAME(vb_shade_clouds)(VB_TX3 p, VB_TX s, __global const float* tp) {
    VB_TX f = tp[1] * (s - (1.0f - 2.0f * tp[0]));
    VB_TX d = clamp(f, 0.0f, 1.0f);
    return VB_TXNAME(vb_texel3)(f, d, d);
}

// fire (the term and its definition: vb_textures.h): h = (z - base) / height, d the distance
// from the axis over the cone's half-width radius (1 - 0.7 clamp(h, 0, 1)); pattern
// F = 1 - d - h + turbulence * n * (1/4 + h); flame = density = clamp(F, 0, 1) *
// clamp(1 - h, 0, 1) * clamp(1 + 8 h, 0, 1), temperature sqrt(flame), colour fire(flame).
// tp: time, speed, turbulence, height, base, radius.
VB_INLINE VB_TEXEL VB_TXNAME(vb_shade_fire)(VB_TX3 p, VB_TX n, __global const float* tp) {
    VB_TX h = (p.z - tp[4]) / tp[3];
    VB_TX w = tp[5] * (1.0f - 0.7f * clamp(h, 0.0f, 1.0f));
    VB_TX d = sqrt(p.x * p.x + p.y * p.y) / w;
    VB_TX F = 1.0f - d - h + tp[2] * n * (0.25f + h);
    VB_TX flame = clamp(F, 0.0f, 1.0f) * clamp(1.0f - h, 0.0f, 1.0f) * clamp(1.0f + 8.0f * h, 0.0f, 1.0f);
    VB_TEXEL t = {F, flame, flame, sqrt(flame), flame};
    return t;
}

// water: the height h = S(q) (vb_textures.h) at (x, y); colour by height; density 1 where
// z <= h (the water below the surface), else 0. tp: time, speed.
VB_INLINE VB_TEXEL VB_TXNAME(vb_shade_water)(VB_TX3 p, VB_TX h, __global const float* tp) {
    return VB_TXNAME(vb_texel3)(h, clamp(0.5f + 0.5f * h, 0.0f, 1.0f), select(VB_TXC(0.0f), VB_TXC(1.0f), p.z <= h));
}

// planet: the elevation s = S(q) at the surface point above p (vb_planet_surface); colour
// coordinate 1/2 + (s - sea) / 2 through the planet map, snow (1) where the latitude's sine
// |z| / |p| passes ice_latitude; density 1 where |p| <= radius (the solid planet), else 0.
// tp: sea_level, ice_latitude, radius.
VB_INLINE VB_TX3 VB_TXNAME(vb_planet_surface)(VB_TX3 p, __global const float* tp) {
    // radius * p / |p| from p scaled as in vb_length (radius / |p| overflows for tiny p; the
    // scale is 1, and the operations those of p itself, in between), and p at the centre
    VB_TX s = VB_TXNAME(vb_length_scale)(p);
    VB_TX x = p.x * s, y = p.y * s, z = p.z * s;
    VB_TX len = sqrt(x * x + y * y + z * z);
    VB_TX k = tp[2] / len;
    return VB_TX3_MAKE(select(p.x, x * k, len > 0.0f), select(p.y, y * k, len > 0.0f),
                       select(p.z, z * k, len > 0.0f));
}
VB_INLINE VB_TEXEL VB_TXNAME(vb_shade_planet)(VB_TX3 p, VB_TX s, __global const float* tp) {
    VB_TX len = VB_TXNAME(vb_length)(p);
    VB_TX c = clamp(0.5f + 0.5f * (s - tp[0]), 0.0f, 1.0f);
    c = select(c, VB_TXC(1.0f), (len > 0.0f) & (fabs(p.z) / len > tp[1]));
    return VB_TXNAME(vb_texel3)(s, c, select(VB_TXC(0.0f), VB_TXC(1.0f), len <= tp[2]));
}

// swiss cheese: pattern N; opacity (density and colour coordinate) 0 in the holes
// (N > threshold), 1 elsewhere. tp: threshold.
VB_INLINE VB_TEXEL VB_TXNAME(vb_shade_swiss_cheese)(VB_TX3 p, VB_TX n, __global const float* tp) {
    VB_TX f = select(VB_TXC(1.0f), VB_TXC(0.0f), n > tp[0]);
    return VB_TXNAME(vb_texel3)(n, f, f);
}

// Vector fields shaded from the term's value v and gradient g (world units).
// water: the surface normal of z = h, normalize(-dh/dx, -dh/dy, 1) (h constant along z).
VB_INLINE VB_TX3 VB_TXNAME(vb_vecshade_water)(VB_TX v, VB_TX3 g, __global const float* tp) {
    return VB_TXNAME(vb_normalize)(VB_TX3_MAKE(-g.x, -g.y, VB_TXC(1.0f)));
}
// bumpy: the perturbed normal normalize(n0 + bump * grad N). tp: bump, n0 x, y, z.
VB_INLINE VB_TX3 VB_TXNAME(vb_vecshade_bumpy)(VB_TX v, VB_TX3 g, __global const float* tp) {
    return VB_TXNAME(vb_normalize)(VB_TX3_MAKE(tp[1] + tp[0] * g.x, tp[2] + tp[0] * g.y, tp[3] + tp[0] * g.z));
}
// stucco: Noise * DNoise, noisy direction and noisy amplitude. tp: none.
VB_INLINE VB_TX3 VB_TXNAME(vb_vecshade_stucco)(VB_TX v, VB_TX3 g, __global const float* tp) {
    return VB_TX3_MAKE(v * g.x, v * g.y, v * g.z);
}

#undef VB_TXC
