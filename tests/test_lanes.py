"""Float points VB_W at a time (vb_lanes.h): warped grid bakes (dense rows, brick rows) and point
evaluations run every lane as its own point. Warped grid bakes read the warp off the lattice
table (its warp entries) and take the sum at the moved float point; each lane must equal the
scalar kernel that does the same one voxel per work-item (vb_bake_dense of a warped build),
every bit, for every basis, every sum, with and without a period, far from the origin too.
Points (no grid) take the warp at float points too, and equal the one-point kernel that does
so; they agree with the grid bake to float32 rounding, and both with the float64 reference."""

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))

import noise_reference as ref  # noqa: E402
from conftest import BASIS_SUM_PAIRS  # noqa: E402
from kernel_twins import float_centres, point_kernel, voxel_kernel  # noqa: E402
from voxbake import Grid, NoiseSpec, bake_dense, evaluate_points  # noqa: E402
from voxbake.bake.bricks import all_bricks  # noqa: E402
from voxbake.bake.sparse import bake_sparse  # noqa: E402
from voxbake.errors import ParameterError  # noqa: E402
from voxbake.opencl.runtime import get_runtime  # noqa: E402

# the warped builds of test_noise_reference's warp test, and two periodic ones
KW = dict(warp_amplitude=0.7, warp_frequency=(1.0, 0.5, 2.0), octaves=3.5, beta=2.0, frequency=(2.5, 1.0, 3.0),
          phase=(0.1, 2.0, -3.0), amplitude=1.5, gain=1.5, offset=0.8, lacunarity=2.1)
# every basis through fBm and the sums with a mask (hybrid) or a product (ridged): their lanes
# are the lane-wise operations (vb_lanes.h, modes 6 and 7); the sums are one text for every mode
CASES = ([(n, f, None) for n, f in BASIS_SUM_PAIRS
          if f == "fbm" or (n == "perlin" and f in ("hybrid_multifractal", "ridged_multifractal"))]
         + [("perlin_classic", "hybrid_multifractal", (3, 2, 5)), ("perlin", "hybrid_multifractal", (4, 4, 4))])
# (the periodic branches of every basis's lanes: test_point_lanes_equal_the_scalar_point_kernel)
GRADIENT_CASES = [c for c in CASES if c[1] == "fbm" or c[2] is not None]


def _tree(tree, grid):
    out = np.zeros(grid.dims, np.float32)
    tree.copyToArray(out, ijk=(0, 0, 0))
    return out


@pytest.mark.parametrize("noise, fractal, period", CASES, ids=str)
def test_warped_lanes_equal_the_scalar_kernel_bit_for_bit(noise, fractal, period):
    """Dense rows, brick rows and points (19 voxels along z: partial rows and bricks; 13 * 11 * 19
    points: a partial last work-item)."""
    grid = Grid.from_bounds((-0.65, 0.1, -0.4), (0.0, 0.65, 0.55), voxel_size=0.05)  # 13 x 11 x 19
    assert grid.dims == (13, 11, 19)
    spec = NoiseSpec(noise=noise, fractal=fractal, period=period, **KW)
    want = voxel_kernel(spec, grid)
    assert np.abs(want).max() > 0.1 and len(np.unique(want)) > want.size // 2  # a field, not zeros
    assert bake_dense(spec, grid).values.tobytes() == want.tobytes()
    assert _tree(bake_sparse(spec, all_bricks(grid), batch_bricks=3).tree, grid).tobytes() == want.tobytes()
    points = evaluate_points(float_centres(grid), spec)
    assert points.tobytes() == point_kernel(spec, float_centres(grid)).tobytes()
    assert np.abs(points.reshape(grid.dims) - want).max() < 1e-4 * np.abs(want).max()  # the warp's float32 point


def _exact_centres(grid):
    idx = np.stack(np.meshgrid(*[np.arange(n) for n in grid.dims], indexing="ij"), -1).reshape(-1, 3)
    return idx * grid.voxel_size + np.array(grid.origin)


