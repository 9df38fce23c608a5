"""Grids: world-space bounds sampled by cubic voxels.

Sampling is cell-centred: the grid covers ``[bounds_min, bounds_min + dims * voxel_size]`` and
voxel (i, j, k) (x, y, z) is sampled at its centre ``origin + (i, j, k) * voxel_size`` with
``origin = bounds_min + voxel_size / 2``. That is also the OpenVDB transform written into every
file (scale = voxel size, translation = origin), so index (i, j, k) lands where it was baked.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from voxbake.checks import is_integer, is_number, positive_number
from voxbake.errors import ParameterError

MAX_DIM = 1 << 20  # voxels along one axis; far beyond any memory, but keeps int32 indices safe
# OpenVDB refuses a linear transform whose determinant (voxel size cubed) is below 3e-15
# ("ArithmeticError: Tried to initialize an affine transform from a nearly singular matrix"):
# measured, 1.4422495e-05 fails and 1.4422496e-05 passes. Voxels this small cannot be stored.
MIN_VOXEL_SIZE = 1.5e-5
# World coordinates beyond 1e15: float64 no longer holds a fraction finer than 1/8 there (at
# 1e30 a grid's voxel centres all rounded to the same numbers and bakes came out empty).
MAX_COORDINATE = 1e15
# A voxel must span at least 2^20 float64 steps of its coordinates, so that its centre
# bounds_min + (i + 1/2) voxel size is known to a millionth of a voxel.
_MIN_VOXEL_ULPS = float(1 << 20)


def _triple(name: str, value) -> tuple[float, float, float]:
    # a sequence of numbers: a string's characters, a set's or a dict's keys are no coordinates
    if isinstance(value, (str, bytes, set, frozenset, dict)) or \
            any(isinstance(v, (bool, np.bool_, str, bytes)) for v in (value if isinstance(value, (list, tuple,
                                                                                          np.ndarray)) else ())):
        raise ParameterError(f"{name} = {value!r} must be three numbers (x, y, z)")
    try:
        items = tuple(float(v) for v in value)
    except (TypeError, ValueError, OverflowError):  # OverflowError: an int past float64
        raise ParameterError(f"{name} = {value!r} must be three numbers (x, y, z)") from None
    if len(items) != 3 or not all(math.isfinite(v) for v in items):
        raise ParameterError(f"{name} = {value!r} must be three finite numbers (x, y, z)")
    return items


@dataclasses.dataclass(frozen=True)
class Grid:
    """A box of `dims` (nx, ny, nz) cubic voxels of edge `voxel_size` (world units) whose
    lower corner is `bounds_min`. Arrays on it are indexed [x, y, z]."""

    bounds_min: tuple[float, float, float]
    voxel_size: float
    dims: tuple[int, int, int]

    def __post_init__(self):
        # built directly, a grid gets the checks from_bounds makes (a negative voxel baked a
        # mirrored grid, dims past MAX_DIM or coordinates past 1e15 baked, a NaN voxel failed
        # deep inside); the fields are normalised to Python floats and ints
        lo = _triple("bounds min", self.bounds_min)
        size = self.voxel_size
        if not is_number(size) or size < MIN_VOXEL_SIZE:
            raise ParameterError(f"voxel size = {size!r} must be a finite number >= {MIN_VOXEL_SIZE:g} (world units)")
        dims = self.dims
        if isinstance(dims, (str, bytes)) or not hasattr(dims, "__len__") or len(dims) != 3 or not all(
                is_integer(n) and 1 <= n <= MAX_DIM for n in dims):
            raise ParameterError(f"dims = {dims!r} must be three integers in 1..{MAX_DIM} (nx, ny, nz)")
        size, dims = float(size), tuple(int(n) for n in dims)
        far = tuple(l + n * size for l, n in zip(lo, dims))
        if max(abs(v) for v in lo + far) > MAX_COORDINATE:
            raise ParameterError(f"a grid from {lo} to {far}: world coordinates must lie within +-{MAX_COORDINATE:g} "
                                 "(float64 keeps no useful fraction beyond)")
        ulp = max(math.ulp(v) for v in lo + far)
        if size < _MIN_VOXEL_ULPS * ulp:
            raise ParameterError(f"voxel size = {size:g} is too small for a grid this far from the origin: it must "
                                 f"be at least {_MIN_VOXEL_ULPS * ulp:.3g} there to place voxel centres exactly")
        object.__setattr__(self, "bounds_min", lo)
        object.__setattr__(self, "voxel_size", size)
        object.__setattr__(self, "dims", dims)

    @classmethod
    def from_bounds(cls, bounds_min, bounds_max, *, resolution: int | None = None,
                    voxel_size: float | None = None) -> "Grid":
        """A grid over [bounds_min, bounds_max] (world units) with either `resolution` voxels
        along the longest axis or voxels of edge `voxel_size`. Each axis gets
        ceil(extent / voxel_size) voxels, so the grid may end up to one voxel past bounds_max."""
        lo, hi = _triple("bounds min", bounds_min), _triple("bounds max", bounds_max)
        extent = [h - l for l, h in zip(lo, hi)]
        if min(extent) <= 0:
            raise ParameterError(f"bounds must have positive extent on every axis, got "
                                 f"min {lo} max {hi} (extent {tuple(extent)})")
        if (resolution is None) == (voxel_size is None):
            raise ParameterError("give exactly one of resolution and voxel size")
        if resolution is not None:
            if isinstance(resolution, bool) or not isinstance(resolution, (int, np.integer)) or not \
                    1 <= resolution <= MAX_DIM:
                raise ParameterError(f"resolution = {resolution!r} must be an integer >= 1 and at most {MAX_DIM}")
            voxel_size = max(extent) / int(resolution)
        else:
            voxel_size = positive_number("voxel size", voxel_size)  # numpy's scalars too; not 10**400
        if max(abs(v) for v in lo + hi) > MAX_COORDINATE:
            raise ParameterError(f"bounds min {lo} max {hi}: world coordinates must lie within "
                                 f"+-{MAX_COORDINATE:g} (float64 keeps no useful fraction beyond)")
        if voxel_size < MIN_VOXEL_SIZE:
            raise ParameterError(f"voxel size = {voxel_size:g} is below {MIN_VOXEL_SIZE:g} world units, the "
                                 "smallest OpenVDB can store (its transform needs voxel size^3 > 3e-15); "
                                 "scale the scene up or use fewer voxels")
        ulp = max(math.ulp(v) for v in lo + hi)  # (the grid's far corner, past hi, is checked on construction)
        if voxel_size < _MIN_VOXEL_ULPS * ulp:
            raise ParameterError(f"voxel size = {voxel_size:g} is too small for bounds this far from the "
                                 f"origin ({max(abs(v) for v in lo + hi):g}): it must be at least "
                                 f"{_MIN_VOXEL_ULPS * ulp:.3g} there to place voxel centres exactly")
        # A relative slack so that extent / voxel_size = 63.99999999 still counts as 64.
        dims = tuple(max(1, math.ceil(e / voxel_size - 1e-9)) for e in extent)
        if max(dims) > MAX_DIM:
            raise ParameterError(f"grid of {dims} voxels exceeds {MAX_DIM} along an axis")
        # whole voxels may end past bounds_max: the grid's own far corner must stay in range too
        # (a voxel of 1e20 put the first voxel's centre at 5e19, whose fraction float64 lost)
        far = tuple(l + n * voxel_size for l, n in zip(lo, dims))
        if not all(math.isfinite(v) and abs(v) <= MAX_COORDINATE for v in far):
            raise ParameterError(f"voxel size = {voxel_size:g}: the grid's voxels reach {far}, past "
                                 f"+-{MAX_COORDINATE:g} (float64 keeps no useful fraction beyond); use smaller voxels")
        return cls(lo, voxel_size, dims)  # __post_init__ checks its voxels against its far corner's ulp

    @property
    def origin(self) -> tuple[float, float, float]:
        """World position of the centre of voxel (0, 0, 0)."""
        return tuple(b + 0.5 * self.voxel_size for b in self.bounds_min)

    @property
    def bounds_max(self) -> tuple[float, float, float]:
        return tuple(b + n * self.voxel_size for b, n in zip(self.bounds_min, self.dims))

    @property
    def voxel_count(self) -> int:
        return self.dims[0] * self.dims[1] * self.dims[2]

    def world_points(self, index_min=(0, 0, 0), dims=None) -> np.ndarray:
        """Voxel centres of a block as float32 (nx, ny, nz, 3), computed as the kernels do:
        float32(index) * voxel_size + origin in float32, rounding after each operation."""
        dims = self.dims if dims is None else dims
        axes = []
        for a in range(3):
            idx = np.arange(index_min[a], index_min[a] + dims[a]).astype(np.float32)
            axes.append(idx * np.float32(self.voxel_size) + np.float32(self.origin[a]))
        x, y, z = np.meshgrid(*axes, indexing="ij")
        return np.stack([x, y, z], axis=-1)

    def to_dict(self) -> dict:
        return {"bounds_min": list(self.bounds_min), "bounds_max": list(self.bounds_max),
                "voxel_size": self.voxel_size, "dims": list(self.dims)}
