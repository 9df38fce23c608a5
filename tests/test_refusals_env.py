"""Bad environments, streams and benchmark options, each refused in one line (a probe of
`voxbake bench`, the caches, the locale and the standard streams found these accepted, crashing
or failing after the work): what the user gets is the exit code and that line."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from voxbake.cli.main import main
from voxbake.errors import ParameterError

REPO = Path(__file__).resolve().parents[1]


def voxbake(*args, env=None, shell_redirect: str = "", **kw):
    """`python -m voxbake ARGS` in a child process (what a user's shell runs), with `env` added;
    `shell_redirect` appended through sh (closed streams)."""
    full = {**os.environ, **(env or {})}
    if shell_redirect:
        command = " ".join([f"'{sys.executable}'", "-m", "voxbake", *(f"'{a}'" for a in args), shell_redirect])
        return subprocess.run(["sh", "-c", command], env=full, cwd=REPO, capture_output=True, text=True,
                              timeout=300, **kw)
    return subprocess.run([sys.executable, "-m", "voxbake", *args], env=full, cwd=REPO, capture_output=True,
                          text=True, timeout=300, **kw)


def one_line(stderr: str) -> str:
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in stderr, stderr
    return lines[0]


def test_an_empty_pocl_cache_dir_is_unset_not_an_abort():
    """PoCL aborted the process on an assertion (exit 134) for POCL_CACHE_DIR=''."""
    done = voxbake("devices", env={"POCL_CACHE_DIR": ""})
    assert done.returncode == 0 and "Portable Computing Language" in done.stdout


def test_a_pocl_cache_that_is_a_file_is_named_by_the_failed_build(tmp_path):
    """PoCL lists its device but fails every build it cannot cache, with no word of why."""
    blocker = tmp_path / "pocl"
    blocker.write_text("")
    done = voxbake("bake", "perlin", "--res", "8", "-o", str(tmp_path / "a.vdb"),
                   env={"POCL_CACHE_DIR": str(blocker), "VOXBAKE_CACHE_DIR": str(tmp_path / "vb")})
    assert done.returncode == 1
    line = one_line(done.stderr)
    assert f"cannot make its cache {blocker}" in line and "is not a folder" in line
    assert not (tmp_path / "a.vdb").exists()


def test_caches_nothing_can_go_into_are_refused_before_the_work(monkeypatch, capsys):
    """`bench --tune` printed its choice and kept nothing; `devices --warm` said "cached"."""
    monkeypatch.setenv("VOXBAKE_CACHE_DIR", "/proc/voxbake-cache")
    assert main(["bench", "--tune"]) == 1
    assert "cannot keep the tuning record in /proc/voxbake-cache" in capsys.readouterr().err
    monkeypatch.setenv("POCL_KERNEL_CACHE", "0")  # then voxbake keeps the binaries itself
    assert main(["devices", "--warm", "perlin"]) == 1
    assert "cannot keep the built programs in /proc/voxbake-cache" in capsys.readouterr().err


@pytest.mark.parametrize("record", ["[1]", "7", '"x"', "{"])
def test_a_damaged_tuning_record_is_ignored(tmp_path, monkeypatch, record):
    """A tuning record holding a list or a number broke every bake with an AttributeError."""
    from voxbake.opencl import tuning
    from voxbake.opencl.runtime import get_runtime

    monkeypatch.setenv("VOXBAKE_CACHE_DIR", str(tmp_path))
    runtime = get_runtime()
    tuning._path(runtime).write_text(record)
    assert tuning.stored(runtime) is None and tuning.row_group(runtime) == tuning.DEFAULT_ROW_GROUP


def test_output_names_the_volume_libraries_cannot_open_are_refused_before_the_bake(tmp_path, capsys):
    """OpenVDB, OpenEXR, VTK and USD take UTF-8 names: a Latin-1 byte failed in the writer
    after the bake (and a USD stage after its VDB files were written)."""
    latin = os.fsdecode(bytes(tmp_path) + b"/bruit\xe9.vdb")
    assert main(["bake", "perlin", "--res", "8", "-o", latin]) == 1
    assert "bruit\\xe9.vdb: the name holds bytes that are not UTF-8" in capsys.readouterr().err
    stage = os.fsdecode(bytes(tmp_path) + b"/sc\xe8ne.usda")
    assert main(["bake", "perlin", "--res", "8", "-o", str(tmp_path / "a.vdb"), "-o", stage]) == 1
    assert "not UTF-8" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_an_ascii_locale_refuses_what_it_cannot_name(tmp_path):
    """Under an ASCII locale with UTF-8 mode off, a non-ASCII name baked and then failed to
    make its temporary name (given on the command line), or failed as "unexpected" (in a preset,
    where it is real text the file system's encoding cannot hold)."""
    ascii_locale = {"LC_ALL": "POSIX", "PYTHONUTF8": "0"}
    done = voxbake("bake", "perlin", "--res", "8", "-o", str(tmp_path / "bruit_é.vdb"), env=ascii_locale)
    assert done.returncode == 1 and "not UTF-8 text here" in one_line(done.stderr)
    preset = tmp_path / "job.toml"
    preset.write_text(f'[noise]\nnoise = "perlin"\n[grid]\nresolution = 8\n[output]\nfiles = ["{tmp_path}/café.vdb"]\n',
                      encoding="utf-8")
    done = voxbake("bake", str(preset), env=ascii_locale)
    assert done.returncode == 1 and "café.vdb: the name holds bytes that are not UTF-8" in \
        one_line(done.stderr).replace("\\xe9", "é")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["job.toml"]


def test_closed_and_failing_streams_get_one_line(tmp_path):
    """--help into a closed pipe gave a 46-line BrokenPipeError traceback, --version to a full
    disk an OSError one; a closed stdout an AttributeError, after the file was written; a
    closed stderr sent the error line into stdout."""
    for args in (("bake", "--help"), ("--version",), ("list",)):  # into a pipe its reader has left
        read, write = os.pipe()
        os.close(read)
        with os.fdopen(write, "w") as closed_pipe:
            done = subprocess.run([sys.executable, "-m", "voxbake", *args], stdout=closed_pipe, stderr=subprocess.PIPE,
                                  cwd=REPO, text=True, timeout=300)
        assert (done.returncode, done.stderr) == (0, ""), args
    full = voxbake("--version", shell_redirect="> /dev/full")
    assert full.returncode == 1 and "cannot write the output to stdout" in one_line(full.stderr)
    closed = voxbake("bake", "perlin", "--res", "8", "-o", str(tmp_path / "a.vdb"), shell_redirect=">&-")
    assert closed.returncode == 1 and "standard output is closed" in one_line(closed.stderr)
    assert not (tmp_path / "a.vdb").exists()
    quiet = voxbake("bench", "--sizes", "0", "--json", shell_redirect="2>&-")
    assert quiet.returncode == 2 and quiet.stdout == ""


def test_a_broken_install_is_one_line(tmp_path):
    """A module that fails as it loads (here pyopencl) gave a traceback for every command, --version too."""
    (tmp_path / "pyopencl.py").write_text("raise ImportError('pyopencl is broken here')\n")
    for args in (("list",), ("--version",)):
        done = voxbake(*args, env={"PYTHONPATH": str(tmp_path)})
        assert done.returncode == 1
        assert one_line(done.stderr) == ("voxbake: error: cannot start: ImportError: pyopencl is broken here "
                                         "(a broken or incomplete install: run 'make setup' again; --debug shows "
                                         "the traceback)")


@pytest.mark.parametrize("argv, says", [
    (["--peers", "--octaves", "1.5"], "octave counts must be whole numbers"),  # was summed as 1
    (["--end-to-end", "--octaves", "2", "4"], "bakes one octave count"),  # the 2 was dropped
    (["--warp", "1e-300"], "below float32's smallest normal number"),  # a warp of 0, labelled 1e-300
    (["--texture-share", "--texture", "wood", "wood"], "--texture: 'wood' is given twice"),
    (["--sizes", "16", "16"], "--sizes: 16 is given twice"),
    # every size and the warped twins' octaves before the first is measured (they failed after it,
    # the sizes naming a voxel size, and an exit 1)
    (["--sizes", "16", "100000"], "--sizes 100000: voxel size = 1e-05 is below"),
    (["--sizes", "1100000"], "--sizes 1100000: resolution = 1100000 must be"),
    (["--noise-share", "--sizes", "16", "--octaves", "1", "32"], "--octaves 32 with --warp 0.5: a warped bake's"),
    (["--sizes", "16", "--octaves", "1", "32", "--warp", "0.5", "--noise", "perlin", "--texture", "--fractal"],
     "--octaves 32 with --warp 0.5: a warped bake's"),  # the noise table's warped cases too
    (["--sparse", "--sizes", "16", "1100000"], "--sizes 1100000: resolution = 1100000 must be"),
])
def test_bench_refuses_what_it_would_measure_otherwise(capsys, argv, says):
    assert main(["bench", *argv]) == 2
    assert says in capsys.readouterr().err


def test_bench_sparse_fails_when_a_case_fails(monkeypatch, capsys):
    """A case its process could not finish (here: too big) was a row, and the exit 0; the
    in-process share after the cases ran out of memory on it."""
    from voxbake import bench

    shared = []
    monkeypatch.setattr(bench, "band_share", lambda size, **k: shared.append(size))
    assert main(["bench", "--sparse", "--sizes", "100000", "--json"]) == 1
    captured = capsys.readouterr()
    printed = json.loads(captured.out)
    assert [r["mode"] for r in printed["cases"]] == ["sparse", "streamed", "dense"]
    assert all("more than the" in r["error"] for r in printed["cases"]) and printed["band_shares"] == []
    assert shared == []  # nothing measured in this process for it
    assert one_line(captured.err).startswith("voxbake bench: error: 3 of 3 cases failed; size 100000, sparse: "
                                             "the brick mask of (100000, 100000, 33334) voxels needs about")


def test_float32_subnormal_parameters_are_refused():
    from voxbake import NoiseSpec

    for name, value in (("warp_amplitude", 1e-300), ("amplitude", -1e-40), ("frequency", (1.0, 1e-39, 1.0))):
        with pytest.raises(ParameterError, match=f"{name} = .* is below float32's smallest normal number"):
            NoiseSpec(**{name: value})
    assert NoiseSpec(warp_amplitude=0.0, amplitude=1.2e-38).amplitude == 1.2e-38  # 0 and normal numbers stay


def test_devices_lists_them_before_a_bad_default_device_fails():
    done = voxbake("devices", env={"VOXBAKE_DEVICE": "no-such-device"})
    assert done.returncode == 1 and "Portable Computing Language" in done.stdout  # the list, then the error
    assert "no OpenCL device matches 'no-such-device'" in one_line(done.stderr)


def test_bench_prints_small_figures_in_significant_digits():
    from voxbake.cli.bench import _num

    assert (_num(0.0022, 9, 1), _num(0.0, 6, 1), _num(12.345, 7, 1)) == ("   0.0022", "   0.0", "   12.3")


def test_bench_sizes_past_the_memory_are_refused_before_the_first(capsys):
    assert main(["bench", "--sizes", "16", "5000", "--noise", "perlin", "--texture"]) == 1
    err = capsys.readouterr()
    assert err.out == "" and "--sizes 5000: the benchmark's arrays (1 float a voxel) needs about" in err.err
    assert "give smaller --sizes" in err.err


def test_input_names_the_volume_libraries_cannot_open_are_refused_by_name(tmp_path, capsys):
    """A Latin-1 byte in a volume's or a mesh's name failed in OpenVDB's or VTK's reader as an
    encoding error: refused by name, as outputs are."""
    volume = tmp_path / "a.vdb"
    assert main(["bake", "perlin", "--res", "8", "-o", str(volume), "-q"]) == 0
    capsys.readouterr()
    latin = os.fsdecode(bytes(tmp_path) + b"/vol\xe9.vdb")
    os.rename(volume, latin)
    mesh = os.fsdecode(bytes(tmp_path) + b"/tore\xe9.ply")
    Path(mesh).write_bytes(b"ply\n")
    for argv in (["inspect", latin], ["bake", "perlin", "--res", "8", "--mesh", mesh, "--sparse", "band", "--band", "0.1",
                                       "-o", str(tmp_path / "b.vdb")]):
        assert main(argv) == 1
        assert "the name holds bytes that are not UTF-8 text here" in capsys.readouterr().err
