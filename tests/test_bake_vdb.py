"""Dense bakes and the .vdb files they write, read back with the binding and with vdb_print."""

import json
import re
import shutil
from pathlib import Path
import subprocess

import numpy as np
import pytest

import noise_reference as ref
from voxbake import Grid, NoiseSpec, bake_dense, evaluate_points, write_vdb, VolumeGrid
from voxbake.errors import GridTooLargeError, OutputError
from voxbake.job.model import make_job
from voxbake.job.run import run
from voxbake.openvdb_binding import vdb

GRID = Grid.from_bounds((-1.0, -0.5, 0.0), (1.0, 0.5, 0.75), resolution=32)  # 32 x 16 x 12
SPEC = NoiseSpec(noise="perlin", fractal="fbm", octaves=3, frequency=3.0, seed=5)


def test_grid_geometry():
    assert GRID.dims == (32, 16, 12)
    assert GRID.voxel_size == pytest.approx(1 / 16)
    assert GRID.origin == pytest.approx((-1 + 1 / 32, -0.5 + 1 / 32, 1 / 32))
    assert GRID.bounds_max == pytest.approx((1.0, 0.5, 0.75))


def test_dense_bake_is_the_noise_at_voxel_centres_in_x_y_z_order():
    result = bake_dense(SPEC, GRID)
    assert result.values.shape == (32, 16, 12) and result.values.flags.c_contiguous
    pts = GRID.world_points()
    want = evaluate_points(pts.reshape(-1, 3), SPEC).reshape(GRID.dims)
    assert np.array_equal(result.values, want)
    # voxel (i, j, k) is x = i: the reference at the centre of voxel (5, 2, 7)
    centre = np.array([[-1 + (5 + 0.5) / 16, -0.5 + (2 + 0.5) / 16, (7 + 0.5) / 16]])
    assert result.values[5, 2, 7] == pytest.approx(
        ref.noise(centre, noise="perlin", fractal_name="fbm", octaves=3, frequency=(3, 3, 3), seed=5)[0], abs=1e-5)
    assert result.min == result.values.min() and result.max == result.values.max()


def test_dense_gradient_matches_point_gradient():
    result = bake_dense(SPEC, GRID, gradient=True)
    _, g = evaluate_points(GRID.world_points().reshape(-1, 3), SPEC, gradient=True)
    assert result.gradient.shape == (32, 16, 12, 3)
    # GRID's voxel centres and lattice coordinates are exact in float32: the same bits
    assert np.array_equal(result.gradient.reshape(-1, 3), g)


def test_bake_into_given_arrays_reuses_them():
    out = np.full(GRID.dims, np.nan, dtype=np.float32)
    result = bake_dense(SPEC, GRID, out=out)
    assert result.values is out and not np.isnan(out).any()


def test_same_inputs_same_bits():
    assert bake_dense(SPEC, GRID).values.tobytes() == bake_dense(SPEC, GRID).values.tobytes()


def test_refuses_a_grid_too_big_for_memory():
    huge = Grid.from_bounds((0, 0, 0), (1, 1, 1), resolution=8192)  # 2 TiB of float32
    with pytest.raises(GridTooLargeError, match=r"GiB.*sparse or streamed"):
        bake_dense(SPEC, huge)


def _vdb_print(path, *flags):
    exe = shutil.which("vdb_print")
    assert exe, "vdb_print (libopenvdb-tools) is part of the set-up"
    return subprocess.run([exe, str(path), *flags], capture_output=True, text=True, check=True).stdout


def test_vdb_round_trip(tmp_path):
    summary = run(make_job(SPEC, [tmp_path / "fbm.vdb"], grid=GRID, gradient=True)).frames[0]
    paths = summary.paths
    result = bake_dense(SPEC, GRID, gradient=True)
    assert (summary.min, summary.max, summary.active_voxels) == (result.min, result.max, GRID.voxel_count)
    path = paths[0]
    grids, meta = vdb.readAll(str(path))
    by_name = {g.name: g for g in grids}
    assert set(by_name) == {"density", "gradient"}
    density = by_name["density"]
    assert density.gridClass == vdb.GridClass.UNKNOWN  # a signed fBm is no fog volume (a renderer's density)
    assert density.activeVoxelCount() == 32 * 16 * 12
    assert density.evalActiveVoxelBoundingBox() == ((0, 0, 0), (31, 15, 11))
    assert density.transform.voxelSize()[0] == pytest.approx(1 / 16)
    # voxel (i, j, k) sits at world origin + (i, j, k) * voxel size
    assert density.transform.indexToWorld((5, 2, 7)) == pytest.approx(
        tuple(o + n / 16 for o, n in zip(GRID.origin, (5, 2, 7))))
    acc = density.getConstAccessor()
    for ijk in [(0, 0, 0), (5, 2, 7), (31, 15, 11), (17, 9, 3)]:
        assert acc.getValue(ijk) == result.values[ijk]
    back = np.zeros(GRID.dims, np.float32)
    density.copyToArray(back)
    assert np.array_equal(back, result.values)
    gacc = by_name["gradient"].getConstAccessor()
    assert gacc.getValue((5, 2, 7)) == pytest.approx(tuple(result.gradient[5, 2, 7]))
    assert meta["generator"] == "voxbake" and meta["seed"] == 5
    params = json.loads(meta["parameters"])
    assert params["noise"]["octaves"] == 3 and params["grid_dims"] == [32, 16, 12]

    text = _vdb_print(path, "-l", "-m")
    assert "Name: density" in text and "Name: gradient" in text
    assert "Number of active voxels:       6,144" in text
    assert "Bounding box of active voxels: [0, 0, 0] -> [31, 15, 11]" in text
    assert re.search(r"voxel size: 0\.0625", text)
    assert "class: unknown" in text
    # vdb_print's statistics agree with the baked array
    vmin = float(re.search(r"Min value: (\S+)", text).group(1))
    assert vmin == pytest.approx(float(result.values.min()), rel=1e-5)


