// vb_fractal_body.h: the fractal sums, written once and included once per mode by vb_fractal.h:
// VB_MODE 0 gives value functions (VB_NUM = float), VB_MODE 1 value+gradient functions
// (VB_NUM = float4 (f, df/dx, df/dy, df/dz), with the product rule in VB_MUL), VB_MODE 2 row
// functions (VB_NUM = a vector of VB_W lanes, VB_POINT = vb_row), 3 and 4 single grid voxels,
// 5 value+gradient rows (VB_NUM = vb_row_dual), 6 and 7 value and value+gradient at VB_W float
// points at once (VB_POINT = vb_pw, vb_lanes.h). Sums and scalings go through VB_ADD and
// VB_SCALE, plain + and * except in the dual modes 5 and 7. Deliberately no #pragma once.

#ifndef VB_ADD
#define VB_ADD(a, b) ((a) + (b))
#define VB_SCALE(s, a) ((s) * (a))
#endif

// n(p * scale), chain rule: d/dp n(s p) = s n'(s p). The lattice period grows with the
// octave's scale, so a periodic sum tiles with the base period (exactly for integer lacunarity).
// Grid modes (2-5) take the octave's exact lattice coordinates (and period) from the host's
// table (vb_octave_lattice) by the octave's index instead of scaling a float point.
VB_INLINE VB_NUM VB_NAME(vb_octave)(VB_POINT p, float scale, int octave, vb_tables_ptr T, int4 base_period) {
#if VB_MODE >= 2 && VB_MODE <= 5  // grid modes
    __global const vb_octave_lattice* L = p.lattice + octave;
#ifdef VB_PERIODIC
    int4 period = L->period;
#else
    int4 period = base_period;
#endif
#elif defined(VB_PERIODIC)
    int4 period = max(convert_int4_rte(convert_float4(base_period) * scale), (int4)(1));
#else
    int4 period = base_period;
#endif
#if VB_MODE == 1
    float4 n = VB_BASIS_D(p * scale, T, period);
    return (float4)(n.x, n.yzw * scale);
#elif VB_MODE == 2
    return VB_CAT(VB_BASIS, _row)(vb_row_locate(p, L, period), T, period);
#elif VB_MODE == 3
    return VB_CAT(VB_BASIS, _l)(vb_voxel_lattice(p.ijk, L), T, period);
#elif VB_MODE == 4
    float4 n = VB_CAT(VB_BASIS_D, _l)(vb_voxel_lattice(p.ijk, L), T, period);
    return (float4)(n.x, n.yzw * scale);
#elif VB_MODE == 5
    vb_row_dual n = VB_CAT(VB_BASIS, _row_d)(vb_row_locate(p, L, period), T, period);
    n.x = n.x * scale; n.y = n.y * scale; n.z = n.z * scale;
    return n;
#elif VB_MODE == 6
    return VB_CAT(VB_BASIS, _lanes)(vb_pw_scale(p, scale), T, period);
#elif VB_MODE == 7
    vb_row_dual n = VB_CAT(VB_BASIS, _lanes_d)(vb_pw_scale(p, scale), T, period);
    n.x = n.x * scale; n.y = n.y * scale; n.z = n.z * scale;
    return n;
#else
    return VB_BASIS(p * scale, T, period);
#endif
}

