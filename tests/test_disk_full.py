"""A full disk for every writer: VDB, EXR, PLY, OBJ, VTP, PNG, GIF.

Each case writes into a small tmpfs (mounted here; the tests run as root in CI, and skip with
the reason where mounting is not allowed) that cannot hold the file: the command must exit 1 with
one line naming the cause ("No space left on device"), leave no file under the final name and no
temporary. Several native writers (OpenVDB, VTK) ignore the failed writes, so this is what the
read-back verification of voxbake.files.atomic is for.
"""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from voxbake.errors import OutputError

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture
def small_disk(tmp_path):
    mounted = []

    def make(size_kib: int = 192, leave_kib: int | None = None) -> Path:
        folder = tmp_path / f"disk{len(mounted)}"
        folder.mkdir()
        done = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size_kib}k", "tmpfs", str(folder)],
                              capture_output=True, text=True)
        if done.returncode != 0:
            pytest.skip(f"cannot mount a small tmpfs ({done.stderr.strip() or done.returncode}); "
                        "the disk-full tests need root")
        mounted.append(folder)
        if leave_kib is not None:  # fill it, leaving leave_kib free
            st = os.statvfs(folder)
            free = st.f_bavail * st.f_frsize
            with open(folder / "filler", "wb") as f:
                f.write(b"\0" * max(0, free - leave_kib * 1024))
        return folder

    yield make
    for folder in mounted:
        subprocess.run(["umount", "-l", str(folder)], capture_output=True)


def _voxbake(*args, timeout=600):
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run([sys.executable, "-m", "voxbake", *args], capture_output=True, text=True,
                          timeout=timeout, env=env, cwd=ROOT)


def _assert_refused(done, folder: Path, expect=("filler",)):
    assert done.returncode == 1, (done.returncode, done.stderr)
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1, done.stderr
    assert "No space left on device" in lines[0] and "Traceback" not in done.stderr
    assert sorted(p.name for p in folder.iterdir()) == sorted(expect)  # no file, no temporary


@pytest.mark.parametrize("extra", [[], ["--streamed"], ["--sparse", "above", "--cutoff", "-2"]])
def test_vdb(small_disk, extra):
    disk = small_disk(leave_kib=96)
    done = _voxbake("bake", "perlin", "--bounds", "0", "0", "0", "1", "1", "1", "--res", "64",
                    *extra, "-o", str(disk / "o.vdb"), "-q")
    _assert_refused(done, disk)


def test_exr(small_disk):
    disk = small_disk(leave_kib=96)
    done = _voxbake("bake", "perlin", "--bounds", "0", "0", "0", "1", "1", "1", "--res", "64",
                    "-o", str(disk / "o.exr"), "-q")
    _assert_refused(done, disk)


@pytest.mark.parametrize("suffix", [".ply", ".obj", ".vtp", ".exr"])
def test_terrain_meshes_and_heightfield(small_disk, suffix):
    disk = small_disk(leave_kib=64)
    done = _voxbake("terrain", "--res", "257", "-o", str(disk / f"t{suffix}"))
    assert done.returncode != -11, "VTK's writer crashed"
    _assert_refused(done, disk)


def test_png_plot(small_disk):
    disk = small_disk(leave_kib=8)
    done = _voxbake("analyze", "perlin", "--res", "32", "--plot", str(disk / "p.png"))
    _assert_refused(done, disk)


def test_png_render_and_gif(small_disk, tmp_path):
    """In process: the PNG renderer and the GIF writer of the rest-pose animation."""
    from voxbake.files.pictures import render
    from voxbake.scene.restpose import write_gif

    disk = small_disk(leave_kib=4)
    values = np.random.default_rng(1).random((24, 24, 24)).astype(np.float32)
    with pytest.raises(OutputError, match="No space left on device"):
        render(values, (1, 1, 1), (0, 0, 0), disk / "r.png", style="slices", window=(400, 300))
    frames = []
    for k in range(3):  # pictures written elsewhere; only the GIF goes to the full disk
        frames.append(render(np.roll(values, k, axis=0), (1, 1, 1), (0, 0, 0), tmp_path / f"f{k}.png",
                             style="slices", window=(400, 300)))
    with pytest.raises(OutputError, match="No space left on device"):
        write_gif(disk / "a.gif", frames)
    assert sorted(p.name for p in disk.iterdir()) == ["filler"]
    # and with room, the same calls write complete files
    roomy = small_disk(size_kib=4096)
    assert render(values, (1, 1, 1), (0, 0, 0), roomy / "r.png", style="slices", window=(400, 300)).is_file()
    from PIL import Image

    with Image.open(write_gif(roomy / "a.gif", frames)) as gif:
        assert gif.n_frames == 3


def test_deform_frames(small_disk):
    disk = small_disk(size_kib=640)
    done = _voxbake("deform", "torus", "--texture", "bozo", "--frames", "3", "--res", "32",
                    "-o", str(disk / "d"), "-q")
    assert done.returncode == 1 and len(done.stderr.strip().splitlines()) == 1, done.stderr
    assert "No space left on device" in done.stderr
    folder = disk / "d"
    written = list(folder.iterdir()) if folder.exists() else []
    assert not folder.exists() or written, "a failed write left the folder it made, empty"
    assert [p.name for p in written if ".part" in p.name] == []
    for p in written:  # what is there is complete: it reads back
        if p.suffix == ".vdb":
            from voxbake.files.verify import read_vdb_descriptors

            grids, size = read_vdb_descriptors(p)
            assert grids[-1].end_pos == size


def test_atomic_output_reports_the_cause_of_a_short_file(small_disk):
    """A writer that ignores its failed writes (as OpenVDB's does): the verification finds the
    short file and the probe names the cause."""
    from voxbake.files.atomic import IncompleteFile, atomic_output

    disk = small_disk(leave_kib=8)

    def silent_writer(path):
        try:
            with open(path, "wb") as f:
                f.write(b"x" * (64 * 1024))
        except OSError:
            pass  # swallowed, like a C++ ofstream

    def verify(path):
        if path.stat().st_size != 64 * 1024:
            raise IncompleteFile(f"{path.stat().st_size} bytes of 65536")

    with pytest.raises(OutputError, match=r"No space left on device: the file came out incomplete: \d+ bytes"):
        with atomic_output(disk / "x.bin", verify=verify) as tmp:
            silent_writer(tmp)
    assert sorted(p.name for p in disk.iterdir()) == ["filler"]


def test_synth_image_names_its_output_not_the_temporary(small_disk, tmp_path):
    """The EXR library's error names the file it failed to write: the temporary, which the user
    never sees; the line names the output."""
    from PIL import Image

    exemplar = tmp_path / "ex.png"
    Image.fromarray((np.random.default_rng(1).random((24, 24, 3)) * 255).astype(np.uint8)).save(exemplar)
    disk = small_disk(leave_kib=8)
    done = _voxbake("synth", "quilt", str(exemplar), "--size", "96", "--block", "8", "-o", str(disk / "q.exr"), "-q")
    _assert_refused(done, disk)
    assert str(disk / "q.exr") in done.stderr and ".part" not in done.stderr, done.stderr
