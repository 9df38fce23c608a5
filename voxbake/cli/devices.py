"""voxbake devices: the OpenCL platforms and devices voxbake can use."""

from __future__ import annotations

import dataclasses
import json
import sys

from voxbake.errors import DeviceError, ParameterError
from voxbake.opencl.runtime import get_runtime, list_devices

EXAMPLE = """example:
  voxbake devices            # numbered list; the default device is marked *
  voxbake bake perlin --device 1 ...   # or VOXBAKE_DEVICE=1, or a name part: --device gpu
  voxbake devices --warm     # build every field's programs now (make setup does)
  voxbake devices --warm marble perlin   # only these fields"""


def add_parser(sub) -> None:
    p = sub.add_parser("devices", help="list OpenCL platforms and devices", epilog=EXAMPLE,
                       description="List OpenCL platforms and devices with their OpenCL version, "
                                   "compute units, memory and fp64 support.")
    p.add_argument("--json", action="store_true", help="print a JSON list")
    p.add_argument("--warm", nargs="*", metavar="FIELD", default=None,
                   help="instead: bake the default job of each FIELD (noise bases and textures; none "
                        "named: every one) once, writing nothing, so that the driver caches their "
                        "programs and a first bake does not pay their build (2-4 s a field on PoCL)")
    p.set_defaults(run=run)


def run(args) -> int:
    if args.warm is not None:
        if args.json:
            args.usage_error("--json lists devices; --warm prints one line: give one of them")
        from voxbake.job.run import warm_jobs, warm_up  # the bake stack, for this option only

        twice = [f for i, f in enumerate(args.warm) if f in args.warm[:i]]
        if twice:
            args.usage_error(f"--warm: {twice[0]!r} is given twice")
        fields = args.warm or None
        try:
            count = len(warm_jobs(fields))  # refuses an unknown name before any build
        except ParameterError as err:
            args.usage_error(str(err))
        seconds = warm_up(args.device, fields)
        what = ", ".join(dict.fromkeys(fields)) if fields else "every noise basis and texture"
        print(f"built and cached the programs of {what} ({count} default job{'s' * (count != 1)}) on "
              f"{get_runtime(args.device).label} in {seconds:.1f} s")
        return 0
    devices = list_devices()
    try:
        default, refused = get_runtime(args.device).index, None
    except DeviceError as err:  # $VOXBAKE_DEVICE names none: the list that helps set it, then the error
        default, refused = None, err
    if args.json:
        print(json.dumps([{**dataclasses.asdict(d), "default": d.index == default} for d in devices],
                         indent=2))
        if refused is not None:
            raise refused
        return 0
    for d in devices:
        mark = "*" if d.index == default else " "
        print(f"{mark}{d.index}: {d.platform} ({d.platform_version})")
        print(f"     {d.kind} {d.name}: {d.opencl_version}, driver {d.driver_version}")
        print(f"     {d.compute_units} compute units, {d.global_memory_bytes / 2**30:.1f} GiB memory "
              f"(largest buffer {d.max_alloc_bytes / 2**30:.1f} GiB), fp64 {'yes' if d.fp64 else 'no'}")
    if refused is not None:
        sys.stdout.flush()  # the list above the error line
        raise refused
    return 0
