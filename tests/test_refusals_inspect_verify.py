"""Defects a hostile-input probe found in the .vdb write verifier and in `voxbake inspect`:
valid files refused as damaged after the whole bake (a UTF-8 grid name, a header past 64 KiB,
a grid name past 4 KiB), statistics of values near float32's limit reported as "no finite
values", a blank picture written with exit 0 when VTK could not draw the volume, and
multi-channel EXRs read as one vector grid "volume"."""

import math
import warnings

import numpy as np
import pytest

from voxbake import Grid, VolumeGrid, write_vdb
from voxbake.analysis.inspect import inspect_file
from voxbake.cli.main import main
from voxbake.errors import OutputError
from voxbake.files.atomic import IncompleteFile
from voxbake.files.exr import write_exr
from voxbake.files import pictures
from voxbake.files.verify import read_vdb_descriptors, vdb_verifier
from voxbake.openvdb_binding import vdb
import conftest

GRID = Grid.from_bounds((0, 0, 0), (1, 1, 1), resolution=4)
ONES = np.ones((4, 4, 4), np.float32)


def refused(capsys, argv, *words, code=1):
    """As conftest's, and the error line is all of stderr (after the usage for a usage error)."""
    return conftest.refused(capsys, argv, *words, code=code, alone=True)


def cut(path, size, tmp_path):
    out = tmp_path / f"cut{size}.vdb"
    out.write_bytes(path.read_bytes()[:size])
    return out


def accepted(path, names):
    vdb_verifier(names)(path)  # raises IncompleteFile on a file it takes for damaged
    return read_vdb_descriptors(path)[0]


# 1. The .vdb verifier


def test_a_utf8_grid_name_is_read_back_as_written(tmp_path, capsys):
    path = write_vdb(tmp_path / "e.vdb", [VolumeGrid("é", ONES, GRID)])
    assert [d.name for d in accepted(path, ["é"])] == ["é"]
    assert main(["bake", "perlin", "--res", "4", "--grid-name", "dénsité", "-o", str(tmp_path / "u.vdb"), "-q"]) == 0
    assert [d.name for d in accepted(tmp_path / "u.vdb", ["dénsité"])] == ["dénsité"]
    # a name that is not UTF-8 (same length: the offsets stay right) is damage, one line
    bad = tmp_path / "bad.vdb"
    bad.write_bytes(path.read_bytes().replace("é".encode(), b"\xff\xfe"))
    with pytest.raises(IncompleteFile, match="not UTF-8"):
        read_vdb_descriptors(bad)
    capsys.readouterr()
    refused(capsys, ["inspect", bad], str(bad), "not UTF-8")


def test_a_header_past_64_kib_is_read_to_its_end(tmp_path):
    colormap = [[k / 3000, 0.123456, 0.234567, 0.345678] for k in range(3001)]  # a long preset
    path = write_vdb(tmp_path / "big.vdb", [VolumeGrid("density", ONES, GRID)], {"colormap": colormap})
    (d,) = accepted(path, ["density"])
    assert d.grid_pos > 1 << 16
    with pytest.raises(IncompleteFile, match="truncated: the file ends at byte 70,000 inside its header"):
        read_vdb_descriptors(cut(path, 70_000, tmp_path))
    with pytest.raises(IncompleteFile, match="truncated: grid 'density' needs bytes"):
        read_vdb_descriptors(cut(path, d.end_pos - 10, tmp_path))


def test_grid_names_past_4_kib_are_read_whole(tmp_path):
    names = ["n" * 4096, "m" * 5000]
    path = write_vdb(tmp_path / "long.vdb", [VolumeGrid(n, ONES, GRID) for n in names])
    first, second = accepted(path, names)
    assert [first.name, second.name] == names
    with pytest.raises(IncompleteFile, match="ends inside grid 2's descriptor"):
        read_vdb_descriptors(cut(path, first.end_pos + 3000, tmp_path))


# 2. Statistics of values near float32's limit


def _float_grid(path, values, name="density"):
    g = vdb.FloatGrid() if values.ndim == 3 else vdb.Vec3SGrid()
    g.name = name
    g.copyFromArray(values)
    vdb.write(str(path), grids=[g])
    return path


def test_statistics_of_values_up_to_3e38_are_finite_and_warn_nothing(tmp_path, capsys):
    values = (np.random.default_rng(5).random((8, 8, 8)) * 3e38).astype(np.float32)
    path = _float_grid(tmp_path / "huge.vdb", values)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # numpy's overflow in reduce
        (r,) = inspect_file(path)
    exact = math.fsum(float(v) for v in values.ravel()) / values.size
    assert r.has_statistics and r.mean == pytest.approx(exact, rel=1e-12)
    assert (r.min, r.max) == (float(values.min()), float(values.max()))
    assert sum(r.histogram) == values.size and all(math.isfinite(e) for e in r.bin_edges)
    assert main(["inspect", str(path), "--json"]) == 0
    out, err = capsys.readouterr()
    assert err == "" and '"mean": null' not in out
    # vectors of such components: their lengths pass float32's limit, and are still finite
    vectors = _float_grid(tmp_path / "vec.vdb", np.full((2, 2, 2, 3), 3e38, np.float32), "v")
    (v,) = inspect_file(vectors)
    assert v.has_statistics and v.max == pytest.approx(3e38 * math.sqrt(3), rel=1e-6)
    # a constant that numpy's +-0.5 widening of the histogram does not move
    (c,) = inspect_file(_float_grid(tmp_path / "c.vdb", np.full((2, 2, 2), 1e20, np.float32)))
    assert c.mean == float(np.float32(1e20)) and np.all(np.diff(c.bin_edges) > 0)


# 3. A volume longer than the renderer takes


