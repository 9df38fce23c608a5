"""Which 8^3 bricks of a grid a sparse bake evaluates.

Bricks are aligned with OpenVDB's leaf nodes: brick origins are voxel indices that are
multiples of 8, in the grid's index space (voxel (0, 0, 0) at the grid's first voxel).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from voxbake.errors import ParameterError
from voxbake.domain.grid import Grid
from voxbake.domain.mesh import MeshError, TriangleMesh, level_set
from voxbake.openvdb_binding import vdb
from voxbake.bake.trees import BRICK



@dataclasses.dataclass(frozen=True)
class BrickSet:
    """Brick origins (N, 3) int32, x y z voxel indices, each a multiple of 8, sorted."""

    grid: Grid
    origins: np.ndarray
    how: str

    @property
    def count(self) -> int:
        return len(self.origins)

    @property
    def voxel_count(self) -> int:
        """Voxels of the bricks that lie inside the grid."""
        ends = np.minimum(self.origins + BRICK, np.array(self.grid.dims))
        return int(np.prod(ends - self.origins, axis=1).sum())


def brick_dims(grid: Grid) -> tuple[int, int, int]:
    return tuple(-(-n // BRICK) for n in grid.dims)


def _from_mask(grid: Grid, keep: np.ndarray, how: str) -> BrickSet:
    origins = (np.argwhere(keep) * BRICK).astype(np.int32)
    return BrickSet(grid, origins, how)


def all_bricks(grid: Grid) -> BrickSet:
    """Every brick covering the grid (a dense bake done brick by brick)."""
    return _from_mask(grid, np.ones(brick_dims(grid), dtype=bool), "all")


def _brick_centre_distance(mesh: TriangleMesh, grid: Grid, reach: float) -> np.ndarray:
    """Signed distance to `mesh` at each brick's centre, exact within `reach` (world units);
    farther away it is +-(the band) with the right sign. Shape brick_dims(grid), [x, y, z]."""
    coarse = BRICK * grid.voxel_size
    # coarse voxel I is centred on fine brick I: fine index 8I + 3.5
    centre = [o + 3.5 * grid.voxel_size for o in grid.origin]
    transform = vdb.createLinearTransform([[coarse, 0, 0, 0], [0, coarse, 0, 0], [0, 0, coarse, 0],
                                           [*centre, 1]])
    sdf = level_set(mesh, transform, max(2.0, math.ceil(reach / coarse) + 1.0))
    out = np.zeros(brick_dims(grid), dtype=np.float32)
    sdf.copyToArray(out, ijk=(0, 0, 0))  # inactive voxels read their tile values: +-background
    return out


# From a brick's centre to the far edge of its farthest voxel.
def _brick_reach(grid: Grid) -> float:
    return math.sqrt(3.0) * 0.5 * BRICK * grid.voxel_size


def bricks_near_surface(mesh: TriangleMesh, grid: Grid, band: float) -> BrickSet:
    """Bricks holding any voxel within `band` (world units) of the mesh surface."""
    if not (band > 0 and math.isfinite(band)):
        raise ParameterError(f"band = {band!r} must be a positive distance (world units)")
    reach = band + _brick_reach(grid)
    dist = _brick_centre_distance(mesh, grid, reach)
    return _from_mask(grid, np.abs(dist) <= reach, f"band {band:g} around a mesh")


def bricks_inside(mesh: TriangleMesh, grid: Grid) -> BrickSet:
    """Bricks holding any voxel inside the mesh, which must be closed: an open surface has no
    inside (a plane would "contain" every voxel on one side of it)."""
    if not mesh.is_closed:
        raise MeshError(f"the mesh is open ({mesh.open_edges():,} edges are not shared by exactly two "
                        "triangles): it has no inside; use a closed (watertight) mesh or a band")
    reach = _brick_reach(grid)
    dist = _brick_centre_distance(mesh, grid, reach)
    return _from_mask(grid, dist <= reach, "inside a mesh")


def bricks_above(spec, grid: Grid, cutoff: float, margin: float = 0.0, runtime=None,
                 candidates: BrickSet | None = None) -> BrickSet:
    """Bricks whose noise value can exceed `cutoff`, from a coarse pre-pass: the value and
    analytic gradient at each brick's centre and 8 corner voxels. Every voxel of a brick lies
    within 4 voxels of one of those 9 samples, so F(s) + |grad F(s)| * 4 voxel sizes + `margin`
    bounds the brick to first order. A heuristic, not a proof: raise `margin` for fields that
    bend strongly within a brick (octaves finer than a brick). Only the bricks of `candidates`
    (default: every brick) are tested; each brick's test depends on that brick alone."""
    from voxbake.bake.points import evaluate_points

    if not math.isfinite(cutoff) or not (margin >= 0 and math.isfinite(margin)):
        raise ParameterError("cutoff must be finite and margin >= 0")
    bd = brick_dims(grid)
    if candidates is None:
        idx = np.stack(np.meshgrid(*[np.arange(n) for n in bd], indexing="ij"), -1).reshape(-1, 3)
    else:
        idx = candidates.origins // BRICK
    vs = grid.voxel_size
    offsets = np.array([[3.5, 3.5, 3.5]] + [[a, b, c] for a in (0, 7) for b in (0, 7) for c in (0, 7)])
    pts = (np.array(grid.origin) + (idx[:, None, :] * BRICK + offsets[None]) * vs).reshape(-1, 3)
    if spec.kind != "noise":
        raise ParameterError(f"{spec.name} is a texture: it has no analytic gradient to bound it; "
                             "use bricks_above_exact")
    try:
        value, grad = evaluate_points(pts.astype(np.float32), spec, gradient=True, runtime=runtime)
    except ParameterError as err:
        raise ParameterError(f"the 'above' mask bounds the field from float points at its bricks' centres and "
                             f"corners: {err}") from None
    upper = (value + np.linalg.norm(grad, axis=1) * (BRICK / 2) * vs).reshape(len(idx), -1).max(axis=1)
    keep = upper + margin >= cutoff
    if candidates is not None:
        return BrickSet(grid, candidates.origins[keep], f"value above {cutoff:g}")
    return _from_mask(grid, keep.reshape(bd), f"value above {cutoff:g}")
