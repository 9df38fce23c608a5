// vb_fractal_scalar_ops.h: the operations of the scalar value modes of vb_fractal.h (0: a float
// point, 3: one grid voxel), VB_NUM = float; the includer defines VB_MODE, VB_POINT and VB_NAME.
// Deliberately no #pragma once: included once per mode, undone by vb_fractal_undef.h.
#define VB_NUM float
#define VB_ZERO 0.0f
#define VB_CONST(c) (c)
#include "vb_fractal_arith.h"
#define VB_MASK bool
#define VB_ALL true
#define VB_AND_ABOVE(m, a, t) ((m) && VB_VAL(a) > (t))
#define VB_ANY(m) (m)
#define VB_SELECT(a, b, m) ((m) ? (b) : (a))
