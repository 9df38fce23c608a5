"""Paths and files a command is given: an output over one of its inputs or given twice, odd
inputs (a pipe, an emptied preset, a file named like a texture, a huge or non-finite image or
volume), links that lead nowhere, and what a failed write leaves (nothing, not even the folders
it made). Each is one line naming the problem, a non-zero exit, and no file changed or left."""

import os
import stat

import numpy as np
import pytest
from PIL import Image

from voxbake.cli.main import main
from voxbake.errors import OutputError
from voxbake.openvdb_binding import vdb
from conftest import refused


@pytest.fixture
def image(tmp_path):
    path = tmp_path / "ex.png"
    rng = np.random.default_rng(3)
    Image.fromarray((rng.random((24, 24, 3)) * 255).astype(np.uint8)).save(path)
    return path


def _vdb(path, value, lo=0, n=4, voxel=1.0):
    """A float grid `density` of n^3 active voxels of `value` from voxel lo (copyFromArray keeps
    no NaN active: a NaN is never within its tolerance of the background)."""
    grid = vdb.FloatGrid()
    access = grid.getAccessor()
    for ijk in np.ndindex(n, n, n):
        access.setValueOn(tuple(int(i) + lo for i in ijk), float(value))
    grid.name = "density"
    grid.transform = vdb.createLinearTransform(voxelSize=voxel)
    vdb.write(str(path), grids=[grid])
    return path


# an output over an input: the input was replaced by the result (exit 0)

@pytest.mark.parametrize("argv", [
    ["synth", "quilt", "{ex}", "--size", "32", "--block", "8", "-o", "{ex}"],
    ["synth", "pixel", "{ex}", "--size", "8", "-o", "{ex}"],
    ["synth", "transfer", "{keep}", "{ex}", "--passes", "1", "-o", "{ex}"],
])
def test_a_synthesis_never_overwrites_its_exemplar(tmp_path, capsys, image, argv):
    keep = tmp_path / "keep.png"
    keep.write_bytes(image.read_bytes())
    before = image.read_bytes()
    refused(capsys, [a.format(ex=image, keep=keep) for a in argv], "would overwrite the input")
    assert image.read_bytes() == before


def test_deform_never_overwrites_its_mesh(tmp_path, capsys):
    folder = tmp_path / "d"
    assert main(["terrain", "--res", "9", "-o", str(folder / "frame_0000.ply"), "-q"]) == 0
    mesh = folder / "frame_0000.ply"
    before = mesh.read_bytes()
    refused(capsys, ["deform", mesh, "--texture", "marble", "--frames", "2", "--res", "12", "--no-render",
                     "-o", folder], "frame_0000.ply", "would overwrite the input")
    assert mesh.read_bytes() == before and sorted(p.name for p in folder.iterdir()) == ["frame_0000.ply"]


def test_a_saved_job_may_update_its_preset_once_the_bake_has_worked(tmp_path, capsys):
    """The preset is read whole before the bake and the job saved after it: `--save-job` over
    the preset updates it; a bake that fails leaves it as it was."""
    from voxbake.job.presets import load_job

    preset = tmp_path / "p.toml"
    text = f'[noise]\nnoise = "perlin"\n[grid]\nresolution = 8\n[output]\nfiles = ["{tmp_path / "p.vdb"}"]\n'
    preset.write_text(text)
    refused(capsys, ["bake", preset, "--res", "100000", "--save-job", preset], "a dense bake of")
    assert preset.read_text() == text
    assert main(["bake", str(preset), "--seed", "5", "--save-job", str(preset), "-q"]) == 0
    assert load_job(preset).field.seed == 5 and (tmp_path / "p.vdb").is_file()


# an output given twice: written twice, or one output silently lost

@pytest.mark.parametrize("argv, name", [
    (["bake", "perlin", "--res", "8", "-o", "x.vdb", "-o", "./x.vdb"], "x.vdb"),
    (["bake", "fire", "--res", "8", "--frames", "1-3", "-o", "f_####.vdb", "-o", "f_$F4.vdb"], "f_0001.vdb"),
    (["terrain", "--res", "9", "-o", "t.exr", "--normal-map", "t.exr"], "t.exr"),
    (["analyze", "perlin", "--res", "32", "--plot", "a.png", "--compare", "a.png"], "a.png"),
])
def test_an_output_given_twice_is_refused(tmp_path, monkeypatch, capsys, argv, name):
    monkeypatch.chdir(tmp_path)
    refused(capsys, argv, name, "given twice")
    assert list(tmp_path.iterdir()) == []


# inputs that are not what they look like

def test_a_file_named_like_a_texture_is_not_a_preset(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "marble").touch()  # it baked the defaults (a Perlin density) as an empty preset
    assert main(["bake", "marble", "--res", "8", "-o", "m.vdb", "-q"]) == 0
    names = {m.name for m in vdb.readAllGridMetadata(str(tmp_path / "m.vdb"))}
    assert names == {"density", "Cd", "pattern"}


