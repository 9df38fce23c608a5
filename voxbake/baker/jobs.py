"""Whole jobs: bake a noise on a grid and write every requested file."""

from __future__ import annotations

from pathlib import Path

from voxbake.baker.atomic import check_output_path
from voxbake.baker.dense import DenseBake, bake_dense
from voxbake.baker.grid import Grid
from voxbake.baker.noise import NoiseSpec
from voxbake.baker.runtime import Runtime
from voxbake.baker.vdb import VolumeGrid, write_vdb

OUTPUT_SUFFIXES = (".vdb",)


def bake_to_files(spec: NoiseSpec, grid: Grid, outputs: list, *, grid_name: str = "density",
                  gradient: bool = False, runtime: Runtime | None = None) -> tuple[DenseBake, list[Path]]:
    """Dense-bake `spec` on `grid` and write it to every path in `outputs` (a fog volume named
    `grid_name`, plus a Vec3 grid "gradient" when asked). Paths are checked before the bake."""
    paths = [check_output_path(p, OUTPUT_SUFFIXES) for p in outputs]
    result = bake_dense(spec, grid, gradient=gradient, runtime=runtime)
    grids = [VolumeGrid(grid_name, result.values, grid,
                        metadata={"noise": spec.noise, "fractal": spec.fractal})]
    if gradient:
        grids.append(VolumeGrid("gradient", result.gradient, grid))
    params = {**spec.to_dict(), "grid": grid.to_dict()}
    return result, [write_vdb(p, grids, params) for p in paths]
