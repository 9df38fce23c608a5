"""Property-based tests (hypothesis) over the CLI's numeric options and the preset schema.

Every generated case either succeeds, with finite values inside the documented bound
(NoiseSpec.output_bound) in a file that vdb_print reads, or fails with exit 1 (one line on
stderr) or 2 (the one-line usage, then one error line), and writes no file. Grids are small
(<= 16 voxels a side) and the examples few, so the suite stays fast; the noise bases and
fractals are drawn from a short list so that few kernels are built.
"""

import json
import math
import shutil
import subprocess
import tomllib

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, event, given, settings, strategies as st

from voxbake.cli.main import main
from voxbake.fields.noise import NoiseSpec
from voxbake.errors import ParameterError
from voxbake.openvdb_binding import vdb

SETTINGS = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])

# numbers as a user types them: mostly in the documented range, else huge, tiny, negative, in
# e-notation or not finite
odd_numbers = st.one_of(
    st.floats(-1e3, 1e3, allow_nan=False, width=32),
    st.sampled_from([0.0, -0.0, 1e-30, -1e-3, 1e30, -1e30, 1e7, 98700.0, 16.0, 1e-5, 2e-5]),
    st.sampled_from(["nan", "inf", "-inf", "1e400", "x"]),
)


def numbers(low, high):
    ordinary = st.floats(low, high, allow_nan=False)
    return st.one_of(ordinary, ordinary, ordinary, odd_numbers)

bases_and_sums = st.sampled_from([("perlin", "none"), ("perlin", "fbm"), ("value_cubic", "ridged_multifractal")])


def _text(v) -> str:
    return v if isinstance(v, str) else repr(float(v))


def _check_outcome(code: int, err: str, out_path, spec_kwargs=None):
    lines = err.strip().splitlines()
    assert "Traceback" not in err
    if code == 0:
        assert out_path.is_file()
        exe = shutil.which("vdb_print")
        assert exe
        printed = subprocess.run([exe, str(out_path)], capture_output=True, text=True, timeout=60)
        assert printed.returncode == 0, printed.stderr
        grid = vdb.read(str(out_path), "density")
        lo, hi = grid.evalMinMax()
        assert math.isfinite(lo) and math.isfinite(hi)
        if spec_kwargs is not None:
            bound = NoiseSpec(**spec_kwargs).output_bound()
            assert max(abs(lo), abs(hi)) <= bound * (1 + 1e-6) + 1e-6
        return
    assert code in (1, 2), (code, err)
    assert not out_path.exists()
    if code == 1:
        assert len(lines) == 1 and lines[0].startswith("voxbake bake: error: "), err
    else:  # argparse's errors as the command's own: the one-line usage, then the error
        assert len(lines) == 2 and lines[0].startswith("usage: voxbake bake ... "), err
        assert lines[1].startswith("voxbake bake: error: "), err


@SETTINGS
@given(basis=bases_and_sums, frequency=numbers(0.01, 64), octaves=numbers(0, 10), lacunarity=numbers(1.01, 8),
       amplitude=numbers(-10, 10), phase=numbers(-100, 100),
       seed=st.one_of(st.integers(0, 2**32 - 1), st.integers(-3, 2**33), st.sampled_from(["1.5", "seven"])),
       res=st.one_of(st.integers(1, 16), st.integers(-2, 16)), lo=numbers(-1e4, 1e4), extent=numbers(0.01, 10))
