"""voxbake list and voxbake show: what the registry holds."""

from __future__ import annotations

import dataclasses
import json

from voxbake.fields.colormaps import COLORMAPS
from voxbake.fields.registry import BASES, FRACTALS, NOISE_PARAMS, NOISE_PARAMS_BY_NAME
from voxbake.opencl.runtime import list_devices
from voxbake.fields.textures import TEXTURES

KINDS = ("textures", "noises", "fractals", "colormaps", "parameters", "devices")
EXAMPLE_LIST = """examples:
  voxbake list               # textures, noises, fractal sums, colormaps and parameters
  voxbake list noises --json
  voxbake list devices"""
EXAMPLE_SHOW = """examples:
  voxbake show wood            # a texture and every parameter it takes
  voxbake show perlin          # a noise
  voxbake show ridged_multifractal"""


def add_parser(sub) -> None:
    p = sub.add_parser("list", help="list textures, noises, fractal sums, colormaps, parameters or devices",
                       epilog=EXAMPLE_LIST,
                       description="List what the registry holds.")
    p.add_argument("kind", nargs="?", choices=KINDS, help="what to list (default: all but devices)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(run=run_list)
    s = sub.add_parser("show", help="one texture, noise or fractal sum with its parameters", epilog=EXAMPLE_SHOW,
                       description="A texture, noise or fractal sum with every parameter, default, range "
                                   "and description.")
    s.add_argument("name", help="a texture, noise or fractal name (voxbake list)")
    s.add_argument("--json", action="store_true", help="print JSON")
    s.set_defaults(run=run_show)


def _param_dict(p) -> dict:
    return {"name": p.name, "kind": p.kind, "default": p.default, "range": p.range_text(), "unit": p.unit,
            "description": p.description}


def _tables(kind: str):
    if kind == "textures":
        return [{"name": t.name, "colormap": t.colormap, "parameters": [p.name for p in t.all_params],
                 "description": t.description} for t in TEXTURES.values()]
    if kind == "colormaps":
        return [{"name": m.name, "bands": m.bands, "stops": [[p, *c] for p, c in m.stops],
                 "description": m.description} for m in COLORMAPS.values()]
    if kind == "noises":
        return [{"name": b.name, "bound": b.bound, "description": b.description} for b in BASES.values()]
    if kind == "fractals":
        return [{"name": f.name, "parameters": list(f.uses), "description": f.description}
                for f in FRACTALS.values()]
    if kind == "parameters":
        return [_param_dict(p) for p in NOISE_PARAMS]
    return [dataclasses.asdict(d) for d in list_devices()]


def run_list(args) -> int:
    kinds = [args.kind] if args.kind else ["textures", "noises", "fractals", "colormaps", "parameters"]
    data = {k: _tables(k) for k in kinds}
    if args.json:
        print(json.dumps(data if len(kinds) > 1 else data[kinds[0]], indent=2))
        return 0
    for k in kinds:
        print(f"{k}:")
        for row in data[k]:
            if k == "parameters":
                print(f"  {row['name']:16} {row['kind']:7} default {row['default']!s:16} {row['range']:24} "
                      f"{row['description']}")
            elif k == "devices":
                print(f"  {row['index']}: {row['platform']}: {row['name']} ({row['kind']})")
            else:
                print(f"  {row['name']:22} {row['description']}")
    return 0


def run_show(args) -> int:
    if args.name in TEXTURES:
        item, kind = TEXTURES[args.name], "texture"
        params = [_param_dict(p) for p in item.all_params]
        channels = [{"name": name, "components": comps} for name, comps in item.channels]
        if args.json:
            print(json.dumps({"name": item.name, "kind": kind, "description": item.description,
                              "colormap": item.colormap, "channels": channels, "parameters": params}, indent=2))
            return 0
        print(f"{item.name} (texture): {item.description}; colormap {item.colormap}")
        print(f"  channels: {', '.join(c['name'] for c in channels)} (bake fewer with --channels)")
        _print_params(params)
        return 0
    if args.name in BASES:
        item, kind = BASES[args.name], "noise"
        names = ["noise", "fractal", "octaves", "lacunarity", "beta", "offset", "gain", "amplitude", "frequency",
                 "phase", "seed", "period", "warp_amplitude", "warp_frequency"]
    elif args.name in FRACTALS:
        item, kind = FRACTALS[args.name], "fractal"
        names = list(item.uses) + ["amplitude", "frequency", "phase", "seed", "period"]
    else:
        args.usage_error(f"unknown name {args.name!r}; textures: {', '.join(TEXTURES)}; noises: "
                         f"{', '.join(BASES)}; fractals: {', '.join(FRACTALS)}")
    params = [_param_dict(NOISE_PARAMS_BY_NAME[n]) for n in names]
    if args.json:
        print(json.dumps({"name": item.name, "kind": kind, "description": item.description,
                          "parameters": params}, indent=2))
        return 0
    print(f"{item.name} ({kind}): {item.description}")
    if kind == "noise":
        print(f"  bound: |n| <= {item.bound:g}")
    _print_params(params)
    return 0


def _print_params(params) -> None:
    for p in params:
        unit = f" {p['unit']}" if p["unit"] else ""
        print(f"  --{p['name'].replace('_', '-'):16} {p['kind']:7} default {p['default']!s:16} "
              f"{p['range']}{unit}: {p['description']}")
