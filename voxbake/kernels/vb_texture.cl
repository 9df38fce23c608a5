// vb_texture.cl: texture bakes. -DVB_TEXTURE=<vb_tex_* function> picks the texture; the noise
// options (-DVB_BASIS ...) pick its noise; -DVB_TEXTURE_HEAT adds the temperature and flame
// outputs (fire); -DVB_BANDED (a ramp of bands) has the runs look colours up by band
// (vb_band_colours), and -DVB_GRAY_RAMP (every stop's r = g = b) the rows make one channel of
// the colour and store it as all three. -DVB_TEXTURE_SHADE=<vb_shade_* function> names its shade for the row
// kernels, which bake grids: the noise term on rows of VB_W voxels along z, through the exact
// lattice table (vb_row.h), or, with -DVB_TEXTURE_OFF_LATTICE (planet, whose term is read off
// the lattice), at the row's voxel centres in lanes, or (-DVB_TEXTURE_TERM_2D, water) once per
// (x, y) column; then the row's voxels shaded at their centres, VB_W at once (vb_shade_*_w).
// -DVB_TEXTURE_TERM_W=<vb_term_*_w function> is the term at VB_W float points (point lanes). Layout as vb_bake.cl: out[(x*ny + y)*nz + z], colours interleaved (r, g, b)
// per voxel. Every bake kernel writes the same channels, in this argument order (the host's
// voxbake.fields.textures.Texture.channels): density, Cd, pattern[, temperature, flame]. The
// row kernels take a NULL output for a channel the bake does not make (channels= on the host)
// and skip its shading where it is its own (the colormap, the vector field); density is
// always made. The point kernels write every channel.
#include "vb_fractal.h"
#include "vb_grid.h"
#include "vb_textures.h"
#include "vb_zrows.h"

#ifdef VB_TEXTURE_HEAT
#define VB_HEAT_ARGS , __global float* out_temperature, __global float* out_flame
#define VB_STORE_HEAT(t, at) out_temperature[at] = (t).temperature; out_flame[at] = (t).flame;
#define VB_STORE_HEAT_ROW(t, at, lanes)                                  \
    if (out_temperature) vb_store_row((t).temperature, out_temperature, at, lanes); \
    if (out_flame) vb_store_row((t).flame, out_flame, at, lanes);
#else
#define VB_HEAT_ARGS
#define VB_STORE_HEAT(t, at)
#define VB_STORE_HEAT_ROW(t, at, lanes)
#endif

// `nonfinite` (NULL: not asked) is set to 1 by a work-item that stored a value that is not
// finite, in any channel but the colour (vb_colormap clamps it): the host then looks for the
// voxel (check_finite) instead of reading every channel back for it. The rows' stored values
// times 0 (NaN where a value is inf or NaN) add up in `poison`, and each work-item tests it
// once at its end (VB_RAISE_NONFINITE): a test and a store in each row's shade made the
// kernels 8-18% slower, this 0-6% (wood 6%, water 4%; the host's pass it spares was 10-26% of
// a one-octave texture's bake at 128^3). Work-items race only to write 1.
#define VB_TEXEL_OUTS \
    __global int* nonfinite, __global float* out, __global float* out_colour, __global float* out_pattern VB_HEAT_ARGS
#define VB_SHADE_OUTS \
    vb_fw* poison, __global float* out, __global float* out_colour, __global float* out_pattern VB_HEAT_ARGS
#ifdef VB_TEXTURE_HEAT
#define VB_SHADE_ARGS &poison, out, out_colour, out_pattern, out_temperature, out_flame
#define VB_HEAT_POISON(t)                                   \
    if (out_temperature) VB_ADD_POISON((t).temperature); \
    if (out_flame) VB_ADD_POISON((t).flame);
#else
#define VB_SHADE_ARGS &poison, out, out_colour, out_pattern
#define VB_HEAT_POISON(t)
#endif
// A row's value v times 0 added to *poison, every lane: the lanes past a block's end, which
// are not stored, hold values of points just outside it, finite wherever the field is, and at
// worst send the host to look for a voxel it does not find (masking them cost 1-2%).
#define VB_ADD_POISON(v) *poison = fma((v), 0.0f, *poison)
#define VB_RAISE_NONFINITE \
    if (nonfinite && any(poison != poison)) *nonfinite = 1;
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

