"""The Python API refuses what it would ignore or store wrong, with voxbake's own error naming
it (a probe found these accepted, or failing inside numpy or pyopencl): arrays to bake into that
the bake would not fill or cannot write, a work-group size the device cannot launch, and
values OpenVDB would store as they are (NaN and inf voxels, a NaN in the file's parameters)."""

import re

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


# A probe of the Python API (fourteenth pass): inputs that came back wrong or non-finite, or
# failed with a bare exception deep inside, now refused with voxbake's own error.

from voxbake.errors import OutputError  # noqa: E402
from voxbake.job.model import JobError  # noqa: E402

G4 = Grid.from_bounds((0, 0, 0), (1, 1, 1), resolution=4)


def test_outputs_over_the_same_memory_are_refused():
    g = np.zeros(G4.dims + (3,), np.float32)
    density = g.reshape(-1)[:64].reshape(G4.dims)  # both came back wrong
    with pytest.raises(ParameterError, match="share memory"):
        bake_dense(NoiseSpec(), G4, gradient=True, out=density, out_gradient=g)
    a = np.zeros(G4.dims, np.float32)
    with pytest.raises(ParameterError, match=r"out\['density'\] and out\['pattern'\] share memory"):
        bake_block(TextureSpec.create("wood"), G4, out={"density": a, "pattern": a})
    with pytest.raises(ParameterError, match="not C-contiguous"):  # it said "got float32 (4, 4, 4)"
        bake_dense(NoiseSpec(), G4, out=np.zeros(G4.dims, np.float32, order="F"))


def test_writers_refuse_what_float32_cannot_hold_and_mismatched_channels(tmp_path):
    from voxbake.files.exr import write_exr

    for values in (np.full(G4.dims, np.nan, np.float32), np.full(G4.dims, 1e39)):  # 1e39: inf as float32
        with pytest.raises(ParameterError, match="NaN or inf"):
            write_exr(tmp_path / "a.exr", values, G4)
        with pytest.raises(ParameterError, match="not finite"):
            write_vdb(tmp_path / "a.vdb", [VolumeGrid("density", values, G4)])
    with pytest.raises(ParameterError, match="background"):
        write_vdb(tmp_path / "a.vdb", [VolumeGrid("density", np.zeros(G4.dims, np.float32), G4, background=np.nan)])
    with pytest.raises(ParameterError, match="real numbers"):
        write_vdb(tmp_path / "a.vdb", [VolumeGrid("density", np.zeros(G4.dims) + 1j, G4)])
    with pytest.raises(ParameterError, match="2 names for 3 channels"):  # the third was dropped
        write_exr(tmp_path / "a.exr", np.zeros(G4.dims + (3,), np.float32), G4, channel_names=["a", "b"])
    with pytest.raises(ParameterError, match="do not match the grid"):
        write_exr(tmp_path / "a.exr", np.zeros((2, 3, 5), np.float32), G4)
    for path in (b"a.vdb", 3, None, str(tmp_path / "a\0b.vdb")):
        with pytest.raises(OutputError):
            write_vdb(path, [VolumeGrid("density", np.zeros(G4.dims, np.float32), G4)])
    assert list(tmp_path.iterdir()) == []


