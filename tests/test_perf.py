"""What speed depends on, never changing a value: per-device launch shapes
(voxbake.opencl.tuning, measured once, kept per device and driver), the finiteness check a
bound makes unnecessary, and frames baked on a core fewer beside their writes."""

import numpy as np
import pytest

from voxbake import Grid, NoiseSpec, TextureSpec
from voxbake.bake.dense import bake_block, proven_finite
from voxbake.bench import tune
from voxbake.errors import OutputError, ParameterError
from voxbake.opencl import tuning
from voxbake.job.model import make_job
from voxbake.job import run as job_run
from voxbake.opencl.runtime import get_runtime
from voxbake.openvdb_binding import vdb


@pytest.mark.parametrize("dims", [(5, 7, 33), (1, 1, 1), (64, 64, 64), (3, 48, 250), (4, 13, 171), (2, 3, 200)])
@pytest.mark.parametrize("group", tuning.CANDIDATES)
def test_row_launch_covers_the_block_in_whole_groups(dims, group):
    nx, ny, nz = dims
    for width in (8, 16):
        rows = -(-nz // width)
        (padded_z, padded_y, gx), (lz, ly, lx) = tuning.row_launch(nx, ny, nz, width, group)
        assert (gx, lx) == (nx, 1) and lz & (lz - 1) == 0 and ly & (ly - 1) == 0
        assert padded_z % lz == 0 and padded_y % ly == 0
        assert rows <= padded_z < rows + lz and ny <= padded_y < ny + ly
        if rows < group:  # short: in groups along y, or one group along z where y is thin
            g = 1 << (rows - 1).bit_length()
            along_y = 2 * rows * (-(-ny // group) * group) <= 3 * g * ny
            assert (lz, ly) == ((1, group) if along_y else (g, 1)) and padded_z == (rows if along_y else g)
            assert padded_z * padded_y <= 3 * rows * ny
        else:  # full groups, split between z and y only where that pads less
            assert lz * ly == group and ly <= ny
            assert padded_z * padded_y < 2 * rows * ny
    # one shape for every block whose rows fill its groups along z, whatever divides its size
    shapes = {tuning.row_launch(nx, ny, nz, 8, 16)[1] for nx, ny, nz in [(256, 256, 256), (128, 129, 128), (7, 3, 1000)]}
    assert shapes == {(16, 1, 1)}
    # short blocks share one shape, along y: 5 rows, 512 columns in 32 groups; 100 columns in 7
    # (12 pad), 10 in one (6 pad), where groups of 8 along z pad 3 rows of 8
    assert tuning.row_launch(512, 512, 40, 8, 16) == ((5, 512, 512), (1, 16, 1))
    assert tuning.row_launch(64, 100, 40, 8, 16) == ((5, 112, 64), (1, 16, 1))
    assert tuning.row_launch(64, 10, 40, 8, 16) == ((5, 16, 64), (1, 16, 1))
    assert tuning.row_launch(23, 8, 37, 8, 16) == ((5, 16, 23), (1, 16, 1))
    short = [(512, 8), (300, 100), (128, 17), (13, 16), (11, 19), (13, 60)]
    assert {tuning.row_launch(64, ny, nz, 8, 16)[1] for ny, nz in short} == {(1, 16, 1)}
    # a thin y takes one group along z: 17 columns would pad to 32 (1.9x the items of 8 rows
    # in a group of 8), 1 column to 16 (a group of 16 rows along z pads one row of 15)
    assert tuning.row_launch(512, 17, 64, 8, 16) == ((8, 17, 512), (8, 1, 1))
    assert tuning.row_launch(512, 17, 64, 8, 64) == ((8, 17, 512), (8, 1, 1))
    assert tuning.row_launch(1024, 1, 120, 8, 16) == ((16, 1, 1024), (16, 1, 1))
    assert tuning.row_launch(256, 65, 256, 8, 64) == ((32, 65, 256), (32, 1, 1))
    # 22 rows a column: 24 in groups of (8, 2), not 32 in (16, 1)
    assert tuning.row_launch(512, 512, 171, 8, 16) == ((24, 512, 512), (8, 2, 1))


def test_padding_items_along_y_store_nothing():
    """Row groups split between z and y pad y too (13 columns in groups of 2; a short block's
    130 columns in groups of 16): the padding rows store nothing, and every voxel is the voxel
    kernel's."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).parent))
    from kernel_twins import voxel_kernel

    grid = Grid.from_bounds((0.0, 0.0, 0.0), (0.4, 1.3, 17.1), voxel_size=0.1)  # 4 x 13 x 171
    assert tuning.row_launch(*grid.dims, 8, 16)[1] == (8, 2, 1)
    spec = NoiseSpec(noise="value_linear", fractal="fbm", octaves=2, frequency=0.7, seed=3)
    assert bake_block(spec, grid, row_group=16).values.tobytes() == voxel_kernel(spec, grid).tobytes()
    # a short block (5 rows a column) in groups of 16 columns along y: 130 columns, 14 pad
    short = Grid.from_bounds((0.0, 0.0, 0.0), (0.3, 13.0, 3.3), voxel_size=0.1)  # 3 x 130 x 33
    assert tuning.row_launch(*short.dims, 8, 16) == ((5, 144, 3), (1, 16, 1))
    assert bake_block(spec, short, row_group=16).values.tobytes() == voxel_kernel(spec, short).tobytes()


def test_per_voxel_and_search_launches_take_one_group_shape():
    """The per-voxel grid kernels, the window and vector searches and solid synthesis launch in
    one group shape whatever their size (PoCL compiles a kernel once per shape), padded to
    whole groups."""
    dims = [(5, 7, 33), (1, 1, 1), (64, 64, 64), (3, 48, 250), (2, 3, 65)]
    assert {tuning.voxel_launch(*d)[1] for d in dims} == {(tuning.VOXEL_GROUP_Z, 1, 1)}
    for nx, ny, nz in dims:
        (gz, gy, gx), _ = tuning.voxel_launch(nx, ny, nz)
        assert (gy, gx) == (ny, nx) and gz % tuning.VOXEL_GROUP_Z == 0 and nz <= gz < nz + tuning.VOXEL_GROUP_Z
    assert tuning.padded_launch((37, 5), (4, 4)) == ((40, 8), (4, 4))
    assert tuning.padded_launch((64,), (16,)) == ((64,), (16,))


def test_point_launches_take_one_shape_in_rows():
    """Point kernels launch in groups of 64, in as few rows of at most 512 groups as hold them:
    one shape whatever the count, each dimension under 65,536 (PoCL compiled another variant
    past it), under a group a row of padding; and a point in a later row gets the same values
    as alone, in the lane kernels (noise, a texture's texels) and the one-point kernels (the
    gradient, fire's vector field)."""
    from voxbake.bake.points import POINTS_GROUP, evaluate_field, point_launch

    for items in (1, 63, 64, 32768, 32769, 100_000, 3_000_000):
        (gx, gy), local = point_launch(items)
        assert local == (POINTS_GROUP, 1) and gx % POINTS_GROUP == 0 and gx < 65536 and gy < 65536
        assert items <= gx * gy < items + gy * POINTS_GROUP
    assert point_launch(32769) == ((16448, 2), (64, 1))  # 513 groups: 257 and 256, not 1024
    pts = np.random.default_rng(8).uniform(-3, 3, (300_001, 3)).astype(np.float32)
    tail = pts[-4001:]
    assert point_launch(-(-len(pts) // 8))[0][1] == 2 and point_launch(len(pts))[0][1] == 10
    noise = NoiseSpec(noise="value_linear", fractal="fbm", octaves=2, seed=2)
    for spec, kw in [(noise, {}), (noise, {"gradient": True}), (TextureSpec.create("fire", time=0.2), {"vector": True})]:
        whole, alone = evaluate_field(pts, spec, **kw), evaluate_field(tail, spec, **kw)
        for name, values in alone.items():
            assert whole[name][-4001:].tobytes() == values.tobytes(), (spec.name, name)


def test_padding_voxels_of_the_vector_kernel_store_nothing():
    """Fire's vector field (one voxel per work-item) on a grid whose z (37) is not a whole
    group: its padding items, which would be voxels of the next column, store nothing, and
    every voxel is the point kernel's at its centre."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).parent))
    from kernel_twins import float_centres
    from voxbake.bake.points import evaluate_texture_vector

    grid = Grid.from_bounds((-0.5, -0.4, -1.0), (0.0, 0.2, 2.7), voxel_size=0.1)  # 5 x 6 x 37
    assert grid.dims == (5, 6, 37) and 37 % tuning.VOXEL_GROUP_Z
    spec = TextureSpec.create("fire", seed=5, time=0.3)
    baked = bake_block(spec, grid).channels["vel"]
    want = evaluate_texture_vector(float_centres(grid), spec).reshape(baked.shape)
    assert baked.tobytes() == want.tobytes()


def test_a_stored_choice_is_used_and_values_never_change(tmp_path, monkeypatch):
    monkeypatch.setenv("VOXBAKE_CACHE_DIR", str(tmp_path))
    rt = get_runtime()
    assert tuning.stored(rt) is None and tuning.row_group(rt) == tuning.DEFAULT_ROW_GROUP
    tuning.store(rt, {"row_group": 4})
    assert tuning.row_group(rt) == 4
    tuning.store(rt, {"row_group": 5})  # not a candidate: the default
    assert tuning.row_group(rt) == tuning.DEFAULT_ROW_GROUP
    spec = NoiseSpec(fractal="fbm", octaves=3, frequency=3.3)
    grid = Grid.from_bounds((0, 0, 0), (1, 1, 1), resolution=40)
    ref = bake_block(spec, grid, runtime=rt).values
    for g in (4, 64):
        assert np.array_equal(bake_block(spec, grid, runtime=rt, row_group=g).values, ref)


def test_the_read_knobs_are_the_records_or_the_trials(tmp_path, monkeypatch):
    """device_defines: nothing where the device was never tuned (the kernels' rules), the
    record's bools as -D options for programs of the width it measured (anything else in it
    ignored), a trial's knobs over them, None in a trial for the rule."""
    monkeypatch.setenv("VOXBAKE_CACHE_DIR", str(tmp_path))
    rt = get_runtime()
    assert tuning.device_defines(rt) == {}
    tuning.store(rt, {"row_width": 16, "share_cells": False, "classic_pairs": 1})  # 1: not a bool
    assert tuning.device_defines(rt) == tuning.device_defines(rt, width=16) == {"VB_TUNE_SHARE_CELLS": "0"}
    assert tuning.device_defines(rt, width=8) == {}  # a 16-lane device's 8-lane programs: not measured
    with tuning.trial(share_cells=True, classic_pairs=False):
        assert tuning.device_defines(rt) == {"VB_TUNE_CLASSIC_PAIRS": "0", "VB_TUNE_SHARE_CELLS": "1"}
        # the pair reads are Perlin 1985's alone: other programs are not built again for them
        assert tuning.device_defines(rt, "vb_perlin_classic") == tuning.device_defines(rt)
        assert tuning.device_defines(rt, "vb_perlin_improved") == {"VB_TUNE_SHARE_CELLS": "1"}
        with tuning.trial(share_cells=None):  # the rule, the record set aside
            assert tuning.device_defines(rt) == {"VB_TUNE_CLASSIC_PAIRS": "0"}
    assert tuning.device_defines(rt) == {"VB_TUNE_SHARE_CELLS": "0"}
    for bad in ({"shared": True}, {"share_cells": 1}):
        with pytest.raises(ValueError, match="knobs must be bools"):
            with tuning.trial(**bad):
                pass


def test_the_read_knobs_change_no_value(tmp_path, monkeypatch):
    """Each read knob set against its rule (the shared-cell reads: without them rows bake, not
    runs; Perlin 1985's pair reads, where this device can build them) is another program and
    gives every bake the same bits: Perlin's fBm (octaves of cells wider and narrower than a
    voxel) and Perlin 1985's. (Textures' programs take the knobs through the same
    FieldPrograms.program.)"""
    from voxbake.bench import read_rules
    from voxbake.opencl.kernels import field_kernels

    monkeypatch.setenv("VOXBAKE_CACHE_DIR", str(tmp_path))
    rt = get_runtime()
    rules = read_rules(rt)
    assert all(isinstance(v, bool) for v in rules.values())
    grid = Grid.from_bounds((0, 0, 0), (0.5, 0.225, 1.0), voxel_size=0.025)  # 20 x 9 x 40
    cases = [NoiseSpec(fractal="fbm", octaves=5, frequency=7.3),
             NoiseSpec(noise="perlin_classic", fractal="fbm", octaves=5, frequency=7.3)]
    for spec, knob in zip(cases, ("share_cells", "classic_pairs")):
        if knob == "classic_pairs" and not rules["pairs_possible"]:
            continue
        baked, keys = {}, set()
        for setting in (None, not rules[knob]):
            with tuning.trial(**{knob: setting}):
                baked[setting] = bake_block(spec, grid, runtime=rt).channels
                keys.add(field_kernels(spec, rt).program.program("vb_bake_dense_rows").key)
                if knob == "share_cells" and setting is False:
                    assert not field_kernels(spec, rt).program.has_kernel("vb_bake_dense_runs")
        assert len(keys) == 2  # the knob reached the build
        if knob == "share_cells":  # the probe reports the rule the build took: runs only with shared reads
            with tuning.trial(share_cells=None):
                assert field_kernels(spec, rt).program.has_kernel("vb_bake_dense_runs") == rules["share_cells"]
        for name, values in baked[None].items():
            assert values.tobytes() == baked[not rules[knob]][name].tobytes(), (spec.name, knob, name)


def test_tune_measures_every_candidate_and_keeps_the_choice(tmp_path, monkeypatch):
    monkeypatch.setenv("VOXBAKE_CACHE_DIR", str(tmp_path))
    rt = get_runtime()
    record = tune(rt, size=32, rounds=1)
    assert set(record["rates"]) == {str(g) for g in tuning.CANDIDATES}
    nx, ny, nz = record["grid"]
    for g in tuning.CANDIDATES:  # each candidate measured at its own group size
        assert tuning.row_launch(nx, ny, nz, record["row_width"], g)[1] == (g, 1, 1)
    assert all(r > 0 for r in record["rates"].values())
    assert record["row_group"] in tuning.CANDIDATES and record["row_width"] == tuning.row_width(rt)
    best = max(record["rates"].values())
    assert record["rates"][str(record["row_group"])] >= 0.97 * best
    assert tuning.row_group(rt) == record["row_group"]
    rules = record["rules"]
    for knob in tuning.KNOBS:  # each read timed both ways; a choice kept only where not the rule
        if knob == "classic_pairs" and not rules["pairs_possible"]:
            assert record["knob_rates"][knob] == {} and knob not in record
            continue
        rates = record["knob_rates"][knob]
        assert rates and all(r["false"] > 0 and r["true"] > 0 for r in rates.values())
        faster = np.exp(np.mean([np.log(r["true"] / r["false"]) for r in rates.values()])) > 1
        assert record.get(knob, rules[knob]) == faster and record.get(knob) != rules[knob]
    assert tuning.device_defines(rt, width=record["row_width"]) == \
        {tuning.KNOBS[k]: "1" if record[k] else "0" for k in tuning.KNOBS if k in record}
    assert list(tmp_path.glob("tuning-*.json"))  # kept beside the program cache
    monkeypatch.setenv("VOXBAKE_CACHE_DIR", str(tmp_path / "elsewhere"))
    assert tuning.row_group(rt) == tuning.DEFAULT_ROW_GROUP  # another cache knows nothing


def test_tune_refuses_bad_arguments_and_a_record_it_cannot_keep(tmp_path, monkeypatch):
    """tune's size and rounds are refused by name before any measurement (rounds = 0 failed as
    min() of nothing); a folder where the record goes is refused before it too, and a record
    that cannot be written says which record the bakes keep."""
    monkeypatch.setenv("VOXBAKE_CACHE_DIR", str(tmp_path))
    rt = get_runtime()
    for kwargs in ({"size": -5}, {"size": 0}, {"size": 10 ** 9}, {"size": 32.0}, {"rounds": 0}, {"rounds": 2.5},
                   {"rounds": True}):
        with pytest.raises(ParameterError, match=next(iter(kwargs))):
            tune(rt, **kwargs)
    tuning._path(rt).mkdir()
    with pytest.raises(OutputError, match="a folder is there"):
        tune(rt, size=32, rounds=1)
    tuning._path(rt).rmdir()
    tuning.store(rt, {"row_group": 64})
    monkeypatch.setattr(tuning.os, "replace", lambda *a: (_ for _ in ()).throw(OSError(28, "No space left on device")))
    with pytest.raises(OutputError, match="bakes use the record there was"):
        tuning.store(rt, {"row_group": 4})
    assert tuning.row_group(rt) == 64 and [p.name for p in tmp_path.iterdir()] == [tuning._path(rt).name]


def test_the_finiteness_pass_in_chunks_finds_every_non_finite():
    """all_finite splits large arrays into chunks for a thread per core: a NaN or inf in any
    chunk, the last partial one included, fails it; check_finite then names the voxel."""
    from voxbake.bake.dense import _FINITE_CHUNK, all_finite, check_finite
    values = np.zeros((_FINITE_CHUNK + 11, 3), np.float32)  # 3 chunks and a few floats
    assert all_finite(values)
    edges = (_FINITE_CHUNK - 1, _FINITE_CHUNK, 2 * _FINITE_CHUNK - 1)  # each side of a chunk's end
    cases = ((0, np.nan), *((e, np.inf) for e in edges), (_FINITE_CHUNK + 7, np.nan), (values.size - 1, -np.inf))
    for at, bad in cases:
        values.reshape(-1)[at] = bad
        assert not all_finite(values)
        values.reshape(-1)[at] = 0.0
    grid = np.zeros((128, 128, 130), np.float32)
    grid[100, 2, 129] = np.nan
    with pytest.raises(ParameterError, match=r"at 1 voxels, the first at index \(100, 2, 129\)"):
        check_finite(grid, "bake")


def test_the_finiteness_pass_after_the_pool_stops(monkeypatch):
    """Late in the interpreter's shutdown the pool takes no new work: the pass runs on one
    thread and still finds a NaN."""
    import voxbake.bake.dense as dense

    class Stopped:
        def map(self, *args):
            raise RuntimeError("cannot schedule new futures after interpreter shutdown")

    monkeypatch.setattr(dense, "_finite_pool", Stopped())
    values = np.zeros(3 * dense._FINITE_CHUNK, np.float32)
    assert dense.all_finite(values)
    values[-1] = np.nan
    assert not dense.all_finite(values)


def test_the_finiteness_pass_runs_in_a_forked_child():
    """A child forked after the pass made its threads has none of them: it makes its own pool
    (a pool inherited as it stands would wait forever)."""
    import multiprocessing
    from voxbake.bake.dense import _FINITE_CHUNK, all_finite
    values = np.zeros(3 * _FINITE_CHUNK, np.float32)
    assert all_finite(values)
    child = multiprocessing.get_context("fork").Process(target=all_finite, args=(values,))
    child.start()
    child.join(60)
    hung = child.is_alive()
    if hung:
        child.kill()
    assert not hung and child.exitcode == 0


def test_only_bounded_noises_and_colours_skip_the_finiteness_pass():
    assert proven_finite(NoiseSpec(fractal="fbm", octaves=8), "density")
    assert proven_finite(NoiseSpec(noise="value_cubic", fractal="turbulence"), "density")
    assert proven_finite(NoiseSpec(fractal="fbm", octaves=8), "gradient")  # gradient_bound 68
    steep = NoiseSpec(fractal="fbm", octaves=32, lacunarity=16.0, beta=1.0)  # slopes up to 16^31 lattice units
    assert steep.output_bound() < 1e30 < steep.gradient_bound()
    assert proven_finite(steep, "density") and not proven_finite(steep, "gradient")
    for amplitude in (1e-20, 0.0):  # the sum overflows before the amplitude scales it: still checked
        faint = NoiseSpec(fractal="fbm", octaves=32, lacunarity=16.0, beta=1.0, frequency=100.0, amplitude=amplitude)
        assert not proven_finite(faint, "gradient")
        with pytest.raises(ParameterError, match="the gradient came out non-finite"):
            bake_block(faint, Grid.from_bounds((0, 0, 0), (1, 1, 1), resolution=16), gradient=True)
    assert not proven_finite(NoiseSpec(fractal="fbm", warp_amplitude=0.5), "density")  # float points
    assert not proven_finite(NoiseSpec(fractal="ridged_multifractal"), "density")  # no bound
    assert not proven_finite(TextureSpec.create("marble"), "density")
    assert not proven_finite(NoiseSpec(fractal="fbm", octaves=8), "density", lattice=False)  # points
    for name in ("marble", "fire", "bumpy"):  # vb_colormap clamps; a NaN coordinate takes the last colour
        spec = TextureSpec.create(name)
        assert proven_finite(spec, "Cd") and not proven_finite(spec, "pattern")
        assert not any(proven_finite(spec, c) for c in ("temperature", "flame", spec.texture.vector) if c)


def need_sub_device(rt):
    if rt.leaving_cores(1) is None:
        pytest.skip("the device is not a CPU of several compute units that partitions by counts")


def test_a_bake_leaving_a_core_runs_on_the_others_and_matches():
    rt = get_runtime()
    need_sub_device(rt)
    sub = rt.leaving_cores(1)
    assert sub.compute_units == rt.compute_units - 1 and rt.leaving_cores(1) is sub
    assert sub.context is not rt.context and sub in rt.runtimes()
    assert rt.leaving_cores(rt.compute_units) is None  # no unit left to bake on
    spec, grid = NoiseSpec(fractal="fbm", octaves=5, frequency=3.3), Grid.from_bounds((0, 0, 0), (1, 1, 1), resolution=24)
    full, fewer = bake_block(spec, grid, runtime=rt), bake_block(spec, grid, runtime=sub)
    assert np.array_equal(full.values, fewer.values) and np.ptp(full.values) > 0.5


def test_a_signal_waits_for_the_kernels_of_the_sub_device_too(monkeypatch):
    """finish_queues (on Ctrl-C) waits for every queue a kernel may write host memory through."""
    from voxbake.opencl.runtime import finish_queues

    rt = get_runtime()
    need_sub_device(rt)
    finished = []

    class Queue:
        def finish(self):
            finished.append(self)

    queues = {r: Queue() for r in rt.runtimes()}
    for r, q in queues.items():
        monkeypatch.setattr(r, "queue", q)
    finish_queues()
    assert queues[rt.leaving_cores(1)] in finished and queues[rt] in finished


@pytest.mark.parametrize("work, write, cores, beside", [
    (0.4, 0.6, 2, True),    # on one core 0.4 s, within the 0.6 s write
    (0.8, 0.6, 2, False),   # on one core the bake would set the pace
    (0.8, 0.6, 3, True),    # on two of three cores 0.4 s
    (0.4, None, 2, False),  # no write has ended yet
    (0.1, 0.6, 1, False),   # no core to leave
])
def test_a_frame_bakes_beside_a_write_on_a_core_fewer_only_within_the_write(work, write, cores, beside):
    assert job_run.bake_beside_write(work, write, cores) is beside


def test_frames_baked_beside_writes_equal_frames_baked_on_every_core(tmp_path, monkeypatch):
    rt = get_runtime()
    need_sub_device(rt)
    spec = TextureSpec.create("fire")  # an animated texture: density, Cd and the rest per frame
    files = {}
    for label, beside in (("all", False), ("fewer", True)):
        monkeypatch.setattr(job_run, "bake_beside_write", lambda *args, beside=beside: beside)
        result = job_run.run(make_job(spec, [tmp_path / f"{label}_####.vdb"], resolution=20, frames="1-4"))
        units = [f.compute_units for f in result.frames]
        # the first two frames bake before any write has ended; then the rule decides
        assert units == [rt.compute_units] * 2 + [rt.compute_units - (1 if beside else 0)] * 2
        files[label] = [tmp_path / f"{label}_{f:04d}.vdb" for f in range(1, 5)]
    for a, b in zip(files["all"], files["fewer"]):
        grids_a, grids_b = vdb.readAll(str(a))[0], vdb.readAll(str(b))[0]
        assert [g.name for g in grids_a] == [g.name for g in grids_b] and len(grids_a) > 1
        for ga, gb in zip(grids_a, grids_b):
            shape = (20, 20, 20) + ((3,) if ga.valueTypeName.startswith("vec3") else ())
            va, vb = np.zeros(shape, np.float32), np.zeros(shape, np.float32)
            ga.copyToArray(va)
            gb.copyToArray(vb)
            assert va.any() and np.array_equal(va, vb), (a.name, ga.name)


FLAG_ROUTES = [  # texture, its noise, sparse, the parameter made inf (None: every one NaN), the channel named
    ("wood", "perlin", False, None, "bake"),            # runs of rows (vb_bake_texture_runs)
    ("wood", "value_linear", False, None, "bake"),      # rows
    ("wood", "perlin", True, None, "bake"),             # brick runs
    ("wood", "value_linear", True, None, "bake"),       # brick rows
    ("bumpy", "perlin", False, "bump", "N"),            # runs of value-and-gradient rows: the normals alone
    ("bumpy", "value_linear", False, "bump", "N"),      # value-and-gradient rows: the normals alone
    ("water", "perlin", False, None, "pattern"),        # columns (its density clamps the NaN away)
    ("water", "perlin", True, None, "pattern"),         # brick value-and-gradient rows
    ("stucco", "perlin", True, None, "pattern"),        # brick runs of value-and-gradient rows
]


@pytest.mark.parametrize("name, noise, sparse, inf_param, channel", FLAG_ROUTES)
def test_the_texture_kernels_flag_a_value_that_is_not_finite(name, noise, sparse, inf_param, channel):
    """Texture bakes skip the host's pass over their texels where the row kernels' nonfinite flag
    stays 0. No parameter in range gives a texture a NaN, so the test writes NaN into the
    uploaded parameters (the texture's and its noise term's amplitude), or inf into one of them
    (bumpy's bump: its normals alone turn NaN), on each route a texture's grid bakes take; the
    bake must still be refused, naming the channel (the host then finds the voxel)."""
    import pyopencl as cl

    from voxbake.bake.bricks import all_bricks
    from voxbake.bake.sparse import bake_bricks
    from voxbake.fields.noise import NOISE_PARAMS_DTYPE
    from voxbake.opencl import kernels

    spec = TextureSpec.create(name, noise=noise)
    grid, rt = Grid.from_bounds((-1, -1, -1), (1, 1, 1), resolution=20), get_runtime()
    bake = (lambda: bake_bricks(spec, all_bricks(grid), quiet=True)) if sparse else (lambda: bake_block(spec, grid))
    bake()  # finite: no error
    k = kernels.field_kernels(spec, rt, row_width=8 if sparse else None)
    good_tex, good_term = spec.texture_params(), np.empty(1, NOISE_PARAMS_DTYPE)
    cl.enqueue_copy(rt.queue, good_term, k.term_params).wait()
    bad_tex, bad_term = np.full_like(good_tex, np.nan), good_term.copy()
    bad_term["amplitude"] = np.nan
    if inf_param is not None:  # its index in texture_params: the parameters before it, vec3 as 3
        at = sum(3 if q.kind == "vec3" else 1 for q in spec.texture.params[:[q.name for q in spec.texture.params]
                                                                           .index(inf_param)])
        bad_tex, bad_term = good_tex.copy(), good_term
        bad_tex[at] = np.inf
    try:
        cl.enqueue_copy(rt.queue, k.tex, bad_tex).wait()
        cl.enqueue_copy(rt.queue, k.term_params, bad_term).wait()
        with pytest.raises(ParameterError, match=f"the {channel} came out non-finite"):
            bake()
    finally:
        cl.enqueue_copy(rt.queue, k.tex, good_tex).wait()
        cl.enqueue_copy(rt.queue, k.term_params, good_term).wait()
    bake()
