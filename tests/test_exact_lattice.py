"""Grid bakes locate voxels in the lattice exactly (NoiseSpec.lattice_table, vb_octave_lattice):
rows, per-voxel kernels, bricks and slabs agree bit for bit for every basis, fractal sum and
period; the values are the float64 reference's at the float64 voxel centres; a non-zero seed
gives the same field on every machine (golden values).

Regenerate the golden file (from the float64 reference, tests/noise_reference.py) with:
    PYTHONPATH=. python tests/test_exact_lattice.py --write tests/golden/seeded.npz
"""

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))

import noise_reference as ref  # noqa: E402
from conftest import BASIS_SUM_PAIRS, NOISES  # noqa: E402
from kernel_twins import voxel_kernel  # noqa: E402
from voxbake import Grid, NoiseSpec, TextureSpec, bake_dense, evaluate_points  # noqa: E402
from voxbake.bake.bricks import BrickSet, all_bricks  # noqa: E402
from voxbake.bake.dense import RUN_ROWS, bake_texture, takes_runs  # noqa: E402
from voxbake.bake.sparse import bake_sparse, bake_streamed, brick_runs  # noqa: E402
from voxbake.opencl.runtime import get_runtime  # noqa: E402

GOLDEN = Path(__file__).parent / "golden" / "seeded.npz"
GOLDEN_GRID = Grid.from_bounds((-1.25, 0.5, 3.0), (0.75, 1.5, 3.5), resolution=10)  # 10 x 5 x 3
GOLDEN_SEED = 12345
GOLDEN_CASES = {f"{n}_{f}": dict(noise=n, fractal=f, octaves=3.5, frequency=(2.0, 3.0, 1.5), phase=(0.25, -1.0, 7.0),
                                 seed=GOLDEN_SEED)
                for n, f in BASIS_SUM_PAIRS if f in ("none", "fbm", "ridged_multifractal")}


def _centres(grid: Grid) -> np.ndarray:
    """float64 voxel centres origin + index * voxel size, (N, 3) in [x, y, z] C order."""
    idx = np.stack(np.meshgrid(*[np.arange(n) for n in grid.dims], indexing="ij"), -1).reshape(-1, 3)
    return np.array(grid.origin) + idx * grid.voxel_size


def _reference(grid: Grid, **kw) -> np.ndarray:
    kw = dict(kw)
    return ref.noise(_centres(grid), fractal_name=kw.pop("fractal"), **kw).reshape(grid.dims)


def golden() -> dict:
    return {name: _reference(GOLDEN_GRID, **kw) for name, kw in GOLDEN_CASES.items()}


def _tree(tree, grid):
    out = np.zeros(grid.dims, np.float32)
    tree.copyToArray(out, ijk=(0, 0, 0))
    return out


# every pair plain, every basis and the sums with a mask (hybrid) periodic; the gradient rows
# below share these builds and this grid (each kernel compiles once per program and group shape)
GRID_CASES = ([(n, f, None) for n, f in BASIS_SUM_PAIRS]
              + [(n, f, (3, 2, 5)) for n, f in BASIS_SUM_PAIRS if f == "fbm" or f == "hybrid_multifractal"])
GRID = Grid.from_bounds((-1.3, 0.2, -2.0), (1.0, 1.0, 1.7), voxel_size=0.1)  # 23 x 8 x 37


