"""inspect, list and show, the renderer, and the examples gallery."""

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

from voxbake import Grid, NoiseSpec, bake_dense
from voxbake.analysis.inspect import InspectError, inspect_file
from voxbake.files.pictures import render
from voxbake.bake.bricks import bricks_near_surface
from voxbake.job.model import make_job
from voxbake.job.run import run
from voxbake.domain.mesh import torus
from voxbake.fields.registry import BASES, FRACTALS, NOISE_PARAMS
from voxbake.cli.main import main

REPO = Path(__file__).resolve().parents[1]
GRID = Grid.from_bounds((-1.5, -1.5, -0.5), (1.5, 1.5, 0.5), resolution=64)
SPEC = NoiseSpec(fractal="fbm", octaves=3, frequency=2.0)


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("inspect")
    paths = run(make_job(SPEC, [folder / "d.vdb", folder / "d.exr"], grid=GRID, gradient=True)).paths
    bricks = bricks_near_surface(torus(), GRID, 0.1)
    (sparse,) = run(make_job(SPEC, [folder / "s.vdb"], grid=GRID, mask="band", mesh="torus", band=0.1)).paths
    return {"dense": paths[0], "exr": paths[1], "sparse": sparse, "bricks": bricks}


def test_inspect_dense_vdb(files):
    reports = {r.name: r for r in inspect_file(files["dense"])}
    assert set(reports) == {"density", "gradient"}
    d = reports["density"]
    values = bake_dense(SPEC, GRID).values
    assert d.active_voxels == GRID.voxel_count and d.grid_class == "unknown"
    assert (d.bbox_min, d.bbox_max) == ((0, 0, 0), (63, 63, 21))
    assert d.min == float(values.min()) and d.max == float(values.max())
    assert d.mean == pytest.approx(float(values.astype(np.float64).mean()), abs=1e-6)
    assert sum(d.histogram) == GRID.voxel_count and len(d.bin_edges) == len(d.histogram) + 1
    assert d.origin == pytest.approx(GRID.origin) and d.voxel_size[0] == pytest.approx(GRID.voxel_size)
    assert reports["gradient"].value_type == "vec3s" and reports["gradient"].min > 0
    assert d.metadata["noise"] == "perlin"


def test_inspect_sparse_counts_active_voxels_only(files):
    (d,) = inspect_file(files["sparse"])
    assert d.active_voxels == files["bricks"].voxel_count
    assert sum(d.histogram) == d.active_voxels  # background voxels are not in the statistics
    assert np.isnan(d.values).sum() == d.values.size - d.active_voxels


def test_inspect_exr(files):
    d, g = inspect_file(files["exr"])
    baked = bake_dense(SPEC, GRID, gradient=True)  # the EXR keeps both grids: density, gradient.x .y .z
    assert (d.name, d.value_type, g.name, g.value_type) == ("density", "float", "gradient", "vec3s")
    assert np.array_equal(d.values, baked.values) and np.array_equal(g.values, baked.gradient)
    assert d.grid_class == g.grid_class == "z-slices"


def test_inspect_errors(tmp_path):
    with pytest.raises(InspectError, match="no such file"):
        inspect_file(tmp_path / "none.vdb")
    bad = tmp_path / "bad.vdb"
    bad.write_bytes(b"not a vdb")
    with pytest.raises(InspectError, match="not a readable OpenVDB file"):
        inspect_file(bad)
    txt = tmp_path / "x.txt"
    txt.write_text("")
    with pytest.raises(InspectError, match="unknown format"):
        inspect_file(txt)


@pytest.mark.parametrize("style", ["volume", "iso", "slices"])
def test_render_draws_the_volume(tmp_path, style):
    values = bake_dense(SPEC, GRID).values
    path = render(values, (GRID.voxel_size,) * 3, GRID.origin, tmp_path / f"{style}.png", style=style,
                  window=(320, 240))
    import vtk  # noqa: F401  (pyvista's reader)
    import pyvista

    image = pyvista.read(str(path))
    pixels = np.asarray(image.point_data[image.array_names[0]]).reshape(240, 320, -1)[..., :3]
    assert image.dimensions[:2] == (320, 240)
    # not a blank frame: many pixels differ from the white background
    assert (np.abs(pixels.astype(int) - 255).sum(axis=-1) > 30).mean() > 0.05
    assert [p.name for p in tmp_path.iterdir()] == [f"{style}.png"]


