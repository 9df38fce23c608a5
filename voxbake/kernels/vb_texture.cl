// vb_texture.cl: texture bakes. -DVB_TEXTURE=<vb_tex_* function> picks the texture; the noise
// options (-DVB_BASIS ...) pick its noise; -DVB_TEXTURE_HEAT adds the temperature and flame
// outputs (fire). -DVB_TEXTURE_SHADE=<vb_shade_* function> (textures whose noise term lies on
// the grid's lattice: all but planet) adds the row kernels: the term on rows of VB_W voxels
// along z through the exact lattice table (vb_row.h), then each voxel shaded at its centre. Layout as vb_bake.cl: out[(x*ny + y)*nz + z], colours interleaved (r, g, b)
// per voxel. Every bake kernel writes the same channels, in this argument order (the host's
// voxbake.fields.textures.Texture.channels): density, Cd, pattern[, temperature, flame].
#include "vb_fractal.h"
#include "vb_colormaps.h"
#include "vb_grid.h"
#include "vb_textures.h"

#ifdef VB_TEXTURE_HEAT
#define VB_HEAT_ARGS , __global float* out_temperature, __global float* out_flame
#define VB_STORE_HEAT(t, at) out_temperature[at] = (t).temperature; out_flame[at] = (t).flame;
#else
#define VB_HEAT_ARGS
#define VB_STORE_HEAT(t, at)
#endif

#define VB_TEXEL_OUTS __global float* out, __global float* out_colour, __global float* out_pattern VB_HEAT_ARGS
#ifdef VB_TEXTURE_HEAT
#define VB_TEXEL_ARGS out, out_colour, out_pattern, out_temperature, out_flame
#else
#define VB_TEXEL_ARGS out, out_colour, out_pattern
#endif
// What every row kernel takes after its outputs (and brick origins): the term's parameters,
// tables and lattice, then the texture's parameters and colormap and the grid's placement.
#define VB_TEXTURE_ROW_PARAMS                                                                    \
    __global const vb_noise_params *params, vb_tables_ptr tables, __global const vb_octave_lattice *lattice, \
    __global const float *texture_params, __global const float4 *stops, int stop_count, int bands,           \
    float4 origin, float voxel_size
#define VB_STORE_TEXEL(t, at)                                                  \
    out[at] = (t).density;                                                     \
    out_pattern[at] = (t).pattern;                                             \
    vstore3(vb_colormap(stops, stop_count, (t).coord, bands), at, out_colour); \
    VB_STORE_HEAT(t, at)

__kernel void vb_bake_texture(VB_TEXEL_OUTS,
                              __global const vb_noise_params* params, vb_tables_ptr tables,
                              __global const float* texture_params, __global const float4* stops,
                              int stop_count, int bands, float4 origin, float voxel_size,
                              int4 index_min, int4 dims) {
    int z = get_global_id(0), y = get_global_id(1), x = get_global_id(2);
    vb_noise_params P = *params;
    float3 p = vb_voxel_center(index_min + (int4)(x, y, z, 0), origin, voxel_size);
    vb_texel t = VB_TEXTURE(p, &P, tables, texture_params);
    size_t at = ((size_t)x * dims.y + y) * dims.z + z;
    VB_STORE_TEXEL(t, at)
}

#ifdef VB_TEXTURE_SHADE
// Each voxel of a row shaded at its centre from the row's noise term, into the texel outputs.
VB_INLINE void vb_shade_row(vb_row p, vb_fw term_row, int lanes, size_t at, VB_TEXEL_OUTS,
                            __global const float* texture_params, __global const float4* stops, int stop_count,
                            int bands, float4 origin, float voxel_size) {
    float term[VB_W];
    vb_store_w(term_row, 0, term);
    for (int l = 0; l < lanes; ++l) {
        float3 c = vb_voxel_center((int4)(p.x, p.y, p.z + l, 0), origin, voxel_size);
        vb_texel t = VB_TEXTURE_SHADE(c, term[l], texture_params);
        VB_STORE_TEXEL(t, at + l)
    }
}

// Dense rows: work-item (z / VB_W, y, x); `params` and `lattice` are those of the texture's
// noise term (TextureSpec.term_noise), which for fire and water differ from its noise's.
__kernel void vb_bake_texture_rows(VB_TEXEL_OUTS, VB_TEXTURE_ROW_PARAMS, int4 index_min, int4 dims) {
    size_t at;
    int lanes;
    vb_row p = vb_dense_row(index_min, dims, lattice, &at, &lanes);
    vb_noise_params P = *params;
    vb_shade_row(p, vb_noise_row(p, &P, tables), lanes, at, VB_TEXEL_ARGS, texture_params, stops, stop_count,
                 bands, origin, voxel_size);
}

#ifdef VB_TEXTURE_VECTOR_SHADE
// Textures whose vector field is shaded from the term's gradient: one value-and-gradient row
// (vb_noise_row_d, whose value is vb_noise_row's bit for bit) gives the texels and the vector
// field both; dense rows (as vb_bake_texture_rows) and brick rows (as vb_bake_texture_brick_rows).
VB_INLINE void vb_store_vector_row(vb_row_dual f, __global float* out, __global const float* tp, size_t at,
                                   int lanes) {
    float v[VB_W], x[VB_W], y[VB_W], z[VB_W];
    vb_store_w(f.v, 0, v); vb_store_w(f.x, 0, x); vb_store_w(f.y, 0, y); vb_store_w(f.z, 0, z);
    for (int l = 0; l < lanes; ++l)
        vstore3(VB_TEXTURE_VECTOR_SHADE((float4)(v[l], x[l], y[l], z[l]), tp), at + l, out);
}

