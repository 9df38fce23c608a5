"""Sparse and streamed bakes of any field, written into OpenVDB trees as they go.

A sparse bake evaluates only the bricks of a BrickSet, in batches: device and host memory
hold two batches at a time (the one being written, the next one baking; batch_bricks * 2 KiB
per scalar channel each), and the trees grow with
the active voxels. A streamed dense bake does the same in slabs of the grid along x. Both give
bit-for-bit the voxels of the dense bake at the same indices; voxels past the grid's dims are
not written.
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np
import pyopencl as cl

from voxbake.bake.bricks import BRICK, BrickSet
from voxbake.bake.dense import (RUN_ROWS, bake_block, check_finite, check_float_points, field_channels,
                                 flagged_channels, nonfinite_flag, proven_finite, run_kernel, texture_route)
from voxbake.bake.trees import Trees, column_starts
from voxbake.domain.grid import Grid
from voxbake.opencl.kernels import field_kernels
from voxbake.progress import Progress
from voxbake.opencl.runtime import Runtime, get_runtime

BATCH_BRICKS = 4096  # 8 MiB of float32 per scalar channel and batch
PER_VOXEL_GROUP = (BRICK, BRICK, 1)  # the per-voxel brick kernels' work-group
ROW_GROUP = (BRICK, 2, 1)  # the brick row and run kernels' work-group: rows (x, y) of one brick or run


@dataclasses.dataclass
class TreeBake:
    """A bake held in OpenVDB grids, one per channel (index space of `grid`; transform not yet
    set). `tree` is the scalar "density" grid."""

    grid: Grid
    spec: object
    trees: Trees
    kernel_seconds: float
    total_seconds: float
    batches: int

    @property
    def tree(self):
        return self.trees.grids["density"]

    @property
    def active_voxels(self) -> int:
        return self.trees.active_voxels


def brick_runs(origins: np.ndarray, most: int = RUN_ROWS) -> np.ndarray:
    """(first, count) int32 pairs splitting the bricks of `origins` ((n, 3) voxel indices, in
    BrickSet order: z ascending within a column) into runs of at most `most` consecutive
    entries sharing x and y, what vb_bake_brick_runs bakes as runs of rows; each brick in one
    run."""
    n = len(origins)
    columns = np.flatnonzero(column_starts(origins))
    lengths = np.diff(np.append(columns, n))
    pieces = -(-lengths // most)  # runs per column
    piece = np.arange(pieces.sum()) - np.repeat(np.cumsum(pieces) - pieces, pieces)  # which run of its column
    first = np.repeat(columns, pieces) + most * piece
    count = np.minimum(most, np.repeat(columns + lengths, pieces) - first)
    return np.stack([first, count], axis=1).astype(np.int32)


def _runs_buffer(queue, chunk: np.ndarray, keep: list):
    """brick_runs(chunk) on the device, kept in `keep`, and the launch of a brick-run kernel
    over them (global, local sizes: an item per row (x, y) of each run)."""
    runs = brick_runs(chunk)
    buffer = cl.Buffer(queue.context, cl.mem_flags.READ_ONLY | cl.mem_flags.COPY_HOST_PTR, hostbuf=runs)
    keep.append(buffer)
    return buffer, ((BRICK, BRICK, len(runs)), ROW_GROUP)


def _launch_bricks(spec, k, queue, bufs, obuf, chunk: np.ndarray, grid: Grid, gradient: bool, keep: list,
                   nonfinite=None) -> list:
    """Enqueue the brick kernels of `spec` for the bricks at `chunk` ((n, 3) origins, also in
    `obuf`); returns their events, and appends to `keep` what must live until they finish.
    Noises and the noise terms of textures locate their voxels through the grid's exact
    lattice table (a texture is shaded at its float voxel centres); planet's term is read at
    those centres. The bricks of a column run as runs of rows where dense bakes do. A
    texture's row kernels set the int of `nonfinite` where a value they store is not finite."""
    n = len(chunk)
    origin = np.array([*grid.origin, 0.0], dtype=np.float32)
    place = (origin, np.float32(grid.voxel_size))
    per_voxel = (BRICK, BRICK, BRICK * n)  # with groups of one brick layer: one compiled group size
    if spec.kind == "texture":
        (texels, route, vector_route), vec = texture_route(k, bufs, nonfinite), spec.texture.vector
        lattice = k.lattice(grid.origin, grid.voxel_size, grid.dims[2]) if route != "lanes" else None
        rows = ((BRICK, BRICK, n), ROW_GROUP)
        runs = run_kernel(k, k.lattice_noise if route == "rows" else None, "vb_bake_texture_brick_runs", BRICK)
        vector_runs = run_kernel(k, k.lattice_noise if route == "rows_vector" else None,
                                 "vb_bake_texture_brick_runs_vector", BRICK)
        if vector_runs:  # texels and vector field on runs where the term's gradient runs
            rbuf, launch = _runs_buffer(queue, chunk, keep)
            events = [k.program.kernel(vector_runs)(queue, *launch, *texels, bufs[vec], obuf, rbuf, k.term_params,
                                                    k.tables, lattice, *k.texture_args, *place)]
        elif route in ("rows_vector", "columns_vector"):  # a brick row is its own column
            events = [k.program.kernel("vb_bake_texture_brick_rows_vector")(
                queue, *rows, *texels, bufs.get(vec), obuf, k.term_params, k.tables, lattice, *k.texture_args,
                *place)]
        elif runs:
            rbuf, launch = _runs_buffer(queue, chunk, keep)
            events = [k.program.kernel(runs)(queue, *launch, *texels, obuf, rbuf, k.term_params, k.tables, lattice,
                                             *k.texture_args, *place)]
        else:  # "rows" and "lanes" (no lattice)
            events = [k.program.kernel("vb_bake_texture_brick_rows")(
                queue, *rows, *texels, obuf, k.term_params, k.tables, lattice, *k.texture_args, *place)]
        if vector_route == "points":
            events.append(k.program.kernel("vb_bake_texture_vector_bricks")(
                queue, per_voxel, PER_VOXEL_GROUP, bufs[vec], obuf, k.params, k.tables, k.tex, *place))
        return events
    noise = (k.params, k.tables, k.lattice(grid.origin, grid.voxel_size, grid.dims[2]))
    outputs = (bufs["density"], bufs["gradient"]) if gradient else (bufs["density"],)
    runs = run_kernel(k, spec, "vb_bake_brick_runs_d" if gradient else "vb_bake_brick_runs", BRICK)
    if runs:
        rbuf, launch = _runs_buffer(queue, chunk, keep)
        return [k.program.kernel(runs)(queue, *launch, *outputs, obuf, rbuf, *noise, *place)]
    rows = k.program.kernel("vb_bake_bricks_rows_d" if gradient else "vb_bake_bricks")
    return [rows(queue, (BRICK, BRICK, n), ROW_GROUP, *outputs, obuf, *noise, *place)]


