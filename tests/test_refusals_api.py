"""The Python API refuses what it would ignore or store wrong, with voxbake's own error naming
it (a probe found these accepted, or failing inside numpy or pyopencl): arrays to bake into that
the bake would not fill or cannot write, a work-group size the device cannot launch, and
values OpenVDB would store as they are (NaN and inf voxels, a NaN in the file's parameters)."""

import numpy as np
import pytest

from voxbake import NoiseSpec, TextureSpec
from voxbake.bake.dense import bake_block, bake_dense
from voxbake.domain.grid import Grid
from voxbake.errors import ParameterError
from voxbake.files.vdb import VolumeGrid, write_vdb

GRID = Grid.from_bounds((0, 0, 0), (1, 1, 1), resolution=8)


def test_arrays_a_bake_would_not_fill_or_cannot_write_are_refused():
    read_only = np.full(GRID.dims, 7.0, np.float32)
    read_only.flags.writeable = False
    gradient = np.full(GRID.dims + (3,), 7.0, np.float32)
    colour = np.full(GRID.dims + (3,), 7.0, np.float32)
    cases = [(lambda: bake_dense(NoiseSpec(), GRID, out=read_only), "read-only"),
             (lambda: bake_dense(NoiseSpec(), GRID, out_gradient=gradient), "out['gradient']: this bake makes no"),
             (lambda: bake_block(TextureSpec.create("wood"), GRID, out={"nope": read_only}), "out['nope']"),
             (lambda: bake_block(TextureSpec.create("wood"), GRID, channels=["density"], out={"Cd": colour}),
              "out['Cd']: this bake makes no such channel (it makes density)"),
             (lambda: bake_block(NoiseSpec(), GRID, out=np.zeros(0, np.float32)), "out must be a dict"),
             (lambda: bake_dense(NoiseSpec(), GRID, out=[[0.0]]), "got list")]
    for call, says in cases:
        with pytest.raises(ParameterError) as err:
            call()
        assert says in str(err.value)
    # nothing was written into the arrays refused
    assert (gradient == 7.0).all() and (colour == 7.0).all() and (read_only == 7.0).all()
    # the arrays a bake does make are filled, the same values as fresh ones
    out = {"density": np.empty(GRID.dims, np.float32), "gradient": np.empty(GRID.dims + (3,), np.float32)}
    baked = bake_block(NoiseSpec(), GRID, gradient=True, out=out)
    assert baked.channels["density"] is out["density"]
    assert out["gradient"].tobytes() == bake_dense(NoiseSpec(), GRID, gradient=True).gradient.tobytes()


@pytest.mark.parametrize("group", [0, -1, 0.5, True, 10**6])
def test_a_work_group_size_the_device_cannot_launch_is_refused(group):
    with pytest.raises(ParameterError, match="row_group"):
        bake_block(NoiseSpec(), GRID, row_group=group)


def test_write_vdb_refuses_values_it_would_store_as_they_are(tmp_path):
    values = np.random.default_rng(1).random(GRID.dims).astype(np.float32)
    for bad in (np.nan, np.inf):
        broken = values.copy()
        broken[0, 0, 0] = bad
        with pytest.raises(ParameterError, match="1 values are not finite"):
            write_vdb(tmp_path / "n.vdb", [VolumeGrid("density", broken, GRID)])
    with pytest.raises(ParameterError, match="parameters"):
        write_vdb(tmp_path / "p.vdb", [VolumeGrid("density", values, GRID)], parameters={"x": [1.0, float("nan")]})
    assert list(tmp_path.iterdir()) == []
    written = write_vdb(tmp_path / "ok.vdb", [VolumeGrid("density", values, GRID)], parameters={"x": 1.5})
    assert written.is_file()