def test_a_nan_background_does_not_empty_a_sparse_bake(tmp_path):
    from voxbake.bake.bricks import all_bricks
    from voxbake.bake.sparse import bake_sparse

    for background in (float("nan"), 1e39, 10 ** 400):  # 1e39 is inf as the float32 a tree holds
        with pytest.raises(ParameterError, match="background"):
            bake_sparse(NoiseSpec(), all_bricks(Grid.from_bounds((0, 0, 0), (1, 1, 1), resolution=8)),
                        background=background, quiet=True)
        with pytest.raises(ParameterError, match="background"):
            write_vdb(tmp_path / "b.vdb", [VolumeGrid("density", np.zeros(G4.dims, np.float32), G4,
                                                      background=background)])
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("grid_args, what", [
    (((0, 0, 0), -0.25, (4, 4, 4)), "voxel size"), (((0, 0, 0), float("nan"), (4, 4, 4)), "voxel size"),
    (((0, 0, 0), 0.25, (0, 4, 4)), "dims"), (((0, 0, 0), 0.25, (4, 4)), "dims"),
    (((0, 0, 0), 0.25, (4.0, 4, 4)), "dims"),
    (((0, 0, 0), 0.25, (1, 1, 2 ** 21)), "dims"), (((1e30, 0, 0), 0.25, (4, 4, 4)), "within"),
    (((float("inf"), 0, 0), 0.25, (4, 4, 4)), "bounds min"),
])
def test_a_grid_built_directly_is_checked_as_from_bounds_checks(grid_args, what):
    with pytest.raises(ParameterError, match=what):  # a negative voxel baked a mirrored grid
        Grid(*grid_args)
    assert Grid((0, 0, 0), np.float32(0.25), (np.int64(4), 4, 4)).dims == (4, 4, 4)


def test_points_and_specs_the_point_functions_refuse():
    from voxbake.bake.points import evaluate_points, evaluate_texture, evaluate_texture_vector

    bumpy = TextureSpec.create("bumpy")
    with pytest.raises(ParameterError, match=r"shape \(N, 3\)"):  # six numbers were read as two points
        evaluate_texture_vector(np.zeros((3, 2)) + 0.1, bumpy)
    with pytest.raises(ParameterError, match="takes a TextureSpec"):
        evaluate_texture([[0.1, 0.2, 0.3]], NoiseSpec())
    for points in (np.zeros((2, 3)) + 1j, [[1, 2, 3], [1, 2]], [["a", "b", "c"]]):
        with pytest.raises(ParameterError, match="points"):
            evaluate_points(points, NoiseSpec())
    with pytest.raises(ParameterError, match="runtime"):
        evaluate_points([[0.1, 0.2, 0.3]], NoiseSpec(), runtime="cpu")


def test_a_noise_spec_refuses_unknown_names_and_non_strings():
    with pytest.raises(ParameterError, match="unknown noise parameter 'bogus'"):
        NoiseSpec(bogus=1)
    with pytest.raises(ParameterError, match="unknown noise parameter 'bogus'"):
        NoiseSpec().replace(bogus=1)
    with pytest.raises(ParameterError, match="noise = "):  # an array of one name passed `in`, then failed
        NoiseSpec(noise=np.array(["perlin"]))


def test_synthesis_and_helpers_refuse_non_finite_inputs():
    from voxbake.analysis.brownian import fractional_brownian_motion
    from voxbake.domain.mesh import MeshError, sphere, torus
    from voxbake.scene.deform import deform
    from voxbake.synth.analogy import analogy
    from voxbake.synth.quilt import quilt

    img = np.random.default_rng(0).random((16, 16, 3)).astype(np.float32)
    holed = np.where(img > 0.5, np.nan, img)
    with pytest.raises(ParameterError, match="A: .* NaN or inf"):  # the result came back all NaN
        analogy(holed, img, img, backend="numpy")
    with pytest.raises(ParameterError, match="exemplar: .* NaN or inf"):  # numpy's "high <= 0"
        quilt(holed, 16, block=6)
    with pytest.raises(ParameterError, match="t = nan"):
        deform(np.zeros((4, 3)) + 0.1, "twist", float("nan"))
    with pytest.raises(ParameterError, match="n = 1"):
        fractional_brownian_motion(1, 2.0)
    with pytest.raises(MeshError, match="subdivisions"):  # VTK aborted the process
        sphere(subdivisions=50)
    with pytest.raises(MeshError, match="tube_radius"):
        torus(tube_radius=-1)