def brick_batches(spec, bricks: BrickSet, *, gradient: bool = False, batch_bricks: int = BATCH_BRICKS,
                  runtime: Runtime | None = None, extra_channels=(), channels=None):
    """Evaluate `spec` on the bricks of `bricks` in batches, yielding (batch, origins,
    kernel_seconds) per batch: `batch` maps each channel name (of `channels`, as bake_block
    takes them; default every one) to float32 [b, x, y, z(, 3)]
    (valid until the next batch is asked for: copy what must outlive it), with
    `extra_channels` ((name, components) pairs) allocated but left for the caller to fill;
    `origins` (b, 3) int32. What bake_bricks writes into trees, and what distributed workers
    send back. Two sets of buffers alternate: the device bakes batch i + 1 while the caller
    takes batch i (into trees, over the network)."""
    runtime = runtime or get_runtime()
    grid = bricks.grid
    channels = field_channels(spec, gradient, channels)
    gradient = gradient and "gradient" in dict(channels)
    all_channels = channels + list(extra_channels)
    check_float_points(spec, grid)
    k = field_kernels(spec, runtime, row_width=BRICK)
    ctx, queue = runtime.context, runtime.queue
    # what the texture kernels' nonfinite flag covers on this bake's route
    flagged = (flagged_channels(spec, texture_route(k, dict(channels))[1]) if spec.kind == "texture" else set())
    batch_bricks = max(1, min(batch_bricks, bricks.count or 1))
    buffers = []
    for _ in range(2 if bricks.count > batch_bricks else 1):
        host = {name: np.empty((batch_bricks, BRICK, BRICK, BRICK) + ((3,) if c == 3 else ()), np.float32)
                for name, c in all_channels}
        buffers.append((host, {name: cl.Buffer(ctx, cl.mem_flags.WRITE_ONLY, host[name].nbytes)
                               for name, _ in channels}))

    def launch(number: int, first: int):
        host, bufs = buffers[number % len(buffers)]
        chunk = bricks.origins[first:first + batch_bricks]
        n = len(chunk)
        origins = np.zeros((n, 4), dtype=np.int32)
        origins[:, :3] = chunk
        obuf = cl.Buffer(ctx, cl.mem_flags.READ_ONLY | cl.mem_flags.COPY_HOST_PTR, hostbuf=origins)
        flag, flag_buf = nonfinite_flag(ctx) if spec.kind == "texture" else (None, None)
        keep = [obuf, flag_buf]  # alive until the kernels finish
        events = _launch_bricks(spec, k, queue, bufs, obuf, chunk, grid, gradient, keep, flag_buf)
        copies = [cl.enqueue_copy(queue, host[name][:n], bufs[name], wait_for=events, is_blocking=False)
                  for name, _ in channels]
        if flag is not None:
            copies.append(cl.enqueue_copy(queue, flag, flag_buf, wait_for=events, is_blocking=False))
        return host, chunk, events, copies, keep, flag

    def finish(launched):
        host, chunk, events, copies, _, flag = launched
        cl.wait_for_events(copies)
        n = len(chunk)
        proven = flagged if flag is not None and not flag[0] else set()  # the kernels' flag stayed 0
        for name, _ in channels:
            # one thread: the device bakes the next batch meanwhile, on the same cores (the
            # chunked all_finite made a 192^3 sparse texture bake 216 -> 225 ms)
            if name in proven:
                continue
            if not proven_finite(spec, name) and not np.isfinite(host[name][:n]).all():
                bad = np.isfinite(host[name][:n]).reshape(n, -1).all(axis=1)
                b = int(np.argmin(bad))
                check_finite(host[name][b], "bake" if name == "density" else name, tuple(int(v) for v in chunk[b]))
        return ({name: a[:n] for name, a in host.items()}, chunk,
                sum((e.profile.end - e.profile.start) * 1e-9 for e in events))

    pending = None
    for number, first in enumerate(range(0, bricks.count, batch_bricks)):
        launched = launch(number, first)
        if pending is not None:
            yield finish(pending)
        pending = launched
    if pending is not None:
        yield finish(pending)


