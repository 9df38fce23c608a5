"""The job model (issue: one job, one path): every domain mode of every field equals the dense
bake voxel for voxel, frames, the TOML round trip, the device reaching every stage, defaults,
the layout's floors and bad input."""

import ast
import json
import re
from pathlib import Path

import numpy as np
import pytest

from voxbake import Grid, NoiseSpec, TextureSpec
from voxbake.bake.bricks import all_bricks
from voxbake.bake.sparse import bricks_above_exact
from voxbake.bake.dense import bake_block
from voxbake.bake.sparse import bake_bricks, bake_streamed
from voxbake.cli.main import main
from voxbake.errors import ParameterError
from voxbake.files.exr import read_exr_volume
from voxbake.files.verify import check_exr_file
from voxbake.fields.textures import TEXTURES
from voxbake.job.model import JobError, job_from_dict, make_job
from voxbake.job.presets import job_toml, load_job
from voxbake.job.run import bake_arrays, run
from voxbake.openvdb_binding import vdb

REPO = Path(__file__).resolve().parents[1]
GRID = Grid.from_bounds((-1.3, -1.3, -0.45), (1.3, 1.3, 0.45), resolution=28)  # 28 x 28 x 10: edge bricks


def dense_of(tree, grid, components=1, background=0.0):
    out = np.full(grid.dims + ((3,) if components == 3 else ()), background, np.float32)
    tree.copyToArray(out, ijk=(0, 0, 0))
    return out


def active_mask(tree, grid):
    """Which voxels of `grid` are active in `tree` (a FloatGrid)."""
    mask = np.zeros(grid.dims, bool)
    for leaf_value in tree.citerOnValues():
        if leaf_value["active"]:
            (i0, j0, k0), (i1, j1, k1) = leaf_value["min"], leaf_value["max"]
            mask[max(i0, 0):i1 + 1, max(j0, 0):j1 + 1, max(k0, 0):k1 + 1] = True
    return mask


def assert_trees_equal_dense(trees, dense, grid, mask=None):
    """Every active voxel of every channel equals the dense bake; nothing active outside `mask`."""
    for name, values in dense.channels.items():
        comps = 3 if values.ndim == 4 else 1
        got = dense_of(trees.grids[name], grid, comps)
        active = active_mask(trees.grids[name], grid) if comps == 1 else active_mask(trees.grids["density"], grid)
        assert active.any(), name
        if mask is not None:
            assert not (active & ~mask).any(), name
        sel = active if comps == 1 else active
        assert np.array_equal(got[sel], values[sel]), name


@pytest.mark.parametrize("name", sorted(TEXTURES))
def test_texture_in_every_domain_mode_equals_dense(name):
    spec = TextureSpec.create(name)
    dense = bake_block(spec, GRID)
    streamed = bake_streamed(spec, GRID, slab_voxels=28 * 10 * 5)  # 5-voxel slabs: several, one partial
    assert_trees_equal_dense(streamed.trees, dense, GRID)
    assert streamed.active_voxels == GRID.voxel_count and streamed.kernel_seconds > 0
    bricks = bake_bricks(spec, all_bricks(GRID), batch_bricks=5)
    assert_trees_equal_dense(bricks.trees, dense, GRID)
    cutoff = float(np.quantile(dense.values, 0.9))
    above = bricks_above_exact(spec, GRID, cutoff)
    chosen = {tuple(o) for o in above.origins}
    for o in all_bricks(GRID).origins:  # no brick holding a voxel above the cutoff is missed
        block = dense.values[o[0]:o[0] + 8, o[1]:o[1] + 8, o[2]:o[2] + 8]
        assert (block.max() >= cutoff) == (tuple(o) in chosen)
    assert_trees_equal_dense(bake_bricks(spec, above).trees, dense, GRID)


@pytest.mark.parametrize("name, channels", [
    ("fire", ("density", "temperature", "flame")),  # no colour, no vector field (its own kernel)
    ("water", ("density", "N")),                     # the column route, no colour
    ("stucco", ("density", "Cd")),                   # value rows instead of value-and-gradient rows
    ("planet", ("density", "pattern")),              # the term in lanes, no colour
])
def test_some_channels_in_every_domain_mode_equal_the_whole_bake(name, channels):
    spec = TextureSpec.create(name)
    whole = bake_block(spec, GRID)
    part = bake_block(spec, GRID, channels=channels[::-1])  # the field's order, whatever the asking's
    assert list(part.channels) == list(channels)
    for c in channels:
        assert np.array_equal(part.channels[c], whole.channels[c]), c
    streamed = bake_streamed(spec, GRID, slab_voxels=28 * 10 * 5, channels=channels)
    bricks = bake_bricks(spec, all_bricks(GRID), batch_bricks=5, channels=channels)
    for trees in (streamed.trees, bricks.trees):
        assert sorted(trees.grids) == sorted(channels)
        assert_trees_equal_dense(trees, part, GRID)


