"""Bad input to `voxbake deform` and `voxbake uvbake`: one clear line naming the option, a
non-zero exit (2 for usage errors), no traceback and nothing written; options that do not
apply are refused, empty strings are refused, not taken for "not given"."""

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
