"""Dense bakes: every voxel of a grid (or of a block of it) evaluated on the device in one
launch, for any field. Arrays are float32, C order, indexed [x, y, z] (offset
(x*ny + y)*nz + z), vector channels [x, y, z, 3]."""

from __future__ import annotations

import dataclasses
import os
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pyopencl as cl

from voxbake.errors import ParameterError
from voxbake.domain.grid import Grid
from voxbake.opencl.kernels import field_kernels
from voxbake.opencl.memory import check_dense_fits
from voxbake.opencl.runtime import Runtime, given_runtime
from voxbake.opencl.tuning import row_group as device_row_group, row_launch, row_width, run_launch, voxel_launch


def field_channels(spec, gradient: bool = False, channels=None) -> list[tuple[str, int]]:
    """The channels a bake of `spec` produces, as (name, components): a noise gives "density"
    (and "gradient" when asked); a texture its fog "density" (>= 0), its colour "Cd", its raw
    "pattern", fire's "temperature" and "flame", and its vector field under its own name ("N",
    "displacement", "vel") where it has one (Texture.channels). `channels` (names) keeps only
    those, in this order (check_channels); None or "all" keeps every one."""
    if spec.kind == "noise":
        every = [("density", 1)] + ([("gradient", 3)] if gradient else [])
    elif gradient:
        raise ParameterError(f"the gradient grid is for noises; {spec.name} is a texture")
    else:
        every = list(spec.texture.channels)
    if channels is None or (isinstance(channels, str) and channels == "all"):
        return every
    chosen = set(check_channels(spec, channels, gradient))
    return [(name, comps) for name, comps in every if name in chosen]


def check_channels(spec, channels, gradient: bool = False) -> tuple[str, ...]:
    """`channels` (names) as a tuple in the field's order (field_channels), or ParameterError
    naming what is wrong: each must be one of the field's channels, once, and "density" among
    them (the field's own grid: a bake's range, a sparse bake's cutoff and a shape's trim are
    the density's)."""
    every = [name for name, _ in field_channels(spec, gradient)]
    try:
        names = [] if isinstance(channels, str) else list(channels)
    except TypeError:
        names = None
    if isinstance(channels, str) or names is None or not all(isinstance(c, str) for c in names):
        raise ParameterError(f"channels must be a list of channel names, got {channels!r}")
    said = "channels = [" + ", ".join(f'"{c}"' for c in names) + "]"
    if "" in (c.strip() for c in names):
        raise ParameterError(f"{said}: an empty name")
    unknown = [c for c in names if c not in every]
    if unknown:
        raise ParameterError(f"{said}: {spec.name} has no channel {unknown[0]!r}; its channels: {', '.join(every)}")
    twice = sorted({c for c in names if names.count(c) > 1})
    if twice:
        raise ParameterError(f"{said}: {twice[0]!r} is listed twice")
    if "density" not in names:
        raise ParameterError(f"{said}: density must be among them (the field's own grid)")
    return tuple(c for c in every if c in names)


RUN_ROWS = 8  # rows per work-item of vb_bake_dense_runs (VB_RUN_ROWS, vb_run.h)


def takes_runs(spec, width: int) -> bool:
    """Whether a bake of noise `spec` (or of a texture whose lattice term it is) can run on runs
    of rows (vb_bake_dense_runs, vb_bake_texture_runs, and for the bricks of a column
    vb_bake_brick_runs and vb_bake_texture_brick_runs: each lattice plane's blend shared along
    the run, vb_run.h) rather than one row per work-item: Perlin noise (2002 or
    1985) or tricubic value noise, plain or any sum, without a period or warp, on 8-lane rows.
    Its program holds a run kernel only where rows share cells (VB_SHARE_CELLS: AVX2 without
    AVX-512), and gradient runs for tricubic and Perlin 2002 noise (vb_bake_dense_runs_d,
    vb_bake_brick_runs_d, and the vector textures' vb_bake_texture_runs_vector and
    vb_bake_texture_brick_runs_vector); the bake asks the program (has_kernel, run_kernel)
    and takes the rows otherwise. Same values either way."""
    return (spec.noise in ("perlin", "perlin_classic", "value_cubic") and spec.period is None
            and spec.warp_amplitude == 0.0 and width == 8)


def run_kernel(k, noise, name: str, width: int) -> str | None:
    """`name`, a run kernel, where `noise` (a noise spec, or a texture's lattice term; None for
    none) bakes on runs at `width` (takes_runs) and `k`'s program holds it; else None: the rows."""
    return name if noise is not None and takes_runs(noise, width) and k.program.has_kernel(name) else None


