"""Running a job: one path from the job to its files, for every field, domain mode and frame.

    job -> runtime (the job's device, used by every stage) -> grid and mask (once)
        -> for each frame: the field at that time -> dense / streamed / sparse / shaped bake
           -> VDB and EXR files (written atomically, while the next frame bakes)
"""

from __future__ import annotations

import concurrent.futures
import dataclasses
import signal
import threading
import time
from pathlib import Path

import numpy as np

from voxbake.bake.bricks import BrickSet, bricks_above, bricks_inside, bricks_near_surface
from voxbake.bake.dense import bake_block, field_channels
from voxbake.bake.shape import bake_shape, displacement_reach, shape_bricks
from voxbake.bake.sparse import bake_bricks, bake_streamed, bricks_above_exact
from voxbake.domain.grid import Grid
from voxbake.domain.mesh import load_mesh
from voxbake.errors import ParameterError, VoxbakeError, raise_if_signalled
from voxbake.files.atomic import check_distinct, check_output_path, check_output_paths
from voxbake.files.exr import write_exr
from voxbake.files.vdb import VolumeGrid, conventional_class, write_vdb
from voxbake.job.frames import check_patterns, frame_path, has_placeholder
from voxbake.job.model import OUTPUT_SUFFIXES, USD_OUTPUTS, Job, JobError, band_width, job_to_dict, resolve_grid
from voxbake.opencl.memory import check_dense_fits, check_host_fits, tree_bytes
from voxbake.opencl.runtime import Runtime, get_runtime
from voxbake.progress import Progress


@dataclasses.dataclass
class Plan:
    """What every frame of a job shares: the runtime, the grid, the mesh and the brick mask, and
    a shape's bricks and level set (made by the first frame that needs them)."""

    job: Job
    runtime: Runtime
    grid: Grid
    mesh: object | None
    bricks: BrickSet | None
    band: float | None
    shapes: dict = dataclasses.field(default_factory=dict)  # displacement reach -> shape_bricks'


@dataclasses.dataclass
class BakedFrame:
    """One frame's grids, ready for the writers: `grids` as VolumeGrids (dense arrays or trees)."""

    frame: int | None
    time: float
    mode: str
    grids: list[VolumeGrid]
    min: float | None  # of the density's active voxels; None where none is active
    max: float | None
    active_voxels: int
    kernel_seconds: float
    bake_seconds: float
    compute_units: int | None = None  # of the device that baked it (see bake_beside_write)


@dataclasses.dataclass
class FrameResult:
    frame: int | None
    time: float
    mode: str
    grid: Grid
    min: float | None  # of the density's active voxels; None where none is active
    max: float | None
    active_voxels: int
    kernel_seconds: float
    bake_seconds: float
    write_seconds: float
    paths: list[Path]
    compute_units: int | None = None  # of the device that baked it (see bake_beside_write)


@dataclasses.dataclass
class JobResult:
    job: Job
    frames: list[FrameResult]
    total_seconds: float
    stages: list[Path] = dataclasses.field(default_factory=list)  # USD outputs, after the frames

    @property
    def paths(self) -> list[Path]:
        return [p for f in self.frames for p in f.paths] + list(self.stages)


