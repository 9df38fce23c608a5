"""Bad input to `voxbake bake` and `voxbake inspect` found by a probe: options that did not apply
and were ignored because their value equalled the default, --fps without frames, empty strings
taken for "not given", --band filed under the wrong section, a dry run that did not save its
job, an explicit --style swapped for another, a folder called "no such file", and an unwritable
output folder found only after the first output was written. Each case: one line naming the
option, no traceback, a non-zero exit and no file written."""

import tomllib
from pathlib import Path

import pytest

from voxbake.cli.main import main

RES = ["--res", "8"]
SHAPE_PRESET = ('[noise]\nnoise = "perlin"\n[grid]\nresolution = 8\n[shape]\nmesh = "torus"\n'
                '[output]\nfiles = ["sh.vdb"]\n')


def refused(capsys, argv, code, *words):
    """Run the CLI; it exits `code` with one line on stderr naming each of `words`."""
    got = main([str(a) for a in argv])
    err = capsys.readouterr().err
    assert got == code, err
    assert "Traceback" not in err, err
    lines = [line for line in err.splitlines() if ": error: " in line]  # (a usage error prints the usage first)
    assert len(lines) == 1 and (code == 2 or err.strip() == lines[0]), err
    for w in words:
        assert w in lines[0], err
    return lines[0]


@pytest.fixture(scope="module")
def perlin_vdb(tmp_path_factory):
    path = tmp_path_factory.mktemp("inspected") / "a.vdb"
    assert main(["bake", "perlin", *RES, "-o", str(path), "-q"]) == 0
    return path


@pytest.fixture(scope="module")
def marble_vdb(tmp_path_factory):
    path = tmp_path_factory.mktemp("inspected") / "mc.vdb"
    assert main(["bake", "marble", *RES, "-o", str(path), "-q"]) == 0
    return path


# 1. an explicit value equal to the default is refused where the option does not apply

@pytest.mark.parametrize("what,option,value", [
    ("perlin", "--exr-layout", "slices"),
    ("perlin", "--exr-layout", "atlas"),
    ("marble", "--grid-name", "density"),
    ("marble", "--grid-name", "foo"),
    ("perlin", "--channels", "all"),
    ("perlin", "--channels", "density"),
])
def test_options_that_do_not_apply_are_refused_whatever_their_value(tmp_path, capsys, what, option, value):
    refused(capsys, ["bake", what, *RES, "-o", tmp_path / "b.vdb", option, value], 1, option)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("section,line,option", [
    ("output", 'exr_layout = "slices"', "exr_layout"),
    ("output", 'channels = "all"', "channels"),
])
def test_a_preset_key_equal_to_the_default_is_refused_where_it_does_not_apply(tmp_path, capsys, section, line,
                                                                              option):
    preset = tmp_path / "p.toml"
    preset.write_text(f'[noise]\nnoise = "perlin"\n[grid]\nresolution = 8\n[{section}]\n'
                      f'files = ["{tmp_path / "p.vdb"}"]\n{line}\n')
    refused(capsys, ["bake", preset], 1, option, str(preset))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.toml"]


def test_a_texture_preset_refuses_grid_name_density(tmp_path, capsys):
    preset = tmp_path / "t.toml"
    preset.write_text(f'[texture]\nname = "marble"\n[grid]\nresolution = 8\n[output]\n'
                      f'files = ["{tmp_path / "t.vdb"}"]\ngrid_name = "density"\n')
    refused(capsys, ["bake", preset], 1, "grid_name")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t.toml"]


# 2. --fps sets the rate of a frame range (and a USD stage's); alone with --time it did nothing

@pytest.mark.parametrize("what", ["perlin", "fire"])
def test_fps_without_frames_is_refused(tmp_path, capsys, what):
    refused(capsys, ["bake", what, *RES, "-o", tmp_path / "e.vdb", "--time", "1", "--fps", "30"], 1, "--fps",
            "--frames")
    assert list(tmp_path.iterdir()) == []


def test_a_typed_fps_at_its_default_is_refused_too(tmp_path, capsys):
    refused(capsys, ["bake", "perlin", *RES, "-o", tmp_path / "e.vdb", "--time", "1", "--fps", "24"], 2, "--fps 24")
    assert list(tmp_path.iterdir()) == []


