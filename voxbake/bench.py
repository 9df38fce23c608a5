"""Throughput benchmarks: samples per second of every noise and fractal on dense grids.

Not a timed test: it measures. Each case is warmed up (the build and first launch excluded),
then repeated; the best repeat is reported, both as device time (OpenCL profiling events)
and end to end (launch, copy to host). Output arrays are allocated once per size and reused,
so page faults of fresh allocations are not timed. The peer comparison (pyfastnoisesimd, the
`bench` extra) runs in the same process, interleaved round by round, and reports medians;
the end-to-end benchmark times a dense bake to .vdb stage by stage.
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from voxbake.bake.dense import bake_block, bake_dense, field_channels
from voxbake.domain.grid import Grid
from voxbake.errors import ParameterError
from voxbake.fields.noise import NoiseSpec
from voxbake.fields.registry import BASES, FRACTALS
from voxbake.opencl.runtime import Runtime, get_runtime

# Lattice cells across the unit box (about 8 voxels per cell at 256^3). Not a power of two: at
# 32 cells and N = 256, octave k samples at (i + 1/2) 2^(k-3), so octaves 4 and up fall exactly
# on lattice points, where Perlin noise is 0, and an "8-octave" fBm would be degenerate.
BENCH_FREQUENCY = 31.7


@dataclasses.dataclass
class BenchResult:
    name: str
    library: str
    size: int
    octaves: float
    samples: int
    kernel_seconds: float | None  # device time of the best repeat (None for peers)
    total_seconds: float          # end to end, best repeat
    min: float
    max: float
    write_seconds: float | None = None  # writing the bake as .vdb (with --write)

    @property
    def kernel_rate(self) -> float | None:
        return None if self.kernel_seconds is None else self.samples / self.kernel_seconds

    @property
    def total_rate(self) -> float:
        return self.samples / self.total_seconds

    def to_dict(self) -> dict:
        return {**dataclasses.asdict(self), "kernel_samples_per_s": self.kernel_rate,
                "total_samples_per_s": self.total_rate}


def default_cases(octaves=(1, 8), noises=None, fractals=None, warp: float = 0.0) -> list[NoiseSpec]:
    """Every basis at each octave count as fBm (one octave: the plain noise), and every other
    fractal sum over Perlin noise at the largest octave count; with `warp` > 0 each case is
    followed by its twin domain-warped by that amplitude (noise-space units)."""
    noises = list(noises or BASES)
    fractals = list(fractals or [f for f in FRACTALS if f not in ("none", "fbm")])
    cases = []
    for n in noises:
        for o in octaves:
            cases.append(NoiseSpec(noise=n, fractal="none" if o == 1 else "fbm", octaves=o,
                                   frequency=BENCH_FREQUENCY))
    for f in fractals:
        cases.append(NoiseSpec(noise="perlin", fractal=f, octaves=max(octaves), frequency=BENCH_FREQUENCY))
    if warp > 0.0:
        cases = [c for case in cases for c in (case, case.replace(warp_amplitude=warp))]
    return cases


def case_name(spec: NoiseSpec, gradient: bool = False) -> str:
    name = spec.noise if spec.fractal == "none" else f"{spec.noise} {spec.fractal}"
    return name + (f" warp {spec.warp_amplitude:g}" if spec.warp_amplitude > 0 else "") + (" +gradient" if gradient else "")


def run_voxbake(cases: list[NoiseSpec], sizes=(128, 256), repeats: int = 3,
                runtime: Runtime | None = None, progress=None, write: bool = False,
                gradient: bool = False) -> list[BenchResult]:
    """With `write`, each case's bake is also written as a .vdb into a temporary folder and
    the write is timed (once; it is dominated by compression and disk). With `gradient`, each
    case is followed by its bake with the analytic gradient (value and gradient, one sample per
    voxel)."""
    import tempfile
    from pathlib import Path

    from voxbake.files.vdb import VolumeGrid, write_vdb

    runtime = runtime or get_runtime()
    results = []
    folder = tempfile.TemporaryDirectory(prefix="voxbake-bench-") if write else None
    for size in sizes:
        grid = Grid.from_bounds((0, 0, 0), (1, 1, 1), resolution=size)
        out = np.empty(grid.dims, dtype=np.float32)
        out_gradient = np.empty(grid.dims + (3,), dtype=np.float32) if gradient else None
        for spec, with_gradient in ((c, g) for c in cases for g in ((False, True) if gradient else (False,))):
            arrays = {"out": out, "out_gradient": out_gradient} if with_gradient else {"out": out}
            bake_dense(spec, grid, runtime=runtime, gradient=with_gradient, **arrays)  # warm-up: build, first launch
            runs = [bake_dense(spec, grid, runtime=runtime, gradient=with_gradient, **arrays) for _ in range(repeats)]
            write_seconds = None
            if folder is not None and not with_gradient:
                start = time.perf_counter()
                write_vdb(Path(folder.name) / "bench.vdb", [VolumeGrid("density", out, grid)])
                write_seconds = time.perf_counter() - start
            results.append(BenchResult(
                case_name(spec, with_gradient), "voxbake", size, spec.octaves, grid.voxel_count,
                min(r.kernel_seconds for r in runs), min(r.total_seconds for r in runs),
                float(out.min()), float(out.max()), write_seconds))
            if progress:
                progress(results[-1])
    if folder is not None:
        folder.cleanup()
    return results


def interleaved_medians(timed: dict, rounds: int) -> dict:
    """The median of `rounds` timings of each case of `timed` (key -> a function returning the
    seconds one run took): each run once first (the build, first launches, thread pools), then
    every case once a round, the order reversed every other round."""
    for run in timed.values():
        run()
    times = {key: [] for key in timed}
    for r in range(rounds):
        for key in (list(timed) if r % 2 == 0 else list(timed)[::-1]):
            times[key].append(timed[key]())
    return {key: float(np.median(t)) for key, t in times.items()}


def channel_arrays(spec, grid: Grid) -> dict[str, np.ndarray]:
    """One array for every channel `spec` bakes on `grid` (by name, [x, y, z] or [x, y, z, 3]),
    to bake into again and again: a fresh array's page faults are not the kernel's."""
    return {name: np.empty(grid.dims + ((3,) if comps == 3 else ()), np.float32)
            for name, comps in field_channels(spec)}


def texture_octaves(spec) -> float:
    """The octaves of a texture's noise sum (1 for the textures of one noise term)."""
    return spec.noise.octaves if spec.texture.uses_sum else 1


