"""voxbake bake: parse a texture, noise or preset and the typed options into a job, run it,
print what it wrote."""

from __future__ import annotations

import os
import sys
from pathlib import Path

from voxbake.fields.registry import BASES
from voxbake.fields.textures import TEXTURES
from voxbake.cli.options import _number, add_field_options, field_sections, name_text, path_text

EXAMPLE = """examples:
  voxbake bake marble --veins 3 -o out/marble.vdb -o out/marble.exr     # [-1, 1]^3 at 128^3
  voxbake bake perlin --frequency 4 --bounds -1 -1 -1 1 1 1 --res 256 -o out/perlin.vdb
  voxbake bake perlin --fractal fbm --octaves 6 --voxel-size 0.01 --bounds 0 0 0 1 1 1 -o fbm.vdb
  voxbake bake examples/presets/default.toml --res 256     # a preset, with overrides
  voxbake bake fire --frames 1-48 --fps 24 -o out/fire_####.vdb      # a sequence, one process
  voxbake bake fire --frames 1-48 -o out/fire_####.vdb -o out/fire.usda   # and a USD stage of the sequence
  voxbake bake wood --shape torus -o out/wood_donut.vdb      # trimmed to a mesh, with its level set
  voxbake bake perlin --fractal fbm --amplitude 0.1 --shape torus --displace -o out/bumpy.vdb
  voxbake bake perlin --fractal fbm --sparse band --mesh torus --res 512 -o out/band.vdb
  voxbake bake clouds --res 64 -o out/clouds.vdb --save-job out/clouds.toml   # keep the job
  voxbake bake fire --frames 1-240 -o out/fire_####.vdb --workers 4     # 4 local worker processes
  voxbake bake perlin --sparse band --mesh torus --res 2048 -o band.vdb --scheduler tcp://head:8786"""


MESH_WANTED = "a mesh file or a built-in mesh (torus, cylinder, sphere)"


def add_parser(sub) -> None:
    p = sub.add_parser("bake", help="bake a texture, noise or preset into volume files", epilog=EXAMPLE,
                       description="Bake a texture, a noise, or a preset file (.toml), on a grid of cubic "
                                   "voxels and write OpenVDB or OpenEXR files.")
    p.add_argument("what", metavar="TEXTURE_NOISE_OR_PRESET",
                   help=f"a texture ({', '.join(TEXTURES)}), a noise ({', '.join(BASES)}) or a preset .toml file")
    p.add_argument("--bounds", nargs=6, type=_number, metavar=("X0", "Y0", "Z0", "X1", "Y1", "Z1"),
                   help="world-space box to bake (world units; default: the mesh's or shape's bounds plus "
                        "the band, else -1 -1 -1 1 1 1)")
    size = p.add_mutually_exclusive_group()
    size.add_argument("--res", type=int, metavar="N", help="voxels along the longest axis (default 128)")
    size.add_argument("--voxel-size", type=_number, metavar="V", help="voxel edge (world units)")
    p.add_argument("-o", "--output", action="append", metavar="FILE",
                   type=path_text("a .vdb, .exr or .usda file"),
                   help="output file (.vdb or .exr; fire_####.vdb or fire_$F4.vdb for frames; .usda, .usdc or "
                        ".usd: one USD stage referencing the .vdb outputs); repeat for several")
    p.add_argument("--grid-name", type=name_text("a grid name"),
                   help="noises: name of the scalar grid (default density)")
    p.add_argument("--gradient", action="store_true", default=None,
                   help="noises: also write the analytic gradient as a Vec3 grid named gradient")
    p.add_argument("--channels", type=_names, metavar="NAMES",
                   help="textures: bake and write only these channels, comma-separated, density among them "
                        "(density,Cd; fire: density,temperature,flame; default all, which 'all' also says over "
                        "a preset's: voxbake show TEXTURE lists them)")
    p.add_argument("--exr-layout", choices=["slices", "atlas"], help="EXR: one part per z slice "
                   "(default) or a 2D atlas of slices")
    p.add_argument("--half", action="store_true", default=None, help="16-bit floats in the files")
    p.add_argument("--save-job", metavar="TOML", type=path_text("a .toml file for the job's preset"),
                   help="also write the job as a preset (it bakes the same files), once the bake has succeeded; "
                        "with --dry-run, the job is checked and saved and nothing baked")
    p.add_argument("--dry-run", action="store_true", help="check the job and print it as TOML; bake nothing")
    modes = p.add_argument_group("sparse, streamed and shaped bakes")
    modes.add_argument("--streamed", action="store_true", default=None,
                       help="bake in slabs straight into the VDB tree (bounded memory)")
    modes.add_argument("--sparse", choices=["band", "inside", "above"],
                       help="bake only 8^3 bricks near a mesh surface, inside it, or where the value "
                            "can pass --cutoff")
    modes.add_argument("--mesh", metavar="MESH", type=path_text(MESH_WANTED),
                       help="mesh for --sparse band/inside: a file (OBJ, PLY, STL, VTK) or torus, cylinder, sphere")
    modes.add_argument("--band", type=_number, metavar="W",
                       help="band half-width of --sparse band (world units; default 3 voxels) and of the --shape "
                            "level set (default the larger of 3 voxels and 0.1 + 2 voxels, so that Blender's "
                            "default Volume to Mesh threshold of 0.1 finds the surface)")
    modes.add_argument("--cutoff", type=_number, metavar="C", help="value cutoff for --sparse above")
    modes.add_argument("--margin", type=_number, metavar="M", help="safety margin for --sparse above")
    modes.add_argument("--shape", metavar="MESH", type=path_text(MESH_WANTED),
                       help="trim the field to a closed mesh (a file, or torus, cylinder, sphere) and write its level "
                            "set as the grid surface")
    modes.add_argument("--displace", action="store_true", default=None,
                       help="with --shape and a noise: move the surface along its normal by the noise")
    timing = p.add_argument_group("time and frames")
    timing.add_argument("--time", type=_number, metavar="T", help="bake at time T (seconds)")
    timing.add_argument("--frames", metavar="RANGE", help="bake frames FIRST-LAST (or FIRST-LASTxSTEP); frame F "
                        "is at time (F - 1) / fps")
    timing.add_argument("--fps", type=_number, help="frames per second of --frames (default 24), and of a USD "
                        "stage's time codes (with --time too)")
    timing.add_argument("--time-axis", choices=["x", "y", "z"], help="fields without a time parameter "
                        "animate by moving their phase along this axis (default z)")
    timing.add_argument("--time-speed", type=_number, metavar="S",
                        help="that motion, in lattice units per second (default 1)")
    dist = p.add_argument_group("distributed bakes (Dask)")
    where = dist.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, metavar="N",
                       help="bake on a local Dask cluster of N worker processes (frames, or units of one grid)")
    where.add_argument("--scheduler", metavar="ADDRESS", type=name_text("an address such as tcp://host:8786"),
                       help="bake on the Dask cluster at ADDRESS (tcp://host:8786; default "
                            "$DASK_SCHEDULER_ADDRESS when set); frames are written by the workers into an "
                            "output folder they share with this machine")
    add_field_options(p)
    p.set_defaults(run=run)


