"""Presets: a job written as TOML (the sections of voxbake.job.model), read back to the same job.

    [noise]                 # any registry parameter (voxbake show / README table)
    noise = "perlin"
    fractal = "fbm"
    frequency = 4.0
    [grid]
    bounds_min = [-1, -1, -1]   # optional: the mesh's or shape's bounds plus the band, else [-1, 1]^3
    bounds_max = [1, 1, 1]
    resolution = 128            # or voxel_size = 0.02 (default: resolution 128)
    [output]
    files = ["out/perlin.vdb", "out/perlin.exr"]   # frame placeholders: fire_####.vdb, fire_$F4.vdb
    grid_name = "density"   # noises only: the scalar grid's name
    gradient = false        # noises only: also write the analytic gradient as a Vec3 grid "gradient"
    exr_layout = "slices"   # with an .exr output only: or "atlas"
    half = false            # 16-bit floats in the files
    streamed = false        # dense bakes only: bake in slabs straight into the VDB tree
    [sparse]                # only bricks near or inside a mesh, or where the value can pass a cutoff
    mask = "band"           # "band", "inside" or "above"
    mesh = "donut.obj"      # band and inside; a file relative to the preset, or torus, cylinder, sphere
    band = 0.05             # band half-width, world units (default 3 voxels)
    cutoff = 0.3            # above
    margin = 0.0            # above: added to the first-order bound
    [shape]                 # trim the field to a closed mesh, written with its level set "surface"
    mesh = "torus"
    band = 0.15             # level-set half-width, world units (default max(3 voxels, 0.1 + 2 voxels))
    displace = false        # noises only: move the surface by the noise
    [time]
    frames = "1-48"         # or time = 0.5 (seconds)
    fps = 24.0
    axis = "z"              # fields without a time parameter move their phase along this axis
    speed = 1.0             # lattice units per second
    [device]
    name = "pocl"           # index or part of the name in `voxbake devices`

A texture preset has a [texture] section instead of [noise]: name, colormap (a name or
[[position, r, g, b], ...]), bands (with control points), and the texture's parameters and
noise controls. Every key is checked: an unknown key, a wrong type or a value out of range is
refused with the file, the key and what is allowed, and so is a key where it does not apply,
whatever its value (grid_name in a texture preset, exr_layout without an .exr output, fps
with one time and no USD stage).
"""

from __future__ import annotations

import copy
import os
import stat
import tomllib
from pathlib import Path

import tomli_w

from voxbake.checks import check_path
from voxbake.domain.mesh import BUILT_IN_MESHES
from voxbake.errors import VoxbakeError
from voxbake.files.atomic import atomic_output, check_output_path
from voxbake.job.model import (Job, JobError, check_sections, exr_layout_applies, fps_applies, job_from_dict,
                               job_to_dict)


class PresetError(VoxbakeError):
    """A preset file that cannot be read or holds a bad key or value."""


MAX_PRESET_BYTES = 1 << 20  # a preset is a few hundred bytes; past this it is not one


def _preset_text(path: Path) -> str:
    """The preset's text, from a regular file of at most MAX_PRESET_BYTES (a FIFO would block
    the read forever, /dev/zero fill the memory)."""
    with open(path, "rb", opener=lambda p, flags: os.open(p, flags | os.O_NONBLOCK)) as f:
        info = os.fstat(f.fileno())
        if not stat.S_ISREG(info.st_mode):
            raise PresetError(f"{path}: not a regular file (a pipe, a device or a socket); a preset is a .toml file")
        if info.st_size > MAX_PRESET_BYTES:
            raise PresetError(f"{path}: {info.st_size:,} bytes is not a preset (at most {MAX_PRESET_BYTES:,})")
        data = f.read(MAX_PRESET_BYTES + 1)
        if len(data) > MAX_PRESET_BYTES:  # grown since its size was read
            raise PresetError(f"{path}: more than {MAX_PRESET_BYTES:,} bytes is not a preset")
        return data.decode("utf-8")


def read_preset(path) -> dict:
    """A preset file's sections, checked, with mesh paths made relative to the file (like an
    include); PresetError names the file and key."""
    path = check_path(path, "a preset's path", JobError)
    try:
        data = tomllib.loads(_preset_text(path))
    except OSError as err:
        raise PresetError(f"{path}: cannot read preset ({err.strerror})") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as err:
        raise PresetError(f"{path}: not valid TOML ({err})") from None
    except ValueError as err:  # a NUL in the path ("embedded null byte")
        raise PresetError(f"{str(path)!r}: cannot read preset ({err})") from None
    if not data:  # an emptied or truncated file is not "the defaults"
        raise PresetError(f"{path}: the preset is empty (no sections, no keys): nothing to bake; "
                          "a preset names at least its field ([noise] or [texture]) or its outputs")
    try:
        check_sections(data, str(path))
    except VoxbakeError as err:
        raise PresetError(str(err)) from None
    for section in ("sparse", "shape"):
        mesh = data.get(section, {}).get("mesh")
        if isinstance(mesh, str) and mesh not in BUILT_IN_MESHES:
            data[section]["mesh"] = str((path.parent / mesh).resolve())
    return data