@pytest.mark.parametrize("channels, message", [
    (("Cd",), 'channels = ["Cd"]: density must be among them'),
    (("density", "N"), "wood has no channel 'N'; its channels: density, Cd, pattern"),
    (("density", "Cd", "Cd"), "'Cd' is listed twice"),
    ((), "channels = []: density must be among them (the field's own grid)"),
    (("density", " "), 'channels = ["density", " "]: an empty name'),
    ("density", "must be a list of channel names"),
    (5, "must be a list of channel names"),
])
def test_bad_channels_are_refused(channels, message):
    with pytest.raises(ParameterError, match=re.escape(message)):
        bake_block(TextureSpec.create("wood"), GRID, channels=channels)
    with pytest.raises(JobError, match=re.escape(message)):
        make_job(TextureSpec.create("wood"), resolution=8, channels=channels)


def test_channels_are_kept_in_the_field_order_and_all_undoes_a_preset(tmp_path):
    wood = TextureSpec.create("wood")
    a, b = (make_job(wood, resolution=8, channels=c) for c in (("Cd", "density"), ("density", "Cd")))
    assert a == b and a.outputs.channels == ("density", "Cd")
    preset = tmp_path / "w.toml"
    preset.write_text(job_toml(make_job(wood, [tmp_path / "w.vdb"], resolution=8, channels=("density",))))
    from voxbake.cli.bake import job_from_args
    from voxbake.cli.main import build_parser

    for typed, want in (([], ("density",)), (["--channels", "all"], None), (["--channels", "pattern,density"],
                                                                           ("density", "pattern"))):
        args = build_parser().parse_args(["bake", str(preset), *typed])
        args.usage_error = pytest.fail
        assert job_from_args(args).outputs.channels == want


def test_a_job_writes_the_channels_it_names_to_every_output(tmp_path, capsys):
    channels = ["density", "temperature", "flame"]  # what Blender's Principled Volume reads of fire
    job = make_job(TextureSpec.create("fire"), [tmp_path / "f_####.vdb", tmp_path / "f_####.exr",
                                               tmp_path / "f.usda"], resolution=16, frames="1-2", channels=channels)
    assert job.outputs.channels == tuple(channels) and job_toml(job).count("channels = ") == 1
    assert load_job_text(job_toml(job), tmp_path) == job
    result = run(job)
    whole = bake_block(job.field_at(result.frames[1].time), result.frames[1].grid)
    grids = {g.name: g for g in vdb.readAll(str(tmp_path / "f_0002.vdb"))[0]}
    assert sorted(grids) == sorted(channels)
    for c in channels:
        assert np.array_equal(dense_of(grids[c], result.frames[1].grid), whole.channels[c]), c
    exr = check_exr_file(tmp_path / "f_0002.exr")
    assert all(sorted(part.channels) == sorted(channels) for part in exr.parts)
    assert read_exr_volume(tmp_path / "f_0002.exr")[0].shape == result.frames[1].grid.dims + (3,)
    from pxr import Usd, UsdVol

    stage = Usd.Stage.Open(str(tmp_path / "f.usda"))  # held: its prims die with it
    volume = UsdVol.Volume(stage.GetPrimAtPath("/World/fire"))
    assert set(volume.GetFieldPaths()) == set(channels)
    # the command line says the same, and a noise refuses the option (--gradient is its own)
    assert main(["bake", "fire", "--res", "16", "--frames", "1-2", "-o", str(tmp_path / "c_####.vdb"),
                 "--channels", " density, temperature,flame", "--save-job", str(tmp_path / "c.toml"), "-q"]) == 0
    assert load_job(tmp_path / "c.toml").outputs.channels == tuple(channels)
    assert main(["bake", "perlin", "--res", "8", "-o", str(tmp_path / "n.vdb"), "--channels", "density"]) == 1
    assert "channels picks a texture's grids; a noise writes its density" in capsys.readouterr().err


@pytest.mark.parametrize("noise", ["perlin", "perlin_classic", "value_linear", "value_cubic"])
@pytest.mark.parametrize("period", [None, (3, 5, 2)])
def test_noise_bricks_and_slabs_bit_for_bit(noise, period):
    spec = NoiseSpec(noise=noise, fractal="fbm", octaves=3, frequency=2.5, seed=7, period=period)
    dense = bake_block(spec, GRID, gradient=True)
    for baked in (bake_streamed(spec, GRID, gradient=True, slab_voxels=28 * 10 * 3),
                  bake_bricks(spec, all_bricks(GRID), gradient=True, batch_bricks=7)):
        assert_trees_equal_dense(baked.trees, dense, GRID)
    plain = bake_block(spec, GRID)  # the row kernels, and the brick rows
    assert np.array_equal(dense_of(bake_bricks(spec, all_bricks(GRID)).tree, GRID), plain.values)


