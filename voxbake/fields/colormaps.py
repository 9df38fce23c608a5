"""Colour ramps: the named maps of the classic textures and user ramps from control points.

A ramp is a list of stops (position in [0, 1], (r, g, b) linear RGB in [0, 1]); colours are
linear in linear RGB between stops and held beyond the ends; `bands` quantizes the position
into equal steps first (each step takes the colour at its middle). The kernels evaluate the
same rule as a sum of each segment's slope times the part of it below the position
(vb_colormap in kernels/vb_texture_shades.h), within float32 rounding of it; `evaluate` is the
rule itself in numpy (np.interp), which the tests hold the kernels to.
"""

from __future__ import annotations

import dataclasses
import math
import numbers

import numpy as np

from voxbake.errors import ParameterError


@dataclasses.dataclass(frozen=True)
class Colormap:
    name: str
    stops: tuple  # ((position, (r, g, b)), ...)
    bands: int = 0
    description: str = ""

    def __post_init__(self):
        """The ramp rules, however the map was made: at least 2 stops (the kernels read a ramp's
        last segment), finite positions rising strictly within [0, 1] as the device's float32
        sees them, colours in [0, 1], bands an integer in 0..256. A stop's -0.0 is kept as 0.0:
        ramps equal as numbers are then equal bit for bit, so the bakes of two equal ramps are
        too (a kept program and stops serve both)."""
        try:
            stops = [(p, tuple(rgb)) for p, rgb in self.stops]  # once: an iterator is read once
            if any(isinstance(v, bool) for p, rgb in stops for v in (p, *rgb)):
                raise TypeError  # true is not 1.0 in a ramp
            rows = [(float(p), *(float(c) for c in rgb)) for p, rgb in stops]
        except (TypeError, ValueError):
            raise ParameterError(f"colormap {self.name!r}: stops must be (position, (r, g, b)) numbers") from None
        if len(rows) < 2 or any(len(r) != 4 for r in rows):
            raise ParameterError(f"colormap {self.name!r} needs at least 2 stops of a position and (r, g, b)")
        object.__setattr__(self, "stops", tuple((r[0] + 0.0, tuple(c + 0.0 for c in r[1:])) for r in rows))
        if not all(math.isfinite(v) for r in rows for v in r):
            raise ParameterError(f"colormap {self.name!r}: stops must be finite")
        positions = np.array([r[0] for r in rows], dtype=np.float32)
        if not (np.all(np.diff(positions) > 0) and positions[0] >= 0 and positions[-1] <= 1):
            raise ParameterError(f"colormap {self.name!r}: positions must rise strictly within [0, 1] (as float32), "
                                 f"got {[r[0] for r in rows]}")
        if any(not 0 <= c <= 1 for r in rows for c in r[1:]):
            raise ParameterError(f"colormap {self.name!r}: colours must lie in [0, 1] (linear RGB)")
        bands = self.bands
        if isinstance(bands, bool) or not isinstance(bands, numbers.Integral) or not 0 <= bands <= 256:
            raise ParameterError(f"bands = {bands!r} must be an integer in 0..256 (0: smooth)")
        if not np.isfinite(self.device_stops()).all():
            raise ParameterError(f"colormap {self.name!r}: two stops are too close for float32 (a colour changes by "
                                 f"more than 3.4e38 per unit of position between them): {[r[0] for r in rows]}")

    @property
    def gray(self) -> bool:
        """Whether every stop's r, g and b are the same float32, bit for bit (0.0 and -0.0
        differ): then every colour's are too (the kernels' sums of the three channels are the
        same operations on the same values)."""
        bits = self.device_stops()[:len(self.stops), 1:4].view(np.uint32)
        return bool(np.all(bits == bits[:, :1]))

    def device_stops(self) -> np.ndarray:
        """What the kernels read (vb_colormap): the stops (position, r, g, b) as float32, then each
        segment's slopes (0, dr, dg, db per unit of position, from those float32 values)."""
        stops = np.array([[p, *rgb] for p, rgb in self.stops], dtype=np.float32)
        rise = np.diff(stops.astype(np.float64), axis=0)
        slopes = np.zeros_like(rise)
        slopes[:, 1:] = rise[:, 1:] / rise[:, :1]
        with np.errstate(over="ignore"):  # too steep for float32: inf, refused by __post_init__
            return np.concatenate([stops, slopes.astype(np.float32)])


def _map(name, description, stops, bands=0):
    return Colormap(name, tuple((float(p), tuple(float(c) for c in rgb)) for p, rgb in stops), bands, description)


