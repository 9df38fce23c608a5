"""The job model: one declarative description of a bake.

A Job holds the field (any noise or texture with all its parameters), the domain (bounds and
resolution or voxel size, or bounds derived from a mesh or shape; dense, streamed, sparse by a
mask, or trimmed to a shape), the time (one time, or a frame range with fps), the outputs and
the device. The CLI parses arguments into one, presets are one written as TOML, the Python API
builds the same object, and `voxbake.job.run.run(job)` runs it.

Its dictionary form (`Job.to_dict`, `job_from_dict`) is the TOML form, section by section:

    [noise] or [texture]   the field: registry parameters (voxbake show NAME)
    [grid]                 bounds_min, bounds_max, resolution | voxel_size
    [sparse]               mask = "band" | "inside" | "above", mesh, band, cutoff, margin
    [shape]                mesh, band, displace
    [time]                 time | frames = "1-48", fps, axis, speed
    [output]               files, grid_name, gradient, channels, exr_layout, half, streamed
    [device]               name
"""

from __future__ import annotations

import dataclasses
import os
import re
import unicodedata
from typing import Any

import numpy as np

from voxbake.checks import is_integer, is_number, plain_python
from voxbake.domain.grid import Grid
from voxbake.errors import ParameterError, VoxbakeError
from voxbake.fields.noise import NoiseSpec
from voxbake.fields.registry import NOISE_PARAMS_BY_NAME
from voxbake.job.frames import FrameRange, parse_frames

DEFAULT_RESOLUTION = 128
DEFAULT_BAND_VOXELS = 3.0
# Blender's Volume to Mesh (modifier and node) meshes a grid at its Threshold, 0.1 by default,
# also for a level set: a level set's default band reaches 2 voxels past 0.1 world units so
# that the default conversion finds its surface (grown by 0.1) instead of an empty mesh.
BLENDER_THRESHOLD = 0.1
DEFAULT_BOUNDS = ((-1.0, -1.0, -1.0), (1.0, 1.0, 1.0))
MASKS = ("band", "inside", "above")
EXR_LAYOUTS = ("slices", "atlas")
AXES = ("x", "y", "z")
OUTPUT_SUFFIXES = (".vdb", ".exr", ".usda", ".usdc", ".usd")
USD_OUTPUTS = (".usda", ".usdc", ".usd")  # one stage for the whole job, referencing its VDB files
DEFAULT_FPS = 24.0


FPS_WITHOUT_FRAMES = ("is the rate of a frame range (--frames) or of a USD stage; one time (--time) bakes no "
                      "frames and there is no .usda/.usdc/.usd output")


def fps_applies(frames, files) -> bool:
    """Whether a frame rate does anything: with a frame range, or for a USD stage's time codes."""
    return frames is not None or has_usd(files)


def has_usd(files) -> bool:
    """Whether a USD stage is among `files`."""
    return any(str(f).lower().endswith(USD_OUTPUTS) for f in files)


def exr_layout_applies(files) -> bool:
    """Whether an EXR layout does anything: with an .exr output."""
    return any(str(f).lower().endswith(".exr") for f in files)


class JobError(VoxbakeError, ValueError):
    """A job (or preset) with a bad, missing or conflicting setting; names the section and key."""


def _is_text(v) -> bool:
    """A string that is not empty or blank (a path, a grid or device name)."""
    return isinstance(v, str) and v.strip() != ""


def _is_path_text(v) -> bool:
    """A path's text: not blank, and without a NUL (pathlib's resolve() and every library that
    opens it fail on one: "embedded null byte")."""
    return _is_text(v) and "\0" not in v


def _is_name(v) -> bool:
    """A grid or device name: not blank, and no control characters (a NUL was written into the file; a
    newline or tab makes a name no tool shows as it is)."""
    return _is_text(v) and not any(unicodedata.category(c) == "Cc" for c in v)


