"""Bad input to `voxbake deform` and `voxbake uvbake`: one clear line naming the option, a
non-zero exit (2 for usage errors), no traceback and nothing written; options that do not
apply are refused, empty strings are refused, not taken for "not given"."""

from pathlib import Path

import numpy as np
import pytest

from voxbake.cli.main import main
from voxbake.domain.mesh import torus
from voxbake.errors import ParameterError
from voxbake.fields.textures import TextureSpec
from voxbake.scene.restpose import animate

DEFORM = ["deform", "torus", "--texture", "marble", "--res", "16"]
UVBAKE = ["uvbake", "torus", "--size", "16"]


def refused(capsys, argv, option, code=2):
    """Run `argv`; the exit code is `code` and the one error line names `option`."""
    got = main(argv)
    err = capsys.readouterr().err
    assert got == code, err
    assert "Traceback" not in err
    lines = [line for line in err.splitlines() if "error:" in line]
    assert len(lines) == 1, err
    assert option in lines[0], err
    return lines[0]


@pytest.fixture(scope="module")
def sequence(tmp_path_factory):
    """Two frames of the built-in torus, as PLY meshes of its topology."""
    import pyvista

    from voxbake.domain.mesh import load_mesh

    rest = load_mesh("torus")
    folder = tmp_path_factory.mktemp("sequence")
    faces = np.hstack([np.full((len(rest.triangles), 1), 3), rest.triangles]).ravel()
    paths = []
    for f, scale in enumerate((1.0, 1.1)):
        path = folder / f"frame_{f:04d}.ply"
        pyvista.PolyData(rest.points * scale, faces).save(str(path))
        paths.append(str(path))
    return paths


@pytest.fixture(scope="module")
def volume(tmp_path_factory):
    path = tmp_path_factory.mktemp("volume") / "a.vdb"
    assert main(["bake", "perlin", "--res", "16", "-o", str(path), "-q"]) == 0
    return str(path)


# bug 1: --fps is validated as bake does, finite in (0, 10000]
@pytest.mark.parametrize("fps", ["inf", "nan", "0", "-5", "20000"])
def test_deform_fps_out_of_range(tmp_path, capsys, fps):
    out = tmp_path / "d.usda"
    refused(capsys, DEFORM + ["--frames", "2", "--fps", fps, "-o", str(out)], "--fps")
    assert list(tmp_path.iterdir()) == []


def test_deform_fps_given_is_written(tmp_path, capsys):
    out = tmp_path / "d.usda"
    assert main(DEFORM + ["--frames", "2", "--fps", "30", "-o", str(out), "-q"]) == 0
    assert "framesPerSecond = 30" in out.read_text()


# bug 2: --res below 1 is refused by name (it divided by zero at 0)
@pytest.mark.parametrize("res", ["0", "-4"])
def test_deform_res_below_one(tmp_path, capsys, res):
    argv = ["deform", "torus", "--texture", "marble", "--res", res, "--frames", "2", "--no-render",
            "-o", str(tmp_path / "d")]
    refused(capsys, argv, "--res")
    assert list(tmp_path.iterdir()) == []


def test_animate_refuses_resolution_below_one(tmp_path):
    with pytest.raises(ParameterError, match="resolution"):
        animate(torus(1.0, 0.35, 12), TextureSpec.create("marble"), tmp_path, frames=2, resolution=0, render=False)
    assert list(tmp_path.iterdir()) == []


# bug 3: with --sequence the poses come from the files: --frames, --amount, --deformer do not apply
@pytest.mark.parametrize("extra, option", [(["--frames", "7"], "--frames"), (["--amount", "0.5"], "--amount"),
                                           (["--deformer", "bend"], "--deformer")])
def test_deform_sequence_refuses_deformer_options(tmp_path, capsys, sequence, extra, option):
    out = tmp_path / "s"
    refused(capsys, DEFORM + ["--sequence", *sequence, *extra, "--no-render", "-o", str(out)], option)
    assert not out.exists()


def test_animate_sequence_refuses_frames(tmp_path):
    rest = torus(1.0, 0.35, 12)
    with pytest.raises(ParameterError, match="frames"):
        animate(rest, TextureSpec.create("marble"), tmp_path, sequence=[rest, rest], frames=7, resolution=16,
                render=False)
    assert list(tmp_path.iterdir()) == []


