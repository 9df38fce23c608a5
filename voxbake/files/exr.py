"""Writing volumes as OpenEXR images: a stack of z slices, or a 2D atlas of slices.

Slices are images with rows along y and columns along x; row 0 is y = ny-1 (EXR images run
top to bottom, volumes y up), so a slice looks as the volume does seen from +z. Every file
carries the grid in header attributes: voxbake:voxelSize, voxbake:origin (centre of voxel
(0, 0, 0), world units), voxbake:dims (nx, ny, nz) and voxbake:layout; slice parts carry
voxbake:slice (their z index), atlases voxbake:tiles (columns, rows). Atlas tiles run in reading
order from the top left: slice k is tile (k % columns, k // columns), the flipbook layout game
engines import as 3D textures.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import OpenEXR

from voxbake.version import __version__
from voxbake.files.atomic import atomic_output, check_output_path
from voxbake.files.atomic import IncompleteFile
from voxbake.files.half import check_half_range
from voxbake.files.verify import UnreadableFile, _part_name, check_exr_file, exr_verifier, quiet_native_output
from voxbake.errors import OutputError, ParameterError
from voxbake.domain.grid import Grid

LAYOUTS = ("slices", "atlas")


def _channels(values: np.ndarray, names) -> list[str]:
    count = 1 if values.ndim == 3 else (values.shape[3] if values.ndim == 4 else None)
    if count is not None and names is not None and len(names) != count:  # the extra or missing would be lost
        raise ParameterError(f"channel_names has {len(names)} names for {count} channel{'s' * (count != 1)}")
    if values.ndim == 3:
        return list(names or ["Y"])
    if values.ndim == 4 and names is not None:
        return list(names)
    if values.ndim == 4 and values.shape[3] in (3, 4):
        return ["R", "G", "B", "A"][: values.shape[3]]
    raise ParameterError(f"EXR volumes are (nx, ny, nz) or (nx, ny, nz, 3|4) (or any channel count with "
                         f"names), got {values.shape}")


def _image(slice_xy: np.ndarray) -> np.ndarray:
    """[x, y, ...] slice -> [row, column, ...] image, row 0 at the top (y = ny-1)."""
    return np.ascontiguousarray(np.swapaxes(slice_xy, 0, 1)[::-1])


def _header(grid: Grid, layout: str, dims) -> dict:
    return {"compression": OpenEXR.ZIP_COMPRESSION, "voxbake:voxelSize": float(grid.voxel_size),
            "voxbake:origin": np.array(grid.origin, dtype=np.float32),
            "voxbake:dims": np.array(dims, dtype=np.int32), "voxbake:layout": layout,
            "voxbake:version": __version__}


def write_exr(path, values: np.ndarray, grid: Grid, *, layout: str = "slices", half: bool = False,
              channel_names=None, columns: int | None = None) -> Path:
    """Write a volume indexed [x, y, z] (or [x, y, z, c] for colour) as EXR, atomically."""
    path = check_output_path(path, (".exr",))
    if layout not in LAYOUTS:
        raise ParameterError(f"layout = {layout!r}: use one of {', '.join(LAYOUTS)}")
    values = np.asarray(values)
    if not np.issubdtype(values.dtype, np.floating) and not np.issubdtype(values.dtype, np.integer):
        raise ParameterError(f"EXR values must be real numbers, got {values.dtype}")  # complex: its real part
    names = _channels(values, channel_names)
    nx, ny, nz = values.shape[:3]
    if (nx, ny, nz) != tuple(grid.dims):  # the header would place them on another grid
        raise ParameterError(f"values of shape {values.shape} do not match the grid's dims {tuple(grid.dims)}")
    if half and values.size:
        peaks = np.abs(values).reshape(-1, len(names)).max(axis=0)  # per channel, the last axis
        for name, peak in zip(names, peaks):
            check_half_range(f"EXR channel {name!r}", float(peak))
    dtype = np.float16 if half else np.float32
    with np.errstate(over="ignore", invalid="ignore"):  # what overflows is counted and refused below
        data = values.astype(dtype)
    bad = int(np.count_nonzero(~np.isfinite(data)))  # after the cast: float64 past 3.4e38 is inf here
    if bad:
        raise ParameterError(f"{bad:,} of the {data.size:,} values are NaN or inf (as float32): an EXR volume "
                             "of them is no volume")
    if layout == "slices":
        parts = []
        for k in range(nz):
            img = _image(data[:, :, k])
            chans = {names[0]: img} if img.ndim == 2 else {n: np.ascontiguousarray(img[..., c])
                                                            for c, n in enumerate(names)}
            header = {**_header(grid, "z-slices", (nx, ny, nz)), "voxbake:slice": k}
            parts.append(OpenEXR.Part(header, chans, f"z{k:04d}"))
        exr = OpenEXR.File(parts)
    else:
        cols = columns or math.ceil(math.sqrt(nz))
        rows = math.ceil(nz / cols)
        atlas = np.zeros((rows * ny, cols * nx) + data.shape[3:], dtype=dtype)
        for k in range(nz):
            r, c = divmod(k, cols)
            atlas[r * ny:(r + 1) * ny, c * nx:(c + 1) * nx] = _image(data[:, :, k])
        chans = {names[0]: atlas} if atlas.ndim == 2 else {n: np.ascontiguousarray(atlas[..., c])
                                                            for c, n in enumerate(names)}
        header = {**_header(grid, "atlas", (nx, ny, nz)), "voxbake:tiles": np.array([cols, rows], np.int32)}
        exr = OpenEXR.File(header, chans)
    with atomic_output(path, verify=exr_verifier(nz if layout == "slices" else 1, names)) as tmp:
        write_exr_file(exr, tmp, path)
    return path


def write_exr_file(exr, tmp, path) -> None:
    """exr.write(tmp); OpenEXR's error (it names the cause: "No space left on device") as one line."""
    try:
        with quiet_native_output():
            exr.write(str(tmp))
    except (RuntimeError, OSError) as err:
        text = str(err).splitlines()[0] if str(err) else type(err).__name__
        raise OutputError(f"{path}: writing failed ({text.replace(str(tmp), path.name)}); nothing was written") from None