@dataclasses.dataclass(frozen=True)
class Domain:
    """Where the field is baked. Without bounds, the grid covers the mesh's or shape's bounds
    plus the band (and [-1, 1]^3 when there is neither); without a size, `resolution` voxels
    (default 128) along the longest axis. `band` is in world units (default: 3 voxels for a
    sparse band; for a shape's level set the larger of 3 voxels and 0.1 + 2 voxels, see
    band_width)."""

    bounds_min: tuple | None = None
    bounds_max: tuple | None = None
    resolution: int | None = None
    voxel_size: float | None = None
    streamed: bool = False
    mask: str | None = None          # sparse: band | inside | above
    mesh: str | None = None          # a mesh file or built-in name, for band and inside
    band: float | None = None
    cutoff: float | None = None
    margin: float | None = None
    shape: str | None = None         # a mesh file or built-in name: trim the field to it
    displace: bool = False           # move the shape's surface by the field (noises)

    @property
    def mode(self) -> str:
        if self.shape is not None:
            return "shape"
        if self.mask is not None:
            return "sparse"
        return "streamed" if self.streamed else "dense"

    @property
    def mesh_name(self) -> str | None:
        return self.shape if self.shape is not None else (self.mesh if self.mask in ("band", "inside") else None)


@dataclasses.dataclass(frozen=True)
class Timing:
    """One time (seconds) or a frame range at `fps` frames per second. Frame F is at
    t = (F - 1) / fps (frame 1 at t = 0, as Houdini's $T and Blender's default start). Fields
    with a time parameter (fire, water) take t; the others move their phase `speed` lattice
    units per second along `axis`."""

    time: float | None = None
    frames: FrameRange | None = None
    fps: float = DEFAULT_FPS
    axis: str = "z"
    speed: float = 1.0

    def times(self) -> list[tuple[int | None, float]]:
        """(frame number, time) of every bake the job makes; frame None for a single bake."""
        if self.frames is None:
            return [(None, 0.0 if self.time is None else self.time)]
        return [(f, (f - 1) / self.fps) for f in self.frames.numbers()]

    @property
    def animated(self) -> bool:
        return self.frames is not None or self.time is not None


@dataclasses.dataclass(frozen=True)
class Outputs:
    files: tuple[str, ...] = ()
    grid_name: str = "density"
    gradient: bool = False
    exr_layout: str = "slices"
    half: bool = False
    channels: tuple[str, ...] | None = None  # a texture's channels to bake and write (None: all)


@dataclasses.dataclass(frozen=True)
class Job:
    field: Any  # NoiseSpec or TextureSpec
    domain: Domain = Domain()
    timing: Timing = Timing()
    outputs: Outputs = Outputs()
    device: str | None = None
    source: str | None = dataclasses.field(default=None, compare=False)  # the preset file, if any

    def field_at(self, time: float):
        """The field at `time` seconds (see Timing)."""
        if not self.timing.animated:
            return self.field
        return self.field.at_time(time, AXES.index(self.timing.axis), self.timing.speed)

    def to_dict(self) -> dict:
        """The job as nested sections (the TOML form); None values and defaults left out."""
        return job_to_dict(self)


def _field_to_dict(field) -> tuple[str, dict]:
    if field.kind == "noise":
        d = {k: (list(v) if isinstance(v, tuple) else v) for k, v in field.to_dict().items() if v is not None}
        return "noise", d
    from voxbake.fields.colormaps import COLORMAPS

    d = {"name": field.texture.name}
    d.update({k: (list(v) if isinstance(v, tuple) else v) for k, v in field.values.items() if v is not None})
    cmap = field.colormap
    if COLORMAPS.get(cmap.name) == cmap:
        if cmap.name != field.texture.colormap:
            d["colormap"] = cmap.name
    else:  # a user ramp: its control points
        d["colormap"] = [[p, *rgb] for p, rgb in cmap.stops]
        if cmap.bands:
            d["bands"] = cmap.bands
    return "texture", d


def _phase_motion(axis: str, speed: float) -> dict:
    """A timing's axis and speed as a preset says them: only where they differ from Timing's
    defaults (they do not apply to fields with a time of their own, which refuse them)."""
    return {k: v for k, v in (("axis", axis), ("speed", speed)) if v != getattr(Timing, k)}


