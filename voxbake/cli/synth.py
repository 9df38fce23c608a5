"""voxbake synth: texture synthesis from exemplars (pixel, quilt, transfer, analogy, solid).

Each method is a sub-command added by one function of METHODS, so more (solid synthesis) are
one more entry. Every sub-command checks its inputs and output path before any work, writes
its image atomically, prints the path (or, with --json, the measures as JSON), and computes
the measures it reports from the file it wrote.
"""

from __future__ import annotations

import argparse
import json

from voxbake.cli.options import IMAGE_PATH, _integer, _number, add_top_level_again, path_text

EXAMPLES = {
    "pixel": """examples:
  voxbake synth pixel brick.png --size 96 --window 11 -o grown.png
  voxbake synth pixel grass.jpg --size 64x48 --epsilon 0.2 --seed 3 -o grass_grown.exr --json""",
    "quilt": """examples:
  voxbake synth quilt brick.png --size 512 --block 32 --overlap 6 -o wall.png
  voxbake synth quilt gravel.png --size 256 --tileable -o gravel_tile.exr
  voxbake synth quilt grass.png --size 640x480 --tolerance 0.2 --seed 7 -o lawn.png --json""",
    "transfer": """examples:
  voxbake synth transfer gravel.png coffee.jpg -o coffee_in_gravel.png
  voxbake synth transfer grass.png portrait.png --block 30 --passes 4 --blur 3 -o grass_portrait.png --json""",
    "analogy": """examples:
  voxbake synth analogy A.png A_filtered.png B.png -o B_filtered.png
  voxbake synth analogy photo.png photo_blurred.png other.png --kappa 0.2 --levels 3 -o other_blurred.exr --json
  voxbake synth analogy labels.png texture.png new_labels.png --kappa 5 -o new_texture.png""",
}
EPILOG = """examples:
  voxbake synth quilt brick.png --size 512 --block 32 --overlap 6 -o wall.png
  voxbake synth analogy A.png A_filtered.png B.png -o B_filtered.png
  voxbake synth solid stone.png --res 64 -o stone.vdb
run 'voxbake synth METHOD --help' for a method's options"""


def _common(p: argparse.ArgumentParser, seed: bool) -> None:
    add_top_level_again(p)
    p.add_argument("-o", "--output", required=True, metavar="IMAGE", type=path_text("a .png or .exr file"),
                   help="output image (.png 8-bit or .exr float)")
    if seed:  # analogies are deterministic without one
        p.add_argument("--seed", type=_integer, default=0, help="random seed (default 0); the same seed gives the same image")
    p.add_argument("--json", action="store_true", help="print the measures as JSON instead of the path")


