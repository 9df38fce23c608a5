// vb_fractal_arith.h: the value arithmetic of vb_fractal.h's value modes, the same text for a
// float and for a vector of lanes (vb_fractal_scalar_ops.h, vb_fractal_lanes_ops.h).
// Deliberately no #pragma once: included once per mode, undone by vb_fractal_undef.h.
#define VB_VAL(a) (a)
#define VB_MUL(a, b) ((a) * (b))
#define VB_ADDC(a, c) ((a) + (c))
#define VB_NEGC(a, c) ((c) - (a))
#define VB_ABS(a) fabs(a)
#define VB_CLAMP01(a) clamp((a), 0.0f, 1.0f)
#define VB_MIN1(a) fmin((a), 1.0f)