def _names(text: str) -> list[str] | str:
    """A comma-separated list of names (spaces around them ignored), or "all"; the job checks
    them."""
    if text.strip() == "all":
        return "all"
    return [n.strip() for n in text.split(",")] if text.strip() else []


def _sections(args, base: dict | None = None) -> dict:
    """What the user typed, as job sections (see voxbake.job.model), over the preset `base`
    (its sections, or None): --band and --displace are the shape's where the command line or
    the preset has a shape."""
    out: dict = {}
    grid = {}
    if args.bounds:
        grid.update(bounds_min=args.bounds[:3], bounds_max=args.bounds[3:])
    if args.res is not None:
        grid["resolution"] = args.res
    if args.voxel_size is not None:
        grid["voxel_size"] = args.voxel_size
    output = {k: v for k, v in (("files", args.output), ("grid_name", args.grid_name),
                                ("gradient", args.gradient), ("channels", args.channels),
                                ("exr_layout", args.exr_layout), ("half", args.half),
                                ("streamed", args.streamed)) if v is not None}
    sparse = {k: getattr(args, k) for k in ("mesh", "cutoff", "margin") if getattr(args, k) is not None}
    if args.sparse:
        sparse["mask"] = args.sparse
    shape = {}
    if args.shape is not None:
        shape["mesh"] = args.shape
    if args.displace:
        shape["displace"] = True
    # a typed --sparse or --streamed replaces the preset's shape (presets.merge): --band is then the mask's
    shaped = args.shape is not None or ("shape" in (base or {}) and args.sparse is None and not args.streamed)
    if args.band is not None:
        (shape if shaped else sparse)["band"] = args.band
    if args.displace and not shaped:
        args.usage_error("--displace goes with --shape MESH (or a preset's [shape])")
    timing = {k: v for k, v in (("time", args.time), ("frames", args.frames), ("fps", args.fps),
                                ("axis", args.time_axis), ("speed", args.time_speed)) if v is not None}
    for name, section in (("grid", grid), ("output", output), ("sparse", sparse), ("shape", shape),
                          ("time", timing)):
        if section:
            out[name] = section
    if args.device is not None:
        out["device"] = {"name": args.device}
    return out


