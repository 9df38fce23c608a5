"""Bad input refused with one clear line (terrain, analyze, inspect of an empty grid, synth
transfer and solid): options that do not apply, empty paths, values that would come out NaN or
inf. Every case runs the CLI in process (main(argv)) at tiny sizes."""

import json
import math

import numpy as np
import pytest

from voxbake.cli.main import main
from voxbake.errors import OutputError
from voxbake.synth.images import write_image


def _refused(capsys, argv, code, *words):
    """Run argv; it exits `code` with one error line (no traceback) holding every word; the
    error line and stdout are returned."""
    assert main([str(a) for a in argv]) == code
    captured = capsys.readouterr()
    lines = [line for line in captured.err.strip().splitlines() if not line.startswith("usage:")]
    assert len(lines) == 1, captured.err
    assert "Traceback" not in captured.err and "unexpected" not in captured.err, captured.err
    for w in words:
        assert w in lines[0], lines[0]
    return lines[0], captured.out


# 1. diamond-square: amplitude and seed checked as fbm's are; the EXR writer refuses NaN heights

@pytest.mark.parametrize("amplitude,words", [
    ("nan", ["amplitude = nan", "must be finite"]), ("inf", ["amplitude = inf", "must be finite"]),
    ("-inf", ["amplitude = -inf", "must be finite"]), ("1e308", ["amplitude = 1e+308", "outside [-1e+06, 1e+06]"])])
def test_diamond_square_refuses_a_non_finite_or_huge_amplitude(tmp_path, capsys, amplitude, words):
    out = tmp_path / "u1.exr"
    _refused(capsys, ["terrain", "--generator", "diamond-square", "--levels", "3", "--amplitude", amplitude,
                      "-o", out], 1, *words)
    assert list(tmp_path.iterdir()) == []


def test_diamond_square_refuses_a_negative_seed(tmp_path, capsys):
    _refused(capsys, ["terrain", "--generator", "diamond-square", "--levels", "3", "--seed", "-1",
                      "-o", tmp_path / "u2.exr"], 1, "seed = -1", "[0, 4294967295]")
    assert list(tmp_path.iterdir()) == []
    # in range, the amplitude is the deviation of the heights
    from voxbake.scene.terrain import diamond_square

    assert main(["terrain", "--generator", "diamond-square", "--levels", "3", "--amplitude", "2.5",
                 "--seed", "4", "-o", str(tmp_path / "ok.exr")]) == 0
    assert (tmp_path / "ok.exr").is_file()
    t = diamond_square(3, 0.7, 4, 10.0, 2.5)
    assert np.isfinite(t.height).all() and float(t.height.std()) == pytest.approx(2.5, rel=1e-5)


def test_heightfield_exr_writer_refuses_non_finite_heights(tmp_path):
    from voxbake.scene.terrain import diamond_square, write_heightfield_exr

    t = diamond_square(2, 0.7)
    t.height[1, 2] = math.nan
    t.height[0, 0] = math.inf
    with pytest.raises(OutputError, match=r"h\.exr: 2 heights are not finite numbers \(NaN or inf\); nothing "
                                          "was written"):
        write_heightfield_exr(t, tmp_path / "h.exr")
    assert list(tmp_path.iterdir()) == []
    t.normal[0, 0, 0] = math.nan
    with pytest.raises(OutputError, match="normal components are not finite"):
        write_heightfield_exr(t, tmp_path / "n.exr", normal_map=True)
    assert list(tmp_path.iterdir()) == []


# 8. terrain --normal-map "" is an empty path, not "no normal map"

def test_terrain_refuses_an_empty_normal_map_path(tmp_path, capsys):
    _refused(capsys, ["terrain", "--res", "9", "-o", tmp_path / "e5.ply", "--normal-map", ""], 2,
             "--normal-map", "empty")
    assert list(tmp_path.iterdir()) == []


# 2. analyze: an empty level set has no dimension

