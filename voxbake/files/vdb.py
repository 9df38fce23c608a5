"""Writing grids as OpenVDB files."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from voxbake.version import __version__
from voxbake.files.atomic import atomic_output, check_output_path
from voxbake.files.half import check_half_range
from voxbake.files.verify import vdb_verifier
from voxbake.errors import OutputError, ParameterError
from voxbake.domain.grid import Grid
from voxbake.openvdb_binding import vdb

GRID_CLASSES = {"fog": vdb.GridClass.FOG_VOLUME, "level_set": vdb.GridClass.LEVEL_SET,
                "unknown": vdb.GridClass.UNKNOWN}
# Non-negative scalars that Houdini's and Blender's volume shaders read by these names
FOG_GRIDS = ("density", "temperature", "flame")


def conventional_class(name: str, vector: bool = False) -> str:
    """The grid class a DCC tool expects of grid `name`: a level set for "surface", a fog
    volume for the non-negative density, temperature and flame, unknown for the rest (colour
    Cd, vectors such as vel and N, a signed pattern)."""
    if name == "surface":
        return "level_set"
    return "fog" if name in FOG_GRIDS and not vector else "unknown"


@dataclasses.dataclass
class VolumeGrid:
    """One named grid to write: float32 `values` indexed [x, y, z] (nx, ny, nz), or
    [x, y, z, c] with c = 3 for a Vec3 grid, on `grid` (dense: every voxel active); or an
    OpenVDB `tree` already filled in `grid`'s index space (sparse and streamed bakes)."""

    name: str
    values: np.ndarray | None
    grid: Grid
    grid_class: str = "fog"
    background: float = 0.0
    metadata: dict[str, Any] = dataclasses.field(default_factory=dict)
    tree: object = None
    max_abs: float | None = None  # the largest |value| of `tree`, where known (voxbake.bake.trees)
    finite: bool = False  # `values` known finite (a bake checked them): write_vdb need not look again


def _json_finite(value) -> bool:
    """Whether every number in a JSON-like value is finite."""
    if isinstance(value, dict):
        return all(_json_finite(v) for v in value.values())
    if isinstance(value, (list, tuple)):
        return all(_json_finite(v) for v in value)
    return not isinstance(value, float) or math.isfinite(value)


def _max_abs(v: VolumeGrid) -> float:
    """The largest |value| the file will hold for `v`, the background (inactive voxels) included."""
    if v.tree is None:
        values = np.asarray(v.values)
        return float(np.abs(values).max()) if values.size else 0.0
    if v.max_abs is not None:
        return max(float(v.max_abs), abs(float(v.background)))
    if isinstance(v.tree, vdb.FloatGrid):
        active = max(abs(float(x)) for x in v.tree.evalMinMax()) if v.tree.activeVoxelCount() else 0.0
        return max(active, abs(float(v.tree.background)))
    raise ParameterError(f"grid {v.name!r}: half floats need the range of its values, which an OpenVDB "
                         "vector tree does not give: set the VolumeGrid's max_abs")


def transform_for(grid: Grid):
    """OpenVDB linear transform: index (i, j, k) -> origin + (i, j, k) * voxel_size.
    OpenVDB matrices take row vectors, so the translation is the last row."""
    s = grid.voxel_size
    ox, oy, oz = grid.origin
    return vdb.createLinearTransform([[s, 0, 0, 0], [0, s, 0, 0], [0, 0, s, 0], [ox, oy, oz, 1]])


def _to_vdb(v: VolumeGrid, half: bool):
    out = _tree(v) if v.tree is None else v.tree
    out.name = v.name
    out.transform = transform_for(v.grid)
    out.gridClass = GRID_CLASSES[v.grid_class]
    out.saveFloatAsHalf = bool(half)
    for key, value in v.metadata.items():
        out[key] = value
    return out


