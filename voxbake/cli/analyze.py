"""voxbake analyze: power spectrum and slope, histogram and box-counting dimension of a field."""

from __future__ import annotations

import json
import math

import numpy as np

from voxbake.analysis.report import EmptyLevelSet, analyze, compare_noises, plot
from voxbake.errors import ParameterError
from voxbake.cli.options import _number, add_field_options, field_sections, name_text, path_text

DEFAULT_RES = 128  # voxels across the unit box of a baked field
MIN_SAMPLES = 32  # per axis: 3 box sizes (1, 2, 4 up to 1/8 of a side) and 3 spectrum points to fit

EXAMPLE = """examples:
  voxbake analyze out/fbm.vdb --plot out/fbm_analysis.png
  voxbake analyze clouds --res 128 --json           # a texture (or a noise) baked on the fly
  voxbake analyze perlin --fractal fbm --beta 2.5 --octaves 8 --res 128   # any bake option
  voxbake analyze perlin --compare out/noises.png   # every basis side by side"""


def add_parser(sub) -> None:
    p = sub.add_parser("analyze", help="spectrum, histogram and fractal dimension of a field", epilog=EXAMPLE,
                       description="Radially averaged power spectrum with its fitted log-log slope and 95% "
                                   "interval, value histogram, and the box-counting dimension of an isosurface.")
    p.add_argument("what", metavar="FILE_OR_NAME", type=path_text("a .vdb or .exr file, or a texture or noise"),
                   help=".vdb/.exr file, or a texture or noise to bake")
    p.add_argument("--grid", type=name_text("a grid name"), help="grid of the file (default: the first scalar grid)")
    p.add_argument("--res", type=int, help=f"voxels across the unit box when baking (default {DEFAULT_RES})")
    add_field_options(p)
    p.add_argument("--level", type=_number, help="isosurface level for the dimension (default: the mean)")
    p.add_argument("--set", choices=["isosurface", "threshold"], default="isosurface",
                   help="box-count the isosurface at --level, or the set where the field exceeds it")
    p.add_argument("--plot", metavar="PNG", type=path_text("a .png file"), help="write the three plots here")
    p.add_argument("--compare", metavar="PNG", type=path_text("a .png file"),
                   help="write the comparison of every basis noise here")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(run=run)


def _field(args):
    """(values, voxel size, stored beta or None) of the file, or of the field baked on the unit box."""
    from pathlib import Path

    from voxbake.fields.registry import BASES
    from voxbake.fields.textures import TEXTURES
    from voxbake.job.model import job_from_dict, resolve_grid
    from voxbake.job.presets import merge
    from voxbake.job.run import bake_arrays

    if args.what in TEXTURES or args.what in BASES:
        if args.grid is not None:
            args.usage_error(f"--grid is for a file's grids; the baked {args.what} is one field (its density)")
        sections = field_sections(args, args.what)
        if "noise" in sections and "fractal" not in sections["noise"]:
            sections["noise"].update(fractal="fbm", **({} if "frequency" in sections["noise"] else {"frequency": 4.0}))
        sections["grid"] = {"bounds_min": [0, 0, 0], "bounds_max": [1, 1, 1],
                            "resolution": DEFAULT_RES if args.res is None else args.res}
        if args.device is not None:
            sections["device"] = {"name": args.device}
        job = job_from_dict(merge({}, sections))
        beta = job.field.beta if job.field.kind == "noise" and job.field.fractal == "fbm" else None
        return bake_arrays(job)["density"], resolve_grid(job).voxel_size, beta
    from voxbake.analysis.inspect import InspectError, inspect_file

    typed = field_sections(args, None)
    if typed.get("noise") or args.device is not None:
        args.usage_error("noise, texture and --device options apply when a field is baked, not to a file")
    if args.res is not None:
        args.usage_error(f"--res is for a field baked on the fly; the grid of {args.what} has its own resolution")
    reports = [r for r in inspect_file(Path(args.what)) if r.values is not None and r.values.ndim == 3]
    chosen = [r for r in reports if args.grid in (None, r.name)]
    if not chosen:
        args.usage_error(f"no scalar grid {args.grid!r} in {args.what}" if args.grid is not None else
                         f"{args.what} has no scalar grid to analyse (a colour or vector grid has no spectrum)")
    if chosen[0].active_voxels == 0:
        raise InspectError(f"{args.what}: grid {chosen[0].name!r} is empty (no active voxels): nothing to analyse")
    if not np.isfinite(chosen[0].values).any():
        raise InspectError(f"{args.what}: grid {chosen[0].name!r} has no finite values "
                           f"({chosen[0].active_voxels:,} active voxels, all NaN or inf): nothing to analyse")
    if chosen[0].nonfinite_voxels:  # the analysis would take them for inactive voxels
        raise InspectError(f"{args.what}: grid {chosen[0].name!r}: {chosen[0].nonfinite_voxels:,} of its "
                           f"{chosen[0].active_voxels:,} active voxels hold inf or NaN; its spectrum and "
                           f"dimension are not defined")
    return chosen[0].values, chosen[0].voxel_size[0], _stored_beta(Path(args.what))


