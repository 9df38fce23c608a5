"""voxbake uvbake: bake a solid (texture, noise or baked VDB) into a mesh's UV map."""

from __future__ import annotations

import sys
import time

from voxbake.cli.options import (COLORMAP_TEXT, _integer, _number, add_param_options, collect_params, name_text,
                                 path_text)
from voxbake.domain.mesh import BUILT_IN_MESHES, MeshError, load_mesh
from voxbake.fields.registry import BASES, NOISE_PARAMS
from voxbake.fields.textures import TEXTURES, texture_only_params

EXAMPLE = """examples:
  voxbake uvbake torus --texture marble --size 1024 -o out/marble.png -o out/marble.exr
  voxbake uvbake mesh.obj --texture wood --rings 6 --size 2048 --padding 8 --normal-map out/wood_n.png -o out/wood.png
  voxbake uvbake sphere --texture perlin --fractal fbm --octaves 6 --colormap planet -o out/fbm.png
  voxbake uvbake mesh.usda --volume out/marble.vdb --grid Cd --size 512 -o out/baked.png
  voxbake uvbake frame_0012.ply --rest rest.obj --texture marble -o out/frame.png    # the rest pose's map"""


def add_parser(sub) -> None:
    p = sub.add_parser("uvbake", help="bake a texture, noise or VDB volume into a mesh's UV map (PNG, EXR)",
                       epilog=EXAMPLE,
                       description="Rasterize each triangle in UV space and evaluate the solid at each texel's "
                                   "point on the rest-pose surface; pad past the UV seams; write an sRGB PNG "
                                   "and/or a linear float EXR, and optionally a tangent-space normal map. "
                                   "Texel (row j, column i) is at u = (i + 0.5) / W, v = 1 - (j + 0.5) / H "
                                   "(v up); UVs outside [0, 1] wrap.")
    p.add_argument("mesh", metavar="MESH", type=path_text("a mesh file or a built-in mesh"),
                   help="mesh with UVs (OBJ vt, PLY u v, USD primvars:st), or a built-in one: "
                        + ", ".join(BUILT_IN_MESHES))
    solid = p.add_mutually_exclusive_group(required=True)
    solid.add_argument("--texture", metavar="NAME",
                       help=f"a texture ({', '.join(TEXTURES)}) or a noise ({', '.join(BASES)})")
    solid.add_argument("--volume", metavar="VDB", type=path_text("a .vdb file"),
                       help="a baked .vdb: trilinear in its grids, through its transform")
    p.add_argument("--grid", type=name_text("a grid name"),
                   help="--volume: the one grid to read (float: the scalar, Vec3: the colour); default density and Cd")
    p.add_argument("--size", nargs="+", type=_integer, default=[1024], metavar="N",
                   help="map size in texels: N for N x N, or W H (default 1024)")
    p.add_argument("--padding", type=_integer, default=4, metavar="P",
                   help="texels past the UV seams that take the nearest inside texel's value (default 4)")
    p.add_argument("--normal-map", metavar="FILE", type=path_text("a .png or .exr file"),
                   help="also a tangent-space normal map (.png or .exr) from the solid's gradient (OpenGL "
                        "convention, green along +v)")
    p.add_argument("--height-scale", type=_number, metavar="S",
                   help="--normal-map: the height is S * the scalar (world units; default 0.05)")
    p.add_argument("--rest", metavar="MESH", type=path_text("a mesh file"),
                   help="the rest pose of MESH (same topology): its points are where the solid is evaluated; "
                        "MESH's UVs, else the rest pose's")
    p.add_argument("-o", "--output", action="append", required=True, metavar="FILE",
                   type=path_text("a .png or .exr file"),
                   help=".png (8-bit sRGB colour) or .exr (linear R G B, A coverage, and the scalar); repeatable")
    p.add_argument("--colormap", type=COLORMAP_TEXT, help="colormap of a texture or noise (voxbake list colormaps)")
    add_param_options(p, NOISE_PARAMS, title="noise parameters (for a noise, or a texture's noise)")
    add_param_options(p, texture_only_params(), title="texture parameters (voxbake show TEXTURE)")
    p.set_defaults(run=run)


