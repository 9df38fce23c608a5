"""Writing grids as OpenVDB files."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from voxbake.version import __version__
from voxbake.checks import is_number, plain_python, real_field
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

    def __post_init__(self):
        # Checked here, where the grid is described, not as the binding's bare TypeError or
        # KeyError half way through write_vdb (an empty name even wrote a damaged file).
        if not isinstance(self.name, str) or not self.name.strip() or "\0" in self.name:
            raise ParameterError(f"a grid's name must be a non-blank string, got {self.name!r}")
        if not isinstance(self.grid, Grid):
            raise ParameterError(f"grid {self.name!r}: grid must be a voxbake Grid, got {type(self.grid).__name__}")
        if not isinstance(self.grid_class, str) or self.grid_class not in GRID_CLASSES:
            raise ParameterError(f"grid {self.name!r}: grid_class = {self.grid_class!r} must be one of "
                                 f"{', '.join(GRID_CLASSES)}")
        if (self.values is None) == (self.tree is None):
            raise ParameterError(f"grid {self.name!r}: give either values (an array) or an OpenVDB tree, not "
                                 f"{'both' if self.tree is not None else 'neither'}")
        if self.tree is not None and not isinstance(self.tree, (vdb.FloatGrid, vdb.Vec3SGrid)):
            raise ParameterError(f"grid {self.name!r}: tree must be an OpenVDB FloatGrid or Vec3SGrid, got "
                                 f"{type(self.tree).__name__}")
        if self.values is not None:  # complex: its real part alone would be written
            self.values = real_field(f"grid {self.name!r}: values", self.values, None)
        if self.max_abs is not None and not (is_number(self.max_abs) and self.max_abs >= 0):
            raise ParameterError(f"grid {self.name!r}: max_abs = {self.max_abs!r} must be a number >= 0, or None")
        if not isinstance(self.finite, (bool, np.bool_)):
            raise ParameterError(f"grid {self.name!r}: finite = {self.finite!r} must be True or False")
        if not isinstance(self.metadata, dict):
            raise ParameterError(f"grid {self.name!r}: metadata must be a dict of names to values, got "
                                 f"{type(self.metadata).__name__}")
        self.metadata = {key: _metadata_value(self.name, key, value) for key, value in self.metadata.items()}


# Grid metadata that OpenVDB itself writes or reads (the grid's name and class, its value type,
# the file's statistics): a user's value under one of these names would override the grid's own
# ("class") or leave a file whose grid is named otherwise ("name")
RESERVED_METADATA = ("name", "class", "value_type", "vector_type", "is_saved_as_half_float", "is_local_space",
                     "file_bbox_min", "file_bbox_max", "file_compression", "file_mem_bytes", "file_voxel_count",
                     "file_delayed_load")


def _metadata_value(grid_name: str, key, value):
    """`value` as OpenVDB grid metadata takes it (str, bool, int, float, or a vector of 2-4
    numbers or a 4x4 matrix), numpy's scalars and arrays as Python's; refused where the binding
    would refuse it, where it would drop it (None removes a name), where a number is not
    finite, and under a name OpenVDB reserves (RESERVED_METADATA)."""
    if not isinstance(key, str) or not key.strip():
        raise ParameterError(f"grid {grid_name!r}: metadata names must be non-blank strings, got {key!r}")
    if key in RESERVED_METADATA:
        raise ParameterError(f"grid {grid_name!r}: metadata {key!r} is a name OpenVDB reserves "
                             f"({', '.join(RESERVED_METADATA)}); give the grid's name and class as its fields")
    plain = plain_python(value)
    if plain is None:
        raise ParameterError(f"grid {grid_name!r}: metadata {key!r} = None would not be written; leave the name out")
    if not _json_finite(plain):
        raise ParameterError(f"grid {grid_name!r}: metadata {key!r} = {value!r} is not a finite number")
    try:
        vdb.FloatGrid()[key] = plain  # the binding's own rule for what metadata may hold
    except (TypeError, ValueError, OverflowError):
        raise ParameterError(f"grid {grid_name!r}: metadata {key!r} = {value!r} must be a string, bool, int, "
                             "float, a vector of 2 to 4 numbers or a 4x4 matrix") from None
    return plain


def _json_finite(value) -> bool:
    """Whether every number in a JSON-like value is finite."""
    if isinstance(value, dict):
        return all(_json_finite(v) for v in value.values())
    if isinstance(value, (list, tuple)):
        return all(_json_finite(v) for v in value)
    return not isinstance(value, (float, np.floating)) or math.isfinite(value)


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