// A banded ramp (1 <= bands <= VB_W) as one colour a band, lane b band b's, made once for a
// work-item's run of rows: vb_colormap quantizes a position to its band's middle before its
// hinges, so band b's colour is the hinges' at (b + 1/2) (1/bands), the same bits, and a
// voxel's colour is three register permutes of its band instead of every segment's hinge.
// `on` is 0 for any other ramp, and where one colour a row is no cheaper (a work-item's
// single row).
typedef struct {
    vb_pw colour;
    int on;
} vb_bands;
VB_INLINE vb_bands vb_band_colours(__global const float4* stops, int count, int bands) {
    vb_bands b = {{0.0f, 0.0f, 0.0f}, bands > 0 && bands <= VB_W};
    if (b.on) b.colour = vb_colormap_w(stops, count, (vb_convert_fw(VB_LANE_IDS) + 0.5f) * (1.0f / (float)bands), 0);
    return b;
}
#define VB_NO_BANDS ((vb_bands){{0.0f, 0.0f, 0.0f}, 0})
// Only programs of a banded ramp (-DVB_BANDED) hold the colours: in the others' runs the three
// vectors, kept through the rows though never read, cost spotted and swiss cheese 3-5%.
#ifdef VB_BANDED
#define VB_BAND_COLOURS(stops, count, bands) vb_band_colours(stops, count, bands)
#else
#define VB_BAND_COLOURS(stops, count, bands) VB_NO_BANDS
#endif
// vb_colormap_w through the band colours where every lane's band lies in the ramp's (a NaN,
// or a position outside [0, 1), takes the hinges, which hold the end colours).
VB_INLINE vb_pw vb_colormap_row(__global const float4* stops, int count, vb_fw t, int bands, const vb_bands* table) {
    if (table->on) {
        vb_fw k = VB_FLOOR(t * (float)bands);  // vb_colormap's band index
        if (all((k >= 0.0f) & (k < (float)bands))) {
            vb_iw i = vb_convert_iw(k);
            vb_pw c = {vb_permute_float(table->colour.x, i), vb_permute_float(table->colour.y, i),
                       vb_permute_float(table->colour.z, i)};
            return c;
        }
    }
    return vb_colormap_w(stops, count, t, bands);
}

// A row's voxels shaded at their centres, VB_W at once, from the row's noise term: the first
// `lanes` of them stored from `at` on; `banded` the ramp's band colours (vb_band_colours) or
// VB_NO_BANDS.
VB_INLINE void vb_shade_row(vb_pw centres, vb_fw term, int lanes, size_t at, VB_SHADE_OUTS,
                            __global const float* texture_params, __global const float4* stops, int stop_count,
                            int bands, const vb_bands* banded) {
    vb_texel_w t = VB_CAT(VB_TEXTURE_SHADE, _w)(centres, term, texture_params);
    VB_ADD_POISON(t.density);  // NaN where a stored value is inf or NaN
    if (out_pattern) VB_ADD_POISON(t.pattern);
    VB_HEAT_POISON(t)
    vb_store_row(t.density, out, at, lanes);
    if (out_pattern) vb_store_row(t.pattern, out_pattern, at, lanes);
    if (out_colour) {  // the ramp is most of a one-octave texture's shade
        vb_pw c = vb_colormap_row(stops, stop_count, t.coord, bands, banded);
#ifdef VB_GRAY_RAMP
        vb_store_row3_same(c.x, out_colour, at, lanes);  // r, g and b are the same sums
#else
        vb_store_row3(c.x, c.y, c.z, out_colour, at, lanes);
#endif
    }
    VB_STORE_HEAT_ROW(t, at, lanes)
}

// The noise term of a row: on the lattice rows, or (planet) at its voxel centres.
#ifdef VB_TEXTURE_OFF_LATTICE
#define VB_TERM_ROW(p, centres, P, T, tp) VB_TEXTURE_TERM_W(centres, P, T, tp)
#else
#define VB_TERM_ROW(p, centres, P, T, tp) vb_noise_row(p, P, T)
#endif

