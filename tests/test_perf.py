"""What speed depends on, never changing a value: per-device launch shapes
(voxbake.opencl.tuning, measured once, kept per device and driver) and the finiteness check a
bound makes unnecessary."""

import numpy as np
import pytest

from voxbake import Grid, NoiseSpec, TextureSpec
from voxbake.bake.dense import bake_block, proven_finite
from voxbake.bench import tune
from voxbake.opencl import tuning
from voxbake.opencl.runtime import get_runtime


@pytest.mark.parametrize("dims", [(5, 7, 33), (1, 1, 1), (64, 64, 64), (3, 48, 250)])
@pytest.mark.parametrize("group", tuning.CANDIDATES)
def test_row_launch_covers_the_block_exactly(dims, group):
    nx, ny, nz = dims
    for width in (8, 16):
        (rows, gy, gx), (lz, ly, lx) = tuning.row_launch(nx, ny, nz, width, group)
        assert (rows, gy, gx) == (-(-nz // width), ny, nx)  # one item per row, never padded
        assert rows % lz == 0 and gy % ly == 0 and gx % lx == 0
        assert lz * ly * lx <= group
        assert all(s & (s - 1) == 0 for s in (lz, ly, lx))  # powers of two: a few compiled shapes
    assert tuning.row_launch(256, 256, 256, 8, 16)[1] == (16, 1, 1)  # 32 rows: the whole group along z
    assert tuning.row_launch(128, 129, 129, 8, 16)[1] == (1, 1, 16)  # odd rows and columns: along x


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


def test_tune_measures_every_candidate_and_keeps_the_choice(tmp_path, monkeypatch):
    monkeypatch.setenv("VOXBAKE_CACHE_DIR", str(tmp_path))
    rt = get_runtime()
    record = tune(rt, size=32, rounds=1)
    assert set(record["rates"]) == {str(g) for g in tuning.CANDIDATES}
    assert all(r > 0 for r in record["rates"].values())
    assert record["row_group"] in tuning.CANDIDATES and record["row_width"] == tuning.row_width(rt)
    best = max(record["rates"].values())
    assert record["rates"][str(record["row_group"])] >= 0.97 * best
    assert tuning.row_group(rt) == record["row_group"]
    assert list(tmp_path.glob("tuning-*.json"))  # kept beside the program cache
    monkeypatch.setenv("VOXBAKE_CACHE_DIR", str(tmp_path / "elsewhere"))
    assert tuning.row_group(rt) == tuning.DEFAULT_ROW_GROUP  # another cache knows nothing


def test_only_bounded_noises_skip_the_finiteness_pass():
    assert proven_finite(NoiseSpec(fractal="fbm", octaves=8), "density")
    assert proven_finite(NoiseSpec(noise="value_cubic", fractal="turbulence"), "density")
    assert not proven_finite(NoiseSpec(fractal="fbm"), "gradient")  # scaled by lacunarity^octave
    assert not proven_finite(NoiseSpec(fractal="fbm", warp_amplitude=0.5), "density")  # float points
    assert not proven_finite(NoiseSpec(fractal="ridged_multifractal"), "density")  # no bound
    assert not proven_finite(TextureSpec.create("marble"), "density")