def job_to_dict(job: Job) -> dict:
    section, field = _field_to_dict(job.field)
    if section == "texture" and job.timing.animated:
        field.pop("time", None)  # the [time] section gives a texture's own time (Job.field_at)
    out: dict[str, Any] = {section: field}
    d = job.domain
    grid = {}
    if d.bounds_min is not None:
        grid.update(bounds_min=list(d.bounds_min), bounds_max=list(d.bounds_max))
    if d.resolution is not None:
        grid["resolution"] = d.resolution
    if d.voxel_size is not None:
        grid["voxel_size"] = d.voxel_size
    if grid:
        out["grid"] = grid
    if d.mask is not None:
        out["sparse"] = {k: v for k, v in (("mask", d.mask), ("mesh", d.mesh), ("band", d.band),
                                           ("cutoff", d.cutoff), ("margin", d.margin)) if v is not None}
    if d.shape is not None:
        out["shape"] = {k: v for k, v in (("mesh", d.shape), ("band", d.band), ("displace", d.displace or None))
                        if v is not None}
    t = job.timing
    if t.animated:
        # fps applies to a frame range, and to a USD stage's rate (job_from_dict refuses it elsewhere)
        out["time"] = {**({"fps": t.fps} if fps_applies(t.frames, job.outputs.files) else {}),
                       **_phase_motion(t.axis, t.speed)}
        if t.time is not None:
            out["time"]["time"] = t.time
        if t.frames is not None:
            out["time"]["frames"] = str(t.frames)
    o = job.outputs
    output = {"files": list(o.files)}
    for key, default in (("grid_name", "density"), ("gradient", False), ("exr_layout", "slices"), ("half", False)):
        if getattr(o, key) != default:
            output[key] = getattr(o, key)
    if o.channels is not None:
        output["channels"] = list(o.channels)
    if d.streamed:
        output["streamed"] = True
    out["output"] = output
    if job.device is not None:
        out["device"] = {"name": job.device}
    return out


# --- from the dictionary (TOML) form, every key checked ----------------------------------

SECTION_KEYS = {
    "grid": ("bounds_min", "bounds_max", "resolution", "voxel_size"),
    "sparse": ("mask", "mesh", "band", "cutoff", "margin"),
    "shape": ("mesh", "band", "displace"),
    "time": ("time", "frames", "fps", "axis", "speed"),
    "output": ("files", "grid_name", "gradient", "channels", "exr_layout", "half", "streamed"),
    "device": ("name",),
    "noise": tuple(NOISE_PARAMS_BY_NAME),
    "texture": None,  # name, colormap, bands and the texture's own parameters
}

_TYPES = {
    ("grid", "bounds_min"): ("three numbers", lambda v: isinstance(v, (list, tuple)) and len(v) == 3
                             and all(is_number(x) for x in v)),
    ("grid", "bounds_max"): ("three numbers", lambda v: isinstance(v, (list, tuple)) and len(v) == 3
                             and all(is_number(x) for x in v)),
    ("grid", "resolution"): ("an integer >= 1", lambda v: is_integer(v) and v >= 1),
    ("grid", "voxel_size"): ("a positive number", lambda v: is_number(v) and v > 0),
    ("sparse", "mask"): ('"band", "inside" or "above"', lambda v: v in MASKS),
    ("sparse", "mesh"): ("a mesh file path or built-in name (a path cannot hold a NUL character)", _is_path_text),
    ("sparse", "band"): ("a positive number", lambda v: is_number(v) and v > 0),
    ("sparse", "cutoff"): ("a number", is_number),
    ("sparse", "margin"): ("a number >= 0", lambda v: is_number(v) and v >= 0),
    ("shape", "mesh"): ("a mesh file path or built-in name (a path cannot hold a NUL character)", _is_path_text),
    ("shape", "band"): ("a positive number", lambda v: is_number(v) and v > 0),
    ("shape", "displace"): ("true or false", lambda v: isinstance(v, bool)),
    ("time", "time"): ("a number (seconds)", is_number),
    ("time", "frames"): ('a frame range such as "1-48" or "1-48x2"', lambda v: isinstance(v, (str, int))),
    ("time", "fps"): ("a number in (0, 10000]", lambda v: is_number(v) and 0 < v <= 1e4),
    ("time", "axis"): ('"x", "y" or "z"', lambda v: v in AXES),
    ("time", "speed"): ("a number in [-1e6, 1e6] (lattice units per second)",
                        lambda v: is_number(v) and abs(v) <= 1e6),
    ("output", "files"): ("a list of .vdb, .exr or .usda/.usdc/.usd paths", lambda v: isinstance(v, (list, tuple))
                          and all(_is_text(f) for f in v)),
    ("output", "grid_name"): ("a name that is not empty or blank and holds no control character", _is_name),
    ("output", "gradient"): ("true or false", lambda v: isinstance(v, bool)),
    ("output", "channels"): ('a list of channel names, or "all"', lambda v: v == "all" or (
                             isinstance(v, (list, tuple)) and all(isinstance(c, str) for c in v))),
    ("output", "exr_layout"): ('"slices" or "atlas"', lambda v: v in EXR_LAYOUTS),
    ("output", "half"): ("true or false", lambda v: isinstance(v, bool)),
    ("output", "streamed"): ("true or false", lambda v: isinstance(v, bool)),
    ("device", "name"): ("a device index or name (voxbake devices lists them)",
                         lambda v: _is_name(v)  # no control characters (a NUL passed --dry-run)
                         or (isinstance(v, int) and not isinstance(v, bool))),
}