def run_textures(names, sizes=(128, 256), repeats: int = 3, runtime: Runtime | None = None,
                 progress=None) -> list[BenchResult]:
    """Every texture (registry defaults) on the box [-1, 1]^3, every channel (scalar, colour,
    pattern and any vector field) into arrays reused by every repeat."""
    from voxbake.fields.textures import TextureSpec

    runtime = runtime or get_runtime()
    results = []
    for size in sizes:
        grid = Grid.from_bounds((-1, -1, -1), (1, 1, 1), resolution=size)
        for name in names:
            spec = TextureSpec.create(name)
            arrays = channel_arrays(spec, grid)
            bake_block(spec, grid, runtime=runtime, out=arrays)
            runs = [bake_block(spec, grid, runtime=runtime, out=arrays) for _ in range(repeats)]
            values = arrays["density"]
            results.append(BenchResult(f"texture {name}", "voxbake", size, texture_octaves(spec), grid.voxel_count,
                                       min(r.kernel_seconds for r in runs), min(r.total_seconds for r in runs),
                                       float(values.min()), float(values.max())))
            if progress:
                progress(results[-1])
    return results


def compare_textures(names, sizes=(128,), rounds: int = 7, runtime: Runtime | None = None,
                     progress=None) -> list[dict]:
    """Each texture beside a Perlin fBm of its octave count (one octave: the plain noise), as
    the speed work's goal 2 measures them: the texture with its registry defaults on the box
    [-1, 1]^3, every channel; Perlin at BENCH_FREQUENCY cells across the unit box, as the noise
    table; every array reused. One round bakes every case once (the order reversed every other
    round); rates are the medians of the rounds' kernel times, in samples per second, and
    `share` the texture's rate over its Perlin's. A row per texture and size, in the order
    given."""
    from voxbake.fields.textures import TextureSpec

    runtime = runtime or get_runtime()
    rows = []
    for size in sizes:
        box = Grid.from_bounds((-1, -1, -1), (1, 1, 1), resolution=size)
        unit = Grid.from_bounds((0, 0, 0), (1, 1, 1), resolution=size)
        textures = {name: TextureSpec.create(name) for name in names}
        perlins = {o: NoiseSpec(fractal="none" if o == 1 else "fbm", octaves=o, frequency=BENCH_FREQUENCY)
                   for o in sorted({texture_octaves(t) for t in textures.values()})}
        cases = [(("perlin", o), s, unit) for o, s in perlins.items()] + \
                [(("texture", n), s, box) for n, s in textures.items()]
        arrays = {key: channel_arrays(spec, grid) for key, spec, grid in cases}
        timed = {key: (lambda spec=spec, grid=grid, out=arrays[key]:
                       bake_block(spec, grid, runtime=runtime, out=out).kernel_seconds)
                 for key, spec, grid in cases}
        rate = {key: box.voxel_count / t for key, t in interleaved_medians(timed, rounds).items()}
        for name, spec in textures.items():
            density = arrays[("texture", name)]["density"]
            octaves = texture_octaves(spec)
            rows.append({"texture": name, "size": size, "octaves": octaves, "rounds": rounds,
                         "channels": list(arrays[("texture", name)]),
                         "floats_per_voxel": sum(a.size for a in arrays[("texture", name)].values()) // box.voxel_count,
                         "texture_samples_per_s": rate[("texture", name)],
                         "perlin_samples_per_s": rate[("perlin", octaves)],
                         "share": rate[("texture", name)] / rate[("perlin", octaves)],
                         "min": float(density.min()), "max": float(density.max()), "load": load_average()})
            if progress:
                progress(rows[-1])
    return rows