@pytest.mark.parametrize("noise, fractal, period", GRID_CASES, ids=str)
def test_rows_voxels_bricks_and_slabs_agree_bit_for_bit(noise, fractal, period):
    """A grid with partial edge bricks and rows (37 voxels along z), several brick batches and
    slabs, all equal to the per-voxel kernel, which locates each voxel in the same exact lattice
    table; the values are the float64 reference's, and float world points (evaluate_points,
    which round the voxel centre and frequency * p + phase in float32) agree within 1e-5."""
    grid = GRID
    assert grid.dims[2] % 16 != 0
    kw = dict(noise=noise, fractal=fractal, octaves=3.5, frequency=(2.0, 1.5, 3.0), phase=(0.3, 0.1, -0.2),
              seed=9, period=period, offset=0.7, gain=1.7)
    spec = NoiseSpec(**kw)
    rows = bake_dense(spec, grid).values
    assert rows.tobytes() == voxel_kernel(spec, grid).tobytes()
    assert rows.tobytes() == _tree(bake_sparse(spec, all_bricks(grid), batch_bricks=7).tree, grid).tobytes()
    assert rows.tobytes() == _tree(bake_streamed(spec, grid, slab_voxels=3000, quiet=True).tree, grid).tobytes()
    want = _reference(grid, **kw)
    assert np.abs(rows - want).max() < 1e-5 * max(1.0, np.abs(want).max())  # float32 sums of 4 octaves
    points = evaluate_points(grid.world_points().reshape(-1, 3), spec).reshape(grid.dims)
    assert np.abs(rows - points).max() < 1e-5 * max(1.0, np.abs(points).max())


@pytest.mark.parametrize("noise", NOISES)
@pytest.mark.parametrize("cells_per_voxel", [1 / 8, 0.3, 0.999, 1.0, 1.013, 1.1, 2.5])
def test_rows_over_shared_and_separate_cells_equal_voxels(noise, cells_per_voxel):
    """Rows whose lanes fall in at most VB_W consecutive z cells read the tables once per row
    and permute (vb_row.h); the others read per lane. Either way the per-voxel kernel's value,
    also at the boundary (about one cell per voxel), in the device's rows and the 8-wide brick rows."""
    grid = Grid.from_bounds((0.37, -0.2, -1.61), (0.57, 0.1, 1.3), voxel_size=0.01)  # 20 x 30 x 291
    spec = NoiseSpec(noise=noise, fractal="fbm", octaves=2, frequency=(3.0, 5.0, cells_per_voxel / 0.01),
                     phase=(0.1, 0.2, 0.35), seed=4)
    voxels = voxel_kernel(spec, grid)  # one voxel per work-item, no rows
    assert bake_dense(spec, grid).values.tobytes() == voxels.tobytes()
    assert _tree(bake_sparse(spec, all_bricks(grid), batch_bricks=5).tree, grid).tobytes() == voxels.tobytes()


def test_gradient_codes_name_each_hashs_terms():
    """Perlin 2002's rows take a corner's gradient terms from its gradient code
    (tables.GRAD_CODES, 16 bits), not its hash: bits 0-2 index its x-y term and x and y
    components among 8, bits 7-15 are its z component's float32 bits 23-31. Each code's terms
    are grad()'s for every hash of that code (Perlin's reference), and pair_grad packs the
    codes of p[i] and p[i+1] (bits 16-31) as pair_hash the hashes."""
    from voxbake.fields.tables import GRAD_CODES, device_tables
    rng = np.random.default_rng(3)
    x, y, z = rng.uniform(-1, 1, (3, 64))
    xy_terms = [x + y, -x + y, x - y, -x - y, x, -x, y, -y]  # vb_improved_xy_table's order
    x_parts, y_parts = [1, -1, 1, -1, 1, -1, 0, 0], [1, 1, -1, -1, 0, 0, 1, -1]  # VB_GRAD_X8, VB_GRAD_Y8
    for h in range(16):
        code = int(GRAD_CODES[h])
        assert code < 1 << 16 and code & 0x78 == 0
        z_part = float(np.array([(code << 16) & 0xFF800000], np.uint32).view(np.float32)[0])  # as the kernels
        want = ref._grad(np.full(64, h), x, y, z)
        assert z_part in (0.0, 1.0, -1.0)
        assert np.allclose(xy_terms[code & 7] + z_part * z, want, rtol=0, atol=1e-15)
        assert np.allclose(x_parts[code & 7] * x + y_parts[code & 7] * y + z_part * z, want, rtol=0, atol=1e-15)
    t = device_tables(7)
    codes = GRAD_CODES[t["perm"] & 15]
    pairs = t["pair_grad"].view(np.uint32)
    i = np.arange(len(pairs))
    assert ((pairs & 0xFFFF) == codes[i & 511]).all() and ((pairs >> 16) == codes[(i + 1) & 511]).all()
    assert (t["perm_grad"] == codes).all()