def test_a_job_saved_by_the_release_before_still_loads(tmp_path, capsys):
    """The release before saved fps = 24 (its default) with every time; such a job still
    bakes, and the same preset with another rate is refused."""
    saved = tmp_path / "old.toml"
    saved.write_text(f'[noise]\nnoise = "perlin"\n[grid]\nresolution = 8\n[time]\nfps = 24.0\ntime = 0.5\n'
                     f'[output]\nfiles = ["{tmp_path / "old.vdb"}"]\n')
    assert main(["bake", str(saved), "-q"]) == 0 and (tmp_path / "old.vdb").is_file()
    saved.write_text(saved.read_text().replace("fps = 24.0", "fps = 30.0"))
    refused(capsys, ["bake", saved], 1, "fps")


def test_fps_with_one_time_still_sets_a_usd_stage_rate(tmp_path, capsys):
    assert main(["bake", "perlin", *RES, "--time", "1", "--fps", "30", "-o", str(tmp_path / "e.vdb"),
                 "-o", str(tmp_path / "e.usda"), "-q"]) == 0
    assert "timeCodesPerSecond = 30" in (tmp_path / "e.usda").read_text()


@pytest.mark.parametrize("what,says", [("fire", "time = 1e+20 is outside"), ("perlin", "moves the phase")])
def test_a_dry_run_refuses_a_time_the_bake_would(tmp_path, capsys, what, says):
    """A dry run printed (and --save-job kept) a job whose one time its bake then refused."""
    refused(capsys, ["bake", what, *RES, "--time", "1e20", "-o", tmp_path / "t.vdb", "--dry-run",
                     "--save-job", tmp_path / "t.toml"], 1, says)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("typed,words", [
    (["--fps", "30"], ["fps", "--time T or --frames"]),
    (["--time", "1", "--fps", "30"], ["fps (--fps)", "frame range"]),
    (["--frames", "1-3", "--time", "1"], ["one time or a frame range"]),
    (["--fps", "0", "--frames", "1-2"], ["fps = 0.0 must be"]),
    (["--res", "0"], ["resolution = 0"]),
    (["--octaves", "100"], ["octaves = 100"]),
    (["--frames", "3-1"], ["the last frame comes before the first"]),
])
def test_a_typed_option_beside_a_preset_is_refused_as_typed(tmp_path, capsys, typed, words):
    """A refusal of options typed beside a preset names the options, as without a preset, not
    the file and its section: the file holds none of them."""
    preset = tmp_path / "p.toml"
    preset.write_text(f'[noise]\nnoise = "perlin"\n[grid]\nresolution = 8\n[output]\n'
                      f'files = ["{tmp_path / "p.vdb"}"]\n')
    line = refused(capsys, ["bake", preset, *typed], 1, *words)
    assert str(preset) not in line and "[" not in line.split("error: ")[1][:1]
    # the same keys in the file are the file's
    preset.write_text(preset.read_text() + "[time]\nfps = 30.0\n")
    assert str(preset) in refused(capsys, ["bake", preset], 1, "fps")


@pytest.mark.parametrize("field,output,lines,typed,words", [
    ('[noise]\nnoise = "perlin"\n', "", '[time]\nfps = 30.0\nspeed = 2.0\n', ["--fps", "25"],
     ["[time]", "need a time"]),  # speed is the file's
    ('[noise]\nnoise = "perlin"\n', 'grid_name = "gradient"\n', "", ["--gradient"],
     ["[output]", "grid_name"]),  # a quoted value, not a typed key
    ('[texture]\nname = "fire"\n', "", '[time]\ntime = 1e20\n', [], ["[time]", "time = 1e+20 is outside"]),
])
def test_a_refusal_the_preset_shares_names_the_preset(tmp_path, capsys, field, output, lines, typed, words):
    """A refusal that involves the preset's own keys keeps its path and section, though a typed
    option is in it too."""
    preset = tmp_path / "p.toml"
    preset.write_text(f'{field}[grid]\nresolution = 8\n[output]\nfiles = ["{tmp_path / "p.vdb"}"]\n{output}{lines}')
    assert str(preset) in refused(capsys, ["bake", preset, *typed, "--dry-run"], 1, *words)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.toml"]


# 3. a dry run saves the job it was asked to save

def test_a_dry_run_saves_the_job(tmp_path, capsys):
    from voxbake.job.presets import load_job

    job = tmp_path / "f.toml"
    assert main(["bake", "perlin", *RES, "-o", str(tmp_path / "f.vdb"), "--dry-run", "--save-job", str(job)]) == 0
    out = capsys.readouterr().out
    assert job.is_file() and str(job) in out
    tomllib.loads(out)  # still TOML: the note is a comment
    assert load_job(job).domain.resolution == 8
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f.toml"]  # and nothing baked


# 4. --band (and --displace) over a preset's [shape] are the shape's