def test_an_empty_preset_is_refused(tmp_path, capsys):
    for text in ("", "# only a comment\n"):
        (tmp_path / "e.toml").write_text(text)
        refused(capsys, ["bake", tmp_path / "e.toml", "-o", tmp_path / "e.vdb"], "e.toml", "the preset is empty")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["e.toml"]


def test_a_pipe_or_a_device_is_no_preset(tmp_path, capsys):
    fifo = tmp_path / "f.toml"
    os.mkfifo(fifo)  # the read blocked for ever
    refused(capsys, ["bake", fifo, "-o", tmp_path / "x.vdb"], "f.toml", "not a regular file")
    (tmp_path / "z.toml").symlink_to("/dev/zero")  # the read filled the memory
    refused(capsys, ["bake", tmp_path / "z.toml", "-o", tmp_path / "x.vdb"], "z.toml", "not a regular file")
    big = tmp_path / "big.toml"
    big.write_text("# " + "x" * (1 << 20) + "\n")
    refused(capsys, ["bake", big, "-o", tmp_path / "x.vdb"], "big.toml", "is not a preset")
    assert not (tmp_path / "x.vdb").exists()
    assert stat.S_ISFIFO(fifo.stat().st_mode)


def test_an_image_past_the_pixel_cap_is_refused_before_it_is_decoded(tmp_path, capsys):
    huge = tmp_path / "huge.png"
    Image.new("L", (4100, 4100)).save(huge)  # 16.8 megapixels, a few KB of PNG
    refused(capsys, ["synth", "quilt", huge, "--size", "16", "-o", tmp_path / "q.png"], "4100 x 4100 pixels",
            "downscale")
    assert not (tmp_path / "q.png").exists()


def test_a_sigma_whose_square_underflows_is_refused(tmp_path, capsys, image):
    refused(capsys, ["synth", "pixel", image, "--size", "8", "--sigma", "1e-160", "-o", tmp_path / "o.png"],
            "sigma", "[0.01, 1000]")


def test_a_plane_of_float32_points_that_collapse_is_refused(tmp_path, capsys):
    refused(capsys, ["terrain", "--res", "9", "--size", "1e-320", "-o", tmp_path / "t.obj"], "size", "float32")
    refused(capsys, ["terrain", "--res", "9", "--size", "1e308", "-o", tmp_path / "t.obj"], "size", "float32")
    assert list(tmp_path.iterdir()) == []


def test_an_upper_case_suffix_writes_its_file_and_nothing_beside_it(tmp_path):
    assert main(["terrain", "--res", "9", "-o", str(tmp_path / "t.PLY"), "-q"]) == 0
    assert [p.name for p in tmp_path.iterdir()] == ["t.PLY"]  # pyvista had written .t.PLY.*.part.PLY.ply


# grids of NaN and inf voxels: no NaN map, no NaN report, no crash

@pytest.mark.parametrize("value", [np.nan, np.inf])
def test_a_volume_without_finite_values(tmp_path, capsys, value):
    path = _vdb(tmp_path / "v.vdb", value)
    assert main(["inspect", str(path)]) == 0
    assert "no finite values" in capsys.readouterr().out
    refused(capsys, ["inspect", path, "--render", tmp_path / "r.png"], "no finite values")
    refused(capsys, ["analyze", path], "no finite values", "64 active voxels")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["v.vdb"]


def test_a_uv_map_of_a_nan_volume_is_refused(tmp_path, capsys):
    _vdb(tmp_path / "nan.vdb", np.nan, lo=-6, n=12, voxel=0.25)  # around the unit sphere
    refused(capsys, ["uvbake", "sphere", "--volume", tmp_path / "nan.vdb", "--size", "16", "-o", tmp_path / "u.exr"],
            "NaN or inf", "a map needs finite values")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["nan.vdb"]


# folders: links that lead nowhere, a path past PATH_MAX, folders a failed write made

@pytest.mark.parametrize("link", ["nowhere", "self"])
def test_an_output_through_a_broken_link_is_refused_before_any_file(tmp_path, monkeypatch, capsys, link):
    monkeypatch.chdir(tmp_path)
    os.symlink("self" if link == "self" else "nowhere", "d")
    refused(capsys, ["bake", "perlin", "--res", "8", "-o", "good.vdb", "-o", "d/x.vdb"], "symbolic link")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d"]  # good.vdb was written first


def test_a_path_past_path_max_is_one_line(tmp_path, capsys):
    deep = os.path.join(str(tmp_path), *(["a" * 200] * 25), "x.vdb")  # every name short, the path 5 KB
    refused(capsys, ["bake", "perlin", "--res", "8", "-o", deep], "cannot write there")


def test_a_failed_write_removes_the_folders_it_made(tmp_path):
    from voxbake.files.atomic import atomic_output

    target = tmp_path / "a" / "b" / "x.vdb"
    with pytest.raises(OutputError, match="the writer wrote nothing"):
        with atomic_output(target):
            pass  # a writer that wrote nothing
    assert list(tmp_path.iterdir()) == []
    (tmp_path / "a").mkdir()
    (tmp_path / "a" / "keep").touch()
    with pytest.raises(OutputError):
        with atomic_output(target):
            pass
    assert sorted(p.name for p in (tmp_path / "a").iterdir()) == ["keep"]  # its own folder b only