def test_a_volume_past_the_3d_texture_limit_is_refused_before_drawing(tmp_path, capsys):
    limit = pictures.volume_texture_limit()
    if limit is None:
        pytest.skip("OpenGL does not say its MAX_3D_TEXTURE_SIZE here")
    g = vdb.FloatGrid()
    g.name = "density"
    g.getAccessor().setValueOn((0, 0, 0), 1.0)
    g.getAccessor().setValueOn((limit, 0, 0), 1.0)
    path = tmp_path / "far.vdb"
    vdb.write(str(path), grids=[g])
    png = tmp_path / "far.png"
    err = refused(capsys, ["inspect", path, "--render", png], "grid 'density'", f"{limit + 1:,} x 1 x 1 voxels",
                  f"at most {limit:,}")
    assert "MAX_3D_TEXTURE_SIZE" in err and sorted(p.name for p in tmp_path.iterdir()) == ["far.vdb"]
    assert main(["inspect", str(path), "--render", str(png), "--style", "slices", "-q"]) == 0  # slices draw it


def test_vtk_errors_while_drawing_refuse_the_picture(tmp_path, monkeypatch, capfd):
    """Where the limit cannot be asked, VTK's own error during the render refuses it."""
    monkeypatch.setattr(pictures, "volume_texture_limit", lambda: None)
    values = np.full((20000, 1, 1), np.nan, np.float32)  # past every GPU's limit (16384)
    values[0] = values[-1] = 1.0
    with pytest.raises(OutputError, match=r"p\.png: VTK could not draw grid 'density' \(vtkVolumeTexture: "
                                          r"Invalid texture dimensions .*\); nothing was written"):
        pictures.render(values, (1, 1, 1), (0, 0, 0), tmp_path / "p.png", style="volume", name="density")
    assert list(tmp_path.iterdir()) == []
    out, err = capfd.readouterr()
    assert out == "" and err == ""  # VTK's lines (its log, std::cerr) are not printed


# 4. Multi-channel EXRs


@pytest.fixture(scope="module")
def baked(tmp_path_factory):
    folder = tmp_path_factory.mktemp("exr")
    base = ["bake", "--res", "8", "-q"]
    assert main([*base[:1], "marble", *base[1:], "-o", str(folder / "m.exr"), "-o", str(folder / "m.vdb")]) == 0
    assert main([*base[:1], "perlin", "--gradient", *base[1:], "-o", str(folder / "g.exr")]) == 0
    assert main([*base[:1], "perlin", *base[1:], "--exr-layout", "atlas", "-o", str(folder / "p.exr")]) == 0
    return folder


def test_an_exr_holds_the_grids_of_its_vdb(baked):
    exr, vol = inspect_file(baked / "m.exr"), inspect_file(baked / "m.vdb")
    assert [(r.name, r.value_type) for r in exr] == [(r.name, r.value_type) for r in vol] == \
        [("Cd", "vec3s"), ("density", "float"), ("pattern", "float")]
    for e, v in zip(exr, vol):
        assert np.array_equal(e.values, v.values) and (e.min, e.max, e.mean) == (v.min, v.max, v.mean)
    assert exr[0].metadata == {"layout": "z-slices", "channels": "R G B"}
    density, gradient = inspect_file(baked / "g.exr")
    assert (gradient.name, gradient.value_type, gradient.values.shape) == ("gradient", "vec3s", (8, 8, 8, 3))
    assert gradient.metadata["channels"] == "gradient.x gradient.y gradient.z"
    (single,) = inspect_file(baked / "p.exr")  # one channel: one float grid, as before but named
    assert (single.name, single.value_type, single.grid_class, single.values.ndim) == ("density", "float", "atlas", 3)


def test_exr_channels_not_in_a_whole_group_are_scalars(tmp_path):
    values = np.random.default_rng(1).random((4, 4, 4, 4)).astype(np.float32)
    path = write_exr(tmp_path / "x.exr", values, GRID, channel_names=["R", "G", "v.x", "v.y"])
    assert [(r.name, r.value_type) for r in inspect_file(path)] == \
        [("R", "float"), ("G", "float"), ("v.x", "float"), ("v.y", "float")]
    (y,) = inspect_file(write_exr(tmp_path / "y.exr", values[..., 0], GRID))
    assert (y.name, y.value_type) == ("Y", "float")


def test_inspect_draws_an_exr_grid_by_name(baked, tmp_path, capsys):
    for argv in ([], ["--grid", "density"]):  # the default was drawn as an RGB array of 5 channels
        png = tmp_path / f"m{len(argv)}.png"
        assert main(["inspect", str(baked / "m.exr"), *argv, "--render", str(png), "-q"]) == 0
        assert png.is_file()
    assert capsys.readouterr().err == ""


def test_inspect_and_analyze_take_an_exr_scalar_grid(baked, tmp_path, capsys, monkeypatch):
    import voxbake.cli.inspect as command

    drawn = []
    monkeypatch.setattr(command, "render", lambda values, *a, **k: drawn.append((values.shape, k)))
    assert main(["inspect", str(baked / "g.exr"), "--render", str(tmp_path / "g.png"), "-q"]) == 0
    # density, not density and gradient drawn as one RGBA volume
    ((shape, options),) = drawn
    assert shape == (8, 8, 8) and options["name"] == "density" and options["style"] == "volume"
    # analyze finds the scalar grid (an 8^3 grid is then too small to analyse, a usage error)
    refused(capsys, ["analyze", baked / "m.exr", "--grid", "density"], "too small to analyse", code=2)
    refused(capsys, ["analyze", baked / "m.exr"], "too small to analyse", code=2)
    refused(capsys, ["analyze", baked / "m.exr", "--grid", "Cd"], "no scalar grid 'Cd'", code=2)
