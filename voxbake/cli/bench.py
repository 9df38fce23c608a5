"""voxbake bench: samples/s of every noise and fractal, optionally beside the peer libraries."""

from __future__ import annotations

import json
import math

from voxbake import bench
from voxbake.errors import ParameterError, VoxbakeError
from voxbake.fields.registry import BASES, FLOAT32_TINY, FRACTALS
from voxbake.fields.textures import TEXTURES
from voxbake.opencl.runtime import get_runtime

EXAMPLE = """examples:
  voxbake bench                          # every noise, fractal and texture at 128^3 and 256^3
  voxbake bench --sizes 256 --noise perlin --fractal ridged_multifractal --peers
  voxbake bench --peers --sizes 128 256 --rounds 9    # beside pyfastnoisesimd (pip install -e '.[bench]')
  voxbake bench --end-to-end --sizes 512             # 6-octave fBm to .vdb: bake, tree build, write; frames
  voxbake bench --sizes 128 --noise perlin --warp 0.5 --gradient --texture   # warped and gradient twins
  voxbake bench --tune                               # measure this device's reads and launch shape once, keep them
  voxbake bench --texture-share --texture wood stucco  # each texture's share of a Perlin fBm of its octaves
  voxbake bench --noise-share --sizes 128 256        # each basis's share of Perlin's rate, its gradient's, its warp's
  voxbake bench --json > bench.json"""


def add_parser(sub) -> None:
    p = sub.add_parser("bench", help="measure samples/s of the noises, fractals and textures", epilog=EXAMPLE,
                       description=bench.__doc__.strip().splitlines()[0])
    p.add_argument("--sizes", nargs="+", type=int, metavar="N",
                   help="grid sizes (N^3; default 128 256, or the benchmark's own)")
    p.add_argument("--octaves", nargs="+", type=float, metavar="K",
                   help="octave counts (1: the plain noise; more: fBm; default 1 8; --end-to-end takes one, "
                        "default 6; --peers whole numbers)")
    p.add_argument("--noise", nargs="+", choices=list(BASES), help="bases to measure (default all)")
    p.add_argument("--fractal", nargs="*", choices=[f for f in FRACTALS if f not in ("none", "fbm")],
                   help="other fractal sums over Perlin noise at the largest octave count (default all)")
    p.add_argument("--texture", nargs="*", choices=list(TEXTURES),
                   help="textures to measure (default all; give the option alone for none)")
    p.add_argument("--warp", type=float, metavar="A",
                   help="also measure each noise case domain-warped by amplitude A (beside its unwarped twin; "
                        "--noise-share: default 0.5)")
    p.add_argument("--gradient", action="store_true",
                   help="also measure each noise case baked with its analytic gradient")
    p.add_argument("--repeats", type=int, help="timed repeats per case (best reported; default 3)")
    p.add_argument("--peers", action="store_true",
                   help="instead: Perlin and its fBm beside pyfastnoisesimd (all threads) in this process, "
                        "interleaved rounds, medians (needs the bench extra: pip install -e '.[bench]')")
    p.add_argument("--texture-share", action="store_true",
                   help="instead: each texture (--texture; default all) beside a Perlin fBm of its octave "
                        "count, every channel, interleaved rounds, medians: the texture's share of Perlin's "
                        "rate; --sizes default 128")
    p.add_argument("--noise-share", action="store_true",
                   help="instead: each basis (--noise; default all) beside Perlin noise at equal octaves "
                        "(--octaves), with its gradient and warped by --warp (default 0.5), interleaved "
                        "rounds, medians: its share of Perlin's rate, its gradient's of its value's, its "
                        "warp's of its unwarped rate; --sizes default 128")
    p.add_argument("--rounds", type=int,
                   help="interleaved rounds of --peers, --texture-share and --noise-share (median reported; "
                        "default 7)")
    p.add_argument("--end-to-end", action="store_true",
                   help="instead: a dense 6-octave fBm to .vdb stage by stage (bake, tree build, write; "
                        "float32 and half), and a frame sequence against frames x max(bake, write); "
                        "--sizes default 512")
    p.add_argument("--write", action="store_true",
                   help="also time writing each bake as .vdb (end to end with the file write)")
    p.add_argument("--sparse", action="store_true",
                   help="instead: a narrow band around a torus, sparse vs streamed vs dense bakes "
                        "(time, active voxels, file size, peak memory); --sizes default 256 512 1024")
    p.add_argument("--tune", action="store_true",
                   help="instead: measure the row kernels' reads (shared cells, Perlin 1985's pairs) and "
                        "work-group size on the device and keep the choices for later bakes on it (per device "
                        "and driver, beside the program cache)")
    p.add_argument("--json", action="store_true", help="print results as JSON")
    p.set_defaults(run=run)