def compare_noises(noises=BASES, octaves=(1, 8), sizes=(128,), rounds: int = 7, warp: float = 0.5,
                   runtime: Runtime | None = None, progress=None) -> list[dict]:
    """Each basis beside Perlin noise at the same octave count (one octave: the plain noise,
    more: fBm), and each with its analytic gradient and domain-warped by `warp`, as the speed
    work's goal 2 measures them: the noise table's grid (the unit box, BENCH_FREQUENCY cells
    across), one value array and one gradient array per size, reused. One round bakes every
    case once (the order reversed every other round); rates are the medians of the rounds'
    kernel times, in samples per second. A row per basis, octave count and size: `share` the
    basis's rate over Perlin's, `gradient_share` its gradient bake's over its value bake's,
    `warped_share` its warped bake's over its unwarped one's."""
    runtime = runtime or get_runtime()
    rows = []
    for size in sizes:
        grid = Grid.from_bounds((0, 0, 0), (1, 1, 1), resolution=size)
        out = np.empty(grid.dims, np.float32)
        out_gradient = np.empty(grid.dims + (3,), np.float32)
        for o in octaves:
            plain = {n: NoiseSpec(noise=n, fractal="none" if o == 1 else "fbm", octaves=o, frequency=BENCH_FREQUENCY)
                     for n in dict.fromkeys(("perlin", *noises))}
            cases = [((n, "value"), s, False) for n, s in plain.items()] + \
                    [((n, "gradient"), s, True) for n, s in plain.items() if n in noises] + \
                    [((n, "warped"), s.replace(warp_amplitude=warp), False) for n, s in plain.items() if n in noises]

            def bake(spec, gradient):
                extra = {"out_gradient": out_gradient} if gradient else {}
                return bake_dense(spec, grid, runtime=runtime, gradient=gradient, out=out, **extra).kernel_seconds

            timed = {key: (lambda spec=spec, gradient=gradient: bake(spec, gradient)) for key, spec, gradient in cases}
            rate = {key: grid.voxel_count / t for key, t in interleaved_medians(timed, rounds).items()}
            for n in dict.fromkeys(noises):
                value = rate[(n, "value")]
                rows.append({"noise": n, "size": size, "octaves": o, "rounds": rounds, "warp": warp,
                             "samples_per_s": value, "perlin_samples_per_s": rate[("perlin", "value")],
                             "gradient_samples_per_s": rate[(n, "gradient")],
                             "warped_samples_per_s": rate[(n, "warped")],
                             "share": value / rate[("perlin", "value")],
                             "gradient_share": rate[(n, "gradient")] / value,
                             "warped_share": rate[(n, "warped")] / value, "load": load_average()})
                if progress:
                    progress(rows[-1])
    return rows


