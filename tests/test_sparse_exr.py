"""Sparse and streamed bakes, brick masks, and EXR files."""

import re
import shutil
import subprocess

import numpy as np
import OpenEXR
import pytest

from voxbake import Grid, NoiseSpec, bake_dense
from voxbake.bake.bricks import all_bricks, bricks_above, bricks_inside, bricks_near_surface
from voxbake.errors import ParameterError
from voxbake.files.exr import read_exr_volume, write_exr
from voxbake.job.model import JobError, make_job
from voxbake.job.run import run
from voxbake.domain.mesh import MeshError, read_mesh, torus
from voxbake.openvdb_binding import vdb
from voxbake.bake.sparse import bake_streamed, bake_sparse
from voxbake.cli.main import main

GRID = Grid.from_bounds((-1.5, -1.5, -0.5), (1.5, 1.5, 0.5), resolution=100)  # 100 x 100 x 34
SPEC = NoiseSpec(fractal="fbm", octaves=4, frequency=3.0, seed=2)
DONUT = torus(1.0, 0.35)


@pytest.fixture(scope="module")
def dense():
    return bake_dense(SPEC, GRID).values


def tree_to_array(tree, grid, components=1):
    out = np.zeros(grid.dims + ((3,) if components == 3 else ()), np.float32)
    tree.copyToArray(out, ijk=(0, 0, 0))
    return out