@pytest.mark.parametrize("mode", ["band", "inside", "shape"])
def test_texture_jobs_with_a_mesh_equal_dense(tmp_path, mode):
    spec = TextureSpec.create("marble", veins=3.0, seed=4)
    kw = {"shape": "torus"} if mode == "shape" else {"mask": mode, "mesh": "torus"}
    job = make_job(spec, [tmp_path / "t.vdb"], bounds=((-1.5, -1.5, -0.5), (1.5, 1.5, 0.5)), resolution=40, **kw)
    result = run(job).frames[0]
    grid = result.grid
    dense = bake_block(spec, grid)
    grids = {g.name: g for g in vdb.readAll(str(result.paths[0]))[0]}
    density = grids["density"]
    active = active_mask(density, grid)
    assert active.sum() == density.activeVoxelCount() == result.active_voxels > 0
    assert np.array_equal(dense_of(density, grid)[active], dense.values[active])
    assert np.array_equal(dense_of(grids["Cd"], grid, 3)[active], dense.colour[active])
    p = grid.world_points().astype(np.float64)
    dist = np.hypot(np.hypot(p[..., 0], p[..., 1]) - 1.0, p[..., 2]) - 0.35  # the torus's distance
    if mode == "shape":  # trimmed to the inside; the level set's zero crossing is the torus
        assert not (active & (dist > grid.voxel_size)).any() and active[dist < -grid.voxel_size].all()
        surface = grids["surface"]
        assert surface.gridClass == vdb.GridClass.LEVEL_SET
        band = max(3 * grid.voxel_size, 0.1 + 2 * grid.voxel_size)  # the default band: past Blender's 0.1
        assert surface["band_world"] == pytest.approx(band)
        assert surface["band_voxels"] == pytest.approx(band / grid.voxel_size)
        phi = dense_of(surface, grid, background=band)
        near = np.abs(dist) < band / 2
        assert np.abs(phi[near] - dist[near]).max() < 0.5 * grid.voxel_size
    elif mode == "inside":
        assert active[dist < -grid.voxel_size].all()
    else:
        far = 3 * grid.voxel_size + np.sqrt(3) * 8 * grid.voxel_size  # the band plus a brick's diagonal
        assert active[np.abs(dist) < 2 * grid.voxel_size].all() and not active[np.abs(dist) > far].any()


def test_displaced_shape_moves_the_surface(tmp_path):
    spec = NoiseSpec(fractal="fbm", octaves=3, frequency=3.0, amplitude=0.05)
    job = make_job(spec, [tmp_path / "d.vdb"], shape="sphere", displace=True, resolution=48)
    result = run(job).frames[0]
    grid = result.grid
    surface = vdb.read(str(result.paths[0]), "surface")
    phi = dense_of(surface, grid, background=surface.background)
    p = grid.world_points().reshape(-1, 3)
    from voxbake.bake.points import evaluate_points
    f = evaluate_points(p, spec).reshape(grid.dims)
    r = np.linalg.norm(grid.world_points().astype(np.float64), axis=-1)
    # phi = phi0 - F: where the sphere's distance is near 0, phi is -F (the icosphere is within a voxel)
    shell = np.abs(r - 1.0) < 0.25 * grid.voxel_size
    assert np.abs(phi[shell] + f[shell]).max() < 0.6 * grid.voxel_size
    assert np.abs(f[shell]).max() > 0.02  # the displacement is real, not lost in the tolerance


def test_frame_range_writes_a_sequence_with_times(tmp_path):
    job = make_job(TextureSpec.create("fire"), [tmp_path / "fire_####.vdb", tmp_path / "fire_$F4.exr"],
                   resolution=16, frames="3-6x2", fps=12)
    result = run(job)
    assert [f.frame for f in result.frames] == [3, 5]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fire_0003.exr", "fire_0003.vdb", "fire_0005.exr",
                                                          "fire_0005.vdb"]
    for frame in (3, 5):
        meta = vdb.readMetadata(str(tmp_path / f"fire_{frame:04d}.vdb"))
        params = json.loads(meta["parameters"])
        assert params["frame"] == frame and params["time"] == pytest.approx((frame - 1) / 12)
        grid_meta = vdb.readGridMetadata(str(tmp_path / f"fire_{frame:04d}.vdb"), "density")
        assert grid_meta["time"] == pytest.approx((frame - 1) / 12)
    # frame 5 of the range equals a single bake at its time
    single = run(make_job(TextureSpec.create("fire"), [tmp_path / "one.vdb"], resolution=16, time=4 / 12))
    a = dense_of(vdb.read(str(tmp_path / "fire_0005.vdb"), "density"), single.frames[0].grid)
    b = dense_of(vdb.read(str(tmp_path / "one.vdb"), "density"), single.frames[0].grid)
    c = dense_of(vdb.read(str(tmp_path / "fire_0003.vdb"), "density"), single.frames[0].grid)
    assert np.array_equal(a, b) and not np.array_equal(a, c)