def check_outputs(job: Job) -> None:
    """Refuse, before any work, outputs the job cannot write: no files, unknown formats,
    unwritable folders, frame placeholders that do not match the frames."""
    files = job.outputs.files
    if not files:
        raise JobError("no output: give -o FILE (or [output] files in the preset)")
    frames = job.timing.frames
    try:
        check_patterns([f for f in files if not is_usd(f)], frames)
    except ParameterError as err:
        raise JobError(str(err)) from None
    usd = [f for f in files if is_usd(f)]
    if usd:
        from voxbake.files.usd import load_pxr  # (usd-core loads in about 0.3 s: only for a stage)

        load_pxr()  # a signal its import swallowed is raised there, before any frame is baked
    if usd and not any(Path(f).suffix.lower() == ".vdb" for f in files):
        raise JobError(f"{usd[0]}: a USD stage references the job's VDB files; add a .vdb output "
                       "(-o out/NAME.vdb, or out/NAME_####.vdb for frames)")
    for f in files:
        if is_usd(f) and has_placeholder(f):
            raise JobError(f"{f}: a USD output is one stage for the whole sequence; drop the frame placeholder")
        if frames is None and has_placeholder(f):
            raise JobError(f"{f}: a frame placeholder needs a frame range (--frames FIRST-LAST)")
        check_output_path(frame_path(f, frames.first if frames else None), OUTPUT_SUFFIXES)
    # two names of one file (x.vdb twice, fire_####.vdb beside fire_$F4.vdb) would be written
    # twice, and an output over the job's mesh would replace it
    numbers = frames.numbers() if frames is not None else [None]
    frame_files = [frame_path(f, n) for f in files if not is_usd(f) for n in numbers]
    check_output_paths(frame_files, OUTPUT_SUFFIXES)  # every frame's name: one may be a folder's
    check_distinct(frame_files + [f for f in files if is_usd(f)], [job.domain.mesh_name])  # one stage for all frames
    if frames is not None:  # every frame's field, before the first is written (fire's time at the last frame)
        for frame, t in job.timing.times():
            try:
                job.field_at(t)
            except ParameterError as err:
                raise JobError(f"frame {frame} (time {t:g} s): {err}") from None


def is_usd(f) -> bool:
    return Path(str(f)).suffix.lower() in USD_OUTPUTS


def write_stages(p: Plan, results: list[FrameResult], fields) -> list[Path]:
    """The job's USD outputs, after its frames: one stage each, with a UsdVol.Volume per VDB
    output (one OpenVDBAsset per grid; filePath time-sampled by frame number)."""
    from voxbake.files.usd import Field, Volume, write_stage

    job = p.job
    vdbs = [f for f in job.outputs.files if Path(f).suffix.lower() == ".vdb"]
    written = []
    for out in (f for f in job.outputs.files if is_usd(f)):
        volumes = []
        for i, pattern in enumerate(vdbs):
            paths = {r.frame: Path(frame_path(pattern, r.frame)) for r in results}
            files = paths if job.timing.frames is not None else paths[None]
            name = job.field.name if len(vdbs) == 1 else f"{job.field.name}_{i + 1}"
            volumes.append(Volume(name, [Field(*f) for f in fields], files))
        written.append(write_stage(out, volumes=volumes, fps=job.timing.fps))
    return written


def check_job(job: Job) -> Plan:
    """What a dry run checks, opening no device: the outputs (check_outputs), then the grid, mesh
    and bricks resolved with their host memory checks (plan), and a dense bake's arrays against
    the host's memory (the device's own limits are checked when it bakes)."""
    check_outputs(job)
    p = plan(job, device=False)
    if job.domain.mode == "dense":
        floats = sum(c for _, c in job_channels(job))
        check_host_fits(p.grid.voxel_count * floats * 4, f"a dense bake of {p.grid.voxel_count:,} voxels",
                        "use a larger voxel size (or --res), or smaller bounds, or a sparse or streamed bake")
    return p