def _num(value: float, width: int, decimals: int) -> str:
    """`value` in `width` columns with `decimals` decimals, or in 2 significant digits where
    those decimals would show a value that is not 0 as 0 (a 1^3 grid's 0.0 M samples/s)."""
    if value != 0 and abs(value) < 0.5 * 10.0 ** -decimals:
        return f"{value:{width}.2g}"
    return f"{value:{width}.{decimals}f}"


def _row(r: bench.BenchResult) -> str:
    kernel = "-" if r.kernel_rate is None else _num(r.kernel_rate / 1e6, 9, 1)
    written = "" if r.write_seconds is None else \
        f"  +write {_num(r.write_seconds, 0, 3)}s = {_num(r.samples / (r.total_seconds + r.write_seconds) / 1e6, 0, 1)}"
    return (f"{r.name:32} {r.library:28} {r.size:4}^3 {r.octaves:4g} {kernel:>9} "
            f"{_num(r.total_rate / 1e6, 9, 1)}  [{r.min:+.3f}, {r.max:+.3f}]{written}")


def _sparse_row(r: dict) -> str:
    if "error" in r:
        return f"{r['size']:5}  {r['mode']:9} failed: {r['error']}"
    return (f"{r['size']:5}  {r['mode']:9} {r['active_voxels']:>13,} {_num(r['total_seconds'], 8, 2)} "
            f"{_num(r['kernel_seconds'], 8, 3)} {_num(r['file_bytes'] / 2**20, 9, 1)} {r['peak_rss_bytes'] / 2**20:9.0f}")


def run_sparse(args) -> int:
    sizes = tuple(args.sizes)
    runtime = get_runtime(args.device)  # a bad --device fails here, once, not in every subprocess
    if min(sizes) < 16:
        args.usage_error(f"--sizes {min(sizes)}: the sparse benchmark needs at least 16 voxels across")
    show = None if args.json or args.quiet else (lambda r: print(_sparse_row(r), flush=True))
    if show:
        print(f"narrow band of {bench.BAND_VOXELS:g} voxels around a torus, fBm 4 octaves; "
              f"device {runtime.label}")
        print(f"{'size':>5}  {'mode':9} {'active voxels':>13} {'total s':>8} {'kernel s':>8} "
              f"{'file MiB':>9} {'peak MiB':>9}")
    results = bench.run_sparse(sizes, progress=show, device=args.device)
    failed = [r for r in results if "error" in r]
    shares = []
    for size in sizes:  # in this process, after the cases: goal 3's measure, interleaved
        if any(r["size"] == size for r in failed):  # what failed in a case's process fails here too
            continue
        shares.append(bench.band_share(size, runtime=runtime))
        band_job = next((r for r in results if r["size"] == size and r["mode"] == "sparse"), {})
        shares[-1]["band_bake_seconds"] = band_job.get("bake_seconds")
        if show:
            print(_band_share_row(shares[-1]), flush=True)
    if args.json:
        print(json.dumps({"cases": results, "band_shares": shares}, indent=2))
    elif args.quiet:
        for r in results:
            print(_sparse_row(r))
        for r in shares:
            print(_band_share_row(r))
    if failed:
        first = failed[0]
        raise VoxbakeError(f"{len(failed)} of {len(results)} cases failed; size {first['size']}, {first['mode']}: "
                         f"{first['error']}")
    return 0


def _band_share_row(r: dict) -> str:
    return (f"{r['size']:5}  band kernels {_num(r['band_samples_per_s'] / 1e6, 0, 1)} M active voxels/s = "
            f"{r['share']:.0%} of the dense box's {_num(r['dense_samples_per_s'] / 1e6, 0, 1)} M/s (kernels alone, no "
            f"trees; medians of {r['rounds']} interleaved rounds); the mask {_num(r['mask_seconds'], 0, 3)} s for "
            f"{r['bricks']:,} bricks against the band's kernels {_num(r['band_kernel_seconds'], 0, 3)} s"
            + ("" if r["band_bake_seconds"] is None else f" and its bake in the job {_num(r['band_bake_seconds'], 0, 3)} s")
            + f"  ({r['load']})")