def _launch(k, kernel: str, noise, nx: int, ny: int, nz: int, width: int, group: int):
    """The kernel (its run form where run_kernel gives one for `noise`) and its launch sizes."""
    runs = run_kernel(k, noise, kernel.replace("_rows", "_runs"), width)
    if runs:
        return k.program.kernel(runs), run_launch(nx, ny, nz, width, RUN_ROWS, group)
    return k.program.kernel(kernel), row_launch(nx, ny, nz, width, group)


def texel_outputs(spec) -> list[str]:
    """The channels a texture's bake kernels write, in their argument order (all but the
    vector field, which has its own kernel)."""
    return [name for name, _ in spec.texture.channels if name != spec.texture.vector]


def texture_route(k, bufs: dict, nonfinite=None) -> tuple[list, str, str | None]:
    """The leading arguments of a texture's row kernels: the `nonfinite` flag buffer (an int the
    kernels set to 1 where a value they store is not finite; None: not asked) and the texel
    buffers in their argument order (None, a NULL output, for each channel not in `bufs`);
    and its route (FieldKernels.texture_route): a bake without the vector field takes the
    term's value rows instead of its value-and-gradient rows (the same values:
    vb_noise_row_d's value is vb_noise_row's bit for bit); water's columns keep their route,
    with no vector stored."""
    route, vector_route = k.texture_route
    if k.spec.texture.vector not in bufs:
        route, vector_route = ("rows" if route == "rows_vector" else route), None
    return [nonfinite, *(bufs.get(n) for n in texel_outputs(k.spec))], route, vector_route


def flagged_channels(spec, route: str) -> set[str]:
    """The channels of a texture whose non-finite values its row kernels flag on `route`: the
    texels, and the vector field where it comes from the term's row (not the points kernel)."""
    return set(texel_outputs(spec)) | ({spec.texture.vector} if route in ("rows_vector", "columns_vector") else set())


def nonfinite_flag(ctx) -> tuple[np.ndarray, cl.Buffer]:
    """A zeroed int on the host and its device buffer, for the texture kernels' nonfinite flag."""
    flag = np.zeros(1, np.int32)
    return flag, cl.Buffer(ctx, cl.mem_flags.READ_WRITE | cl.mem_flags.COPY_HOST_PTR, hostbuf=flag)


@dataclasses.dataclass
class DenseBake:
    """Result of a dense bake. `channels` maps each channel name to its float32 array
    ([x, y, z] or [x, y, z, 3]); `values` is the scalar "density" channel, `gradient` the
    noise gradient (world units) when asked. `kernel_seconds` is the device time of the
    launches (profiling events)."""

    grid: Grid
    spec: object
    channels: dict[str, np.ndarray]
    kernel_seconds: float
    total_seconds: float

    @property
    def values(self) -> np.ndarray:
        return self.channels["density"]

    @property
    def gradient(self) -> np.ndarray | None:
        return self.channels.get("gradient")

    @property
    def colour(self) -> np.ndarray | None:
        return self.channels.get("Cd")

    @property
    def vector(self) -> np.ndarray | None:
        vec = getattr(getattr(self.spec, "texture", None), "vector", None)
        return self.channels.get(vec) if vec else None

    @property
    def min(self) -> float:
        return float(self.values.min())

    @property
    def max(self) -> float:
        return float(self.values.max())


def _host_buffer(ctx: cl.Context, array: np.ndarray) -> cl.Buffer:
    # USE_HOST_PTR on the caller's array: zero-copy on CPU devices, one transfer on GPUs.
    return cl.Buffer(ctx, cl.mem_flags.WRITE_ONLY | cl.mem_flags.USE_HOST_PTR, hostbuf=array)


def _check_out(out: np.ndarray | None, shape: tuple, name: str) -> np.ndarray:
    if out is None:
        return np.empty(shape, dtype=np.float32)
    if not isinstance(out, np.ndarray) or out.shape != shape or out.dtype != np.float32 \
            or not out.flags.c_contiguous or not out.flags.writeable:
        got = (f"{out.dtype} {out.shape}{'' if out.flags.writeable else ' read-only'}"
               f"{'' if out.flags.c_contiguous else ' not C-contiguous'}") \
            if isinstance(out, np.ndarray) else type(out).__name__
        raise ParameterError(f"{name} must be a writable C-contiguous float32 array of shape {shape}, got {got}")
    return out