def test_jobs_refuse_wrong_fields_paths_and_callbacks(tmp_path):
    from voxbake.job.model import make_job
    from voxbake.job.run import run

    with pytest.raises(JobError, match="NoiseSpec or TextureSpec"):
        make_job("perlin", [str(tmp_path / "a.vdb")])
    with pytest.raises(JobError, match="output paths"):  # bytes were iterated into '120', '46', ...
        make_job(NoiseSpec(), b"x.vdb")
    job = make_job(NoiseSpec(), [str(tmp_path / "f_#.vdb")], frames="1-2", resolution=4)
    with pytest.raises(ParameterError, match="on_frame"):  # it failed after the first file was written
        run(job, on_frame=3)
    with pytest.raises(ParameterError, match="runtime"):
        run(job, runtime="cpu")
    assert list(tmp_path.iterdir()) == []


def test_ints_past_float64_and_numpy_scalars():
    from voxbake.job.model import job_from_dict, make_job
    from voxbake.job.presets import job_toml
    from voxbake.scene.terrain import fbm_terrain

    huge = 10 ** 400  # float() of it raises OverflowError, which escaped as itself
    with pytest.raises(ParameterError, match="voxel size"):
        Grid.from_bounds((0, 0, 0), (1, 1, 1), voxel_size=huge)
    with pytest.raises(ParameterError, match="bounds max"):
        Grid.from_bounds((0, 0, 0), (huge, 1, 1), resolution=4)
    for keywords in ({"voxel_size": huge}, {"time": huge}):
        with pytest.raises(JobError, match=next(iter(keywords))):
            make_job(NoiseSpec(), ["a.vdb"], **keywords)
    with pytest.raises(ParameterError, match="size"):
        fbm_terrain(NoiseSpec(), size=huge, resolution=8)
    with pytest.raises(JobError, match="a table of sections"):
        job_from_dict([1, 2])
    # numpy's scalars are numbers (np.float32 voxels and np.int64 resolutions were refused), and
    # a job of them saves as TOML
    assert Grid.from_bounds((0, 0, 0), (1, 1, 1), voxel_size=np.float32(0.25)).dims == (4, 4, 4)
    job = make_job(NoiseSpec(), ["a.vdb"], resolution=np.int64(4), time=np.float32(0.5))
    assert job.domain.resolution == 4 and type(job.domain.resolution) is int and "resolution = 4" in job_toml(job)


@pytest.mark.parametrize("call, word", [
    ("analyze(field, voxel_size=0)", "voxel_size"), ("analyze(field, bins=0)", "bins"),
    ("analyze(field, bins=2.5)", "bins"), ("analyze(field, level='x')", "level"),
    ("analyze(field, fit_range=(1, 2, 3))", "fit_range"), ("analyze(np.full((16, 16), 'a'))", "values"),
    ("radial_power_spectrum(field, voxel_size=0)", "voxel_size"), ("box_count(mask, sizes=[0, 1, 2])", "box size"),
    ("box_count(mask, sizes=[2, 2, 2])", "distinct"), ("white_noise(-1)", "n"), ("white_noise(4, seed=-1)", "seed"),
    ("fractional_brownian_motion(0, 2)", "n"), ("fractional_brownian_motion(8, '2')", "beta"),
    ("quilt(img, float('nan'), block=6)", "size"), ("quilt(img, 16, block='6')", "block"),
    ("quilt(img, 16, block=float('nan'))", "block"), ("quilt(img, 16, block=6, tolerance='0.1')", "tolerance"),
    ("grow(img, 8, window=float('nan'))", "window"), ("grow(img, 8, window=3, epsilon='x')", "epsilon"),
])
def test_analysis_and_synthesis_options_are_refused_by_name(call, word):
    """numpy failed on these deep inside (ZeroDivisionError, "cannot convert float NaN to
    integer", a ufunc's TypeError): each is now voxbake's ParameterError naming the argument."""
    from voxbake.analysis.brownian import fractional_brownian_motion, white_noise  # noqa: F401
    from voxbake.analysis.fractal import box_count  # noqa: F401
    from voxbake.analysis.report import analyze  # noqa: F401
    from voxbake.analysis.spectrum import radial_power_spectrum  # noqa: F401
    from voxbake.synth.pixel import grow  # noqa: F401
    from voxbake.synth.quilt import quilt  # noqa: F401

    rng = np.random.default_rng(0)
    field, mask, img = rng.random((16, 16, 16)), rng.random((32, 32)) > 0.5, rng.random((16, 16, 3))  # noqa: F841
    with pytest.raises(ParameterError, match=word):
        eval(call)


