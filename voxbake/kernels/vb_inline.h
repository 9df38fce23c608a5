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

// floor() is a library routine in PoCL (a dozen operations in vectors); clang's element-wise
// builtin is one rounding instruction where the target has one (wood 1.05x, bozo 1.08-1.11x, a
// warped Perlin sum 1.05x on Zen 2). Both are exact, so every form of a field agrees bit for
// bit whichever it takes.
#if defined(__has_builtin)
#if __has_builtin(__builtin_elementwise_floor)
#define VB_FLOOR_BUILTIN
#endif
#endif
#ifdef VB_FLOOR_BUILTIN
#define VB_FLOOR(x) __builtin_elementwise_floor(x)
#else
#define VB_FLOOR(x) floor(x)
#endif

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

// VB_KEEP(v): v made in a register here, where the next stage of a shuffle tree reads it (an
// empty asm statement, no instruction). Without it LLVM merges the stages of a transpose into
// per-element inserts and blends that run slower: the classic pair reads' transpose (vb_row.h),
// tricubic's lanes gathered from their pairs (fine octaves 1.12x on Zen 2). x86 with AVX only;
// elsewhere nothing.
#if defined(__AVX__)
#define VB_KEEP(v) __asm__("" : "+x"(v))
#else
#define VB_KEEP(v)
#endif
