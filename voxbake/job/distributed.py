"""A job run over a Dask cluster: the same job, the same files, on many worker processes.

    client: the job -> units (job description + frame, or + brick / slab range)
        -> at most `window` units in flight -> results as they complete (as_completed)
    worker: job description -> plan, device and programs (once per process and job)
        -> a frame baked and written to the output path (shared storage), atomically
        -> or a batch of bricks / a slab baked and sent back as compressed blocks
    client: blocks -> the one brick-to-tree writer (Trees) -> one VDB/EXR file per output

Units of work:
- a sequence (two frames or more): one unit per frame; the worker writes the frame's files
  itself and returns a few numbers. Nothing but the job's dictionary form travels.
- one grid (a single time): sparse masks "band" and "inside" and shaped bakes are split into
  ranges of their brick set (every worker computes the same set from the job and checks its
  digest); mask "above" into ranges of all bricks of the grid, each worker selecting the bricks
  of its range; dense and streamed bakes into slabs along x. Each unit comes back as its
  channels, byte-shuffled (the four bytes of each float32 gathered, as blosc's shuffle does)
  and zlib-compressed: lossless, so the assembled file equals the single-process bake voxel
  for voxel. The client holds the output's trees plus at most `window` results.

Faults: units are pure functions of their description, so Dask reruns those of a worker that
dies on another worker (and once more on an exception); frames are renamed into place only
when complete, and stale temporaries of killed writers are removed at the end.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import json
import os
import time
import uuid
import zlib
from pathlib import Path

import numpy as np

from voxbake.bake.bricks import BRICK, BrickSet, bricks_above, brick_dims
from voxbake.bake.dense import bake_block
from voxbake.bake.shape import shape_bricks
from voxbake.bake.sparse import BATCH_BRICKS, brick_batches, bricks_above_exact
from voxbake.bake.trees import Trees
from voxbake.domain.mesh import BUILT_IN_MESHES
from voxbake.errors import VoxbakeError
from voxbake.files.atomic import stale_temporaries
from voxbake.job.model import Job, JobError, job_from_dict, job_to_dict
from voxbake.job.run import (FrameResult, JobResult, bake_frame, check_outputs, frame_shape, is_usd, job_channels,
                             plan, stage_fields, tree_frame, write_frame, write_stages)
from voxbake.opencl.memory import check_host_fits, tree_bytes
from voxbake.opencl.runtime import get_runtime
from voxbake.progress import Progress

CONNECT_TIMEOUT = 5.0   # seconds to reach a scheduler (and to see a first worker)
SLAB_VOXELS = 1 << 24   # voxels per slab unit of a dense or streamed grid (64 MiB per float channel)
UNITS_PER_WORKER = 4
MIN_UNIT_BRICKS = 256   # 0.5 MiB per float channel: below that, a unit's round trip outweighs its bake
ABOVE_CANDIDATES = 4    # an "above" unit tests 4 units' worth of bricks: most are dropped
ZLIB_LEVEL = 1          # fast: levels 3 and 6 gained 1-2% on noise values, at up to 1.5 times the time
REPORT_BYTES = 512      # what a unit's report adds to its blocks, counted as received
PLANE_SAMPLE = 1 << 16  # bytes of a byte plane tried first: is it worth compressing?


class ClusterError(VoxbakeError):
    """The Dask cluster cannot be reached, has no workers, or lost a unit for good."""


# --- compressed blocks ------------------------------------------------------------------

def pack(array: np.ndarray) -> tuple:
    """float32 (or int32) `array` as its byte planes (byte 0 of every value, then byte 1, ...,
    the shuffle of blosc), each zlib-compressed where a sample of it compresses by 10% or more
    and kept raw otherwise: the low mantissa bytes of noise values are random, and zlib spent
    most of its time on them for nothing. Lossless; `unpack` inverts it."""
    a = np.ascontiguousarray(array)
    planes = []
    for plane in a.view(np.uint8).reshape(-1, a.itemsize).T:
        raw = np.ascontiguousarray(plane).tobytes()
        sample = raw[:PLANE_SAMPLE]
        if len(zlib.compress(sample, ZLIB_LEVEL)) < 0.9 * len(sample):
            planes.append((True, zlib.compress(raw, ZLIB_LEVEL)))
        else:
            planes.append((False, raw))
    return tuple(planes)


def unpack(planes: tuple, shape, dtype=np.float32) -> np.ndarray:
    """The array `pack` packed, of `shape` and `dtype`."""
    raw = np.stack([np.frombuffer(zlib.decompress(p) if compressed else p, np.uint8) for compressed, p in planes])
    return np.ascontiguousarray(raw.T).view(dtype).reshape(shape)


def packed_size(planes: tuple) -> int:
    return sum(len(p) for _, p in planes)


# --- the worker side --------------------------------------------------------------------

_PLANS: dict = {}
_PLANS_KEPT = 4
PLAN_BUILDS = 0  # plans (device, mesh, masks) this process built: one per job


def _rooted(job: Job, root: str | None) -> Job:
    """`job` with relative mesh paths taken from `root` (the client's folder)."""
    d = job.domain
    if root is None:
        return job

    def fix(name):
        if name is None or name in BUILT_IN_MESHES or Path(name).is_absolute():
            return name
        return str(Path(root) / name)

    return dataclasses.replace(job, domain=dataclasses.replace(d, mesh=fix(d.mesh), shape=fix(d.shape)))


def _worker_plan(job_dict: dict, root: str | None, whole: bool = True):
    """The plan of a job on this worker process: its device, grid, mesh and mask, built once
    per process and job and kept across units (the device's programs and tables are kept by
    field_kernels, per context). `whole`: the worker bakes whole frames (the plan checks that a
    dense frame fits its device); False for slab units, each checked by bake_block."""
    global PLAN_BUILDS
    key = (json.dumps(job_dict, sort_keys=True), root, whole)
    if key not in _PLANS:
        job = job_from_dict(job_dict)
        p = plan(_rooted(job, root), get_runtime(job.device) if whole else None, device=whole)
        # the device; the job as the client gave it (the files' metadata)
        p = dataclasses.replace(p, job=job, runtime=p.runtime or get_runtime(job.device))
        if len(_PLANS) >= _PLANS_KEPT:
            _PLANS.pop(next(iter(_PLANS)))
        _PLANS[key] = {"plan": p}
        PLAN_BUILDS += 1
    return _PLANS[key]


def _digest(origins: np.ndarray) -> str:
    return hashlib.sha1(np.ascontiguousarray(origins, dtype=np.int32).tobytes()).hexdigest()


def _frame_unit(job_dict: dict, root: str, frame: int, t: float) -> dict:
    """Bake one frame and write its files (to shared storage); return what the client reports."""
    start = time.perf_counter()
    p = _worker_plan(job_dict, root)["plan"]
    baked = bake_frame(p, frame, t)
    write_start = time.perf_counter()
    paths = write_frame(p, baked, root=root)
    return {"frame": frame, "time": t, "mode": baked.mode, "min": baked.min, "max": baked.max,
            "active": baked.active_voxels, "kernel": baked.kernel_seconds, "bake": baked.bake_seconds,
            "write": time.perf_counter() - write_start, "paths": [str(x) for x in paths],
            "bytes_written": sum(os.path.getsize(x) for x in paths), "seconds": time.perf_counter() - start,
            "pid": os.getpid()}


def _range_bricks(grid, first: int, stop: int) -> BrickSet:
    """Bricks first..stop-1 of all bricks of `grid`, in C order of their brick indices."""
    idx = np.stack(np.unravel_index(np.arange(first, stop), brick_dims(grid)), -1)
    return BrickSet(grid, (idx * BRICK).astype(np.int32), f"bricks {first}-{stop - 1}")


def _brick_unit(job_dict: dict, root: str, frame, t: float, first: int, stop: int, digest: str | None) -> dict:
    """Bake a range of one grid's bricks; return its origins and channels as compressed blocks."""
    start = time.perf_counter()
    p = _worker_plan(job_dict, root)["plan"]
    spec = p.job.field_at(t)
    gradient = p.job.outputs.gradient
    trim, extra = None, ()
    if p.job.domain.mode == "shape":
        bricks, trim = frame_shape(p, spec, check_memory=False)  # once per worker, kept in its plan
        extra = (("surface", 1),)
    elif p.bricks is not None:
        bricks = p.bricks
    else:  # mask above: this range's bricks whose value can pass the cutoff
        candidates = _range_bricks(p.grid, first, stop)
        if spec.kind == "noise":
            bricks = bricks_above(spec, p.grid, p.job.domain.cutoff, p.job.domain.margin or 0.0,
                                  runtime=p.runtime, candidates=candidates)
        else:
            bricks = bricks_above_exact(spec, p.grid, p.job.domain.cutoff, runtime=p.runtime, candidates=candidates)
        first, stop = 0, bricks.count
    if digest is not None and _digest(bricks.origins) != digest:
        raise ClusterError("this worker's brick set differs from the client's (another voxbake, OpenVDB or "
                           "mesh file?): every machine needs the same software and inputs")
    part = BrickSet(p.grid, bricks.origins[first:stop], bricks.how)
    blocks, kernel, raw, payload = [], 0.0, 0, 0
    if part.count:
        for batch, chunk, seconds in brick_batches(spec, part, gradient=gradient, runtime=p.runtime,
                                                   extra_channels=extra, channels=p.job.outputs.channels):
            keep = trim(batch, chunk) if trim else {}
            kernel += seconds
            raw += sum(a.nbytes for a in batch.values())
            block = {"origins": pack(chunk.astype(np.int32)), "n": len(chunk), "keep": keep,
                     "channels": {name: pack(a) for name, a in batch.items()}}
            payload += packed_size(block["origins"]) + sum(packed_size(c) for c in block["channels"].values())
            blocks.append(block)
    return {"blocks": blocks, "kernel": kernel, "raw": raw, "payload": payload,
            "seconds": time.perf_counter() - start, "pid": os.getpid()}


def _slab_unit(job_dict: dict, root: str, frame, t: float, x0: int, thickness: int) -> dict:
    """Bake the slab x0..x0+thickness-1 of a dense or streamed grid; return it compressed."""
    start = time.perf_counter()
    p = _worker_plan(job_dict, root, whole=False)["plan"]
    ny, nz = p.grid.dims[1:]
    baked = bake_block(p.job.field_at(t), p.grid, gradient=p.job.outputs.gradient, runtime=p.runtime,
                       region=((x0, 0, 0), (thickness, ny, nz)), channels=p.job.outputs.channels)
    channels = {name: (pack(a), a.shape) for name, a in baked.channels.items()}
    return {"x0": x0, "channels": channels, "kernel": baked.kernel_seconds,
            "raw": sum(a.nbytes for a in baked.channels.values()),
            "payload": sum(packed_size(c) for c, _ in channels.values()),
            "seconds": time.perf_counter() - start, "pid": os.getpid()}


# --- the client side --------------------------------------------------------------------

@dataclasses.dataclass
class DistributedResult(JobResult):
    """A JobResult with what the distribution cost: units, workers, bytes moved."""

    units: int = 0
    workers: int = 0
    unit_seconds: float = 0.0     # summed time of the units inside the workers
    bytes_sent: int = 0           # unit descriptions (pickled arguments), client -> cluster
    bytes_received: int = 0       # compressed blocks and unit reports, cluster -> client
    raw_bytes: int = 0            # those blocks uncompressed
    bytes_written: int = 0        # files written by the workers themselves (frames)
    assemble_seconds: float = 0.0  # the client's time unpacking blocks into the trees (one grid)
    write_seconds: float = 0.0     # the client's time writing the assembled grid's files
    worker_pids: frozenset = frozenset()

    def summary(self) -> str:
        mb = 1e6
        moved = f"sent {self.bytes_sent / mb:.2f} MB, received {self.bytes_received / mb:.2f} MB"
        if self.raw_bytes:
            moved += f" (blocks of {self.raw_bytes / mb:.1f} MB, {self.raw_bytes / max(1, self.bytes_received):.2f}:1)"
        if self.bytes_written:
            moved += f", workers wrote {self.bytes_written / mb:.1f} MB of files"
        if self.raw_bytes:
            moved += f"; client assembled for {self.assemble_seconds:.2f} s, wrote for {self.write_seconds:.2f} s"
        return (f"distributed: {self.units} units on {self.workers} workers ({len(self.worker_pids)} processes "
                f"ran units) in {self.total_seconds:.2f} s, {self.unit_seconds:.2f} s of units; {moved}")


@contextlib.contextmanager
def cluster_client(*, workers: int | None = None, scheduler: str | None = None):
    """A distributed.Client: on a new LocalCluster of `workers` processes (one thread each; the
    CPU device's threads shared out among them), or on the existing cluster at `scheduler`
    (ClusterError, one line, when it cannot be reached within CONNECT_TIMEOUT seconds). Closed
    (and a local cluster shut down) on exit."""
    import logging

    from distributed import Client, LocalCluster

    if (workers is None) == (scheduler is None):
        raise JobError("give the number of local workers or a scheduler's address, one of the two")
    if workers is not None:
        if not (isinstance(workers, int) and workers >= 1):
            raise JobError(f"workers = {workers!r} must be an integer >= 1")
        env = {}
        if "POCL_MAX_PTHREAD_COUNT" not in os.environ:  # N PoCL devices on one machine: no oversubscription
            env["POCL_MAX_PTHREAD_COUNT"] = str(max(1, (os.cpu_count() or 1) // workers))
        with LocalCluster(n_workers=workers, processes=True, threads_per_worker=1, dashboard_address=None,
                          silence_logs=logging.ERROR, env=env) as cluster, Client(cluster) as client:
            yield client
        return
    try:
        client = Client(scheduler, timeout=CONNECT_TIMEOUT)
    except (OSError, TimeoutError) as err:  # refused, unresolvable or silent: Dask retries until the timeout
        raise ClusterError(f"cannot reach the Dask scheduler at {scheduler}: no answer within {CONNECT_TIMEOUT:g} s "
                           "(is `dask scheduler` running there, and the address tcp://HOST:PORT?)") from None
    except (ValueError, TypeError) as err:  # an address Dask cannot parse
        raise ClusterError(f"{scheduler!r} is not a Dask scheduler address such as tcp://host:8786 ({err})") from None
    with client:
        yield client


def _is_client(client) -> bool:
    try:
        from distributed import Client
    except ImportError:  # pragma: no cover - dask is a dependency
        return False
    return isinstance(client, Client)


def _arguments_size(*args) -> int:
    import pickle

    return len(pickle.dumps(args, protocol=5))


def _version() -> str:
    from voxbake.version import __version__

    return __version__


def check_cluster(client) -> int:
    """Refuse, before any work, a cluster that cannot bake as this process would: no worker
    within CONNECT_TIMEOUT seconds, or workers running another voxbake (their files could
    differ). Returns the number of workers."""
    try:
        client.wait_for_workers(1, timeout=CONNECT_TIMEOUT)
    except (TimeoutError, OSError):
        raise ClusterError(f"the Dask cluster at {client.scheduler.address} has no workers "
                           f"(none joined within {CONNECT_TIMEOUT:g} s)") from None
    try:
        versions = client.run(_version)
    except Exception as err:  # a worker without voxbake cannot even unpickle the function
        raise ClusterError(f"the Dask workers cannot run voxbake ({type(err).__name__}: {err}); install the "
                           "same voxbake on every worker") from None
    other = {w: v for w, v in versions.items() if v != _version()}
    if other:
        w, v = next(iter(other.items()))
        raise ClusterError(f"{len(other)} of {len(versions)} Dask workers run voxbake {v} (first: {w}), this "
                           f"process {_version()}: install the same voxbake on every worker")
    return len(versions)


def _unit_bricks(count: int, workers: int) -> int:
    """Bricks per unit: at least UNITS_PER_WORKER units per worker (so that a slow or lost
    worker delays little), from MIN_UNIT_BRICKS up to one batch (8 MiB per float channel)."""
    return max(MIN_UNIT_BRICKS, min(BATCH_BRICKS, -(-count // (UNITS_PER_WORKER * workers))))


def _units(job: Job, p, unit_bricks: int | None, slab_voxels: int, workers: int) -> tuple[str, list[tuple]]:
    """The job's units: ("frames", [(frame, t)]), ("bricks", [(frame, t, first, stop, digest)])
    or ("slabs", [(frame, t, x0, thickness)])."""
    times = job.timing.times()
    if len(times) > 1:
        return "frames", list(times)
    frame, t = times[0]
    mode = job.domain.mode
    if mode in ("dense", "streamed"):
        nx, ny, nz = p.grid.dims
        thickness = max(1, min(nx, slab_voxels // (ny * nz)))
        return "slabs", [(frame, t, x0, min(thickness, nx - x0)) for x0 in range(0, nx, thickness)]
    if mode == "shape":
        spec = job.field_at(t)
        bricks, _ = shape_bricks(spec, p.mesh, p.grid, p.band, displace=job.domain.displace,
                                 gradient=job.outputs.gradient, channels=job.outputs.channels)
    elif p.bricks is not None:
        bricks = p.bricks
    else:
        total = int(np.prod(brick_dims(p.grid)))
        step = ABOVE_CANDIDATES * (unit_bricks or _unit_bricks(total // ABOVE_CANDIDATES, workers))
        return "bricks", [(frame, t, a, min(a + step, total), None) for a in range(0, total, step)]
    digest = _digest(bricks.origins)
    unit_bricks = unit_bricks or _unit_bricks(bricks.count, workers)
    return "bricks", [(frame, t, a, min(a + unit_bricks, bricks.count), digest)
                      for a in range(0, bricks.count, unit_bricks)] or [(frame, t, 0, 0, digest)]


def run_distributed(job: Job, client, *, quiet: bool = True, on_frame=None, on_unit=None,
                    window: int | None = None, unit_bricks: int | None = None,
                    slab_voxels: int = SLAB_VOXELS) -> DistributedResult:
    """Run `job` on the Dask cluster of `client` (a distributed.Client): the same files as
    voxbake.job.run.run(job), voxel for voxel. A sequence runs one frame per unit, each
    written by its worker to the output path (which the client and workers must share); one
    grid runs in brick or slab units whose compressed blocks the client assembles into the
    trees and writes. At most `window` units (default 2 per worker) are in flight, which bounds
    the client's memory to the output's trees plus `window` results. `on_frame(FrameResult)`
    is called as each frame's files land, `on_unit(done, total)` as each unit's result is in.
    A unit of one grid is `unit_bricks` bricks (of a band, inside or shape mask; 4 times that
    many candidates of an "above" mask; default: 4 units per worker, 256 to 4096 bricks) or a
    slab of about `slab_voxels` voxels."""
    if not _is_client(client):
        raise JobError(f"run_distributed needs a distributed.Client, got {type(client).__name__}")
    from distributed import as_completed

    start = time.perf_counter()
    if not ((unit_bricks is None or isinstance(unit_bricks, int) and unit_bricks >= 1)
            and isinstance(slab_voxels, int) and slab_voxels >= 1 and (window is None or window >= 1)):
        raise JobError(f"unit_bricks = {unit_bricks!r}, slab_voxels = {slab_voxels!r} and window = {window!r} "
                       "must be integers >= 1")
    check_outputs(job)
    workers = check_cluster(client)
    window = window or 2 * workers
    p = plan(job, device=False)  # the client opens no device unless an EXR needs its memory check
    kind, units = _units(job, p, unit_bricks, slab_voxels, workers)
    if kind == "slabs" and job.domain.mode == "dense":  # the client holds the dense grid as trees
        floats = sum(c for _, c in job_channels(job))
        check_host_fits(tree_bytes(p.grid.voxel_count, floats), f"a dense grid of {p.grid.voxel_count:,} voxels "
                        "assembled on this client", "use a larger voxel size (or --res), or --sparse")
    job_dict = job_to_dict(job)
    root = os.getcwd()
    token = uuid.uuid4().hex[:12]  # a run's keys are its own: a rerun of a job bakes again
    fn = {"frames": _frame_unit, "bricks": _brick_unit, "slabs": _slab_unit}[kind]
    result = DistributedResult(job, [], 0.0, units=len(units), workers=workers)
    progress = Progress(len(units), f"baking {len(units)} {kind} on {workers} workers", quiet=quiet)
    trees = None
    if kind != "frames":
        channels = job_channels(job)
        if job.domain.mode == "shape":
            trees = Trees(channels + [("surface", 1)], {"surface": p.band})
        else:
            trees = Trees(channels)
    pids, kernel = set(), 0.0
    pending = iter(enumerate(units))
    futures = {}

    def submit_next(ac=None) -> None:
        for i, unit in pending:
            args = (job_dict, root, *unit)
            result.bytes_sent += _arguments_size(*args)
            f = client.submit(fn, *args, key=f"voxbake-{kind}-{token}-{i}", pure=False, retries=1)
            futures[f.key] = f
            if ac is not None:
                ac.add(f)
            return

    for _ in range(window):
        submit_next()
    ac = as_completed(list(futures.values()), with_results=False)
    try:
        for future in ac:
            try:
                r = future.result()
            except VoxbakeError:
                raise
            except Exception as err:  # KilledWorker, a lost scheduler...: one line, not a traceback
                raise ClusterError(f"unit {future.key} failed on the cluster: {type(err).__name__}: {err}") from None
            del futures[future.key]
            future.release()
            # the blocks' bytes, plus the report's numbers (a pickled dict of a few hundred bytes)
            result.bytes_received += r["payload"] + REPORT_BYTES if "payload" in r else _arguments_size(r)
            result.unit_seconds += r["seconds"]
            pids.add(r["pid"])
            kernel += r["kernel"]
            if kind == "frames":
                fr = FrameResult(r["frame"], r["time"], r["mode"], p.grid, r["min"], r["max"], r["active"],
                                 r["kernel"], r["bake"], r["write"], [Path(x) for x in r["paths"]])
                result.frames.append(fr)
                result.bytes_written += r["bytes_written"]
                if on_frame:
                    on_frame(fr)
            else:
                t0 = time.perf_counter()
                if kind == "bricks":
                    _add_bricks(trees, r, p.grid.dims)
                else:
                    for name, (data, shape) in r["channels"].items():
                        trees.add_block(name, unpack(data, shape), (r["x0"], 0, 0))
                result.raw_bytes += r["raw"]
                result.assemble_seconds += time.perf_counter() - t0
            del r
            progress.advance()
            if on_unit:
                on_unit(progress.done, len(units))
            submit_next(ac)
    finally:
        progress.close()
        if futures:  # an error: stop what is still queued
            client.cancel(list(futures.values()))
    if kind == "frames":
        result.frames.sort(key=lambda f: f.frame)
        _check_shared(result, job)
    else:
        frame, t = units[0][:2]
        result.frames.append(_write_assembled(job, p, trees, frame, t, kernel, time.perf_counter() - start, on_frame))
        result.write_seconds = result.frames[0].write_seconds
    if any(is_usd(f) for f in job.outputs.files):  # one stage for the job, after its frames
        result.stages = write_stages(p, result.frames, stage_fields(job))
    result.worker_pids = frozenset(pids)
    result.total_seconds = time.perf_counter() - start
    return result


def _add_bricks(trees: Trees, r: dict, dims) -> None:
    for block in r["blocks"]:
        n = block["n"]
        origins = unpack(block["origins"], (n, 3), np.int32)
        for name, data in block["channels"].items():
            comps = trees.components[name]
            values = unpack(data, (n, BRICK, BRICK, BRICK) + ((3,) if comps == 3 else ()))
            trees.add_bricks(name, values, origins, dims, block["keep"].get(name, True))


def _write_assembled(job: Job, p, trees: Trees, frame, t: float, kernel: float, seconds: float, on_frame):
    if job.domain.mode == "shape":
        trees.grids["surface"].signedFloodFill()  # as bake_shape: inactive voxels inside become -band
    baked = tree_frame(p, frame, t, trees, kernel, seconds)
    if any(Path(f).suffix.lower() == ".exr" for f in job.outputs.files):
        p = dataclasses.replace(p, runtime=get_runtime(job.device))  # the dense EXR's memory check
    write_start = time.perf_counter()
    paths = write_frame(p, baked)
    fr = FrameResult(frame, t, baked.mode, p.grid, baked.min, baked.max, baked.active_voxels, kernel, seconds,
                     time.perf_counter() - write_start, paths)
    if on_frame:
        on_frame(fr)
    return fr


def _check_shared(result: DistributedResult, job: Job) -> None:
    """Frames are written by the workers: refuse to report files this machine cannot see (a
    cluster without storage shared with the client), and remove the temporaries of writers
    killed mid-write."""
    missing = [str(path) for f in result.frames for path in f.paths if not Path(path).exists()]
    if missing:
        raise ClusterError(f"the workers wrote {len(missing)} files this machine cannot see (first: {missing[0]}): "
                           "distributed sequences need an output folder shared by the client and the workers")
    for path in result.paths:
        for tmp in stale_temporaries(path):
            tmp.unlink(missing_ok=True)
