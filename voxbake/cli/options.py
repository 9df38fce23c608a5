"""argparse options generated from the parameter registry."""

from __future__ import annotations

import argparse

from voxbake.fields.registry import Param


def _number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None


def _integer(text: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None


def _not_blank(refusal):
    """An argparse type that refuses an empty or blank value with refusal(text) (argparse names
    the option), and keeps any other as it is."""
    def parse(text: str) -> str:
        if not text.strip():
            raise argparse.ArgumentTypeError(refusal(text))
        return text
    return parse


def path_text(wanted: str):
    """An argparse type for a path option or argument: an empty or blank value is refused by
    name ("argument --plot: the path is empty; give a .png file"), never taken for "not given"
    or for the current folder (Path("") is ".")."""
    return _not_blank(lambda text: f"the path is empty; give {wanted}")


def name_text(wanted: str):
    """The same for a name (a grid, a device, an address): empty or blank is refused."""
    return _not_blank(lambda text: f"{text!r} is empty; give {wanted}")


IMAGE_PATH = path_text("an image file (PNG, JPEG or EXR)")  # synthesis exemplars, sources, targets
COLORMAP_TEXT = name_text("a colormap name (voxbake list colormaps)")
DEVICE_TEXT = name_text("a device index or part of its name ('voxbake devices' lists them), or leave --device "
                        "out for the default")


def add_top_level_again(p: argparse.ArgumentParser) -> None:
    """--device, --quiet and --debug on a sub-command's own parser, so that they may also follow
    it (`voxbake synth quilt ... --device 0`); SUPPRESS keeps a value given before the
    sub-command from being reset by this parser's defaults."""
    p.add_argument("--device", type=DEVICE_TEXT, default=argparse.SUPPRESS,
                   help="OpenCL device: index or part of its name")
    p.add_argument("--quiet", "-q", action="store_true", default=argparse.SUPPRESS, help="print only results")
    p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help="show tracebacks on errors")


def add_param_options(parser: argparse.ArgumentParser, params, skip=(),
                      title: str = "noise parameters (from the registry)") -> None:
    """One --option per registry parameter; defaults stay None so presets are only
    overridden by what the user typed."""
    group = parser.add_argument_group(title)
    for p in params:
        if p.name in skip:
            continue
        flag = "--" + p.name.replace("_", "-")
        default = "off" if p.default is None else p.default
        help_text = f"{p.description} ({p.range_text()}; default {default}"
        help_text += f"; {p.unit})" if p.unit else ")"
        kwargs = dict(dest=p.name, default=None, help=help_text)
        if p.kind == "choice":
            group.add_argument(flag, choices=p.choices, **kwargs)
        elif p.kind in ("vec3", "ivec3"):
            group.add_argument(flag, nargs="+", metavar="V", type=_integer if p.kind == "ivec3" else _number,
                               **kwargs)
        else:
            group.add_argument(flag, type=_integer if p.kind == "int" else _number, **kwargs)


def collect_params(args: argparse.Namespace, params) -> dict:
    """The registry parameters the user gave, vectors of one value broadcast to x, y, z."""
    out = {}
    for p in params:
        value = getattr(args, p.name, None)
        if value is None:
            continue
        if isinstance(value, list):
            value = value[0] if len(value) == 1 else tuple(value)
        out[p.name] = value
    return out


def param_summary(p: Param) -> str:
    default = "off" if p.default is None else p.default
    return f"{p.name:16} {p.kind:7} default {default!s:16} {p.range_text():24} {p.description}"


def add_field_options(parser: argparse.ArgumentParser) -> None:
    """Every noise and texture option, the same in every command that bakes a field."""
    from voxbake.fields.registry import NOISE_PARAMS
    from voxbake.fields.textures import texture_only_params

    add_param_options(parser, NOISE_PARAMS, skip=("noise",))
    parser.add_argument("--colormap", type=COLORMAP_TEXT, help="texture colormap (voxbake list colormaps)")
    # a texture's own time parameter is the job's --time (bake has it; the animation of every field)
    add_param_options(parser, texture_only_params(), skip=("time",), title="texture parameters (voxbake show TEXTURE)")


def field_sections(args: argparse.Namespace, what: str | None, base: dict | None = None) -> dict:
    """The field section ([noise] or [texture]) of what the user typed: `what` names a texture
    or a noise basis (None: the preset's field, `base`); noise controls typed for a texture go
    to the texture, texture parameters typed for a noise are refused."""
    from voxbake.errors import ParameterError
    from voxbake.fields.registry import BASES, NOISE_PARAMS
    from voxbake.fields.textures import TEXTURES, texture_only_params

    noise = collect_params(args, NOISE_PARAMS)
    # not "time": --time is the job's (every field's animation), not a texture parameter here
    texture = collect_params(args, [p for p in texture_only_params() if p.name != "time"])
    if getattr(args, "colormap", None) is not None:  # "" too: an unknown name, refused by name
        texture["colormap"] = args.colormap
    if what is not None and what in TEXTURES:
        return {"texture": {"name": what, **noise, **texture}}
    if what is not None and what not in BASES:
        raise ParameterError(f"{what!r} is not a texture ({', '.join(TEXTURES)}), a noise "
                             f"({', '.join(BASES)}) or a preset .toml file")
    is_texture = what is None and base is not None and "texture" in base
    if is_texture:
        return {"texture": {**noise, **texture}}
    if texture:
        raise ParameterError(f"--{next(iter(texture)).replace('_', '-')}: --colormap and texture parameters "
                             "apply to textures only")
    return {"noise": ({"noise": what} if what else {}) | noise}