def test_dense_frames_reusing_arrays_equal_single_bakes(tmp_path):
    # frames alternate between two sets of arrays: frames 3 and 4 bake into those of 1 and 2
    spec = NoiseSpec(fractal="fbm", octaves=3, frequency=3.0)
    result = run(make_job(spec, [tmp_path / "n_####.vdb"], resolution=16, frames="1-4", gradient=True))
    grid = result.frames[0].grid
    for frame in result.frames:
        run(make_job(spec, [tmp_path / "one.vdb"], resolution=16, time=frame.time, gradient=True))
        for name, comps in (("density", 1), ("gradient", 3)):
            a = dense_of(vdb.read(str(tmp_path / f"n_{frame.frame:04d}.vdb"), name), grid, comps)
            b = dense_of(vdb.read(str(tmp_path / "one.vdb"), name), grid, comps)
            assert np.array_equal(a, b), (frame.frame, name)
        assert frame.write_seconds > 0 and frame.bake_seconds > 0
    first = dense_of(vdb.read(str(tmp_path / "n_0001.vdb"), "density"), grid)
    third = dense_of(vdb.read(str(tmp_path / "n_0003.vdb"), "density"), grid)
    assert not np.array_equal(first, third)  # the frames move


def test_bricks_copied_by_layers_equal_bricks_copied_one_by_one():
    """copy_bricks (a shaped bake's level set into its batches) against a copyToArray per
    brick: edge bricks past the grid, batches that split a layer, and scattered bricks (a
    layer whose box would be too large goes brick by brick)."""
    from voxbake.bake.bricks import bricks_inside, bricks_near_surface
    from voxbake.bake.shape import copy_bricks
    from voxbake.domain.mesh import level_set, load_mesh
    from voxbake.files.vdb import transform_for

    grid = Grid.from_bounds((-1.5, -1.5, -0.6), (1.5, 1.5, 0.6), resolution=45)  # 45 x 45 x 18: edge bricks
    mesh = load_mesh("torus")
    phi0 = level_set(mesh, transform_for(grid), 3.0)
    origins = np.unique(np.concatenate([bricks_near_surface(mesh, grid, 0.1).origins,
                                        bricks_inside(mesh, grid).origins]), axis=0).astype(np.int32)
    dims = np.array(grid.dims)

    class Counted:  # the tree, counting its copies
        copies = 0

        def copyToArray(self, array, ijk):
            Counted.copies += 1
            phi0.copyToArray(array, ijk=ijk)

    layer = origins[origins[:, 0] == origins[:, 0].min()]
    corners = layer[[np.argmin(layer[:, 1] + layer[:, 2]), np.argmax(layer[:, 1] + layer[:, 2])]]  # far apart
    for chosen, batch, by_layer in ((origins, 37, True), (corners, 2, False)):
        want = np.full((len(chosen), 8, 8, 8), 0.25, np.float32)
        for b, o in enumerate(chosen):
            ext = np.minimum(8, dims - o)
            block = np.zeros(tuple(ext), np.float32)
            phi0.copyToArray(block, ijk=tuple(int(v) for v in o))
            want[b, :ext[0], :ext[1], :ext[2]] = block
        got = np.full_like(want, 7.0)  # every voxel must be written
        Counted.copies = 0
        for first in range(0, len(chosen), batch):  # batches of 37 split layers
            copy_bricks(Counted(), chosen[first:first + batch], grid.dims, got[first:first + batch], 0.25)
        assert np.array_equal(got, want)
        # a layer's box at once, or (two far corners of a layer) brick by brick
        assert Counted.copies < len(chosen) if by_layer else Counted.copies == len(chosen) == 2
    full = np.full((len(origins), 8, 8, 8), 0.25, np.float32)
    copy_bricks(phi0, origins, grid.dims, full, 0.25)
    assert (full == 0.25).any() and (full < 0).any()  # edge voxels kept the fill; the inside is negative


