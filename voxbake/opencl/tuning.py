"""Launch shapes of the row kernels, per device: measured once per device and driver and kept
on disk beside the program cache, like a built program.

What is tuned: the work-items per work-group of the dense row kernels (``vb_bake_dense_rows``:
groups of that many rows, along z or split between z and y where that pads less, padded to
whole groups; row_launch) and of the run
kernels (``vb_bake_dense_runs``: that many runs of rows, 4 along z by the rest along y;
run_launch; measured through them where the device takes runs, as the default noise's bake
does). A device that was never tuned
gets ``DEFAULT_ROW_GROUP``, which was measured best on the Intel AVX-512 machine of
docs/performance.md; ``voxbake bench --tune`` measures the device at
hand and stores its choice under a key of the device name, OpenCL and driver versions, the
platform version, the kernel sources and the voxbake version, so a driver update or a kernel
change measures again. The values of a bake never depend on it: each work-item computes its
own row (or run), whatever the group it is in.

Two reads of the row kernels are measured the same way and kept in the same record: the
shared-cell reads (``share_cells``: one vector load and a register permute for a row whose
lanes share consecutive cells, VB_SHARE_CELLS in vb_row.h) and Perlin 1985's pair reads
(``classic_pairs``, VB_CLASSIC_PAIRS). Each is built both ways at the device's row width and
the faster kept where it is not the kernels' own rule (device_defines gives the field
programs of that width its -D); a device never tuned takes the kernels' rules of its
instruction set (shared cells on AVX2, pair reads on AVX, both without AVX-512). Either way
the same values.

The row width (voxels per work-item, VB_W) is a rule, not a measurement: 16 lanes where the
device's preferred float vector holds 16 (AVX-512, where PoCL lowers the 16-lane table
lookups of vb_row.h to single permutes), else 8. Checked on both CPU families: on an AVX2 AMD
EPYC (Zen 2) 8 lanes baked 1-octave Perlin at 543 M samples/s against 391 for 16 (256^3,
interleaved; 8-octave fBm 45 and 45), on the AVX-512 Intel Xeon 16 was the faster.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import tempfile

from voxbake.errors import OutputError
from voxbake.opencl.programs import CACHE_ENV, _sources_digest, cache_dir, check_writable_cache
from voxbake.opencl.runtime import Runtime
from voxbake.version import __version__

# PoCL's own choice of group for this kernel overflowed its stack (a segfault at 64^3), so the
# launch always names one; one item per group spent more time scheduling than baking (389 vs
# 572 M samples/s for 16 at 256^3, Intel AVX-512).
DEFAULT_ROW_GROUP = 16
CANDIDATES = (4, 8, 16, 32, 64)  # work-items per group tried by voxbake.bench.tune
# A run group's items along z: a column's consecutive runs in one group write its voxels in
# order. AMD Zen 2, 256^3, one octave (M samples/s): (4, 4) 943, (4, 1) 933, (1, 1) 885,
# (1, 4) 853, (1, 16) 771 runs along (z, y); fBm 8 56-59 whatever the shape.
RUN_GROUP_Z = 4
# Items per group along z of the per-voxel grid kernels (voxel_launch). Fire's vector field at
# 100^3, 128^3 and 200^3 (AMD Zen 2, M samples/s): 828-838 in (64, 1), 545-912 in (8, 8),
# 515-829 in PoCL's own choice, which was a new shape, so a new compile, for every grid size.
VOXEL_GROUP_Z = 64

_memo: dict = {}
# The read knobs a record may choose, and the -D of vb_row.h each sets (0 or 1).
KNOBS = {"share_cells": "VB_TUNE_SHARE_CELLS", "classic_pairs": "VB_TUNE_CLASSIC_PAIRS"}
KNOB_LABELS = {"share_cells": "shared-cell", "classic_pairs": "Perlin 1985's pair"}
# A knob that only one basis reads goes into that basis's programs alone (VB_BASIS): the others
# would be built again for an option they never read.
KNOB_BASIS = {"classic_pairs": "vb_perlin_classic"}
_trial: dict = {}  # knobs tune() is timing (trial): they stand in for the record's


def row_width(runtime: Runtime) -> int:
    """Voxels per work-item of the row kernels on `runtime`: 16 or 8 (see the module doc)."""
    return 16 if runtime.device.preferred_vector_width_float >= 16 else 8


def tuning_key(runtime: Runtime) -> str:
    d, p = runtime.device, runtime.platform
    h = hashlib.sha256(_sources_digest())
    for part in (d.name, d.version, d.driver_version, p.name, p.version, __version__):
        h.update(part.encode() + b"\0")
    return h.hexdigest()


def _path(runtime: Runtime):
    return cache_dir() / f"tuning-{tuning_key(runtime)}.json"


def stored(runtime: Runtime) -> dict | None:
    """The stored measurement of `runtime`'s device, or None when it was never tuned."""
    key = (runtime.context, str(cache_dir()))
    if key not in _memo:
        try:
            record = json.loads(_path(runtime).read_text())
        except (OSError, ValueError):
            record = None
        _memo[key] = record if isinstance(record, dict) else None  # a damaged record ([1], 7) is none
    return _memo[key]