// Every fractal sum in one loop over the octaves, `kind` (VB_SUM_*, vb_params.h; a run-time
// parameter, so one program serves every sum over a basis) choosing how each octave's
// n_i = n(l^i p) combines into the value. One call of the basis, inlined and compiled once:
// the fractional octave is the loop's last turn (weight rest g^i), and the sums that treat
// octave 0 apart (hetero terrain, ridged) do so inside the loop. The sums, g = l^-H:
//   single     n_0, the basis noise itself;
//   fbm        sum_i g^i n_i (spectral synthesis: 1D sections have spectrum 1/f^beta);
//   turbulence sum_i g^i |n_i| (Perlin 1985);
//   multifractal (Musgrave) prod_i (g^i n_i + 1);
//   hetero terrain (Musgrave) f_0 = offset + n_0, f += (n_i + offset) g^i f; with less than one
//              octave offset + rest n_0;
//   hybrid multifractal (Musgrave) s_i = (n_i + offset) g^i, f = sum w_i s_i, w_0 = 1,
//              w_{i+1} = min(w_i, 1) gain s_i; a point stops once its weight falls to 0.001
//              (a mask, so that rows of points stop lane by lane);
//   ridged multifractal (Musgrave) s_i = (offset - |n_i|)^2 w_i, w_i = clamp(gain s_{i-1}),
//              f = s_0 + sum_{i>0} g^i s_i; with less than one octave rest s_0.
// The sum's value and carry (hybrid's weight, ridged's signal) before its first octave.
VB_INLINE void VB_NAME(vb_sum_start)(int kind, VB_NUM* value, VB_NUM* carry) {
    *value = kind == VB_SUM_MULTIFRACTAL ? VB_CONST(1.0f) : VB_ZERO;
    *carry = kind == VB_SUM_HYBRID ? VB_CONST(1.0f) : VB_ZERO;
}
// Octave i's noise n into the sum (amp its gain^i; `live` hybrid's mask): the loop's body, apart
// so that runs of rows (vb_run.h), which take the octaves one at a time for all their rows, sum
// them as a row does.
VB_INLINE void VB_NAME(vb_sum_step)(int kind, int i, int whole, float rest, float amp, VB_NUM n,
                                    const vb_noise_params* P, VB_NUM* value, VB_NUM* carry, VB_MASK live) {
    float w = i < whole ? amp : rest * amp;
    if (kind == VB_SUM_SINGLE) {
        *value = n;
    } else if (kind == VB_SUM_FBM) {
        *value = VB_ADD(*value, VB_SCALE(w, n));
    } else if (kind == VB_SUM_TURBULENCE) {
        *value = VB_ADD(*value, VB_SCALE(w, VB_ABS(n)));
    } else if (kind == VB_SUM_MULTIFRACTAL) {
        *value = VB_MUL(*value, VB_ADDC(VB_SCALE(w, n), 1.0f));
    } else if (kind == VB_SUM_HETERO_TERRAIN) {
        if (i == 0)
            *value = whole < 1 ? VB_ADD(VB_CONST(P->offset), VB_SCALE(rest, n)) : VB_ADDC(n, P->offset);
        else
            *value = VB_ADD(*value, VB_SCALE(w, VB_MUL(VB_ADDC(n, P->offset), *value)));
    } else if (kind == VB_SUM_HYBRID) {
        VB_NUM term = VB_MUL(VB_MIN1(*carry), VB_SCALE(amp, VB_ADDC(n, P->offset)));
        *value = VB_SELECT(*value, VB_ADD(*value, i < whole ? term : VB_SCALE(rest, term)), live);
        *carry = VB_SELECT(*carry, VB_SCALE(P->gain, term), live);
    } else {  // VB_SUM_RIDGED
        VB_NUM ridge = VB_NEGC(VB_ABS(n), P->offset);
        if (i == 0) {
            *carry = VB_MUL(ridge, ridge);
            *value = whole < 1 ? VB_SCALE(rest, *carry) : *carry;
        } else {
            *carry = VB_MUL(VB_MUL(ridge, ridge), VB_CLAMP01(VB_SCALE(P->gain, *carry)));
            *value = VB_ADD(*value, VB_SCALE(w, *carry));
        }
    }
}
VB_INLINE VB_NUM VB_NAME(vb_sum)(int kind, VB_POINT p, const vb_noise_params* P, vb_tables_ptr T) {
    int whole;
    float rest, amp = 1.0f, scale = 1.0f;
    int count = vb_sum_octaves(kind, P, &whole, &rest);
    VB_NUM value, carry;
    VB_NAME(vb_sum_start)(kind, &value, &carry);
    VB_MASK live = VB_ALL;
    for (int i = 0; i < count; ++i) {
        if (kind == VB_SUM_HYBRID) {
            live = VB_AND_ABOVE(live, carry, 0.001f);
            if (!VB_ANY(live)) break;
        }
        VB_NUM n = VB_NAME(vb_octave)(p, scale, i, T, P->period);
        VB_NAME(vb_sum_step)(kind, i, whole, rest, amp, n, P, &value, &carry, live);
        amp *= P->octave_gain;
        scale *= P->lacunarity;
    }
    return value;
}

// The noise's own sum (P->fractal), and fBm whatever it is (the textures' sum S). Builds of
// the plain basis (-DVB_SINGLE, fractal "none") call it straight: through the loop and its
// choices, one Perlin octave ran 30% slower (AMD Zen 2, 256^3), a 6- or 8-octave sum no slower.
VB_INLINE VB_NUM VB_NAME(vb_fractal)(VB_POINT p, const vb_noise_params* P, vb_tables_ptr T) {
#ifdef VB_SINGLE
    return VB_NAME(vb_octave)(p, 1.0f, 0, T, P->period);
#else
    return VB_NAME(vb_sum)(P->fractal, p, P, T);
#endif
}
VB_INLINE VB_NUM VB_NAME(vb_fbm)(VB_POINT p, const vb_noise_params* P, vb_tables_ptr T) {
    return VB_NAME(vb_sum)(VB_SUM_FBM, p, P, T);
}
