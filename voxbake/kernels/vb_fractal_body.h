// vb_fractal_body.h: the fractal sums, written once and included twice by vb_fractal.h:
// VB_DUAL 0 gives value functions (VB_NUM = float), VB_DUAL 1 gives value+gradient functions
// (VB_NUM = float4 (f, df/dx, df/dy, df/dz), with the product rule in VB_MUL).
// Deliberately no #pragma once.

// n(p * scale), chain rule: d/dp n(s p) = s n'(s p). The lattice period grows with the
// octave's scale, so a periodic sum tiles with the base period (exactly for integer lacunarity).
inline VB_NUM VB_NAME(vb_octave)(float3 p, float scale, vb_tables_ptr T, int4 base_period) {
#ifdef VB_PERIODIC
    int4 period = max(convert_int4_rte(convert_float4(base_period) * scale), (int4)(1));
#else
    int4 period = base_period;
#endif
#if VB_DUAL
    float4 n = VB_BASIS_D(p * scale, T, period);
    return (float4)(n.x, n.yzw * scale);
#else
    return VB_BASIS(p * scale, T, period);
#endif
}

// Spectral synthesis f = sum_i g^i n(l^i p), g = l^-H: 1D sections have spectrum 1/f^beta.
inline VB_NUM VB_NAME(vb_fbm)(float3 p, const vb_noise_params* P, vb_tables_ptr T) {
    int whole = (int)P->octaves;
    float rest = P->octaves - (float)whole, amp = 1.0f, scale = 1.0f;
    VB_NUM sum = VB_ZERO;
    for (int i = 0; i < whole; ++i) {
        sum += amp * VB_NAME(vb_octave)(p, scale, T, P->period);
        amp *= P->octave_gain;
        scale *= P->lacunarity;
    }
    if (rest > 0.0f) sum += (rest * amp) * VB_NAME(vb_octave)(p, scale, T, P->period);
    return sum;
}

// Turbulence f = sum_i g^i |n(l^i p)|  (Perlin 1985).
inline VB_NUM VB_NAME(vb_turbulence)(float3 p, const vb_noise_params* P, vb_tables_ptr T) {
    int whole = (int)P->octaves;
    float rest = P->octaves - (float)whole, amp = 1.0f, scale = 1.0f;
    VB_NUM sum = VB_ZERO;
    for (int i = 0; i < whole; ++i) {
        sum += amp * VB_ABS(VB_NAME(vb_octave)(p, scale, T, P->period));
        amp *= P->octave_gain;
        scale *= P->lacunarity;
    }
    if (rest > 0.0f) sum += (rest * amp) * VB_ABS(VB_NAME(vb_octave)(p, scale, T, P->period));
    return sum;
}

// Musgrave's multifractal: f = prod_i (g^i n(l^i p) + 1).
inline VB_NUM VB_NAME(vb_multifractal)(float3 p, const vb_noise_params* P, vb_tables_ptr T) {
    int whole = (int)P->octaves;
    float rest = P->octaves - (float)whole, amp = 1.0f, scale = 1.0f;
    VB_NUM value = VB_CONST(1.0f);
    for (int i = 0; i < whole; ++i) {
        value = VB_MUL(value, VB_ADDC(amp * VB_NAME(vb_octave)(p, scale, T, P->period), 1.0f));
        amp *= P->octave_gain;
        scale *= P->lacunarity;
    }
    if (rest > 0.0f)
        value = VB_MUL(value, VB_ADDC((rest * amp) * VB_NAME(vb_octave)(p, scale, T, P->period), 1.0f));
    return value;
}

// Musgrave's heterogeneous terrain: f0 = offset + n(p), f += (n(l^i p) + offset) g^i f.
inline VB_NUM VB_NAME(vb_hetero_terrain)(float3 p, const vb_noise_params* P, vb_tables_ptr T) {
    int whole = (int)P->octaves;
    float rest = P->octaves - (float)whole, amp = P->octave_gain, scale = P->lacunarity;
    if (whole < 1) return VB_CONST(P->offset) + rest * VB_NAME(vb_octave)(p, 1.0f, T, P->period);
    VB_NUM value = VB_ADDC(VB_NAME(vb_octave)(p, 1.0f, T, P->period), P->offset);
    for (int i = 1; i < whole; ++i) {
        VB_NUM signal = VB_ADDC(VB_NAME(vb_octave)(p, scale, T, P->period), P->offset);
        value += amp * VB_MUL(signal, value);
        amp *= P->octave_gain;
        scale *= P->lacunarity;
    }
    if (rest > 0.0f) {
        VB_NUM signal = VB_ADDC(VB_NAME(vb_octave)(p, scale, T, P->period), P->offset);
        value += (rest * amp) * VB_MUL(signal, value);
    }
    return value;
}

// Musgrave's hybrid multifractal: s_i = (n(l^i p) + offset) g^i, f = sum w_i s_i,
// w_0 = 1, w_{i+1} = min(w_i gain s_i, 1); stops once the weight falls below 0.001.
inline VB_NUM VB_NAME(vb_hybrid_multifractal)(float3 p, const vb_noise_params* P, vb_tables_ptr T) {
    int whole = (int)P->octaves;
    float rest = P->octaves - (float)whole, amp = 1.0f, scale = 1.0f;
    VB_NUM value = VB_ZERO, weight = VB_CONST(1.0f);
    for (int i = 0; VB_VAL(weight) > 0.001f && i < whole; ++i) {
        weight = VB_MIN1(weight);
        VB_NUM signal = amp * VB_ADDC(VB_NAME(vb_octave)(p, scale, T, P->period), P->offset);
        value += VB_MUL(weight, signal);
        weight = P->gain * VB_MUL(weight, signal);
        amp *= P->octave_gain;
        scale *= P->lacunarity;
    }
    if (rest > 0.0f && VB_VAL(weight) > 0.001f) {
        weight = VB_MIN1(weight);
        VB_NUM signal = amp * VB_ADDC(VB_NAME(vb_octave)(p, scale, T, P->period), P->offset);
        value += rest * VB_MUL(weight, signal);
    }
    return value;
}

// Musgrave's ridged multifractal: s_i = (offset - |n(l^i p)|)^2 w_i, w_i = clamp(gain s_{i-1}),
// f = s_0 + sum_{i>0} g^i s_i.
inline VB_NUM VB_NAME(vb_ridged_multifractal)(float3 p, const vb_noise_params* P, vb_tables_ptr T) {
    int whole = (int)P->octaves;
    float rest = P->octaves - (float)whole, amp = P->octave_gain, scale = P->lacunarity;
    VB_NUM ridge = VB_NEGC(VB_ABS(VB_NAME(vb_octave)(p, 1.0f, T, P->period)), P->offset);
    VB_NUM signal = VB_MUL(ridge, ridge);
    if (whole < 1) return rest * signal;
    VB_NUM value = signal;
    for (int i = 1; i <= whole; ++i) {
        if (i == whole && rest <= 0.0f) break;
        VB_NUM weight = VB_CLAMP01(P->gain * signal);
        ridge = VB_NEGC(VB_ABS(VB_NAME(vb_octave)(p, scale, T, P->period)), P->offset);
        signal = VB_MUL(VB_MUL(ridge, ridge), weight);
        value += (i == whole ? rest * amp : amp) * signal;
        amp *= P->octave_gain;
        scale *= P->lacunarity;
    }
    return value;
}
