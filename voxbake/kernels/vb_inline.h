// vb_inline.h: every device function is force-inlined. PoCL vectorizes across work-items only
// when the whole kernel body is one function; a call that LLVM finds "too costly to inline"
// (the noise functions are) makes it give up (see POCL_VECTORIZER_REMARKS=1). Static: an
// OpenCL C `inline` function without it is also emitted on its own, and LLVM optimised every
// one of them, used or not, in every build (a program without kernels took 4.2 s, 7.5 s with
// tricubic value noise; static, 1.0 s, and the default noise's program 4.8 -> 1.8 s).
#pragma once
#define VB_INLINE static inline __attribute__((always_inline))

// No implicit a*b+c -> fma contraction: every path (points, rows, bricks) and every device
// rounds the same expression the same way, so bakes agree bit for bit.
#pragma OPENCL FP_CONTRACT OFF

#define VB_CAT_(a, b) a##b
#define VB_CAT(a, b) VB_CAT_(a, b)

// fma(a, b, c) for scalars: PoCL's library fma() is a call it never inlines (remarks:
// "_cl_fmafff not inlined"), which stalls scalar kernels and blocks their vectorization across
// work-items; the clang builtin is the same correctly rounded fused operation, inline (vector
// fma() is inlined already).
#define vb_fmaf(a, b, c) __builtin_fmaf((a), (b), (c))

// a*b+c per component (two roundings; see FP_CONTRACT above).
VB_INLINE float3 vb_mul_add3(float3 a, float3 b, float3 c) { return a * b + c; }

// Dot product in a fixed order; the library's dot() may fuse or reorder.
VB_INLINE float vb_dot3(float3 a, float3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