# a job that fails leaves no preset of itself; a dry run checks what it would bake

def test_a_failed_bake_saves_no_job_and_a_dry_run_checks_the_grid(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("VOXBAKE_DEVICE", "no such device")
    refused(capsys, ["bake", "perlin", "--res", "8", "-o", tmp_path / "x.vdb", "--save-job", tmp_path / "j.toml"],
            "no such device")
    monkeypatch.delenv("VOXBAKE_DEVICE")
    refused(capsys, ["bake", "perlin", "--res", "100000", "-o", tmp_path / "x.vdb", "--dry-run"], "host memory")
    assert list(tmp_path.iterdir()) == []


def test_unknown_arguments_point_to_the_commands_usage(capsys):
    assert main(["show", "marble", "extra"]) == 2
    usage, error = capsys.readouterr().err.strip().splitlines()
    assert usage == "usage: voxbake show ... (run 'voxbake show --help' for its options)"
    assert error == "voxbake show: error: unrecognized arguments: extra"


@pytest.mark.parametrize("argv, suffix", [
    (["synth", "quilt", "{}", "-o", "q.png"], ".png"), (["inspect", "{}"], ".vdb"),
    (["bake", "perlin", "--res", "8", "--shape", "{}", "-o", "s.vdb"], ".ply"),
    (["uvbake", "torus", "--volume", "{}", "-o", "u.png"], ".vdb"),
])
def test_a_pipe_as_an_input_is_named_so(tmp_path, monkeypatch, capsys, argv, suffix):
    """A pipe (or device) where a file is read is "not a regular file", not "no such file"."""
    monkeypatch.chdir(tmp_path)
    os.mkfifo(f"in{suffix}")
    refused(capsys, [f"in{suffix}" if a == "{}" else a for a in argv], f"in{suffix}", "not a regular file")
    assert [p.name for p in tmp_path.iterdir()] == [f"in{suffix}"]


def test_more_outputs_over_inputs(tmp_path, monkeypatch, capsys, image):
    """The inputs each command checks its outputs against, where a suffix lets them meet."""
    monkeypatch.chdir(tmp_path)
    from voxbake.synth.images import write_image

    write_image("ex.exr", np.full((24, 24), 0.5, np.float32))
    before = (tmp_path / "ex.exr").read_bytes()
    refused(capsys, ["synth", "solid", "ex.exr", "--res", "8", "-o", "s.vdb", "-o", "ex.exr"], "would overwrite")
    assert (tmp_path / "ex.exr").read_bytes() == before
    refused(capsys, ["synth", "analogy", image, image, "ex.exr", "-o", "ex.exr"], "would overwrite the input")
    assert main(["deform", "torus", "--texture", "marble", "--frames", "2", "--res", "8", "-o", "t.usda"]) == 0
    refused(capsys, ["bake", "perlin", "--res", "8", "--shape", "t.usda", "-o", "x.vdb", "-o", "t.usda"],
            "would overwrite the input")


def test_two_names_of_one_file_through_a_linked_folder(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "real").mkdir()
    os.symlink("real", "alias")
    refused(capsys, ["bake", "perlin", "--res", "8", "-o", "real/x.vdb", "-o", "alias/x.vdb"], "given twice",
            "real/x.vdb")
    assert list((tmp_path / "real").iterdir()) == []


def test_the_image_cap_holds_for_exr_and_not_for_reading_back_an_output(tmp_path):
    import OpenEXR

    from voxbake.errors import ParameterError
    from voxbake.synth.images import read_image

    big = tmp_path / "big.exr"
    OpenEXR.File({"compression": OpenEXR.ZIP_COMPRESSION}, {"Y": np.zeros((4100, 4100), np.float32)}).write(str(big))
    with pytest.raises(ParameterError, match="^[^(]*4100 x 4100 pixels is more than"):  # one message, not nested
        read_image(big)
    assert read_image(big, max_pixels=None).shape == (4100, 4100, 1)  # quilt reads its own output back so


def test_synth_device_before_and_after_the_method_is_one_option(tmp_path, capsys, image):
    assert main(["synth", "--device", "0", "quilt", str(image), "-o", str(tmp_path / "q.png"), "--device", "0"]) == 2
    usage, error = capsys.readouterr().err.strip().splitlines()
    assert usage.startswith("usage: voxbake synth quilt ... ")
    assert error == "voxbake synth quilt: error: --device is given twice; give it once"
    assert not (tmp_path / "q.png").exists()


def test_a_frame_name_taken_by_a_folder_is_refused_before_the_first_frame(tmp_path, capsys):
    """Only the first frame's name was checked: a later frame's taken by a folder failed after
    the frames before it were written."""
    (tmp_path / "f_0002.vdb").mkdir()
    refused(capsys, ["bake", "perlin", "--res", "8", "--frames", "1-3", "-o", str(tmp_path / "f_####.vdb")],
            "f_0002.vdb: is a folder")
    assert [p.name for p in tmp_path.iterdir()] == ["f_0002.vdb"]
