"""Distributed bakes (issue 18): a local Dask cluster of 2 worker processes bakes a fire
sequence and single grids (sparse band, above, shape, dense slabs) into the same files as the
single-process run, voxel for voxel and key for key; a worker killed mid-job loses nothing;
an unreachable scheduler is one line and exit 1; what cannot run is refused.

One cluster serves the module (starting one costs seconds); grids are small. Outputs are
compared by content (OpenVDB writes a fresh UUID per file): file metadata, each grid's
metadata, class, transform, background, active voxels and their values."""

import os
import shutil
import signal
import socket
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from voxbake import NoiseSpec, TextureSpec
from voxbake.cli.main import main
from voxbake.job.model import JobError, make_job
from voxbake.job.run import run
from voxbake.openvdb_binding import vdb
from voxbake.files.exr import read_exr_volume

distributed = pytest.importorskip("distributed")

from voxbake.job import distributed as vd  # noqa: E402

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def client():
    with vd.cluster_client(workers=2) as c:
        yield c


def voxels(g, mask: bool = True):
    """Grid `g` over its active bounding box: every value (active or not, as copyToArray reads
    them) and, with `mask`, which voxels are active (None without: a Python loop over every
    active voxel)."""
    lo, hi = (np.array(v) for v in g.evalActiveVoxelBoundingBox())
    shape = tuple(hi - lo + 1) + ((3,) if g.valueTypeName.startswith("vec3") else ())
    values = np.zeros(shape, np.float32)
    g.copyToArray(values, ijk=tuple(int(v) for v in lo))
    if not mask:
        return lo, values, None
    active = np.zeros(shape[:3], bool)
    single = []
    for item in g.citerOnValues():  # voxels of leaves, and active tiles
        low, high = item["min"], item["max"]
        if low == high:
            single.append(low)  # set at once below: numpy per voxel cost 4x the loop
        else:
            active[tuple(slice(a - o, b - o + 1) for a, b, o in zip(low, high, lo))] = True
    if single:
        active[tuple((np.array(single) - lo).T)] = True
    return lo, values, active


def content(path, mask: bool = True):
    """What a VDB file holds, without its UUID: file metadata and, per grid, metadata, class,
    transform, background, values, active voxel count and (with `mask`) the active voxels."""
    grids, meta = vdb.readAll(str(path))
    out = {"file": dict(meta)}
    for g in grids:
        lo, values, active = voxels(g, mask)
        out[g.name] = {"metadata": dict(g.metadata), "class": str(g.gridClass), "background": g.background,
                       "transform": [g.transform.indexToWorld(p) for p in ((0, 0, 0), (1, 2, 3))],
                       "active": g.activeVoxelCount(), "lo": tuple(lo), "values": values, "mask": active}
    return out


def assert_same_files(ref: Path, out: Path, masks_of=None):
    """The same files in both folders, grid by grid bit for bit; the active voxels compared one
    by one in the files `masks_of` names (default all), elsewhere their count and bounds."""
    names = sorted(p.name for p in ref.iterdir())
    assert names and names == sorted(p.name for p in out.iterdir())  # no extra file, no stale temporary
    for name in names:
        if name.endswith(".exr"):
            a, b = read_exr_volume(ref / name), read_exr_volume(out / name)
            assert np.array_equal(a[0], b[0]), name
            continue
        mask = masks_of is None or name in masks_of
        a, b = content(ref / name, mask), content(out / name, mask)
        assert a.keys() == b.keys(), name
        assert a["file"] == b["file"], name
        for grid in a.keys() - {"file"}:
            ga, gb = a[grid], b[grid]
            assert ga["active"] > 0, (name, grid)
            for key in ("metadata", "class", "background", "transform", "active", "lo"):
                assert ga[key] == gb[key], (name, grid, key)
            assert np.array_equal(ga["mask"], gb["mask"]), (name, grid)
            assert ga["values"].tobytes() == gb["values"].tobytes(), (name, grid)  # bit for bit


def bake_both(tmp_path, job_of, client, **kw):
    """The job baked in this process into out/, moved to ref/, then baked on the cluster into
    out/ (the same paths, so the files' recorded parameters match); returns both folders and
    the distributed result."""
    out, ref = tmp_path / "out", tmp_path / "ref"
    job = job_of(out)
    run(job)
    shutil.move(out, ref)
    result = vd.run_distributed(job, client, **kw)
    return ref, out, result