COLORMAPS = {m.name: m for m in (
    _map("gray", "black to white ramp", [(0, (0, 0, 0)), (1, (1, 1, 1))]),
    _map("bozo", "Perlin's Bozo: bands of saturated colour", [
        (0.0, (0.9, 0.1, 0.1)), (0.25, (1.0, 0.8, 0.1)), (0.5, (0.1, 0.6, 0.2)),
        (0.75, (0.1, 0.3, 0.9)), (1.0, (0.6, 0.1, 0.7))], bands=8),
    _map("wood", "Woodmap: brown earlywood to tan latewood, sharp at the ring boundary", [
        (0.0, (0.36, 0.18, 0.07)), (0.55, (0.55, 0.32, 0.14)), (0.8, (0.80, 0.60, 0.36)),
        (0.95, (0.86, 0.68, 0.44)), (1.0, (0.36, 0.18, 0.07))]),
    _map("marble", "white stone with dark grey-blue veins", [
        (0.0, (0.92, 0.92, 0.90)), (0.42, (0.86, 0.86, 0.85)), (0.5, (0.18, 0.20, 0.26)),
        (0.58, (0.80, 0.80, 0.80)), (1.0, (0.92, 0.92, 0.90))]),
    _map("fire", "black, red, orange, yellow, white", [
        (0.0, (0, 0, 0)), (0.3, (0.6, 0.05, 0.0)), (0.55, (1.0, 0.35, 0.0)), (0.8, (1.0, 0.8, 0.1)),
        (1.0, (1.0, 1.0, 0.9))]),
    _map("flesh", "pale pinks to deep red", [
        (0.0, (0.55, 0.18, 0.18)), (0.4, (0.85, 0.52, 0.47)), (0.75, (0.95, 0.72, 0.66)),
        (1.0, (1.0, 0.86, 0.80))]),
    _map("planet", "deep sea, shallows, beach, lowland, highland, rock, snow", [
        (0.0, (0.02, 0.05, 0.25)), (0.48, (0.05, 0.25, 0.55)), (0.5, (0.85, 0.80, 0.55)),
        (0.53, (0.15, 0.45, 0.12)), (0.7, (0.35, 0.32, 0.15)), (0.85, (0.45, 0.40, 0.38)),
        (0.92, (0.95, 0.95, 0.97)), (1.0, (1.0, 1.0, 1.0))]),
    _map("water", "deep blue troughs to pale green-white crests", [
        (0.0, (0.01, 0.05, 0.15)), (0.5, (0.03, 0.20, 0.40)), (0.8, (0.20, 0.50, 0.60)),
        (1.0, (0.85, 0.95, 0.95))]),
    _map("cheese", "holes dark, cheese pale yellow", [(0.0, (0.10, 0.08, 0.02)), (1.0, (0.98, 0.86, 0.40))]),
)}


def from_control_points(points, name: str = "custom", bands: int = 0) -> Colormap:
    """A user ramp from [[position, r, g, b], ...] (a preset's colormap table)."""
    try:
        points = [tuple(p) for p in points]  # once: an iterator is read once
        if any(isinstance(v, bool) for p in points for v in p):
            raise TypeError  # true is not 1.0 in a ramp
        rows = [tuple(float(v) for v in p) for p in points]
    except (TypeError, ValueError):
        raise ParameterError("colormap control points must be [position, r, g, b] numbers") from None
    if len(rows) < 2 or any(len(r) != 4 for r in rows):
        raise ParameterError("a colormap needs at least 2 control points of [position, r, g, b]")
    return Colormap(name, tuple((r[0], r[1:]) for r in rows), bands, "user control points")


def get_colormap(name_or_map) -> Colormap:
    """A Colormap from itself, a name of COLORMAPS, or control points [[position, r, g, b], ...]."""
    if isinstance(name_or_map, Colormap):
        return name_or_map
    if isinstance(name_or_map, (list, tuple)):
        return from_control_points(name_or_map)
    if not isinstance(name_or_map, str):
        raise ParameterError(f"colormap must be a name ({', '.join(COLORMAPS)}) or a list of [position, r, g, b] "
                             f"control points, got {type(name_or_map).__name__} {name_or_map!r}")
    if name_or_map not in COLORMAPS:
        raise ParameterError(f"colormap = {name_or_map!r} is unknown; one of {', '.join(COLORMAPS)}")
    return COLORMAPS[name_or_map]


def evaluate(cmap, t) -> np.ndarray:
    """Colours (..., 3) float32 of positions `t`, by the ramp's rule (the kernels' within float32
    rounding; a NaN position gives NaN here, the last colour there)."""
    cmap = get_colormap(cmap)
    t = np.asarray(t, dtype=np.float32)
    if cmap.bands:
        b = np.float32(cmap.bands)
        t = ((np.floor(t * b) + np.float32(0.5)) * (np.float32(1) / b)).astype(np.float32)
    pos = np.array([p for p, _ in cmap.stops], dtype=np.float32)
    rgb = np.array([c for _, c in cmap.stops], dtype=np.float32)
    return np.stack([np.interp(t, pos, rgb[:, k]) for k in range(3)], axis=-1).astype(np.float32)