# --- side by side with the peers, interleaved ------------------------------------------------

def cpu_model() -> str:
    """The CPU's model name (Linux /proc/cpuinfo; the platform's processor string elsewhere)."""
    import platform

    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def load_average() -> str:
    import os

    return "load %.2f %.2f %.2f" % os.getloadavg()


def compare_peers(sizes=(128, 256), octaves=(1, 8), rounds: int = 7, runtime: Runtime | None = None,
                  progress=None) -> list[dict]:
    """Perlin noise (fBm for octaves > 1) at BENCH_FREQUENCY cells across the grid, voxbake
    beside pyfastnoisesimd (all threads) in this process, round by round: each round times
    voxbake into a fresh array (allocated, filled, dropped), voxbake into a reused array, and
    pyfastnoisesimd's genAsGrid (a fresh array; it has no output argument). Rates are medians
    of the rounds in M samples/s; ratios compare voxbake with the peer fresh to fresh and
    reused voxbake to the peer. Raises ParameterError when pyfastnoisesimd is not installed."""
    import os

    try:
        import pyfastnoisesimd as fns
    except ImportError:
        raise ParameterError("--peers needs pyfastnoisesimd: pip install -e '.[bench]' "
                             "(docs/performance.md)") from None
    runtime = runtime or get_runtime()
    workers = os.cpu_count() or 1
    rows = []
    for size in sizes:
        grid = Grid.from_bounds((0, 0, 0), (1, 1, 1), resolution=size)
        out = np.empty(grid.dims, np.float32)
        for o in octaves:
            spec = NoiseSpec(noise="perlin", fractal="none" if o == 1 else "fbm", octaves=o,
                             frequency=BENCH_FREQUENCY)
            gen = fns.Noise(numWorkers=workers)
            gen.frequency = BENCH_FREQUENCY / size  # its coordinates are voxel indices
            gen.noiseType = fns.NoiseType.Perlin if o == 1 else fns.NoiseType.PerlinFractal
            gen.fractal.fractalType = fns.FractalType.FBM
            gen.fractal.octaves = int(o)
            gen.fractal.lacunarity = 2.0
            gen.fractal.gain = 0.5  # voxbake's octave gain at beta 3: 2^-1

            def fresh():
                start = time.perf_counter()
                b = bake_dense(spec, grid, runtime=runtime)
                del b
                return time.perf_counter() - start

            def reused():
                start = time.perf_counter()
                bake_dense(spec, grid, runtime=runtime, out=out)
                return time.perf_counter() - start

            def peer():
                start = time.perf_counter()
                a = gen.genAsGrid([size] * 3)
                del a
                return time.perf_counter() - start

            cases = {"voxbake fresh": fresh, "voxbake reused": reused, f"pyfastnoisesimd ({workers} threads)": peer}
            rates = {name: grid.voxel_count / t / 1e6 for name, t in interleaved_medians(cases, rounds).items()}
            peer_name = list(cases)[2]
            row = {"size": size, "octaves": o, "rounds": rounds, "rates": rates,
                   "fresh_ratio": rates["voxbake fresh"] / rates[peer_name],
                   "reused_ratio": rates["voxbake reused"] / rates[peer_name], "load": load_average()}
            rows.append(row)
            if progress:
                progress(row)
    return rows


# What each read knob is timed on (tune): the shared-cell reads matter most at one octave of
# cells wider than a voxel and the pair reads at Perlin 1985's finer octaves, so each is
# timed on its own cases and kept where their speed-ups' geometric mean is above 1. The
# shared reads' two cases are one program (the sum's octaves are a run-time parameter).
KNOB_CASES = {
    "share_cells": (NoiseSpec(fractal="fbm", octaves=1, frequency=BENCH_FREQUENCY),
                    NoiseSpec(fractal="fbm", octaves=6, frequency=BENCH_FREQUENCY)),
    "classic_pairs": (NoiseSpec(noise="perlin_classic", fractal="fbm", octaves=6, frequency=BENCH_FREQUENCY),),
}


