"""The parameter registry: every noise parameter declared once (name, kind, default, range,
unit, description). It drives validation, the CLI options and help, presets, `voxbake list`
and the benchmark cases, so they cannot disagree.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from voxbake.errors import ParameterError


@dataclasses.dataclass(frozen=True)
class Param:
    name: str
    kind: str  # "float", "int", "vec3", "ivec3", "choice"
    default: Any
    low: float | None = None
    high: float | None = None
    unit: str = ""
    description: str = ""
    choices: tuple[str, ...] = ()
    optional: bool = False  # None is allowed and means "off"
    low_open: bool = False  # the low end itself is not allowed

    def range_text(self) -> str:
        if self.kind == "choice":
            return "one of " + ", ".join(self.choices)
        lo = "(" if self.low_open else "["
        return f"{lo}{_fmt(self.low)}, {_fmt(self.high)}]"

    def check(self, value: Any) -> Any:
        """The validated value (tuples for vectors); ParameterError names the parameter."""
        if value is None and self.optional:
            return None
        if self.kind == "choice":
            if not isinstance(value, str) or value not in self.choices:  # an array of one name passed `in`
                raise ParameterError(f"{self.name} = {value!r} is unknown; {self.range_text()}")
            return str(value)  # np.str_ as str
        if self.kind in ("vec3", "ivec3"):
            items = _as_triple(self, value)
            return tuple(self._scalar(v, "int" if self.kind == "ivec3" else "float") for v in items)
        return self._scalar(value, self.kind)

    def _scalar(self, value: Any, kind: str):
        if isinstance(value, np.generic) and not isinstance(value, np.bool_):
            value = value.item()  # numpy's scalars as Python's
        if isinstance(value, bool) or not isinstance(value, (int, float)) or (
                kind == "int" and isinstance(value, float) and not value.is_integer()):
            raise ParameterError(f"{self.name} = {value!r} must be {'an integer' if kind == 'int' else 'a number'}"
                                 f" in {self.range_text()}")
        try:  # an int past float64's range is out of any range here, not an OverflowError
            v = int(value) if kind == "int" else float(value)
        except OverflowError:
            raise ParameterError(f"{self.name} = {value!r} is outside {self.range_text()}") from None
        if isinstance(v, float) and not math.isfinite(v):
            raise ParameterError(f"{self.name} = {value!r} must be finite, in {self.range_text()}")
        too_low = v <= self.low if self.low_open else v < self.low
        if too_low or v > self.high:
            raise ParameterError(f"{self.name} = {value!r} is outside {self.range_text()}")
        return v


FLOAT32_TINY = float(np.finfo(np.float32).tiny)  # 2^-126


def check_float32_normal(name: str, value: float) -> None:
    """Refuse a value that is not 0 but below float32's smallest normal number: the device
    computes in float32, where it is 0 or loses its precision (a warp of 1e-300 baked unwarped
    under a "warp 1e-300" label; a frequency of 1e-300 evaluated every point at the origin)."""
    if value != 0.0 and abs(value) < FLOAT32_TINY:
        raise ParameterError(f"{name} = {value!r} is below float32's smallest normal number ({FLOAT32_TINY:.3g}), "
                             "where the device's numbers hold 0 or lose their precision: give 0 or a larger value")


def _fmt(x) -> str:
    return f"{x:g}" if isinstance(x, float) else str(x)


def _as_triple(param: Param, value: Any) -> tuple:
    if isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool):
        return (value, value, value)
    try:  # an ordered sequence: a set's or dict's order is none, a string's characters no numbers
        items = () if isinstance(value, (str, bytes, set, frozenset, dict)) else tuple(value)
    except TypeError:
        items = ()
    if len(items) != 3:
        raise ParameterError(f"{param.name} = {value!r} must be one number or three (x, y, z)")
    return items


@dataclasses.dataclass(frozen=True)
class Basis:
    name: str
    value_fn: str
    gradient_fn: str
    # |n| never exceeds this: the maximum over a cell of the blend with every corner's gradient
    # chosen to point along (p - corner) (tests/test_noise_properties.py recomputes it), rounded up.
    bound: float
    description: str
    # |dn/du| along any lattice axis u never exceeds this (an upper bound, not the maximum). For
    # the gradient noises, sum_c |dw_c/du| |g_c.(f - c)| + sum_c w_c |g_cu| with the fade's
    # slope at most S' (quintic 1.875, cubic 1.5), so sum_c |dw_c/du| <= 2 S': Perlin 2002
    # 2 1.875 2 + 1 (its g.(f - c) is +-a +-b, at most 2), classic 2 1.5 sqrt(3) + 1 (unit g);
    # trilinear values in [-1, 1]: 2; tricubic: max_t sum |w_i'(t)| = 3 (Catmull-Rom) times the
    # other axes' sum |w| <= 1.25 each. tests/test_noise_properties.py samples each against it.
    gradient_bound: float = math.inf


@dataclasses.dataclass(frozen=True)
class Fractal:
    name: str
    sum_id: int  # vb_noise_params.fractal: VB_SUM_* in voxbake/kernels/vb_params.h
    uses: tuple[str, ...]
    description: str


BASES = {b.name: b for b in (
    Basis("perlin", "vb_perlin_improved", "vb_perlin_improved_d", 1.03636,
          "Perlin's improved gradient noise (2002): his permutation, quintic fade, 12 edge gradients", 8.5),
    Basis("perlin_classic", "vb_perlin_classic", "vb_perlin_classic_d", 0.86603,
          "Perlin's original gradient noise (1985): random unit gradients, cubic Hermite blend", 3 * 3 ** 0.5 + 1),
    Basis("value_linear", "vb_value_linear", "vb_value_linear_d", 1.0,
          "value noise: random lattice values, trilinear interpolation", 2.0),
    Basis("value_cubic", "vb_value_cubic", "vb_value_cubic_d", 1.25 ** 3,
          "value noise: random lattice values, tricubic Catmull-Rom interpolation", 3.0 * 1.25 ** 2),
)}

FRACTALS = {f.name: f for f in (
    Fractal("none", 0, (), "the basis noise itself, one octave"),
    Fractal("fbm", 1, ("octaves", "lacunarity", "beta"),
            "fractional Brownian motion: sum g^i n(l^i p), spectrum 1/f^beta"),
    Fractal("turbulence", 2, ("octaves", "lacunarity", "beta"),
            "Perlin's turbulence: sum g^i abs(n(l^i p))"),
    Fractal("multifractal", 3, ("octaves", "lacunarity", "beta"),
            "Musgrave's multiplicative multifractal: prod (g^i n(l^i p) + 1)"),
    Fractal("hetero_terrain", 4, ("octaves", "lacunarity", "beta", "offset"),
            "Musgrave's heterogeneous terrain: octaves scaled by the value so far"),
    Fractal("hybrid_multifractal", 5,
            ("octaves", "lacunarity", "beta", "offset", "gain"),
            "Musgrave's hybrid multifractal: smooth valleys, rough peaks"),
    Fractal("ridged_multifractal", 6,
            ("octaves", "lacunarity", "beta", "offset", "gain"),
            "Musgrave's ridged multifractal: sharp ridges from (offset - abs(n))^2"),
)}

_BIG = 1.0e6

NOISE_PARAMS: tuple[Param, ...] = (
    Param("noise", "choice", "perlin", choices=tuple(BASES), description="basis noise"),
    Param("fractal", "choice", "none", choices=tuple(FRACTALS), description="fractal sum over the basis"),
    Param("octaves", "float", 6.0, 0.0, 32.0, "octaves",
          "octave count of the fractal; a fraction blends in the last octave"),
    Param("lacunarity", "float", 2.0, 1.0, 16.0, "", "frequency ratio between octaves", low_open=True),
    Param("beta", "float", 3.0, 1.0, 3.0, "",
          "spectral exponent: 1D sections have power 1/f^beta; octave gain lacunarity^-(beta-1)/2"),
    Param("offset", "float", 1.0, -4.0, 4.0, "", "Musgrave's offset (hetero, hybrid, ridged)"),
    Param("gain", "float", 2.0, 0.0, 16.0, "", "Musgrave's gain (hybrid, ridged)"),
    Param("amplitude", "float", 1.0, -_BIG, _BIG, "", "a in a*N(...): scales the result"),
    Param("frequency", "vec3", (1.0, 1.0, 1.0), 0.0, _BIG, "1/world unit",
          "lattice cells per world unit, per axis", low_open=True),
    Param("phase", "vec3", (0.0, 0.0, 0.0), -_BIG, _BIG, "lattice units",
          "offset added after the frequency, per axis"),
    Param("seed", "int", 0, 0, 2**32 - 1, "", "lattice table seed; 0 is Perlin's own permutation"),
    Param("period", "ivec3", None, 1, 65536, "lattice units",
          "repeat the lattice every period cells per axis (tiling volumes); off by default",
          optional=True),
    Param("warp_amplitude", "float", 0.0, 0.0, 1.0e3, "lattice units",
          "domain warp: displacement of the point by a vector noise before evaluation"),
    Param("warp_frequency", "vec3", (1.0, 1.0, 1.0), 0.0, _BIG, "",
          "frequency of the warp field relative to noise space", low_open=True),
)

NOISE_PARAMS_BY_NAME = {p.name: p for p in NOISE_PARAMS}