def row_group(runtime: Runtime) -> int:
    """Work-items per work-group of vb_bake_dense_rows on `runtime`: the measured best where
    the device was tuned, else DEFAULT_ROW_GROUP."""
    found = stored(runtime)
    if found and found.get("row_group") in CANDIDATES:
        return int(found["row_group"])
    return DEFAULT_ROW_GROUP


def device_defines(runtime: Runtime, basis: str | None = None, width: int | None = None) -> dict[str, str]:
    """The -D options of the read knobs chosen for `runtime`'s device (KNOBS) in a program of
    `basis` (its VB_BASIS; None: any) and `width` lanes (VB_W; None: any): the stored record's
    bools where it measured rows of that width (a 16-lane device's 8-lane programs, its brick
    rows and textures, were not measured), or those tune() is trying; none where neither says
    (the kernels' rules). The record holds a choice only where it differs from the rule."""
    found = stored(runtime) or {}
    chosen = {}
    if width is None or found.get("row_width") == width:
        chosen = {k: v for k, v in found.items() if k in KNOBS and isinstance(v, bool)}
    for k, v in _trial.items():
        if v is None:
            chosen.pop(k, None)
        else:
            chosen[k] = v
    return {KNOBS[k]: "1" if v else "0" for k, v in sorted(chosen.items())
            if basis is None or KNOB_BASIS.get(k, basis) == basis}


@contextlib.contextmanager
def trial(**knobs):
    """Bakes within take `knobs` (names of KNOBS: a bool, or None for the kernels' rule) instead
    of the stored choice: tune()'s trials."""
    unknown = set(knobs) - set(KNOBS)
    if unknown or not all(v is None or isinstance(v, bool) for v in knobs.values()):
        raise ValueError(f"knobs must be bools (or None: the rule) of {', '.join(KNOBS)}, got {knobs!r}")
    before = dict(_trial)
    _trial.update(knobs)
    try:
        yield
    finally:
        _trial.clear()
        _trial.update(before)