def read_rules(runtime: Runtime) -> dict:
    """The read rules of `runtime`'s device at its row width, as its kernels take them with no
    tuned choice (vb_read_rules in vb_bake.cl): {"share_cells": bool, "classic_pairs": bool,
    "pairs_possible": bool}."""
    import pyopencl as cl

    from voxbake.opencl import tuning
    from voxbake.opencl.kernels import field_kernels

    with tuning.trial(**{k: None for k in tuning.KNOBS}):
        kernel = field_kernels(KNOB_CASES["share_cells"][0], runtime).program.kernel("vb_read_rules")  # tune's own
    flags = np.zeros(3, np.int32)
    buf = cl.Buffer(runtime.context, cl.mem_flags.WRITE_ONLY, flags.nbytes)
    kernel(runtime.queue, (1,), (1,), buf)
    cl.enqueue_copy(runtime.queue, flags, buf)
    return {"share_cells": bool(flags[0]), "classic_pairs": bool(flags[1]), "pairs_possible": bool(flags[2])}


def _tune_knob(runtime: Runtime, knob: str, settings: dict, rule: bool, grid: Grid, out: dict,
               rounds: int) -> dict:
    """Rates (M samples/s) of KNOB_CASES[knob] with the knob off and on (`settings`: the other
    knobs as tune has chosen them), each case's two settings interleaved; the rule's setting is
    built as the rule (no option), so it is the program bakes used before."""
    from voxbake.opencl import tuning

    def once(spec, setting: bool) -> float:
        with tuning.trial(**{**settings, knob: None if setting == rule else setting}):
            return bake_block(spec, grid, runtime=runtime, out=out).kernel_seconds

    rates = {}
    for spec in KNOB_CASES[knob]:
        timed = {v: (lambda v=v, spec=spec: once(spec, v)) for v in (False, True)}
        medians = interleaved_medians(timed, rounds)
        case = spec.noise + ("" if spec.fractal == "none" else f" {spec.fractal} {spec.octaves:g}")
        rates[case] = {str(v).lower(): grid.voxel_count / t / 1e6 for v, t in medians.items()}
    return rates