def _mesh(name: str):
    from pathlib import Path

    if name not in BUILT_IN_MESHES and not Path(name).exists():
        raise MeshError(f"{name}: no such mesh file, nor a built-in mesh ({', '.join(BUILT_IN_MESHES)})")
    return load_mesh(name)


def _solid(args, runtime):
    from voxbake.fields.noise import NoiseSpec
    from voxbake.fields.textures import TextureSpec
    from voxbake.scene.uvbake import NoiseSolid, TextureSolid, VolumeSolid

    noise = collect_params(args, NOISE_PARAMS)
    texture = collect_params(args, texture_only_params())
    if args.volume is not None:
        given = [f"--{n.replace('_', '-')}" for n in {**noise, **texture}] + (["--colormap"] if args.colormap else [])
        if given:
            args.usage_error(f"{', '.join(given)}: noise, texture and colormap options do not apply to --volume")
        return VolumeSolid(args.volume, args.grid)
    if args.grid:
        args.usage_error("--grid applies to --volume only")
    if args.texture in TEXTURES:
        return TextureSolid(TextureSpec.create(args.texture, colormap=args.colormap, **noise, **texture), runtime)
    if args.texture in BASES:
        if texture:
            args.usage_error(f"--{next(iter(texture)).replace('_', '-')}: texture parameters do not apply "
                             f"to the noise {args.texture}")
        if "noise" in noise:
            args.usage_error(f"--noise: the noise is {args.texture} already")
        return NoiseSolid(NoiseSpec.from_params({"noise": args.texture, **noise}),
                          "gray" if args.colormap is None else args.colormap, runtime)
    args.usage_error(f"--texture {args.texture!r} is neither a texture ({', '.join(TEXTURES)}) "
                     f"nor a noise ({', '.join(BASES)})")


def run(args) -> int:
    from voxbake.opencl.runtime import get_runtime
    from voxbake.scene.uvbake import bake_uv, check_map_size, check_outputs, require_uvs, write_uv_map

    if args.volume is not None and args.device is not None:
        args.usage_error("--device does not apply to --volume: a VDB is sampled on the CPU, no OpenCL device is opened")
    if len(args.size) > 2:
        args.usage_error(f"--size takes N or W H, got {len(args.size)} numbers")
    if args.height_scale is not None and args.normal_map is None:
        args.usage_error("--height-scale applies to --normal-map only")
    check_outputs(args.output, args.normal_map, [args.mesh, args.volume, args.rest])  # before any work
    size = check_map_size(args.size[0] if len(args.size) == 1 else tuple(args.size), bool(args.normal_map))
    start = time.perf_counter()
    runtime = None if args.volume is not None else get_runtime(args.device)
    solid = _solid(args, runtime)
    mesh = _mesh(args.mesh)
    rest = None
    if args.rest is not None:
        rest_mesh = _mesh(args.rest)
        if rest_mesh.points.shape != mesh.points.shape or rest_mesh.triangles.shape != mesh.triangles.shape \
                or (rest_mesh.triangles != mesh.triangles).any():
            raise MeshError(f"{args.rest}: topology differs from {args.mesh} ({len(rest_mesh.points)} points and "
                            f"{len(rest_mesh.triangles)} triangles against {len(mesh.points)} and "
                            f"{len(mesh.triangles)})")
        if mesh.uv is None and rest_mesh.uv is not None:
            import dataclasses

            mesh = dataclasses.replace(mesh, uv=rest_mesh.uv)
        rest = rest_mesh.points
    require_uvs(mesh, args.mesh if args.rest is None else f"{args.mesh} (and its rest pose {args.rest})")
    uvmap = bake_uv(mesh, solid, size, padding=args.padding, normal_map=bool(args.normal_map),
                    height_scale=0.05 if args.height_scale is None else args.height_scale, rest_points=rest)
    written = write_uv_map(uvmap, args.output, args.normal_map)
    if not args.quiet and sys.stdout.isatty():
        w, h = uvmap.size
        print(f"baked {args.texture or args.volume} into a {w} x {h} map of {args.mesh}: "
              f"{uvmap.inside.mean():.1%} of the texels inside triangles, {uvmap.filled.mean():.1%} with "
              f"{uvmap.padding} texels of padding; {time.perf_counter() - start:.2f} s")
    for path in written:
        print(path)
    return 0
