"""voxbake terrain: fractal mountains (fBm heights or midpoint displacement) as meshes and EXRs."""

from __future__ import annotations

from voxbake.fields.noise import NoiseSpec
from voxbake.opencl.runtime import get_runtime
from voxbake.fields.registry import NOISE_PARAMS
from voxbake.scene.terrain import diamond_square, fbm_terrain, write_heightfield_exr, write_terrain
from voxbake.cli.options import _number, add_param_options, collect_params, path_text

EXAMPLE = """examples:
  voxbake terrain --octaves 8 --frequency 0.2 --amplitude 1.5 --size 20 -o out/fbm.obj   # fBm by default, OBJ Y-up
  voxbake terrain -o out/fbm_zup.obj --up z          # an OBJ in voxbake's Z-up world
  voxbake terrain --fractal ridged_multifractal --octaves 8 --res 513 -o out/mountains.ply -o out/height.exr
  voxbake terrain --fractal hybrid_multifractal -o out/hills.obj --normal-map out/normals.exr
  voxbake terrain --generator diamond-square --roughness 0.8 --levels 9 --seed 3 -o out/ds.ply"""


def add_parser(sub) -> None:
    p = sub.add_parser("terrain", help="fractal terrain as a mesh, a heightfield EXR and a normal map",
                       epilog=EXAMPLE, description="Heights from a noise (any basis and fractal sum) or "
                                                   "from midpoint displacement over a square plane.")
    p.add_argument("--generator", choices=["fbm", "diamond-square"], default="fbm",
                   help="fbm: heights F(x, y, 0) of the noise options; diamond-square: midpoint displacement")
    p.add_argument("--size", type=_number, default=10.0, help="edge of the square plane (world units)")
    p.add_argument("--res", type=int, help="points per side (fbm; default 257)")
    p.add_argument("--levels", type=int, help="diamond-square grid of 2^levels + 1 points per side (default 8)")
    p.add_argument("--roughness", type=_number, help="diamond-square H in (0, 1]: beta = 2H + 1 (default 0.7)")
    p.add_argument("-o", "--output", action="append", required=True, metavar="FILE",
                   type=path_text("a .ply, .obj, .vtp or .exr file"),
                   help=".ply, .obj or .vtp mesh with normals, or .exr heightfield; repeat for several")
    p.add_argument("--normal-map", metavar="EXR", type=path_text("an .exr file"),
                   help="also write the normals as an RGB EXR")
    p.add_argument("--up", choices=["y", "z"], help="up axis of OBJ meshes: y (the OBJ convention, default) or "
                   "z (voxbake's Z-up world as is); PLY and VTP are Z-up")
    add_param_options(p, NOISE_PARAMS)
    p.set_defaults(run=run)


def run(args) -> int:
    from voxbake.files.atomic import check_distinct, check_output_path

    paths = [check_output_path(o, (".ply", ".obj", ".vtp", ".exr")) for o in args.output]
    if args.up is not None and not any(p.suffix.lower() == ".obj" for p in paths):
        args.usage_error("--up is for OBJ outputs; PLY and VTP are written Z-up")
    if args.normal_map is not None:
        check_output_path(args.normal_map, (".exr",))
    check_distinct(paths + ([args.normal_map] if args.normal_map is not None else []))
    params = collect_params(args, NOISE_PARAMS)
    if args.generator == "fbm":
        for option in ("levels", "roughness"):
            if getattr(args, option) is not None:
                args.usage_error(f"--{option} is for --generator diamond-square; fbm takes the noise options")
        runtime = get_runtime(args.device)
        spec = NoiseSpec.from_params({"fractal": "fbm", **params})
        terrain = fbm_terrain(spec, args.size, args.res if args.res is not None else 257, runtime=runtime)
    else:
        if args.device is not None:
            args.usage_error("--device: diamond-square runs on the host, not on an OpenCL device")
        if args.res is not None:
            args.usage_error("--res is for fbm terrain; diamond-square has 2^levels + 1 points per side")
        unused = sorted(set(params) - {"seed", "amplitude"})
        if unused:
            args.usage_error(f"--{unused[0].replace('_', '-')} is for fbm terrain; diamond-square takes "
                             "--levels, --roughness, --seed and --amplitude")
        args.levels = 8 if args.levels is None else args.levels
        args.roughness = 0.7 if args.roughness is None else args.roughness
        terrain = diamond_square(args.levels, args.roughness, params.get("seed", 0), args.size,
                                 params.get("amplitude", 1.0))
    written = [write_heightfield_exr(terrain, p) if p.suffix.lower() == ".exr"
               else write_terrain(terrain, p, up=args.up if p.suffix.lower() == ".obj" else None) for p in paths]
    if args.normal_map is not None:
        written.append(write_heightfield_exr(terrain, args.normal_map, normal_map=True))
    for p in written:
        print(p)
    return 0
