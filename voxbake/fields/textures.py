"""The solid texture library: each texture declared once (kernel, parameters, colormap,
which noise controls apply), baked as a scalar field and a colour field.

Noise controls (noise basis, amplitude, frequency, phase, seed, period) come from the noise
registry; `octaves` sets the texture's sum S(q) = sum_i 2^-i n(2^i q) where it has one.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from voxbake.errors import ParameterError
from voxbake.fields.colormaps import Colormap, get_colormap
from voxbake.fields.noise import MAX_FLOAT_LATTICE, NoiseSpec
from voxbake.fields.registry import NOISE_PARAMS_BY_NAME, Param

NOISE_CONTROLS = ("noise", "amplitude", "frequency", "phase", "seed", "period")
# The textures whose bands are the fraction of a field shaded in float32 (TextureSpec.band_reach):
# the parameter that sets the bands, and the weight of the noise in the field.
BANDED = {"wood": ("rings", "warp"), "marble": ("veins", "turbulence")}


@dataclasses.dataclass(frozen=True)
class Texture:
    name: str
    kernel_fn: str
    description: str
    params: tuple[Param, ...]  # the texture's own, in kernel order (tp[0], tp[1], ...)
    colormap: str
    frequency: float  # default noise frequency
    uses_sum: bool    # has an octave sum S(q)
    vector: str | None = None     # name of its vector grid, if it has one
    vector_fn: str | None = None  # the kernel function of that vector field
    heat: bool = False            # also writes temperature and flame (fire)
    lattice_term: bool = True     # its noise term is affine in the point: baked on lattice rows
    # (else, planet, it is read at each voxel centre's own point: lane_term_fn, in lanes)
    vector_on_lattice: bool = False  # its vector field is shaded from the term's gradient there
    term_2d: bool = False  # its term does not depend on z (water): evaluated once per column

    @property
    def shade_fn(self) -> str:
        """The kernel function shading a voxel from its noise term (vb_textures.h)."""
        return self.kernel_fn.replace("vb_tex_", "vb_shade_", 1)

    @property
    def lane_term_fn(self) -> str:
        """The kernel function of the term at VB_W float points (vb_textures.h): the point
        kernels, and planet's grid bakes (its term is off the lattice)."""
        return self.kernel_fn.replace("vb_tex_", "vb_term_", 1) + "_w"

    @property
    def vector_shade_fn(self) -> str:
        """The kernel function shading the vector field from the term's value and gradient."""
        return self.vector_fn.replace("vb_texvec_", "vb_vecshade_", 1)

    @property
    def channels(self) -> list[tuple[str, int]]:
        """The grids a bake writes, as (name, components), in the kernels' output order: the
        fog "density" (>= 0), the colour "Cd" (linear RGB), the raw "pattern" (signed), for
        fire "temperature" and "flame", then the vector grid where there is one."""
        out = [("density", 1), ("Cd", 3), ("pattern", 1)]
        if self.heat:
            out += [("temperature", 1), ("flame", 1)]
        if self.vector:
            out.append((self.vector, 3))
        return out

    @property
    def all_params(self) -> tuple[Param, ...]:
        controls = [NOISE_PARAMS_BY_NAME[n] for n in NOISE_CONTROLS]
        controls = [dataclasses.replace(p, default=(self.frequency,) * 3) if p.name == "frequency" else p
                    for p in controls]
        extra = [dataclasses.replace(NOISE_PARAMS_BY_NAME["octaves"], default=6.0)] if self.uses_sum else []
        return (*self.params, *extra, *controls)


def _axis_param():
    return Param("axis", "choice", "z", choices=("x", "y", "z"), description="axis of the rings")


