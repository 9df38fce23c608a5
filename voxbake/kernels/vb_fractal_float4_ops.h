// vb_fractal_float4_ops.h: the operations of the float4 dual-number modes of vb_fractal.h (1: a
// float point, 4: one grid voxel), VB_NUM = float4 (f, df/dx, df/dy, df/dz); the includer
// defines VB_MODE, VB_POINT and VB_NAME. Deliberately no #pragma once: included once per mode,
// undone by vb_fractal_undef.h.
#define VB_NUM float4
#define VB_ZERO ((float4)(0.0f))
#define VB_CONST(c) ((float4)((c), 0.0f, 0.0f, 0.0f))
#define VB_VAL(a) ((a).x)
#define VB_MUL(a, b) vb_dual_mul((a), (b))
#define VB_ADDC(a, c) ((a) + (float4)((c), 0.0f, 0.0f, 0.0f))
#define VB_NEGC(a, c) ((float4)((c), 0.0f, 0.0f, 0.0f) - (a))
#define VB_ABS(a) vb_dual_abs(a)
#define VB_CLAMP01(a) vb_dual_clamp01(a)
#define VB_MIN1(a) vb_dual_min1(a)
#define VB_MASK bool
#define VB_ALL true
#define VB_AND_ABOVE(m, a, t) ((m) && VB_VAL(a) > (t))
#define VB_ANY(m) (m)
#define VB_SELECT(a, b, m) ((m) ? (b) : (a))