def test_a_shaped_sequence_makes_its_level_set_once(tmp_path, monkeypatch):
    import voxbake.bake.shape as shape

    calls = []
    real = shape.level_set
    monkeypatch.setattr(shape, "level_set", lambda *a, **k: calls.append(a) or real(*a, **k))
    spec = NoiseSpec(fractal="fbm", octaves=3, frequency=2.0, amplitude=0.1)
    kw = dict(resolution=24, shape="torus", displace=True)
    result = run(make_job(spec, [tmp_path / "s_####.vdb"], frames="1-3", **kw))
    assert len(calls) == 1  # the mesh's level set, for every frame (the bricks' coarse ones apart)
    for frame in result.frames[1:]:
        one = run(make_job(spec, [tmp_path / "one.vdb"], time=frame.time, **kw)).frames[0]
        for name in ("density", "surface"):
            a = vdb.read(str(tmp_path / f"s_{frame.frame:04d}.vdb"), name)
            b = vdb.read(str(tmp_path / "one.vdb"), name)
            assert a.activeVoxelCount() == b.activeVoxelCount() > 0, name
            background = a.background
            assert np.array_equal(dense_of(a, one.grid, background=background),
                                  dense_of(b, one.grid, background=background)), (frame.frame, name)
    assert len(calls) == 3  # and once for each single bake


def test_noise_animates_by_phase_along_the_axis():
    spec = NoiseSpec(frequency=3.0)
    job = make_job(spec, resolution=16, frames="1-2", fps=10, axis="y", speed=0.5)
    second = bake_arrays(job, frame=2)["density"]
    moved = bake_block(spec.replace(phase=(0.0, 0.05, 0.0)), Grid.from_bounds((-1,) * 3, (1,) * 3, resolution=16))
    assert np.array_equal(second, moved.values)
    assert not np.array_equal(second, bake_arrays(job, frame=1)["density"])


def test_cli_job_toml_round_trip(tmp_path, capsys):
    args = ["bake", "wood", "--rings", "6", "--seed", "3", "--res", "16", "--sparse", "band", "--mesh", "torus",
            "--frames", "1-2", "--fps", "30", "-o", str(tmp_path / "w_$F2.vdb"), "-q"]
    assert main(args + ["--save-job", str(tmp_path / "w.toml")]) == 0
    capsys.readouterr()
    saved = load_job(tmp_path / "w.toml")
    from voxbake.cli.bake import job_from_args
    from voxbake.cli.main import build_parser

    parsed = build_parser().parse_args(args)
    parsed.usage_error = pytest.fail
    assert job_from_args(parsed) == saved
    assert load_job_text(job_toml(saved), tmp_path) == saved
    from voxbake.domain.mesh import load_mesh
    from voxbake.job.model import resolve_grid

    grid = resolve_grid(saved, load_mesh("torus"))

    def contents(name):  # grids' voxels and file metadata (the file's own UUID aside)
        grids, meta = vdb.readAll(str(tmp_path / name))
        g = {x.name: dense_of(x, grid, 3 if x.valueTypeName.startswith("vec3") else 1) for x in grids}
        return g, meta["parameters"]

    first = {p.name: contents(p.name) for p in tmp_path.glob("w_*.vdb")}
    assert sorted(first) == ["w_01.vdb", "w_02.vdb"]
    for p in tmp_path.glob("w_*.vdb"):
        p.unlink()
    assert main(["bake", str(tmp_path / "w.toml"), "-q"]) == 0
    for name, (grids, params) in first.items():  # the same voxels and metadata from the preset
        again, params_again = contents(name)
        assert params_again == params and again.keys() == grids.keys()
        assert all(np.array_equal(again[k], grids[k]) for k in grids)


def load_job_text(text, folder):
    path = folder / "again.toml"
    path.write_text(text)
    return load_job(path)


def test_python_api_builds_the_same_job():
    spec = NoiseSpec(fractal="fbm", octaves=4)
    a = make_job(spec, ["x.vdb"], bounds=((0, 0, 0), (1, 1, 1)), resolution=64, mask="above", cutoff=0.2)
    b = job_from_dict({"noise": {"fractal": "fbm", "octaves": 4}, "grid": {"bounds_min": [0, 0, 0],
                       "bounds_max": [1, 1, 1], "resolution": 64}, "sparse": {"mask": "above", "cutoff": 0.2},
                       "output": {"files": ["x.vdb"]}})
    assert a == b


class Recorder:
    def __init__(self, monkeypatch, runtime):
        import voxbake.opencl.kernels as kernels
        import voxbake.opencl.runtime as rt

        self.seen = []
        original = kernels.field_kernels

        def spy(spec, rt_, row_width=16):
            self.seen.append(rt_)
            return original(spec, rt_, row_width)

        for module in ("voxbake.opencl.kernels", "voxbake.bake.dense", "voxbake.bake.sparse", "voxbake.bake.points"):
            monkeypatch.setattr(f"{module}.field_kernels", spy)
        # no stage may fall back to choosing a device of its own
        monkeypatch.setattr(rt, "_choose", lambda spec: pytest.fail(f"a stage chose a device itself ({spec})"))