def _check_apart(arrays: dict) -> None:
    """Two outputs over the same memory would each receive the other's values: refused."""
    named = [(n, a) for n, a in arrays.items()]
    for i, (n1, a1) in enumerate(named):
        for n2, a2 in named[i + 1:]:
            if np.shares_memory(a1, a2):
                raise ParameterError(f"out[{n1!r}] and out[{n2!r}] share memory: each channel needs its own array")


def _check_outs(out, channels) -> dict:
    """`out` (arrays by channel name, or None) for a bake of `channels`: an array for a channel
    the bake does not make would be left as it is, so it is refused."""
    if out is None:
        return {}
    if not isinstance(out, dict):
        raise ParameterError(f"out must be a dict of arrays by channel name, got {type(out).__name__}")
    unused = [name for name in out if name not in dict(channels)]
    if unused:
        raise ParameterError(f"out[{unused[0]!r}]: this bake makes no such channel (it makes "
                             f"{', '.join(name for name, _ in channels)})")
    return out


def _check_region(grid: Grid, region) -> tuple[tuple[int, int, int], tuple[int, int, int]]:
    if region is None:
        return (0, 0, 0), tuple(grid.dims)
    def integers(r) -> tuple:
        if isinstance(r, (str, bytes)) or not all(isinstance(v, (int, np.integer)) and not isinstance(v, bool)
                                                  for v in r):
            raise TypeError
        return tuple(int(v) for v in r)

    try:
        index_min, dims = (integers(r) for r in region)
    except (TypeError, ValueError):
        raise ParameterError(f"region {region!r} must be (index_min, dims): two triples of voxel indices "
                             "(integers, x y z)") from None
    if len(index_min) != 3 or len(dims) != 3 or min(dims) < 1 or min(index_min) < 0 or any(
            i + d > n for i, d, n in zip(index_min, dims, grid.dims)):
        raise ParameterError(f"region {region!r} is not a block of the grid's {grid.dims} voxels")
    return index_min, dims


def _seconds(event) -> float:
    return (event.profile.end - event.profile.start) * 1e-9


def check_float_points(spec, grid: Grid) -> None:
    """Textures and warped noises (at their moved points) evaluate float world points (the rest
    uses the grid's exact lattice table): refuse a grid whose lattice coordinates float32 cannot
    keep a fraction of."""
    axes = tuple(max(abs(lo), abs(hi)) for lo, hi in zip(grid.bounds_min, grid.bounds_max))
    reach = max(axes)
    if spec.kind == "texture":
        spec.check_float_lattice(reach, "a texture's voxels", grid=True, axis_reach=axes)
    elif spec.warp_amplitude > 0.0:
        spec.check_float_lattice(reach, "a warped bake's voxels", "move the grid nearer the origin", grid=True)


_FINITE_CHUNK = 1 << 20  # floats a task tests: its bool temporary stays in the cache
_finite_pool: ThreadPoolExecutor | None = None
_finite_pool_lock = threading.Lock()


def _forget_finite_pool() -> None:
    # a forked child inherits the pool but not its threads: it makes its own
    global _finite_pool, _finite_pool_lock
    _finite_pool, _finite_pool_lock = None, threading.Lock()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_forget_finite_pool)


def all_finite(values: np.ndarray) -> bool:
    """Whether every value is finite. Large arrays go in chunks to a thread per core: numpy's
    isfinite runs on one core and releases the GIL (256^3 floats on 2 cores: 6.9 -> 4.4 ms)."""
    global _finite_pool
    flat = values.reshape(-1)
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    if flat.size < 2 * _FINITE_CHUNK or cores < 2:
        return bool(np.isfinite(flat).all())
    with _finite_pool_lock:
        if _finite_pool is None:
            _finite_pool = ThreadPoolExecutor(cores, thread_name_prefix="voxbake-finite")
    starts = range(0, flat.size, _FINITE_CHUNK)
    try:
        return all(_finite_pool.map(lambda i: bool(np.isfinite(flat[i:i + _FINITE_CHUNK]).all()), starts))
    except RuntimeError:  # the interpreter is shutting down and takes no new futures
        return bool(np.isfinite(flat).all())