// Dense rows: work-item (z / VB_W, y, x); `params` and `lattice` are those of the texture's
// noise term (TextureSpec.term_noise), which for fire and water differ from its noise's
// (planet: its noise, no lattice).
__kernel void vb_bake_texture_rows(VB_TEXEL_OUTS, VB_TEXTURE_ROW_PARAMS, int4 index_min, int4 dims) {
    vb_fw poison = 0.0f;
    vb_bands no_bands = VB_NO_BANDS;
    size_t at;
    int lanes;
    vb_row p = vb_dense_row(index_min, dims, lattice, &at, &lanes);
    vb_noise_params P = *params;
    vb_pw centres = vb_row_centers(p, origin, voxel_size);
    vb_shade_row(centres, VB_TERM_ROW(p, centres, &P, tables, texture_params), lanes, at, VB_SHADE_ARGS,
                 texture_params, stops, stop_count, bands, &no_bands);
    VB_RAISE_NONFINITE
}

#if VB_W == 8 && !defined(VB_PERIODIC) && !defined(VB_WARP) && !defined(VB_TEXTURE_OFF_LATTICE) && \
    VB_CAT(VB_RUNS_, VB_BASIS) && VB_SHARE_CELLS
#include "vb_run.h"
// Dense rows of a texture whose term is Perlin or tricubic noise (or fBm) on the lattice, in runs
// of VB_RUN_ROWS rows (vb_run.h, as vb_bake_dense_runs): the term of the run's rows at once, then
// each row shaded as vb_bake_texture_rows shades it; the same texels (launch: vb_dense_run).
__kernel void vb_bake_texture_runs(VB_TEXEL_OUTS, VB_TEXTURE_ROW_PARAMS, int4 index_min, int4 dims) {
    vb_fw poison = 0.0f;
    vb_bands banded = VB_BAND_COLOURS(stops, stop_count, bands);
    size_t at;
    int rows, z;
    vb_noise_params P;
    vb_fw term[VB_RUN_ROWS];
    int4 first = vb_run_noise(index_min, dims, params, tables, lattice, &at, &rows, &z, &P, term);
    for (int r = 0; r < rows; ++r) {
        vb_row p = {first.x, first.y, first.z + r * VB_W, lattice};
        vb_shade_row(vb_row_centers(p, origin, voxel_size), P.amplitude * term[r], vb_run_lanes(dims, z, r),
                     at + r * VB_W, VB_SHADE_ARGS, texture_params, stops, stop_count, bands, &banded);
    }
    VB_RAISE_NONFINITE
}

// Brick rows of such a texture on runs (launch: vb_brick_run, as vb_bake_brick_runs): the texels
// of vb_bake_texture_brick_rows.
__kernel void vb_bake_texture_brick_runs(VB_TEXEL_OUTS, __global const int4* brick_origins, __global const int2* runs,
                                         VB_TEXTURE_ROW_PARAMS) {
    vb_fw poison = 0.0f;
    vb_bands banded = VB_BAND_COLOURS(stops, stop_count, bands);
    int2 xy;
    int row_z[VB_RUN_ROWS];
    vb_noise_params P;
    vb_fw term[VB_RUN_ROWS];
    int2 run = vb_brick_run_noise(brick_origins, runs, params, tables, lattice, &xy, row_z, &P, term);
    for (int r = 0; r < run.y; ++r) {
        vb_row p = {xy.x, xy.y, row_z[r], lattice};
        vb_shade_row(vb_row_centers(p, origin, voxel_size), P.amplitude * term[r], 8, vb_brick_run_at(run, r),
                     VB_SHADE_ARGS, texture_params, stops, stop_count, bands, &banded);
    }
    VB_RAISE_NONFINITE
}
#endif