def _tree(v: VolumeGrid):
    values = np.asarray(v.values)
    if values.shape[:3] != tuple(v.grid.dims):
        raise ParameterError(f"grid {v.name!r}: values of shape {values.shape} do not match the "
                             f"grid's [x, y, z] dims {v.grid.dims}")
    if values.ndim == 3:
        out = vdb.FloatGrid(float(v.background))
    elif values.ndim == 4 and values.shape[3] == 3:
        out = vdb.Vec3SGrid((v.background,) * 3)
    else:
        raise ParameterError(f"grid {v.name!r}: values must be (nx, ny, nz) or (nx, ny, nz, 3)")
    # copyFromArray maps array[i, j, k] to voxel (i, j, k): the [x, y, z] order of our arrays.
    # A negative tolerance keeps every voxel active, also those equal to the background.
    tolerance = -1.0 if values.ndim == 3 else (-1.0, -1.0, -1.0)
    # contiguous: the binding misreads some strided views (sliced arrays)
    out.copyFromArray(np.ascontiguousarray(values, dtype=np.float32), (0, 0, 0), tolerance)
    return out


def finite_float32(value) -> bool:
    """Whether `value` (a number, or the components of a vector) is finite as the float32 a
    grid holds: 1e39 becomes inf there, and an int past float64 raised OverflowError."""
    try:
        with np.errstate(over="ignore", invalid="ignore"):
            return bool(np.isfinite(np.asarray(value, dtype=np.float64).astype(np.float32)).all())
    except (TypeError, ValueError, OverflowError):
        return False


def write_vdb(path, grids: list[VolumeGrid], parameters: dict[str, Any] | None = None,
              half: bool = False) -> Path:
    """Write `grids` into one .vdb file atomically (blosc-compressed, as OpenVDB writes by
    default; `half` stores float grids as 16-bit floats). File metadata: generator, voxbake
    version and `parameters` (as JSON, and seed on its own when present). Returns the path."""
    path = check_output_path(path, (".vdb",))
    if not grids:
        raise ParameterError("nothing to write: no grids")
    names = [g.name for g in grids]
    if len(set(names)) != len(names):
        raise ParameterError(f"grid names must be unique, got {names}")
    for g in grids:  # OpenVDB stores NaN and inf as they are (a NaN voxel even drops out of the active set)
        background = g.tree.background if g.tree is not None else g.background
        if not finite_float32(background):
            raise ParameterError(f"grid {g.name!r}: background = {background!r} must be a finite float32 number; "
                                 "nothing was written")
        if g.tree is None and np.iscomplexobj(g.values):  # its real part alone would be written
            raise ParameterError(f"grid {g.name!r}: values must be real numbers, got {np.asarray(g.values).dtype}")
        if g.tree is None and not g.finite:
            with np.errstate(over="ignore", invalid="ignore"):  # what the file will hold: float32
                stored = np.asarray(g.values, dtype=np.float32)
            if not np.isfinite(stored).all():
                bad = int(np.count_nonzero(~np.isfinite(stored)))
                raise ParameterError(f"grid {g.name!r}: {bad:,} values are not finite as float32 (NaN, inf, or "
                                     "past 3.4e38); nothing was written")
    if parameters and not _json_finite(parameters):
        raise ParameterError("parameters: a value is not a finite number (NaN or inf), which JSON cannot hold")
    if half:
        for g in grids:
            check_half_range(f"grid {g.name!r}", _max_abs(g))
    vdb_grids = [_to_vdb(g, half) for g in grids]
    meta: dict[str, Any] = {"generator": "voxbake", "voxbake_version": __version__}
    if parameters:
        meta["parameters"] = json.dumps(parameters, sort_keys=True)
        if "seed" in parameters:
            meta["seed"] = int(parameters["seed"])
    # OpenVDB's writer does not report a full disk: the file is read back before it is renamed
    with atomic_output(path, verify=vdb_verifier(names)) as tmp:
        try:
            vdb.write(str(tmp), grids=vdb_grids, metadata=meta)
        except (RuntimeError, ValueError) as err:
            raise OutputError(f"{path}: writing failed ({err})") from None
    return path
