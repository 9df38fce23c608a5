"""voxbake deform: a solid texture that stays on a deforming mesh (rest-pose texture space)."""

from __future__ import annotations

import json
import math

from voxbake.scene.deform import DEFORMERS
from voxbake.domain.mesh import BUILT_IN_MESHES, load_mesh
from voxbake.opencl.runtime import get_runtime
from voxbake.job.frames import MAX_FRAMES
from voxbake.scene.restpose import animate, animation_outputs, read_sequence
from voxbake.fields.textures import TEXTURES
from voxbake.cli.options import _number, add_field_options, field_sections, name_text, path_text

EXAMPLE = """examples:
  voxbake deform donut.obj --texture marble --deformer twist --frames 24 -o out/deform
  voxbake deform torus --texture wood --deformer wave --amount 0.2 -o out/wave    # built-in donut
  voxbake deform rest.ply --sequence f1.ply f2.ply f3.ply --texture bozo -o out/seq
  voxbake deform torus --texture marble --frames 48 -o out/scene.usda     # one USD stage (+ scene_texture.vdb)
  voxbake deform torus --texture wood -o out/wood -o out/wood/scene.usdc  # folder and stage"""


def add_parser(sub) -> None:
    p = sub.add_parser("deform", help="texture a deforming mesh through its rest pose", epilog=EXAMPLE,
                       description="Bake a texture around the rest pose (sparse), deform the mesh over "
                                   "frames, write each frame with rest/Pref, the swim metric and pictures.")
    p.add_argument("mesh", metavar="MESH", type=path_text("a mesh file or a built-in mesh"),
                   help="rest-pose mesh (OBJ, PLY, STL, VTK), or a built-in one: "
                                + ", ".join(BUILT_IN_MESHES))
    p.add_argument("--texture", required=True, choices=list(TEXTURES), help="the solid texture")
    p.add_argument("--deformer", choices=list(DEFORMERS), help="built-in deformer (default twist)")
    p.add_argument("--amount", type=_number, help="deformer strength (voxbake deform --help lists ranges)")
    p.add_argument("--frames", type=int, help="frames of the built-in deformer (default 24)")
    p.add_argument("--sequence", nargs="+", metavar="MESH", type=path_text("mesh files"),
                   help="frames as meshes of the rest pose's topology")
    p.add_argument("--res", type=int, default=128, help="voxels across the mesh's longest side")
    p.add_argument("--band", type=_number, help="band half-width (world units; default 3 voxels)")
    p.add_argument("--inside", action="store_true", help="bake the inside of the rest surface too, not only the band")
    p.add_argument("--no-render", action="store_true", help="skip the pictures (of an output folder)")
    p.add_argument("-o", "--output", required=True, action="append", metavar="DIR_OR_USD",
                   type=path_text("an output folder or a .usda/.usdc/.usd stage"),
                   help="an output folder (texture.vdb, per-frame PLY and VTP meshes, pictures), or a "
                        ".usda/.usdc/.usd stage (the animated mesh with primvars:rest and the texture "
                        "volume, its VDB beside it as STEM_texture.vdb); give one of each at most")
    p.add_argument("--fps", type=_number, help="frames per second of the USD stage, in (0, 10000] (default 24)")
    p.add_argument("--json", action="store_true", help="print the swim table as JSON")
    add_field_options(p)  # the same texture and noise options as bake
    p.set_defaults(run=run)


def run(args) -> int:
    from pathlib import Path

    from voxbake.files.atomic import check_distinct, check_output_path
    from voxbake.fields.textures import TextureSpec

    from voxbake.files.usd import USD_SUFFIXES

    if args.sequence is not None:
        given = [o for o, v in (("--deformer", args.deformer), ("--frames", args.frames), ("--amount", args.amount))
                 if v is not None]
        if given:
            args.usage_error(f"{', '.join(given)}: the poses come from the --sequence meshes; "
                             f"{'it does' if len(given) == 1 else 'they do'} not apply to --sequence")
    elif args.frames is not None and not 2 <= args.frames <= MAX_FRAMES:
        args.usage_error(f"--frames {args.frames}: must be an integer in 2..{MAX_FRAMES:,}")
    if args.res < 1:
        args.usage_error(f"--res {args.res}: must be an integer >= 1")
    if args.band is not None and not (math.isfinite(args.band) and args.band > 0):
        args.usage_error(f"--band {args.band:g}: must be a positive number (world units)")
    usd = [Path(o) for o in args.output if Path(o).suffix.lower() in USD_SUFFIXES]
    folders = [Path(o) for o in args.output if Path(o).suffix.lower() not in USD_SUFFIXES]
    if len(usd) > 1 or len(folders) > 1:
        args.usage_error("-o: give one output folder and/or one USD stage")
    folder = folders[0] if folders else None
    stage = usd[0] if usd else None
    if folder is not None and folder.suffix:
        args.usage_error(f"-o {folder}: a folder, or a .usda/.usdc/.usd stage")
    if args.fps is not None:  # only the stage has a frame rate: the folder's frames are numbered
        if stage is None:
            args.usage_error("--fps applies to a USD stage output (-o NAME.usda, .usdc or .usd) only")
        if not (math.isfinite(args.fps) and 0 < args.fps <= 1e4):
            args.usage_error(f"--fps {args.fps:g}: must be a number in (0, 10000]")
    if args.no_render and folder is None:
        args.usage_error("--no-render applies to an output folder only: a USD stage alone gets no pictures")
    if folder is not None:
        check_output_path(folder / "texture.vdb", (".vdb",))  # writable, before any work
    if stage is not None:
        check_output_path(stage, USD_SUFFIXES)
    frame_count = len(args.sequence) if args.sequence else (24 if args.frames is None else args.frames)
    check_distinct(animation_outputs(folder, stage, frame_count, not args.no_render),
                   [args.mesh, *(args.sequence or [])])  # a mesh in the folder as frame_0000.ply
    runtime = get_runtime(args.device)  # the one device of every stage
    rest = load_mesh(args.mesh)
    sequence = read_sequence(args.sequence, rest) if args.sequence else None
    params = field_sections(args, args.texture)["texture"]
    params.pop("name")
    spec = TextureSpec.create(args.texture, **params)
    result = animate(rest, spec, folder, deformer=args.deformer, frames=args.frames, amount=args.amount,
                     sequence=sequence, resolution=args.res, band=args.band, inside=args.inside,
                     render=not args.no_render, runtime=runtime, usd=stage,
                     fps=24.0 if args.fps is None else args.fps)
    if args.json:
        print(json.dumps({"interpolation_error": result.interpolation_error,
                          "frames": [vars(s) for s in result.swim]}, indent=2))
        return 0
    print(f"swim of the texture value from the rest frame (volume interpolation error at rest: "
          f"{result.interpolation_error:.3g}):")
    print(f"{'frame':>5} {'via Pref mean':>14} {'max':>8} {'via P mean':>11} {'max':>8}")
    for s in result.swim:
        print(f"{s.frame:5} {s.pref_mean:14.4g} {s.pref_max:8.4g} {s.p_mean:11.4g} {s.p_max:8.4g}")
    for p in [result.volume, *result.meshes, *result.pictures] + ([result.animation] if result.animation else []) \
            + ([result.stage] if result.stage else []):
        print(p)
    return 0