def test_cli_inspect(files, tmp_path, capsys):
    assert main(["inspect", str(files["dense"])]) == 0
    out = capsys.readouterr().out
    assert "density: float, unknown" in out and f"active voxels {GRID.voxel_count:,}" in out
    assert main(["inspect", str(files["sparse"]), "--json"]) == 0
    (report,) = json.loads(capsys.readouterr().out)
    assert report["active_voxels"] == files["bricks"].voxel_count
    png = tmp_path / "i.png"
    assert main(["inspect", str(files["dense"]), "--grid", "density", "--render", str(png),
                 "--style", "iso", "--level", "0.1"]) == 0
    assert png.is_file()
    assert main(["inspect", str(files["dense"]), "--grid", "nope", "--render", str(png)]) == 2
    assert main(["inspect", str(tmp_path / "none.vdb")]) == 1
    assert "no such file" in capsys.readouterr().err
    import os

    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        assert main(["inspect", str(files["dense"]), "--show"]) == 1
        assert "--show needs a display" in capsys.readouterr().err


def test_list_and_show(capsys):
    assert main(["list", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert [n["name"] for n in data["noises"]] == list(BASES)
    assert [f["name"] for f in data["fractals"]] == list(FRACTALS)
    assert [p["name"] for p in data["parameters"]] == [p.name for p in NOISE_PARAMS]
    assert main(["list", "devices"]) == 0
    assert "Portable Computing Language" in capsys.readouterr().out
    assert main(["show", "ridged_multifractal", "--json"]) == 0
    shown = json.loads(capsys.readouterr().out)
    assert {p["name"] for p in shown["parameters"]} >= {"offset", "gain", "octaves"}
    assert main(["show", "perlin"]) == 0
    assert "--octaves" in capsys.readouterr().out
    assert main(["show", "simplex"]) == 2
    assert "unknown name 'simplex'" in capsys.readouterr().err


@pytest.mark.parametrize("command", [["inspect"], ["list"], ["show"], ["analyze"], ["deform"], ["terrain"]])
def test_help_has_example(command, capsys):
    with pytest.raises(SystemExit):
        main(command + ["--help"])
    assert "example" in capsys.readouterr().out


def _load(name):
    spec = importlib.util.spec_from_file_location(name, REPO / "examples" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_inspect_volume_draws_a_file_with_colour_and_vector_grids(tmp_path):
    """inspect_volume.py on a texture's file: its scalar grids three ways, its colour grid as
    slices (volume and iso draw scalars only and are refused for it)."""
    from voxbake import TextureSpec, make_job, run as run_job

    (path,) = run_job(make_job(TextureSpec.create("marble"), [tmp_path / "m.vdb"], resolution=16)).paths
    written = _load("inspect_volume").main([str(path), "--out", str(tmp_path)])
    names = sorted(Path(p).name for p in written)
    assert "m_Cd_slices.png" in names and not any(n.startswith("m_Cd_") and "slices" not in n for n in names)
    assert {"m_density_volume.png", "m_density_iso.png", "m_density_slices.png"} <= set(names)
    assert all(Path(p).stat().st_size > 0 for p in written)



@pytest.mark.parametrize("name,args", [("noise_donut", ["--res", "48"]), ("periodic_cloud", ["--res", "24"]),
                                       ("inspect_volume", ["--res", "24"]), ("gallery", ["--res", "16"]),
                                       ("marble_donut", ["--res", "40"]),
                                       ("fire_animation", ["--frames", "5", "--res", "16"]),
                                       ("usd_scene", ["--res", "32", "--frames", "3"]),
                                       ("rest_pose_demo", ["--frames", "3", "--res", "32"]),
                                       ("brownian", ["--n", "4096", "--compare-size", "32"]),
                                       ("bump_vs_displacement", ["--res", "48"])])
def test_examples_run_and_their_outputs_read_back(tmp_path, name, args):
    module = _load(name)
    assert module.__doc__.strip()  # a title docstring
    written = module.main(args + ["--out", str(tmp_path)])
    assert written and all(Path(p).is_file() for p in written)
    for p in written:
        if Path(p).suffix in (".vdb", ".exr"):
            assert inspect_file(p)[0].active_voxels > 0