def _stored_beta(path) -> float | None:
    """The beta of the fBm a voxbake .vdb was baked with (its parameters metadata), if any."""
    import json

    if path.suffix.lower() != ".vdb":
        return None
    from voxbake.openvdb_binding import vdb

    try:
        meta = vdb.readMetadata(str(path))
        params = json.loads(meta.get("parameters", "{}"))
    except (RuntimeError, ValueError, KeyError, TypeError):  # not a voxbake file, or no parameters
        return None
    noise = params.get("noise", params)
    return float(noise["beta"]) if isinstance(noise, dict) and noise.get("fractal") == "fbm" and "beta" in noise \
        else None


def _check_plots(args) -> None:
    """--plot and --compare, before any work: a .png path we can write."""
    from voxbake.files.atomic import check_distinct, check_output_path

    plots = [p for p in (args.plot, args.compare) if p is not None]
    for path in plots:
        check_output_path(path, (".png",))
    check_distinct(plots, [args.what])  # the two plots apart, and neither over the file analysed


def _empty_level_set(args, err) -> None:
    """The analysis found the level set empty: a usage error naming --level where one was given
    (the default level, the mean, leaves only a constant field's set empty)."""
    if args.level is None:
        raise ParameterError(f"the field is constant ({err.low:.6g} everywhere): its {args.set} at the mean is "
                             "empty, and it has no box-counting dimension") from None
    what = ("no sample lies on each side of it, so the isosurface is empty" if args.set == "isosurface"
            else "no sample exceeds it, so the threshold set is empty")
    args.usage_error(f"--level {args.level:g}: {what} (the field's values span [{err.low:.6g}, {err.high:.6g}]); "
                     "give a level inside that range")


def run(args) -> int:
    if args.level is not None and not math.isfinite(args.level):
        args.usage_error(f"--level {args.level}: the level must be a finite number")
    if args.colormap is not None:
        args.usage_error("--colormap does not apply to analyze: it analyses the field's values (its density), "
                         "not its colours")
    _check_plots(args)
    values, voxel_size, stored_beta = _field(args)
    if min(values.shape) < MIN_SAMPLES:
        args.usage_error(f"the field {values.shape} is too small to analyse ({MIN_SAMPLES} samples per axis "
                         "at least)")
    try:
        a = analyze(values, voxel_size, level=args.level, level_set=args.set)
    except EmptyLevelSet as err:
        _empty_level_set(args, err)
    fitted_beta = -a.slope - 2.0  # a 3D fBm of exponent beta has power 1/f^(beta + 2)
    if args.json:
        summary = {k: v for k, v in a.to_dict().items() if k not in ("frequency", "power")}
        summary.update(fitted_beta=fitted_beta, stored_beta=stored_beta)
        print(json.dumps(summary, indent=2))
    else:
        print(f"field {a.shape}, voxel {a.voxel_size:g}: mean {a.mean:.4g}, variance {a.variance:.4g}, "
              f"range [{a.min:.4g}, {a.max:.4g}]")
        print(f"power spectrum slope {a.slope:.3f} (95% {a.slope_ci95[0]:.3f} .. {a.slope_ci95[1]:.3f}) "
              f"over {a.fit_range[0]:.3g} .. {a.fit_range[1]:.3g} cycles/unit")
        stored = "" if stored_beta is None else f" (the field was baked with beta {stored_beta:g})"
        print(f"fitted beta {fitted_beta:.3f} = -slope - 2{stored}")
        print(f"box-counting dimension of the level-{a.level:.4g} {args.set}: {a.dimension:.3f} "
              f"± {1.96 * a.dimension_stderr:.3f}")
    if args.plot is not None:
        print(plot(a, args.plot, title=str(args.what)))
    if args.compare is not None:
        print(compare_noises(args.compare))
    return 0