def plan(job: Job, runtime: Runtime | None = None, *, device: bool = True) -> Plan:
    """Resolve the job's device, mesh, grid and (for band and inside masks) bricks; with
    `device=False` no device is opened (runtime None: a distributed client, which only
    assembles and writes, or a worker baking slabs, whose blocks bake_block checks)."""
    runtime = runtime or (get_runtime(job.device) if device else None)
    d = job.domain
    mesh = load_mesh(d.mesh_name) if d.mesh_name is not None else None
    grid = resolve_grid(job, mesh)
    band = band_width(job, grid.voxel_size) if (d.mask == "band" or d.shape is not None) else None
    floats = sum(c for _, c in job_channels(job)) + (d.shape is not None)
    advice = "use a larger voxel size (or --res), or smaller bounds"
    # (a dense bake's arrays are checked by bake_block itself, before it allocates them)
    if d.mode in ("sparse", "shape"):
        # the brick masks work on a grid of bricks (a float each; `above` evaluates 9 points of
        # 16 bytes per brick) before any voxel is baked
        n_bricks = int(np.prod([-(-n // 8) for n in grid.dims]))
        check_host_fits(n_bricks * (9 * 16 if d.mask == "above" else 8), f"the brick mask of {grid.dims} voxels",
                        advice)
    if d.mode == "streamed":  # every voxel ends up active in the trees
        check_host_fits(tree_bytes(grid.voxel_count, floats), f"a streamed bake of {grid.voxel_count:,} voxels",
                        advice + "; streamed trees hold every voxel: try --sparse")
    bricks = None
    if d.mask == "band":
        bricks = bricks_near_surface(mesh, grid, band)
    elif d.mask == "inside":
        bricks = bricks_inside(mesh, grid)
    if bricks is not None:
        if bricks.count == 0:  # an empty file with "min 0 max 0" was written, exit 0
            raise JobError(f"mesh {d.mesh_name}: {'its band' if d.mask == 'band' else 'its inside'} holds no voxel "
                           f"of the grid ({_box(grid)}): nothing to bake; move the bounds over the mesh")
        check_host_fits(tree_bytes(bricks.voxel_count, floats), f"a sparse bake of {bricks.count:,} bricks",
                        advice + " or a narrower band")
    return Plan(job, runtime, grid, mesh, bricks, band)


def _box(grid) -> str:
    return (f"bounds {tuple(round(float(v), 6) for v in grid.bounds_min)} to "
            f"{tuple(round(float(v), 6) for v in grid.bounds_max)}")


def _exr_channels(grids: list[VolumeGrid]) -> tuple[np.ndarray, list[str]]:
    """Every grid of a frame as EXR channels: a colour "Cd" as R, G, B; scalars under their
    names; other vectors as NAME.x, NAME.y, NAME.z."""
    arrays, names = [], []
    for g in sorted(grids, key=lambda g: (g.name != "Cd",)):
        values = g.values if g.values is not None else _densify(g)
        if values.ndim == 4:
            arrays += [values[..., c] for c in range(3)]
            names += ["R", "G", "B"] if g.name == "Cd" else [f"{g.name}.{a}" for a in "xyz"]
        else:
            arrays.append(values)
            names.append(g.name)
    return np.stack(arrays, axis=-1) if len(arrays) > 1 else arrays[0], names


def _densify(g: VolumeGrid) -> np.ndarray:
    shape = tuple(g.grid.dims) + ((3,) if g.tree.valueTypeName.startswith("vec3") else ())
    out = np.zeros(shape, np.float32) + np.float32(g.background)
    g.tree.copyToArray(out, ijk=(0, 0, 0))
    return out


def frame_metadata(p: Plan, frame: int | None, t: float) -> dict:
    """The metadata every grid of a frame carries: the field, and frame and time where they apply."""
    spec = p.job.field_at(t)
    meta = {"field": spec.name}
    if spec.kind == "noise":
        meta.update(noise=spec.noise, fractal=spec.fractal)
    else:
        meta.update(texture=spec.texture.name, colormap=spec.colormap.name)
    if frame is not None:
        meta["frame"] = int(frame)
    if p.job.timing.animated:
        meta["time"] = float(t)
    return meta


def tree_frame(p: Plan, frame: int | None, t: float, trees, kernel_seconds: float, bake_seconds: float) -> BakedFrame:
    """A frame baked into `trees` (a voxbake.bake.trees.Trees, by a sparse, streamed or shaped
    bake here or assembled from distributed units) as VolumeGrids ready for the writers."""
    meta = frame_metadata(p, frame, t)
    grids = []
    for name, tree in trees.grids.items():
        if name == "surface":
            grids.append(VolumeGrid(name, None, p.grid, grid_class="level_set", background=p.band, tree=tree,
                                    max_abs=trees.max_abs.get(name),
                                    metadata={**meta, "band_world": float(p.band),
                                              "band_voxels": float(p.band / p.grid.voxel_size)}))
        else:
            grids.append(VolumeGrid(name, None, p.grid, metadata=dict(meta), tree=tree,
                                    max_abs=trees.max_abs.get(name)))
    density = trees.grids["density"]
    active = int(density.activeVoxelCount())
    # no active voxel: no statistics (None), not a min and max of 0 that no voxel holds
    lo, hi = (float(v) for v in density.evalMinMax()) if active else (None, None)
    _name_and_class(p.job, grids)
    return BakedFrame(frame, t, p.job.domain.mode, grids, lo, hi, active, kernel_seconds, bake_seconds)


def _name_and_class(job: Job, grids: list[VolumeGrid]) -> None:
    """The noise's scalar under the job's grid name; grid classes as DCC tools read them."""
    if job.field.kind == "noise" and job.outputs.grid_name != "density":
        for g in grids:
            if g.name == "density":
                g.name = job.outputs.grid_name
    for g in grids:
        vector = g.values.ndim == 4 if g.values is not None else g.tree.valueTypeName.startswith("vec3")
        g.grid_class = grid_class(job, g.name, vector)


def grid_class(job: Job, name: str, vector: bool) -> str:
    """The class of a job's grid as DCC tools read it: the conventional one (files/vdb.py) for a
    texture's grids and every vector; a noise's scalar is a fog volume only where it cannot be
    negative (turbulence, a sum of |n|, at a non-negative amplitude), since a renderer takes a
    fog volume's value as density; a signed noise is class unknown."""
    if name == "surface":
        return "level_set"
    if job.field.kind == "noise" and not vector:
        f = job.field
        return "fog" if f.fractal == "turbulence" and f.amplitude >= 0 else "unknown"
    return conventional_class(name, vector)


def job_channels(job: Job) -> list[tuple[str, int]]:
    """(name, components) of the field's channels the job bakes and writes: those of
    [output] channels, else every one (field_channels)."""
    return field_channels(job.field, job.outputs.gradient, job.outputs.channels)


def stage_fields(job: Job) -> list[tuple[str, int, str]]:
    """(grid name, components, grid class) of every grid the job writes, for its USD stages."""
    out = []
    for name, comps in job_channels(job):
        if name == "density" and job.field.kind == "noise":
            name = job.outputs.grid_name
        out.append((name, comps, grid_class(job, name, comps == 3)))
    if job.domain.shape is not None:
        out.append(("surface", 1, "level_set"))
    return out


def frame_bricks(p: Plan, spec) -> BrickSet:
    """The bricks a sparse bake of `spec` (the field at one time) evaluates: the plan's mask,
    or the bricks whose value can pass the cutoff (their trees checked against host memory)."""
    job, grid = p.job, p.grid
    if p.bricks is not None:
        return p.bricks
    if spec.kind == "noise":  # a first-order bound from the analytic gradient
        bricks = bricks_above(spec, grid, job.domain.cutoff, job.domain.margin or 0.0, runtime=p.runtime)
    else:  # textures clamp and threshold: an exact density pass
        bricks = bricks_above_exact(spec, grid, job.domain.cutoff, runtime=p.runtime)
    floats = sum(c for _, c in job_channels(job))  # a field's channels do not move with its time
    check_host_fits(tree_bytes(bricks.voxel_count, floats), f"a sparse bake of {bricks.count:,} bricks",
                    "use a larger voxel size (or --res), or a higher cutoff")
    return bricks


def frame_shape(p: Plan, spec, *, check_memory: bool = True):
    """shape_bricks of a shaped job's frame (the field at one time): its bricks and trim, which
    hold the mesh's level set, made once for every frame whose displacement reaches as far (the
    same for every frame of a job: a noise's bound does not move with its phase), and for every
    unit a distributed worker bakes of it (`check_memory` False: a worker holds one batch of the
    trees). The level set was most of a frame: 2.1 of 2.5 s at 256^3 (a band of 11.5 voxels,
    torus)."""
    job = p.job
    reach = displacement_reach(spec) if job.domain.displace else 0.0
    shape = p.shapes.get(reach)
    if shape is None:
        shape = shape_bricks(spec, p.mesh, p.grid, p.band, displace=job.domain.displace,
                             gradient=job.outputs.gradient, channels=job.outputs.channels,
                             check_memory=check_memory)
        if shape[0].count == 0:
            raise JobError(f"shape {job.domain.mesh_name}: the mesh and its band hold no voxel of the grid "
                           f"({_box(p.grid)}): nothing to bake; move the bounds over the mesh")
        p.shapes = {reach: shape}  # a new dict, never one cleared under another thread's read
    return shape


def bake_frame(p: Plan, frame: int | None, t: float, *, quiet: bool = True,
               out: dict[str, np.ndarray] | None = None) -> BakedFrame:
    """Bake one frame of the plan's job at time `t` into VolumeGrids. A dense bake fills the
    arrays of `out` (by channel name) where it holds them and adds those it had to allocate,
    so that the next frame given the same dict allocates nothing."""
    job, grid, runtime = p.job, p.grid, p.runtime
    spec = job.field_at(t)
    gradient = job.outputs.gradient
    mode = job.domain.mode
    start = time.perf_counter()
    channels = job.outputs.channels
    if mode == "dense":
        baked = bake_block(spec, grid, gradient=gradient, runtime=runtime, out=out, channels=channels)
        if out is not None:
            out.update(baked.channels)
        meta = frame_metadata(p, frame, t)
        # the bake refused any value that is not finite (check_finite): no second pass here
        grids = [VolumeGrid(name, values, grid, metadata=dict(meta), finite=True)
                 for name, values in baked.channels.items()]
        _name_and_class(job, grids)
        return BakedFrame(frame, t, mode, grids, baked.min, baked.max, grid.voxel_count, baked.kernel_seconds,
                          time.perf_counter() - start)
    if mode == "streamed":
        baked = bake_streamed(spec, grid, gradient=gradient, runtime=runtime, quiet=quiet, channels=channels)
    elif mode == "sparse":
        baked = bake_bricks(spec, frame_bricks(p, spec), gradient=gradient, runtime=runtime, quiet=quiet,
                            channels=channels)
    else:
        baked = bake_shape(spec, p.mesh, grid, p.band, displace=job.domain.displace, runtime=runtime,
                           quiet=quiet, channels=channels, shape=frame_shape(p, spec))
    return tree_frame(p, frame, t, baked.trees, baked.kernel_seconds, time.perf_counter() - start)


def write_frame(p: Plan, baked: BakedFrame, *, root=None) -> list[Path]:
    """Write one baked frame to every output of the job (frame placeholders filled in);
    relative output paths are taken from the folder `root` when given (a distributed worker
    writes where the client asked, whatever its own working folder)."""
    job = p.job
    params = {**job_to_dict(job), "grid_dims": list(p.grid.dims), "seed": int(job.field.noise_spec.seed)}
    if baked.frame is not None:
        params["frame"] = baked.frame
    if job.timing.animated:
        params["time"] = baked.time
    written = []
    exr = None
    for pattern in job.outputs.files:
        path = Path(frame_path(pattern, baked.frame))
        if is_usd(path):
            continue  # written once, after the frames (write_stages)
        if root is not None:
            path = Path(root) / path
        if path.suffix.lower() == ".vdb":
            written.append(write_vdb(path, baked.grids, params, half=job.outputs.half))
        else:
            if exr is None:
                if any(g.values is None for g in baked.grids):  # EXR stores every voxel
                    comps = sum(3 if (g.tree.valueTypeName.startswith("vec3")) else 1 for g in baked.grids)
                    check_dense_fits(p.runtime, p.grid.voxel_count, comps, "EXR output")
                exr = _exr_channels(baked.grids)
            values, names = exr
            written.append(write_exr(path, values, p.grid, layout=job.outputs.exr_layout, half=job.outputs.half,
                                     channel_names=names))
    return written


def bake_beside_write(kernel_unit_seconds: float, write_seconds: float | None, cores: int) -> bool:
    """Whether a frame baked while the one before is written should leave the writer a core
    (bake on `cores` - 1 of the device's `cores` compute units): where the kernel, whose work is
    `kernel_unit_seconds` (seconds x compute units), would still end within a write's
    `write_seconds` on one unit fewer, the write sets the frames' pace either way, and a writer
    sharing every core with the bake's threads only slows down. Work divides evenly among the
    units (a kernel's groups far outnumber them)."""
    if write_seconds is None or cores < 2:
        return False
    return kernel_unit_seconds / (cores - 1) <= write_seconds


def run(job: Job, *, runtime: Runtime | None = None, quiet: bool = True, on_frame=None) -> JobResult:
    """Run `job`: bake every frame and write every output. The device is resolved once (the
    job's, or `runtime`) and used by every stage; kernels are built once for all frames; each
    frame is written atomically while the next one bakes (at most one frame waits to be
    written, so memory holds two frames at most). `on_frame(FrameResult)` is called as each
    frame's files land."""
    start = time.perf_counter()
    if not isinstance(job, Job):
        raise ParameterError(f"run takes a Job (make_job, or voxbake.job.presets.load_job), got {type(job).__name__}")
    if on_frame is not None and not callable(on_frame):  # it failed after the first file was written
        raise ParameterError(f"on_frame = {on_frame!r} must be a function of a FrameResult, or None")
    if runtime is not None and not isinstance(runtime, Runtime):
        raise ParameterError(f"runtime = {runtime!r} must be a Runtime (voxbake.get_runtime), or None")
    check_outputs(job)
    p = plan(job, runtime)
    times = job.timing.times()
    results: list[FrameResult] = []
    progress = Progress(len(times), "baking frames", quiet=quiet or len(times) == 1)
    pending = None
    # Dense frames alternate between two sets of arrays: frame i bakes into one while frame
    # i - 1 is written from the other, and frame i - 2's write has ended before frame i - 1's
    # began. Fresh 512^3 arrays cost their page faults on every frame.
    buffers = [{}, {}] if len(times) > 1 and job.domain.mode == "dense" else [None, None]
    # A dense frame baked beside a write may bake on all but one of a CPU's cores (a
    # sub-device; bake_beside_write says when): OpenVDB's writer is one thread, and beside a
    # bake on every core it ran 1.2-1.4x slower (2 cores, AMD Zen 2; docs/performance.md).
    beside = p.runtime.leaving_cores(1) if buffers[0] is not None else None
    beside_plan = dataclasses.replace(p, runtime=beside) if beside is not None else None

    def timed_write(baked: BakedFrame):
        write_start = time.perf_counter()
        return write_frame(p, baked), time.perf_counter() - write_start

    def finish(future, baked: BakedFrame):
        paths, write_seconds = future.result()  # the write's own time, not its wait for the next bake
        r = FrameResult(baked.frame, baked.time, baked.mode, p.grid, baked.min, baked.max, baked.active_voxels,
                        baked.kernel_seconds, baked.bake_seconds, write_seconds, paths, baked.compute_units)
        results.append(r)
        if on_frame:
            progress.clear()  # the caller's lines go above the bar, not into it
            on_frame(r)
        progress.advance()

    with concurrent.futures.ThreadPoolExecutor(max_workers=1) as writer:
        try:
            # The least of the frames' kernel seconds x units and of their writes' seconds: what
            # each costs alone (the first frame bakes alone; a kernel and a write that shared the
            # cores took longer, and comparing those made the choice alternate frame by frame).
            work = float("inf")
            for i, (frame, t) in enumerate(times):
                raise_if_signalled()  # one a library swallowed while the frame before was made
                on = p
                if beside_plan is not None and results and bake_beside_write(  # results: a write has ended
                        work, min(r.write_seconds for r in results), p.runtime.compute_units):
                    on = beside_plan
                baked = bake_frame(on, frame, t, quiet=quiet or len(times) > 1, out=buffers[i % 2])
                baked.compute_units = on.runtime.compute_units
                work = min(work, baked.kernel_seconds * baked.compute_units)
                if pending is not None:
                    finish(*pending)
                pending = (writer.submit(timed_write, baked), baked)
            if pending is not None:
                finish(*pending)
                pending = None
        finally:
            if pending is not None:  # an error or Ctrl-C: let the write in flight end cleanly
                concurrent.futures.wait([pending[0]])
            progress.close()
    stages = write_stages(p, results, stage_fields(job)) if any(is_usd(f) for f in job.outputs.files) else []
    return JobResult(job, results, time.perf_counter() - start, stages)


def bake_arrays(job: Job, *, runtime: Runtime | None = None, frame: int | None = None) -> dict[str, np.ndarray]:
    """The job's field at one frame (or its single time) as dense arrays by grid name, without
    writing files: what `voxbake analyze NAME` studies."""
    p = plan(job, runtime)
    times = dict(job.timing.times())
    t = times.get(frame, next(iter(times.values())))
    baked = bake_frame(p, frame, t)
    return {g.name: (g.values if g.values is not None else _densify(g)) for g in baked.grids}


def warm_jobs(fields=None, device: str | None = None) -> list[Job]:
    """The default jobs that warm_up bakes for `fields` (noise basis or texture names; None:
    every one): a basis plain and summed (two programs: the sums are one, with the sum a
    run-time parameter), a texture as it is. Unknown names are refused."""
    from voxbake.fields.noise import NoiseSpec
    from voxbake.fields.registry import BASES
    from voxbake.fields.textures import TEXTURES, TextureSpec
    from voxbake.job.model import make_job

    names = list(BASES) + list(TEXTURES) if fields is None else list(fields)
    unknown = [n for n in names if n not in BASES and n not in TEXTURES]
    if unknown or not names:
        raise ParameterError(f"cannot warm {unknown[0] if unknown else 'no field'!r}: name noise bases "
                             f"({', '.join(BASES)}) or textures ({', '.join(TEXTURES)}), or none for all")
    specs = []
    for name in dict.fromkeys(names):
        if name in BASES:
            specs += [NoiseSpec(noise=name), NoiseSpec(noise=name, fractal="fbm")]
        else:
            specs.append(TextureSpec.create(name))
    return [make_job(spec, device=device) for spec in specs]


WARM_WORKERS = 4  # at most: each worker process holds 0.4-0.5 GB while it compiles


def _warm_one(job: Job) -> None:
    try:
        bake_arrays(job)
    except VoxbakeError as err:  # which field failed, in the one line the CLI prints
        raise type(err)(f"warming {job.field.name}: {err}") from None
    except Exception as err:  # a driver's or Python's own: named too, and always picklable
        raise RuntimeError(f"warming {job.field.name}: {type(err).__name__}: {err}") from None


def warm_up(device: str | None = None, fields=None) -> float:
    """Bake the default job of every field in `fields` (noise basis or texture names; None: all
    of them, what `make setup` runs through `voxbake devices --warm`) once, writing nothing, so
    that the driver builds and caches their programs and kernels now rather than in a user's
    first bake: on PoCL a first texture bake took 3.7-4.7 s, 1.0-1.4 s once cached (AMD Zen 2).
    What is warmed is each field's dense default bake (its program and the kernels that bake
    launches); periodic and warped builds, gradient, brick and point kernels compile at their
    first use. Several jobs bake in spawned worker processes, one a core this process may run
    on (at most WARM_WORKERS; a process compiles one program at a time, and threads gained
    nothing), one job in this process: a script that calls this with several fields must
    guard its own code with `if __name__ == "__main__":`, as any spawning program must. The
    workers start with SIGINT ignored when this runs in the main thread (a Ctrl-C is this
    process's to answer: it ends them). The device is opened here first, so a bad one fails
    before any worker starts. Returns the seconds it took."""
    import multiprocessing
    import os

    from voxbake.opencl.programs import check_program_cache

    start = time.perf_counter()
    check_program_cache(get_runtime(device))  # a cache nothing can go into would warm nothing
    jobs = warm_jobs(fields, device)
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    workers = max(1, min(len(jobs), cores, WARM_WORKERS))
    if workers == 1:
        for job in jobs:
            _warm_one(job)
        return time.perf_counter() - start
    # spawned, not forked: a fork would copy this process's OpenCL driver state
    pool = concurrent.futures.ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn"))
    try:
        # Ctrl-C reaches the whole process group; this process alone answers it (it ends the
        # workers), so they start with SIGINT ignored, which an exec keeps and Python then
        # leaves alone: a handler set in the worker came too late for one still unpickling its
        # first job (a KeyboardInterrupt traceback from it, 2 runs in 10). submit starts them.
        main_thread = threading.current_thread() is threading.main_thread()
        previous = signal.signal(signal.SIGINT, signal.SIG_IGN) if main_thread else None
        try:
            futures = [pool.submit(_warm_one, job) for job in jobs]
        finally:
            if previous is not None:  # None: a handler from C, which Python cannot set back
                signal.signal(signal.SIGINT, previous)
        # the first failure as it happens, not after every job submitted before it
        done, _ = concurrent.futures.wait(futures, return_when=concurrent.futures.FIRST_EXCEPTION)
        for future in [f for f in futures if f in done and f.exception() is not None] + futures:
            future.result()
    except BaseException:
        # an error, Ctrl-C or SIGTERM: end the workers now rather than wait for their bakes
        # (the executor has no public way before Python 3.14's terminate_workers)
        for process in list(getattr(pool, "_processes", {}).values()):
            process.terminate()
        raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
    return time.perf_counter() - start