# bug 4: --fps applies to the USD stage only
@pytest.mark.parametrize("fps", ["30", "-5"])
def test_deform_fps_without_a_stage(tmp_path, capsys, fps):
    out = tmp_path / "d"
    refused(capsys, DEFORM + ["--frames", "2", "--no-render", "--fps", fps, "-o", str(out)], "--fps")
    assert not out.exists()


# bug 5: --no-render applies to a folder output only (a stage alone gets no pictures)
def test_deform_no_render_without_a_folder(tmp_path, capsys):
    refused(capsys, DEFORM + ["--frames", "2", "--no-render", "-o", str(tmp_path / "nr.usda")], "--no-render")
    assert list(tmp_path.iterdir()) == []


def test_deform_empty_output(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)  # "" was the current folder
    refused(capsys, DEFORM + ["--frames", "2", "--no-render", "-o", ""], "-o")
    assert list(tmp_path.iterdir()) == []


def test_deform_bad_amount_is_refused_before_the_bake(tmp_path, capsys):
    out = tmp_path / "d"
    refused(capsys, DEFORM + ["--frames", "2", "--amount", "nan", "--no-render", "-o", str(out)], "amount", code=1)
    assert not out.exists()  # no texture.vdb of a run that was bound to fail


# bug 6: --volume opens no device: --device does not apply
def test_uvbake_volume_refuses_device(tmp_path, capsys, volume):
    out = tmp_path / "uv.png"
    refused(capsys, UVBAKE + ["--volume", volume, "--device", "nosuchdevice", "-o", str(out)], "--device")
    assert not out.exists()


# bug 7: an empty --colormap is refused for a noise as for a texture
@pytest.mark.parametrize("texture", ["perlin", "marble"])
def test_uvbake_empty_colormap(tmp_path, capsys, texture):
    out = tmp_path / "uv.png"
    refused(capsys, UVBAKE + ["--texture", texture, "--colormap", "", "-o", str(out)], "--colormap")
    assert not out.exists()


def test_uvbake_empty_colormap_with_volume(tmp_path, capsys, volume):
    out = tmp_path / "uv.png"
    refused(capsys, UVBAKE + ["--volume", volume, "--colormap", "", "-o", str(out)], "--colormap")
    assert not out.exists()


# bug 8: empty paths are refused by name, not taken for "not given"
@pytest.mark.parametrize("extra, option", [
    (["--volume", ""], "--volume"),
    (["--texture", "marble", "--rest", ""], "--rest"),
    (["--texture", "marble", "--normal-map", ""], "--normal-map"),
])
def test_uvbake_empty_paths(tmp_path, capsys, extra, option):
    out = tmp_path / "uv.png"
    refused(capsys, UVBAKE + extra + ["-o", str(out)], option)
    assert not out.exists()


# A fourth probe (sixteenth pass): damaged mesh inputs, names taken by folders, absurd counts.
QUAD = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"


@pytest.mark.parametrize("faces, words", [
    ("f 1/1 2/2 3/3\nf 1/1 3/3 4/5\n", "a face refers to texture coordinate 5, the file has 4"),
    ("f 1/1 2/2 3\n", "line 9: a face with texture coordinates at some corners only"),
    ("f 1/1/1 2/2/1 3/3/1\n", "a face refers to normal 1, the file has 0"),
    ("f 1/-5 2/2 3/3\n", "line 9: vt reference -5 outside the 4 vt lines before it"),
    ("f 1/0 2/2 3/3\n", "line 9: vt reference 0 (they count from 1)"),
])
def test_obj_texture_and_normal_references_are_checked(tmp_path, capsys, faces, words):
    """VTK's OBJ reader took a vt reference past the list from memory it never wrote (UVs that
    changed from run to run, a PNG written with exit 0), and gave faces without vt (-1, -1)."""
    mesh = tmp_path / "m.obj"
    mesh.write_text(QUAD + faces)
    out = tmp_path / "o" / "x.png"
    line = refused(capsys, ["uvbake", str(mesh), "--texture", "marble", "--size", "16", "-o", str(out)],
                   "cannot read mesh", code=1)
    assert words in line
    assert not out.parent.exists()