def _said(value) -> str:
    """A value as the command line says it: a list comma-separated."""
    return ",".join(map(str, value)) if isinstance(value, (list, tuple)) else str(value)


def _fail(source, section: str, message) -> JobError:
    where = f"{source}: " if source else ""
    return JobError(f"{where}[{section}] {message}" if source else f"{message}")


def check_sections(data: dict, source: str | None = None) -> None:
    """Refuse unknown sections and keys, and values of the wrong type, naming them."""
    for section, value in data.items():
        if section not in SECTION_KEYS:
            raise JobError(f"{source + ': ' if source else ''}unknown section [{section}]; allowed: "
                           + ", ".join(f"[{s}]" for s in SECTION_KEYS))
        if not isinstance(value, dict):
            raise JobError(f"{source + ': ' if source else ''}{section} must be a [{section}] table")
        allowed = SECTION_KEYS[section]
        for key, v in value.items():
            if allowed is not None and key not in allowed:
                raise JobError(f"{source + ': ' if source else ''}unknown key {key!r} in [{section}]; allowed: "
                               + ", ".join(allowed))
            if (section, key) in _TYPES:
                what, ok = _TYPES[(section, key)]
                if not ok(v):
                    raise _fail(source, section, f"{key} = {v!r} must be {what}")
    if "noise" in data and "texture" in data:
        raise JobError(f"{source + ': ' if source else ''}a job has one field: [noise] or [texture], not both")


def _field_from(data: dict, source):
    if "texture" in data:
        from voxbake.fields.colormaps import from_control_points
        from voxbake.fields.textures import TextureSpec

        t = dict(data["texture"])
        name = t.pop("name", None)
        if name is None:
            raise _fail(source, "texture", "needs name = TEXTURE")
        cmap, bands = t.pop("colormap", None), t.pop("bands", None)
        try:
            if isinstance(cmap, list):  # bands checked as given: false or 0.0 is no count of bands
                cmap = from_control_points(cmap, bands=0 if bands is None else bands)
            elif bands is not None:
                raise ParameterError("bands goes with a colormap of control points; a named colormap "
                                     "has its own bands")
            return TextureSpec.create(name, colormap=cmap, **t)
        except ParameterError as err:
            raise _fail(source, "texture", err) from None
    try:
        return NoiseSpec.from_params(data.get("noise", {}))
    except ParameterError as err:
        raise _fail(source, "noise", err) from None


def job_from_dict(data: dict, source: str | None = None, typed: dict | None = None) -> Job:
    """A Job from its nested-section form (a parsed preset, or what the CLI typed); every key
    checked, errors name the file (`source`), the section and the key. `typed` (sections of
    keys, as merge's overrides) holds what was typed on top of the file: a refusal of a typed
    key is the option's, as without a file (no file, no section)."""
    try:
        if source and typed:
            check_sections(typed, None)  # a typed key that no section has is the option's
        return _job_from_dict(data, source, typed)
    except JobError as err:
        raise _typed_refusal(err, source, typed) from None


# The refusals of one key's value: "KEY = VALUE ...", "KEY (--option) ...", and a texture's
# "NAME has no parameter 'KEY'"; any other refusal keeps the file's name (it may be the file's).
_ONE_KEY = re.compile(r"^(\w+)(?: = | \(--)|^\w+ has no parameter '(\w+)'")


def _typed_refusal(err: JobError, source, typed) -> JobError:
    """`err` without the file and section where it refuses one key's value and that key was
    typed (the value refused is then the typed one: typed keys replace the file's)."""
    prefix = f"{source}: ["
    if not (source and typed and str(err).startswith(prefix)):
        return err
    section, _, message = str(err)[len(prefix):].partition("] ")
    m = _ONE_KEY.match(message)
    return JobError(message) if m and (m.group(1) or m.group(2)) in typed.get(section, {}) else err