def read_exr_volume(path) -> tuple[np.ndarray, dict]:
    """Read a file written by write_exr back into an [x, y, z(, c)] array and its header."""
    volume, _, header = read_exr_channels(path)
    return volume, header


def read_exr_channels(path) -> tuple[np.ndarray, list[str], dict]:
    """read_exr_volume's array and header, with the names of its channels in the order of the
    array's last axis (one name for an [x, y, z] array): R, G, B, A, Y first, then the rest
    in the file's (alphabetical) order."""
    try:
        f = check_exr_file(path)
    except IncompleteFile as err:
        raise UnreadableFile(f"{path}: {err}") from None
    header = dict(f.parts[0].header)
    missing = [k for k in ("voxbake:dims", "voxbake:layout", "voxbake:voxelSize", "voxbake:origin") if k not in header]
    if missing:
        raise UnreadableFile(f"{path}: an EXR image without voxbake's volume attributes ({', '.join(missing)})")
    nx, ny, nz = (int(v) for v in header["voxbake:dims"])
    expected = nz if header["voxbake:layout"] == "z-slices" else 1
    if len(f.parts) != expected:
        raise UnreadableFile(f"{path}: {len(f.parts)} parts where voxbake:dims {(nx, ny, nz)} needs {expected}")

    first = ("R", "G", "B", "A", "Y")
    names = sorted(f.parts[0].channels, key=lambda n: first.index(n) if n in first else len(first))
    for p in f.parts[1:]:  # one volume: every slice holds the same channels
        if sorted(p.channels) != sorted(names):
            raise UnreadableFile(f"{path}: part {_part_name(p)!r} holds channels {sorted(p.channels)}, "
                                 f"not {sorted(names)} as the first does")

    def stack(chans: dict):
        arrays = [chans[n].pixels for n in names]
        return arrays[0] if len(arrays) == 1 else np.stack(arrays, axis=-1)

    if header["voxbake:layout"] == "z-slices":
        slices = [stack(p.channels) for p in sorted(f.parts, key=lambda p: int(p.header["voxbake:slice"]))]
    else:
        atlas = stack(f.parts[0].channels)
        cols = int(header["voxbake:tiles"][0])
        slices = [atlas[(k // cols) * ny:(k // cols + 1) * ny, (k % cols) * nx:(k % cols + 1) * nx]
                  for k in range(nz)]
    volume = np.stack([np.swapaxes(img[::-1], 0, 1) for img in slices], axis=2)
    return volume, names, header