def test_band_over_a_shape_preset_is_the_shapes(tmp_path, capsys):
    preset = tmp_path / "shape.toml"
    preset.write_text(SHAPE_PRESET)
    assert main(["bake", str(preset), "--band", "0.3", "--displace", "-o", str(tmp_path / "sh2.vdb"),
                 "--dry-run"]) == 0
    out = capsys.readouterr()
    job = tomllib.loads(out.out)
    assert job["shape"]["band"] == 0.3 and job["shape"]["displace"] is True and "sparse" not in job, out


# 5. empty strings are refused, not taken for "not given"

def test_an_empty_save_job_is_refused(tmp_path, capsys):
    refused(capsys, ["bake", "perlin", *RES, "-o", tmp_path / "a.vdb", "--save-job", ""], 2, "--save-job")
    assert list(tmp_path.iterdir()) == []


def test_an_empty_device_is_refused(tmp_path, capsys, monkeypatch):
    monkeypatch.delenv("VOXBAKE_DEVICE", raising=False)
    refused(capsys, ["bake", "perlin", *RES, "-o", tmp_path / "g.vdb", "--device", ""], 2, "--device")
    assert list(tmp_path.iterdir()) == []


def test_a_blank_grid_name_in_a_preset_is_refused(tmp_path, capsys):
    """The job refuses a blank name (a grid Blender would list as "  "), not only the empty one."""
    preset = tmp_path / "g.toml"
    preset.write_text(f'[noise]\nnoise = "perlin"\n[output]\nfiles = ["{tmp_path / "g.vdb"}"]\ngrid_name = "  "\n')
    refused(capsys, ["bake", preset, *RES], 1, "grid_name", "not empty or blank")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["g.toml"]


def test_an_empty_device_name_in_a_preset_is_refused(tmp_path, capsys):
    preset = tmp_path / "d.toml"
    preset.write_text(f'[noise]\nnoise = "perlin"\n[output]\nfiles = ["{tmp_path / "d.vdb"}"]\n[device]\nname = ""\n')
    refused(capsys, ["bake", preset, *RES], 1, "[device]", "name")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d.toml"]


def test_an_empty_device_variable_means_unset(tmp_path, capsys, monkeypatch):
    """An exported but empty $VOXBAKE_DEVICE is the default device, as an empty variable is by
    custom (Docker and CI set them so); only an empty --device is refused."""
    monkeypatch.setenv("VOXBAKE_DEVICE", "")
    assert main(["bake", "perlin", *map(str, RES), "-o", str(tmp_path / "e.vdb"), "-q"]) == 0
    assert (tmp_path / "e.vdb").is_file()


def test_the_device_choice_refuses_an_empty_name():
    from voxbake.errors import DeviceError
    from voxbake.opencl.runtime import _choose

    with pytest.raises(DeviceError, match="empty"):
        _choose("")
    with pytest.raises(DeviceError, match="empty"):
        _choose("  ")


def test_an_empty_render_path_is_refused(perlin_vdb, capsys):
    refused(capsys, ["inspect", perlin_vdb, "--render", ""], 2, "--render")


# 6. inspect's picture options without a picture, and --level where the style has no level

@pytest.mark.parametrize("extra,option", [
    (["--style", "slices"], "--style"),
    (["--level", "0.1"], "--level"),
    (["--grid", "nosuch"], "--grid"),
    (["--grid", "density"], "--grid"),
])
def test_picture_options_need_a_picture(perlin_vdb, capsys, extra, option):
    line = refused(capsys, ["inspect", perlin_vdb, "-q", *extra], 2, option)
    assert "--render" in line
    assert capsys.readouterr().out == ""


@pytest.mark.parametrize("style", ["volume", "slices"])
def test_level_is_refused_where_the_style_draws_no_isosurface(perlin_vdb, tmp_path, capsys, style):
    refused(capsys, ["inspect", perlin_vdb, "-q", "--render", tmp_path / "p.png", "--style", style, "--level", "0.1"],
            2, "--level", style)
    assert list(tmp_path.iterdir()) == []


def test_level_is_refused_for_the_default_volume_style(perlin_vdb, tmp_path, capsys):
    refused(capsys, ["inspect", perlin_vdb, "-q", "--render", tmp_path / "p.png", "--level", "0.1"], 2, "--level",
            "--style iso")
    assert list(tmp_path.iterdir()) == []


def test_a_missing_grid_is_refused_with_a_picture(perlin_vdb, tmp_path, capsys):
    refused(capsys, ["inspect", perlin_vdb, "-q", "--render", tmp_path / "p.png", "--grid", "nosuch"], 2, "nosuch",
            "density")
    assert list(tmp_path.iterdir()) == []


