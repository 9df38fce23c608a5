"""The one brick-to-tree writer: blocks of baked channels copied into OpenVDB grids.

Every sparse, streamed and shaped bake ends here, so that they fill trees the same way:
`copyFromArray(array, ijk, tolerance)` maps array[i, j, k] to voxel ijk + (i, j, k) ([x, y, z]);
a negative tolerance keeps every voxel active, also those equal to the background; a tolerance
of 0 leaves the voxels equal to the background inactive (how trimmed and level-set channels
drop what lies outside).
"""

from __future__ import annotations

import numpy as np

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
            bg = float(background.get(name, 0.0))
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
        far faces of a grid of `dims` voxels are cut to the grid. Consecutive bricks that
        continue one another along z go in as one block: a copyFromArray call costs about 10 us
        whatever its size, more than copying a brick (a narrow band around a torus at 512^3:
        15,512 bricks in 3,984 runs)."""
        dims = np.asarray(dims)
        origins = np.asarray(origins)
        starts = column_starts(origins)
        starts[1:] |= origins[1:, 2] != origins[:-1, 2] + BRICK
        bounds = list(np.flatnonzero(starts)) + [len(origins)]
        for first, end in zip(bounds[:-1], bounds[1:]):
            o = origins[first]
            run = bricks[first] if end - first == 1 else \
                np.concatenate(bricks[first:end], axis=2)  # [x, y, z(, 3)] of the whole run
            ext = np.minimum(run.shape[:3], dims - o)
            self.add_block(name, run[:ext[0], :ext[1], :ext[2]], o, keep_all)

    @property
    def active_voxels(self) -> int:
        return int(self.grids["density"].activeVoxelCount()) if "density" in self.grids else \
            int(next(iter(self.grids.values())).activeVoxelCount())