def _job_from_dict(data: dict, source, typed) -> Job:
    if not isinstance(data, dict):  # a list or None failed as "no attribute 'items'"
        raise JobError(f"{source + ': ' if source else ''}a job is a table of sections, got {type(data).__name__}")
    data = plain_python(data)  # numpy's scalars as Python's: the job is saved as TOML
    check_sections(data, source)
    field = _field_from(data, source)
    grid, sparse, shape = data.get("grid", {}), data.get("sparse", {}), data.get("shape", {})
    tsec, output, device = data.get("time", {}), data.get("output", {}), data.get("device", {})
    if ("bounds_min" in grid) != ("bounds_max" in grid):
        raise _fail(source, "grid", "give both bounds_min and bounds_max (or neither, for the default)")
    if "resolution" in grid and "voxel_size" in grid:
        raise _fail(source, "grid", "give resolution or voxel_size, not both")
    # an empty table says nothing: refused rather than read as "no sparse mask" or "no shape"
    if "sparse" in data and not sparse:
        raise _fail(source, "sparse", "is empty: it needs mask = band, inside or above (--sparse MASK), or "
                    "leave [sparse] out for a dense bake")
    if "shape" in data and not shape:
        raise _fail(source, "shape", "is empty: it needs mesh = MESH (a file, or torus, cylinder, sphere; "
                    "--shape MESH), or leave [shape] out")
    if "time" in data and not tsec:  # the section named even without a source: "is empty" needs it
        raise JobError(f"{source + ': ' if source else ''}[time] is empty: it needs time = SECONDS or frames = "
                       "FIRST-LAST (with fps), or leave [time] out for time 0")
    if sparse and shape:
        raise _fail(source, "shape", "a shape bake is sparse already: give [shape] or [sparse], not both")
    # Whether an option applies is decided by its key being there (typed or in the preset), never
    # by its value differing from the default: an explicit default is refused where it does not apply.
    mask = sparse.get("mask")
    for key, masks in (("mesh", ("band", "inside")), ("cutoff", ("above",)), ("margin", ("above",)),
                       ("band", ("band",))):
        if key in sparse and mask not in masks:
            raise _fail(source, "sparse", f"{key} applies to mask {' or '.join(masks)}"
                        + (f", not {mask}" if mask else " (--sparse " + "|".join(masks) + ")"))
    # after the mask's keys: a --band without a mask names itself, not the mask it lacks
    if sparse and "streamed" in output:
        raise _fail(source, "sparse", "sparse bakes are streamed already; give one of sparse and streamed (--streamed)")
    if shape and "streamed" in output:
        raise _fail(source, "shape", "a shape bake is sparse already; it cannot be streamed (--streamed)")
    if sparse and mask is None:
        raise _fail(source, "sparse", "needs mask = band, inside or above")
    if mask in ("band", "inside") and "mesh" not in sparse:
        raise _fail(source, "sparse", f"mask {mask} needs a mesh (a file, or torus, cylinder, sphere)")
    if mask == "above" and "cutoff" not in sparse:
        raise _fail(source, "sparse", "mask above needs a cutoff")
    if shape and "mesh" not in shape:
        raise _fail(source, "shape", "needs a mesh (a file, or torus, cylinder, sphere)")
    if "displace" in shape and field.kind != "noise":
        raise _fail(source, "shape", f"only noises displace a shape ({field.name} is a texture; --displace)")
    typed_time = (typed or {}).get("time", {})
    if "time" in tsec and "frames" in tsec:  # names no key first: the options' where both were typed
        both_typed = "time" in typed_time and "frames" in typed_time
        raise _fail(None if both_typed else source, "time", "give one time or a frame range, not both")
    own = data.get("texture", {})
    # [time] would silently win; a texture time of 0 (its default) beside frames is what
    # --save-job wrote until this release, so that value is taken as unset (as fps = 24 is)
    if "time" in own and own["time"] != 0.0 and ("time" in tsec or "frames" in tsec):
        key = "time" if "time" in tsec else "frames"
        raise JobError(f"{source + ': ' if source else ''}[texture] time = {own['time']!r} and [time] {key} = "
                       f"{tsec[key]!r} both set {field.name}'s time; give one of them")
    frames = None
    if "frames" in tsec:
        try:
            frames = parse_frames(tsec["frames"])
        except ParameterError as err:
            raise _fail(source, "time", err) from None
    if tsec and not ("time" in tsec or "frames" in tsec):
        given = ", ".join(k for k in tsec)  # fps, axis or speed: each rates or moves a time
        raise _fail(None if all(k in typed_time for k in tsec) else source, "time",
                    f"{given} {'needs' if len(tsec) == 1 else 'need'} a time = SECONDS or "
                    "frames = \"FIRST-LAST\" (--time T or --frames FIRST-LAST)")
    files = [str(f) for f in output.get("files", ())]
    # fps rates a frame range or a USD stage; with one time and no stage it does nothing. Jobs
    # saved before this release wrote fps = 24 (the default) with every time, so that value is
    # still read; a typed --fps is refused there by the CLI whatever its value.
    if "fps" in tsec and not fps_applies(tsec.get("frames"), files) and tsec["fps"] != DEFAULT_FPS:
        raise _fail(source, "time", f"fps (--fps) {FPS_WITHOUT_FRAMES}")
    if field.kind == "texture" and field.animated and ("axis" in tsec or "speed" in tsec):
        raise _fail(source, "time", f"axis and speed move the phase of fields without a time of their own; "
                    f"{field.name}'s time drives it (its own speed parameter sets how fast)")
    if field.kind == "texture" and "margin" in sparse:
        raise _fail(source, "sparse", "margin widens a noise's gradient bound; a texture's bricks come from an "
                    f"exact density pass ({field.name} is a texture)")
    if "exr_layout" in output and not exr_layout_applies(files):
        raise _fail(source, "output", "exr_layout applies to .exr outputs, and there is none "
                    "(--exr-layout without an -o FILE.exr)")
    if field.kind == "texture":
        if "gradient" in output:
            raise _fail(source, "output", f"gradient is for noises; {field.name} is a texture (--gradient)")
        if "grid_name" in output:
            raise _fail(source, "output", f"grid_name (--grid-name) is for noises; a texture writes density, Cd "
                        f"and its vector ({field.name} is a texture)")
    channels = None  # every channel; "all" says so (and undoes a preset's list)
    if "channels" in output:
        if field.kind == "noise":
            raise _fail(source, "output", "channels picks a texture's grids; a noise writes its density, and its "
                        f"gradient with gradient = true (--gradient): --channels {_said(output['channels'])} "
                        "does not apply")
    if output.get("channels", "all") != "all":
        from voxbake.bake.dense import check_channels

        try:
            channels = check_channels(field, output["channels"])
        except ParameterError as err:
            raise _fail(source, "output", err) from None
    if "gradient" in output and shape:
        raise _fail(source, "output", "the gradient grid is not baked by shape bakes (--gradient)")
    if "grid_name" in output:
        _check_grid_name(output["grid_name"], bool(output.get("gradient")), bool(shape), files, source)
    domain = Domain(
        bounds_min=tuple(float(v) for v in grid["bounds_min"]) if "bounds_min" in grid else None,
        bounds_max=tuple(float(v) for v in grid["bounds_max"]) if "bounds_max" in grid else None,
        resolution=grid.get("resolution"), voxel_size=float(grid["voxel_size"]) if "voxel_size" in grid else None,
        streamed=bool(output.get("streamed", False)), mask=mask, mesh=sparse.get("mesh"),
        band=float(sparse.get("band", shape.get("band"))) if ("band" in sparse or "band" in shape) else None,
        cutoff=float(sparse["cutoff"]) if "cutoff" in sparse else None,
        margin=float(sparse["margin"]) if "margin" in sparse else None,
        shape=shape.get("mesh"), displace=bool(shape.get("displace", False)))
    timing = Timing(time=float(tsec["time"]) if "time" in tsec else None, frames=frames,
                    fps=float(tsec.get("fps", DEFAULT_FPS)), axis=tsec.get("axis", "z"), speed=float(tsec.get("speed", 1.0)))
    outputs = Outputs(files=tuple(output.get("files", ())), grid_name=output.get("grid_name", "density"),
                      gradient=bool(output.get("gradient", False)), exr_layout=output.get("exr_layout", "slices"),
                      half=bool(output.get("half", False)), channels=channels)
    job = Job(field, domain, timing, outputs, None if "name" not in device else str(device["name"]), source)
    if timing.time is not None:  # the one time's field (a frame range's: voxbake.job.run.check_outputs)
        try:
            job.field_at(timing.time)
        except ParameterError as err:
            raise _fail(source, "time", err) from None
    return job