def test_obj_faces_without_texture_coordinates_beside_faces_with_them(tmp_path, capsys):
    """Valid OBJ (an object without a UV map beside one with it): the geometry is read and the
    UVs left out, which uvbake names; VTK gave those faces UV (-1, -1)."""
    from voxbake.domain.mesh import load_mesh

    mesh = tmp_path / "m.obj"
    mesh.write_text(QUAD + "f 1/1 2/2 3/3\nf 1//1 3//1 4//1\nvn 0 0 1\n")
    read = load_mesh(mesh)
    assert read.uv is None and len(read.triangles) == 2
    assert read.uv_note == "1 of its 2 faces has no texture coordinates (line 10 first): give every face its vt references"
    refused(capsys, ["uvbake", str(mesh), "--texture", "marble", "--size", "16", "-o", str(tmp_path / "x.png")],
                   "m.obj: 1 of its 2 faces has no texture coordinates", code=1)
    assert not (tmp_path / "x.png").exists()


def test_usd_mesh_inputs_damaged_empty_or_with_negative_indices(tmp_path, capsys):
    good = ('#usda 1.0\ndef Mesh "m" {{\n  int[] faceVertexCounts = [3, 3]\n'
            '  int[] faceVertexIndices = [0, 1, 2, 0, {i}, 3]\n'
            '  point3f[] points = [(0, 0, 0), (1, 0, 0), (1, 1, 0), ({x}, 1, 0)]\n}}\n')
    cases = {"empty.usda": ("", "the file is empty"), "garbage.usda": ("not usd at all\n", "damaged or not USD"),
             "negative.usda": (good.format(i=-2, x=0), "face vertex counts and indices do not agree"),
             "inf.usda": (good.format(i=2, x="inf"), "points or transform that are not finite numbers")}
    for name, (text, words) in cases.items():
        (tmp_path / name).write_text(text)
        line = refused(capsys, DEFORM[:1] + [str(tmp_path / name)] + DEFORM[2:] + ["--frames", "2", "-o",
                                                                                 str(tmp_path / "out")],
                       words, code=1)
        assert "cannot read mesh" in line or "/m:" in line
    crate = tmp_path / "cut.usdc"
    from pxr import Usd, UsdGeom
    stage = Usd.Stage.CreateNew(str(tmp_path / "whole.usdc"))
    UsdGeom.Mesh.Define(stage, "/m").CreatePointsAttr([(0, 0, 0), (1, 0, 0), (0, 1, 0)])
    stage.Save()
    crate.write_bytes((tmp_path / "whole.usdc").read_bytes()[:300])
    line = refused(capsys, UVBAKE[:1] + [str(crate)] + UVBAKE[2:] + ["--texture", "marble", "-o",
                                                                      str(tmp_path / "x.png")], "cut.usdc", code=1)
    assert "cannot read mesh (damaged or not USD:" in line
    assert not (tmp_path / "out").exists() and not (tmp_path / "x.png").exists()


def test_deform_checks_every_frame_name_before_the_bake(tmp_path, capsys):
    """A frame's name taken by a folder failed after texture.vdb and the frames before it."""
    (tmp_path / "frame_0001.png").mkdir()
    refused(capsys, DEFORM + ["--frames", "2", "-o", str(tmp_path)], "frame_0001.png: is a folder", code=1)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["frame_0001.png"]
    with pytest.raises(ParameterError, match=r"frames = 100000001 must be an integer in 2\.\.100,000"):
        animate(torus(1.0, 0.35, 8), TextureSpec.create("marble"), tmp_path, frames=100_000_001)
    refused(capsys, DEFORM + ["--frames", "100001", "-o", str(tmp_path)], "--frames 100001: must be an integer in 2..100,000")


def test_uvbake_volume_cut_short_and_an_overflowing_height_scale(tmp_path, capsys, volume):
    cut = tmp_path / "cut.vdb"
    cut.write_bytes(Path(volume).read_bytes()[:1000])
    line = refused(capsys, UVBAKE + ["--volume", str(cut), "-o", str(tmp_path / "c.png")], "cut.vdb", code=1)
    assert "not a readable OpenVDB file (truncated: grid 'density' needs bytes up to" in line
    line = refused(capsys, UVBAKE + ["--texture", "marble", "--normal-map", str(tmp_path / "n.exr"),
                                     "--height-scale", "1e300", "-o", str(tmp_path / "c.png")], "height scale", code=1)
    assert "the bent normal's length overflows at some texels" in line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cut.vdb"]