@pytest.mark.parametrize("period", [None, (8, 8, 8)])
@pytest.mark.parametrize("phase", [(0.5, 0.5, 0.5), (0.5, 0.3, 0.5), (0.2, 0.5, 0.35)])
def test_perlin_rows_on_lattice_planes_keep_the_voxel_kernels_zeros(phase, period):
    """Voxels on lattice planes (fractions exactly 0, where a corner's x-y term is +-0 + 0): the
    rows' terms by gradient code give the voxel kernel's values (from the hashes) bit for bit,
    on value and gradient rows, in windows and per lane, periodic or not; on every lattice point
    the noise is 0."""
    grid = Grid.from_bounds((0.0, 0.0, 0.0), (2.0, 1.0, 4.0), voxel_size=0.25)  # 8 x 4 x 16
    for frequency in ((4.0, 4.0, 4.0), (4.0, 4.0, 12.0)):  # cells wider and narrower than a voxel along z
        spec = NoiseSpec(fractal="fbm", octaves=2, frequency=frequency, phase=phase, period=period, seed=5)
        rows = bake_dense(spec, grid)
        value, gradient = voxel_kernel(spec, grid, gradient=True)
        assert rows.values.tobytes() == voxel_kernel(spec, grid).tobytes()
        with_gradient = bake_dense(spec, grid, gradient=True)
        assert with_gradient.values.tobytes() == value.tobytes()
        assert with_gradient.gradient.tobytes() == gradient.tobytes()
        if phase == (0.5, 0.5, 0.5):
            assert not rows.values.any() and np.abs(gradient).max() > 0.5
        else:
            assert np.abs(rows.values).max() > 0.05


@pytest.mark.parametrize("noise, fractal", [(n, f) for n, f in BASIS_SUM_PAIRS if n != "value_linear"]
                         + [("value_cubic", "hybrid_multifractal")])
@pytest.mark.parametrize("cells_per_voxel", [0.05, 0.5, 0.51, 0.857, 0.86, 16.03125])
def test_runs_of_rows_equal_voxels(noise, fractal, cells_per_voxel):
    """Perlin noise (2002, 1985), tricubic value noise and their sums bake on runs of 8 rows (vb_run.h)
    where rows share cells: each lattice plane's blend (tricubic: the 4 slices of 8 cells) once
    per window, read by the run's voxels, the sum taken octave by octave for all the rows. Bit
    for bit the voxel kernel's value (tricubic and Perlin 2002: and its gradient, on gradient runs) over windows
    that cross the tables' repeat (z cells from 250 on), in a run cut short by the block's end
    (291 voxels along z), at the windows' limits and just past them (half a cell per voxel for
    tricubic, 6/7 for Perlin's planes), in
    the finer octaves (rows; past 8/7 of a cell per voxel Perlin's read lane by lane, also where
    the lanes' cells wrap the tables' 256 into 8: octave 4 at 256.5 cells a voxel), for every
    sum (hybrid's masks too); and so do the bricks of a
    column on runs (vb_bake_brick_runs, the gradients too), gaps between them included."""
    grid = Grid.from_bounds((0.37, -0.2, -1.61), (0.45, -0.15, 1.3), voxel_size=0.01)  # 8 x 5 x 291
    spec = NoiseSpec(noise=noise, fractal=fractal, octaves=4.5, frequency=(3.0, 5.0, cells_per_voxel / 0.01),
                     phase=(0.1, 0.2, 250.35), seed=4, offset=0.7, gain=1.7)
    assert takes_runs(spec, 8)
    assert grid.dims[2] % (8 * RUN_ROWS) != 0
    voxels = voxel_kernel(spec, grid)
    assert bake_dense(spec, grid).values.tobytes() == voxels.tobytes()
    # sparse: the column's 37 bricks less every third, in batches of 11, make runs of bricks with
    # gaps between them (a new window after each gap) and runs cut by the batches
    bricks = all_bricks(grid)
    bricks = BrickSet(grid, bricks.origins[np.arange(bricks.count) % 3 != 1], "gaps")
    baked = _tree(bake_sparse(spec, bricks, batch_bricks=11).tree, grid)
    inside = np.zeros(grid.dims, bool)
    for x, y, z in bricks.origins:
        inside[x:x + 8, y:y + 8, z:z + 8] = True
    assert baked[inside].tobytes() == voxels[inside].tobytes() and not baked[~inside].any()
    if noise in ("value_cubic", "perlin"):
        baked, (values, gradient) = bake_dense(spec, grid, gradient=True), voxel_kernel(spec, grid, gradient=True)
        assert baked.values.tobytes() == values.tobytes() and baked.gradient.tobytes() == gradient.tobytes()
        trees = bake_sparse(spec, bricks, batch_bricks=11, gradient=True).trees
        from_bricks = np.zeros(grid.dims + (3,), np.float32)
        trees.grids["gradient"].copyToArray(from_bricks, ijk=(0, 0, 0))
        assert _tree(trees.grids["density"], grid)[inside].tobytes() == values[inside].tobytes()
        assert from_bricks[inside].tobytes() == gradient[inside].tobytes()