def test_fire_sequence_equals_single_process(tmp_path, client):
    job_of = lambda out: make_job(TextureSpec.create("fire"), [out / "fire_####.vdb"], resolution=16,  # noqa: E731
                                  frames="1-24")
    builds = client.run(lambda: vd.PLAN_BUILDS)
    ref, out, result = bake_both(tmp_path, job_of, client)
    assert_same_files(ref, out, masks_of={"fire_0001.vdb", "fire_0013.vdb", "fire_0024.vdb"})
    assert len(list(out.iterdir())) == 24 and result.units == 24 and result.workers == 2
    assert [f.frame for f in result.frames] == list(range(1, 25))
    assert result.bytes_written == sum(p.stat().st_size for p in out.iterdir())
    # each worker built the job's plan, device and programs once, whatever its number of frames
    after = client.run(lambda: vd.PLAN_BUILDS)
    assert all(after[w] - builds.get(w, 0) <= 1 for w in after)
    assert sum(after[w] - builds.get(w, 0) for w in after) == len(result.worker_pids)


NOISE = NoiseSpec(fractal="fbm", octaves=4, frequency=2.0, seed=3)


@pytest.mark.parametrize("case", ["band", "above_texture", "shape", "dense_exr"])
def test_one_grid_in_units_equals_single_process(tmp_path, client, case):
    box = ((-1.5, -1.5, -0.5), (1.5, 1.5, 0.5))
    if case == "band":  # the sparse band (512^3 in examples/bench_distributed.py), with its gradient
        job_of = lambda out: make_job(NOISE, [out / "band.vdb"], mask="band", mesh="torus",  # noqa: E731
                                      resolution=96, gradient=True)
        kw = {"unit_bricks": 64}
    elif case == "above_texture":  # each worker selects its range's bricks, exactly; two of three channels
        job_of = lambda out: make_job(TextureSpec.create("marble", veins=3.0), [out / "above.vdb"],  # noqa: E731
                                      mask="above", cutoff=0.6, resolution=48, channels=("density", "pattern"))
        kw = {"unit_bricks": 16}
    elif case == "shape":  # trimmed per unit, flood-filled once assembled
        job_of = lambda out: make_job(NOISE, [out / "shape.vdb"], shape="torus", resolution=56)  # noqa: E731
        kw = {"unit_bricks": 40}
    else:  # slabs along x into a tree, and an EXR densified from it
        job_of = lambda out: make_job(TextureSpec.create("wood"), [out / "wood.vdb", out / "wood.exr"],  # noqa: E731
                                      bounds=box, resolution=40, channels=("density", "Cd"))
        kw = {"slab_voxels": 2000}  # slabs 3 voxels thick
    ref, out, result = bake_both(tmp_path, job_of, client, **kw)
    assert_same_files(ref, out)
    assert result.units >= 4 and result.raw_bytes > result.bytes_received > 0
    wanted = {"above_texture": ["density", "pattern"], "dense_exr": ["Cd", "density"]}.get(case)
    if wanted:  # the units baked only the job's channels
        assert sorted(g.name for g in vdb.readAll(str(next(out.glob("*.vdb"))))[0]) == wanted
    assert len(result.frames) == 1 and result.frames[0].active_voxels > 0


def test_blocks_round_trip_losslessly():
    rng = np.random.default_rng(5)
    values = rng.standard_normal((7, 8, 8, 8, 3)).astype(np.float32)
    values[0, 0, 0, 0] = [np.nan, np.inf, -0.0]
    back = vd.unpack(vd.pack(values), values.shape)
    assert back.tobytes() == values.tobytes()
    origins = rng.integers(0, 1 << 20, (9, 3)).astype(np.int32)
    assert np.array_equal(vd.unpack(vd.pack(origins), origins.shape, np.int32), origins)


def _kill_a_busy_worker(client, killed: list):
    def on_unit(done, total):
        if killed or done < 2:
            return
        busy = [w for w, keys in client.processing().items() if keys]
        if not busy:  # between units: try again at the next one
            return
        pid = client.run(os.getpid, workers=busy[:1])[busy[0]]
        os.kill(pid, signal.SIGKILL)
        killed.append((pid, done, total))
    return on_unit