def _check_grid_name(name: str, gradient: bool, shape: bool, files, source) -> None:
    """A noise's grid name the writers will take, checked before the bake: not another grid's
    (write_vdb refused two grids of one name after the bake), and, with a USD stage, a USD
    identifier (the stage's field:NAME relationship failed in pxr after every frame)."""
    where = f"{source}: [output] " if source else ""
    for other, made in (("gradient", gradient), ("surface", shape)):
        if name == other and made:
            why = "gradient = true (--gradient)" if other == "gradient" else "the shape's level set ([shape], --shape)"
            raise JobError(f"{where}grid_name = {name!r} (--grid-name) is the name of the {other} grid that {why} "
                           "writes beside it; give another name")
    if has_usd(files):
        from voxbake.files.usd import load_pxr  # only for a USD output: pxr is slow to import

        try:
            load_pxr()
        except VoxbakeError as err:
            raise JobError(str(err)) from None
        from pxr import Tf

        if not Tf.IsValidIdentifier(name):
            raise JobError(f"{where}grid_name = {name!r} (--grid-name) is not a USD identifier, which the "
                           "USD stage's field names must be: ASCII letters, digits and _, not starting with a digit")


def resolve_grid(job: Job, mesh=None) -> Grid:
    """The job's grid: its bounds, or `mesh`'s bounds (the domain's mesh or shape, a
    TriangleMesh) plus the band and any displacement, or [-1, 1]^3; `resolution` voxels
    (default 128) along the longest axis of the mesh or bounds, or voxels of `voxel_size`."""
    d = job.domain
    try:
        if d.bounds_min is not None:
            return Grid.from_bounds(d.bounds_min, d.bounds_max, resolution=_resolution(d), voxel_size=d.voxel_size)
        if mesh is None:
            lo, hi = DEFAULT_BOUNDS
            return Grid.from_bounds(lo, hi, resolution=_resolution(d), voxel_size=d.voxel_size)
        lo, hi = (tuple(float(v) for v in b) for b in mesh.bounds)
        extent = max(h - l for l, h in zip(lo, hi))
        voxel = d.voxel_size if d.voxel_size is not None else extent / _resolution(d)
        pad = band_width(job, voxel) + voxel
        if d.displace:
            from voxbake.bake.shape import displacement_reach

            pad += displacement_reach(job.field)
        return Grid.from_bounds([v - pad for v in lo], [v + pad for v in hi], voxel_size=voxel)
    except ParameterError as err:
        raise JobError(f"{job.source}: [grid] {err}" if job.source else str(err)) from None


