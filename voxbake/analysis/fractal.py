"""Box-counting fractal dimension of sets given as boolean arrays (2D or 3D)."""

from __future__ import annotations

import dataclasses

import numpy as np

from voxbake.checks import integer_in
from voxbake.analysis.spectrum import fit_loglog_slope
from voxbake.errors import ParameterError


@dataclasses.dataclass(frozen=True)
class BoxCount:
    dimension: float  # D from N(s) ~ s^-D, fitted over the box sizes
    stderr: float
    sizes: tuple      # box edges in samples
    counts: tuple     # occupied boxes at each size


def box_count(mask: np.ndarray, sizes=None) -> BoxCount:
    """D = -slope of log N(s) against log s, N(s) the number of boxes of edge s (samples)
    that hold any set element; sizes default to powers of two from 1 to 1/8 of the shortest
    side (the largest boxes see too few of them to count)."""
    mask = np.asarray(mask, dtype=bool)
    if mask.ndim not in (2, 3) or not mask.any():
        raise ParameterError("box counting needs a non-empty 2D or 3D boolean set")
    if sizes is None:
        sizes, s = [], 1
        while s <= min(mask.shape) // 8:
            sizes.append(s)
            s *= 2
    else:  # box edges in samples: whole, positive, distinct (0 divided by zero, equal ones a singular fit)
        if isinstance(sizes, (str, bytes)) or not hasattr(sizes, "__iter__"):
            raise ParameterError(f"sizes = {sizes!r} must be box edges in samples")
        sizes = [integer_in("box size", s, 1, min(mask.shape)) for s in sizes]
        if len(set(sizes)) != len(sizes):
            raise ParameterError(f"sizes = {sizes!r} must be distinct box edges")
    if len(sizes) < 3:
        raise ParameterError(f"a set of shape {mask.shape} is too small for 3 box sizes")
    counts = []
    for s in sizes:
        padded = np.pad(mask, [(0, -n % s) for n in mask.shape])
        shape = []
        for n in padded.shape:
            shape += [n // s, s]
        blocks = padded.reshape(shape).any(axis=tuple(range(1, 2 * mask.ndim, 2)))
        counts.append(int(blocks.sum()))
    fit = fit_loglog_slope(np.array(sizes, float), np.array(counts, float))
    return BoxCount(-fit.slope, fit.stderr, tuple(sizes), tuple(counts))


def level_crossings(field: np.ndarray, level: float) -> np.ndarray:
    """The samples where the field crosses `level` towards a neighbour along some axis: the
    isosurface (3D) or isoline (2D) as a set."""
    above = np.asarray(field) > level
    out = np.zeros(above.shape, dtype=bool)
    for axis in range(above.ndim):
        diff = np.diff(above, axis=axis)
        lo = [slice(None)] * above.ndim
        lo[axis] = slice(0, -1)
        out[tuple(lo)] |= diff
    return out