#ifdef VB_TEXTURE_VECTOR_SHADE
// Textures whose vector field is shaded from the term's gradient: one value-and-gradient row
// (vb_noise_row_d, whose value is vb_noise_row's bit for bit) gives the texels and the vector
// field both; dense rows (as vb_bake_texture_rows), their runs where the term's gradient runs
// (vb_bake_texture_runs_vector) and brick rows (as vb_bake_texture_brick_rows).
VB_INLINE void vb_shade_vector_row(vb_row_dual f, __global float* out, vb_fw* poison, __global const float* tp,
                                   size_t at, int lanes) {
    if (!out) return;  // a bake without the vector field (the host takes the value rows where it can)
    vb_pw g = {f.x, f.y, f.z};
    vb_pw v = VB_CAT(VB_TEXTURE_VECTOR_SHADE, _w)(f.v, g, tp);
    VB_ADD_POISON(v.x);
    VB_ADD_POISON(v.y);
    VB_ADD_POISON(v.z);
    vb_store_row3(v.x, v.y, v.z, out, at, lanes);
}

__kernel void vb_bake_texture_rows_vector(VB_TEXEL_OUTS, __global float* out_vector, VB_TEXTURE_ROW_PARAMS,
                                          int4 index_min, int4 dims) {
    vb_fw poison = 0.0f;
    vb_bands no_bands = VB_NO_BANDS;
    size_t at;
    int lanes;
    vb_row p = vb_dense_row(index_min, dims, lattice, &at, &lanes);
    vb_noise_params P = *params;
    vb_row_dual f = vb_noise_row_d(p, &P, tables);
    vb_shade_row(vb_row_centers(p, origin, voxel_size), f.v, lanes, at, VB_SHADE_ARGS, texture_params, stops,
                 stop_count, bands, &no_bands);
    vb_shade_vector_row(f, out_vector, &poison, texture_params, at, lanes);
    VB_RAISE_NONFINITE
}

#if VB_W == 8 && !defined(VB_PERIODIC) && !defined(VB_WARP) && !defined(VB_TEXTURE_OFF_LATTICE) && \
    !defined(VB_TEXTURE_TERM_2D) && VB_CAT(VB_RUNS_D_, VB_BASIS) && VB_SHARE_CELLS
#include "vb_run.h"
// The same on runs of VB_RUN_ROWS rows (vb_run.h, as vb_bake_dense_runs_d): the term's value and
// gradient for the run's rows at once, then each row's texels and vector field as
// vb_bake_texture_rows_vector makes them; the same values (launch: vb_dense_run).
__kernel void vb_bake_texture_runs_vector(VB_TEXEL_OUTS, __global float* out_vector, VB_TEXTURE_ROW_PARAMS,
                                          int4 index_min, int4 dims) {
    vb_fw poison = 0.0f;
    vb_bands banded = VB_BAND_COLOURS(stops, stop_count, bands);
    size_t at;
    int rows, z;
    vb_noise_params P;
    vb_row_dual f[VB_RUN_ROWS];
    int4 first = vb_run_noise_d(index_min, dims, params, tables, lattice, &at, &rows, &z, &P, f);
    for (int r = 0; r < rows; ++r) {
        vb_row p = {first.x, first.y, first.z + r * VB_W, lattice};
        vb_row_dual t = vb_noise_of_sum_d(f[r], &P);  // as vb_noise_row_d
        int lanes = vb_run_lanes(dims, z, r);
        vb_shade_row(vb_row_centers(p, origin, voxel_size), t.v, lanes, at + r * VB_W, VB_SHADE_ARGS, texture_params,
                     stops, stop_count, bands, &banded);
        vb_shade_vector_row(t, out_vector, &poison, texture_params, at + r * VB_W, lanes);
    }
    VB_RAISE_NONFINITE
}
// The bricks of a column on runs (launch: vb_brick_run, as vb_bake_brick_runs_d): the texels and
// vector field of vb_bake_texture_brick_rows_vector.
__kernel void vb_bake_texture_brick_runs_vector(VB_TEXEL_OUTS, __global float* out_vector,
                                                __global const int4* brick_origins, __global const int2* runs,
                                                VB_TEXTURE_ROW_PARAMS) {
    vb_fw poison = 0.0f;
    vb_bands banded = VB_BAND_COLOURS(stops, stop_count, bands);
    int2 xy;
    int row_z[VB_RUN_ROWS];
    vb_noise_params P;
    vb_row_dual f[VB_RUN_ROWS];
    int2 run = vb_brick_run_noise_d(brick_origins, runs, params, tables, lattice, &xy, row_z, &P, f);
    for (int r = 0; r < run.y; ++r) {
        vb_row p = {xy.x, xy.y, row_z[r], lattice};
        vb_row_dual t = vb_noise_of_sum_d(f[r], &P);  // as vb_noise_row_d
        size_t at = vb_brick_run_at(run, r);
        vb_shade_row(vb_row_centers(p, origin, voxel_size), t.v, 8, at, VB_SHADE_ARGS, texture_params, stops,
                     stop_count, bands, &banded);
        vb_shade_vector_row(t, out_vector, &poison, texture_params, at, 8);
    }
    VB_RAISE_NONFINITE
}
#endif

