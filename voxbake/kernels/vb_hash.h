// vb_hash.h: lattice hashing shared by every lattice noise.
// Tables come from the host (voxbake/baker/tables.py) so that a seed selects them at run
// time without a rebuild; seed 0 holds Perlin's own 2002 permutation.
#pragma once
#include "vb_inline.h"

// With p[i] = perm[i & 255] (the permutation repeated), the row kernels (vb_row.h) read
// several consecutive entries with one load; fields are ordered by alignment. Mirrored by
// TABLES_DTYPE in voxbake/fields/tables.py (the sizes past 512 are its PAIR_HASHES, PERM_RUN).
typedef struct {
    float8 grad_pair[512];  // (G[p[i]], 0, G[p[i+1]], 0): classic gradients of two hashes
    float4 value4[512];     // (V[p[i]], V[p[i+1]], V[p[i+2]], V[p[i+3]])
    float4 grad[256];       // unit 3-vectors for classic (1985) gradient noise; w unused
    int perm[512];          // p[i]: the permutation of 0..255, doubled
    int pair_hash[528];     // p[i] | p[i+1] << 8
    int pair_grad[528];     // the gradient codes of p[i] and p[i+1] (tables.py GRAD_CODES): c | c' << 16
    int perm_grad[512];     // p[i]'s gradient code
    int quad_hash[512];     // p[i] | p[i+1] << 8 | p[i+2] << 16 | p[i+3] << 24 (the cubic's 4 cells)
    float value[256];       // lattice values in [-1, 1] for value noise
    float value_perm[544];  // V[p[i]]
    float grad_perm[3][544];  // G[p[i]] by component
    int xy_columns[256 * 256];  // [x*256 + y]: p[p[x + dx] + y + dy] in byte dy*2 + dx (vb_lanes_columns)
} vb_tables;

typedef __global const vb_tables* vb_tables_ptr;

// Split a coordinate into lattice cell and fraction: the rounding builtin where there is one
// (VB_FLOOR), else from the truncation (floor() is a library call in PoCL that
// blocks its vectorizer); both exact for |x| < 2^31, where the hosts keep coordinates.
VB_INLINE int vb_floor_int(float x) {
#ifdef VB_FLOOR_BUILTIN
    return (int)VB_FLOOR(x);
#else
    int i = (int)x;
    return i - (x < (float)i);
#endif
}

// Wrap a lattice coordinate into the table: Perlin's "& 255", or first by an integer period
// (periodic builds) so the field repeats every `period` lattice units.
#ifdef VB_PERIODIC
VB_INLINE int vb_wrap(int c, int period) {
    int m = c % period;
    return (m < 0 ? m + period : m) & 255;
}
#else
VB_INLINE int vb_wrap(int c, int period) { return c & 255; }
#endif

// Hashes of the 8 corners of the cell whose lower corner is (x0,y0,z0), already wrapped;
// x1 = wrap(x0 + 1) etc. Written Perlin's way (A = p[X]+Y, AA = p[A]+Z, ...) so it performs
// his 14 lookups. h[(dz*2 + dy)*2 + dx].
VB_INLINE void vb_corner_hashes(vb_tables_ptr T, int x0, int x1, int y0, int y1, int z0, int z1,
                             int h[8]) {
    __global const int* p = T->perm;
    int a0 = p[x0] + y0, a1 = p[x0] + y1, b0 = p[x1] + y0, b1 = p[x1] + y1;
    int aa = p[a0], ab = p[a1], ba = p[b0], bb = p[b1];
    h[0] = p[aa + z0]; h[1] = p[ba + z0]; h[2] = p[ab + z0]; h[3] = p[bb + z0];
    h[4] = p[aa + z1]; h[5] = p[ba + z1]; h[6] = p[ab + z1]; h[7] = p[bb + z1];
}

// Hash of one lattice point (wrapped coordinates): perm[perm[perm[x] + y] + z].
VB_INLINE int vb_hash3(vb_tables_ptr T, int x, int y, int z) {
    __global const int* p = T->perm;
    return p[p[p[x] + y] + z];
}
