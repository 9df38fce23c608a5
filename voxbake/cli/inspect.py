"""voxbake inspect: what a .vdb or .exr file holds, and a picture of it."""

from __future__ import annotations

import json
from pathlib import Path

from voxbake.analysis.inspect import InspectError, inspect_file
from voxbake.errors import ParameterError
from voxbake.files.pictures import STYLES, check_volume_fits, render
from voxbake.cli.options import _number, name_text, path_text

EXAMPLE = """examples:
  voxbake inspect out/perlin.vdb
  voxbake inspect out/perlin.vdb --render out/perlin.png --style slices
  voxbake inspect out/cloud.exr --json
  voxbake inspect out/donut.vdb --render out/donut.png     # a level set: its zero isosurface
  voxbake inspect out/fire_0010.vdb --grid temperature --render out/t.png -q   # prints only the PNG"""


def add_parser(sub) -> None:
    p = sub.add_parser("inspect", help="describe and render a .vdb or .exr volume", epilog=EXAMPLE,
                       description="Grids, value types, classes, transform, bounding box, active "
                                   "voxels, min/max/mean and a histogram; optionally a picture.")
    p.add_argument("file", metavar="FILE", type=path_text("a .vdb or .exr file"), help=".vdb or .exr file")
    p.add_argument("--grid", type=name_text("a grid name"),
                   help="with --render or --show: the grid to draw (default: a non-negative fog density, else "
                        "the level set, else density, else the first; the report covers every grid)")
    p.add_argument("--render", metavar="PNG", type=path_text("a .png file"),
                   help="draw the grid off screen into this PNG")
    p.add_argument("--style", choices=STYLES,
                   help="with --render or --show: volume rendering, an isosurface, or three orthogonal "
                        "slices (default: the isosurface for a level set, slices for a colour or vector grid, "
                        "which has no other, volume rendering otherwise)")
    p.add_argument("--level", type=_number, help="with --style iso (or a level set's default): the isosurface "
                                                 "level (default: 0 for a level set, else the mean)")
    p.add_argument("--show", action="store_true", help="open an interactive window (needs a display)")
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    p.set_defaults(run=run)


def _bar(count: int, most: int, width: int = 40) -> str:
    return "#" * max(1 if count else 0, round(width * count / most)) if most else ""


def default_grid(reports):
    """The grid a user means without --grid: a fog "density" (non-negative), else a level set
    (the shape of a shaped bake), else "density", else the first."""
    for wanted in (lambda r: r.name == "density" and r.grid_class == "fog volume" and not r.min < 0,
                   lambda r: r.grid_class == "level set", lambda r: r.name == "density"):
        for r in reports:
            if wanted(r):
                return r
    return reports[0]


def _picture(args, reports):
    """(grid report, style, level) of the picture asked for; usage errors for a grid not in
    the file, a style the grid cannot be drawn in, and a level where the style has no
    isosurface. An explicit --style is drawn as given, never swapped."""
    chosen = [r for r in reports if r.name == args.grid] if args.grid is not None else [default_grid(reports)]
    if not chosen:
        args.usage_error(f"--grid {args.grid!r}: no grid of that name; grids: {', '.join(r.name for r in reports)}")
    r = chosen[0]
    if r.active_voxels == 0:
        raise InspectError(f"{args.file}: grid {r.name!r} is empty (no active voxels): nothing to draw")
    level_set = r.grid_class == "level set"
    vector = r.value_type.startswith("vec")
    if vector and args.style not in (None, "slices"):
        args.usage_error(f"--style {args.style}: grid {r.name!r} is a {r.value_type} grid (colours or vectors); "
                         "its picture is --style slices (volume rendering and isosurfaces draw scalar grids)")
    style = args.style or ("slices" if vector else "iso" if level_set else "volume")
    if args.level is not None and style != "iso":
        if vector:
            args.usage_error(f"--level {args.level:g} is an isosurface's level: grid {r.name!r} is a {r.value_type} "
                             "grid, drawn as --style slices only (no isosurface)")
        chose = "" if args.style is not None else f" (the default for grid {r.name!r})"
        args.usage_error(f"--level {args.level:g} is an isosurface's level: --style {style}{chose} draws no "
                         "isosurface; give --style iso")
    if style == "volume" and not args.show:  # before the report: VTK's failure would leave a blank picture
        try:
            check_volume_fits(r.values.shape, r.name)
        except ParameterError as err:
            raise InspectError(f"{args.file}: {err}") from None
    level = None
    if style == "iso":
        level = args.level if args.level is not None else (0.0 if level_set else r.mean)
    return r, style, level


def run(args) -> int:
    picture = args.render is not None or args.show
    if not picture:  # the report covers every grid: these options are the picture's
        for option, value in (("--grid", args.grid), ("--style", args.style), ("--level", args.level)):
            if value is not None:
                args.usage_error(f"{option} is for the picture: give --render PNG or --show with it "
                                 "(the report covers every grid)")
    if Path(args.file).is_dir():
        raise InspectError(f"{args.file}: is a folder, not a file; inspect reads a .vdb or .exr file")
    reports = inspect_file(args.file)
    if picture:  # checked before the report is printed
        shown, style, level = _picture(args, reports)
    if args.quiet and picture and not args.json:
        pass  # the picture is the result: only its path is printed
    elif args.quiet and not args.json:
        for r in reports:  # results only: one line per grid
            print(f"{r.name} {r.value_type} {r.grid_class.replace(' ', '_')} active {r.active_voxels} "
                  + (f"min {r.min:.6g} max {r.max:.6g} mean {r.mean:.6g}" if r.has_statistics
                     else "no statistics (no active voxels)" if r.active_voxels == 0 else "no finite values")
                  + (f" nonfinite {r.nonfinite_voxels}" if r.nonfinite_voxels and r.has_statistics else ""))
    elif args.json:
        print(json.dumps([r.to_dict() for r in reports], indent=2))
    else:
        for r in reports:
            print(f"{r.name}: {r.value_type}, {r.grid_class}")
            print(f"  voxel size {tuple(round(v, 9) for v in r.voxel_size)}, voxel (0,0,0) at "
                  f"{tuple(round(v, 9) for v in r.origin)}")
            if r.active_voxels == 0:
                print("  empty: no active voxels")
            else:
                print(f"  active voxels {r.active_voxels:,} in {r.bbox_min} -> {r.bbox_max}")
                print(f"  min {r.min:.6g}  max {r.max:.6g}  mean {r.mean:.6g}"
                      + ("  (of the vector lengths)" if r.value_type.startswith("vec") else "")
                      if r.has_statistics else "  no finite values: no statistics")
                if r.nonfinite_voxels and r.has_statistics:
                    print(f"  {r.nonfinite_voxels:,} active voxel{'s hold' if r.nonfinite_voxels > 1 else ' holds'} inf or NaN: left out of these figures")
            most = max(r.histogram) if r.histogram else 0
            for count, lo in zip(r.histogram, r.bin_edges):
                print(f"  {lo:+11.4g} {count:>11,} {_bar(count, most)}")
            for k, v in sorted(r.metadata.items()):
                print(f"  {k}: {v}")
    if picture:
        what = f"iso {level:.4g}" if style == "iso" else style
        r = shown
        out = render(r.values, r.voxel_size, [o + lo * v for o, lo, v in zip(r.origin, r.bbox_min, r.voxel_size)],
                     args.render, style=style, level=level, show=args.show, name=r.name,
                     clim=(r.min, r.max) if r.value_type == "float" else None, axes=True,
                     title=f"{r.name} ({what}) {r.value_type}, {r.grid_class}")
        if out:
            print(out)
    return 0
