"""The one brick-to-tree writer: blocks of baked channels copied into OpenVDB grids.

Every sparse, streamed and shaped bake ends here, so that they fill trees the same way:
`copyFromArray(array, ijk, tolerance)` maps array[i, j, k] to voxel ijk + (i, j, k) ([x, y, z]);
a negative tolerance keeps every voxel active, also those equal to the background; a tolerance
of 0 leaves the voxels equal to the background inactive (how trimmed and level-set channels
drop what lies outside).
"""

from __future__ import annotations

import numpy as np

from voxbake.errors import ParameterError
from voxbake.files.vdb import finite_float32
from voxbake.openvdb_binding import vdb

BRICK = 8  # OpenVDB's leaf edge: bricks and their trees line up with the leaves


def column_starts(origins: np.ndarray) -> np.ndarray:
    """A bool per brick of `origins` ((n, 3) voxel indices in BrickSet order): whether it starts a
    column, the bricks sharing its x and y."""
    starts = np.ones(len(origins), bool)
    starts[1:] = (origins[1:, :2] != origins[:-1, :2]).any(axis=1)
    return starts


class Trees:
    """One OpenVDB grid per channel (FloatGrid for 1 component, Vec3SGrid for 3), filled in
    the index space of a voxbake Grid (transform set when written)."""

    def __init__(self, channels: list[tuple[str, int]], background: dict[str, float] | None = None):
        background = background or {}
        self.components = dict(channels)
        # the largest |component| copied into each Vec3 grid, for the writers' half-float check
        # (a vector tree gives no per-component extremes; a float tree's evalMinMax does)
        self.max_abs = {name: 0.0 for name, comps in channels if comps == 3}
        self.grids = {}
        for name, comps in channels:
            bg = background.get(name, 0.0)
            # a NaN background left every voxel inactive (NaN equals nothing); 1e39 is inf as float32
            if isinstance(bg, (bool, np.bool_)) or not finite_float32(bg) or np.ndim(bg) != 0:
                raise ParameterError(f"background = {bg!r} for {name!r} must be a finite float32 number")
            bg = float(bg)
            self.grids[name] = vdb.FloatGrid(bg) if comps == 1 else vdb.Vec3SGrid((bg,) * 3)

    def _tolerance(self, name: str, keep_all: bool):
        t = -1.0 if keep_all else 0.0
        return t if self.components[name] == 1 else (t,) * 3

    def add_block(self, name: str, block: np.ndarray, ijk, keep_all: bool = True) -> None:
        """Copy `block` ([x, y, z] or [x, y, z, 3]) with its first voxel at index `ijk`."""
        # the binding misreads strided views: blocks are copied contiguous
        block = np.ascontiguousarray(block, dtype=np.float32)
        if name in self.max_abs and block.size:
            self.max_abs[name] = max(self.max_abs[name], float(block.max()), -float(block.min()))
        self.grids[name].copyFromArray(block, tuple(int(v) for v in ijk), self._tolerance(name, keep_all))

    def add_bricks(self, name: str, bricks: np.ndarray, origins: np.ndarray, dims, keep_all: bool = True) -> None:
        """Copy a batch of bricks `bricks` [b, x, y, z(, 3)] at `origins` (b, 3); bricks on the
        far faces of a grid of `dims` voxels are cut to the grid. A copyFromArray call costs
        about 20 us whatever its size, more than copying a brick, so the bricks go in as fewer
        blocks, each tiled exactly by bricks: stacks of consecutive bricks along z, joined with
        the stacks beside them along y that span the same z (a narrow band around a torus at
        512 x 512 x 171, in batches of 4096: 15,512 bricks, 3,984 stacks, 2,224 blocks)."""
        dims = np.asarray(dims)
        origins = np.asarray(origins)
        if not len(origins):
            return
        starts = column_starts(origins)
        starts[1:] |= origins[1:, 2] != origins[:-1, 2] + BRICK
        first = np.flatnonzero(starts)
        length = np.diff(np.append(first, len(origins)))
        o = origins[first]
        order = np.lexsort((o[:, 1], length, o[:, 2], o[:, 0]))  # by x, z, length, then y
        joins = np.zeros(len(order), bool)  # stack order[i] continues order[i - 1]'s block along y
        a, b = order[:-1], order[1:]
        joins[1:] = ((o[a, 0] == o[b, 0]) & (o[a, 2] == o[b, 2]) & (length[a] == length[b])
                     & (o[b, 1] == o[a, 1] + BRICK))
        blocks = np.split(order, np.flatnonzero(~joins)[1:])
        for stacks in blocks:
            n = int(length[stacks[0]])
            along_z = [bricks[f] if n == 1 else np.concatenate(bricks[f:f + n], axis=2) for f in first[stacks]]
            block = along_z[0] if len(along_z) == 1 else np.concatenate(along_z, axis=1)  # [x, y, z(, 3)]
            at = o[stacks[0]]
            ext = np.minimum(block.shape[:3], dims - at)
            self.add_block(name, block[:ext[0], :ext[1], :ext[2]], at, keep_all)

    @property
    def active_voxels(self) -> int:
        return int(self.grids["density"].activeVoxelCount()) if "density" in self.grids else \
            int(next(iter(self.grids.values())).activeVoxelCount())