def check_finite(values: np.ndarray, what: str, index_min=(0, 0, 0), *, points: bool = False) -> None:
    """A bake's output must be finite: NaN or inf is an error naming how many voxels and the
    first one, never a value written to a file (where NaN voxels went missing). With `points`,
    `values` are a point evaluation's ((N,) or (N, 3)), counted by point and row."""
    if all_finite(values):
        return
    items = values.shape[:1] if points else values.shape[:3]
    bad = np.argwhere(~np.isfinite(values).reshape(items + (-1,)).all(axis=-1))
    if points:
        where = f"{len(bad):,} points, the first at row {int(bad[0][0])}"
    else:
        where = f"{len(bad):,} voxels, the first at index {tuple(int(i + o) for i, o in zip(bad[0], index_min))}"
    raise ParameterError(f"the {what} came out non-finite (NaN or inf) at {where}: these parameters overflow "
                         "float32; lower the amplitude, gain, lacunarity or octaves")


def proven_finite(spec, channel: str, *, lattice: bool = True) -> bool:
    """True where the field's construction already proves every value of `channel` finite, so
    its bakes skip check_finite, a pass over the array that cost 27 ms at 256^3 on one core,
    twice the kernel of one octave (and 18% of a spotted texture's bake at 128^3, most of it the
    colour):
    the values and gradients of an unwarped noise whose sum has a bound (plain, fBm,
    turbulence; NoiseSpec.output_bound, gradient_bound) under 1e30, float32's overflow 3.4e38,
    located on the exact lattice table (so not at points: `lattice` False), and every texture's colour,
    which vb_colormap clamps to [0, 1] from finite stops and slopes (Colormap refuses others),
    a NaN coordinate taking the last stop's colour."""
    if spec.kind == "texture":
        return channel == "Cd"
    if not (lattice and spec.kind == "noise" and spec.warp_amplitude == 0.0):
        return False
    bound = {"density": spec.output_bound, "gradient": spec.gradient_bound}.get(channel)
    return bound is not None and bound() < 1e30