def test_brick_runs_split_columns_into_runs_of_at_most_eight():
    """brick_runs groups consecutive bricks sharing x and y, gaps along z included, into runs of
    at most RUN_ROWS, each brick in exactly one run, none across columns."""
    column = [(0, 8, 8 * k) for k in (0, 1, 2, 5, 6, 7, 8, 9, 10, 11, 12)]  # 11 bricks, a gap after 2
    origins = np.array([(0, 0, 0)] + column + [(8, 8, 16), (8, 8, 24)], np.int32)
    runs = brick_runs(origins)
    assert runs.tolist() == [[0, 1], [1, 8], [9, 3], [12, 2]]
    assert brick_runs(origins, 3).tolist() == [[0, 1], [1, 3], [4, 3], [7, 3], [10, 2], [12, 2]]
    assert brick_runs(np.zeros((0, 3), np.int32)).shape == (0, 2)


@pytest.mark.parametrize("noise, fractal, period", GRID_CASES, ids=str)
def test_gradient_rows_equal_the_voxel_kernel_bit_for_bit(noise, fractal, period):
    """Gradient bakes run on rows (vb_row_dual, mode 5 of vb_fractal.h): dense rows and brick
    rows give the voxel kernel's value and gradient, every bit, over cells wider and narrower
    than a voxel (5.5 octaves from 3 cells per unit, voxels of 0.1: 0.3 to 9.6 cells a voxel)."""
    grid = GRID
    spec = NoiseSpec(noise=noise, fractal=fractal, octaves=5.5, frequency=(2.0, 1.5, 3.0), phase=(0.3, 0.1, -0.2),
                     seed=9, period=period, offset=0.7, gain=1.7, amplitude=0.8)
    value, gradient = voxel_kernel(spec, grid, gradient=True)
    rows = bake_dense(spec, grid, gradient=True)
    assert rows.values.tobytes() == value.tobytes()
    assert rows.gradient.tobytes() == gradient.tobytes()
    assert rows.values.tobytes() == bake_dense(spec, grid).values.tobytes()  # and the value rows
    sparse = bake_sparse(spec, all_bricks(grid), batch_bricks=5, gradient=True)
    assert _tree(sparse.tree, grid).tobytes() == value.tobytes()
    from_bricks = np.zeros(grid.dims + (3,), np.float32)
    sparse.trees.grids["gradient"].copyToArray(from_bricks, ijk=(0, 0, 0))
    assert from_bricks.tobytes() == gradient.tobytes()
    assert np.abs(gradient).max() > 0.5  # a gradient, not zeros


@pytest.mark.parametrize("noise", NOISES)
def test_single_octave_is_the_float64_reference_within_1e_6(noise):
    grid = Grid.from_bounds((-300.0, 1000.0, -20000.0), (-299.0, 1001.0, -19999.0), resolution=12)
    spec = NoiseSpec(noise=noise, frequency=1.7, phase=(0.1, 0.2, 0.3), seed=3)
    want = _reference(grid, noise=noise, fractal="none", frequency=(1.7,) * 3, phase=(0.1, 0.2, 0.3), seed=3)
    assert np.abs(bake_dense(spec, grid).values - want).max() < 1e-6 * ref_scale(noise)