def bake_bricks(spec, bricks: BrickSet, *, gradient: bool = False, batch_bricks: int = BATCH_BRICKS,
                runtime: Runtime | None = None, quiet: bool = False, on_batch=None,
                background: dict[str, float] | None = None, extra_channels=(), channels=None) -> TreeBake:
    """Evaluate `spec` (any field) on the bricks of `bricks` only; every voxel of a baked brick
    is active, everything else reads the background (0 unless `background` says otherwise).

    `on_batch(host, origins)`, when given, may change the batch's arrays (by channel name,
    [b, x, y, z(, 3)]) in place before they are written and return a dict of channel name ->
    keep_all (False: voxels equal to the background stay inactive); it may also fill the
    `extra_channels` ((name, components) pairs) it declares. This is how shaped bakes trim the
    field and build their level set, through the same writer."""
    start = time.perf_counter()
    grid = bricks.grid
    all_channels = field_channels(spec, gradient, channels) + list(extra_channels)
    trees = Trees(all_channels, background)
    kernel_seconds, batches = 0.0, 0
    progress = Progress(-(-bricks.count // max(1, min(batch_bricks, bricks.count or 1))), "baking bricks",
                        quiet=quiet)
    try:
        for batch, chunk, seconds in brick_batches(spec, bricks, gradient=gradient, batch_bricks=batch_bricks,
                                                   runtime=runtime, extra_channels=extra_channels,
                                                   channels=channels):
            kernel_seconds += seconds
            keep = on_batch(batch, chunk) if on_batch else {}
            for name, _ in all_channels:
                trees.add_bricks(name, batch[name], chunk, grid.dims, keep.get(name, True))
            batches += 1
            progress.advance()
    finally:
        progress.close()
    return TreeBake(grid, spec, trees, kernel_seconds, time.perf_counter() - start, batches)


def bricks_above_exact(spec, grid: Grid, cutoff: float, *, runtime: Runtime | None = None,
                       batch_bricks: int = BATCH_BRICKS, candidates: BrickSet | None = None) -> BrickSet:
    """Bricks holding a voxel whose density is >= `cutoff`, found by baking the density of every
    brick (or of the bricks of `candidates`) in batches (two in memory): exact, for fields
    such as textures whose clamps and thresholds no first-order bound can follow. Costs one
    density pass over the grid."""
    import math

    from voxbake.bake.bricks import all_bricks
    from voxbake.errors import ParameterError

    if not math.isfinite(cutoff):
        raise ParameterError(f"cutoff = {cutoff!r} must be finite")
    everything = all_bricks(grid) if candidates is None else candidates
    dims = np.array(grid.dims)
    local = np.stack(np.meshgrid(*[np.arange(BRICK)] * 3, indexing="ij"), -1)
    keep = []
    for batch, chunk, _ in brick_batches(spec, everything, batch_bricks=batch_bricks, runtime=runtime,
                                         channels=("density",)):
        inside = ((chunk[:, None, None, None, :] + local[None]) < dims).all(-1)  # voxels within the grid
        values = np.where(inside, batch["density"], -np.inf)
        keep.append(values.reshape(len(chunk), -1).max(axis=1) >= cutoff)
    mask = np.concatenate(keep) if keep else np.zeros(0, bool)
    return BrickSet(grid, everything.origins[mask], f"density above {cutoff:g}")


def bake_sparse(spec, bricks: BrickSet, *, background: float = 0.0, batch_bricks: int = BATCH_BRICKS,
                runtime: Runtime | None = None, quiet: bool = False, gradient: bool = False) -> TreeBake:
    """`spec` on the bricks of `bricks` (see bake_bricks); `background` for the scalar grid."""
    return bake_bricks(spec, bricks, gradient=gradient, batch_bricks=batch_bricks, runtime=runtime, quiet=quiet,
                       background={"density": background})


def bake_streamed(spec, grid: Grid, *, gradient: bool = False, slab_voxels: int = 1 << 24,
                  runtime: Runtime | None = None, quiet: bool = False, channels=None) -> TreeBake:
    """A dense bake in slabs along x of about `slab_voxels` voxels each, each slab copied into
    the trees and dropped: the working set is one slab, whatever the grid's size. `channels`
    as bake_block takes them."""
    start = time.perf_counter()
    runtime = runtime or get_runtime()
    nx, ny, nz = grid.dims
    thickness = max(1, min(nx, slab_voxels // (ny * nz)))
    channels = field_channels(spec, gradient, channels)
    gradient = gradient and "gradient" in dict(channels)
    trees = Trees(channels)
    kernel_seconds, batches = 0.0, 0
    slabs = {name: np.empty((thickness, ny, nz) + ((3,) if c == 3 else ()), np.float32) for name, c in channels}
    progress = Progress(-(-nx // thickness), "baking slabs", quiet=quiet)
    try:
        for x0 in range(0, nx, thickness):
            t = min(thickness, nx - x0)
            out = slabs if t == thickness else None
            part = bake_block(spec, grid, gradient=gradient, runtime=runtime, out=out,
                              region=((x0, 0, 0), (t, ny, nz)), channels=[name for name, _ in channels])
            kernel_seconds += part.kernel_seconds
            for name, values in part.channels.items():
                trees.add_block(name, values, (x0, 0, 0))
            batches += 1
            progress.advance()
    finally:
        progress.close()
    return TreeBake(grid, spec, trees, kernel_seconds, time.perf_counter() - start, batches)
