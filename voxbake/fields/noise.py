"""Noise specifications: what a noise bake evaluates (no OpenCL here).

A :class:`NoiseSpec` is a validated set of registry parameters. It decides the build options
(basis, fractal, periodic, warp: each changes the binary) and the run-time parameter block
(everything else, so changing a frequency or a seed never rebuilds).
"""

from __future__ import annotations

import dataclasses
import functools
import math
from typing import Any

import numpy as np

from voxbake.errors import ParameterError
from voxbake.fields.registry import BASES, FRACTALS, NOISE_PARAMS, NOISE_PARAMS_BY_NAME, check_float32_normal

# Mirror of vb_noise_params (kernels/vb_params.h), field for field.
# Parameters the device takes as float32 numbers that scale or move the field: a value below
# float32's normal range is refused (check_float32_normal), not baked as 0
FLOAT32_PARAMS = ("amplitude", "frequency", "warp_amplitude", "warp_frequency", "offset", "gain")

NOISE_PARAMS_DTYPE = np.dtype([
    ("frequency", "<f4", 4), ("phase", "<f4", 4), ("warp_frequency", "<f4", 4), ("period", "<i4", 4),
    ("amplitude", "<f4"), ("octaves", "<f4"), ("lacunarity", "<f4"), ("octave_gain", "<f4"),
    ("offset", "<f4"), ("gain", "<f4"), ("warp_amplitude", "<f4"), ("fractal", "<i4"),
])
assert NOISE_PARAMS_DTYPE.itemsize == 96

# Mirror of vb_octave_lattice (kernels/vb_params.h): per octave, the exact lattice coordinates
# of a grid's voxels as unsigned fixed point (LATTICE_FIX_BITS fraction bits), x y z (w unused).
LATTICE_OCTAVES = 34
# Then the domain warp's entry (VB_WARP_LATTICE): the warp's points warp_frequency * (frequency
# p + phase); its three components sit whole cells apart from there (VB_WARP_CELLS in vb_fractal.h).
WARP_LATTICE = LATTICE_OCTAVES
LATTICE_ENTRIES = WARP_LATTICE + 1
INDEX_BITS = 21
LATTICE_FIX_BITS = 56           # without a period: 256 cells << 56 = 2^64, ulong wraps exactly
LATTICE_FIX_BITS_PERIODIC = 44  # with one: period << 44 must stay below 2^63
MAX_OCTAVE_PERIOD = 1 << 19
LATTICE_DTYPE = np.dtype([
    ("base", "<u8", 4), ("step", "<u8", 4), ("modulus", "<u8", 4), ("step_pow2", "<u8", (INDEX_BITS, 4)),
    ("period", "<i4", 4), ("lane_lo", "<u4", 16), ("lane_hi", "<u4", 16), ("z_table", "<i4", 4),
])
assert LATTICE_DTYPE.itemsize == 928
# The grid kernels' tables of z rows (vb_zrow_at in kernels/vb_row.h), after the lattice entries
# in one buffer: per entry that has one, an entry of Z_ROW_FLOATS float32 per 8 voxels along z
# (a row's cells, fractions and z fades, 16 lanes each), which vb_fill_z_rows makes on the
# device (the fades must be the kernels' own operations to keep rows bit for bit). Past
# Z_TABLES_MAX_BYTES the rows make their z parts themselves.
Z_ROW_FLOATS = 96
Z_TABLES_MAX_BYTES = 8 << 20
ROW_LANES = 16  # the widest row (VB_W) whose lane offsets the table holds
# Float points (evaluate_points, warped bakes' moved points, textures) are located in float32: from 2^23
# a float32 lattice coordinate is a whole number, with no fraction left (and past 2^31 its cell
# overflows an int).
MAX_FLOAT_LATTICE = float(1 << 23)