def test_all_bricks_equal_the_dense_bake_bit_for_bit(dense):
    baked = bake_sparse(SPEC, all_bricks(GRID), batch_bricks=100)  # several batches, edge bricks clipped
    assert baked.batches == -(-all_bricks(GRID).count // 100)
    assert baked.active_voxels == GRID.voxel_count
    assert tree_to_array(baked.tree, GRID).tobytes() == dense.tobytes()


def test_warped_bricks_equal_dense():
    spec = SPEC.replace(warp_amplitude=0.4)
    grid = Grid.from_bounds((0, 0, 0), (1, 1, 1), resolution=20)
    baked = bake_sparse(spec, all_bricks(grid))
    assert tree_to_array(baked.tree, grid).tobytes() == bake_dense(spec, grid).values.tobytes()


def test_streamed_equals_in_memory(dense):
    baked = bake_streamed(SPEC, GRID, slab_voxels=50_000)  # 14 voxels thick, 8 slabs
    assert baked.batches == 8
    assert tree_to_array(baked.tree, GRID).tobytes() == dense.tobytes()


def _centres(bricks):
    return (bricks.origins + 3.5) * GRID.voxel_size + np.array(GRID.bounds_min)


def test_band_bricks_hold_every_band_voxel_and_little_else(dense):
    band = 0.06
    bricks = bricks_near_surface(DONUT, GRID, band)
    # the torus' exact distance at every voxel centre
    p = GRID.world_points().reshape(-1, 3).astype(np.float64)
    ring = np.hypot(p[:, 0], p[:, 1]) - 1.0
    dist = (np.hypot(ring, p[:, 2]) - 0.35).reshape(GRID.dims)
    kept = np.zeros([-(-n // 8) for n in GRID.dims], bool)
    kept[tuple((bricks.origins // 8).T)] = True
    voxel_brick = kept.repeat(8, 0).repeat(8, 1).repeat(8, 2)[:100, :100, :34]
    assert voxel_brick[np.abs(dist) <= band].all()  # every band voxel is baked
    in_band = np.pad(np.abs(dist) <= band, [(0, 8 * n - d) for n, d in zip(kept.shape, GRID.dims)])
    needed = in_band.reshape(kept.shape[0], 8, kept.shape[1], 8, kept.shape[2], 8).any(axis=(1, 3, 5))
    assert needed.sum() <= bricks.count <= 1.5 * needed.sum()  # and little beyond it
    assert bricks.count < 0.7 * all_bricks(GRID).count
    baked = bake_sparse(SPEC, bricks)
    got = tree_to_array(baked.tree, GRID)
    assert np.array_equal(got[voxel_brick], dense[voxel_brick])
    assert np.all(got[~voxel_brick] == 0.0)  # background elsewhere
    assert baked.active_voxels == bricks.voxel_count == int(voxel_brick.sum())


def test_bricks_go_into_trees_as_blocks_exactly():
    """Trees.add_bricks copies a batch in few blocks (stacks along z, joined with the stacks
    beside them along y over the same z): the same trees as brick by brick, cut to the grid's
    far faces, scalar and vector, keeping or dropping voxels equal to the background, in
    batches that cut columns, and from a batch out of order (more, smaller blocks)."""
    from voxbake.bake.trees import Trees

    dims = (21, 30, 29)
    rng = np.random.default_rng(3)
    every = (np.argwhere(np.ones((3, 4, 4), bool)) * 8).astype(np.int32)
    origins = every[rng.random(len(every)) < 0.7]
    values = rng.random((len(origins), 8, 8, 8)).astype(np.float32)
    values[values < 0.2] = 0.0
    vectors = rng.random((len(origins), 8, 8, 8, 3)).astype(np.float32)
    vectors[values < 0.2] = 0.0
    shuffled = rng.permutation(len(origins))
    for keep_all, batches in ((True, np.array_split(np.arange(len(origins)), 3)), (False, [shuffled])):
        blocks, single = Trees([("d", 1), ("v", 3)]), Trees([("d", 1), ("v", 3)])
        calls, stacks = [], 0
        add_block = blocks.add_block
        blocks.add_block = lambda name, *args: calls.append(name) or add_block(name, *args)
        for part in batches:
            blocks.add_bricks("d", values[part], origins[part], dims, keep_all)
            blocks.add_bricks("v", vectors[part], origins[part], dims, keep_all)
            o = origins[part]
            stacks += 1 + int(((o[1:, :2] != o[:-1, :2]).any(axis=1) | (o[1:, 2] != o[:-1, 2] + 8)).sum())
        blocks.add_bricks("d", values[:0], origins[:0], dims, keep_all)  # an empty batch: nothing
        if keep_all:  # in order: stacks joined along y, fewer blocks than stacks
            assert calls.count("d") == calls.count("v") < stacks < len(origins)
        for b, o in enumerate(origins):
            x, y, z = np.minimum(8, np.array(dims) - o)
            single.add_block("d", values[b][:x, :y, :z], o, keep_all)
            single.add_block("v", vectors[b][:x, :y, :z], o, keep_all)
        for name, components in (("d", 1), ("v", 3)):
            got, want = blocks.grids[name], single.grids[name]
            assert got.activeVoxelCount() == want.activeVoxelCount() > 0
            assert np.array_equal(tree_to_array(got, Grid.from_bounds((0, 0, 0), dims, voxel_size=1.0), components),
                                  tree_to_array(want, Grid.from_bounds((0, 0, 0), dims, voxel_size=1.0), components))


def test_inside_bricks_cover_the_inside():
    bricks = bricks_inside(DONUT, GRID)
    p = GRID.world_points().reshape(-1, 3).astype(np.float64)
    inside = ((np.hypot(np.hypot(p[:, 0], p[:, 1]) - 1.0, p[:, 2]) < 0.35)).reshape(GRID.dims)
    kept = np.zeros([-(-n // 8) for n in GRID.dims], bool)
    kept[tuple((bricks.origins // 8).T)] = True
    voxel_brick = kept.repeat(8, 0).repeat(8, 1).repeat(8, 2)[:100, :100, :34]
    assert voxel_brick[inside].all()
    centre_r = np.hypot(_centres(bricks)[:, 0], _centres(bricks)[:, 1])
    assert (np.abs(centre_r - 1.0) < 0.35 + 0.3).all()  # no brick far from the tube


def test_cutoff_bricks_hold_every_voxel_above():
    # a cloud-like field, smooth at the brick scale (the bound is first order)
    spec = NoiseSpec(fractal="fbm", octaves=3, frequency=1.0, seed=4)
    dense = bake_dense(spec, GRID).values
    for cutoff in (0.5, 0.7):
        bricks = bricks_above(spec, GRID, cutoff)
        kept = np.zeros([-(-n // 8) for n in GRID.dims], bool)
        kept[tuple((bricks.origins // 8).T)] = True
        voxel_brick = kept.repeat(8, 0).repeat(8, 1).repeat(8, 2)[:100, :100, :34]
        assert voxel_brick[dense >= cutoff].all()
        assert bricks.count < 0.75 * all_bricks(GRID).count


def test_mesh_errors(tmp_path):
    with pytest.raises(MeshError, match="no such mesh file"):
        read_mesh(tmp_path / "missing.obj")
    with pytest.raises(MeshError, match="unknown mesh format"):
        read_mesh(tmp_path / "mesh.fbx")
    broken = tmp_path / "broken.ply"
    broken.write_text("ply\nformat ascii 1.0\nelement vertex 3\nend_header\n1 2\n")
    with pytest.raises(MeshError, match="broken.ply"):
        read_mesh(broken)
    with pytest.raises(ParameterError, match="band"):
        bricks_near_surface(DONUT, GRID, 0.0)


def test_mesh_round_trip(tmp_path):
    import pyvista

    path = tmp_path / "donut.stl"
    faces = np.hstack([np.full((len(DONUT.triangles), 1), 3), DONUT.triangles]).ravel()
    pyvista.PolyData(DONUT.points, faces).save(str(path))
    mesh = read_mesh(path)
    assert len(mesh.triangles) == len(DONUT.triangles)
    assert np.allclose(mesh.bounds[0], DONUT.bounds[0], atol=1e-6)


@pytest.mark.parametrize("layout", ["slices", "atlas"])
@pytest.mark.parametrize("half", [False, True])
def test_exr_round_trip(tmp_path, dense, layout, half):
    path = write_exr(tmp_path / f"v.exr", dense, GRID, layout=layout, half=half)
    back, header = read_exr_volume(path)
    assert back.shape == dense.shape
    tol = 2e-3 if half else 0.0
    assert np.abs(back.astype(np.float32) - dense).max() <= tol
    assert header["voxbake:voxelSize"] == pytest.approx(GRID.voxel_size)
    assert np.allclose(header["voxbake:origin"], GRID.origin)
    assert list(header["voxbake:dims"]) == [100, 100, 34]
    # an independent reader: the OpenEXR library's exrheader
    exe = shutil.which("exrheader")
    assert exe
    text = subprocess.run([exe, str(path)], capture_output=True, text=True, check=True).stdout
    assert "voxbake:dims (type v3i): (100 100 34)" in text
    if layout == "slices":
        assert text.count("part ") == 34 and '"z0033"' in text
        assert re.search(r"dataWindow \(type box2i\): \(0 0\) - \(99 99\)", text)
    else:
        assert "voxbake:tiles (type v2i): (6 6)" in text  # ceil(sqrt(34)) columns
        assert re.search(r"dataWindow \(type box2i\): \(0 0\) - \(599 599\)", text)
    assert ("16-bit floating-point" if half else "32-bit floating-point") in text


def test_exr_orientation_and_colour(tmp_path):
    grid = Grid.from_bounds((0, 0, 0), (4, 3, 2), resolution=4)
    vol = np.zeros((4, 3, 2, 3), np.float32)
    vol[3, 2, 1] = (1.0, 0.5, 0.25)  # voxel x=3, y=2 (top), z=1
    path = write_exr(tmp_path / "c.exr", vol, grid)
    f = OpenEXR.File(str(path), separate_channels=True)
    part = [p for p in f.parts if p.header["voxbake:slice"] == 1][0]
    assert part.channels["R"].pixels[0, 3] == 1.0  # row 0 is the top (y = ny-1), column x
    assert part.channels["B"].pixels[0, 3] == 0.25


def test_sparse_job_writes_vdb_and_exr(tmp_path, dense):
    bricks = bricks_near_surface(torus(), GRID, 0.06)
    summary = run(make_job(SPEC, [tmp_path / "b.vdb", tmp_path / "b.exr"], grid=GRID, mask="band", mesh="torus",
                           band=0.06)).frames[0]
    paths = summary.paths
    assert summary.active_voxels == bricks.voxel_count
    g = vdb.read(str(paths[0]), "density")
    assert g.activeVoxelCount() == bricks.voxel_count
    assert g.transform.indexToWorld((0, 0, 0)) == pytest.approx(GRID.origin)
    back, _ = read_exr_volume(paths[1])
    assert np.array_equal(back, tree_to_array(g, GRID))
    streamed = run(make_job(SPEC, [tmp_path / "c.vdb"], grid=GRID, streamed=True, gradient=True)).frames[0]
    dense = bake_dense(SPEC, GRID, gradient=True)  # the gradient grid in every mode, same bits
    assert np.array_equal(tree_to_array(vdb.read(str(streamed.paths[0]), "gradient"), GRID, 3), dense.gradient)
    (tmp_path / "c.vdb").unlink()
    with pytest.raises(JobError, match="gradient"):
        make_job(SPEC, [tmp_path / "c.vdb"], shape="torus", gradient=True)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["b.exr", "b.vdb"]


def test_cli_sparse_and_errors(tmp_path, capsys):
    import pyvista

    mesh = tmp_path / "donut.ply"
    faces = np.hstack([np.full((len(DONUT.triangles), 1), 3), DONUT.triangles]).ravel()
    pyvista.PolyData(DONUT.points, faces).save(str(mesh))
    base = ["bake", "perlin", "--fractal", "fbm", "--octaves", "4", "--frequency", "3", "--seed", "2",
            "--bounds", "-1.5", "-1.5", "-0.5", "1.5", "1.5", "0.5", "--res", "100"]
    out = tmp_path / "band.vdb"
    assert main(base + ["--sparse", "band", "--mesh", str(mesh), "--band", "0.06", "-o", str(out), "-q"]) == 0
    expected = bricks_near_surface(DONUT, GRID, 0.06).voxel_count
    assert vdb.read(str(out), "density").activeVoxelCount() == expected
    capsys.readouterr()
    assert main(base + ["--sparse", "band", "--mesh", str(tmp_path / "none.obj"), "--band", "0.1",
                        "-o", str(tmp_path / "x.vdb")]) == 1
    assert "no such mesh file" in capsys.readouterr().err
    assert not (tmp_path / "x.vdb").exists()
    # without --band: 3 voxels
    assert main(base + ["--sparse", "band", "--mesh", str(mesh), "-o", str(tmp_path / "x.vdb"), "-q"]) == 0
    expected = bricks_near_surface(DONUT, GRID, 3 * GRID.voxel_size).voxel_count
    assert vdb.read(str(tmp_path / "x.vdb"), "density").activeVoxelCount() == expected