@pytest.mark.parametrize("noise", ["perlin", "perlin_classic", "value_linear", "value_cubic"])
@pytest.mark.parametrize("period", [None, (3, 2, 5)], ids=["plain", "periodic"])
def test_warped_grid_bakes_are_the_float64_reference(noise, period):
    """The warp read off the lattice table's warp entries is the warp at the exact voxel centres:
    a wrong entry (frequency, phase, offset or period) would move the warped field by O(1), while
    the float32 rounding of the moved point is within 3e-4 of the field's range (as for points)."""
    grid = Grid.from_bounds((-0.65, 0.1, -0.4), (0.0, 0.65, 0.55), voxel_size=0.05)
    kw = {**KW, "frequency": (0.5, 1.0, 2.0)}
    spec = NoiseSpec(noise=noise, fractal="fbm", period=period, **kw)
    got = bake_dense(spec, grid).values.reshape(-1)
    want = ref.noise(_exact_centres(grid), noise=noise, fractal_name="fbm", period=period, **kw)
    assert np.abs(want).max() > 0.1
    assert np.abs(got - want).max() < 3e-4 * max(1.0, np.abs(want).max())


@pytest.mark.parametrize("noise, fractal, period", GRADIENT_CASES, ids=str)
def test_warped_gradient_lanes_equal_the_scalar_kernel_bit_for_bit(noise, fractal, period):
    """Value and gradient (the warp's chain rule included) on dense rows, brick rows and points."""
    grid = Grid.from_bounds((-0.65, 0.1, -0.4), (0.0, 0.65, 0.55), voxel_size=0.05)  # 13 x 11 x 19
    spec = NoiseSpec(noise=noise, fractal=fractal, period=period, **KW)
    value, gradient = voxel_kernel(spec, grid, gradient=True)
    assert np.abs(gradient).max() > 1.0  # a gradient, not zeros
    rows = bake_dense(spec, grid, gradient=True)
    assert rows.values.tobytes() == value.tobytes() and rows.gradient.tobytes() == gradient.tobytes()
    sparse = bake_sparse(spec, all_bricks(grid), batch_bricks=3, gradient=True)
    from_bricks = np.zeros(grid.dims + (3,), np.float32)
    sparse.trees.grids["gradient"].copyToArray(from_bricks, ijk=(0, 0, 0))
    assert _tree(sparse.tree, grid).tobytes() == value.tobytes() and from_bricks.tobytes() == gradient.tobytes()
    points, point_gradient = evaluate_points(float_centres(grid), spec, gradient=True)
    twin, twin_gradient = point_kernel(spec, float_centres(grid), gradient=True)
    assert points.tobytes() == twin.tobytes() and point_gradient.tobytes() == twin_gradient.tobytes()
    assert np.abs(points - value.reshape(-1)).max() < 1e-4 * np.abs(value).max()
    assert np.abs(point_gradient - gradient.reshape(-1, 3)).max() < 1e-3 * np.abs(gradient).max()


@pytest.mark.parametrize("period", [None, (4, 4, 4)], ids=["plain", "periodic"])
def test_lanes_far_from_the_origin(period):
    """Negative and large lattice coordinates (up to about 3e5 cells): the lanes' periodic wrap
    (a float quotient, corrected) gives the scalar kernel's integer remainder."""
    grid = Grid.from_bounds((-9.0e4, 3.0e4, -2.0), (-9.0e4 + 0.8, 3.0e4 + 0.4, -1.2), voxel_size=0.05)
    spec = NoiseSpec(noise="perlin", fractal="hybrid_multifractal", period=period, **{**KW, "frequency": 3.3})
    want = voxel_kernel(spec, grid)
    assert len(np.unique(want)) > want.size // 2
    assert bake_dense(spec, grid).values.tobytes() == want.tobytes()
    assert evaluate_points(float_centres(grid), spec).tobytes() == point_kernel(spec, float_centres(grid)).tobytes()


@pytest.mark.parametrize("noise, fractal", BASIS_SUM_PAIRS)
def test_point_lanes_equal_the_scalar_point_kernel(noise, fractal):
    """Unwarped builds evaluate values at points in lanes and value-and-gradient one point per
    work-item (vb_eval_points_d): the two values agree bit for bit, periodic too."""
    pts = np.random.default_rng(8).uniform(-40, 40, (1001, 3)).astype(np.float32)
    for period in (None, (3, 5, 256)):
        spec = NoiseSpec(noise=noise, fractal=fractal, octaves=3.5, period=period, seed=2)
        assert evaluate_points(pts, spec).tobytes() == evaluate_points(pts, spec, gradient=True)[0].tobytes()