def test_luminance_needs_grey_or_rgb_and_options_are_numbers():
    from voxbake.scene.deform import deform
    from voxbake.synth.analogy import analogy
    from voxbake.synth.transfer import transfer

    img = np.random.default_rng(0).random((16, 16, 3)).astype(np.float32)
    two = np.zeros((16, 16, 2), np.float32)  # failed in numpy's matmul
    with pytest.raises(ParameterError, match="target: 2 channels"):
        transfer(img, two, block=6)
    with pytest.raises(ParameterError, match="B: 2 channels"):
        analogy(img, img, two, backend="numpy")
    with pytest.raises(ParameterError, match="blur"):
        transfer(img, img, blur="2")
    with pytest.raises(ParameterError, match="kappa"):
        analogy(img, img, img, kappa="1", backend="numpy")
    with pytest.raises(ParameterError, match="deformer"):  # a list failed as unhashable
        deform(np.zeros((4, 3)), ["twist"], 0.5)


@pytest.mark.parametrize("fields, says", [
    (dict(name=3), "name must be a non-blank string"),
    (dict(name=""), "name must be a non-blank string"),  # the binding wrote a damaged file
    (dict(grid_class="foo"), "grid_class = 'foo' must be one of fog, level_set, unknown"),
    (dict(grid="x"), "must be a voxbake Grid, got str"),
    (dict(metadata=[1]), "metadata must be a dict"),
    (dict(metadata={3: 1.0}), "metadata names must be non-blank strings"),
    (dict(metadata={"k": object()}), "metadata 'k' = <object"),
    (dict(metadata={"k": float("nan")}), "is not a finite number"),  # was written as NaN
    (dict(metadata={"k": (np.float32("nan"), 1.0, 2.0)}), "is not a finite number"),  # NaN in a vector too
    (dict(metadata={"k": 2**70}), "metadata 'k' = 1180591620717411303424 must be a string"),
    (dict(metadata={"k": None}), "None would not be written"),  # the binding drops the name
    (dict(metadata={"class": "level set"}), "a name OpenVDB reserves"),  # it overrode grid_class
    (dict(metadata={"name": "other"}), "a name OpenVDB reserves"),  # the file's grid was named 'other'
    (dict(grid_class=["fog"]), "grid_class = ['fog'] must be one of"),
    (dict(values="abc"), "values must be real numbers"),
    (dict(values=None), "not neither"),
    (dict(tree=object()), "not both"),
    (dict(values=None, tree=object()), "tree must be an OpenVDB FloatGrid or Vec3SGrid"),
    (dict(max_abs="x"), "max_abs"),
    (dict(finite="yes"), "finite"),
])
def test_a_volume_grid_of_wrong_fields_is_refused_as_it_is_made(fields, says):
    given = dict(name="density", values=np.zeros(G4.dims, np.float32), grid=G4) | fields
    with pytest.raises(ParameterError) as err:
        VolumeGrid(**given)
    assert says in str(err.value)