def ref_scale(noise: str) -> float:
    return 2.0 if noise == "value_cubic" else 1.0  # value_cubic's range is up to 1.95


def test_periodic_fields_still_tile_exactly():
    """Shifting the grid by one base period (in world units) changes no bit."""
    spec = NoiseSpec(fractal="fbm", octaves=4, frequency=2.0, period=(4, 4, 4), seed=6)
    a = Grid.from_bounds((0.0, 0.0, 0.0), (1.0, 1.0, 1.0), resolution=16)
    b = Grid.from_bounds((2.0, -2.0, 4.0), (3.0, -1.0, 5.0), resolution=16)  # 2 world units = 4 cells
    assert bake_dense(spec, a).values.tobytes() == bake_dense(spec, b).values.tobytes()


@pytest.mark.parametrize("name", sorted(GOLDEN_CASES))
def test_golden_values_of_a_nonzero_seed(name):
    # Regenerate: PYTHONPATH=. python tests/test_exact_lattice.py --write tests/golden/seeded.npz
    gold = np.load(GOLDEN)[name]
    got = bake_dense(NoiseSpec(**GOLDEN_CASES[name]), GOLDEN_GRID).values
    assert gold.shape == GOLDEN_GRID.dims
    assert np.abs(got - gold).max() < 2e-6 * max(1.0, np.abs(gold).max())
    assert np.abs(gold).max() > 0.1  # a field, not zeros


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "--write":
        np.savez(sys.argv[2], **golden())
    else:
        print(__doc__)


def _z_table(spec, grid):
    """The lattice buffer a grid bake of `spec` reads, read back: its entries and, per entry,
    the table of z rows (blocks x 6 fields x 16 lanes: iz, fz, quintic fade and derivative,
    Hermite fade and derivative), or None where it has none."""
    import pyopencl as cl

    from voxbake.fields.noise import LATTICE_DTYPE, LATTICE_ENTRIES, Z_ROW_FLOATS
    from voxbake.opencl.kernels import field_kernels
    from voxbake.opencl.runtime import get_runtime

    runtime = get_runtime()
    k = field_kernels(spec, runtime)
    buf = k.lattice(grid.origin, grid.voxel_size, grid.dims[2])
    host = np.empty(buf.size, np.uint8)
    cl.enqueue_copy(runtime.queue, host, buf).wait()
    entries = host[:LATTICE_ENTRIES * LATTICE_DTYPE.itemsize].view(LATTICE_DTYPE)
    tables = {}
    for e, (offset, blocks) in enumerate(entries["z_table"][:, :2]):
        if offset > 0:
            start = e * LATTICE_DTYPE.itemsize + 4 * int(offset)
            tables[e] = host[start:start + 4 * blocks * Z_ROW_FLOATS].view(np.float32).reshape(blocks, 6, 16)
    return entries, tables


