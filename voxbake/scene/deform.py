"""Deformers: animate a rest-pose mesh over frames. Each maps rest points (N, 3) and a phase
t in [0, 1] (frame / (frames - 1)) to deformed points; t = 0 is the rest pose itself."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from voxbake.errors import ParameterError
from voxbake.fields.registry import Param


def _extent(points):
    lo, hi = points.min(axis=0), points.max(axis=0)
    return lo, np.maximum(hi - lo, 1e-12)


def twist(points, t, amount):
    """Rotate about z by amount * t radians at the top, growing linearly from the bottom."""
    lo, size = _extent(points)
    a = amount * t * (points[:, 2] - lo[2]) / size[2]
    c, s = np.cos(a), np.sin(a)
    return np.stack([c * points[:, 0] - s * points[:, 1], s * points[:, 0] + c * points[:, 1], points[:, 2]], 1)


def bend(points, t, amount):
    """Bend the x extent around the y axis into an arc of amount * t radians."""
    lo, size = _extent(points)
    angle = amount * t
    if abs(angle) < 1e-9:
        return points.copy()
    radius = size[0] / angle
    centre_x = lo[0] + size[0] / 2
    theta = (points[:, 0] - centre_x) / radius
    r = radius - points[:, 2]
    return np.stack([centre_x + r * np.sin(theta), points[:, 1], radius - r * np.cos(theta)], 1)


def taper(points, t, amount):
    """Scale x and y by 1 + amount * t * (height - 1/2) along z."""
    lo, size = _extent(points)
    k = 1 + amount * t * ((points[:, 2] - lo[2]) / size[2] - 0.5)
    return np.stack([points[:, 0] * k, points[:, 1] * k, points[:, 2]], 1)


def squash(points, t, amount):
    """Squash and stretch: z scaled by 1 + amount * sin(2 pi t), x and y by its inverse square
    root, so the volume is kept."""
    s = 1 + amount * math.sin(2 * math.pi * t)
    return np.stack([points[:, 0] / math.sqrt(s), points[:, 1] / math.sqrt(s), points[:, 2] * s], 1)


def wave(points, t, amount):
    """A travelling wave along x, growing from the rest pose: z += amount t sin(2 pi (x / extent - t))."""
    lo, size = _extent(points)
    out = points.copy()
    out[:, 2] += amount * t * np.sin(2 * math.pi * ((points[:, 0] - lo[0]) / size[0] - t))
    return out


@dataclasses.dataclass(frozen=True)
class Deformer:
    name: str
    fn: object
    amount: Param
    description: str


DEFORMERS = {d.name: d for d in (
    Deformer("twist", twist, Param("amount", "float", math.pi / 2, -20.0, 20.0, "radians", "twist at the top"),
             twist.__doc__),
    Deformer("bend", bend, Param("amount", "float", math.pi / 3, -2 * math.pi, 2 * math.pi, "radians",
                                 "arc angle"), bend.__doc__),
    Deformer("taper", taper, Param("amount", "float", 0.8, -1.9, 1.9, "", "taper strength"), taper.__doc__),
    Deformer("squash", squash, Param("amount", "float", 0.4, -0.9, 0.9, "", "stretch at the peak"),
             squash.__doc__),
    Deformer("wave", wave, Param("amount", "float", 0.15, -10.0, 10.0, "world units", "wave height"),
             wave.__doc__),
)}


def deform(points, deformer: str, t: float, amount: float | None = None) -> np.ndarray:
    """Deformed copy of `points` (N, 3) at phase t in [0, 1]."""
    if not isinstance(deformer, str) or deformer not in DEFORMERS:  # a list failed as unhashable
        raise ParameterError(f"deformer = {deformer!r} is unknown; one of {', '.join(DEFORMERS)}")
    d = DEFORMERS[deformer]
    amount = d.amount.check(d.amount.default if amount is None else amount)
    if isinstance(t, bool) or not isinstance(t, (int, float, np.integer, np.floating)) or not 0.0 <= t <= 1.0:
        raise ParameterError(f"t = {t!r} must be a phase in [0, 1]")  # NaN gave NaN points
    pts = np.asarray(points, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise ParameterError(f"points must have shape (N, 3), got {pts.shape}")
    return d.fn(pts, float(t), amount).astype(np.float32)