def tune(runtime: Runtime | None = None, size: int = 128, rounds: int = 7) -> dict:
    """Measure the row kernels' read knobs and work-group size on `runtime`'s device and store
    the choices (voxbake.opencl.tuning). First each read knob (tuning.KNOBS) is built both ways
    and timed on its cases (KNOB_CASES) at the device's row width, kept on where that is faster
    (the geometric mean of the cases' speed-ups above 1); the record holds a choice only where
    it differs from the kernels' rule (read_rules), so the programs built before stay valid
    where the rule wins, and none for the pair reads where this width cannot take them. Then,
    with those reads, a 6-octave Perlin fBm on about
    `size`^3 voxels into a reused array (its rows, or its runs of rows where the device takes
    them), device time, every group candidate once per round, rounds interleaved (order
    reversed every other round); the choice is the smallest group whose median rate is within
    3% of the best. The grid's columns hold twice the largest candidate's rows and its planes
    twice its runs, so that every candidate runs groups of its own size (row_launch gives a
    block of fewer rows a column than a group another shape; run_launch groups runs along y).
    Returns the stored record (rates in M samples/s, the grid, the load during the
    measurement)."""
    import os

    from voxbake.opencl import tuning

    if isinstance(size, bool) or not isinstance(size, (int, np.integer)) or not 16 <= size <= 1024:
        raise ParameterError(f"size = {size!r} must be an integer in 16..1024 (voxels a side of the grid measured)")
    if isinstance(rounds, bool) or not isinstance(rounds, (int, np.integer)) or not 1 <= rounds <= 1000:
        raise ParameterError(f"rounds = {rounds!r} must be an integer in 1..1000")
    runtime = runtime or get_runtime()
    tuning.check_store(runtime)  # an unwritable cache fails now, not after the measurement
    ny = 2 * max(tuning.CANDIDATES)
    nz = ny * tuning.row_width(runtime)
    nx = max(1, round(size ** 3 / (ny * nz)))
    voxel = 1.0 / 128  # a power of two: the bounds give exactly these dims
    grid = Grid.from_bounds((0, 0, 0), (nx * voxel, ny * voxel, nz * voxel), voxel_size=voxel)
    spec = NoiseSpec(fractal="fbm", octaves=6, frequency=BENCH_FREQUENCY)
    out = {"density": np.empty(grid.dims, np.float32)}
    load_before = os.getloadavg()

    rules = read_rules(runtime)
    settings = {k: None for k in tuning.KNOBS}  # None: the rule (a record's earlier choice set aside)
    knob_rates = {}
    for knob in tuning.KNOBS:
        if knob == "classic_pairs" and not rules["pairs_possible"]:
            knob_rates[knob] = {}  # both builds would be the same code
            continue
        knob_rates[knob] = _tune_knob(runtime, knob, settings, rules[knob], grid, out, rounds)
        gains = [r["true"] / r["false"] for r in knob_rates[knob].values()]
        best = bool(np.exp(np.mean(np.log(gains))) > 1.0)
        settings[knob] = None if best == rules[knob] else best
    chosen = {k: v for k, v in settings.items() if v is not None}

    def once(group: int) -> float:
        with tuning.trial(**settings):
            return bake_block(spec, grid, runtime=runtime, out=out, row_group=group).kernel_seconds

    timed = {g: (lambda g=g: once(g)) for g in tuning.CANDIDATES}  # each shape compiled at its first run
    rates = {g: grid.voxel_count / t / 1e6 for g, t in interleaved_medians(timed, rounds).items()}
    best = max(rates.values())
    record = {"device": runtime.label, "driver": runtime.device.driver_version, "cpu": cpu_model(),
              "row_width": tuning.row_width(runtime), "grid": list(grid.dims), "rounds": rounds,
              **chosen, "rules": rules, "knob_rates": knob_rates,
              "rates": {str(g): r for g, r in rates.items()},
              "row_group": min(g for g, r in rates.items() if r >= 0.97 * best),
              "load_before": "%.2f %.2f %.2f" % load_before, "load_after": "%.2f %.2f %.2f" % os.getloadavg(),
              "measured": time.strftime("%Y-%m-%d %H:%M:%S")}
    tuning.store(runtime, record)
    return record


# --- from job to file: bake, tree build, write -------------------------------------------------

def end_to_end(size: int = 512, octaves: float = 6, settings=("blosc", "half"), runtime: Runtime | None = None,
               folder=None) -> list[dict]:
    """A dense `size`^3 Perlin fBm of `octaves` octaves to .vdb, stage by stage: the bake (into
    a fresh array, as a job does; its kernel time beside it), the tree build (copyFromArray)
    and OpenVDB's write (with the file read back before it is renamed, as every write is),
    once per writer setting: "blosc" is OpenVDB's default compressed float32 file, "half" the
    same with 16-bit floats. Seconds, file bytes and rates in M samples/s."""
    import os
    import tempfile
    from pathlib import Path

    from voxbake.files.vdb import VolumeGrid, _tree, write_vdb

    runtime = runtime or get_runtime()
    grid = Grid.from_bounds((0, 0, 0), (1, 1, 1), resolution=size)
    spec = NoiseSpec(noise="perlin", fractal="fbm", octaves=octaves, frequency=BENCH_FREQUENCY)
    bake_block(spec, Grid.from_bounds((0, 0, 0), (1, 1, 1), resolution=16), runtime=runtime)  # build
    rows = []
    with tempfile.TemporaryDirectory(prefix="voxbake-bench-", dir=folder) as tmp:
        for setting in settings:
            start = time.perf_counter()
            baked = bake_block(spec, grid, runtime=runtime)
            bake = time.perf_counter() - start
            values = baked.channels["density"]
            start = time.perf_counter()
            tree = _tree(VolumeGrid("density", values, grid))
            build = time.perf_counter() - start
            path = Path(tmp) / f"e2e_{setting}.vdb"
            start = time.perf_counter()
            write_vdb(path, [VolumeGrid("density", None, grid, tree=tree)], half=setting == "half")
            write = time.perf_counter() - start
            n = grid.voxel_count
            rows.append({"size": size, "octaves": octaves, "setting": setting, "bake_seconds": bake,
                         "kernel_seconds": baked.kernel_seconds, "tree_seconds": build, "write_seconds": write,
                         "total_seconds": bake + build + write, "file_bytes": os.path.getsize(path),
                         "kernel_rate": n / baked.kernel_seconds / 1e6, "end_to_end_rate": n / (bake + build + write) / 1e6,
                         "load": load_average()})
            del baked, values, tree
            path.unlink()
    return rows