__kernel void vb_bake_texture_rows_vector(VB_TEXEL_OUTS, __global float* out_vector, VB_TEXTURE_ROW_PARAMS,
                                          int4 index_min, int4 dims) {
    size_t at;
    int lanes;
    vb_row p = vb_dense_row(index_min, dims, lattice, &at, &lanes);
    vb_noise_params P = *params;
    vb_row_dual f = vb_noise_row_d(p, &P, tables);
    vb_shade_row(p, f.v, lanes, at, VB_TEXEL_ARGS, texture_params, stops, stop_count, bands, origin, voxel_size);
    vb_store_vector_row(f, out_vector, texture_params, at, lanes);
}

#if VB_W == 8
__kernel void vb_bake_texture_brick_rows_vector(VB_TEXEL_OUTS, __global float* out_vector,
                                                __global const int4* brick_origins, VB_TEXTURE_ROW_PARAMS) {
    size_t at;
    vb_row p = vb_brick_row(brick_origins, lattice, &at);
    vb_noise_params P = *params;
    vb_row_dual f = vb_noise_row_d(p, &P, tables);
    vb_shade_row(p, f.v, 8, at, VB_TEXEL_ARGS, texture_params, stops, stop_count, bands, origin, voxel_size);
    vb_store_vector_row(f, out_vector, texture_params, at, 8);
}
#endif
#endif

#if VB_W == 8
// Brick rows: global size (8, 8, bricks), work-item (y, x, b) the row (x, y) of brick b; output
// [brick, x, y, z] as vb_bake_texture_bricks, same values as the dense rows.
__kernel void vb_bake_texture_brick_rows(VB_TEXEL_OUTS, __global const int4* brick_origins, VB_TEXTURE_ROW_PARAMS) {
    size_t at;
    vb_row p = vb_brick_row(brick_origins, lattice, &at);
    vb_noise_params P = *params;
    vb_shade_row(p, vb_noise_row(p, &P, tables), 8, at, VB_TEXEL_ARGS, texture_params, stops, stop_count, bands,
                 origin, voxel_size);
}
#endif
#endif

#ifdef VB_TEXTURE_VECTOR
// The vector field of textures that have one (normals, stucco's displacement, fire's vel), same layout.
__kernel void vb_bake_texture_vector(__global float* out, __global const vb_noise_params* params,
                                     vb_tables_ptr tables, __global const float* texture_params,
                                     float4 origin, float voxel_size, int4 index_min, int4 dims) {
    int z = get_global_id(0), y = get_global_id(1), x = get_global_id(2);
    vb_noise_params P = *params;
    float3 p = vb_voxel_center(index_min + (int4)(x, y, z, 0), origin, voxel_size);
    vstore3(VB_TEXTURE_VECTOR(p, &P, tables, texture_params), ((size_t)x * dims.y + y) * dims.z + z, out);
}

__kernel void vb_texture_vector_points(__global float* out, __global const float* xyz,
                                       __global const vb_noise_params* params, vb_tables_ptr tables,
                                       __global const float* texture_params, int count) {
    int i = get_global_id(0);
    if (i >= count) return;
    vb_noise_params P = *params;
    vstore3(VB_TEXTURE_VECTOR(vload3(i, xyz), &P, tables, texture_params), i, out);
}
#endif

// The same at arbitrary points xyz[3*i .. 3*i+2] (world units).
__kernel void vb_texture_points(VB_TEXEL_OUTS, __global const float* xyz,
                                __global const vb_noise_params* params, vb_tables_ptr tables,
                                __global const float* texture_params, __global const float4* stops,
                                int stop_count, int bands, int count) {
    int i = get_global_id(0);
    if (i >= count) return;
    vb_noise_params P = *params;
    vb_texel t = VB_TEXTURE(vload3(i, xyz), &P, tables, texture_params);
    VB_STORE_TEXEL(t, i)
}

// Sparse bakes: 8^3 bricks (origins a multiple of 8, as in vb_bake.cl), one voxel per
// work-item, global size (8, 8, 8 * bricks). Output [brick, x, y, z]: value
// out[((b*8 + x)*8 + y)*8 + z], colour interleaved at the same index; same voxels as the dense
// texture kernel at the same indices.
__kernel void vb_bake_texture_bricks(VB_TEXEL_OUTS, __global const int4* brick_origins,
                                     __global const vb_noise_params* params, vb_tables_ptr tables,
                                     __global const float* texture_params, __global const float4* stops,
                                     int stop_count, int bands, float4 origin, float voxel_size) {
    vb_noise_params P = *params;
    size_t at;
    float3 p = vb_voxel_center(vb_brick_voxel(brick_origins, &at), origin, voxel_size);
    vb_texel t = VB_TEXTURE(p, &P, tables, texture_params);
    VB_STORE_TEXEL(t, at)
}

#ifdef VB_TEXTURE_VECTOR
__kernel void vb_bake_texture_vector_bricks(__global float* out, __global const int4* brick_origins,
                                            __global const vb_noise_params* params, vb_tables_ptr tables,
                                            __global const float* texture_params, float4 origin,
                                            float voxel_size) {
    vb_noise_params P = *params;
    size_t at;
    float3 p = vb_voxel_center(vb_brick_voxel(brick_origins, &at), origin, voxel_size);
    vstore3(VB_TEXTURE_VECTOR(p, &P, tables, texture_params), at, out);
}
#endif