def _resolution(d: Domain) -> int | None:
    return (DEFAULT_RESOLUTION if d.resolution is None else d.resolution) if d.voxel_size is None else None


def band_width(job: Job, voxel_size: float) -> float:
    """The band half-width in world units: the job's; else for a shape's level set the larger
    of 3 voxels and BLENDER_THRESHOLD + 2 voxels (so that Blender's default Volume to Mesh
    threshold of 0.1 finds a surface), and 3 voxels for a sparse band mask."""
    if job.domain.band is not None:
        return job.domain.band
    if job.domain.shape is not None:
        return max(DEFAULT_BAND_VOXELS * voxel_size, BLENDER_THRESHOLD + 2 * voxel_size)
    return DEFAULT_BAND_VOXELS * voxel_size


def _as_list(value):
    try:
        return list(value)
    except TypeError:
        return value


def make_job(field, files=(), *, grid: Grid | None = None, bounds=None, resolution: int | None = None,
             voxel_size: float | None = None, streamed: bool = False, mask: str | None = None,
             mesh: str | os.PathLike | None = None, band: float | None = None, cutoff: float | None = None,
             margin: float | None = None, shape: str | os.PathLike | None = None, displace: bool = False,
             time: float | None = None, frames=None, fps: float | None = None, axis: str | None = None,
             speed: float | None = None, grid_name: str | None = None, gradient: bool = False,
             exr_layout: str | None = None, half: bool = False, channels=None, device: str | int | None = None) -> Job:
    """A Job from keywords (the Python API's way to say what the CLI and presets say): `field`
    a NoiseSpec or TextureSpec; the domain from `grid` (a Grid: its bounds and voxel size) or
    `bounds` ((x0, y0, z0), (x1, y1, z1)) with `resolution` or `voxel_size`, or from the mesh;
    `mask` "band" | "inside" | "above" for sparse bakes; `shape` a mesh to trim to; `channels`
    a texture's channels to bake and write (density among them; default all). Checked exactly
    as a preset is: a keyword given (not None; the flags streamed, displace, gradient and half,
    bools, when true) is a key of the job, refused where it does not apply whatever its value (fps 24
    with one time, grid_name "density" for a texture); fps defaults to 24, axis to "z", speed
    to 1, grid_name to "density" and exr_layout to "slices"."""
    if getattr(field, "kind", None) not in ("noise", "texture"):
        raise JobError(f"make_job takes a NoiseSpec or TextureSpec, got {type(field).__name__}")
    if isinstance(files, (str, os.PathLike)):  # one path, not its characters
        files = [files]
    if isinstance(files, bytes) or not isinstance(files, (list, tuple)) or not all(
            isinstance(f, (str, os.PathLike)) and not isinstance(f, bytes) for f in files):
        raise JobError(f"files = {files!r} must be output paths (a str or os.PathLike, or a list of them)")
    # flags: given means true, and only a bool says so (half=0 was taken for "not given")
    for key, value in (("streamed", streamed), ("displace", displace), ("gradient", gradient), ("half", half)):
        if not isinstance(value, (bool, np.bool_)):
            raise JobError(f"{key} = {value!r} must be True or False")
    mesh, shape = _path_of(mesh), _path_of(shape)
    if device is not None and not _TYPES[("device", "name")][1](device):  # as a preset's [device] name
        raise JobError(f"device = {device!r} must be {_TYPES[('device', 'name')][0]}")
    section, fdict = _field_to_dict(field)
    if section == "texture" and (time is not None or frames is not None):
        fdict.pop("time", None)  # the job's time or frames set a texture's own time
    data: dict[str, Any] = {section: fdict}
    g: dict[str, Any] = {}
    if grid is not None and not isinstance(grid, Grid):
        raise JobError(f"grid = {grid!r} must be a voxbake Grid (Grid.from_bounds), or use bounds=")
    if grid is not None:
        given = [k for k, v in (("bounds", bounds), ("resolution", resolution), ("voxel_size", voxel_size))
                 if v is not None]
        if given:
            raise JobError(f"{', '.join(given)}: the grid gives the bounds and the voxel size already")
        g = {"bounds_min": list(grid.bounds_min), "bounds_max": list(grid.bounds_max), "voxel_size": grid.voxel_size}
    elif bounds is not None:
        corners = _as_list(bounds) if not isinstance(bounds, (str, bytes)) else bounds
        if not isinstance(corners, list) or len(corners) != 2 or not all(
                isinstance(_as_list(c), list) and not isinstance(c, (str, bytes)) for c in corners):
            raise JobError(f"bounds = {bounds!r} must be two corners, ((x0, y0, z0), (x1, y1, z1))")
        g = {"bounds_min": _as_list(corners[0]), "bounds_max": _as_list(corners[1])}
    if grid is None:
        g.update({k: v for k, v in (("resolution", resolution), ("voxel_size", voxel_size)) if v is not None})
    if g:
        data["grid"] = g
    # a mask's keys without a mask go to [sparse] too, for the check to refuse (never dropped)
    sparse = {k: v for k, v in (("mask", mask), ("mesh", mesh), ("band", None if shape is not None else band),
                                ("cutoff", cutoff), ("margin", margin)) if v is not None}
    if sparse:
        data["sparse"] = sparse
    if shape is not None or displace:
        data["shape"] = {k: v for k, v in (("mesh", shape), ("band", band), ("displace", displace or None))
                         if v is not None}
    if fps is not None and not fps_applies(frames, files):  # given: refused whatever its value
        raise JobError(f"fps = {fps!r} {FPS_WITHOUT_FRAMES}")
    timing = {k: v for k, v in (("time", time), ("frames", None if frames is None else str(frames)), ("fps", fps),
                                ("axis", axis), ("speed", speed)) if v is not None}
    if timing:
        data["time"] = timing
    data["output"] = {"files": [str(f) for f in files]} | {
        k: v for k, v in (("grid_name", grid_name), ("gradient", gradient or None), ("exr_layout", exr_layout),
                          ("half", half or None), ("streamed", streamed or None)) if v is not None}
    if channels is not None:  # any iterable of names as a list; anything else as given, for the check to name
        data["output"]["channels"] = channels if isinstance(channels, str) else _as_list(channels)
    if device is not None:
        data["device"] = {"name": device}
    return job_from_dict(data)


def _path_of(value):
    """An os.PathLike of a str as its text (as `files` takes it); anything else as given, for the
    job's checks to name."""
    if isinstance(value, os.PathLike) and isinstance(os.fspath(value), str):
        return os.fspath(value)
    return value