def frame_sequence(size: int = 256, frames: int = 6, octaves: float = 6, runtime: Runtime | None = None,
                   folder=None) -> dict:
    """A job of `frames` frames of a dense animated fBm to .vdb, run as jobs run (each frame
    written while the next one bakes), beside one frame's bake and write timed one after the
    other: the job's total against frames x (bake + write) (no overlap) and frames x
    max(bake, write) (a frame's write wholly hidden behind the next bake)."""
    import tempfile
    from pathlib import Path

    from voxbake.job.model import make_job
    from voxbake.job.run import bake_frame, plan, run, write_frame

    runtime = runtime or get_runtime()
    grid = Grid.from_bounds((0, 0, 0), (1, 1, 1), resolution=size)
    spec = NoiseSpec(noise="perlin", fractal="fbm", octaves=octaves, frequency=BENCH_FREQUENCY)
    with tempfile.TemporaryDirectory(prefix="voxbake-bench-", dir=folder) as tmp:
        job = make_job(spec, [Path(tmp) / "f_####.vdb"], grid=grid, frames=f"1-{frames}")
        p = plan(job, runtime)
        bake_frame(p, 1, 0.0)  # the build and first launch, not timed
        start = time.perf_counter()
        baked = bake_frame(p, 1, 0.0)
        bake = time.perf_counter() - start
        start = time.perf_counter()
        write_frame(p, baked)
        write = time.perf_counter() - start
        del baked
        result = run(job, runtime=runtime)
    serial, overlapped = frames * (bake + write), frames * max(bake, write)
    return {"size": size, "frames": frames, "octaves": octaves, "total_seconds": result.total_seconds,
            "frame_bake_seconds": bake, "frame_write_seconds": write,
            "job_bake_seconds": [f.bake_seconds for f in result.frames],
            "job_write_seconds": [f.write_seconds for f in result.frames],
            "job_compute_units": [f.compute_units for f in result.frames],
            "device_compute_units": runtime.compute_units,
            "serial_seconds": serial, "overlapped_seconds": overlapped,
            "total_over_overlapped": result.total_seconds / overlapped,
            "total_over_serial": result.total_seconds / serial, "load": load_average()}


# --- sparse versus dense: a narrow band around a torus ------------------------------------

TORUS_BOUNDS = ((-1.5, -1.5, -0.5), (1.5, 1.5, 0.5))
BAND_VOXELS = 3.0


def sparse_case(size: int, mode: str, folder, device: str | None = None) -> dict:
    """One case of the sparse benchmark in this process: bake fBm on the torus box at `size`
    voxels across, as a narrow band of BAND_VOXELS around the torus ("sparse"), or the whole
    box ("dense", in one launch; "streamed", in slabs), and write it as .vdb in `folder`, on
    `device` (as `--device` names it)."""
    import os
    import resource
    from pathlib import Path

    from voxbake.job.model import make_job
    from voxbake.job.run import run

    grid = Grid.from_bounds(*TORUS_BOUNDS, resolution=size)
    spec = NoiseSpec(fractal="fbm", octaves=4, frequency=4.0)
    path = Path(folder) / f"torus_{mode}_{size}.vdb"
    job = make_job(spec, [path], grid=grid, streamed=mode == "streamed", device=device,
                   **({"mask": "band", "mesh": "torus", "band": BAND_VOXELS * grid.voxel_size} if mode == "sparse" else {}))
    start = time.perf_counter()
    result = run(job).frames[0]
    total = time.perf_counter() - start
    return {"size": size, "mode": mode, "dims": list(grid.dims), "active_voxels": result.active_voxels,
            "kernel_seconds": result.kernel_seconds, "bake_seconds": result.bake_seconds,
            "write_seconds": result.write_seconds, "total_seconds": total,
            "file_bytes": os.path.getsize(path),
            "peak_rss_bytes": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024}


