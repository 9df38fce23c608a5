// vb_fractal_lanes_ops.h: the operations of the vector value modes of vb_fractal.h (2: rows,
// 6: float points), VB_NUM a vector of VB_W lanes; the includer defines VB_MODE, VB_POINT and
// VB_NAME. Deliberately no #pragma once: included once per mode, undone by vb_fractal_undef.h.
#define VB_NUM vb_fw
#define VB_ZERO ((vb_fw)(0.0f))
#define VB_CONST(c) ((vb_fw)(c))
#include "vb_fractal_arith.h"
#define VB_MASK vb_iw
#define VB_ALL ((vb_iw)(-1))
#define VB_AND_ABOVE(m, a, t) ((m) & ((a) > (t)))
#define VB_ANY(m) any(m)
#define VB_SELECT(a, b, m) select((a), (b), (m))
