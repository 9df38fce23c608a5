"""Bad parameters raise one clear ParameterError naming the parameter and its range."""

import math

import numpy as np
import pytest

from voxbake import Grid, NoiseSpec, evaluate_points
from voxbake.errors import ParameterError


@pytest.mark.parametrize("params,words", [
    ({"octaves": 33}, ["octaves", "[0, 32]"]),
    ({"octaves": -1}, ["octaves", "[0, 32]"]),
    ({"frequency": math.inf}, ["frequency", "finite"]),
    ({"frequency": (1.0, math.nan, 1.0)}, ["frequency", "finite"]),
    ({"frequency": 0.0}, ["frequency", "(0"]),
    ({"phase": math.nan}, ["phase", "finite"]),
    ({"period": (0, 4, 4)}, ["period", "[1, 65536]"]),
    ({"period": 2.5}, ["period", "integer"]),
    ({"noise": "simplex"}, ["noise", "perlin", "value_cubic"]),
    ({"fractal": "fbmm"}, ["fractal", "ridged_multifractal"]),
    ({"seed": -1}, ["seed"]),
    ({"seed": 1.5}, ["seed", "integer"]),
    ({"beta": 0.5}, ["beta", "[1, 3]"]),
    ({"lacunarity": 1.0}, ["lacunarity", "(1, 16]"]),
    ({"octaves": "six"}, ["octaves", "number"]),
    ({"frequency": (1, 2)}, ["frequency", "three"]),
    ({"octaves_": 3}, ["unknown", "octaves_"]),
])
def test_parameter_errors(params, words):
    with pytest.raises(ParameterError) as err:
        NoiseSpec.from_params(params)
    for w in words:
        assert w in str(err.value)
    assert "\n" not in str(err.value)


def test_points_shape():
    with pytest.raises(ParameterError, match=r"\(N, 3\)"):
        evaluate_points(np.zeros((4, 2)))


@pytest.mark.parametrize("kwargs,words", [
    (dict(bounds_min=(0, 0, 0), bounds_max=(1, 0, 1), resolution=8), ["positive extent"]),
    (dict(bounds_min=(0, 0, 0), bounds_max=(-1, 1, 1), resolution=8), ["positive extent"]),
    (dict(bounds_min=(0, 0, 0), bounds_max=(1, 1, 1), resolution=0), ["resolution", ">= 1"]),
    (dict(bounds_min=(0, 0, 0), bounds_max=(1, 1, 1), resolution=2.5), ["resolution", "integer"]),
    (dict(bounds_min=(0, 0, 0), bounds_max=(1, 1, 1), voxel_size=-0.1), ["voxel size", "positive"]),
    (dict(bounds_min=(0, 0, 0), bounds_max=(1, 1, 1)), ["exactly one"]),
    (dict(bounds_min=(0, 0), bounds_max=(1, 1, 1), resolution=4), ["three"]),
])
def test_grid_errors(kwargs, words):
    with pytest.raises(ParameterError) as err:
        Grid.from_bounds(kwargs.pop("bounds_min"), kwargs.pop("bounds_max"), **kwargs)
    for w in words:
        assert w in str(err.value)


@pytest.mark.parametrize("args", [
    ["perlin", "--amplitude", "1e6", "-o", "{dir}/p.vdb"],
    ["perlin", "--amplitude", "1e6", "--sparse", "above", "--cutoff", "0.1", "-o", "{dir}/p.vdb"],
    ["perlin", "--amplitude", "1e5", "--gradient", "--streamed", "-o", "{dir}/p.vdb"],
    ["fire", "--base", "-1e5", "-o", "{dir}/f.exr"],
    # a vector tree (the gradient of a streamed bake): its range as its blocks went in
    ["perlin", "--amplitude", "1000", "--frequency", "100", "--gradient", "--streamed", "-o", "{dir}/g.vdb"],
])
def test_half_floats_refuse_what_they_cannot_hold(tmp_path, capsys, args):
    """Half floats top out at 65504: a larger value is refused by name, never written as inf."""
    from voxbake.cli.main import main

    code = main(["bake", *[a.format(dir=tmp_path) for a in args], "--res", "16", "--half"])
    err = capsys.readouterr().err
    assert code != 0 and "65504" in err and "past the largest half float" in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []
    assert main(["bake", "perlin", "--amplitude", "1e4", "--half", "--res", "16", "-o", str(tmp_path / "ok.vdb"),
                 "-q"]) == 0
