// vb_fractal_dual_ops.h: the operations of the lane-wise dual-number modes of vb_fractal.h (5:
// rows, 7: float points), VB_NUM = vb_row_dual (vb_row.h), in the order of mode 4's float4 dual
// numbers; the includer defines VB_MODE, VB_POINT and VB_NAME. Deliberately no #pragma once:
// included once per mode, undone by vb_fractal_undef.h.
#define VB_NUM vb_row_dual
#define VB_ZERO vb_rd_const(0.0f)
#define VB_CONST(c) vb_rd_const(c)
#define VB_VAL(a) ((a).v)
#define VB_MUL(a, b) vb_rd_mul((a), (b))
#define VB_ADD(a, b) vb_rd_add((a), (b))
#define VB_SCALE(s, a) vb_rd_scale((s), (a))
#define VB_ADDC(a, c) vb_rd_addc((a), (c))
#define VB_NEGC(a, c) vb_rd_negc((a), (c))
#define VB_ABS(a) vb_rd_abs(a)
#define VB_CLAMP01(a) vb_rd_clamp01(a)
#define VB_MIN1(a) vb_rd_min1(a)
#define VB_MASK vb_iw
#define VB_ALL ((vb_iw)(-1))
#define VB_AND_ABOVE(m, a, t) ((m) & ((a).v > (t)))
#define VB_ANY(m) any(m)
#define VB_SELECT(a, b, m) vb_rd_select((a), (b), (m))