def bake_block(spec, grid: Grid, *, gradient: bool = False, runtime: Runtime | None = None,
               region=None, out: dict[str, np.ndarray] | None = None, row_group: int | None = None,
               channels=None) -> DenseBake:
    """Evaluate any field (NoiseSpec or TextureSpec) at every voxel centre of `grid`, or of the
    block `region` = (index_min, dims) of it (voxel indices, x y z); the arrays then have the
    block's shape. `out` may hold arrays (by channel name) to bake into instead of fresh ones
    (their page faults cost more than the kernel on a CPU device). `channels` (names, density
    among them) bakes only those: the others are neither stored nor, where they are shaded on
    their own (a colour's ramp, a vector field), computed; the same values. `row_group` sets
    the work-items per work-group of the row kernel (default: the device's,
    voxbake.opencl.tuning); it changes the speed, never a value."""
    start = time.perf_counter()
    if getattr(spec, "kind", None) not in ("noise", "texture") or not isinstance(grid, Grid):
        raise ParameterError(f"bake_block takes a NoiseSpec or TextureSpec and a Grid, got "
                             f"{type(spec).__name__} and {type(grid).__name__}")
    runtime = given_runtime(runtime)
    index_min, (nx, ny, nz) = _check_region(grid, region)
    channels = field_channels(spec, gradient, channels)
    gradient = gradient and "gradient" in dict(channels)
    check_dense_fits(runtime, nx * ny * nz, sum(c for _, c in channels), "grid")
    out = _check_outs(out, channels)
    most = runtime.device.max_work_group_size
    if row_group is not None and (isinstance(row_group, bool) or not isinstance(row_group, (int, np.integer))
                                  or not 1 <= row_group <= most):
        raise ParameterError(f"row_group = {row_group!r} must be an integer work-group size in 1..{most} "
                             "(the device's largest)")
    arrays = {name: _check_out(out.get(name), (nx, ny, nz) + ((3,) if comps == 3 else ()), f"out[{name!r}]")
              for name, comps in channels}
    _check_apart({name: a for name, a in out.items() if name in arrays})
    k = field_kernels(spec, runtime)
    width = k.program.row_width if spec.kind == "texture" else row_width(runtime)
    queue, ctx = runtime.queue, runtime.context
    check_float_points(spec, grid)
    place = (np.array([*grid.origin, 0.0], dtype=np.float32), np.float32(grid.voxel_size),
             np.array([*index_min, 0], dtype=np.int32), np.array([nx, ny, nz, 0], dtype=np.int32))
    # noises locate voxels through the grid's exact lattice table; index_min places the region in it
    noise_args = () if spec.kind == "texture" else (k.params, k.tables, k.lattice(grid.origin, grid.voxel_size, grid.dims[2]))
    bufs = {name: _host_buffer(ctx, a) for name, a in arrays.items()}
    events = []
    group = row_group or device_row_group(runtime)
    flagged = set()  # channels the kernels proved finite (their nonfinite flag stayed 0)
    if spec.kind == "texture":
        flag, flag_buf = nonfinite_flag(ctx)
        (texels, route, vector_route), vec = texture_route(k, bufs, flag_buf), spec.texture.vector
        lattice = k.lattice(grid.origin, grid.voxel_size, grid.dims[2]) if route != "lanes" else None
        rows = row_launch(nx, ny, nz, width, group)
        if route == "columns_vector":  # the term once per column, then every row shaded from it
            columns = cl.Buffer(ctx, cl.mem_flags.READ_WRITE, nx * ny * 16)
            events.append(k.program.kernel("vb_texture_column_terms")(
                queue, (1, ny, nx), (1, 1, 1), columns, k.term_params, k.tables, lattice, *place[2:]))
            events.append(k.program.kernel("vb_bake_texture_columns_vector")(
                queue, *rows, *texels, bufs.get(vec), columns, *k.texture_args, *place))
        elif route == "rows_vector":  # on runs where the term's gradient runs
            kernel, launch = _launch(k, "vb_bake_texture_rows_vector", k.lattice_noise, nx, ny, nz, width, group)
            events.append(kernel(queue, *launch, *texels, bufs[vec], k.term_params, k.tables, lattice,
                                 *k.texture_args, *place))
        else:  # "rows" (in runs where they apply) and "lanes" (no lattice)
            kernel, launch = _launch(k, "vb_bake_texture_rows", k.lattice_noise if route == "rows" else None,
                                     nx, ny, nz, width, group)
            events.append(kernel(queue, *launch, *texels, k.term_params, k.tables, lattice, *k.texture_args, *place))
        if vector_route == "points":
            events.append(k.program.kernel("vb_bake_texture_vector")(
                queue, *voxel_launch(nx, ny, nz), bufs[vec], k.params, k.tables, k.tex, *place))
    elif gradient:
        kernel, launch = _launch(k, "vb_bake_dense_rows_d", spec, nx, ny, nz, width, group)
        events.append(kernel(queue, *launch, bufs["density"], bufs["gradient"], *noise_args, *place))
    else:
        kernel, launch = _launch(k, "vb_bake_dense_rows", spec, nx, ny, nz, width, group)
        events.append(kernel(queue, *launch, bufs["density"], *noise_args, *place))
    for name, a in arrays.items():
        cl.enqueue_copy(queue, a, bufs[name], wait_for=events)
    if spec.kind == "texture":
        cl.enqueue_copy(queue, flag, flag_buf, wait_for=events)
    queue.finish()
    if spec.kind == "texture" and not flag[0]:
        flagged = flagged_channels(spec, route)
    for name, a in arrays.items():
        # the host's pass over the texels cost 10-26% of a one-octave texture's bake (128^3)
        if not proven_finite(spec, name) and name not in flagged:
            check_finite(a, "bake" if name == "density" else name, index_min)
    return DenseBake(grid, spec, arrays, sum(_seconds(e) for e in events), time.perf_counter() - start)


def bake_dense(spec, grid: Grid, *, gradient: bool = False, runtime: Runtime | None = None,
               out: np.ndarray | None = None, out_gradient: np.ndarray | None = None,
               region=None) -> DenseBake:
    """Evaluate a noise (or texture) at every voxel centre of `grid`, or of the block `region`
    = (index_min, dims) of it; `values` float32 [x, y, z], `gradient` [x, y, z, 3] in world
    units. Pass `out` (and `out_gradient`) to bake into existing arrays."""
    arrays = {k: v for k, v in (("density", out), ("gradient", out_gradient)) if v is not None}
    return bake_block(spec, grid, gradient=gradient, runtime=runtime, region=region, out=arrays)


def bake_texture(spec, grid: Grid, *, runtime: Runtime | None = None, out: np.ndarray | None = None,
                 out_colour: np.ndarray | None = None) -> DenseBake:
    """A texture at every voxel centre of `grid`: `values` [x, y, z], `colour` [x, y, z, 3]
    linear RGB, `vector` for textures with a vector field."""
    arrays = {k: v for k, v in (("density", out), ("Cd", out_colour)) if v is not None}
    return bake_block(spec, grid, runtime=runtime, out=arrays)