def merge(base: dict, overrides: dict) -> dict:
    """`overrides` (sections of typed options) on top of `base` (a preset's): keys replace keys;
    giving resolution or voxel_size replaces the other; a field section of another kind replaces
    it. Options override the preset (README), so a setting of one kind replaces base's of that
    kind, which is never refused in its stead: a time or frame range replaces base's time and
    frames (and a texture's own time); a colormap replaces base's and its bands; a sparse
    mask, shape or streamed bake of another kind
    replaces base's domain with its keys; and base's exr_layout and fps go with the outputs or
    frames they applied to (no .exr left; neither frames nor a USD stage). What `overrides`
    says is kept whole, for the job's checks to refuse where it does not apply."""
    if not isinstance(overrides, dict) or not all(isinstance(v, dict) for v in overrides.values()):
        raise JobError(f"overrides = {overrides!r} must be a dict of sections, each a dict of keys "
                       "({'grid': {'resolution': 64}})")
    out = copy.deepcopy(base)
    typed_time = overrides.get("time", {})
    if "time" in typed_time or "frames" in typed_time:
        for k in ("time", "frames"):
            out.get("time", {}).pop(k, None)
        if isinstance(out.get("texture"), dict):
            out["texture"].pop("time", None)
    domain = _domain(overrides)
    if domain is not None and domain != _domain(base):
        # the mesh goes on to a domain that takes one (band, inside or shape) unless one is typed
        mesh = next((out[k]["mesh"] for k in ("sparse", "shape") if isinstance(out.get(k), dict)
                     and "mesh" in out[k]), None)
        out.pop("sparse", None)
        out.pop("shape", None)
        if isinstance(out.get("output"), dict):
            out["output"].pop("streamed", None)
        kept = domain[0] == "shape" or domain in (("sparse", "band"), ("sparse", "inside"))
        if mesh is not None and kept and "mesh" not in overrides.get(domain[0], {}):
            out.setdefault(domain[0], {})["mesh"] = mesh
    for section, values in overrides.items():
        if section == "grid" and ("resolution" in values or "voxel_size" in values):
            for k in ("resolution", "voxel_size"):
                out.get("grid", {}).pop(k, None)
        if section in ("noise", "texture"):
            other = "texture" if section == "noise" else "noise"
            if other in out and values.get("name", values.get("noise")) is not None:
                out.pop(other)
        if section == "texture" and "colormap" in values and "bands" not in values:
            out.get("texture", {}).pop("bands", None)  # the preset's ramp's bands go with it
        out.setdefault(section, {}).update(values)
    output, timing = out.get("output"), out.get("time")
    typed_output = overrides.get("output", {})
    if isinstance(output, dict) and isinstance(output.get("files"), list):
        files = [str(f) for f in output["files"]]
        if "files" in typed_output and "exr_layout" not in typed_output and not exr_layout_applies(files):
            output.pop("exr_layout", None)
        replaced = "files" in typed_output or "time" in typed_time or "frames" in typed_time
        if isinstance(timing, dict) and "fps" in timing and "fps" not in typed_time and replaced and \
                ("time" in timing or "frames" in timing) and not fps_applies(timing.get("frames"), files):
            timing.pop("fps")
    return out


def _domain(sections: dict):
    """The domain `sections` choose, where they choose one: ("shape",), ("sparse", MASK) or
    ("streamed",); None where they leave it to another's sections or the default."""
    if isinstance(sections.get("shape"), dict) and "mesh" in sections["shape"]:
        return ("shape",)
    if isinstance(sections.get("sparse"), dict) and "mask" in sections["sparse"]:
        return ("sparse", sections["sparse"]["mask"])
    if isinstance(sections.get("output"), dict) and "streamed" in sections["output"]:
        return ("streamed",)
    return None


def load_job(path, overrides: dict | None = None) -> Job:
    """The job of a preset file, with `overrides` on top; errors name the file and key."""
    data = merge(read_preset(path), {} if overrides is None else overrides)
    try:
        return job_from_dict(data, str(path), overrides)
    except VoxbakeError as err:
        raise PresetError(str(err)) from None


def job_toml(job: Job, folder=None) -> str:
    """The job as TOML text: load_job of it gives the same job. Mesh files are written relative
    to `folder` (where the preset will live: read_preset takes them relative to the file), or
    as absolute paths when no folder is given."""
    _check_job(job, "job_toml")
    data = job_to_dict(job)
    for section in ("sparse", "shape"):
        mesh = data.get(section, {}).get("mesh")
        if mesh is not None and mesh not in BUILT_IN_MESHES:
            absolute = Path(mesh).resolve()
            data[section]["mesh"] = os.path.relpath(absolute, Path(folder).resolve()) if folder else str(absolute)
    return tomli_w.dumps(data)


def save_job(job: Job, path) -> Path:
    """Write the job as a TOML preset, atomically (mesh files relative to it)."""
    _check_job(job, "save_job")
    path = check_output_path(path, (".toml",))
    with atomic_output(path) as tmp:
        Path(tmp).write_text(job_toml(job, path.parent))
    return path


def _check_job(job, function: str) -> None:
    if not isinstance(job, Job):  # a str or dict failed as "no attribute 'field'"
        raise JobError(f"{function} takes a Job (make_job, load_job), got {type(job).__name__}")
