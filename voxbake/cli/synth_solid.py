"""voxbake synth solid: a solid texture whose slices look like a photograph (Kopf et al. 2007)."""

from __future__ import annotations

import argparse
import json

from voxbake.cli.options import IMAGE_PATH, _integer, _number, add_top_level_again, path_text

EXAMPLE = """examples:
  voxbake synth solid stone.png --res 64 -o out/stone.vdb
  voxbake synth solid wood_side.png --x wood_end.png --res 128 --periodic --seed 3 -o out/wood.vdb -o out/wood.exr
  voxbake synth solid gravel.png --exemplar-size 96 --res 64 --levels 3 --iterations 4 --json -o out/gravel.vdb"""


def add_solid_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "solid", help="a solid texture whose x, y and z slices look like 2D exemplars", epilog=EXAMPLE,
        formatter_class=argparse.RawDescriptionHelpFormatter,  # one example a line
        description="Solid texture synthesis from 2D exemplars (Kopf et al., SIGGRAPH 2007): neighbourhood "
                    "search on the device, robust re-weighted optimisation (r = 0.8), histogram matching, "
                    "coarse to fine. Writes Cd (linear RGB) and density (luminance).")
    add_top_level_again(p)  # as the other synth methods do
    p.add_argument("exemplar", nargs="?", metavar="EXEMPLAR", type=IMAGE_PATH,
                   help="image for the slices of every axis not given by --x/--y/--z")
    for axis in "xyz":
        p.add_argument(f"--{axis}", metavar="IMG", dest=f"exemplar_{axis}", type=IMAGE_PATH,
                       help=f"image for the slices of normal {axis}")
    p.add_argument("--res", type=_integer, default=64, help="voxels along each axis (default 64)")
    p.add_argument("--levels", type=_integer, default=3, help="resolutions, coarse to fine (default 3)")
    p.add_argument("--iterations", type=_integer, default=3,
                   help="search + optimisation steps per level (default 3)")
    p.add_argument("--neighbourhood", type=_integer, default=7, help="odd window side in pixels (default 7)")
    p.add_argument("--periodic", action="store_true", help="a solid that tiles (windows wrap around the faces)")
    p.add_argument("--seed", type=_integer, default=0, help="seed of the random start (default 0)")
    p.add_argument("--search", choices=["coherent", "exact"], default="coherent",
                   help="coherent: k-coherence candidates (fast, default); exact: every exemplar window")
    p.add_argument("--coherence", type=_integer, default=None,
                   help="k candidates per neighbour in the coherent search (default 4)")
    p.add_argument("--pca-variance", type=_number, default=0.95,
                   help="variance of the exemplar windows the search basis keeps (default 0.95; 1: exact)")
    p.add_argument("--max-dims", type=_integer, default=32, help="at most this many PCA components (default 32)")
    p.add_argument("--histogram-strength", type=_number, default=1.0,
                   help="histogram re-weighting of Kopf et al. (default 1; 0: off)")
    p.add_argument("--histogram-transfer", type=_number, default=1.0,
                   help="blend of a histogram transfer after every update (default 1; 0: off)")
    p.add_argument("--exemplar-size", type=_integer, default=None, metavar="PIX",
                   help="resize the exemplars so that their longer side has PIX pixels")
    p.add_argument("--size", type=_number, default=1.0, help="edge of the cube (world units, default 1)")
    p.add_argument("--json", action="store_true", help="print energies per level and slice statistics as JSON")
    p.add_argument("-o", "--output", action="append", required=True, metavar="FILE",
                   type=path_text("a .vdb, .exr or .usda file"),
                   help=".vdb (Cd and density grids), .exr (R, G, B and Y z slices) or .usda/.usdc/.usd (a stage "
                        "referencing the .vdb); repeat for several")
    p.set_defaults(run=run, command_parser=p)  # a usage error points to synth solid's --help