def test_z_row_tables_hold_each_rows_cells_fractions_and_fades():
    """Grid kernels read a row's z cells, fractions and fades off a table made once per lattice
    (vb_fill_z_rows), 8 voxels a block, 16 lanes: for every octave the sum evaluates (and the
    warp's entry), the cells and fractions are the fixed-point lattice coordinates' (the host's
    own arithmetic on the table's base and step), the fades Perlin's quintic and Hermite's
    cubic of the fraction (within 2 ulps of float64; their derivatives within 1e-5, a misplaced
    field or lane is off by 0.1 or more); the entries past the sum have
    none. A bake reading the tables equals one making every row's z parts itself, bit for bit:
    noise, sums, gradient, warp, period and a texture."""
    grid = Grid.from_bounds((0.3, -0.2, -1.61), (0.5, 0.1, 1.3), voxel_size=0.01)  # 20 x 30 x 291
    spec = NoiseSpec(fractal="fbm", octaves=3.5, frequency=(3.0, 5.0, 17.0), phase=(0.1, 0.2, 250.35),
                     warp_amplitude=0.3)
    entries, tables = _z_table(spec, grid)
    assert sorted(tables) == [34]  # the warp's: the warped sum is taken at float points
    unwarped, more = _z_table(spec.replace(warp_amplitude=0.0), grid)
    assert sorted(more) == [0, 1, 2, 3]  # 4 octaves (3.5)
    assert (unwarped["z_table"][4:, 0] == 0).all()
    tables.update(more)
    entries = entries.copy()
    entries[:4] = unwarped[:4]
    blocks = -(-grid.dims[2] // 8)
    for e, t in tables.items():
        assert t.shape[0] == blocks
        z = 8 * np.arange(blocks)[:, None] + np.arange(16)[None, :]
        coord = (int(entries["base"][e, 2]) + z.astype(object) * int(entries["step"][e, 2])) % (1 << 64)
        hi = np.vectorize(lambda c: c >> 32, otypes=[np.int64])(coord)
        assert np.array_equal(t[:, 0].view(np.int32), (hi >> 24).astype(np.int32))
        fz = ((hi & 0xFFFFFF).astype(np.float64) * 2.0 ** -24).astype(np.float32)
        assert np.array_equal(t[:, 1], fz)
        f = fz.astype(np.float64)
        want = [f ** 3 * (f * (f * 6 - 15) + 10), 30 * f * f * (f * (f - 2) + 1), f * f * (3 - 2 * f), 6 * f * (1 - f)]
        for field, w in zip(range(2, 6), want):  # the derivatives' float32 forms cancel near 1: 3e-6
            assert np.abs(t[:, field] - w).max() <= (2 * 2.0 ** -23 if field % 2 == 0 else 1e-5), field

    import voxbake.fields.noise as noise_module
    import voxbake.opencl.kernels as kernels_module

    texture = TextureSpec.create("stucco")
    cases = [(spec, False), (spec.replace(warp_amplitude=0.0), True), (NoiseSpec(noise="perlin_classic", octaves=2,
             fractal="fbm", frequency=9.0), False), (NoiseSpec(fractal="fbm", octaves=3, period=(3, 2, 5)), False),
             (NoiseSpec(noise="value_cubic", frequency=20.0), True)]
    with_tables = [bake_dense(s, grid, gradient=g).channels for s, g in cases] + [bake_texture(texture, grid).channels]
    saved = noise_module.Z_TABLES_MAX_BYTES, dict(kernels_module._KERNELS)
    try:
        noise_module.Z_TABLES_MAX_BYTES = 0  # no tables: each row makes its z parts
        kernels_module._KERNELS.clear()
        assert not _z_table(spec, grid)[1]
        without = [bake_dense(s, grid, gradient=g).channels for s, g in cases] + [bake_texture(texture, grid).channels]
    finally:
        noise_module.Z_TABLES_MAX_BYTES = saved[0]
        kernels_module._KERNELS.clear()
        kernels_module._KERNELS.update(saved[1])
    for a, b in zip(with_tables, without):
        assert a.keys() == b.keys() and all(a[n].tobytes() == b[n].tobytes() for n in a)


def test_sixteen_lane_rows_read_the_z_row_tables_bit_for_bit(monkeypatch):
    """Rows of 16 lanes (AVX-512 devices build them; here through OpenCL's shuffle) read the
    same tables as rows of 8 (an entry per 8 voxels holds 16 lanes): a table filled by the
    16-lane program serves its dense rows and the 8-wide brick rows, which equal the per-voxel
    kernel bit for bit, value and gradient, with 61 voxels along z (rows from odd multiples of
    8 read an entry's lanes 8 to 15 as well)."""
    import voxbake.bake.dense as dense
    import voxbake.bake.points as points
    import voxbake.opencl.kernels as kernels

    grid = Grid.from_bounds((0.3, -0.2, -0.4), (0.5, 0.0, 0.21), voxel_size=0.01)  # 20 x 20 x 61
    # tricubic's 16-lane program: test_lanes builds it already (a Perlin one cost a compile more)
    spec = NoiseSpec(noise="value_cubic", fractal="fbm", octaves=3.5, frequency=(3.0, 5.0, 40.0),
                     phase=(0.1, 0.2, 250.35), seed=3)
    values, gradient = voxel_kernel(spec, grid, gradient=True)  # the 8-lane program's twin (the same source)
    for module, name in ((dense, "row_width"), (kernels, "device_row_width"), (points, "device_row_width")):
        monkeypatch.setattr(module, name, lambda runtime: 16)
    assert _z_table(spec, grid)[1] and kernels.field_kernels(spec, get_runtime()).program.row_width == 16
    assert bake_dense(spec, grid).values.tobytes() == values.tobytes()
    rows = bake_dense(spec, grid, gradient=True)
    assert rows.values.tobytes() == values.tobytes() and rows.gradient.tobytes() == gradient.tobytes()
    assert _tree(bake_sparse(spec, all_bricks(grid), batch_bricks=9).tree, grid).tobytes() == values.tobytes()


def test_sixteen_lane_perlin_rows_look_up_the_gradient_codes_bit_for_bit(monkeypatch):
    """Perlin 2002's 16-lane rows look their corners' gradient codes up in tables of 8 twice
    over (16 entries: the codes' bit 3 picks the same term) and take the pair's upper code with
    an arithmetic shift (negative where its z component is -1): value and gradient rows, in
    windows, shared cells and lane by lane (0.4 to 3.2 cells a voxel along z), equal the
    per-voxel kernel bit for bit; and its 16-lane point lanes (each lane's pair reads addressed
    by component name, lanes 8 to f too) equal its one-point value-and-gradient kernel."""
    import voxbake.bake.dense as dense
    import voxbake.bake.points as points
    import voxbake.opencl.kernels as kernels

    grid = Grid.from_bounds((0.3, -0.2, -0.4), (0.4, -0.1, 0.21), voxel_size=0.01)  # 10 x 10 x 61
    spec = NoiseSpec(fractal="fbm", octaves=4, frequency=(3.0, 5.0, 40.0), phase=(0.1, 0.2, 250.35), seed=3)
    values, gradient = voxel_kernel(spec, grid, gradient=True)  # the 8-lane program's twin (the same source)
    for module, name in ((dense, "row_width"), (kernels, "device_row_width"), (points, "device_row_width")):
        monkeypatch.setattr(module, name, lambda runtime: 16)
    assert kernels.field_kernels(spec, get_runtime()).program.row_width == 16
    rows = bake_dense(spec, grid, gradient=True)
    assert bake_dense(spec, grid).values.tobytes() == values.tobytes()
    assert rows.values.tobytes() == values.tobytes() and rows.gradient.tobytes() == gradient.tobytes()
    pts = np.random.default_rng(8).uniform(-40, 40, (1001, 3)).astype(np.float32)
    lanes = evaluate_points(pts, spec)
    assert lanes.tobytes() == evaluate_points(pts, spec, gradient=True)[0].tobytes() and np.abs(lanes).max() > 0.3


def test_blocks_whose_rows_start_off_the_tables_make_their_z_parts_alike():
    """A block of a grid whose rows start at z = 3 (not a multiple of 8: its rows make their z
    parts) and one from z = 16 (its rows read the tables) equal the whole grid's bake there,
    bit for bit, in 8-lane rows and runs, value and gradient."""
    from voxbake.bake.dense import bake_block

    grid = Grid.from_bounds((0.3, -0.2, -0.4), (0.45, 0.0, 0.21), voxel_size=0.01)  # 15 x 20 x 61
    spec = NoiseSpec(fractal="fbm", octaves=3, frequency=(3.0, 5.0, 20.0), phase=(0.1, 0.2, 0.35), seed=8)
    whole = bake_block(spec, grid, gradient=True).channels
    for z0, nz in ((3, 45), (16, 37)):
        part = bake_block(spec, grid, gradient=True, region=((2, 1, z0), (9, 17, nz))).channels
        for name in ("density", "gradient"):
            assert part[name].tobytes() == np.ascontiguousarray(whole[name][2:11, 1:18, z0:z0 + nz]).tobytes(), name