def test_bake_numeric_options(tmp_path_factory, capsys, basis, frequency, octaves, lacunarity, amplitude,
                              phase, seed, res, lo, extent):
    folder = tmp_path_factory.mktemp("p")
    out = folder / "o.vdb"
    noise, fractal = basis
    args = ["bake", noise, "--fractal", fractal, "--frequency", _text(frequency), "--amplitude", _text(amplitude),
            "--phase", _text(phase), "--seed", str(seed), "--res", str(res), "-q", "-o", str(out)]
    if fractal != "none":
        args += ["--octaves", _text(octaves), "--lacunarity", _text(lacunarity)]
    hi = (float(lo) + float(extent)) if not isinstance(lo, str) and not isinstance(extent, str) else extent
    args += ["--bounds", _text(lo), "0", "0", _text(hi), "1", "1"]
    code = main(args)
    captured = capsys.readouterr()
    event(f"exit {code}")
    spec_kwargs = None
    if code == 0:
        spec_kwargs = dict(noise=noise, fractal=fractal, frequency=float(frequency), amplitude=float(amplitude),
                           phase=float(phase), seed=int(seed))
        if fractal != "none":
            spec_kwargs.update(octaves=float(octaves), lacunarity=float(lacunarity))
    _check_outcome(code, captured.err, out, spec_kwargs)


preset_values = st.one_of(st.integers(1, 8), st.floats(0.01, 8), st.integers(-5, 40), st.floats(-1e9, 1e9),
                          st.sampled_from([math.nan, math.inf, -math.inf]), st.booleans(), st.text(max_size=4),
                          st.lists(st.floats(-10, 10), min_size=3, max_size=3), st.lists(st.floats(-10, 10), max_size=4))


@SETTINGS
@given(noise_key=st.sampled_from(["frequency", "octaves", "lacunarity", "beta", "offset", "gain", "amplitude",
                                  "phase", "seed", "period", "warp_amplitude", "warp_frequency"]),
       noise_value=preset_values, grid_key=st.sampled_from(["resolution", "voxel_size", "bounds_min", "bounds_max"]),
       grid_value=preset_values)
def test_preset_schema(tmp_path_factory, capsys, noise_key, noise_value, grid_key, grid_value):
    folder = tmp_path_factory.mktemp("preset")
    out = folder / "o.vdb"
    grid = {"bounds_min": [0.0, 0.0, 0.0], "bounds_max": [1.0, 1.0, 1.0], "resolution": 8}
    if grid_key == "voxel_size":
        grid.pop("resolution")
    grid[grid_key] = grid_value
    noise = {"noise": "perlin", "fractal": "fbm", noise_key: noise_value}
    text = _toml({"noise": noise, "grid": grid, "output": {"files": [str(out)]}})
    assume(text is not None)
    preset = folder / "p.toml"
    preset.write_text(text)
    code = main(["bake", str(preset), "-q"])
    captured = capsys.readouterr()
    event(f"exit {code}")
    spec_kwargs = None
    if code == 0:
        spec_kwargs = dict(noise="perlin", fractal="fbm", **{noise_key: tomllib.loads(text)["noise"][noise_key]})
        if isinstance(spec_kwargs.get(noise_key), list):
            spec_kwargs[noise_key] = tuple(spec_kwargs[noise_key])
    _check_outcome(code, captured.err, out, spec_kwargs)


def _toml(doc: dict) -> str | None:
    """A small TOML writer for the generated presets (tomllib only reads); None for values TOML
    cannot hold."""
    lines = []

    def value(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, int):
            return str(v)
        if isinstance(v, float):
            return "nan" if math.isnan(v) else ("inf" if v == math.inf else "-inf" if v == -math.inf else repr(v))
        if isinstance(v, str):
            return json.dumps(v)
        if isinstance(v, list):
            return "[" + ", ".join(value(x) for x in v) + "]"
        raise TypeError(v)

    for section, keys in doc.items():
        lines.append(f"[{section}]")
        for k, v in keys.items():
            lines.append(f"{k} = {value(v)}")
    text = "\n".join(lines) + "\n"
    try:
        tomllib.loads(text)
    except tomllib.TOMLDecodeError:
        return None
    return text