def run(args) -> int:
    from voxbake.files.atomic import check_distinct, check_output_path
    from voxbake.progress import Progress
    from voxbake.opencl.runtime import get_runtime
    from voxbake.synth.exemplar import check_exemplar_size, read_exemplar, resize_exemplar
    from voxbake.synth.solid import SolidSettings, check_exemplars, synthesize_solid, write_solid

    from voxbake.files.usd import USD_SUFFIXES

    paths = [check_output_path(o, (".vdb", ".exr", *USD_SUFFIXES)) for o in args.output]
    check_distinct(paths, [args.exemplar] + [getattr(args, f"exemplar_{a}") for a in "xyz"])
    if any(p.suffix.lower() in USD_SUFFIXES for p in paths) and not any(p.suffix.lower() == ".vdb" for p in paths):
        args.usage_error("a USD stage references the solid's VDB file: add a .vdb output (-o stone.vdb)")
    given = [a for a in "xyz" if getattr(args, f"exemplar_{a}") is not None]
    if args.exemplar is not None and len(given) == 3:
        args.usage_error(f"EXEMPLAR {args.exemplar} would be unused: --x, --y and --z give every axis; "
                         "drop it or one of them")
    names = [getattr(args, f"exemplar_{a}") or args.exemplar for a in "xyz"]
    if any(n is None for n in names):
        missing = ", ".join(f"--{a}" for a, n in zip("xyz", names) if n is None)
        args.usage_error(f"give an EXEMPLAR for every axis, or all of --x, --y and --z (missing: {missing})")
    if args.search == "exact" and args.coherence is not None:
        args.usage_error("--coherence applies to the coherent search only, not to --search exact")
    if args.exemplar_size is not None:
        check_exemplar_size(args.exemplar_size)  # before the exemplars are read
    settings = SolidSettings(
        resolution=args.res, levels=args.levels, iterations=args.iterations, neighbourhood=args.neighbourhood,
        periodic=args.periodic, seed=args.seed, search=args.search,
        coherence=4 if args.coherence is None else args.coherence, pca_variance=args.pca_variance,
        max_dims=args.max_dims, histogram_strength=args.histogram_strength,
        histogram_transfer=args.histogram_transfer, size=args.size)
    cache: dict[str, object] = {}
    for n in names:
        if n not in cache:
            image = read_exemplar(n)
            cache[n] = resize_exemplar(image, args.exemplar_size) if args.exemplar_size is not None else image
    exemplars = [cache[n] for n in names]
    check_exemplars(exemplars, settings)  # every check before any work
    runtime = get_runtime(args.device)
    steps = settings.levels * (settings.iterations + 1)
    progress = Progress(steps, "solid synthesis", quiet=args.quiet or args.json)
    resolutions = settings.level_resolutions()

    def on_iteration(level, iteration, energy):
        progress.what = (f"solid level {level + 1}/{settings.levels} ({resolutions[level]}^3) "
                         f"iteration {iteration}/{settings.iterations} energy {energy:.4f}")
        progress.advance()

    try:
        result = synthesize_solid(exemplars, settings, runtime=runtime, on_iteration=on_iteration)
    finally:
        progress.close()
    parameters = {**{k: v for k, v in result.to_dict()["settings"].items()},
                  "exemplars": {a: str(n) for a, n in zip("xyz", names)}}
    written = write_solid(result.texture, paths, parameters)
    if args.json:
        print(json.dumps({**result.to_dict(), "exemplars": parameters["exemplars"],
                          "written": [str(p) for p in written]}, indent=2))
        return 0
    if not args.quiet:
        for k, lv in enumerate(result.levels):
            print(f"level {k + 1}: {lv.resolution}^3 from {lv.exemplar_shape[1]}x{lv.exemplar_shape[0]}, "
                  f"energy {lv.energies[0]:.4f} -> {lv.energies[-1]:.4f} over {len(lv.energies) - 1} "
                  f"iterations, {lv.seconds:.1f} s")
    for p in written:
        print(p)
    return 0