TEXTURES = {t.name: t for t in (
    Texture("wood", "vb_tex_wood", "concentric rings s^2+t^2 around an axis, warped by noise, Woodmap",
            (Param("rings", "float", 4.0, 0.0, 1e4, "1/world unit^2", "ring frequency: f = rings (s^2 + t^2)",
                   low_open=True),
             Param("warp", "float", 0.4, 0.0, 100.0, "rings", "noise warp amplitude of the ring field"),
             _axis_param()), "wood", 2.0, False),
    Texture("marble", "vb_tex_marble", "veins along a direction, displaced by turbulence, marble colormap",
            (Param("veins", "float", 2.0, 0.0, 1e4, "1/world unit", "vein frequency along the direction"),
             Param("turbulence", "float", 1.0, 0.0, 100.0, "", "weight of the noise sum S(q)"),
             Param("direction", "vec3", (1.0, 0.0, 0.0), -1.0, 1.0, "", "vein direction (normalized)")),
            "marble", 2.0, True),
    Texture("spotted", "vb_tex_spotted", "Gray(N(40 p)): one high frequency through a gray ramp", (),
            "gray", 40.0, False),
    Texture("bozo", "vb_tex_bozo", "Bozo(N(4 p)): smooth contours through a banded colormap", (),
            "bozo", 4.0, False),
    Texture("clouds", "vb_tex_clouds", "fog density from the noise sum, with coverage and sharpness",
            (Param("coverage", "float", 0.5, 0.0, 1.0, "", "0: clear sky, 1: overcast"),
             Param("sharpness", "float", 2.0, 0.0, 1e3, "", "contrast of the cloud edges", low_open=True)),
            "gray", 2.0, True),
    Texture("fire", "vb_tex_fire", "flames rising along z: a cone licked by 3D turbulence carried up with "
            "time; density, temperature, flame and vel",
            (Param("time", "float", 0.0, -1e6, 1e6, "seconds", "animation time"),
             Param("speed", "float", 1.5, -1e3, 1e3, "lattice units/s", "how fast the flames rise"),
             Param("turbulence", "float", 1.0, 0.0, 100.0, "", "weight of the noise sum"),
             # from 1e-6: (z - base) / height and the cone's width overflow float32 near 1e-38
             Param("height", "float", 2.0, 1e-6, 1e6, "world units", "flame height"),
             Param("base", "float", -1.0, -1e6, 1e6, "world units", "z of the flame base"),
             Param("radius", "float", 0.7, 1e-6, 1e6, "world units", "flame radius at the base")),
            "fire", 2.0, True, "vel", "vb_texvec_fire", heat=True),
    Texture("water", "vb_tex_water", "a rippled height field S(x, y, speed*t) over the xy plane, with its normal",
            (Param("time", "float", 0.0, -1e6, 1e6, "seconds", "animation time"),
             Param("speed", "float", 0.5, -1e3, 1e3, "lattice units/s", "how fast the ripples change")),
            "water", 3.0, True, "N", "vb_texvec_water", vector_on_lattice=True, term_2d=True),
    Texture("planet", "vb_tex_planet", "continents from fBm on a sphere, a sea level and polar ice, "
            "land/sea/ice colormap",
            (Param("sea_level", "float", 0.0, -2.0, 2.0, "", "noise level of the coast"),
             Param("ice_latitude", "float", 0.85, 0.0, 1.0, "", "sin of the latitude where the ice begins"),
             Param("radius", "float", 1.0, 0.0, 1e6, "world units", "planet radius", low_open=True)),
            "planet", 1.5, True, lattice_term=False),
    Texture("bumpy", "vb_tex_bumpy", "the spotted noise's DNoise: a perturbed normal for bump mapping",
            (Param("bump", "float", 0.05, 0.0, 1e3, "", "strength of the perturbation"),
             Param("normal", "vec3", (0.0, 0.0, 1.0), -1.0, 1.0, "", "unperturbed normal")),
            "gray", 40.0, False, "N", "vb_texvec_bumpy", vector_on_lattice=True),
    Texture("stucco", "vb_tex_stucco", "Noise(x) * DNoise(x): noisy direction and noisy amplitude", (),
            "gray", 8.0, False, "displacement", "vb_texvec_stucco", vector_on_lattice=True),
    Texture("fleshy", "vb_tex_stucco", "the stucco texture through a flesh colormap", (),
            "flesh", 4.0, False, "displacement", "vb_texvec_stucco", vector_on_lattice=True),
    Texture("swiss_cheese", "vb_tex_swiss_cheese", "an opacity field: holes where the noise exceeds a threshold",
            (Param("threshold", "float", 0.25, -2.0, 2.0, "", "noise level above which there is a hole"),),
            "cheese", 3.0, False),
)}


def texture_only_params() -> tuple[Param, ...]:
    """Every texture's own parameters (not the noise controls), each name once."""
    seen = {}
    for tex in TEXTURES.values():
        for p in tex.params:
            seen.setdefault(p.name, p)
    return tuple(seen.values())