def test_negative_e_notation_bounds_are_values(tmp_path, capsys):
    """argparse took -1e-3 for an option ("expected 6 arguments")."""
    out = tmp_path / "e.vdb"
    assert main(["bake", "perlin", "--bounds", "-1e-3", "-2.5E+0", "-.5", "1", "1", "1", "--res", "8",
                 "-o", str(out), "-q"]) == 0
    grid = vdb.read(str(out), "density")
    voxel = grid.transform.voxelSize()[0]
    assert grid.transform.indexToWorld((0, 0, 0)) == pytest.approx((-1e-3 + voxel / 2, -2.5 + voxel / 2, -0.5 + voxel / 2))


@pytest.mark.parametrize("kwargs,words", [
    (dict(fractal="fbm", lacunarity=8, octaves=12), None),
    (dict(fractal="fbm", lacunarity=16, octaves=9), None),
    (dict(fractal="fbm", frequency=98700.0, octaves=16), None),
    (dict(fractal="fbm", lacunarity=16, octaves=9, period=(4, 4, 4)), ["period", "lacunarity", "octaves"]),
])
def test_large_lattice_coordinates_are_exact_or_refused(kwargs, words):
    """Formerly NaN or -inf past 2^31 lattice cells: now the float64 reference within 1e-6, or
    refused naming the parameter."""
    import noise_reference as ref
    from voxbake import Grid, bake_dense

    grid = Grid.from_bounds((0, 0, 0), (1, 1, 1), resolution=10)
    spec = NoiseSpec(**kwargs)
    if words:
        with pytest.raises(ParameterError) as err:
            bake_dense(spec, grid)
        assert all(w in str(err.value) for w in words)
        return
    values = bake_dense(spec, grid).values
    idx = np.stack(np.meshgrid(*[np.arange(n) for n in grid.dims], indexing="ij"), -1).reshape(-1, 3)
    centres = np.array(grid.origin) + idx * grid.voxel_size  # float64 voxel centres
    want = ref.noise(centres, noise="perlin", fractal_name="fbm", octaves=spec.octaves,
                     lacunarity=spec.lacunarity, frequency=spec.frequency).reshape(grid.dims)
    assert np.isfinite(values).all() and np.abs(values - want).max() < 1e-6


def test_far_bounds_are_exact_and_huge_ones_refused():
    """Bounds near 1e7 gave zeros (float32 world points lost the fraction); the float64
    reference spans -0.59 .. 0.33 there. Bounds of 1e30 gave empty files."""
    import noise_reference as ref
    from voxbake import Grid, bake_dense

    grid = Grid.from_bounds((1e7,) * 3, (1e7 + 1,) * 3, resolution=12)
    values = bake_dense(NoiseSpec(), grid).values
    idx = np.stack(np.meshgrid(*[np.arange(n) for n in grid.dims], indexing="ij"), -1).reshape(-1, 3)
    want = ref.noise(np.array(grid.origin) + idx * grid.voxel_size, noise="perlin").reshape(grid.dims)
    assert want.max() - want.min() > 0.5
    assert np.abs(values - want).max() < 1e-6
    with pytest.raises(ParameterError, match="within"):
        Grid.from_bounds((1e30,) * 3, (2e30,) * 3, resolution=8)
    with pytest.raises(ParameterError, match="smallest OpenVDB can store"):
        Grid.from_bounds((0, 0, 0), (1, 1, 1), voxel_size=1.4e-5)
    assert Grid.from_bounds((0, 0, 0), (1e-3, 1e-3, 1e-3), voxel_size=1.5e-5).dims == (67, 67, 67)


def test_nan_is_an_error_not_a_missing_voxel(tmp_path, capsys):
    """A gradient that overflows float32 (lacunarity 16 over 32 octaves) is refused, not written."""
    out = tmp_path / "g.vdb"
    code = main(["bake", "perlin", "--fractal", "fbm", "--lacunarity", "16", "--octaves", "32", "--beta", "1", "--amplitude", "1000",
                 "--bounds", "0", "0", "0", "1", "1", "1", "--res", "8", "--gradient", "-o", str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 1 and len(err) == 1 and "non-finite" in err[0]
    assert not out.exists()