# 7. an explicit --style is never swapped for another

@pytest.mark.parametrize("style", ["volume", "iso"])
def test_a_vector_grid_refuses_a_scalar_style(marble_vdb, tmp_path, capsys, style):
    line = refused(capsys, ["inspect", marble_vdb, "-q", "--grid", "Cd", "--render", tmp_path / "cv.png",
                            "--style", style], 2, f"--style {style}", "Cd", "slices")
    assert "vec3" in line
    assert list(tmp_path.iterdir()) == []


def test_render_refuses_volume_for_colours_and_picks_slices_itself(tmp_path):
    import numpy as np

    from voxbake.errors import ParameterError
    from voxbake.files.pictures import render

    colours = np.random.default_rng(1).uniform(0, 1, (6, 6, 6, 3)).astype(np.float32)
    with pytest.raises(ParameterError, match="slices"):
        render(colours, (1, 1, 1), (0, 0, 0), tmp_path / "v.png", style="volume", window=(160, 120))
    assert list(tmp_path.iterdir()) == []


def test_a_vector_grid_is_drawn_as_slices_by_default(marble_vdb, tmp_path, capsys):
    png = tmp_path / "cv.png"
    assert main(["inspect", str(marble_vdb), "-q", "--grid", "Cd", "--render", str(png)]) == 0
    assert capsys.readouterr().out.strip() == str(png) and png.is_file()


# 8. a folder is not a file

def test_inspecting_a_folder_says_it_is_a_folder(tmp_path, capsys):
    line = refused(capsys, ["inspect", tmp_path], 1, str(tmp_path), "folder")
    assert "no such file" not in line


# 9. an unwritable output folder fails before any file is written

@pytest.mark.skipif(not Path("/proc").is_dir(), reason="needs /proc")
def test_an_unwritable_folder_fails_before_the_first_output(tmp_path, capsys):
    refused(capsys, ["bake", "perlin", *RES, "-o", tmp_path / "ok.vdb", "-o", "/proc/x.vdb",
                     "--save-job", tmp_path / "j.toml"], 1, "/proc")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="needs /proc")
def test_an_unwritable_save_job_folder_fails_before_the_bake(tmp_path, capsys):
    refused(capsys, ["bake", "perlin", *RES, "-o", tmp_path / "ok.vdb", "--save-job", "/proc/j.toml"], 1, "/proc")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="needs /proc")
def test_the_output_check_writes_a_probe_and_removes_it(tmp_path):
    from voxbake.errors import OutputError
    from voxbake.files.atomic import check_output_path

    with pytest.raises(OutputError, match="not writable"):
        check_output_path("/proc/x.vdb", (".vdb",))
    assert check_output_path(tmp_path / "new" / "x.vdb", (".vdb",)) == tmp_path / "new" / "x.vdb"
    assert list(tmp_path.iterdir()) == []  # no probe left, no folder made


def test_a_path_under_a_file_fails_before_the_first_output(tmp_path, capsys):
    (tmp_path / "afile").write_text("")
    refused(capsys, ["bake", "perlin", *RES, "-o", tmp_path / "ok.vdb", "-o", tmp_path / "afile" / "x.vdb"], 1,
            "afile")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"]


def test_a_time_past_the_phase_range_names_the_time(tmp_path, capsys):
    """A field without a time parameter moves its phase by time x speed: the error said
    "phase = 1e+308 is outside ..." of a phase nobody gave."""
    for field in ("perlin", "marble"):
        refused(capsys, ["bake", field, *RES, "--time", "1e7", "-o", tmp_path / "t.vdb"], 1, "time = 1e+07 s",
                "moves the phase")
    refused(capsys, ["bake", "perlin", *RES, "--time-speed", "2", "-o", tmp_path / "t.vdb"], 1, "speed needs a time",
            "--time T")
    assert list(tmp_path.iterdir()) == []


def test_no_device_for_want_of_a_cache_says_so(tmp_path, monkeypatch):
    from voxbake.opencl.runtime import pocl_cache_hint

    monkeypatch.setenv("POCL_CACHE_DIR", str(tmp_path / "cache"))
    assert pocl_cache_hint() == ""
    (tmp_path / "file").touch()  # a cache below a file (root may write anywhere else)
    monkeypatch.setenv("POCL_CACHE_DIR", str(tmp_path / "file" / "cache"))
    assert "POCL_CACHE_DIR" in pocl_cache_hint() and "file is not a folder" in pocl_cache_hint()