def test_the_jobs_device_reaches_every_stage(tmp_path, monkeypatch):
    from voxbake.opencl.runtime import Runtime, get_runtime
    from voxbake.scene.restpose import animate
    from voxbake.scene.terrain import fbm_terrain
    from voxbake.domain.mesh import torus

    default = get_runtime()
    mine = Runtime(default.platform, default.device, default.index)  # a device object of its own
    rec = Recorder(monkeypatch, mine)
    marble, fbm = TextureSpec.create("marble"), NoiseSpec(fractal="fbm", octaves=2, amplitude=0.05)
    for kw in ({}, {"streamed": True}, {"mask": "band", "mesh": "torus"}, {"mask": "inside", "mesh": "torus"},
               {"mask": "above", "cutoff": 0.5}, {"shape": "torus"}):
        for spec in (marble, fbm):
            run(make_job(spec, [tmp_path / "x.vdb"], resolution=16, **kw), runtime=mine)
    run(make_job(fbm, [tmp_path / "y.vdb"], shape="sphere", displace=True, resolution=16), runtime=mine)
    animate(torus(1.0, 0.35, 24), marble, tmp_path / "deform", frames=2, resolution=16, render=False, runtime=mine)
    fbm_terrain(fbm, 2.0, 9, runtime=mine)
    bake_arrays(make_job(fbm, resolution=16), runtime=mine)
    assert len(rec.seen) > 10 and all(r is mine for r in rec.seen)


def test_bench_subprocesses_take_the_device():
    from voxbake.bench import sparse_command

    cmd = sparse_command(64, "sparse", "/tmp", "1")
    assert "sparse_case_row(64, 'sparse', '/tmp', '1')" in cmd[-1]


@pytest.mark.parametrize("argv", [
    ["bake", "perlin", "--res", "8", "-o", "{}/a.vdb"], ["bake", "marble", "--sparse", "band", "--mesh", "torus",
                                                         "--res", "8", "-o", "{}/a.vdb"],
    ["deform", "torus", "--texture", "wood", "--frames", "2", "--no-render", "-o", "{}/d"],
    ["terrain", "--res", "9", "-o", "{}/t.obj"], ["analyze", "perlin", "--res", "16"],
    ["bench", "--sizes", "16", "--texture"], ["bench", "--sparse", "--sizes", "32"],
    ["uvbake", "torus", "--texture", "marble", "--size", "16", "-o", "{}/u.png"],
])
def test_every_command_refuses_an_unknown_device(tmp_path, capsys, argv):
    argv = [a.format(tmp_path) for a in argv]
    code = main(argv + ["--device", "nosuch"])
    err = capsys.readouterr().err
    assert code == 1 and err.count("\n") == 1 and "no OpenCL device matches 'nosuch'" in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("argv", [["inspect", "x.vdb"], ["list"], ["show", "perlin"], ["devices"]])
def test_commands_without_a_device_refuse_the_option(capsys, argv):
    assert main(argv + ["--device", "0"]) == 2
    assert "--device does not apply" in capsys.readouterr().err


def test_defaults_a_user_expects(tmp_path, capsys):
    from voxbake.job.model import resolve_grid
    from voxbake.domain.mesh import load_mesh

    job = make_job(NoiseSpec(), ["x.vdb"])
    grid = resolve_grid(job)
    assert grid.bounds_min == (-1, -1, -1) and grid.dims == (128, 128, 128)
    band_job = make_job(NoiseSpec(), ["x.vdb"], mask="band", mesh="torus", resolution=50)
    mesh = load_mesh("torus")
    g = resolve_grid(band_job, mesh)
    lo, hi = mesh.bounds
    assert np.allclose(g.voxel_size, (hi - lo).max() / 50)
    pad = 4 * g.voxel_size  # the band (3 voxels) and one voxel
    assert np.allclose(g.bounds_min, lo - pad)
    assert main(["bake", "clouds", "--sparse", "band", "--mesh", "sphere", "--res", "16", "-o",
                 str(tmp_path / "c.vdb"), "-q"]) == 0
    for command in ("bake", "deform", "terrain", "analyze", "bench", "inspect", "list", "show", "devices"):
        with pytest.raises(SystemExit):
            main([command, "--help"])
        out = capsys.readouterr().out
        if "examples:" in out:
            lines = out.split("examples:")[1].strip("\n").splitlines()
            assert lines and all(line.startswith("  voxbake ") for line in lines), command


