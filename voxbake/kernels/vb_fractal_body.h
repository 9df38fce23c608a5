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

// Spectral synthesis f = sum_i g^i n(l^i p), g = l^-H: 1D sections have spectrum 1/f^beta.
// In every sum the fractional octave is the loop's last turn, weighted by `rest`: one call of
// the basis, inlined (and compiled) once instead of once per call site.
VB_INLINE VB_NUM VB_NAME(vb_fbm)(VB_POINT p, const vb_noise_params* P, vb_tables_ptr T) {
    int whole = (int)P->octaves;
    float rest = P->octaves - (float)whole, amp = 1.0f, scale = 1.0f;
    VB_NUM sum = VB_ZERO;
    for (int i = 0; i < whole + (rest > 0.0f); ++i) {
        sum = VB_ADD(sum, VB_SCALE(i < whole ? amp : rest * amp, VB_NAME(vb_octave)(p, scale, i, T, P->period)));
        amp *= P->octave_gain;
        scale *= P->lacunarity;
    }
    return sum;
}

// Turbulence f = sum_i g^i |n(l^i p)|  (Perlin 1985).
VB_INLINE VB_NUM VB_NAME(vb_turbulence)(VB_POINT p, const vb_noise_params* P, vb_tables_ptr T) {
    int whole = (int)P->octaves;
    float rest = P->octaves - (float)whole, amp = 1.0f, scale = 1.0f;
    VB_NUM sum = VB_ZERO;
    for (int i = 0; i < whole + (rest > 0.0f); ++i) {
        sum = VB_ADD(sum, VB_SCALE(i < whole ? amp : rest * amp, VB_ABS(VB_NAME(vb_octave)(p, scale, i, T, P->period))));
        amp *= P->octave_gain;
        scale *= P->lacunarity;
    }
    return sum;
}

// Musgrave's multifractal: f = prod_i (g^i n(l^i p) + 1).
VB_INLINE VB_NUM VB_NAME(vb_multifractal)(VB_POINT p, const vb_noise_params* P, vb_tables_ptr T) {
    int whole = (int)P->octaves;
    float rest = P->octaves - (float)whole, amp = 1.0f, scale = 1.0f;
    VB_NUM value = VB_CONST(1.0f);
    for (int i = 0; i < whole + (rest > 0.0f); ++i) {
        VB_NUM n = VB_NAME(vb_octave)(p, scale, i, T, P->period);
        value = VB_MUL(value, VB_ADDC(VB_SCALE(i < whole ? amp : rest * amp, n), 1.0f));
        amp *= P->octave_gain;
        scale *= P->lacunarity;
    }
    return value;
}

// Musgrave's heterogeneous terrain: f0 = offset + n(p), f += (n(l^i p) + offset) g^i f. With
// less than one octave, offset + rest n(p).
VB_INLINE VB_NUM VB_NAME(vb_hetero_terrain)(VB_POINT p, const vb_noise_params* P, vb_tables_ptr T) {
    int whole = (int)P->octaves;
    float rest = P->octaves - (float)whole, amp = 1.0f, scale = 1.0f;
    VB_NUM value = VB_ZERO;
    for (int i = 0; i < max(1, whole + (rest > 0.0f)); ++i) {
        VB_NUM n = VB_NAME(vb_octave)(p, scale, i, T, P->period);
        if (i == 0) {
            value = whole < 1 ? VB_ADD(VB_CONST(P->offset), VB_SCALE(rest, n)) : VB_ADDC(n, P->offset);
        } else {
            VB_NUM signal = VB_ADDC(n, P->offset);
            value = VB_ADD(value, VB_SCALE(i < whole ? amp : rest * amp, VB_MUL(signal, value)));
        }
        amp *= P->octave_gain;
        scale *= P->lacunarity;
    }
    return value;
}

// Musgrave's hybrid multifractal: s_i = (n(l^i p) + offset) g^i, f = sum w_i s_i,
// w_0 = 1, w_{i+1} = min(w_i, 1) gain s_i; a point stops once its weight falls to 0.001
// (a mask, so that rows of points stop lane by lane).
VB_INLINE VB_NUM VB_NAME(vb_hybrid_multifractal)(VB_POINT p, const vb_noise_params* P, vb_tables_ptr T) {
    int whole = (int)P->octaves;
    float rest = P->octaves - (float)whole, amp = 1.0f, scale = 1.0f;
    VB_NUM value = VB_ZERO, weight = VB_CONST(1.0f);
    VB_MASK live = VB_ALL;
    for (int i = 0; i < whole + (rest > 0.0f); ++i) {
        live = VB_AND_ABOVE(live, weight, 0.001f);
        if (!VB_ANY(live)) break;
        VB_NUM signal = VB_SCALE(amp, VB_ADDC(VB_NAME(vb_octave)(p, scale, i, T, P->period), P->offset));
        VB_NUM term = VB_MUL(VB_MIN1(weight), signal);
        value = VB_SELECT(value, VB_ADD(value, i < whole ? term : VB_SCALE(rest, term)), live);
        weight = VB_SELECT(weight, VB_SCALE(P->gain, term), live);
        amp *= P->octave_gain;
        scale *= P->lacunarity;
    }
    return value;
}

// Musgrave's ridged multifractal: s_i = (offset - |n(l^i p)|)^2 w_i, w_i = clamp(gain s_{i-1}),
// f = s_0 + sum_{i>0} g^i s_i. With less than one octave, rest s_0.
VB_INLINE VB_NUM VB_NAME(vb_ridged_multifractal)(VB_POINT p, const vb_noise_params* P, vb_tables_ptr T) {
    int whole = (int)P->octaves;
    float rest = P->octaves - (float)whole, amp = 1.0f, scale = 1.0f;
    VB_NUM value = VB_ZERO, signal = VB_ZERO;
    for (int i = 0; i < max(1, whole + (rest > 0.0f)); ++i) {
        VB_NUM ridge = VB_NEGC(VB_ABS(VB_NAME(vb_octave)(p, scale, i, T, P->period)), P->offset);
        if (i == 0) {
            signal = VB_MUL(ridge, ridge);
            value = whole < 1 ? VB_SCALE(rest, signal) : signal;
        } else {
            VB_NUM weight = VB_CLAMP01(VB_SCALE(P->gain, signal));
            signal = VB_MUL(VB_MUL(ridge, ridge), weight);
            value = VB_ADD(value, VB_SCALE(i == whole ? rest * amp : amp, signal));
        }
        amp *= P->octave_gain;
        scale *= P->lacunarity;
    }
    return value;
}
