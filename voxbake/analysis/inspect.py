"""What is in a .vdb or .exr file: grids, types, classes, transforms, bounds, statistics."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np

from voxbake.errors import VoxbakeError, not_a_file
from voxbake.checks import check_path, check_text_path
from voxbake.openvdb_binding import vdb

HISTOGRAM_BINS = 16
MAX_DENSE_VOXELS = 1 << 28  # statistics read the active bounding box as one array


class InspectError(VoxbakeError):
    """A file that cannot be inspected."""


@dataclasses.dataclass
class GridReport:
    """One grid. `values` ([x, y, z] or [x, y, z, c] over the active bounding box, NaN where
    inactive; a level set's inactive voxels read its signed background) is kept for rendering
    and left out of to_dict(). Statistics are of the active voxels."""

    name: str
    value_type: str
    grid_class: str
    voxel_size: tuple
    origin: tuple  # world position of voxel (0, 0, 0)
    bbox_min: tuple
    bbox_max: tuple
    active_voxels: int
    min: float
    max: float
    mean: float
    histogram: list  # counts over `bins` equal steps from min to max
    bin_edges: list
    metadata: dict
    values: np.ndarray | None = None
    nonfinite_voxels: int = 0  # active voxels holding inf or NaN (a component of a vector), left out of the statistics

    @property
    def has_statistics(self) -> bool:
        """False for a grid without active (finite) voxels: min, max and mean are then NaN."""
        return self.active_voxels > 0 and all(math.isfinite(v) for v in (self.min, self.max, self.mean))

    def to_dict(self) -> dict:
        """The report as JSON-ready values: min, max and mean of no voxels are null (with the
        reason under "statistics"), never NaN, which is not JSON."""
        d = dataclasses.asdict(self)
        d.pop("values")
        if not self.has_statistics:
            d.update(min=None, max=None, mean=None,
                     statistics="no active voxels" if self.active_voxels == 0 else "no finite values")
        return d


STATS_CHUNK = 1 << 22  # values converted to float64 at a time (32 MiB), not the whole grid at once


def _stats(values: np.ndarray):
    """min, max, mean, histogram and bin edges of the finite values (vector lengths for vectors);
    NaN statistics and empty histograms when there are none (see GridReport.to_dict). Sums,
    lengths and bin widths are float64: float32 values near its 3.4e38 limit overflow float32."""
    if values.ndim == 3:
        finite = values[np.isfinite(values)]
    else:
        rows = values[np.isfinite(values).all(axis=-1)]
        finite = np.empty(len(rows), np.float64)
        for at in range(0, len(rows), STATS_CHUNK):
            finite[at:at + STATS_CHUNK] = np.linalg.norm(rows[at:at + STATS_CHUNK].astype(np.float64), axis=-1)
    if finite.size == 0:
        return math.nan, math.nan, math.nan, [], []
    lo, hi = float(finite.min()), float(finite.max())
    # numpy widens a constant's range by 0.5 each side, which 1e20 does not notice (0-wide bins)
    pad = max(0.5, float(np.spacing(abs(lo))) * HISTOGRAM_BINS) if lo == hi else 0.0
    counts, edges = np.zeros(HISTOGRAM_BINS, np.int64), None
    for at in range(0, finite.size, STATS_CHUNK):  # one range for every chunk: the counts add up
        part, edges = np.histogram(finite[at:at + STATS_CHUNK].astype(np.float64), bins=HISTOGRAM_BINS,
                                   range=(lo - pad, hi + pad))
        counts += part
    return lo, hi, float(finite.mean(dtype=np.float64)), counts.tolist(), edges.tolist()


def _nonfinite(values: np.ndarray) -> int:
    """Voxels of `values` ([x, y, z] or [x, y, z, c]) that are not finite (any component)."""
    bad = ~np.isfinite(values)
    return int(np.count_nonzero(bad if values.ndim == 3 else bad.any(axis=-1)))


def _jsonable(value):
    try:
        json.dumps(value)
        return value
    except TypeError:
        return str(value)


SUPPORTED_VALUE_TYPES = ("float", "vec3s")


def _type_words(value_type: str) -> str:
    if value_type.startswith("ptdata"):
        return "a point data grid"
    return f"{'an' if value_type[0] in 'aeiou' else 'a'} {value_type} grid"


def check_vdb_input(path) -> list:
    """The grid descriptors of a .vdb file to be read, after checking that it is complete and
    holds only grids voxbake reads (float and vec3s): InspectError names the problem."""
    from voxbake.files.atomic import IncompleteFile
    from voxbake.files.verify import read_vdb_descriptors

    try:
        descriptors, _ = read_vdb_descriptors(path)
    except IncompleteFile as err:
        raise InspectError(f"{path}: not a readable OpenVDB file ({err})") from None
    except OSError as err:  # no permission, a folder in the way
        raise InspectError(f"{path}: cannot read ({err.strerror or type(err).__name__})") from None
    if not descriptors:
        raise InspectError(f"{path}: the file holds no grids")
    unsupported = [d for d in descriptors if d.value_type not in SUPPORTED_VALUE_TYPES]
    if unsupported:
        raise InspectError(f"{path}: " + ", ".join(f"grid {d.name!r} is {_type_words(d.value_type)}"
                                                   for d in unsupported)
                           + f"; voxbake reads {' and '.join(SUPPORTED_VALUE_TYPES)} grids")
    return descriptors


def inspect_vdb(path) -> list[GridReport]:
    from voxbake.files.verify import quiet_native_output

    check_vdb_input(path)
    try:
        with quiet_native_output():
            grids, _ = vdb.readAll(str(path))
    except (RuntimeError, OSError, ValueError, TypeError, KeyError, IndexError) as err:
        raise InspectError(f"{path}: not a readable OpenVDB file ({str(err).splitlines()[0] if str(err) else type(err).__name__})") from None
    reports = []
    for g in grids:
        count = int(g.activeVoxelCount())
        vector = g.valueTypeName.startswith("vec3")
        meta = {k: _jsonable(g[k]) for k in g.metadata.keys()} if hasattr(g, "metadata") else {}
        if count:
            lo, hi = g.evalActiveVoxelBoundingBox()
            shape = [h - l + 1 for l, h in zip(lo, hi)]
            if math.prod(shape) > MAX_DENSE_VOXELS:
                raise InspectError(f"{path}: grid {g.name!r} spans {shape} voxels, too many to read "
                                   f"densely for statistics")
            values = np.zeros(shape + ([3] if vector else []), dtype=np.float32)
            background = g.background
            # inactive voxels read NaN: the binding rewrites old-background values on a new one
            g.background = (math.nan,) * 3 if vector else math.nan
            g.copyToArray(values, ijk=lo)
            g.background = background
        else:
            lo = hi = (0, 0, 0)
            values = np.zeros((0, 0, 0), np.float32)
        vmin, vmax, mean, hist, edges = _stats(values)
        # inactive voxels read NaN here, so the active ones that hold NaN or inf are the rest
        nonfinite = _nonfinite(values) - (values.size // (3 if vector else 1) - count) if count else 0
        if count and g.gridClass == vdb.GridClass.LEVEL_SET:
            # a level set's inactive voxels mean something (+band outside, -band inside after
            # the flood fill): the values kept for pictures read them, so only the surface is at 0
            values = np.zeros(values.shape, np.float32)
            g.copyToArray(values, ijk=lo)
        t = g.transform
        reports.append(GridReport(
            g.name, g.valueTypeName, str(g.gridClass).split(".")[-1].lower(), tuple(t.voxelSize()),
            tuple(t.indexToWorld((0, 0, 0))), tuple(lo), tuple(hi), count, vmin, vmax, mean, hist, edges,
            meta, values, max(nonfinite, 0)))
    return reports


def inspect_exr(path) -> list[GridReport]:
    import OpenEXR

    from voxbake.files.exr import read_exr_channels

    from voxbake.files.atomic import IncompleteFile
    from voxbake.files.verify import check_exr_file, quiet_native_output

    try:
        with quiet_native_output():
            header = dict(OpenEXR.File(str(path), header_only=True).parts[0].header)
    except (RuntimeError, OSError, IndexError) as err:
        raise InspectError(f"{path}: not a readable OpenEXR file ({str(err).splitlines()[0]})") from None
    try:  # the header of a truncated file reads fine: every part's pixels must be there
        check_exr_file(path)
    except IncompleteFile as err:
        raise InspectError(f"{path}: not a readable OpenEXR file ({err})") from None
    if "voxbake:dims" not in header:
        raise InspectError(f"{path}: an EXR image without voxbake's volume attributes "
                           "(voxbake:dims); not a volume")
    values, names, header = read_exr_channels(path)
    values = values.astype(np.float32)
    if values.ndim == 3:
        values = values[..., np.newaxis]
    vs = float(header["voxbake:voxelSize"])
    dims = values.shape[:3]
    reports = []
    for name, channels in _exr_grids(names):
        columns = [names.index(c) for c in channels]
        grid = values[..., columns[0]] if len(columns) == 1 else values[..., columns]
        vmin, vmax, mean, hist, edges = _stats(grid)
        reports.append(GridReport(
            name, "float" if grid.ndim == 3 else "vec3s", header["voxbake:layout"], (vs, vs, vs),
            tuple(float(v) for v in header["voxbake:origin"]), (0, 0, 0), tuple(d - 1 for d in dims),
            int(np.prod(dims)), vmin, vmax, mean, hist, edges,
            {"layout": header["voxbake:layout"], "channels": " ".join(channels)}, grid, _nonfinite(grid)))
    return reports


def _exr_grids(names: list[str]) -> list[tuple[str, tuple]]:
    """(grid name, its channels) for an EXR's channels, named as the .vdb of the same bake names
    its grids (voxbake.job.run writes them so): R, G, B are "Cd", NAME.x .y .z the vector NAME,
    every other channel a scalar grid of its name. A name a channel already has is not taken
    for a vector: its components are then scalars too."""
    groups = {"Cd": ("R", "G", "B")}
    groups.update({n[:-2]: tuple(n[:-1] + a for a in "xyz") for n in names if n.endswith(".x") and len(n) > 2})
    vectors = {name: chans for name, chans in groups.items()
               if name not in names and all(c in names for c in chans)}
    grids, taken = [], set()
    for n in names:  # in the order of the channels: Cd first, as the bake writes it
        if n in taken:
            continue
        vector = next(((name, chans) for name, chans in vectors.items() if n in chans), None)
        grids.append(vector or (n, (n,)))
        taken.update(grids[-1][1])
    return grids


def inspect_file(path) -> list[GridReport]:
    """Reports on every grid of a .vdb file, or of a voxbake .exr file (its channels grouped
    into the grids the bake wrote: see _exr_grids)."""
    path = check_path(path, "a volume file's path", InspectError)
    if path.is_dir():
        raise InspectError(f"{path}: is a folder, not a file; give a .vdb or .exr file")
    if not path.is_file():
        raise InspectError(f"{path}: {not_a_file(path)}")
    check_text_path(str(path), InspectError)  # OpenVDB and OpenEXR open UTF-8 names only
    suffix = path.suffix.lower()
    if suffix == ".vdb":
        return inspect_vdb(path)
    if suffix == ".exr":
        return inspect_exr(path)
    raise InspectError(f"{path}: unknown format {suffix or '(none)'!r}; volumes are read from .vdb and .exr files")