#ifdef VB_TEXTURE_TERM_2D
// Textures whose term does not depend on z (water: a height field over x and y): the term
// and its gradient once per column, (v, dv/dx, dv/dy, dv/dz) at columns[x * ny + y], from lane
// 0 of the column's row at the block's first z (every lane and every z reads the same lattice
// coordinate, so the values are those of each row bit for bit); global size (1, ny, nx).
__kernel void vb_texture_column_terms(__global float4* columns, __global const vb_noise_params* params,
                                      vb_tables_ptr tables, __global const vb_octave_lattice* lattice,
                                      int4 index_min, int4 dims) {
    int y = get_global_id(1), x = get_global_id(2);
    vb_row p = {index_min.x + x, index_min.y + y, index_min.z, lattice};
    vb_noise_params P = *params;
    vb_row_dual f = vb_noise_row_d(p, &P, tables);
    columns[(size_t)x * dims.y + y] = (float4)(f.v.s0, f.x.s0, f.y.s0, f.z.s0);
}

// Dense rows of such a texture (as vb_bake_texture_rows_vector) shaded from their column's term.
__kernel void vb_bake_texture_columns_vector(VB_TEXEL_OUTS, __global float* out_vector,
                                             __global const float4* columns, __global const float* texture_params,
                                             __global const float4* stops, int stop_count, int bands, float4 origin,
                                             float voxel_size, int4 index_min, int4 dims) {
    vb_fw poison = 0.0f;
    vb_bands no_bands = VB_NO_BANDS;
    size_t at;
    int lanes;
    vb_row p = vb_dense_row(index_min, dims, 0, &at, &lanes);
    float4 c = columns[(size_t)(p.x - index_min.x) * dims.y + (p.y - index_min.y)];
    vb_row_dual f = {(vb_fw)(c.x), (vb_fw)(c.y), (vb_fw)(c.z), (vb_fw)(c.w)};
    vb_shade_row(vb_row_centers(p, origin, voxel_size), f.v, lanes, at, VB_SHADE_ARGS, texture_params, stops,
                 stop_count, bands, &no_bands);
    vb_shade_vector_row(f, out_vector, &poison, texture_params, at, lanes);
    VB_RAISE_NONFINITE
}
#endif

#if VB_W == 8
__kernel void vb_bake_texture_brick_rows_vector(VB_TEXEL_OUTS, __global float* out_vector,
                                                __global const int4* brick_origins, VB_TEXTURE_ROW_PARAMS) {
    vb_fw poison = 0.0f;
    vb_bands no_bands = VB_NO_BANDS;
    size_t at;
    vb_row p = vb_brick_row(brick_origins, lattice, &at);
    vb_noise_params P = *params;
    vb_row_dual f = vb_noise_row_d(p, &P, tables);
    vb_shade_row(vb_row_centers(p, origin, voxel_size), f.v, 8, at, VB_SHADE_ARGS, texture_params, stops,
                 stop_count, bands, &no_bands);
    vb_shade_vector_row(f, out_vector, &poison, texture_params, at, 8);
    VB_RAISE_NONFINITE
}
#endif
#endif