def test_point_counts_around_the_lane_width():
    """Every count from 0 to 2 * 16 + 1 points: each point is evaluated on its own lane and no
    store passes the end (the values equal those of the same points inside a long batch); the
    warped gradient's lanes likewise."""
    rng = np.random.default_rng(3)
    pts = rng.uniform(-4, 4, (40, 3)).astype(np.float32)
    spec = NoiseSpec(noise="perlin", fractal="fbm", octaves=3)
    warped = NoiseSpec(noise="perlin", fractal="fbm", **KW)
    whole, (whole_value, whole_gradient) = evaluate_points(pts, spec), evaluate_points(pts, warped, gradient=True)
    for n in range(34):
        got = evaluate_points(pts[:n], spec)
        assert got.shape == (n,) and got.tobytes() == whole[:n].tobytes(), n
        value, gradient = evaluate_points(pts[:n], warped, gradient=True)
        assert value.tobytes() == whole_value[:n].tobytes() and gradient.tobytes() == whole_gradient[:n].tobytes(), n


def test_warped_grid_bakes_take_warp_frequencies_float_points_cannot():
    """The warp of a grid bake is read off the exact lattice table, so a warp frequency whose
    float32 lattice coordinates would have no fraction left (2e7 cells here) still bakes, and
    follows the float64 reference; points at those coordinates are refused by name."""
    grid = Grid.from_bounds((0.0, 0.0, 0.0), (20.0, 20.0, 20.0), voxel_size=1.0)
    kw = dict(warp_amplitude=0.7, warp_frequency=(1.0e6, 1.0e6, 1.0e6), fractal="fbm", octaves=2)
    spec = NoiseSpec(**kw)
    got = bake_dense(spec, grid).values.reshape(-1)
    want = ref.noise(_exact_centres(grid), fractal_name="fbm", **{k: v for k, v in kw.items() if k != "fractal"})
    assert np.abs(got - want).max() < 3e-4 * max(1.0, np.abs(want).max())
    refused = (r"warp frequency 1e\+06 reach lattice coordinate 1.95e\+07.*"
               r"lower the frequency, the warp frequency.*grid bake reads the warp")
    with pytest.raises(ParameterError, match=refused):
        evaluate_points(_exact_centres(grid), spec)
    far = NoiseSpec(warp_amplitude=0.7)  # moved points past 2^23 too: no grid bake to point to
    with pytest.raises(ParameterError, match=r"warp amplitude 0.7, warp frequency 1 reach .*lower the frequency, "
                                             r"the warp amplitude, the warp frequency, or move the points nearer "
                                             r"the origin$"):
        evaluate_points(np.full((1, 3), 2.0e7), far)


@pytest.mark.parametrize("warp, z_frequency", [(0.0, 37.0), (0.7, 37.0), (0.0, 19.0)],
                         ids=["plain", "warped", "shared cells"])
def test_sixteen_lane_tricubic_rows_and_lanes(monkeypatch, warp, z_frequency):
    """Tricubic rows and lanes at VB_W = 16 (AVX-512 devices build them; on others they compile
    through OpenCL's shuffle): each lane pair's blend and the planes' move to the lanes equal
    the scalar kernel bit for bit, value and gradient, in cells narrower than a voxel along z
    (37 cells a unit) and about as wide (19: on AVX2 the rows' shared cells, whose blend runs
    over 2 x 16 slots and whose last lanes read the second)."""
    import voxbake.bake.dense as dense
    import voxbake.bake.points as points
    import voxbake.opencl.kernels as kernels

    grid = Grid.from_bounds((-0.65, 0.1, -0.4), (0.0, 0.65, 0.55), voxel_size=0.05)
    spec = NoiseSpec(noise="value_cubic", fractal="fbm", octaves=2.5, frequency=(2.5, 1.0, z_frequency),
                     phase=(0.1, 2.0, -3.0), warp_amplitude=warp, warp_frequency=(1.0, 0.5, 2.0))
    # the scalar twins from the 8-lane program, which other tests build: their source does not
    # depend on VB_W, and the 16-lane program's copies would cost three compiles more
    value, gradient = voxel_kernel(spec, grid, gradient=True)
    plain = voxel_kernel(spec, grid)
    pts = float_centres(grid)
    twin_points = point_kernel(spec, pts) if warp else None
    for module, name in ((dense, "row_width"), (kernels, "device_row_width"), (points, "device_row_width")):
        monkeypatch.setattr(module, name, lambda runtime: 16)
    assert kernels.field_kernels(spec, get_runtime()).program.row_width == 16
    assert bake_dense(spec, grid).values.tobytes() == plain.tobytes()
    rows = bake_dense(spec, grid, gradient=True)
    assert rows.values.tobytes() == value.tobytes() and rows.gradient.tobytes() == gradient.tobytes()
    if warp:
        assert evaluate_points(pts, spec).tobytes() == twin_points.tobytes()
