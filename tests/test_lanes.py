"""Float points VB_W at a time (vb_lanes.h): warped grid bakes (dense rows, brick rows) and point
evaluations run every lane as its own point; each lane must equal the scalar kernel that
evaluates one float point per work-item (vb_bake_dense of a warped build), every bit, for every
basis, every sum, with and without a period, far from the origin too."""

import sys
from pathlib import Path

import numpy as np
import pyopencl as cl
import pytest

sys.path.insert(0, str(Path(__file__).parent))

from conftest import FRACTALS, NOISES  # noqa: E402
from voxbake import Grid, NoiseSpec, bake_dense, evaluate_points  # noqa: E402
from voxbake.bake.bricks import all_bricks  # noqa: E402
from voxbake.bake.sparse import bake_sparse  # noqa: E402
from voxbake.opencl.kernels import field_kernels  # noqa: E402
from voxbake.opencl.runtime import get_runtime  # noqa: E402

# warped non-periodic builds are the ones test_noise_reference's warp test builds anyway
KW = dict(warp_amplitude=0.7, warp_frequency=(1.0, 0.5, 2.0), octaves=3.5, beta=2.0, frequency=(2.5, 1.0, 3.0),
          phase=(0.1, 2.0, -3.0), amplitude=1.5, gain=1.5, offset=0.8, lacunarity=2.1)
CASES = ([(n, "fbm", None) for n in NOISES] + [("perlin", f, None) for f in FRACTALS if f != "fbm"]
         + [("perlin_classic", "turbulence", (3, 2, 5)), ("perlin", "hybrid_multifractal", (4, 4, 4))])


def _scalar_voxels(spec, grid) -> np.ndarray:
    """The one-point-per-work-item kernel (vb_bake_dense; warped builds evaluate the float voxel
    centres): the twin of the lanes."""
    rt = get_runtime()
    k = field_kernels(spec, rt)
    nx, ny, nz = grid.dims
    out = np.empty(grid.dims, np.float32)
    buf = cl.Buffer(rt.context, cl.mem_flags.WRITE_ONLY, out.nbytes)
    k.program.kernel("vb_bake_dense")(
        rt.queue, (nz, ny, nx), None, buf, k.params, k.tables, k.lattice(grid.origin, grid.voxel_size),
        np.array([*grid.origin, 0], np.float32), np.float32(grid.voxel_size), np.zeros(4, np.int32),
        np.array([nx, ny, nz, 0], np.int32))
    cl.enqueue_copy(rt.queue, out, buf)
    rt.queue.finish()
    return out


def _float_centres(grid) -> np.ndarray:
    """The voxel centres as the kernels compute them: index * voxel_size + origin in float32."""
    idx = np.stack(np.meshgrid(*[np.arange(n) for n in grid.dims], indexing="ij"), -1).reshape(-1, 3)
    return idx.astype(np.float32) * np.float32(grid.voxel_size) + np.array(grid.origin, np.float32)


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
    want = _scalar_voxels(spec, grid)
    assert np.abs(want).max() > 0.1 and len(np.unique(want)) > want.size // 2  # a field, not zeros
    assert bake_dense(spec, grid).values.tobytes() == want.tobytes()
    assert _tree(bake_sparse(spec, all_bricks(grid), batch_bricks=3).tree, grid).tobytes() == want.tobytes()
    points = evaluate_points(_float_centres(grid), spec).reshape(grid.dims)
    assert points.tobytes() == want.tobytes()


@pytest.mark.parametrize("period", [None, (4, 4, 4)], ids=["plain", "periodic"])
def test_lanes_far_from_the_origin(period):
    """Negative and large lattice coordinates (up to about 3e5 cells): the lanes' periodic wrap
    (a float quotient, corrected) gives the scalar kernel's integer remainder."""
    grid = Grid.from_bounds((-9.0e4, 3.0e4, -2.0), (-9.0e4 + 0.8, 3.0e4 + 0.4, -1.2), voxel_size=0.05)
    spec = NoiseSpec(noise="perlin", fractal="hybrid_multifractal", period=period, **{**KW, "frequency": 3.3})
    want = _scalar_voxels(spec, grid)
    assert len(np.unique(want)) > want.size // 2
    assert bake_dense(spec, grid).values.tobytes() == want.tobytes()
    assert evaluate_points(_float_centres(grid), spec).reshape(grid.dims).tobytes() == want.tobytes()


def test_point_counts_around_the_lane_width():
    """Every count from 0 to 2 * 16 + 1 points: each point is evaluated on its own lane and no
    store passes the end (the values equal those of the same points inside a long batch)."""
    rng = np.random.default_rng(3)
    pts = rng.uniform(-4, 4, (40, 3)).astype(np.float32)
    spec = NoiseSpec(noise="perlin", fractal="fbm", octaves=3)
    whole = evaluate_points(pts, spec)
    for n in range(34):
        got = evaluate_points(pts[:n], spec)
        assert got.shape == (n,) and got.tobytes() == whole[:n].tobytes(), n