#if VB_W == 8
// Brick rows: global size (8, 8, bricks), work-item (y, x, b) the row (x, y) of brick b (8^3
// bricks, origins a multiple of 8); output [brick, x, y, z], out[((b*8 + x)*8 + y)*8 + z]
// (colours interleaved at the same index): the dense rows' values at the same voxels.
__kernel void vb_bake_texture_brick_rows(VB_TEXEL_OUTS, __global const int4* brick_origins, VB_TEXTURE_ROW_PARAMS) {
    vb_fw poison = 0.0f;
    vb_bands no_bands = VB_NO_BANDS;
    size_t at;
    vb_row p = vb_brick_row(brick_origins, lattice, &at);
    vb_noise_params P = *params;
    vb_pw centres = vb_row_centers(p, origin, voxel_size);
    vb_shade_row(centres, VB_TERM_ROW(p, centres, &P, tables, texture_params), 8, at, VB_SHADE_ARGS,
                 texture_params, stops, stop_count, bands, &no_bands);
    VB_RAISE_NONFINITE
}
#endif

#ifdef VB_TEXTURE_VECTOR
// The vector field of textures that have one (normals, stucco's displacement, fire's vel), same layout.
__kernel void vb_bake_texture_vector(__global float* out, __global const vb_noise_params* params,
                                     vb_tables_ptr tables, __global const float* texture_params,
                                     float4 origin, float voxel_size, int4 index_min, int4 dims) {
    int z = get_global_id(0), y = get_global_id(1), x = get_global_id(2);
    if (z >= dims.z) return;  // padding: z padded to whole groups (voxel_launch)
    vb_noise_params P = *params;
    float3 p = vb_voxel_center(index_min + (int4)(x, y, z, 0), origin, voxel_size);
    vstore3(VB_TEXTURE_VECTOR(p, &P, tables, texture_params), ((size_t)x * dims.y + y) * dims.z + z, out);
}

__kernel void vb_texture_vector_points(__global float* out, __global const float* xyz,
                                       __global const vb_noise_params* params, vb_tables_ptr tables,
                                       __global const float* texture_params, int count) {
    int i = vb_point_item();
    if (i >= count) return;
    vb_noise_params P = *params;
    vstore3(VB_TEXTURE_VECTOR(vload3(i, xyz), &P, tables, texture_params), i, out);
}
#endif

// The texels at arbitrary points xyz[3*i .. 3*i+2] (world units), VB_W points per work-item
// (vb_point_lanes), global size ceil(count / VB_W) padded: the term in lanes, the shade as a
// row's.
__kernel void vb_texture_point_lanes(VB_TEXEL_OUTS, __global const float* xyz,
                                     __global const vb_noise_params* params, vb_tables_ptr tables,
                                     __global const float* texture_params, __global const float4* stops,
                                     int stop_count, int bands, int count) {
    vb_fw poison = 0.0f;
    vb_bands no_bands = VB_NO_BANDS;
    int first = vb_point_item() * VB_W, lanes;
    vb_pw p = vb_point_lanes(xyz, first, count, &lanes);
    vb_noise_params P = *params;
    vb_shade_row(p, VB_TEXTURE_TERM_W(p, &P, tables, texture_params), lanes, first, VB_SHADE_ARGS, texture_params,
                 stops, stop_count, bands, &no_bands);
    VB_RAISE_NONFINITE
}

// The same one point per work-item (vb_tex_*): the scalar twin the tests hold the lanes to.
__kernel void vb_texture_points(VB_TEXEL_OUTS, __global const float* xyz,
                                __global const vb_noise_params* params, vb_tables_ptr tables,
                                __global const float* texture_params, __global const float4* stops,
                                int stop_count, int bands, int count) {
    int i = vb_point_item();
    if (i >= count) return;
    vb_noise_params P = *params;
    vb_texel t = VB_TEXTURE(vload3(i, xyz), &P, tables, texture_params);
    VB_STORE_TEXEL(t, i)
}

// Sparse bakes of a vector field (fire's vel): one voxel per work-item of 8^3 bricks (as
// vb_bake.cl), global size (8, 8, 8 * bricks), output [brick, x, y, z] interleaved.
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