@dataclasses.dataclass(frozen=True)
class TextureSpec:
    """A validated texture: its name, its own parameters and the noise it reads."""

    texture: Texture
    values: dict[str, Any]
    noise: NoiseSpec
    colormap: Colormap

    @classmethod
    def create(cls, name: str, colormap=None, **params) -> "TextureSpec":
        if not isinstance(name, str) or name not in TEXTURES:
            raise ParameterError(f"texture = {name!r} is unknown; one of {', '.join(TEXTURES)}")
        tex = TEXTURES[name]
        known = {p.name: p for p in tex.all_params}
        unknown = sorted(set(params) - set(known))
        if unknown:
            raise ParameterError(f"{name} has no parameter {unknown[0]!r}; its parameters: {', '.join(known)}")
        values = {p.name: p.check(params.get(p.name, p.default)) for p in tex.all_params}
        for key in ("direction", "normal"):  # unit vectors
            if key in values:
                d = np.array(values[key], dtype=np.float64)
                if not np.abs(d).max() > 0:
                    raise ParameterError(f"{key} must not be zero")
                d = d / np.abs(d).max()  # first: the norm of (1e-300, 0, 0) underflows to 0
                values[key] = tuple((d / np.linalg.norm(d)).tolist())
        noise_params = {n: values[n] for n in NOISE_CONTROLS}
        if tex.uses_sum:  # S(q): fBm with lacunarity 2 and octave gain 1/2
            noise_params.update(fractal="fbm", octaves=values["octaves"], lacunarity=2.0, beta=3.0)
        return cls(tex, values, NoiseSpec(**noise_params), get_colormap(tex.colormap if colormap is None else colormap))

    def texture_params(self) -> np.ndarray:
        out = []
        for p in self.texture.params:
            v = self.values[p.name]
            if p.kind == "choice":
                out.append(float(p.choices.index(v)))
            elif p.kind == "vec3":
                out.extend(v)
            else:
                out.append(float(v))
        return np.array(out + [0.0] * (16 - len(out)), dtype=np.float32)

    def to_dict(self) -> dict:
        return {"texture": self.texture.name, **self.values, "colormap": self.colormap.name}

    kind = "texture"
    entry = "vb_texture.cl"  # the kernel file its bakes are built from

    def __hash__(self):  # values is a dict of hashable items: hash it as sorted pairs
        return hash((self.texture.name, tuple(sorted(self.values.items())), self.colormap))

    @property
    def name(self) -> str:
        return self.texture.name

    @property
    def noise_spec(self) -> NoiseSpec:
        return self.noise

    def build_defines(self) -> dict[str, str | None]:
        defines = {**self.noise.build_defines(), "VB_TEXTURE": self.texture.kernel_fn}
        if self.texture.vector_fn:
            defines["VB_TEXTURE_VECTOR"] = self.texture.vector_fn
        if self.texture.heat:
            defines["VB_TEXTURE_HEAT"] = None
        defines["VB_TEXTURE_SHADE"] = self.texture.shade_fn
        defines["VB_TEXTURE_TERM_W"] = self.texture.lane_term_fn
        if not self.texture.lattice_term:
            defines["VB_TEXTURE_OFF_LATTICE"] = None
        elif self.texture.vector_on_lattice:
            defines["VB_TEXTURE_VECTOR_SHADE"] = self.texture.vector_shade_fn
        if self.texture.term_2d:
            defines["VB_TEXTURE_TERM_2D"] = None
        if 0 < self.colormap.bands <= 8:  # bands within a row's 8 lanes: by band (vb_band_colours)
            defines["VB_BANDED"] = None
        if self.colormap.gray:  # its rows make one channel of the colour and store it thrice
            defines["VB_GRAY_RAMP"] = None
        return defines

    def noise_reach(self, max_abs_coordinate: float) -> float:
        """The largest |coordinate| (world units) the texture's noise is read at for points
        within +-max_abs_coordinate: planet reads it on its sphere, whatever the point."""
        return self.values["radius"] if self.texture.name == "planet" else max_abs_coordinate

    def band_reach(self, axis_reach) -> tuple[float, float, float]:
        """The field whose fraction makes wood's rings and marble's veins (vb_texture_shades.h),
        for points within +-axis_reach[a] world units along each axis a: (the largest |f|, the
        distance that drives it, the noise's share of it); (0, 0, 0) for the textures without
        bands. wood: f = rings (s^2 + t^2) + warp N, s and t across its axis through the
        origin (the distance from the axis); marble: f = veins (p . direction) + turbulence S
        (the distance from the plane through the origin across its direction)."""
        if self.texture.name not in BANDED:
            return 0.0, 0.0, 0.0
        v = self.values
        knob, weight = BANDED[self.texture.name]
        noise = v[weight] * self.noise.output_bound()
        if self.texture.name == "wood":
            across = [r for a, r in enumerate(axis_reach) if a != "xyz".index(v["axis"])]
            return v[knob] * sum(r * r for r in across) + noise, math.hypot(*across), noise
        along = sum(abs(d) * r for d, r in zip(v["direction"], axis_reach))
        return v[knob] * along + noise, along, noise

    def reads_float_noise(self, grid: bool) -> bool:
        """Whether an evaluation reads the texture's noise at float points: points always (but
        wood without warp and marble without turbulence never read it); a grid bake only for
        planet (its term at the surface points) and for a vector field shaded at the voxel
        centres (fire's), every other term coming off the grid's exact lattice table."""
        if self.texture.name in BANDED and self.values[BANDED[self.texture.name][1]] == 0.0:
            return False
        if not grid:
            return True
        return not self.texture.lattice_term or bool(self.texture.vector and not self.texture.vector_on_lattice)

    def check_float_lattice(self, max_abs_coordinate: float, what: str, *, grid: bool = False,
                            axis_reach=None) -> None:
        """Refuse evaluations at float points (within +-max_abs_coordinate world units) whose
        noise loses its float32 fraction, at noise_reach, where the evaluation reads the noise
        at float points (reads_float_noise): for points the noise the texture reads (fire's
        and water's with the phase time x speed moves); for a grid bake (`grid`) the texture's
        own noise. Wood's rings and marble's veins, shaded in float32 at the points, are
        refused alike where their field (band_reach, from `axis_reach`: the largest
        |coordinate| per axis, by default max_abs_coordinate on each) keeps no fraction."""
        band, distance, noise_part = self.band_reach(axis_reach if axis_reach is not None
                                                     else (max_abs_coordinate,) * 3)
        if not band < MAX_FLOAT_LATTICE:
            knob, weight = BANDED[self.texture.name]
            scaled = f"{weight} x amplitude (now {self.values[weight]:g} x {self.noise.amplitude:g})"
            past = f"past the {MAX_FLOAT_LATTICE:.0f} from where float32 keeps no fraction, which makes the {knob}"
            if not noise_part < MAX_FLOAT_LATTICE:
                raise ParameterError(f"{self.name}'s {scaled} alone reach {noise_part:.3g} in its {knob} field, "
                                     f"{past}; lower {weight} or the amplitude")
            where = "wood's axis (through the origin)" if knob == "rings" else \
                "the plane through the origin across marble's direction"
            raise ParameterError(
                f"{what} {distance:g} world units from {where} give {self.name}'s {knob} field values up to "
                f"{band:.3g}, {past}; lower {knob} (now {self.values[knob]:g}) or {scaled}, or move the "
                f"{'grid' if grid else 'points'} nearer that {'axis' if knob == 'rings' else 'plane'}")
        if not self.reads_float_noise(grid):
            return
        noise = self.noise if grid else (self.term_noise() or self.noise)
        lever = "lower the radius" if self.texture.name == "planet" else \
            f"move the {'grid' if grid else 'points'} nearer the origin"
        try:
            noise.check_float_lattice(self.noise_reach(max_abs_coordinate), what, lever)
        except ParameterError as err:
            moved = self.values.get("time", 0.0) * self.values.get("speed", 0.0)
            if moved == 0.0 or grid:
                raise
            raise ParameterError(f"{err} (the phase includes {self.name}'s time x speed, {moved:g}: "
                                 "lower it, or bake a grid, whose lattice takes any phase exactly)") from None

    def term_noise(self) -> NoiseSpec | None:
        """The noise whose value a grid bake's row kernels shade (vb_bake_texture_rows): its
        lattice table and parameters stand for the texture's noise term at voxel centres. The
        texture's noise itself, except for fire (its whole octaves at (q.x, q.y, (q.z - speed
        t) / 2)) and water (the height at z = 0, the phase moved by speed t). None for planet,
        whose term is read at the surface point above each voxel, off the grid's lattice."""
        if not self.texture.lattice_term:
            return None
        n, v = self.noise, self.values
        (fx, fy, fz), (px, py, pz) = n.frequency, n.phase
        if self.texture.name == "fire":
            frequency, phase = (fx, fy, 0.5 * fz), (px, py, 0.5 * (pz - v["time"] * v["speed"]))
            term = dataclasses.replace(n, octaves=float(int(n.octaves)))
        elif self.texture.name == "water":
            frequency, phase = (fx, fy, 0.0), (px, py, pz + v["time"] * v["speed"])
            term = dataclasses.replace(n)
        else:
            return n
        # Set past the checks users' values pass: water's z frequency is 0 (the height does not
        # depend on z) and time * speed may carry the phase past the users' range; the lattice
        # table takes both exactly.
        object.__setattr__(term, "frequency", frequency)
        object.__setattr__(term, "phase", phase)
        return term

    def replace_values(self, **changes) -> "TextureSpec":
        """The same texture with some of its parameters (its own or noise controls) changed."""
        return TextureSpec.create(self.texture.name, colormap=self.colormap,
                                  **{**self.values, **changes})

    @property
    def animated(self) -> bool:
        return "time" in self.values

    def at_time(self, time: float, axis: int, speed: float) -> "TextureSpec":
        """The texture at `time` seconds: its own time parameter where it has one (fire,
        water), else its noise's phase moved `speed` lattice units per second along `axis`."""
        if self.animated:
            return self.replace_values(time=float(time))
        phase = list(self.values["phase"])
        phase[axis] += speed * time
        try:
            return self.replace_values(phase=tuple(phase))
        except ParameterError as err:  # the user gave a time, not a phase (as NoiseSpec.at_time)
            raise ParameterError(f"time = {time:g} s moves the phase to {phase[axis]:g} at speed {speed:g} "
                                 f"along {'xyz'[axis]} ({err})") from None