def preset_path(args) -> str | None:
    """TEXTURE_NOISE_OR_PRESET as a preset's path, or None: a texture or noise name is the field
    even where a file of that name lies in the folder (./marble or marble.toml is the file);
    any other existing file, or a name ending in .toml, is a preset."""
    what = args.what
    if what.endswith(".toml") or (what not in TEXTURES and what not in BASES and Path(what).is_file()):
        return what
    return None


def job_from_args(args):
    """The job of the command line: a preset with the typed options on top, or a texture or
    noise with them."""
    from voxbake.job.model import job_from_dict
    from voxbake.job.presets import load_job, merge, read_preset

    if preset_path(args) is not None:
        base = read_preset(args.what)
        return load_job(args.what, {**_sections(args, base), **field_sections(args, None, base)})
    return job_from_dict(merge({}, {**_sections(args), **field_sections(args, args.what)}))


def _chatty(args) -> bool:
    """The summary lines are for people: on a terminal and without --quiet; the paths written
    (the results) are always printed."""
    return not args.quiet and sys.stdout.isatty()


MAX_WORKERS = 256  # local worker processes: each holds a device context and a frame's arrays


def _cluster(args) -> dict | None:
    """Where to bake: None for this process, else cluster_client's keywords. Dask is imported
    only when asked (an option, or DASK_SCHEDULER_ADDRESS)."""
    if args.workers is not None:
        if not 1 <= args.workers <= MAX_WORKERS:
            args.usage_error(f"--workers {args.workers}: give 1 to {MAX_WORKERS} worker processes on this machine "
                             "(--scheduler ADDRESS for a cluster)")
        return {"workers": args.workers}
    # a blank --scheduler is refused as it is parsed; a blank variable is unset, as by custom
    scheduler = args.scheduler if args.scheduler is not None else \
        (os.environ.get("DASK_SCHEDULER_ADDRESS") or "").strip() or None
    return None if scheduler is None else {"scheduler": scheduler}


def run(args) -> int:
    from voxbake.files.atomic import check_output_path
    from voxbake.job.presets import job_toml, save_job
    from voxbake.job.model import FPS_WITHOUT_FRAMES, fps_applies
    from voxbake.job.run import check_job, check_outputs, run as run_job

    job = job_from_args(args)
    if not job.outputs.files:
        args.usage_error("no output: give -o FILE (or [output] files in the preset)")
    if args.fps is not None and not fps_applies(job.timing.frames, job.outputs.files):
        args.usage_error(f"--fps {args.fps:g} {FPS_WITHOUT_FRAMES}")
    if args.dry_run and (args.workers is not None or args.scheduler is not None):
        args.usage_error("--dry-run bakes nothing: --workers and --scheduler do not apply")
    cluster = None if args.dry_run else _cluster(args)
    if args.save_job is not None:
        # (over the preset it was read from too: read whole already, and written after the bake)
        check_output_path(args.save_job, (".toml",))
    # every output checked (its folder written to and cleaned) before any file is written or a
    # cluster started: once (a sequence's frame names are many), by the dry run's check_job,
    # before the cluster, or by run_job
    if cluster is not None:
        check_outputs(job)
    if args.dry_run:  # the job, and saved where asked: a dry run that keeps its job bakes it later
        check_job(job)  # the outputs, and that what it would bake fits, without a device
        if args.save_job is not None:
            save_job(job, args.save_job)
        print(job_toml(job), end="")
        if args.save_job is not None:  # a TOML comment: the output stays the job's TOML
            print(f"# job saved as {args.save_job}")
        return 0
    chatty = _chatty(args)

    def report(r) -> None:
        if chatty:
            nx, ny, nz = r.grid.dims
            when = "" if r.frame is None else f"frame {r.frame} (t = {r.time:g} s): "
            print(f"{when}baked {job.field.name} on {nx}x{ny}x{nz} voxels of {r.grid.voxel_size:g} ({r.mode}, "
                  f"{r.active_voxels:,} active): "
                  + (f"min {r.min:.6g} max {r.max:.6g}" if r.min is not None else "no statistics") + ", kernel "
                  f"{r.kernel_seconds * 1e3:.1f} ms, bake {r.bake_seconds * 1e3:.1f} ms, "
                  f"write {r.write_seconds * 1e3:.1f} ms")
        for path in r.paths:
            print(path)

    if cluster is None:
        result = run_job(job, quiet=args.quiet, on_frame=report)
    else:
        from voxbake.job.distributed import cluster_client, run_distributed

        with cluster_client(**cluster) as client:
            result = run_distributed(job, client, quiet=args.quiet, on_frame=report)
        if chatty:
            print(result.summary())
    for path in result.stages:  # USD stages: one for the whole job, after its frames
        print(path)
    if args.save_job is not None:  # once the bake has worked: a failed one leaves no preset of itself
        save_job(job, args.save_job)
        print(args.save_job)
    return 0