def _header() -> str:
    return f"cpu: {bench.cpu_model()}; {bench.load_average()}"


def _interleaved(args, runtime, what: str, row, measure) -> int:
    """Print an interleaved comparison: its header and each row as `measure(progress)` makes
    it, or (--quiet) the rows alone, or (--json) all of them with the CPU and device."""
    show = None if args.json or args.quiet else (lambda r: print(row(r), flush=True))
    if show:
        print(_header())
        print(f"device: {runtime.label}; {what}, median of {args.rounds} interleaved rounds, M samples/s")
    rows = measure(show)
    if args.json:
        print(json.dumps({"cpu": bench.cpu_model(), "device": runtime.label, "results": rows}, indent=2))
    elif args.quiet:
        for r in rows:
            print(row(r))
    return 0


def run_peers(args, runtime) -> int:
    return _interleaved(args, runtime, f"Perlin at {bench.BENCH_FREQUENCY:g} cells across", _peer_row,
                        lambda show: bench.compare_peers(tuple(args.sizes), tuple(int(o) for o in args.octaves),
                                                         args.rounds, runtime, show))


def _peer_row(r: dict) -> str:
    rates = "  ".join(f"{name} {_num(rate, 7, 1)}" for name, rate in r["rates"].items())
    return (f"{r['size']:4}^3 {r['octaves']:2} oct  {rates}  ratio fresh {r['fresh_ratio']:.2f} "
            f"reused {r['reused_ratio']:.2f}  ({r['load']})")


def _beside(f: dict) -> str:
    fewer = sum(u is not None and u < f["device_compute_units"] for u in f["job_compute_units"])
    return f"{fewer} of {f['frames']} frames baked on a core fewer beside a write"


def run_end_to_end(args, runtime) -> int:
    sizes, octaves = tuple(args.sizes), args.octaves[-1]
    rows, frames = [], []
    if not (args.json or args.quiet):
        print(_header())
        print(f"device: {runtime.label}; dense Perlin fBm, {octaves:g} octaves, to .vdb")
        print(f"{'size':>5} {'file':6} {'bake s':>7} {'kernel s':>8} {'tree s':>7} {'write s':>8} {'MiB':>7} "
              f"{'kernel':>8} {'end to end':>10} (M samples/s)")
    for size in sizes:
        for r in bench.end_to_end(size, octaves, runtime=runtime):
            rows.append(r)
            if not (args.json or args.quiet):
                print(f"{r['size']:5} {r['setting']:6} {_num(r['bake_seconds'], 7, 3)} {_num(r['kernel_seconds'], 8, 3)} "
                      f"{_num(r['tree_seconds'], 7, 3)} {_num(r['write_seconds'], 8, 3)} "
                      f"{_num(r['file_bytes'] / 2**20, 7, 1)} {_num(r['kernel_rate'], 8, 1)} "
                      f"{_num(r['end_to_end_rate'], 10, 1)}  ({r['load']})", flush=True)
        f = bench.frame_sequence(min(size, 256), 6, octaves, runtime=runtime)
        frames.append(f)
        if not (args.json or args.quiet):
            print(f"{f['frames']} frames at {f['size']}^3: job {f['total_seconds']:.2f} s; one frame bakes in "
                  f"{f['frame_bake_seconds']:.3f} s and writes in {f['frame_write_seconds']:.3f} s: frames x "
                  f"(bake + write) {f['serial_seconds']:.2f} s, frames x max {f['overlapped_seconds']:.2f} s "
                  f"(job / max {f['total_over_overlapped']:.2f}; {_beside(f)})  ({f['load']})", flush=True)
    if args.json:
        print(json.dumps({"cpu": bench.cpu_model(), "device": runtime.label, "stages": rows, "frames": frames},
                         indent=2))
    return 0