@pytest.mark.parametrize("extra,words", [
    (["--level", "100"], ["--level 100", "isosurface is empty", "span [-1.0"]),
    (["--level", "-100"], ["--level -100", "isosurface is empty"]),
    (["--set", "threshold", "--level", "5"], ["--level 5", "threshold set is empty", "span [-1.0"]),
    (["--set", "threshold", "--level", "5", "--json"], ["--level 5", "threshold set is empty"]),
])
def test_analyze_refuses_a_level_with_an_empty_set(capsys, extra, words):
    _, out = _refused(capsys, ["analyze", "perlin", "--res", "32", *extra], 2, *words)
    assert out == ""  # no NaN report, no partial report


def test_analysis_api_refuses_an_empty_set_and_gives_no_nan(capsys):
    from voxbake.analysis.report import analyze

    # below the field, the threshold set is the whole cube: dimension 3
    assert main(["analyze", "perlin", "--res", "32", "--set", "threshold", "--level", "-5", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["dimension"] == pytest.approx(3.0, abs=1e-6)
    from voxbake.errors import ParameterError

    z = np.broadcast_to(np.arange(32.0), (32, 32, 32))
    with pytest.raises(ParameterError, match="isosurface set is empty"):
        analyze(z, level=40.0)
    with pytest.raises(ParameterError, match=r"span \[0, 31\]"):
        analyze(z, level=31.0, level_set="threshold")
    line = analyze(np.sin(np.arange(256.0)))  # 1D: no box counting; None, not NaN
    assert line.dimension is None and line.dimension_stderr is None
    json.dumps(line.to_dict(), allow_nan=False)


# 5. analyze: --res, --grid and --colormap refused where they do not apply

@pytest.fixture(scope="module")
def p32(tmp_path_factory):
    path = tmp_path_factory.mktemp("analyze") / "p32.vdb"
    assert main(["bake", "perlin", "--res", "32", "-o", str(path), "-q"]) == 0
    return path


def test_analyze_refuses_res_for_a_file(p32, capsys):
    _refused(capsys, ["analyze", p32, "--res", "64"], 2, "--res", "own resolution")
    _refused(capsys, ["analyze", p32, "--res", "128"], 2, "--res")  # the old default, typed, too
    assert main(["analyze", str(p32), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["shape"] == [32, 32, 32]


def test_analyze_refuses_grid_when_baking(capsys):
    _refused(capsys, ["analyze", "perlin", "--res", "32", "--grid", "foo"], 2, "--grid", "file")


def test_analyze_refuses_a_colormap(capsys):
    _refused(capsys, ["analyze", "marble", "--res", "32", "--colormap", "fire", "--json"], 2,
             "--colormap does not apply")


# 6. analyze: --plot and --compare checked before the work, empty paths refused

@pytest.mark.parametrize("option", ["--plot", "--compare"])
def test_analyze_checks_plot_paths_first(tmp_path, capsys, option):
    (tmp_path / "file").write_text("not a folder")
    _, out = _refused(capsys, ["analyze", "perlin", "--res", "32", option, tmp_path / "x.txt"], 1,
                      "x.txt", "unknown output format '.txt'")
    assert out == ""  # refused before the analysis ran and printed
    _, out = _refused(capsys, ["analyze", "perlin", "--res", "32", option, tmp_path / "file" / "x.png"], 1,
                      "is not a folder")
    assert out == ""
    _, out = _refused(capsys, ["analyze", "perlin", "--res", "32", option, ""], 2, option, "empty")
    assert out == ""
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]


# 4. inspect: an empty grid has no min, max or mean (null, not NaN)

def test_inspect_json_of_an_empty_grid_is_valid_json(tmp_path, capsys):
    w1 = tmp_path / "w1.vdb"
    assert main(["bake", "perlin", "--res", "16", "--sparse", "above", "--cutoff", "100", "-o", str(w1), "-q"]) == 0
    capsys.readouterr()
    assert main(["inspect", str(w1), "--json"]) == 0
    out = capsys.readouterr().out
    assert "NaN" not in out
    (report,) = json.loads(out, parse_constant=lambda c: pytest.fail(f"{c} in the JSON"))
    assert report["active_voxels"] == 0
    assert report["min"] is None and report["max"] is None and report["mean"] is None
    assert report["statistics"] == "no active voxels" and report["histogram"] == []
    assert main(["inspect", str(w1), "-q"]) == 0  # the results-only line says so too, never nan
    line = capsys.readouterr().out.strip()
    assert "nan" not in line and line.endswith("active 0 no statistics (no active voxels)")
    assert main(["analyze", str(tmp_path)]) == 1  # a folder is a folder, for every reader of files
    assert "is a folder, not a file" in capsys.readouterr().err


# 3. synth transfer: the correlation of a constant image is undefined

@pytest.fixture(scope="module")
def images(tmp_path_factory):
    d = tmp_path_factory.mktemp("synth_images")
    rng = np.random.default_rng(0)
    paths = {"ex": d / "ex.png", "ex2": d / "ex2.png", "const": d / "const.png"}
    write_image(paths["ex"], rng.random((32, 32, 3)).astype(np.float32))
    write_image(paths["ex2"], rng.random((32, 32, 3)).astype(np.float32))
    write_image(paths["const"], np.full((32, 32, 3), 0.5, np.float32))
    return paths


@pytest.mark.parametrize("source,target,which", [("ex", "const", "the target"), ("const", "ex", "the output")])
def test_transfer_correlation_of_a_constant_image_is_null(tmp_path, capsys, images, source, target, which):
    out = tmp_path / "tr4.png"
    with _no_warnings():
        code = main(["synth", "transfer", str(images[source]), str(images[target]), "--block", "8",
                     "--passes", "1", "-o", str(out), "--json"])
    assert code == 0
    captured = capsys.readouterr()
    assert "Warning" not in captured.err
    report = json.loads(captured.out, parse_constant=lambda c: pytest.fail(f"{c} in the JSON"))
    assert report["correlation"] is None
    assert report["correlation_reason"] == f"undefined (a constant image: {which})"
    assert out.is_file()


def test_transfer_correlation_is_a_number_otherwise(tmp_path, capsys, images):
    from voxbake.synth.transfer import correlation

    assert main(["synth", "transfer", str(images["ex"]), str(images["ex2"]), "--block", "8", "--passes", "1",
                 "-o", str(tmp_path / "t.png"), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert -1 <= report["correlation"] <= 1 and "correlation_reason" not in report
    a = np.arange(12.0)
    assert correlation(a, 2 * a + 1) == pytest.approx(1.0)
    assert correlation(a, np.full(12, 0.3)) is None


class _no_warnings:
    """Turn every warning inside the block into an error (numpy's divide-by-zero included)."""

    def __enter__(self):
        import warnings

        self._catch = warnings.catch_warnings()
        self._catch.__enter__()
        warnings.simplefilter("error")

    def __exit__(self, *exc):
        self._catch.__exit__(*exc)
        return False


@pytest.mark.parametrize("command", ["pixel", "quilt", "transfer"])
def test_synth_refuses_a_negative_seed(tmp_path, capsys, images, command):
    inputs = [images["ex"], images["ex2"]] if command == "transfer" else [images["ex"]]
    _refused(capsys, ["synth", command, *inputs, "--seed", "-1", "-o", tmp_path / "s.png"], 1,
             "seed = -1", ">= 0")
    assert list(tmp_path.iterdir()) == []


# 7. synth solid: a positional exemplar with all of --x --y --z, and empty paths

SOLID = ["--res", "8", "--levels", "1", "--iterations", "1"]


def test_solid_refuses_an_exemplar_every_axis_overrides(tmp_path, capsys, images):
    ex, ex2 = images["ex"], images["ex2"]
    _refused(capsys, ["synth", "solid", ex, "--x", ex2, "--y", ex2, "--z", ex2, *SOLID, "-o", tmp_path / "s.vdb"],
             2, "EXEMPLAR", "ex.png", "--x, --y and --z")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("argv,option", [(["{ex}", "--x", ""], "--x:"), (["{ex}", "--z", " "], "--z:"),
                                         (["", "--x", "{ex}"], "EXEMPLAR:")])
def test_solid_refuses_empty_exemplar_paths(tmp_path, capsys, images, argv, option):
    argv = [a.format(ex=images["ex"]) for a in argv]
    _refused(capsys, ["synth", "solid", *argv, *SOLID, "-o", tmp_path / "s.vdb"], 2, option, "empty")
    assert list(tmp_path.iterdir()) == []


# A fourth probe (sixteenth pass): the terrain and analysis API, and fields holding inf.
@pytest.mark.parametrize("call, words", [
    (lambda: __import__("voxbake.scene.terrain", fromlist=["x"]).diamond_square("3", 0.5), r"levels = '3' must be an integer"),
    (lambda: __import__("voxbake.scene.terrain", fromlist=["x"]).diamond_square(2.5, 0.5), r"levels = 2\.5"),
    (lambda: __import__("voxbake.scene.terrain", fromlist=["x"]).diamond_square(3, None), r"roughness H = None"),
    (lambda: __import__("voxbake.scene.terrain", fromlist=["x"]).write_terrain(None, "t.ply"), r"terrain must be a Terrain"),
    (lambda: __import__("voxbake.scene.terrain", fromlist=["x"]).Terrain(
        np.arange(3.0), np.arange(4.0), np.zeros((3, 3)), np.zeros((3, 4, 3))), r"terrain height must have shape \(3, 4\)"),
    (lambda: __import__("voxbake.scene.terrain", fromlist=["x"]).Terrain(
        np.arange(3.0), np.arange(3.0), np.full((3, 3), np.nan), np.zeros((3, 3, 3))), r"9 values are not finite"),
    (lambda: __import__("voxbake.analysis.spectrum", fromlist=["x"]).fit_loglog_slope([1, 2, 3], [1, 2]),
     r"x and y must be 1-D and of one length"),
    (lambda: __import__("voxbake.analysis.spectrum", fromlist=["x"]).fit_loglog_slope([2, 2, 2, 2], [1, 2, 3, 4]),
     r"share one x"),
    (lambda: __import__("voxbake.analysis.report", fromlist=["x"]).analyze(np.full((8, 8, 8), np.inf)),
     r"values hold 512 infinite samples"),
    (lambda: __import__("voxbake.analysis.report", fromlist=["x"]).compare_noises("c.png", frequency=math.nan),
     r"frequency = nan must be a positive number"),
])
def test_terrain_and_analysis_api_refusals(tmp_path, monkeypatch, call, words):
    from voxbake.errors import VoxbakeError

    monkeypatch.chdir(tmp_path)
    with pytest.raises(VoxbakeError, match=words):
        call()
    assert list(tmp_path.iterdir()) == []


def test_a_grid_holding_inf_is_named_by_inspect_and_refused_by_analyze(tmp_path, capsys):
    """analyze took an inf voxel for an inactive one and reported a spectrum; inspect's figures
    left it out without a word."""
    from voxbake.openvdb_binding import vdb

    values = np.random.default_rng(1).random((32, 32, 32)).astype(np.float32)
    values[3, 4, 5] = np.inf
    grid = vdb.FloatGrid()
    grid.copyFromArray(values, ijk=(0, 0, 0), tolerance=-1.0)
    grid.name = "density"
    path = tmp_path / "inf.vdb"
    vdb.write(str(path), grids=[grid])
    assert main(["inspect", str(path), "-q"]) == 0
    assert "nonfinite 1" in capsys.readouterr().out
    assert main(["analyze", str(path), "-q"]) == 1
    err = capsys.readouterr().err
    assert err.strip().splitlines()[-1].endswith(
        "grid 'density': 1 of its 32,768 active voxels hold inf or NaN; its spectrum and dimension are not defined")
