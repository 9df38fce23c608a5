// vb_fractal_undef.h: forgets one mode's macros after vb_fractal.h has included
// vb_fractal_body.h with them, so the next mode can define its own. Deliberately no #pragma once.
#undef VB_MODE
#undef VB_NUM
#undef VB_POINT
#undef VB_NAME
#undef VB_ZERO
#undef VB_CONST
#undef VB_VAL
#undef VB_MUL
#undef VB_ADDC
#undef VB_NEGC
#undef VB_ABS
#undef VB_CLAMP01
#undef VB_MIN1
#undef VB_MASK
#undef VB_ALL
#undef VB_AND_ABOVE
#undef VB_ANY
#undef VB_SELECT
#undef VB_ADD
#undef VB_SCALE