def run_tune(args) -> int:
    from voxbake.opencl.tuning import KNOB_LABELS

    record = bench.tune(get_runtime(args.device))
    if args.json:
        print(json.dumps(record, indent=2))
    elif not args.quiet:
        for knob, cases in record["knob_rates"].items():
            label = KNOB_LABELS.get(knob, knob)
            if not cases:
                print(f"{record['device']}: {label} reads: not built at {record['row_width']} lanes; not measured")
                continue
            rates = "; ".join(f"{case} {r['false']:.0f} off, {r['true']:.0f} on" for case, r in cases.items())
            on = record.get(knob, record["rules"][knob])
            rule = "the kernels' rule" if knob not in record else "not the kernels' rule: programs are built again " \
                "with it at their first bake (voxbake devices --warm builds the default ones now)"
            print(f"{record['device']}: {label} reads, M samples/s: {rates}; {'on' if on else 'off'} ({rule})")
        rates = ", ".join(f"{g}: {r:.0f}" for g, r in record["rates"].items())
        print(f"{record['device']}: {record['row_width']} voxels per work-item; M samples/s by work-items "
              f"per group {rates}; chosen {record['row_group']} (load {record['load_before']})")
    return 0


def run_texture_share(args, runtime) -> int:
    sizes = tuple(args.sizes)
    textures = list(TEXTURES) if args.texture is None else args.texture
    if not textures:
        args.usage_error("--texture-share needs at least one texture (--texture NAME ...), or none for all")
    return _interleaved(args, runtime, "textures (every channel, registry defaults) beside Perlin at "
                        f"{bench.BENCH_FREQUENCY:g} cells across", _share_row,
                        lambda show: bench.compare_textures(textures, sizes, args.rounds, runtime, show))


def _check_warped_octaves(args, noises) -> None:
    """The warped twins at the most octaves against float32's lattice limit, before the first
    case is measured (32 octaves failed after the first octave count was)."""
    from voxbake.bake.dense import check_float_points
    from voxbake.domain.grid import Grid

    unit = Grid.from_bounds((0, 0, 0), (1, 1, 1), resolution=max(args.sizes))
    for noise in noises:
        try:
            check_float_points(bench.NoiseSpec(noise=noise, fractal="fbm", octaves=max(args.octaves),
                                               frequency=bench.BENCH_FREQUENCY, warp_amplitude=args.warp), unit)
        except ParameterError as err:
            args.usage_error(f"--octaves {max(args.octaves):g} with --warp {args.warp:g}: {err}")


def run_noise_share(args, runtime) -> int:
    noises = list(BASES) if args.noise is None else args.noise
    _check_warped_octaves(args, noises)
    return _interleaved(args, runtime, f"each basis beside Perlin at {bench.BENCH_FREQUENCY:g} cells across, "
                        f"its gradient and its warp by {args.warp:g}", _noise_share_row,
                        lambda show: bench.compare_noises(noises, tuple(args.octaves), tuple(args.sizes),
                                                          args.rounds, args.warp, runtime, show))


def _noise_share_row(r: dict) -> str:
    return (f"{r['size']:4}^3 {r['noise']:15} {r['octaves']:2g} oct {_num(r['samples_per_s'] / 1e6, 7, 1)}  "
            f"Perlin {_num(r['perlin_samples_per_s'] / 1e6, 7, 1)}  share {r['share']:6.1%}  gradient "
            f"{_num(r['gradient_samples_per_s'] / 1e6, 6, 1)} ({r['gradient_share']:5.1%})  warped "
            f"{_num(r['warped_samples_per_s'] / 1e6, 6, 1)} ({r['warped_share']:5.1%})  ({r['load']})")


def _share_row(r: dict) -> str:
    perlin = "Perlin" if r["octaves"] == 1 else f"Perlin fBm {r['octaves']:g}"
    return (f"{r['size']:4}^3 {r['texture']:13} {_num(r['texture_samples_per_s'] / 1e6, 7, 1)}  {perlin:14} "
            f"{_num(r['perlin_samples_per_s'] / 1e6, 7, 1)}  share {r['share']:6.1%}  "
            f"{r['floats_per_voxel']} floats a voxel  ({r['load']})")


