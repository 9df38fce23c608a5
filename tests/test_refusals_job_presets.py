"""The job model and presets under hostile input (a fifth probe): grid names that failed only
after the bake, NULs in preset paths, conflicting or empty preset sections, command-line options
that were refused for what the preset said instead of overriding it, and the Python API's
arguments of the wrong kind. Each is refused before any work with one line naming the option
or key (or, for the overrides, baked as the command line says); every bake here is a dry run."""

import subprocess
import sys
from pathlib import Path

import pytest

from voxbake import NoiseSpec, TextureSpec
from voxbake.cli.main import main
from voxbake.domain.grid import Grid
from voxbake.errors import ParameterError, VoxbakeError
from voxbake.job.model import JobError, job_from_dict, make_job
from voxbake.job.presets import job_toml, load_job, merge, save_job
from conftest import refused


def dry_run(capsys, argv) -> str:
    """Run argv with --dry-run: it succeeds; the job's TOML."""
    got = main([str(a) for a in argv] + ["--dry-run"])
    out, err = capsys.readouterr()
    assert got == 0, err
    return out


def preset(tmp_path, text: str, name: str = "p.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


# 1. grid names that failed only after the bake

@pytest.mark.parametrize("argv, other", [
    (["perlin", "--grid-name", "gradient", "--gradient"], "gradient grid"),
    (["perlin", "--shape", "torus", "--grid-name", "surface"], "surface grid"),
])
def test_a_grid_name_of_another_grid_is_refused_before_the_bake(tmp_path, capsys, argv, other):
    refused(capsys, ["bake", *argv, "--res", "8", "-o", tmp_path / "g.vdb", "--dry-run"], "--grid-name", other)
    p = preset(tmp_path, "[noise]\n[grid]\nresolution = 8\n[output]\nfiles = ['g.vdb']\ngrid_name = 'gradient'\n"
               "gradient = true\n")
    refused(capsys, ["bake", p, "--dry-run"], "[output] grid_name = 'gradient'", "gradient grid")


@pytest.mark.parametrize("name", ["a b", "a/b", "0x", 'a"b', "@x@"])
def test_a_usd_output_needs_grid_names_usd_can_use(tmp_path, capsys, name):
    argv = ["bake", "perlin", "--res", "8", "--grid-name", name, "--frames", "1-3", "-o", tmp_path / "s_#.vdb",
            "-o", tmp_path / "s.usda"]
    refused(capsys, argv + ["--dry-run"], f"grid_name = {name!r}", "not a USD identifier", "ASCII letters")
    refused(capsys, argv, "not a USD identifier")  # a real bake too: before its first frame
    assert list(tmp_path.iterdir()) == []


def test_a_grid_name_is_checked_against_usd_only_with_a_usd_output(tmp_path, capsys):
    dry_run(capsys, ["bake", "perlin", "--res", "8", "--grid-name", "a b", "-o", tmp_path / "a.vdb"])
    code = ("import sys; from voxbake import NoiseSpec; from voxbake.job.model import make_job; "
            "make_job(NoiseSpec.from_params({}), 'a.vdb', grid_name='a b'); assert 'pxr' not in sys.modules")
    subprocess.run([sys.executable, "-c", code], check=True, cwd=tmp_path)  # pxr is imported only for USD


def test_control_characters_in_a_grid_name_are_refused(tmp_path, capsys):
    p = preset(tmp_path, '[noise]\n[output]\nfiles = ["a.vdb"]\ngrid_name = "d\\u0000x"\n')
    refused(capsys, ["bake", p, "--dry-run"], "[output] grid_name = 'd\\x00x'", "control character")
    refused(capsys, ["bake", "perlin", "--grid-name", "a\tb", "-o", tmp_path / "a.vdb", "--dry-run"],
            "grid_name = 'a\\tb'", "control character")
    with pytest.raises(JobError, match="control character"):
        make_job(NoiseSpec.from_params({}), "a.vdb", grid_name="a\nb")


# 2. a NUL in a preset's mesh path

@pytest.mark.parametrize("section", ["[sparse]\nmask = 'band'\n", "[shape]\n"])
def test_a_nul_in_a_preset_mesh_path_is_refused_by_key(tmp_path, capsys, section):
    p = preset(tmp_path, f'[noise]\n{section}mesh = "x\\u0000.obj"\n[output]\nfiles = ["a.vdb"]\n')
    key = section.splitlines()[0]
    refused(capsys, ["bake", p, "--dry-run"], f"{key} mesh = 'x\\x00.obj'", "NUL")


# 3. conflicting and empty preset sections

@pytest.mark.parametrize("timing, files", [("time = 1.0", "a.vdb"), ("frames = '1-3'", "a_#.vdb")])
def test_a_textures_own_time_beside_the_jobs_time_is_refused(tmp_path, capsys, timing, files):
    p = preset(tmp_path, f"[texture]\nname = 'fire'\ntime = 0.5\n[time]\n{timing}\n[output]\nfiles = ['{files}']\n")
    refused(capsys, ["bake", p, "--dry-run"], "[texture] time = 0.5", f"[time] {timing.split()[0]} = ")


@pytest.mark.parametrize("section, needs", [("sparse", "mask = band, inside or above"), ("shape", "mesh = MESH")])
def test_an_empty_sparse_or_shape_table_is_refused(tmp_path, capsys, section, needs):
    p = preset(tmp_path, f"[noise]\n[{section}]\n[output]\nfiles = ['a.vdb']\n")
    refused(capsys, ["bake", p, "--dry-run"], f"[{section}] is empty", needs)


# 4. options on the command line override the preset's settings of the same kind

BASE = "[noise]\n[grid]\nresolution = 8\n"


def test_a_typed_time_or_frame_range_replaces_the_presets(tmp_path, capsys):
    p = preset(tmp_path, BASE + "[time]\ntime = 0.5\n[output]\nfiles = ['a.vdb']\n")
    out = dry_run(capsys, ["bake", p, "--frames", "1-2", "-o", tmp_path / "a_#.vdb"])
    assert 'frames = "1-2"' in out and "time = 0.5" not in out
    p = preset(tmp_path, BASE + "[time]\nframes = '1-4'\nfps = 30.0\n[output]\nfiles = ['a_#.vdb']\n")
    out = dry_run(capsys, ["bake", p, "--time", "0.25", "-o", tmp_path / "a.vdb"])  # fps went with the frames
    assert "time = 0.25" in out and "frames" not in out and "fps" not in out
    fire = preset(tmp_path, "[texture]\nname = 'fire'\ntime = 0.5\n[grid]\nresolution = 8\n[output]\n"
                  "files = ['a.vdb']\n", "fire.toml")
    assert "time = 1.0" in dry_run(capsys, ["bake", fire, "--time", "1"])
    # a rate typed where it does not apply is still refused
    refused(capsys, ["bake", p, "--time", "0.25", "--fps", "30", "-o", tmp_path / "a.vdb", "--dry-run"], "--fps")


@pytest.mark.parametrize("domain, argv, says", [
    ("[sparse]\nmask = 'band'\nmesh = 'torus'\n", ["--sparse", "above", "--cutoff", "0.2"], "mask = \"above\""),
    ("[shape]\nmesh = 'torus'\nband = 0.2\n", ["--sparse", "band", "--mesh", "sphere"], "mesh = \"sphere\""),
    ("[output]\nfiles = ['a.vdb']\nstreamed = true\n", ["--sparse", "above", "--cutoff", "0.1"], "cutoff = 0.1"),
    ("[sparse]\nmask = 'band'\nmesh = 'torus'\n", ["--shape", "sphere"], "[shape]"),
    ("[shape]\nmesh = 'torus'\n", ["--streamed"], "streamed = true"),
])
def test_a_typed_domain_replaces_the_presets(tmp_path, capsys, domain, argv, says):
    text = BASE + domain + ("" if "[output]" in domain else "[output]\nfiles = ['a.vdb']\n")
    out = dry_run(capsys, ["bake", preset(tmp_path, text), *argv])
    assert says in out
    assert sum(s in out for s in ("[sparse]", "[shape]", "streamed = true")) == 1, out  # one domain, the typed one


def test_a_typed_domain_of_the_same_kind_keeps_the_presets_keys(tmp_path, capsys):
    p = preset(tmp_path, BASE + "[sparse]\nmask = 'band'\nmesh = 'torus'\nband = 0.3\n[output]\nfiles = ['a.vdb']\n")
    out = dry_run(capsys, ["bake", p, "--sparse", "band", "--band", "0.2"])
    assert 'mesh = "torus"' in out and "band = 0.2" in out
    # typed options that do not apply to the typed domain are still refused
    refused(capsys, ["bake", p, "--sparse", "above", "--cutoff", "0", "--mesh", "sphere", "--dry-run"],
            "mesh applies to mask band or inside")
    refused(capsys, ["bake", p, "--streamed", "--band", "0.1", "--dry-run"], "band applies to mask band")


def test_typed_outputs_replace_the_presets_with_the_options_only_they_took(tmp_path, capsys):
    p = preset(tmp_path, BASE + "[output]\nfiles = ['a.exr']\nexr_layout = 'atlas'\n")
    out = dry_run(capsys, ["bake", p, "-o", tmp_path / "b.vdb"])
    assert "b.vdb" in out and "a.exr" not in out and "exr_layout" not in out
    assert 'exr_layout = "atlas"' in dry_run(capsys, ["bake", p, "-o", tmp_path / "b.exr"])  # still applies: kept
    refused(capsys, ["bake", p, "-o", tmp_path / "b.vdb", "--exr-layout", "atlas", "--dry-run"], "exr_layout")
    stage = preset(tmp_path, BASE + "[time]\ntime = 0.5\nfps = 30.0\n[output]\nfiles = ['a.vdb', 's.usda']\n")
    out = dry_run(capsys, ["bake", stage, "-o", tmp_path / "b.vdb"])  # the stage's rate went with it
    assert "fps" not in out and "time = 0.5" in out


def test_the_api_merges_overrides_by_the_same_rule(tmp_path):
    p = preset(tmp_path, BASE + "[time]\ntime = 0.5\n[output]\nfiles = ['a.vdb']\nstreamed = true\n")
    job = load_job(p, {"time": {"frames": "1-2"}, "sparse": {"mask": "above", "cutoff": 0.1},
                       "output": {"files": [str(tmp_path / "a_#.vdb")]}})
    assert job.timing.time is None and len(job.timing.frames) == 2
    assert job.domain.mode == "sparse" and not job.domain.streamed


# 5. the Python API's arguments of the wrong kind

NOISE = NoiseSpec.from_params({})


@pytest.mark.parametrize("call, says", [
    (lambda: make_job(NOISE, "a.vdb", bounds=(None, (1, 1, 1))), "bounds"),
    (lambda: make_job(NOISE, "a.vdb", bounds=(0, 0, 0, 1, 1, 1)), "bounds"),
    (lambda: make_job(NOISE, "a.vdb", bounds=5), "bounds"),
    (lambda: make_job(NOISE, "a.vdb", grid="x"), "grid"),
    (lambda: make_job(NOISE, "a.vdb", device=1.5), "device"),
    (lambda: make_job(NOISE, "a.vdb", device=object()), "device"),
    (lambda: make_job(NOISE, "a.vdb", half=0), "half"),
    (lambda: make_job(NOISE, "a.vdb", gradient=0), "gradient"),
    (lambda: make_job(NOISE, "a.vdb", streamed=0), "streamed"),
    (lambda: make_job(NOISE, "a.vdb", shape="torus", displace=0), "displace"),
    (lambda: load_job(3), "preset's path"),
    (lambda: load_job(None), "preset's path"),
    (lambda: save_job("x", "a.toml"), "save_job takes a Job"),
    (lambda: job_toml({}), "job_toml takes a Job"),
    (lambda: merge({}, [1]), "overrides"),
])
def test_api_arguments_of_the_wrong_kind_are_voxbakes_errors(tmp_path, monkeypatch, call, says):
    monkeypatch.chdir(tmp_path)
    with pytest.raises((JobError, ParameterError), match=says):
        call()
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("overrides", [[1], {"grid": 3}])
def test_load_job_refuses_overrides_that_are_not_sections(tmp_path, overrides):
    p = preset(tmp_path, BASE + "[output]\nfiles = ['a.vdb']\n")
    with pytest.raises(JobError, match="overrides"):
        load_job(p, overrides)


def test_the_api_takes_path_like_meshes_and_bool_flags(tmp_path):
    job = make_job(NOISE, "a.vdb", mask="band", mesh=Path("x.obj"))
    assert job.domain.mesh == "x.obj"
    assert make_job(TextureSpec.create("wood"), "a.vdb", shape=Path("x.obj")).domain.shape == "x.obj"
    assert make_job(NOISE, "a.vdb", device=0).device == "0"
    assert make_job(NOISE, "a.vdb", grid=Grid.from_bounds((0, 0, 0), (1, 1, 1), resolution=4)).domain.voxel_size
    with pytest.raises(JobError, match="NUL"):
        make_job(NOISE, "a.vdb", shape=Path("x\0.obj"))
    with pytest.raises(VoxbakeError):
        job_from_dict({"noise": {}, "output": {"files": ["a.vdb"]}, "device": {"name": 1.5}})


def test_the_presets_mesh_goes_on_to_a_typed_mask_that_takes_one(tmp_path):
    """A preset's inside mask with its mesh and a typed --sparse band: the band bake keeps the
    mesh (the merge dropped the whole [sparse] table, and the band then had none)."""
    base = {"noise": {"noise": "perlin"}, "sparse": {"mask": "inside", "mesh": "torus"},
            "output": {"files": [str(tmp_path / "a.vdb")]}}
    merged = merge(base, {"sparse": {"mask": "band", "band": 0.1}})
    assert merged["sparse"] == {"mask": "band", "mesh": "torus", "band": 0.1}
    assert merge(base, {"shape": {"mesh": "sphere"}})["shape"] == {"mesh": "sphere"}
    assert merge(base, {"sparse": {"mask": "above", "cutoff": 0.2}})["sparse"] == {"mask": "above", "cutoff": 0.2}


def test_a_texture_time_of_its_default_beside_frames_is_taken_as_unset(tmp_path):
    """--save-job wrote [texture] time = 0.0 beside [time] frames until this release."""
    data = {"texture": {"name": "fire", "time": 0.0}, "time": {"frames": "1-3"},
            "output": {"files": [str(tmp_path / "f_####.vdb")]}}
    job = job_from_dict(data)
    assert job.timing.frames is not None
    with pytest.raises(JobError, match=r"\[texture\] time = 0\.5 and \[time\] frames"):
        job_from_dict({**data, "texture": {"name": "fire", "time": 0.5}})


def test_an_empty_time_table_and_a_device_name_with_a_nul_are_refused(tmp_path):
    """An empty [time] was ignored; a [device] name holding a NUL passed --dry-run and failed
    only when the device was looked up."""
    files = {"files": [str(tmp_path / "a.vdb")]}
    with pytest.raises(JobError, match=r"\[time\] is empty: it needs time = SECONDS or frames"):
        job_from_dict({"noise": {"noise": "perlin"}, "time": {}, "output": files})
    with pytest.raises(VoxbakeError, match=r"name = 'pthread\\x00x' must be a device index or name"):
        job_from_dict({"noise": {"noise": "perlin"}, "device": {"name": "pthread\0x"}, "output": files})