def test_numbers_past_float64_and_numpy_scalars_get_the_parameters_own_messages():
    huge = 10 ** 400
    for make, says in ((lambda: NoiseSpec(seed=huge), "seed"), (lambda: NoiseSpec(octaves=huge, fractal="fbm"), "octaves"),
                       (lambda: NoiseSpec(frequency=huge), "frequency"),
                       (lambda: Grid.from_bounds((0, 0, 0), (1, 1, 1), resolution=huge), "resolution"),
                       (lambda: TextureSpec.create(["wood"]), "texture")):
        with pytest.raises(ParameterError, match=says):
            make()
    # numpy's scalars are numbers like Python's
    spec = NoiseSpec(fractal="fbm", octaves=np.float32(3), frequency=np.array([1, 2, 3], np.float32), seed=np.int64(5))
    assert (spec.octaves, spec.frequency, spec.seed) == (3.0, (1.0, 2.0, 3.0), 5)


def test_a_grid_whose_voxels_reach_past_the_coordinate_limit_is_refused():
    """The bounds lie inside +-1e15 but a voxel of 1e20 puts the grid's far corner (and its first
    centre, 5e19) past it, where float64 keeps no fraction: it baked 0.0 where the point is 0.16."""
    with pytest.raises(ParameterError, match="past"):
        Grid.from_bounds((0.3, 0.3, 0.3), (1, 1, 1), voxel_size=1e20)


def test_huge_frame_ranges_are_counted_exactly():
    from voxbake.job.frames import parse_frames

    with pytest.raises(ParameterError, match="at most"):
        parse_frames(f"1-{10 ** 40}")


def test_coordinates_and_regions_of_the_wrong_kind_are_refused():
    from voxbake import make_job

    for call, says in ((lambda: Grid.from_bounds("000", "111", resolution=8), "three numbers"),
                       (lambda: Grid.from_bounds((0, 0, 0), (True, 1, 1), resolution=8), "three numbers"),
                       (lambda: NoiseSpec(frequency={3.0, 1.0, 2.0}), "one number or three"),
                       (lambda: bake_block(NoiseSpec(), GRID, region=((0.5, 0, 0), (2.9, 2, 2))), "integers"),
                       (lambda: bake_block(NoiseSpec(), GRID, region=("000", "222")), "integers")):
        with pytest.raises(ParameterError, match=says):
            call()
    # make_job: a grid's bounds and voxel size are the grid's; one path is one file
    from voxbake.job.model import JobError

    with pytest.raises(JobError, match="resolution: the grid gives"):
        make_job(NoiseSpec(), ["o.vdb"], grid=GRID, resolution=64)
    with pytest.raises(JobError, match="fps = 24 is the rate of a frame range"):
        make_job(NoiseSpec(), ["o.vdb"], grid=GRID, time=1.0, fps=24)
    assert make_job(NoiseSpec(), "out/a.vdb", grid=GRID).outputs.files == ("out/a.vdb",)


def test_every_frames_field_is_checked_before_the_first_frame_is_written(tmp_path):
    """Fire's time at its third frame (2e6 s at 1e-6 fps) is out of range: the job is refused
    before frame 1 is written, not after frames 1 and 2."""
    from voxbake import make_job, run
    from voxbake.job.model import JobError

    with pytest.raises(JobError, match="frame 3"):
        run(make_job(TextureSpec.create("fire"), [tmp_path / "f_####.vdb"], frames="1-3", fps=1e-6, resolution=8))
    assert list(tmp_path.iterdir()) == []


def test_calls_given_other_objects_than_specs_grids_and_jobs_say_so():
    from voxbake import evaluate_points, run

    for call, says in ((lambda: bake_block("perlin", GRID), "got str and Grid"),
                       (lambda: bake_block(NoiseSpec(), (8, 8, 8)), "got NoiseSpec and tuple"),
                       (lambda: run("job"), "run takes a Job"),
                       (lambda: evaluate_points([[0.1, 0.2, 0.3]], TextureSpec.create("wood")), "evaluate_texture")):
        with pytest.raises(ParameterError, match=says):
            call()