# The options each benchmark takes (beside --device, --json, --quiet and --debug; None: the
# noise table), and its sizes where none are given: any other option given is refused.
APPLIES = {
    None: ("--sizes", "--octaves", "--noise", "--fractal", "--texture", "--warp", "--gradient", "--repeats",
           "--write"),
    "--peers": ("--sizes", "--octaves", "--rounds"),
    "--end-to-end": ("--sizes", "--octaves"),
    "--sparse": ("--sizes",),
    "--tune": (),
    "--texture-share": ("--sizes", "--texture", "--rounds"),
    "--noise-share": ("--sizes", "--octaves", "--noise", "--warp", "--rounds"),
}
DEFAULT_SIZES = {None: [128, 256], "--peers": [128, 256], "--end-to-end": [512], "--sparse": [256, 512, 1024],
                 "--texture-share": [128], "--noise-share": [128]}


# Floats a voxel that a benchmark's arrays hold at once, at most (--noise-share: a value and its
# gradient; --peers: voxbake's and the peer's arrays; --end-to-end: the array and its tree; the
# noise table and --texture-share count their cases' channels)
ARRAY_FLOATS = {"--peers": 3, "--end-to-end": 6, "--noise-share": 4}


def _texture_floats(name: str) -> int:
    """Floats a voxel of texture `name`'s channels."""
    from voxbake.fields.textures import TextureSpec

    return sum(c for _, c in bench.field_channels(TextureSpec.create(name)))


def _check_sizes(args, mode) -> None:
    """Every size before the first is measured: a grid the bake would refuse (past the
    resolution limit, a voxel too small for OpenVDB) is a usage error naming --sizes, and
    arrays past the host's memory are refused with the figures (they failed late, naming
    bake's options)."""
    from voxbake.domain.grid import Grid
    from voxbake.opencl.memory import check_host_fits

    textures = list(TEXTURES) if args.texture is None else args.texture
    box, smallest = ((0, 0, 0), (1, 1, 1)), 1
    if mode == "--sparse":  # its box; each case's process checks its own memory
        box, smallest, floats = bench.TORUS_BOUNDS, 16, None
    elif mode is None:  # one case at a time: a value (and its gradient), or a texture's channels
        floats = max([4 if args.gradient else 1] + [_texture_floats(t) for t in textures])
    elif mode == "--texture-share":  # every case's arrays at once, Perlin's too
        floats = sum(_texture_floats(t) for t in textures) + 2
    else:
        floats = ARRAY_FLOATS[mode]
    for size in args.sizes:
        if size < smallest:
            continue  # each benchmark's own minimum says so, below
        try:
            Grid.from_bounds(*box, resolution=size)
        except ParameterError as err:
            args.usage_error(f"--sizes {size}: {err}")
        if floats is not None:
            check_host_fits(size ** 3 * floats * 4,
                            f"--sizes {size}: the benchmark's arrays ({floats} float{'s' * (floats != 1)} a voxel)",
                            "give smaller --sizes")


def _given(args) -> list[str]:
    return [name for name, value in (
        ("--sizes", args.sizes), ("--octaves", args.octaves), ("--noise", args.noise), ("--fractal", args.fractal),
        ("--texture", args.texture), ("--warp", args.warp), ("--gradient", args.gradient or None),
        ("--repeats", args.repeats), ("--rounds", args.rounds), ("--write", args.write or None)) if value is not None]