@dataclasses.dataclass(frozen=True)
class NoiseSpec:
    """A validated noise: basis, fractal sum, controls. Build with ``NoiseSpec(**params)``;
    unknown names or out-of-range values raise ParameterError naming the parameter."""

    noise: str = "perlin"
    fractal: str = "none"
    octaves: float = 6.0
    lacunarity: float = 2.0
    beta: float = 3.0
    offset: float = 1.0
    gain: float = 2.0
    amplitude: float = 1.0
    frequency: tuple = (1.0, 1.0, 1.0)
    phase: tuple = (0.0, 0.0, 0.0)
    seed: int = 0
    period: tuple | None = None
    warp_amplitude: float = 0.0
    warp_frequency: tuple = (1.0, 1.0, 1.0)

    def __post_init__(self):
        for param in NOISE_PARAMS:
            object.__setattr__(self, param.name, param.check(getattr(self, param.name)))
        for name in FLOAT32_PARAMS:
            value = getattr(self, name)
            for v in value if isinstance(value, tuple) else (value,):
                check_float32_normal(name, v)

    @classmethod
    def from_params(cls, params: dict[str, Any]) -> "NoiseSpec":
        unknown = sorted(set(params) - set(NOISE_PARAMS_BY_NAME))
        if unknown:
            raise ParameterError(f"unknown noise parameter {unknown[0]!r}; known: "
                                 + ", ".join(NOISE_PARAMS_BY_NAME))
        return cls(**params)

    def replace(self, **changes) -> "NoiseSpec":
        return dataclasses.replace(self, **changes)

    kind = "noise"
    entry = "vb_bake.cl"  # the kernel file its bakes are built from

    @property
    def name(self) -> str:
        return self.noise

    @property
    def noise_spec(self) -> "NoiseSpec":
        return self

    def at_time(self, time: float, axis: int, speed: float) -> "NoiseSpec":
        """The noise animated to `time` seconds: the phase moves `speed` lattice units per
        second along `axis` (0, 1, 2 = x, y, z)."""
        phase = list(self.phase)
        phase[axis] += speed * time
        try:
            return self.replace(phase=tuple(phase))
        except ParameterError as err:  # the user gave a time, not a phase: say so
            raise ParameterError(f"time = {time:g} s moves the phase to {phase[axis]:g} at speed {speed:g} "
                                 f"along {'xyz'[axis]} ({err})") from None

    @property
    def octave_gain(self) -> float:
        """Amplitude ratio between octaves, lacunarity^-H with H = (beta - 1) / 2."""
        return self.lacunarity ** (-(self.beta - 1.0) / 2.0)

    def to_dict(self) -> dict[str, Any]:
        return {p.name: getattr(self, p.name) for p in NOISE_PARAMS}

    def build_defines(self) -> dict[str, str | None]:
        basis = BASES[self.noise]
        # the fractal sum is a run-time parameter (device_params): one program for every sum
        # over a basis, and one for the plain basis (VB_SINGLE: straight-line, 30% faster)
        defines: dict[str, str | None] = {"VB_BASIS": basis.value_fn, "VB_BASIS_D": basis.gradient_fn}
        if self.fractal == "none":
            defines["VB_SINGLE"] = None
        if self.period is not None:
            defines["VB_PERIODIC"] = None
        if self.warp_amplitude > 0.0:
            defines["VB_WARP"] = None
        return defines

    def device_params(self) -> np.ndarray:
        p = np.zeros((), dtype=NOISE_PARAMS_DTYPE)
        p["frequency"][:3] = self.frequency
        p["phase"][:3] = self.phase
        p["warp_frequency"][:3] = self.warp_frequency
        p["period"][:3] = self.period if self.period is not None else (256, 256, 256)
        p["amplitude"] = self.amplitude
        p["octaves"] = self.octaves
        p["lacunarity"] = self.lacunarity
        p["octave_gain"] = self.octave_gain
        p["offset"] = self.offset
        p["gain"] = self.gain
        p["warp_amplitude"] = self.warp_amplitude
        p["fractal"] = FRACTALS[self.fractal].sum_id
        return p

    def octave_scales(self) -> list[float]:
        """The scale lacunarity^k of every octave the fractal sum evaluates (k = 0 .. whole,
        the last one the partial octave), float64."""
        if self.fractal == "none":
            return [1.0]
        whole = int(self.octaves)
        last = whole if self.octaves > whole else max(whole - 1, 0)
        return [self.lacunarity ** k for k in range(last + 1)]

    def octave_periods(self) -> list[tuple[int, int, int]]:
        """Each octave's lattice period per axis, max(rint(period * lacunarity^k), 1), as the
        reference computes it; the table's entries past the sum's last octave repeat the last."""
        if self.period is None:
            return []
        scales = self.octave_scales()
        return [tuple(max(int(np.rint(p * s)), 1) for p in self.period) for s in scales]

    def lattice_table(self, origin, voxel_size: float) -> np.ndarray:
        """The exact lattice coordinates of a grid (voxel (i, j, k) at origin + (i, j, k) *
        voxel_size, float64 world units) for the grid kernels: per octave k and axis a, in exact
        rational arithmetic, base = s_k (f_a o_a + phase_a) and step = s_k f_a voxel_size, both
        modulo the lattice's repeat M (Perlin's 256 cells, or the octave's period), as fixed
        point; voxel index i then sits at base + i step (mod M), which (i step) mod M = (i (step
        mod M)) mod M keeps exact for every integer i. Entry WARP_LATTICE holds the warp's
        alike: base = w_a (f_a o_a + phase_a) and step = w_a f_a voxel_size (w the warp
        frequency), modulo the base period. Raises ParameterError for a periodic sum whose
        octave period exceeds MAX_OCTAVE_PERIOD cells."""
        from fractions import Fraction

        table = np.zeros(LATTICE_ENTRIES, dtype=LATTICE_DTYPE)
        scales = self.octave_scales()
        periods = self.octave_periods()
        fix = LATTICE_FIX_BITS_PERIODIC if periods else LATTICE_FIX_BITS
        if periods and max(max(p) for p in periods) > MAX_OCTAVE_PERIOD:
            worst = max(max(p) for p in periods)
            raise ParameterError(f"period = {self.period} with lacunarity {self.lacunarity:g} and {self.octaves:g} "
                                 f"octaves gives its last octave a period of {worst:,} cells; at most "
                                 f"{MAX_OCTAVE_PERIOD:,} keep the lattice exact: lower period, lacunarity or octaves")
        lac, v = Fraction(self.lacunarity), Fraction(float(voxel_size))
        for k in range(LATTICE_ENTRIES):
            warp = k == WARP_LATTICE
            kk = 0 if warp else min(k, len(scales) - 1)  # entries past the last octave are never read
            s = lac ** kk
            for a in range(3):
                m = periods[kk][a] if periods else 256
                f, ph, o = Fraction(self.frequency[a]), Fraction(self.phase[a]), Fraction(float(origin[a]))
                mod_fx = m << fix
                if warp:
                    w = Fraction(self.warp_frequency[a])
                    at, per_voxel = w * (f * o + ph), w * f * v
                else:
                    at, per_voxel = s * (f * o + ph), s * f * v
                base = round((at % m) * (1 << fix)) % mod_fx
                step = round((per_voxel % m) * (1 << fix)) % mod_fx
                table["base"][k, a] = base
                table["step"][k, a] = step
                if a == 2:  # rows run along z: lane l of a row sits l steps past lane 0
                    lanes = [(lane * step) % mod_fx for lane in range(ROW_LANES)]
                    table["lane_lo"][k] = [o & 0xFFFFFFFF for o in lanes]
                    table["lane_hi"][k] = [o >> 32 for o in lanes]
                if periods:
                    table["modulus"][k, a] = mod_fx
                    table["step_pow2"][k, :, a] = [(step << b) % mod_fx for b in range(INDEX_BITS)]
                    table["period"][k, a] = m
        return table

    def z_row_entries(self) -> list[int]:
        """The lattice entries whose z rows the grid kernels read: each octave the sum
        evaluates, or for a warped noise the warp's alone (its sum is taken at the moved float
        points, off the lattice)."""
        return [WARP_LATTICE] if self.warp_amplitude > 0.0 else list(range(len(self.octave_scales())))

    def lattice_buffer(self, origin, voxel_size: float, nz: int) -> tuple[np.ndarray, int]:
        """The lattice table (lattice_table) followed by room for the tables of z rows of a grid
        nz voxels deep (z_row_entries; their z_table fields point there, as offsets in floats
        from each entry), as bytes, and the blocks of 8 voxels each table holds (0: none, where
        nz is 0 or the tables would pass Z_TABLES_MAX_BYTES)."""
        table = self.lattice_table(origin, voxel_size)
        entries, blocks = self.z_row_entries(), -(-int(nz) // 8)
        entry_bytes = blocks * Z_ROW_FLOATS * 4
        if blocks <= 0 or len(entries) * entry_bytes > Z_TABLES_MAX_BYTES:
            return table.view(np.uint8), 0
        start = -(-table.nbytes // 64) * 64
        for i, k in enumerate(entries):
            table["z_table"][k] = ((start + i * entry_bytes - k * LATTICE_DTYPE.itemsize) // 4, blocks, 0, 0)
        out = np.zeros(start + len(entries) * entry_bytes, np.uint8)
        out[:table.nbytes] = table.view(np.uint8)
        return out, blocks

    def _noise_space_reach(self, max_abs_coordinate: float) -> float:
        """The largest |frequency p + phase| (lattice units) of points within +-max_abs_coordinate."""
        return max(abs(f) * max_abs_coordinate + abs(ph) for f, ph in zip(self.frequency, self.phase))

    def float_lattice_reach(self, max_abs_coordinate: float, *, grid: bool = False) -> float:
        """The largest |lattice coordinate| an evaluation at float points within
        +-max_abs_coordinate (world units) reaches in any octave, warp included; with `grid`,
        a warped grid bake's, whose warp is read off the exact lattice table (only the moved
        points are float)."""
        q = self._noise_space_reach(max_abs_coordinate)
        reach = q * max(self.octave_scales())
        if self.warp_amplitude > 0.0:
            reach += self.warp_amplitude * BASES[self.noise].bound * max(self.octave_scales())
            if not grid:
                reach = max(reach, q * max(self.warp_frequency))
        return reach

    def check_float_lattice(self, max_abs_coordinate: float, what: str = "points",
                            lever: str = "move the points nearer the origin", *, grid: bool = False) -> None:
        """Refuse an evaluation at float points whose lattice coordinates reach 2^23 (their float32
        fraction is gone: the result would be zeros or, past 2^31, NaN), naming the parameters
        and, last, `lever` (what else the caller can change); `grid` as float_lattice_reach."""
        reach = self.float_lattice_reach(max_abs_coordinate, grid=grid)
        if not reach < MAX_FLOAT_LATTICE:
            warped = self.warp_amplitude > 0
            moved = self.float_lattice_reach(max_abs_coordinate, grid=True)  # the moved points' alone
            by_moved = not moved < MAX_FLOAT_LATTICE  # the sum's points reach it
            warp_reach = self._noise_space_reach(max_abs_coordinate) * max(self.warp_frequency)
            by_warp = warped and not grid and not warp_reach < MAX_FLOAT_LATTICE  # the warp's own points reach it
            if not warped:
                aside = ""
            elif grid:
                aside = " (unwarped grid bakes have no such limit)"
            elif not by_moved:
                aside = " (a grid bake reads the warp off an exact lattice, and would keep a fraction here)"
            else:
                aside = ""
            summed = self.fractal != "none"
            named = [f"frequency {max(self.frequency):g}", f"phase {max(abs(p) for p in self.phase):g}"]
            levers = ["the frequency"]
            if by_moved and summed:
                named.append(f"lacunarity {self.lacunarity:g} and {self.octaves:g} octaves")
                levers.append("lacunarity or octaves")
            if by_moved and warped:
                named.append(f"warp amplitude {self.warp_amplitude:g}")
                levers.append("the warp amplitude")
            if by_warp:
                named.append(f"warp frequency {max(self.warp_frequency):g}")
                levers.append("the warp frequency")
            raise ParameterError(
                f"{what} up to {max_abs_coordinate:g} world units with {', '.join(named)} reach lattice coordinate "
                f"{reach:.3g}, past the {MAX_FLOAT_LATTICE:.0f} from where float32 keeps no fraction; lower "
                f"{', '.join(levers)}, or {lever}{aside}")

    def _sum_factor(self, slopes: bool) -> float:
        """The factor a basis's bound takes over the sum: 1 for one octave; for fBm and
        turbulence the octaves' weights summed, each times its scale lacunarity^k for `slopes`;
        inf for the Musgrave sums, whose products and weights have no tight bound."""
        if self.fractal == "none":
            return 1.0
        if self.fractal not in ("fbm", "turbulence"):
            return math.inf
        n, rest = int(self.octaves), self.octaves - int(self.octaves)
        weights = [self.octave_gain ** i for i in range(n)] + ([rest * self.octave_gain ** n] if rest else [])
        return sum(w * s for w, s in zip(weights, self.octave_scales())) if slopes else sum(weights)

    def output_bound(self) -> float:
        """An upper bound of |F| over all points (from the basis bound and the sum's weights)."""
        factor = self._sum_factor(slopes=False)
        return math.inf if factor == math.inf else abs(self.amplitude) * BASES[self.noise].bound * factor

    def gradient_bound(self) -> float:
        """An upper bound of every component of F's gradient in world units over all points of
        an unwarped field, and of what the kernels form on the way to it: the octaves' sum in
        lattice units (the basis's slope bound times each octave's weight and scale; turbulence's
        |n| has n's slopes), then times the frequency, then times the amplitude. So the
        frequency and the amplitude count as at least 1: a sum that overflows float32 before a
        tiny amplitude scales it down is not bounded by the product."""
        factor = self._sum_factor(slopes=True)
        if factor == math.inf:
            return math.inf
        g = BASES[self.noise].gradient_bound * max(1.0, max(abs(f) for f in self.frequency))
        return max(1.0, abs(self.amplitude)) * g * factor


def _refuse_unknown_names(init):
    """NoiseSpec(**params) and .replace(**changes) with a name that is no parameter: the
    ParameterError the class promises, not the dataclass's TypeError."""
    @functools.wraps(init)
    def checked(self, *args, **kwargs):
        unknown = sorted(set(kwargs) - set(NOISE_PARAMS_BY_NAME))
        if unknown:
            raise ParameterError(f"unknown noise parameter {unknown[0]!r}; known: " + ", ".join(NOISE_PARAMS_BY_NAME))
        init(self, *args, **kwargs)
    return checked


NoiseSpec.__init__ = _refuse_unknown_names(NoiseSpec.__init__)