def _method(sub, name: str, help_text: str, description: str, seed: bool = True) -> argparse.ArgumentParser:
    p = sub.add_parser(name, help=help_text, description=description, epilog=EXAMPLES[name],
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    _common(p, seed)
    p.set_defaults(command_parser=p)  # a usage error points to the method's --help
    return p


def _add_pixel(sub) -> None:
    from voxbake.synth.pixel import DEFAULT_EPSILON, DEFAULT_WINDOW
    p = _method(sub, "pixel", "Efros-Leung non-parametric sampling, pixel by pixel",
                "Grow an image pixel by pixel from a seed: each pixel copies the centre of an exemplar "
                "window whose Gaussian-weighted SSD over the known neighbours is within (1 + epsilon) "
                "of the best. Slow (one search per pixel): sizes of a few hundred pixels.")
    p.add_argument("exemplar", type=IMAGE_PATH, help="PNG, JPEG or EXR image, grey or colour")
    p.add_argument("--size", default="64", help="output N or WIDTHxHEIGHT pixels (default 64)")
    p.add_argument("--window", type=_integer, default=DEFAULT_WINDOW,
                   help=f"neighbourhood side, odd (default {DEFAULT_WINDOW})")
    p.add_argument("--epsilon", type=_number, default=DEFAULT_EPSILON,
                   help=f"candidates within (1 + epsilon) of the best (default {DEFAULT_EPSILON})")
    p.add_argument("--sigma", type=_number, default=None, help="Gaussian of the weights, pixels (default window / 6.4)")
    p.set_defaults(run=_run_pixel)


def _add_quilt(sub) -> None:
    from voxbake.synth.quilt import DEFAULT_TOLERANCE
    p = _method(sub, "quilt", "image quilting: blocks stitched along minimum-error cuts",
                "Quilt an image from square blocks of the exemplar placed in raster order; each block is "
                "chosen at random among those whose overlap error is within (1 + tolerance) of the best, "
                "and joined along the minimum-error boundary cut. With --json, also reports the seam "
                "error of the best blocks pasted without the cut and of random blocks (a second "
                "synthesis).")
    p.add_argument("exemplar", type=IMAGE_PATH, help="PNG, JPEG or EXR image, grey or colour")
    p.add_argument("--size", default="256", help="output N or WIDTHxHEIGHT pixels (default 256)")
    p.add_argument("--block", type=_integer, default=32, help="block side, pixels (default 32)")
    p.add_argument("--overlap", type=_integer, default=None, help="overlap, pixels (default block / 6)")
    p.add_argument("--tolerance", type=_number, default=DEFAULT_TOLERANCE,
                   help=f"blocks within (1 + tolerance) of the least error (default {DEFAULT_TOLERANCE})")
    p.add_argument("--tileable", action="store_true", help="wrap round: the output tiles without a seam")
    p.set_defaults(run=_run_quilt)


def _add_transfer(sub) -> None:
    from voxbake.synth.quilt import DEFAULT_TOLERANCE
    from voxbake.synth.transfer import DEFAULT_BLOCK, DEFAULT_BLUR, DEFAULT_PASSES
    p = _method(sub, "transfer", "texture transfer: a target image rendered in a source's texture",
                "Quilt the target's size from the source with an error alpha * overlap error + (1 - alpha) "
                "* correspondence error (blurred luminance), in passes with the block a third smaller "
                "each time and alpha from 0.1 to 0.9. Reports the correlation of the output's blurred "
                "luminance with the target's.")
    p.add_argument("source", type=IMAGE_PATH, help="the texture: PNG, JPEG or EXR")
    p.add_argument("target", type=IMAGE_PATH, help="the image to render: PNG, JPEG or EXR")
    p.add_argument("--block", type=_integer, default=DEFAULT_BLOCK, help=f"first pass's block side (default {DEFAULT_BLOCK})")
    p.add_argument("--overlap", type=_integer, default=None, help="first pass's overlap (default block / 6)")
    p.add_argument("--passes", type=_integer, default=DEFAULT_PASSES, help=f"passes (default {DEFAULT_PASSES})")
    p.add_argument("--blur", type=_number, default=DEFAULT_BLUR,
                   help=f"Gaussian of the correspondence luminance, pixels; 0 for none (default {DEFAULT_BLUR})")
    p.add_argument("--tolerance", type=_number, default=DEFAULT_TOLERANCE,
                   help=f"blocks within (1 + tolerance) of the least error (default {DEFAULT_TOLERANCE})")
    p.set_defaults(run=_run_transfer)


def _add_analogy(sub) -> None:
    from voxbake.synth.analogy import DEFAULT_KAPPA, MAX_LEVELS, MIN_COARSE_SIDE
    p = _method(sub, "analogy", "image analogies: learn A -> A' and apply it to B",
                "Make B' such that A : A' :: B : B' (Hertzmann et al. 2001): luminance features over "
                "Gaussian pyramids, exact nearest neighbours on the device against coherence matches, "
                "B's colour (YIQ chroma) kept. Deterministic: no seed.", seed=False)
    p.add_argument("a", metavar="A", type=IMAGE_PATH, help="the unfiltered example")
    p.add_argument("a_prime", metavar="A'", type=IMAGE_PATH, help="the filtered example, A's size")
    p.add_argument("b", metavar="B", type=IMAGE_PATH, help="the image to filter")
    p.add_argument("--kappa", type=_number, default=DEFAULT_KAPPA,
                   help=f"coherence weight (default {DEFAULT_KAPPA}: filters such as blurs want under about 1, "
                        "texture-by-numbers 2-25)")
    p.add_argument("--levels", type=_integer, default=None,
                   help=f"pyramid levels (default: as many as keep every side >= {MIN_COARSE_SIDE}, at most {MAX_LEVELS})")
    p.set_defaults(run=_run_analogy)


def _add_solid(sub) -> None:
    from voxbake.cli.synth_solid import add_solid_parser

    add_solid_parser(sub)


METHODS = (_add_pixel, _add_quilt, _add_transfer, _add_analogy, _add_solid)


def add_parser(sub) -> None:
    p = sub.add_parser("synth", help="texture synthesis from exemplar images (pixel, quilt, transfer, analogy, "
                                     "solid)",
                       description="Texture synthesis from exemplars, its neighbourhood searches on the "
                                   "OpenCL device.", epilog=EPILOG)
    methods = p.add_subparsers(dest="method", metavar="METHOD", required=True)
    for add in METHODS:
        add(methods)


def _report(args, path, runtime, measures: dict) -> int:
    if args.json:
        print(json.dumps({"output": str(path), "device": runtime.label, **measures}, indent=2))
    else:
        print(path)
    return 0


def _check_seed(args) -> None:
    """The seed, before any work, in the range every synthesis takes (numpy's generators
    refuse a negative one with a bare ValueError)."""
    from voxbake.synth.images import check_seed

    check_seed(args.seed)


def _run_pixel(args) -> int:
    from voxbake.opencl.runtime import get_runtime
    from voxbake.synth.images import check_image_output, read_image, write_image
    from voxbake.synth.pixel import grow

    _check_seed(args)
    out = check_image_output(args.output, [args.exemplar])
    exemplar = read_image(args.exemplar)
    runtime = get_runtime(args.device)
    r = grow(exemplar, args.size, window=args.window, epsilon=args.epsilon, sigma=args.sigma, seed=args.seed,
             runtime=runtime, quiet=args.quiet or args.json)
    path = write_image(out, r.image)
    return _report(args, path, runtime, {"size": list(r.image.shape[1::-1]), **r.measures()})


def _run_quilt(args) -> int:
    from voxbake.opencl.runtime import get_runtime
    from voxbake.synth.images import check_image_output, read_image, write_image
    from voxbake.synth.quilt import default_overlap, quilt, seam_error

    _check_seed(args)
    out = check_image_output(args.output, [args.exemplar])
    exemplar = read_image(args.exemplar)
    runtime = get_runtime(args.device)
    r = quilt(exemplar, args.size, block=args.block, overlap=args.overlap, tolerance=args.tolerance,
              seed=args.seed, tileable=args.tileable, compare=args.json, runtime=runtime,
              quiet=args.quiet or args.json)
    path = write_image(out, r.image)
    measures = r.measures()
    # the seam error of what was written (8-bit for PNG), not of the float image
    written = read_image(path, max_pixels=None)  # the output as stored: its size was checked when asked for
    measures["seam_error_min_cut"] = seam_error(written, r.label, r.source, exemplar, args.tileable)
    overlap = default_overlap(args.block) if args.overlap is None else args.overlap
    return _report(args, path, runtime, {"size": list(r.image.shape[1::-1]), "block": args.block,
                                         "overlap": overlap, **measures})


def _run_transfer(args) -> int:
    from voxbake.opencl.runtime import get_runtime
    from voxbake.synth.images import check_image_output, read_image, write_image
    from voxbake.synth.transfer import correlation_measures, correspondence, transfer

    _check_seed(args)
    out = check_image_output(args.output, [args.source, args.target])
    source, target = read_image(args.source), read_image(args.target)
    runtime = get_runtime(args.device)
    r = transfer(source, target, block=args.block, overlap=args.overlap, passes=args.passes, blur=args.blur,
                 tolerance=args.tolerance, seed=args.seed, runtime=runtime, quiet=args.quiet or args.json)
    path = write_image(out, r.image)
    measures = r.measures()
    # the correlation of what was written (8-bit for PNG); null with a reason for a constant image
    measures.pop("correlation_reason", None)
    measures.update(correlation_measures(correspondence(read_image(path, max_pixels=None), args.blur),
                                         correspondence(target, args.blur)))
    return _report(args, path, runtime, {"size": list(r.image.shape[1::-1]), **measures})


def _run_analogy(args) -> int:
    from voxbake.opencl.runtime import get_runtime
    from voxbake.synth.analogy import analogy, check_analogy_inputs
    from voxbake.synth.images import check_image_output, read_image, write_image

    out = check_image_output(args.output, [args.a, args.a_prime, args.b])
    a, a_prime, b = read_image(args.a), read_image(args.a_prime), read_image(args.b)
    check_analogy_inputs(a, a_prime, b, args.kappa, args.levels)
    runtime = get_runtime(args.device)
    r = analogy(a, a_prime, b, kappa=args.kappa, levels=args.levels, runtime=runtime, quiet=args.quiet or args.json)
    path = write_image(out, r.image)
    return _report(args, path, runtime, {"size": list(r.image.shape[1::-1]), **r.measures()})