def run(args) -> int:
    modes = [name for given, name in ((args.tune, "--tune"), (args.sparse, "--sparse"), (args.peers, "--peers"),
                                      (args.end_to_end, "--end-to-end"), (args.texture_share, "--texture-share"),
                                      (args.noise_share, "--noise-share"))
             if given]
    if len(modes) > 1:
        args.usage_error(f"{' and '.join(modes)}: --sparse, --peers, --end-to-end, --tune, --texture-share and "
                         "--noise-share are separate benchmarks: give one")
    mode = modes[0] if modes else None
    given = _given(args)
    for name in given:
        if name not in APPLIES[mode]:
            takers = [m or "the noise table" for m, names in APPLIES.items() if name in names]
            args.usage_error(f"{name} applies to {' and '.join(takers)}, not to {mode or 'the noise table'}")
    for name, values in (("--sizes", args.sizes), ("--octaves", args.octaves), ("--noise", args.noise),
                         ("--fractal", args.fractal), ("--texture", args.texture)):
        twice = [v for i, v in enumerate(values or []) if v in (values or [])[:i]]
        if twice:  # the noise table measured it twice, --texture-share once: neither is asked for
            args.usage_error(f"{name}: {twice[0]:g} is given twice" if isinstance(twice[0], (int, float))
                             else f"{name}: {twice[0]!r} is given twice")
    if mode == "--end-to-end" and args.octaves is not None and len(args.octaves) > 1:
        args.usage_error("--end-to-end bakes one octave count: give one --octaves value")
    if mode == "--peers" and args.octaves is not None and any(o != int(o) for o in args.octaves if math.isfinite(o)):
        args.usage_error("--peers: octave counts must be whole numbers (the peers sum whole octaves)")
    if args.warp is not None and args.warp != 0 and abs(args.warp) < FLOAT32_TINY:
        args.usage_error(f"--warp {args.warp:g} is below float32's smallest normal number ({FLOAT32_TINY:.3g}): "
                         "the device would warp by 0")
    args.sizes = args.sizes or DEFAULT_SIZES.get(mode, [])
    args.octaves = args.octaves or ([6] if mode == "--end-to-end" else [1, 8])
    args.repeats = 3 if args.repeats is None else args.repeats
    args.rounds = 7 if args.rounds is None else args.rounds
    args.warp = (0.5 if mode == "--noise-share" else 0.0) if args.warp is None else args.warp
    if args.tune:
        return run_tune(args)
    _check_sizes(args, mode)
    if args.sparse:
        return run_sparse(args)
    if args.rounds < 1:
        args.usage_error("--rounds must be >= 1")
    if args.texture_share:
        if any(s < 16 for s in args.sizes):
            args.usage_error("sizes must be >= 16")
        return run_texture_share(args, get_runtime(args.device))
    if args.noise_share:
        if any(s < 16 for s in args.sizes) or any(not 1 <= o <= 32 for o in args.octaves):  # NaN too
            args.usage_error("sizes must be >= 16, octaves in 1..32")
        if not 0.0 < args.warp <= 1e3:
            args.usage_error(f"--warp {args.warp:g}: the warp amplitude of the warped twins must be in (0, 1000]")
        return run_noise_share(args, get_runtime(args.device))
    if args.peers or args.end_to_end:
        if any(s < 16 for s in args.sizes) or any(not 1 <= o <= 32 for o in args.octaves):  # NaN too
            args.usage_error("sizes must be >= 16, octaves in 1..32")
        runtime = get_runtime(args.device)
        return run_peers(args, runtime) if args.peers else run_end_to_end(args, runtime)
    if args.repeats < 1 or any(s < 1 for s in args.sizes) or any(not 1 <= o <= 32 for o in args.octaves):
        args.usage_error("sizes and repeats must be >= 1, octaves in 1..32")
    if "--warp" in given and not 0.0 < args.warp <= 1e3:  # 0 would measure no warped twin
        args.usage_error(f"--warp {args.warp:g}: the warp amplitude of the warped twins must be in (0, 1000]")
    if args.warp > 0:
        _check_warped_octaves(args, list(BASES) if args.noise is None else args.noise)
    runtime = get_runtime(args.device)
    fractals = args.fractal if args.fractal is not None else None
    cases = bench.default_cases(tuple(args.octaves), args.noise, fractals, args.warp)
    if args.fractal == []:
        cases = [c for c in cases if c.fractal in ("none", "fbm")]
    show = None if args.json or args.quiet else (lambda r: print(_row(r), flush=True))
    if show:
        print(_header())
        print(f"device: {runtime.label} ({runtime.device.version}, driver {runtime.device.driver_version})")
        print(f"{'case':32} {'library':28} {'size':6} {'oct':>4} {'kernel':>9} {'total':>9}  "
              f"range   (M samples/s)")
    results = bench.run_voxbake(cases, tuple(args.sizes), args.repeats, runtime, show, write=args.write,
                                gradient=args.gradient)
    textures = list(TEXTURES) if args.texture is None else args.texture
    results += bench.run_textures(textures, tuple(args.sizes), args.repeats, runtime, show)
    if args.json:
        print(json.dumps({"device": runtime.label, "driver": runtime.device.driver_version,
                          "results": [r.to_dict() for r in results]}, indent=2))
    elif args.quiet:
        for r in results:
            print(_row(r))
    return 0