def test_zero_valued_voxels_stay_active(tmp_path):
    grid = Grid.from_bounds((0, 0, 0), (8, 8, 8), resolution=8)  # voxel centres at lattice + 0.5
    lattice = Grid((-0.5, -0.5, -0.5), 1.0, (8, 8, 8))  # centres on the lattice: noise is 0 there
    values = bake_dense(NoiseSpec(), lattice).values
    assert np.all(values == 0)
    path = write_vdb(tmp_path / "zeros.vdb", [VolumeGrid("density", values, grid)])
    assert vdb.read(str(path), "density").activeVoxelCount() == 512


READ_AND_LIST_MAPPINGS = """
import json, sys
from voxbake.openvdb_binding import vdb
grid = vdb.read(sys.argv[1], "density")  # delayed loading: the voxels stay in the mapped file
files = {line.split(None, 5)[-1].strip() for line in open("/proc/self/maps") if line.count(" ") >= 5}
print(json.dumps(sorted(f for f in files if "openvdb_temp" in f or f.endswith(".vdb"))))
"""


@pytest.mark.skipif(not Path("/proc/self/maps").exists(), reason="needs Linux's /proc")
def test_reading_a_file_maps_it_without_a_temporary_copy(tmp_path):
    import os
    import sys

    grid = Grid.from_bounds((0, 0, 0), (1, 1, 1), resolution=32)
    path = write_vdb(tmp_path / "n.vdb", [VolumeGrid("density", bake_dense(NoiseSpec(), grid).values, grid)])
    env = {k: v for k, v in os.environ.items() if not k.startswith("OPENVDB_")}
    out = subprocess.run([sys.executable, "-c", READ_AND_LIST_MAPPINGS, str(path)], env=env, capture_output=True,
                         text=True, check=True).stdout
    # OpenVDB's own default maps "/tmp/openvdb_temp_... (deleted)", a whole copy made at open;
    # without delayed loading nothing would be mapped, and a region would read the whole grid
    assert json.loads(out) == [str(path)]


def test_write_errors_leave_nothing(tmp_path):
    values = np.zeros((4, 4, 4), np.float32)
    grid = Grid.from_bounds((0, 0, 0), (1, 1, 1), resolution=4)
    with pytest.raises(OutputError, match="unknown output format"):
        write_vdb(tmp_path / "x.exr2", [VolumeGrid("d", values, grid)])
    a_file = tmp_path / "a_file"
    a_file.write_text("")
    with pytest.raises(OutputError, match="is not a folder"):
        write_vdb(a_file / "x.vdb", [VolumeGrid("d", values, grid)])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_file"]


def test_unwritable_folder(tmp_path):
    """Root ignores folder permissions (CI runs as root), so the folder is a read-only tmpfs
    mount; where mounting is not allowed (not root), a folder of mode 0500 does it."""
    import subprocess

    locked = tmp_path / "locked"
    locked.mkdir()
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "ro,size=64k", "tmpfs", str(locked)],
                             capture_output=True).returncode == 0
    if not mounted:
        if __import__("os").geteuid() == 0:
            pytest.skip("root, and mounting a read-only tmpfs is not allowed here")
        locked.chmod(0o500)
    try:
        with pytest.raises(OutputError, match="not writable"):
            write_vdb(locked / "x.vdb", [VolumeGrid("d", np.zeros((4, 4, 4), np.float32),
                                                    Grid.from_bounds((0, 0, 0), (1, 1, 1), resolution=4))])
        assert list(locked.iterdir()) == []
    finally:
        if mounted:
            subprocess.run(["umount", "-l", str(locked)], capture_output=True)
        else:
            locked.chmod(0o700)


def test_interrupted_write_leaves_no_partial_file(tmp_path, monkeypatch):
    values = np.zeros((4, 4, 4), np.float32)
    grid = Grid.from_bounds((0, 0, 0), (1, 1, 1), resolution=4)
    real_write = vdb.write

    def write_then_interrupt(path, *args, **kwargs):
        real_write(path, *args, **kwargs)  # a complete temporary file exists now
        raise KeyboardInterrupt

    monkeypatch.setattr(vdb, "write", write_then_interrupt)
    with pytest.raises(KeyboardInterrupt):
        write_vdb(tmp_path / "x.vdb", [VolumeGrid("d", values, grid)])
    assert list(tmp_path.iterdir()) == []
