"""The command line, in process (main(argv)) and through the installed console script."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from voxbake import Grid, NoiseSpec, TextureSpec, bake_dense
from voxbake.openvdb_binding import vdb
from voxbake import bench
from voxbake.cli.main import main

REPO = Path(__file__).resolve().parents[1]
BAKE = ["bake", "perlin", "--fractal", "fbm", "--octaves", "2", "--frequency", "2", "1", "3",
        "--bounds", "-1", "-1", "-1", "1", "1", "0", "--res", "16"]


def console_script():
    exe = Path(sys.executable).parent / "voxbake"
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "voxbake"]


def read_density(path):
    g = vdb.read(str(path), "density")
    lo, hi = g.evalActiveVoxelBoundingBox()
    out = np.zeros([h - l + 1 for l, h in zip(lo, hi)], np.float32)
    g.copyToArray(out, ijk=lo)
    return out


def test_cli_equals_api(tmp_path, capsys):
    out = tmp_path / "a.vdb"
    assert main(BAKE + ["-o", str(out), "--quiet"]) == 0
    assert capsys.readouterr().out.strip() == str(out)
    grid = Grid.from_bounds((-1, -1, -1), (1, 1, 0), resolution=16)
    api = bake_dense(NoiseSpec(noise="perlin", fractal="fbm", octaves=2, frequency=(2, 1, 3)), grid).values
    assert np.array_equal(read_density(out), api)


def test_console_script_bakes_and_prints_paths(tmp_path):
    outs = [tmp_path / "nested" / "one.vdb", tmp_path / "two.vdb"]
    proc = subprocess.run(console_script() + BAKE + ["-o", str(outs[0]), "-o", str(outs[1])],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    # not a terminal: only the results, the paths written
    assert proc.stdout.splitlines() == [str(outs[0]), str(outs[1])]
    assert np.array_equal(read_density(outs[0]), read_density(outs[1]))


def test_preset_with_overrides(tmp_path):
    preset = tmp_path / "p.toml"
    preset.write_text((REPO / "examples/presets/default.toml").read_text())
    out = tmp_path / "p.vdb"
    assert main(["bake", str(preset), "--res", "8", "--seed", "3", "-o", str(out), "-q"]) == 0
    g = vdb.read(str(out), "density")
    assert g.evalActiveVoxelDim() == (8, 8, 8)
    assert vdb.readMetadata(str(out))["seed"] == 3


@pytest.mark.parametrize("command", [[], ["bake"], ["bench"], ["devices"]])
def test_help_has_an_example(command, capsys):
    with pytest.raises(SystemExit) as exit_:
        main(command + ["--help"])
    assert exit_.value.code == 0
    assert "example" in capsys.readouterr().out


@pytest.mark.parametrize("args,code,message", [
    (["--octaves", "40"], 1, "octaves = 40.0 is outside [0, 32]"),
    (["--period", "0"], 1, "error: period = 0 is outside [1, 65536]"),
    (["--frequency", "inf"], 1, "error: frequency = inf must be finite, in (0, 1e+06]"),
    (["--res", "0"], 1, "resolution = 0 must be an integer >= 1"),
    (["--res", "abc"], 2, "argument --res: invalid int value: 'abc'"),
    (["--octaves", "many"], 2, "argument --octaves: 'many' is not a number"),
    (["--fractal", "nope"], 2, "argument --fractal: invalid choice: 'nope'"),
])
def test_bad_input_exit_codes_and_no_file(tmp_path, capsys, args, code, message):
    out = tmp_path / "x.vdb"
    base = ["bake", "perlin", "--bounds", "0", "0", "0", "1", "1", "1", "-o", str(out)]
    if "--res" not in args:
        base += ["--res", "4"]
    assert main(base + args) == code  # argparse's errors too: main returns, it does not exit
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    if code == 2:  # the command's usage in one line, then the error, as its own usage errors
        assert err.splitlines()[0] == "usage: voxbake bake ... (run 'voxbake bake --help' for its options)", err
        assert len(err.splitlines()) == 2, err
    assert list(tmp_path.iterdir()) == []


def test_failure_messages_are_one_line(tmp_path, capsys):
    assert main(["bake", "perlin", "--bounds", "0", "0", "0", "1", "1", "1", "--res", "4",
                 "-o", str(tmp_path / "x.exr2")]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "unknown output format '.exr2'" in err
    assert main(["bake", "perlin", "--bounds", "0", "0", "0", "1", "1", "1", "--res", "4"]) == 2
    assert "no output: give -o FILE" in capsys.readouterr().err
    assert main(["bake", "perlin", "--res", "4", "-o", str(tmp_path / "x.vdb"), "-q"]) == 0  # bounds [-1, 1]^3
    g = vdb.read(str(tmp_path / "x.vdb"), "density")
    assert g.transform.indexToWorld((0, 0, 0)) == pytest.approx((-0.75, -0.75, -0.75))


@pytest.mark.parametrize("content,message", [
    ("[noise]\noctave = 3\n", "unknown key 'octave' in [noise]"),
    ("[noise]\noctaves = 99\n", "[noise] octaves = 99 is outside [0, 32]"),
    ("[noise]\nfrequency = 'high'\n", "[noise] frequency = 'high' must be one number or three"),
    ("[grid]\nbounds_min = [0, 0, 0]\nbounds_max = [1, 1, 1]\nresolution = -2\n", "[grid] resolution = -2"),
    ("[colour]\n", "unknown section [colour]"),
    ("[noise\n", "not valid TOML"),
    ("[output]\nfiles = 'a.vdb'\n", "[output] files = 'a.vdb' must be a list"),
    ("[texture]\nname = 'bozo'\n[texture.colormap]\nname = 'gray'\n", "[texture] colormap must be a name"),
])
def test_bad_presets_name_file_and_key(tmp_path, capsys, content, message):
    preset = tmp_path / "bad.toml"
    preset.write_text(content)
    assert main(["bake", str(preset), "-o", str(tmp_path / "x.vdb")]) == 1
    err = capsys.readouterr().err
    assert str(preset) in err and message in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml"]


def test_missing_preset(tmp_path, capsys):
    assert main(["bake", str(tmp_path / "none.toml"), "-o", str(tmp_path / "x.vdb")]) == 1
    assert "cannot read preset" in capsys.readouterr().err


def test_devices_command(capsys):
    assert main(["devices"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("*0: Portable Computing Language") and "compute units" in out and "fp64" in out


def test_devices_warm_bakes_each_fields_default_job(capsys):
    """What make setup runs so that a first bake finds its programs built: each field's default
    job on the default device, through the kernel cache bakes use (one job bakes in this
    process); every basis plain and summed and every texture when no field is named."""
    from voxbake.fields.registry import BASES
    from voxbake.fields.textures import TEXTURES
    from voxbake.job.run import warm_jobs
    from voxbake.opencl import kernels
    from voxbake.opencl.runtime import get_runtime

    assert main(["devices", "--warm", "marble"]) == 0
    assert capsys.readouterr().out.startswith("built and cached the programs of marble (1 default job) on Portable")
    assert any(key[1] == TextureSpec.create("marble") and key[2] is get_runtime().context for key in kernels._KERNELS)
    fields = [job.field for job in warm_jobs()]
    assert fields == ([s for b in BASES for s in (NoiseSpec(noise=b), NoiseSpec(noise=b, fractal="fbm"))]
                      + [TextureSpec.create(t) for t in TEXTURES])
    assert warm_jobs(["perlin", "perlin"])[0].field == NoiseSpec() and len(warm_jobs(["perlin", "perlin"])) == 2
    for argv, says in ((["--warm", "nope"], "cannot warm 'nope'"), (["--warm", "--json"], "--json lists devices"),
                       (["--warm", "perlin", "perlin"], "--warm: 'perlin' is given twice")):
        assert main(["devices", *argv]) == 2  # usage errors, before any build
        assert says in capsys.readouterr().err
    assert main(["devices", "--warm", "marble", "--device", "0"]) == 0  # it opens a device: --device applies
    assert main(["devices", "--device", "0"]) == 2  # the list opens none


def test_a_failing_warm_names_its_field(monkeypatch):
    """A worker's failure comes back naming the field, as voxbake's own error where it was one
    (the CLI's one line), else as a RuntimeError that pickles whatever the original was."""
    from voxbake.errors import KernelBuildError
    from voxbake.job import run
    from voxbake.job.run import _warm_one, warm_jobs

    def failing(raised):
        def bake(job):
            raise raised
        return bake

    job = warm_jobs(["marble"])[0]
    for raised, kind, text in [(KernelBuildError("the build failed"), KernelBuildError,
                                "warming marble: the build failed"),
                               (ValueError("odd"), RuntimeError, "warming marble: ValueError: odd")]:
        monkeypatch.setattr(run, "bake_arrays", failing(raised))
        with pytest.raises(kind) as err:
            _warm_one(job)
        assert str(err.value) == text


def test_warming_several_fields_fills_the_drivers_cache(tmp_path, monkeypatch):
    """Several jobs bake in worker processes: their programs and kernels land in the driver's
    cache (PoCL's, here a fresh folder), where a user's later bakes find them."""
    from voxbake.job.run import warm_up

    monkeypatch.setenv("POCL_CACHE_DIR", str(tmp_path))
    warm_up(fields=["value_linear"])  # plain and summed: two jobs, two processes
    assert len(list(tmp_path.rglob("program.bc"))) == 2
    kernels = {p.parent.parent.name for p in tmp_path.rglob("*.so")}
    assert "vb_bake_dense_rows" in kernels or "vb_bake_dense_runs" in kernels


def test_make_bake_command_line(tmp_path):
    """What `make bake` runs: the default preset, written where it says."""
    env = {**os.environ, "PYTHONPATH": str(REPO)}  # also without an installed package
    proc = subprocess.run(console_script() + ["bake", str(REPO / "examples/presets/default.toml"),
                                              "-o", str(tmp_path / "perlin.vdb")],
                          capture_output=True, text=True, env=env, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip().endswith(str(tmp_path / "perlin.vdb"))
    assert vdb.read(str(tmp_path / "perlin.vdb"), "density").activeVoxelCount() == 128 ** 3
    assert shutil.which("vdb_print")


def test_readme_tables_match_the_registry():
    # Regenerate: python -m voxbake.fields.registry_docs --write README.md
    from voxbake.fields.registry_docs import replace_in

    text = (REPO / "README.md").read_text()
    assert replace_in(text) == text


def test_bench_reports_rates_and_the_baked_range(capsys):
    import json

    assert main(["bench", "--sizes", "16", "--octaves", "1", "3", "--noise", "perlin", "--fractal",
                 "ridged_multifractal", "--repeats", "1", "--json", "--write", "--texture", "wood"]) == 0
    report = json.loads(capsys.readouterr().out)
    names = [(r["name"], r["octaves"]) for r in report["results"]]
    assert names == [("perlin", 1), ("perlin fbm", 3), ("perlin ridged_multifractal", 3), ("texture wood", 1)]
    first = report["results"][0]
    assert first["samples"] == 16 ** 3 and first["kernel_samples_per_s"] > 0 and first["write_seconds"] > 0
    grid = Grid.from_bounds((0, 0, 0), (1, 1, 1), resolution=16)
    baked = bake_dense(NoiseSpec(frequency=bench.BENCH_FREQUENCY), grid).values
    assert (first["min"], first["max"]) == (float(baked.min()), float(baked.max()))
    assert "Portable Computing Language" in report["device"]


def test_bench_measures_warped_and_gradient_twins(capsys):
    import json

    assert main(["bench", "--sizes", "16", "--octaves", "2", "--noise", "perlin", "--fractal", "--texture",
                 "--warp", "0.5", "--gradient", "--repeats", "1", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)["results"]
    assert [r["name"] for r in report] == ["perlin fbm", "perlin fbm +gradient", "perlin fbm warp 0.5",
                                           "perlin fbm warp 0.5 +gradient"]
    grid = Grid.from_bounds((0, 0, 0), (1, 1, 1), resolution=16)
    warped = bake_dense(NoiseSpec(frequency=bench.BENCH_FREQUENCY, fractal="fbm", octaves=2, warp_amplitude=0.5),
                        grid).values
    assert (report[2]["min"], report[2]["max"]) == (float(warped.min()), float(warped.max()))
    assert report[0]["min"] != report[2]["min"]  # the warp was baked, not the plain fBm again


def test_bench_frequency_is_not_dyadic():
    # at 2^k cells across a 2^n grid, high octaves sample lattice points only, where Perlin is 0
    for size in (128, 256, 512):
        grid = Grid.from_bounds((0, 0, 0), (1, 1, 1), resolution=size)
        q = (np.arange(size) + 0.5) / size * bench.BENCH_FREQUENCY * 2.0 ** 7  # octave 8
        assert np.abs(q - np.round(q)).max() > 0.4
        assert grid.dims == (size,) * 3


def test_bench_end_to_end_reports_every_stage(capsys):
    import json

    assert main(["bench", "--end-to-end", "--sizes", "16", "--octaves", "2", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    stages = {r["setting"]: r for r in report["stages"]}
    assert set(stages) == {"blosc", "half"}
    for r in stages.values():
        assert r["size"] == 16 and r["octaves"] == 2
        assert min(r["bake_seconds"], r["kernel_seconds"], r["tree_seconds"], r["write_seconds"]) > 0
        assert r["total_seconds"] == pytest.approx(r["bake_seconds"] + r["tree_seconds"] + r["write_seconds"])
    assert stages["half"]["file_bytes"] < stages["blosc"]["file_bytes"]
    (f,) = report["frames"]
    assert f["frames"] == 6 and len(f["job_write_seconds"]) == 6
    units = f["device_compute_units"]  # the first two frames bake before any write has ended
    assert f["job_compute_units"][:2] == [units] * 2 and set(f["job_compute_units"]) <= {units, units - 1}
    assert f["overlapped_seconds"] <= f["serial_seconds"]
    assert "cpu" in report and report["cpu"]


def test_bench_peers_needs_its_extra_or_runs_interleaved(capsys):
    import importlib.util
    import json

    code = main(["bench", "--peers", "--sizes", "16", "--octaves", "1", "--rounds", "3", "--json"])
    captured = capsys.readouterr()
    if importlib.util.find_spec("pyfastnoisesimd") is None:
        assert code == 1
        assert captured.err.strip() == ("voxbake bench: error: --peers needs pyfastnoisesimd: pip install -e "
                                        "'.[bench]' (docs/performance.md)")
    else:
        assert code == 0
        (row,) = json.loads(captured.out)["results"]
        assert row["rounds"] == 3 and len(row["rates"]) == 3 and row["fresh_ratio"] > 0


def test_bench_texture_share_sets_each_texture_beside_perlin_of_its_octaves(capsys):
    import json

    assert main(["bench", "--texture-share", "--texture", "wood", "marble", "stucco", "--sizes", "16",
                 "--rounds", "2", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["results"]
    assert [(r["texture"], r["octaves"]) for r in rows] == [("wood", 1), ("marble", 6), ("stucco", 1)]
    box = Grid.from_bounds((-1, -1, -1), (1, 1, 1), resolution=16)
    for r in rows:
        baked = bench.bake_block(TextureSpec.create(r["texture"]), box).values
        assert (r["min"], r["max"]) == (float(baked.min()), float(baked.max()))  # the texture itself was timed
        assert r["share"] == pytest.approx(r["texture_samples_per_s"] / r["perlin_samples_per_s"])
        assert r["rounds"] == 2 and "density" in r["channels"]
    # every channel is baked: stucco's displacement as well as its colour
    assert rows[2]["channels"] == ["density", "Cd", "pattern", "displacement"] and rows[2]["floats_per_voxel"] == 8
    assert rows[0]["perlin_samples_per_s"] == rows[2]["perlin_samples_per_s"]  # one Perlin per octave count
    assert rows[0]["perlin_samples_per_s"] != rows[1]["perlin_samples_per_s"]
    for argv, says in ((["--noise", "perlin"], "--noise applies to the noise table and --noise-share, not to --texture-share"), (["--octaves", "3"], "--octaves"),
                       (["--texture"], "at least one texture"), (["--peers"], "separate benchmarks"),
                       (["--gradient"], "not to --texture-share")):
        assert main(["bench", "--texture-share", *argv]) == 2
        assert says in capsys.readouterr().err


def test_bench_noise_share_sets_each_basis_beside_perlin_its_gradient_and_its_warp(capsys):
    import json

    # two fBm octave counts: one program per basis and kind of bake (a cold suite compiles less)
    # a basis, size or octave count given twice is refused (one benchmark measured it twice, another once)
    for twice in (["--noise", "perlin", "perlin"], ["--sizes", "16", "16"], ["--octaves", "2", "2"]):
        assert main(["bench", "--noise-share", *twice]) == 2
        assert "is given twice" in capsys.readouterr().err
    assert main(["bench", "--noise-share", "--noise", "value_linear", "perlin", "--octaves", "2",
                 "3", "--sizes", "16", "--rounds", "2", "--warp", "0.25", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["results"]
    assert [(r["noise"], r["octaves"]) for r in rows] == [("value_linear", 2), ("perlin", 2), ("value_linear", 3),
                                                          ("perlin", 3)]
    for r in rows:
        assert r["rounds"] == 2 and r["warp"] == 0.25 and r["size"] == 16
        assert r["share"] == pytest.approx(r["samples_per_s"] / r["perlin_samples_per_s"])
        assert r["gradient_share"] == pytest.approx(r["gradient_samples_per_s"] / r["samples_per_s"])
        assert r["warped_share"] == pytest.approx(r["warped_samples_per_s"] / r["samples_per_s"])
    # Perlin is its own reference, measured once per octave count for every basis beside it
    assert rows[1]["share"] == 1.0 and rows[1]["samples_per_s"] == rows[0]["perlin_samples_per_s"]
    assert rows[3]["samples_per_s"] == rows[2]["perlin_samples_per_s"] != rows[1]["samples_per_s"]
    for argv, says in ((["--texture", "wood"], "--texture applies to the noise table and --texture-share, not to "
                        "--noise-share"), (["--gradient"], "not to --noise-share"), (["--warp", "0"], "--warp 0"),
                       (["--octaves", "0.5"], "octaves in 1..32"), (["--texture-share"], "separate benchmarks")):
        assert main(["bench", "--noise-share", *argv]) == 2
        assert says in capsys.readouterr().err


def test_bench_refuses_options_that_do_not_apply(capsys):
    for argv, says in ((["--peers", "--end-to-end"], "separate benchmarks"), (["--tune", "--sparse"], "separate benchmarks"),
                       (["--peers", "--write"], "--write"), (["--sparse", "--warp", "0.5"], "--warp applies to the noise table"),
                       (["--tune", "--gradient"], "not to --tune"), (["--warp", "-1"], "--warp -1"), (["--warp", "0"], "--warp 0"), (["--warp", "nan"], "--warp nan"),
                       (["--peers", "--rounds", "0"], "--rounds must be >= 1"),
                       # options a benchmark would ignore: refused, each by name
                       (["--rounds", "3"], "--rounds applies to --peers and --texture-share and --noise-share, not to the noise table"),
                       (["--tune", "--sizes", "64"], "--sizes applies to"), (["--sparse", "--octaves", "2"], "not to --sparse"),
                       (["--peers", "--noise", "value_linear"], "--noise applies to the noise table and --noise-share, not to --peers"),
                       (["--end-to-end", "--repeats", "2"], "not to --end-to-end")):
        assert main(["bench", *argv]) == 2
        assert says in capsys.readouterr().err


def test_bench_sizes_given_are_the_sizes_measured(monkeypatch):
    """Sizes given on the command line are measured even where they equal the noise table's
    default (128 256): the other benchmarks once took such a list for "not given"; and each
    takes its own default where none is given."""
    seen = []
    monkeypatch.setattr(bench, "compare_textures", lambda names, sizes, *a, **k: seen.append(sizes) or [])
    monkeypatch.setattr(bench, "run_sparse", lambda sizes, **k: seen.append(sizes) or [])
    monkeypatch.setattr(bench, "band_share", lambda size, **k: {"size": size})  # --json prints no row
    for argv in (["--texture-share", "--sizes", "128", "256"], ["--sparse", "--sizes", "128", "256"],
                 ["--texture-share"], ["--sparse"]):
        assert main(["bench", *argv, "--json"]) == 0
    assert seen == [(128, 256), (128, 256), (128,), (256, 512, 1024)]


def test_bench_sparse_follows_active_voxels(capsys):
    import json

    assert main(["bench", "--sparse", "--sizes", "192", "--json"]) == 0
    printed = json.loads(capsys.readouterr().out)
    rows = {r["mode"]: r for r in printed["cases"]}
    assert set(rows) == {"sparse", "streamed", "dense"}
    # goal 3's measure bakes the bricks the band job baked, the box the dense one did
    (share,) = printed["band_shares"]
    assert (share["size"], share["active_voxels"], share["band_bake_seconds"]) == \
        (192, rows["sparse"]["active_voxels"], rows["sparse"]["bake_seconds"])
    assert share["bricks"] * 512 == share["active_voxels"] and share["dims"] == rows["dense"]["dims"]
    assert share["share"] == pytest.approx(share["band_samples_per_s"] / share["dense_samples_per_s"])
    assert share["band_samples_per_s"] == pytest.approx(share["active_voxels"] / share["band_kernel_seconds"])
    assert share["mask_seconds"] > 0 and share["dense_kernel_seconds"] > 0
    assert rows["dense"]["active_voxels"] == rows["streamed"]["active_voxels"] == 192 * 192 * 64
    assert 0 < rows["sparse"]["active_voxels"] < 0.6 * rows["dense"]["active_voxels"]
    assert rows["sparse"]["active_voxels"] % 512 == 0  # whole bricks (the torus's lie inside the grid)
    assert rows["sparse"]["file_bytes"] < rows["dense"]["file_bytes"]
    assert all(r["file_bytes"] > 0 and r["peak_rss_bytes"] > 0 for r in rows.values())


@pytest.mark.parametrize("preset", sorted((REPO / "examples/presets").glob("*.toml")))
def test_every_shipped_preset_bakes(tmp_path, preset, capsys):
    from voxbake.job.presets import load_job

    loaded = load_job(preset)
    outs = [str(tmp_path / Path(f).name) for f in loaded.outputs.files]
    args = ["bake", str(preset), "--res", "16", "-q"]
    for o in outs:
        args += ["-o", o]
    assert main(args) == 0
    assert capsys.readouterr().out.split() == outs
    assert all(Path(o).stat().st_size > 0 for o in outs)


def test_a_usage_error_points_to_its_commands_help(capsys):
    """A usage error found by a command (not by argparse) prints that command's usage, in one
    line, not the top level's ("usage: voxbake [-h] [--version] COMMAND ..." said nothing of
    the option at fault), then the error."""
    assert main(["bench", "--warp", "0"]) == 2
    usage, error = capsys.readouterr().err.strip().splitlines()
    assert usage == "usage: voxbake bench ... (run 'voxbake bench --help' for its options)"
    assert error.startswith("voxbake bench: error: --warp 0")


def test_an_option_given_twice_is_refused(tmp_path, capsys):
    """Not "the last one wins": the first --save-job was silently not written."""
    assert main(["bake", "perlin", "--res", "8", "-o", str(tmp_path / "x.vdb"), "--save-job", str(tmp_path / "a.toml"),
                 "--save-job", str(tmp_path / "b.toml")]) == 2
    error = capsys.readouterr().err.strip().splitlines()[-1]
    assert error == "voxbake bake: error: --save-job is given twice; give it once"
    assert main(["bake", "perlin", "--res", "8", "--res", "9", "-o", str(tmp_path / "x.vdb")]) == 2
    assert "--res is given twice" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_an_argparse_error_is_one_line_too(capsys):
    """argparse's own errors (a missing or unknown argument, a bad value) print the same one-line
    usage as a command's, not the command's dozen lines of usage, and main returns 2."""
    assert main(["synth", "solid", "--res", "x", "-o", "s.vdb"]) == 2
    usage, error = capsys.readouterr().err.strip().splitlines()
    assert usage == "usage: voxbake synth solid ... (run 'voxbake synth solid --help' for its options)"
    assert error == "voxbake synth solid: error: argument --res: 'x' is not an integer"
    assert main([]) == 2
    usage, error = capsys.readouterr().err.strip().splitlines()
    assert usage == "usage: voxbake ... (run 'voxbake --help' for its options)"
    assert error.startswith("voxbake: error: the following arguments are required: COMMAND")
    assert main(["-x", "--quiet"]) == 2  # options and no command: the options are named
    usage, error = capsys.readouterr().err.strip().splitlines()
    assert error == ("voxbake: error: unrecognized arguments: -x --quiet, and no COMMAND: the options follow a "
                     "command (run 'voxbake --help' for the commands)")


@pytest.mark.parametrize("blank", ["", "  "])
@pytest.mark.parametrize("argv, option", [
    (["analyze", "{}"], "FILE_OR_NAME"), (["analyze", "perlin", "--plot", "{}"], "--plot"),
    (["bake", "perlin", "-o", "{}"], "-o/--output"),
    (["bake", "perlin", "-o", "a.vdb", "--save-job", "{}"], "--save-job"),
    (["bake", "perlin", "-o", "a.vdb", "--shape", "{}"], "--shape"),
    (["bake", "perlin", "-o", "a.vdb", "--grid-name", "{}"], "--grid-name"),
    (["bake", "wood", "-o", "a.vdb", "--colormap", "{}"], "--colormap"),
    (["bake", "perlin", "-o", "a.vdb", "--scheduler", "{}"], "--scheduler"),
    (["bake", "perlin", "-o", "a.vdb", "--device", "{}"], "--device"),
    (["deform", "{}", "--texture", "wood", "-o", "d"], "MESH"),
    (["deform", "torus", "--texture", "wood", "-o", "{}"], "-o/--output"),
    (["inspect", "{}"], "FILE"), (["inspect", "a.vdb", "--render", "{}"], "--render"),
    (["synth", "quilt", "{}", "-o", "q.png"], "exemplar"), (["synth", "solid", "--x", "{}", "-o", "s.vdb"], "--x"),
    (["terrain", "-o", "t.obj", "--normal-map", "{}"], "--normal-map"),
    (["uvbake", "torus", "--volume", "{}", "-o", "u.png"], "--volume"),
    (["uvbake", "torus", "--texture", "wood", "-o", "{}"], "-o/--output"),
])
def test_empty_and_blank_paths_and_names_are_refused_by_name(tmp_path, monkeypatch, capsys, argv, option, blank):
    """An empty or blank path or name is refused as it is parsed, naming its option, before any
    work: never "not given", nor the current folder (Path("") is "."), nor a blank grid name."""
    monkeypatch.chdir(tmp_path)
    assert main([blank if a == "{}" else a for a in argv]) == 2
    error = capsys.readouterr().err.strip().splitlines()[-1]
    assert f"argument {option}:" in error and "empty" in error, error
    assert list(tmp_path.iterdir()) == []


def test_workers_and_octaves_out_of_range_are_usage_errors(capsys):
    assert main(["bake", "perlin", "--res", "8", "--workers", "100000", "-o", "w.vdb"]) == 2
    assert "--workers 100000: give 1 to 256" in capsys.readouterr().err
    assert main(["bench", "--sizes", "8", "--octaves", "nan"]) == 2  # NaN passed the range test
    assert "octaves in 1..32" in capsys.readouterr().err