def test_volume_grid_metadata_is_written_as_python_values(tmp_path):
    from voxbake.openvdb_binding import vdb

    meta = {"scale": np.float32(0.5), "count": np.int64(7), "axis": np.array([0, 0, 1]), "label": "ok",
            "offset": [np.float32(0.25), 1, 2]}
    path = write_vdb(tmp_path / "m.vdb", [VolumeGrid("density", np.ones(G4.dims).tolist(), G4, metadata=meta)])
    grid = vdb.read(str(path), "density")
    assert (grid["scale"], grid["count"], tuple(grid["axis"]), grid["label"]) == (0.5, 7, (0, 0, 1), "ok")
    assert tuple(grid["offset"]) == (0.25, 1.0, 2.0)
    assert grid.activeVoxelCount() == G4.voxel_count and grid.evalMinMax() == (1.0, 1.0)
    # a bool mask is written as 0 and 1, as before the fields were checked
    mask = np.zeros(G4.dims, bool)
    mask[0, 0, 0] = True
    path = write_vdb(tmp_path / "b.vdb", [VolumeGrid("mask", mask, G4)])
    assert vdb.read(str(path), "mask").evalMinMax() == (0.0, 1.0)


@pytest.mark.parametrize("points, triangles, uv, says", [
    ([[0, 0, 0], [1, 0], [0, 1, 0]], [[0, 1, 2]], None, "mesh points must be an array of numbers"),
    ([["a"] * 3] * 3, [[0, 1, 2]], None, "mesh points must be real numbers"),
    (np.eye(3) * 1j, [[0, 1, 2]], None, "mesh points must be real numbers"),
    (np.eye(3) * 1e39, [[0, 1, 2]], None, "finite (as float32)"),
    (np.eye(3), [[0.0, 1, 2]], None, "integer point indices"),  # a float index would be truncated
    (np.eye(3), [[0, 1, 2**40]], None, "outside the point list"),
    (np.eye(3), [[0, 1, 2]], [[0, 0], [1, 0], ["x", 1]], "texture coordinates must be real numbers"),
])
def test_a_mesh_of_wrong_arrays_is_refused_by_name(points, triangles, uv, says):
    from voxbake.domain.mesh import MeshError, TriangleMesh

    with pytest.raises(MeshError, match=re.escape(says)):
        TriangleMesh(points, triangles, uv)


def test_a_mesh_of_strided_views_gives_the_level_set_of_its_copy():
    """The OpenVDB binding reads a strided view's memory as if it were contiguous (a level set
    from points[:, :3] of an (N, 4) float32 array came out with another active voxel count
    each run): the mesh holds contiguous copies."""
    from voxbake.domain.mesh import TriangleMesh, level_set, torus
    from voxbake.files.vdb import transform_for

    ring = torus(resolution=24)
    grid = Grid.from_bounds((-1.5, -1.5, -0.5), (1.5, 1.5, 0.5), voxel_size=0.05)
    points = np.zeros((len(ring.points), 4), np.float32)
    points[:, :3] = ring.points
    triangles = np.zeros((len(ring.triangles), 5), np.int32)
    triangles[:, 1:4] = ring.triangles
    view = TriangleMesh(points[:, :3], triangles[:, 1:4])
    assert view.points.flags.c_contiguous and view.triangles.flags.c_contiguous
    expected = level_set(ring, transform_for(grid), 3)
    got = level_set(view, transform_for(grid), 3)
    assert got.activeVoxelCount() == expected.activeVoxelCount() > 0
    assert got.evalActiveVoxelBoundingBox() == expected.evalActiveVoxelBoundingBox()


def test_a_mesh_from_lists_holds_float32_points_and_int32_triangles():
    from voxbake.domain.mesh import TriangleMesh

    mesh = TriangleMesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], [[0, 0], [1, 0], [0, 1]])
    assert (mesh.points.dtype, mesh.triangles.dtype, mesh.uv.dtype) == (np.float32, np.int32, np.float32)
    assert mesh.points[1].tolist() == [1.0, 0.0, 0.0] and mesh.is_closed is False and mesh.open_edges() == 3