def test_killed_worker_loses_nothing(tmp_path, client):
    killed = []
    job_of = lambda out: make_job(TextureSpec.create("fire"), [out / "fire_$F4.vdb"], resolution=16,  # noqa: E731
                                  frames="1-24")
    ref, out, result = bake_both(tmp_path, job_of, client, on_unit=_kill_a_busy_worker(client, killed))
    assert killed and killed[0][1] < killed[0][2]  # killed with units still to come
    assert_same_files(ref, out)  # complete, identical, and no temporary left by the killed writer



def test_killed_worker_in_a_grid_job(tmp_path, client):
    killed = []
    job_of = lambda out: make_job(NOISE, [out / "band.vdb"], mask="band", mesh="torus", resolution=96)  # noqa: E731
    ref, out, result = bake_both(tmp_path, job_of, client, unit_bricks=24,
                                 on_unit=_kill_a_busy_worker(client, killed))
    assert killed and killed[0][1] < killed[0][2]
    assert_same_files(ref, out)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_unreachable_scheduler_is_one_line(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(vd, "CONNECT_TIMEOUT", 1.0)
    address = f"tcp://127.0.0.1:{_free_port()}"
    rc = main(["bake", "perlin", "--res", "8", "-o", str(tmp_path / "x.vdb"), "--scheduler", address])
    err = capsys.readouterr().err
    assert rc == 1 and err.count("\n") == 1
    assert err.startswith(f"voxbake bake: error: cannot reach the Dask scheduler at {address}")
    assert not list(tmp_path.iterdir())
    monkeypatch.setenv("DASK_SCHEDULER_ADDRESS", address)  # the environment's scheduler, the same way
    assert main(["bake", "perlin", "--res", "8", "-o", str(tmp_path / "x.vdb")]) == 1
    assert "cannot reach the Dask scheduler" in capsys.readouterr().err


def test_refusals(tmp_path, client, monkeypatch):
    job = make_job(NOISE, [tmp_path / "x.vdb"], resolution=8)
    with pytest.raises(JobError, match="needs a distributed.Client"):
        vd.run_distributed(job, "tcp://127.0.0.1:8786")
    with monkeypatch.context() as m:  # workers with another voxbake could write other files
        m.setattr("voxbake.version.__version__", "0.0.0-elsewhere")
        with pytest.raises(vd.ClusterError, match=r"Dask workers run voxbake .*, this process 0.0.0-elsewhere"):
            vd.run_distributed(job, client)
    with pytest.raises(JobError, match="workers = 0"):
        with vd.cluster_client(workers=0):
            pass
    with pytest.raises(JobError, match="one of the two"):
        with vd.cluster_client(workers=2, scheduler="tcp://127.0.0.1:1"):
            pass
    with pytest.raises(vd.ClusterError, match="not a Dask scheduler address"):
        with vd.cluster_client(scheduler="nowhere://x"):
            pass
    base = ["bake", "perlin", "--res", "8", "-o", str(tmp_path / "x.vdb")]
    assert main(base + ["--workers", "0"]) == 2
    assert main(base + ["--dry-run", "--workers", "2"]) == 2
    assert main(base + ["--workers", "2", "--scheduler", "tcp://127.0.0.1:1"]) == 2
    assert not list(tmp_path.iterdir())


def test_cli_workers_and_local_runs_without_dask(tmp_path):
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    env.pop("DASK_SCHEDULER_ADDRESS", None)
    local = ("import sys; from voxbake.cli.main import main; "
             f"rc = main(['bake', 'perlin', '--res', '8', '-q', '-o', {str(tmp_path / 'a.vdb')!r}]); "
             "assert rc == 0 and 'distributed' not in sys.modules and 'dask' not in sys.modules, sys.modules.keys()")
    subprocess.run([sys.executable, "-c", local], env=env, check=True)
    cmd = [sys.executable, "-m", "voxbake", "bake", "fire", "--frames", "1-3", "--res", "8", "--workers", "1",
           "-o", str(tmp_path / "f_####.vdb")]
    done = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True)
    assert sorted(done.stdout.split()) == [str(tmp_path / f"f_{i:04d}.vdb") for i in (1, 2, 3)]