@pytest.mark.parametrize("argv,message", [
    (["bake", "fire", "--frames", "1..4", "-o", "{}/f_####.vdb"], "is not a frame range"),
    (["bake", "fire", "--frames", "1-4", "-o", "{}/f.vdb"], "need a frame placeholder"),
    (["bake", "fire", "-o", "{}/f_####.vdb"], "a frame placeholder needs a frame range"),
    (["bake", "fire", "--frames", "4-1", "-o", "{}/f_####.vdb"], "comes before the first"),
    (["bake", "fire", "--frames", "1-999999999", "-o", "{}/f_####.vdb"], "999,999,999 frames; at most 100,000"),
    (["bake", "fire", "--shape", "torus", "--displace", "-o", "{}/f.vdb"], "only noises displace"),
    (["bake", "perlin", "--shape", "torus", "--streamed", "-o", "{}/f.vdb"], "cannot be streamed"),
    (["bake", "perlin", "--mesh", "torus", "-o", "{}/f.vdb"], "mesh applies to mask band or inside"),
    (["bake", "perlin", "--cutoff", "0.2", "-o", "{}/f.vdb"], "cutoff applies to mask above"),
    (["bake", "perlin", "--rings", "3", "-o", "{}/f.vdb"], "apply to textures only"),
    (["bake", "wood", "--fractal", "fbm", "-o", "{}/f.vdb"], "wood has no parameter 'fractal'"),
    (["bake", "wood", "--gradient", "-o", "{}/f.vdb"], "gradient is for noises"),
    (["bake", "nosuch", "-o", "{}/f.vdb"], "is not a texture"),
    # options that do not apply (a hostile-input probe found them ignored)
    (["bake", "water", "--frames", "1-2", "--time-speed", "3", "-o", "{}/w_##.vdb"], "water's time drives it"),
    (["bake", "fire", "--time", "1", "--time-axis", "x", "-o", "{}/f.vdb"], "fire's time drives it"),
    (["bake", "marble", "--sparse", "above", "--cutoff", "0.5", "--margin", "0.2", "-o", "{}/m.vdb"],
     "margin widens a noise's gradient bound"),
    (["bake", "perlin", "--exr-layout", "atlas", "-o", "{}/p.vdb"], "exr_layout applies to .exr outputs"),
    (["bake", "bozo", "--colormap", "", "-o", "{}/b.vdb"], "argument --colormap: '' is empty"),
])
def test_bad_jobs_are_refused_with_nothing_written(tmp_path, capsys, argv, message):
    code = main([a.format(tmp_path) for a in argv])
    err = capsys.readouterr().err
    assert code in (1, 2) and message in err and err.strip().count("\n") <= 1, err
    assert list(tmp_path.iterdir()) == []


FLOORS = {"errors": 1, "extras": 1, "checks": 1, "progress": 1, "version": 1, "openvdb_binding": 1, "fields": 2, "domain": 2, "opencl": 3,
          "files": 3, "bake": 4, "scene": 5, "job": 5, "analysis": 6, "bench": 6, "synth": 6, "cli": 7}


def test_no_module_imports_one_above_it():
    for path in (REPO / "voxbake").rglob("*.py"):
        rel = path.relative_to(REPO / "voxbake")
        room = rel.parts[0].removesuffix(".py")
        if room in ("__init__", "__main__", "kernels"):
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("voxbake."):
                target = node.module.split(".")[1]
                assert FLOORS[target] <= FLOORS[room] or target == room, f"{rel} imports {node.module}"
            if isinstance(node, ast.Import):
                assert all(a.name != "voxbake" for a in node.names), f"{rel} imports the package"


@pytest.mark.parametrize("argv,message", [
    (["bake", "perlin", "--res", "5000", "--streamed", "-o", "{}/s.vdb"], "a streamed bake of 125,000,000,000 voxels"),
    (["bake", "perlin", "--res", "40000", "--sparse", "band", "--mesh", "torus", "-o", "{}/s.vdb"], "the brick mask"),
    (["bake", "perlin", "--res", "5000", "-o", "{}/s.vdb"], "a dense bake of 125,000,000,000 voxels"),
    (["deform", "torus", "--texture", "wood", "--res", "6000", "--no-render", "-o", "{}/d"], "the rest-pose volume"),
])
def test_sizes_are_refused_up_front_with_the_figures(tmp_path, capsys, argv, message):
    assert main([a.format(tmp_path) for a in argv]) == 1
    err = capsys.readouterr().err
    assert message in err and "GiB" in err and err.count("\n") == 1
    assert list(tmp_path.iterdir()) == []