def row_launch(nx: int, ny: int, nz: int, width: int, group: int) -> tuple[tuple, tuple]:
    """Global and local sizes of the dense row kernels (vb_dense_row in vb_row.h) for a block of
    nx, ny, nz voxels at `width` voxels per item: groups of `group` rows, along z or split
    between z and y, whichever pads least; a short block (fewer rows a column than a group) in
    groups of `group` columns along y. z and y are padded to whole groups; a padding item
    computes a row of the block in full and stores nothing (an early return cost the row
    kernels 15-20%), so padding is work: one whole group along z for a short block made
    512 x 512 x 8 of value noise 13x slower.
    The driver compiles a kernel once per group shape it is launched with (0.3 to 3 s each on
    PoCL; groups of 2 half as long again as those of 16): blocks of any size, and the slabs of a
    streamed bake, share one of at most log2(group) + 1 shapes, and short blocks one more unless
    y is thin; groups that divided the block exactly, along z, y or x, compiled a shape for
    nearly every size, and short blocks took a group along z wherever y padded more than 1/8,
    which the tests' small grids and many others did. A short block's groups along y run an
    item faster than one group along z (AMD Zen 2, Perlin fBm 4: 256 x 40 x 40, 5 rows, 1.46x
    with 3/4 of the items; 256 x 20 x 32, 4 rows, as fast with 1.6x the items; 512 x 512 x 40:
    1.68x for value noise, 1.56x for periodic Perlin; 512 x 512 x 8: 1.32x and 1.08x), so they
    take y unless it pads more than 1.5x the items of that group along z (a y thinner than
    a group or two: 17 columns in 32, 1 in 16)."""
    rows = -(-nz // width)
    if rows < group:
        # along y unless that pads half as much again as one group of the power of two at or
        # above the rows along z (y thinner than a group or two: 17 columns in 32)
        g = 1 << (rows - 1).bit_length()
        if 2 * rows * (-(-ny // group) * group) <= 3 * g * ny:
            return padded_launch((rows, ny, nx), (1, group, 1))
        return (g, ny, nx), (g, 1, 1)
    # full groups, gz items along z by gy along y (gz gy = group): the most along z that pads at
    # most 1/8 (nz = 171, 22 rows a column: 24 in (8, 2), not 32 in (16, 1)), else the fewest
    # items. Along z, a group's stores run on in memory: at one octave (8, 2) measured 476 M/s,
    # (4, 4) 390, (2, 8) 359, (16, 1) 350 (trilinear value noise, 512 x 512 x 171, AMD Zen 2).
    def items(shape):
        return -(-rows // shape[0]) * shape[0] * -(-ny // shape[1]) * shape[1]
    shapes = [(group >> k, 1 << k) for k in range(group.bit_length()) if (1 << k) <= ny]
    gz, gy = next((s for s in shapes if 8 * items(s) <= 9 * rows * ny), min(shapes, key=items))
    return padded_launch((rows, ny, nx), (gz, gy, 1))


def padded_launch(items: tuple[int, ...], group: tuple[int, ...]) -> tuple[tuple, tuple]:
    """Global and local sizes for `items` work-items per dimension in groups of `group`: each
    dimension padded to whole groups, for kernels whose padding items return at once. One group
    shape whatever the size: the driver compiles a kernel once per shape it is launched with
    (0.5 to 3 s each on PoCL), and PoCL's own choice (local size None) was a new shape for
    nearly every size."""
    return tuple(-(-n // g) * g for n, g in zip(items, group)), tuple(group)


def voxel_launch(nx: int, ny: int, nz: int) -> tuple[tuple, tuple]:
    """Global and local sizes of the per-voxel grid kernels (an item per voxel (z, y, x) of a
    block of nx, ny, nz voxels): groups of VOXEL_GROUP_Z items along z, z padded."""
    return padded_launch((nz, ny, nx), (VOXEL_GROUP_Z, 1, 1))


def run_launch(nx: int, ny: int, nz: int, width: int, run_rows: int, group: int) -> tuple[tuple, tuple]:
    """Global and local sizes of the run kernels (vb_dense_run in vb_run.h): an item per run of
    `run_rows` rows of `width` voxels along z, in groups of `group` items, RUN_GROUP_Z runs along
    z by the rest along y (z and y padded to whole groups; padding items store nothing). One
    group shape for every block, as for rows (a shape is compiled once per kernel)."""
    gz = min(RUN_GROUP_Z, group)
    return padded_launch((-(-nz // (width * run_rows)), ny, nx), (gz, max(1, group // gz), 1))


def check_store(runtime: Runtime) -> None:
    """Refuse, before measuring, a cache folder that the record could not go into, or a record
    path that a folder holds."""
    path = _path(runtime)
    check_writable_cache(path.parent, "the tuning record", CACHE_ENV)
    if path.is_dir():
        raise OutputError(f"cannot keep the tuning record as {path}: a folder is there; remove it")


def store(runtime: Runtime, record: dict) -> None:
    """Keep a measurement (tune() in voxbake.bench makes it) for `runtime`'s device; an
    unwritable cache folder is an OutputError (the measurement would be lost unsaid)."""
    path = _path(runtime)
    check_store(runtime)
    tmp = None
    text = json.dumps(record, indent=2)
    try:
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".", suffix=".tmp")
        with os.fdopen(fd, "w") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        with open(tmp) as f:  # verified before it replaces the record there was
            if f.read() != text:
                raise OSError(0, "the record read back differs from what was written")
        os.replace(tmp, path)
    except OSError as err:
        if tmp is not None:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
        kept = "the record there was" if path.is_file() else "the default group and the kernels' rules"
        raise OutputError(f"cannot keep the tuning record as {path} ({err.strerror or err}); bakes use "
                          f"{kept} until it is kept") from None
    _memo.pop((runtime.context, str(cache_dir())), None)
