"""Shaped bakes: a field trimmed to the inside of a closed mesh, with the mesh's surface as a
narrow-band level set, optionally displaced by the field.

phi0 is the mesh's signed distance (OpenVDB's mesh-to-volume, world units, negative inside).
With `displace`, the surface moves along its normal by the field: phi = phi0 - F (a noise; its
amplitude sets the height). The field's channels are written where phi <= 0 (inside the
surface, the same values as a dense bake at those voxels) and left inactive elsewhere; the
level set "surface" holds phi where |phi| < band (background +band outside, -band inside after
a signed flood fill, grid class level set).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from voxbake.bake.bricks import BrickSet, bricks_inside, bricks_near_surface
from voxbake.bake.dense import field_channels
from voxbake.bake.sparse import TreeBake, bake_bricks
from voxbake.bake.trees import BRICK
from voxbake.domain.grid import Grid
from voxbake.domain.mesh import level_set
from voxbake.errors import ParameterError
from voxbake.files.vdb import transform_for
from voxbake.opencl.memory import check_host_fits, tree_bytes


@dataclasses.dataclass
class ShapeBake(TreeBake):
    band: float = 0.0

    @property
    def surface(self):
        return self.trees.grids["surface"]


def displacement_reach(spec) -> float:
    """How far (world units) a displacement by `spec` can move the surface: its output bound."""
    if spec.kind != "noise":
        raise ParameterError(f"only noises displace a shape ({spec.name} is a texture): drop displace, "
                             "or displace with a noise")
    bound = spec.output_bound()
    if not math.isfinite(bound):
        raise ParameterError(f"a {spec.fractal} sum has no bound: displace with none, fbm or turbulence")
    return bound


def copy_bricks(tree, origins: np.ndarray, dims, out: np.ndarray, fill: float) -> None:
    """The values of `tree` (a FloatGrid, every voxel, active or not) in the 8^3 bricks at
    `origins` ((n, 3) voxel indices, multiples of 8) into out[:n] ((n, 8, 8, 8)); a brick's voxels
    past the grid's `dims` hold `fill`. One copy per layer of bricks along x, of the layer's
    bricks' y-z bounding box, and a gather: a copyToArray per brick was most of a shaped
    bake's host time (0.26 of a frame's 0.49 s at 256^3). A layer whose box would be more than
    four times its bricks goes brick by brick."""
    n = len(origins)
    out[:n].fill(fill)
    dims = np.asarray(dims)
    steps = np.arange(BRICK)
    for x in np.unique(origins[:, 0]):
        rows = np.flatnonzero(origins[:, 0] == x)
        lo, top = origins[rows].min(axis=0), origins[rows].max(axis=0) + BRICK
        hi = np.minimum(top, dims)
        if np.prod(top - lo) > 4 * len(rows) * BRICK ** 3:  # the box as allocated, edge bricks whole
            for b in rows:
                ext = np.minimum(BRICK, dims - origins[b])
                block = np.zeros(tuple(ext), np.float32)
                tree.copyToArray(block, ijk=tuple(int(v) for v in origins[b]))
                out[b, :ext[0], :ext[1], :ext[2]] = block
            continue
        box = np.full(tuple(top - lo), fill, np.float32)
        inside = np.zeros(tuple(hi - lo), np.float32)  # contiguous: the binding misreads strided views
        tree.copyToArray(inside, ijk=tuple(int(v) for v in lo))
        box[:inside.shape[0], :inside.shape[1], :inside.shape[2]] = inside
        rel = origins[rows] - lo
        out[rows] = box[rel[:, 0, None, None, None] + steps[None, :, None, None],
                        rel[:, 1, None, None, None] + steps[None, None, :, None],
                        rel[:, 2, None, None, None] + steps[None, None, None, :]]


def shape_bricks(spec, mesh, grid: Grid, band: float, *, displace: bool = False, gradient: bool = False,
                 check_memory: bool = True, channels=None):
    """What a shaped bake evaluates and how it trims each batch: (bricks, trim), the bricks
    inside `mesh` and within the band (plus any displacement) of its surface, and
    `trim(batch, origins) -> keep` for bake_bricks' on_batch (fills the extra channel "surface"
    with phi and sets the field's channels to the background outside the surface). Each batch
    is trimmed from its own bricks alone, so batches may be trimmed anywhere, in any order.
    `check_memory`: refuse trees that would not fit this machine's memory (False on a
    distributed worker, which holds one batch of them)."""
    if not (band > 0 and math.isfinite(band)):
        raise ParameterError(f"band = {band!r} must be a positive distance (world units)")
    reach = band + (displacement_reach(spec) if displace else 0.0)
    phi0 = level_set(mesh, transform_for(grid), reach / grid.voxel_size + 1)
    near = bricks_near_surface(mesh, grid, reach)
    inner = bricks_inside(mesh, grid)
    both = np.unique(np.concatenate([near.origins, inner.origins]), axis=0).astype(np.int32)
    bricks = BrickSet(grid, both, f"inside a mesh and a band of {reach:g}")
    channels = field_channels(spec, gradient, channels)
    if check_memory:
        floats = sum(c for _, c in channels) + 1  # and the level set
        check_host_fits(tree_bytes(bricks.voxel_count, floats) + int(phi0.memUsage()),
                        f"a shape bake of {bricks.count:,} bricks", "use a larger voxel size (or --res)")
    dims = np.array(grid.dims)

    def trim(batch: dict, origins: np.ndarray) -> dict:
        phi = batch["surface"]
        copy_bricks(phi0, origins, dims, phi, band)
        if displace:
            phi -= batch["density"]
        outside = phi > 0
        for name, _ in channels:
            batch[name][outside] = 0.0  # the background: inactive, trimmed away
        phi[np.abs(phi) >= band] = band  # outside the band: background, inactive
        keep = {name: False for name, _ in channels}
        keep["surface"] = False
        return keep

    return bricks, trim


def bake_shape(spec, mesh, grid: Grid, band: float, *, displace: bool = False, gradient: bool = False,
               runtime=None, quiet: bool = False, channels=None, shape=None) -> ShapeBake:
    """`spec` on the voxels of `grid` inside `mesh` (closed), and the level set "surface" of
    the mesh (moved by the field with `displace`), in a band of `band` world units; `channels`
    as bake_block takes them. `shape`: what shape_bricks gave for the same arguments, kept by
    the caller across the frames of a sequence (its mesh-to-level-set was most of a frame)."""
    bricks, trim = shape or shape_bricks(spec, mesh, grid, band, displace=displace, gradient=gradient,
                                         channels=channels)
    baked = bake_bricks(spec, bricks, gradient=gradient, runtime=runtime, quiet=quiet, on_batch=trim,
                        background={"surface": band}, extra_channels=[("surface", 1)], channels=channels)
    baked.trees.grids["surface"].signedFloodFill()  # inactive voxels inside the surface become -band
    return ShapeBake(baked.grid, spec, baked.trees, baked.kernel_seconds, baked.total_seconds, baked.batches,
                     band=band)