def test_grid_classes_follow_the_values(tmp_path):
    from voxbake.job.run import stage_fields

    classes = {}
    for fractal in ("fbm", "turbulence"):
        result = run(make_job(NoiseSpec(fractal=fractal, octaves=3), [tmp_path / f"{fractal}.vdb"], resolution=16))
        g = vdb.read(str(result.paths[0]), "density")
        classes[fractal] = g.gridClass
        assert (result.frames[0].min >= 0) == (fractal == "turbulence")
    # a signed fBm is no fog volume; turbulence (a sum of |n|) is one
    assert classes == {"fbm": vdb.GridClass.UNKNOWN, "turbulence": vdb.GridClass.FOG_VOLUME}
    job = make_job(TextureSpec.create("marble"), ["m.vdb"], shape="torus")
    assert sorted(stage_fields(job)) == sorted([("density", 1, "fog"), ("pattern", 1, "unknown"), ("Cd", 3, "unknown"),
                                        ("surface", 1, "level_set")])


@pytest.mark.parametrize("argv,message", [
    (["terrain", "--levels", "5", "-o", "{}/t.obj"], "--levels is for --generator diamond-square"),
    (["terrain", "--roughness", "0.5", "-o", "{}/t.obj"], "--roughness is for --generator diamond-square"),
    (["terrain", "--generator", "diamond-square", "--octaves", "4", "-o", "{}/t.obj"], "--octaves is for fbm"),
    (["terrain", "--generator", "diamond-square", "--fractal", "fbm", "-o", "{}/t.obj"], "--fractal is for fbm"),
    (["terrain", "--generator", "diamond-square", "--device", "0", "-o", "{}/t.obj"], "runs on the host"),
    (["analyze", "perlin", "--res", "16", "--level", "nan"], "--level nan"),
    (["analyze", "{}/none.vdb", "--octaves", "3"], "apply when a field is baked"),
    (["bench", "--sparse", "--sizes", "0"], "--sizes 0"),
])
def test_options_that_do_not_apply_are_refused(tmp_path, capsys, argv, message):
    assert main([a.format(tmp_path) for a in argv]) == 2
    err = capsys.readouterr().err
    assert message in err
    assert list(tmp_path.iterdir()) == []


def test_bands_need_control_points(tmp_path, capsys):
    preset = tmp_path / "p.toml"
    preset.write_text('[texture]\nname = "bozo"\ncolormap = "bozo"\nbands = 4\n[output]\nfiles = ["x.vdb"]\n')
    assert main(["bake", str(preset)]) == 1
    assert "bands goes with a colormap of control points" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.toml"]


@pytest.mark.parametrize("bands", ["false", "0.0", "[]", '""', "{}", "true", "8.0"])
def test_bands_that_are_not_a_count_are_refused(tmp_path, capsys, bands):
    """bands = false or 0.0 had baked a smooth ramp (read as "no bands")."""
    preset = tmp_path / "p.toml"
    preset.write_text(f'[texture]\nname = "bozo"\ncolormap = [[0, 0, 0, 0], [1, 1, 1, 1]]\nbands = {bands}\n'
                      f'[output]\nfiles = ["{tmp_path / "x.vdb"}"]\n')
    assert main(["bake", str(preset), "--res", "8"]) == 1
    err = capsys.readouterr().err
    assert "bands" in err and "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.toml"]


def test_a_typed_colormap_replaces_the_presets_ramp_and_its_bands(tmp_path, capsys):
    from voxbake.job.presets import load_job

    preset = tmp_path / "p.toml"
    preset.write_text('[texture]\nname = "bozo"\ncolormap = [[0, 0, 0, 0], [1, 1, 1, 1]]\nbands = 4\n')
    job = load_job(preset, {"texture": {"colormap": "fire"}})
    assert job.field.colormap.name == "fire" and job.field.colormap.bands == 0
    assert load_job(preset).field.colormap.bands == 4


def test_saved_jobs_find_their_mesh_files(tmp_path, monkeypatch, capsys):
    from voxbake.domain.mesh import torus
    from voxbake.files.meshes import save_polydata
    from voxbake.files.pictures import pyvista_offscreen

    donut = torus(1.0, 0.35, 24)
    pv = pyvista_offscreen()
    faces = np.hstack([np.full((len(donut.triangles), 1), 3), donut.triangles]).ravel()
    save_polydata(pv.PolyData(donut.points, faces), tmp_path / "donut.ply")
    monkeypatch.chdir(tmp_path)  # the mesh given relative to the working folder, the job saved elsewhere
    (tmp_path / "jobs").mkdir()
    assert main(["bake", "clouds", "--shape", "donut.ply", "--res", "16", "-o", "a.vdb", "--save-job",
                 "jobs/j.toml", "-q"]) == 0
    saved = load_job(tmp_path / "jobs" / "j.toml")
    assert Path(saved.domain.shape) == (tmp_path / "donut.ply").resolve()
    assert "../donut.ply" in (tmp_path / "jobs" / "j.toml").read_text()