def band_share(size: int, rounds: int = 7, runtime: Runtime | None = None) -> dict:
    """Goal 3 of the speed work on the sparse benchmark's torus box at `size` voxels across, in
    one process: the narrow band's brick batches (the bricks a band job plans, BAND_VOXELS
    wide) and the dense box's bake, interleaved rounds, medians of their kernel times; no tree
    is built beside them (in a job the trees grow on the same cores while the next batch
    bakes). `share` is the band's rate per active voxel over the box's rate; `mask_seconds` the
    brick mask's build (bricks_near_surface, the median of `rounds`), against the band's
    kernels (`band_kernel_seconds`)."""
    from voxbake.bake.bricks import bricks_near_surface
    from voxbake.bake.sparse import brick_batches
    from voxbake.domain.mesh import torus

    runtime = runtime or get_runtime()
    grid = Grid.from_bounds(*TORUS_BOUNDS, resolution=size)
    spec = NoiseSpec(fractal="fbm", octaves=4, frequency=4.0)
    mesh, band = torus(), BAND_VOXELS * grid.voxel_size  # what load_mesh("torus") and band_width give
    masks = []

    def mask() -> float:
        start = time.perf_counter()
        masks.append(bricks_near_surface(mesh, grid, band))
        return time.perf_counter() - start

    mask_seconds = interleaved_medians({"mask": mask}, rounds)["mask"]
    bricks = masks[-1]
    out = {"density": np.empty(grid.dims, np.float32)}
    timed = {"band": lambda: sum(seconds for _, _, seconds in brick_batches(spec, bricks, runtime=runtime)),
             "dense": lambda: bake_block(spec, grid, runtime=runtime, out=out).kernel_seconds}
    t = interleaved_medians(timed, rounds)
    band_rate, dense_rate = bricks.voxel_count / t["band"], grid.voxel_count / t["dense"]
    return {"size": size, "dims": list(grid.dims), "bricks": bricks.count, "active_voxels": bricks.voxel_count,
            "rounds": rounds, "band_kernel_seconds": t["band"], "dense_kernel_seconds": t["dense"],
            "band_samples_per_s": band_rate, "dense_samples_per_s": dense_rate, "share": band_rate / dense_rate,
            "mask_seconds": mask_seconds, "load": load_average()}


def sparse_command(size: int, mode: str, folder, device: str | None = None) -> list[str]:
    """The subprocess that runs one sparse case, with the device passed on."""
    import sys

    code = ("import json; from voxbake.bench import sparse_case_row; "
            f"print(json.dumps(sparse_case_row({size}, {mode!r}, {str(folder)!r}, {device!r})))")
    return [sys.executable, "-c", code]


def sparse_case_row(size: int, mode: str, folder, device: str | None = None) -> dict:
    """sparse_case's row, or for a case voxbake refuses or cannot finish (too big for memory, a
    full disk) the row with its `error`: the message, one line."""
    from voxbake.errors import VoxbakeError

    try:
        return sparse_case(size, mode, folder, device)
    except VoxbakeError as err:
        return {"size": size, "mode": mode, "error": " ".join(str(err).split())}
    except MemoryError:
        return {"size": size, "mode": mode, "error": "out of memory"}


def run_sparse(sizes=(256, 512, 1024), modes=("sparse", "streamed", "dense"), progress=None,
               device: str | None = None) -> list[dict]:
    """Each case in a fresh process, so that its peak memory is its own."""
    import json
    import subprocess
    import tempfile

    results = []
    with tempfile.TemporaryDirectory(prefix="voxbake-bench-") as folder:
        for size in sizes:
            for mode in modes:
                proc = subprocess.run(sparse_command(size, mode, folder, device), capture_output=True, text=True)
                if proc.returncode != 0:  # a crash: the last line it printed, and how it ended
                    last = (proc.stderr.strip().splitlines() or [f"exit status {proc.returncode}"])[-1]
                    row = {"size": size, "mode": mode, "error": f"the case's process failed: {last}"}
                else:
                    row = json.loads(proc.stdout.strip().splitlines()[-1])
                results.append(row)
                if progress:
                    progress(row)
    return results
