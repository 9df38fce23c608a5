"""The solid textures against their numpy ports, golden values, properties, and colormaps."""

import math

import numpy as np
import pytest

import texture_reference as tref
from voxbake import Grid
from voxbake.fields.colormaps import COLORMAPS, Colormap, evaluate, from_control_points
from voxbake.errors import ParameterError
from voxbake.fields.textures import TEXTURES, TextureSpec
from voxbake.bake.dense import bake_texture
from voxbake.bake.points import evaluate_field, evaluate_texture, evaluate_texture_vector

PTS = np.random.default_rng(3).uniform(-2, 2, (4000, 3)).astype(np.float32)


@pytest.mark.parametrize("name", sorted(TEXTURES))
def test_texture_matches_reference(name):
    spec = TextureSpec.create(name, seed=11)
    got = evaluate_field(PTS, spec)
    ref = tref.channels(name, PTS, spec.values)
    want, coord = ref["pattern"], ref["coord"]
    values, colour = got["pattern"], got["Cd"]
    scale = max(1.0, np.abs(want).max())
    close = np.abs(values - want) <= 2e-5 * scale
    assert close.mean() > 0.999  # (wood and marble take f mod 1 for colour: only the value is compared)
    assert np.abs(values - want).max() < 2e-4 * scale
    # the fog density (and fire's temperature and flame): the stated mapping of the pattern;
    # steps (water, planet, swiss cheese) may differ where the pattern sits on the step
    for channel in ("density", "temperature", "flame"):
        if channel in ref:
            err = np.abs(got[channel] - ref[channel])
            assert (err <= 2e-4 * scale).mean() > 0.995 and got[channel].min() >= 0.0, channel
    # colour = colormap(coordinate), away from mod-1 wraps
    safe = (np.abs(coord - np.round(coord)) > 1e-3) | (coord == want)
    assert np.allclose(colour[safe], evaluate(spec.colormap, coord[safe].astype(np.float32)), atol=2e-3)


# every term and every shade once: bozo, bumpy, stucco and fleshy are spotted's term and shade
# (their colormaps and vector fields aside), and each twin compiles a kernel more
@pytest.mark.parametrize("name", ["clouds", "fire", "marble", "planet", "spotted", "swiss_cheese", "water", "wood"])
def test_point_lanes_equal_the_one_point_kernel(name):
    """Points are evaluated VB_W at a time (vb_texture_point_lanes: the term in lanes, the shade
    as a row's); the one-point kernel (vb_tex_*) is their twin: the same channels bit for bit,
    at a count that leaves a short last work-item."""
    from kernel_twins import texture_point_kernel

    spec = TextureSpec.create(name, seed=7, **({"time": 0.6} if name in ("fire", "water") else {}))
    pts = PTS[:1203]
    lanes, twin = evaluate_field(pts, spec), texture_point_kernel(spec, pts)
    for channel, values in twin.items():
        assert lanes[channel].tobytes() == values.tobytes(), channel


@pytest.mark.parametrize("name", [t for t in sorted(TEXTURES) if TEXTURES[t].vector_fn])
def test_vector_fields_match_reference_differences(name):
    spec = TextureSpec.create(name, seed=4)
    pts = PTS[:800]
    got = evaluate_texture_vector(pts, spec)
    want = tref.vector(name, pts, spec.values)
    err = np.linalg.norm(got - want, axis=1) / np.maximum(1.0, np.linalg.norm(want, axis=1))
    assert np.quantile(err, 0.99) < 2e-3 and err.max() < 5e-2  # kinks of the basis are rare


def test_fire_moves_with_time_and_repeats_exactly():
    a = evaluate_texture(PTS, TextureSpec.create("fire", time=1.0))[0]
    b = evaluate_texture(PTS, TextureSpec.create("fire", time=1.0))[0]
    c = evaluate_texture(PTS, TextureSpec.create("fire", time=1.5))[0]
    assert a.tobytes() == b.tobytes()
    assert np.abs(a - c).max() > 0.1
    # density falls off with height: none at or above base + height
    top = PTS[:, 2] >= -1.0 + 2.0
    assert np.all(a[top] == 0.0)


def test_planet_is_constant_along_rays():
    spec = TextureSpec.create("planet", radius=0.8)
    dirs = PTS / np.linalg.norm(PTS, axis=1, keepdims=True)
    inner = evaluate_field((dirs * 0.5).astype(np.float32), spec)
    outer = evaluate_field((dirs * 1.7).astype(np.float32), spec)
    assert np.abs(inner["pattern"] - outer["pattern"]).max() < 1e-4
    assert np.abs(inner["Cd"] - outer["Cd"]).max() < 1e-4
    # the fog density is the solid planet: 1 inside its radius, 0 outside
    assert np.all(inner["density"] == 1.0) and np.all(outer["density"] == 0.0)


def test_golden_values():
    # Regenerate: python tests/texture_reference.py --write tests/golden/textures.npz
    gold = np.load(tref.Path(__file__).parent / "golden" / "textures.npz")
    assert np.array_equal(gold["points"], tref.GOLDEN_POINTS)
    for name, params in tref.GOLDEN_CASES.items():
        got = evaluate_field(gold["points"], TextureSpec.create(name, **params))
        assert np.abs(got["pattern"] - gold[name]).max() < 2e-5 * max(1.0, np.abs(gold[name]).max()), name
        assert np.abs(got["density"] - gold[name + ".density"]).max() < 2e-5 * max(1.0, np.abs(gold[name]).max()), name


def test_wood_rings_are_s2_plus_t2_without_warp():
    for axis, (a, b) in {"z": (0, 1), "x": (1, 2), "y": (2, 0)}.items():
        values = evaluate_field(PTS, TextureSpec.create("wood", rings=1.0, warp=0.0, axis=axis))["pattern"]
        assert np.allclose(values, PTS[:, a] ** 2 + PTS[:, b] ** 2, rtol=1e-6)


def test_band_density_is_sin_squared_of_pi_f():
    """Wood's and marble's fog density, sin^2(pi f) of their pattern f (vb_band_density's
    polynomial), at points and on a grid's rows: within 1.5e-7, exactly 0 at whole f and 1 at
    half-whole f. (Its bound for every float32 fraction, checked exhaustively against float64
    by emulating the kernel's float32 steps, is 1.49e-7.)"""
    wood = TextureSpec.create("wood", rings=3.7, warp=0.0, axis="z")
    got = evaluate_field(PTS, wood)
    assert np.abs(got["density"] - np.sin(np.pi * got["pattern"].astype(np.float64)) ** 2).max() < 1.5e-7
    edges = np.array([[1, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0], [2, 0, 0], [2.5, 1.5, 0], [0, 0, 0]], np.float32)
    whole = evaluate_field(edges, TextureSpec.create("wood", rings=1.0, warp=0.0, axis="z"))["density"]
    # f = 1, 1/2, 1/4, 4, 8.5, 0
    assert whole.tolist() == [0.0, 1.0, whole[2], 0.0, 1.0, 0.0] and abs(whole[2] - 0.5) < 1e-7
    grid = Grid.from_bounds((-1, -1, -1), (1, 1, 1), resolution=24)
    for spec in (wood, TextureSpec.create("marble", turbulence=0.8)):
        baked = bake_texture(spec, grid)
        f = baked.channels["pattern"].astype(np.float64)
        assert np.abs(baked.values - np.sin(np.pi * f) ** 2).max() < 1.5e-7


def test_colours_stay_in_unit_range_and_fields_finite():
    grid = Grid.from_bounds((-1, -1, -1), (1, 1, 1), resolution=24)
    for name in TEXTURES:
        baked = bake_texture(TextureSpec.create(name), grid)
        assert all(np.isfinite(a).all() for a in baked.channels.values())
        assert baked.values.min() >= 0.0, name  # a fog density
        assert baked.colour.min() >= 0.0 and baked.colour.max() <= 1.0
        assert baked.colour.shape == grid.dims + (3,)


def _centres(grid: Grid) -> np.ndarray:
    """float64 voxel centres origin + index * voxel size, (N, 3) in [x, y, z] C order."""
    idx = np.stack(np.meshgrid(*[np.arange(n) for n in grid.dims], indexing="ij"), -1).reshape(-1, 3)
    return np.array(grid.origin) + idx * grid.voxel_size


@pytest.mark.parametrize("name", sorted(TEXTURES))
def test_grid_bakes_are_the_reference_at_exact_voxel_centres(name):
    """Grid bakes read a texture's noise term on the grid's exact lattice (planet's at each
    voxel centre's own surface point),
    so they follow the float64 reference at the exact voxel centres, within what float32
    sums allow, as closely as evaluations at the (rounded) float32 points do."""
    grid = Grid.from_bounds((-1.1, -0.9, -1.2), (0.9, 1.0, 0.8), resolution=20)
    spec = TextureSpec.create(name, seed=11, **({"time": 0.7} if name in ("fire", "water") else {}))
    baked = bake_texture(spec, grid)
    centres = _centres(grid)
    want = tref.channels(name, centres, spec.values)
    scale = max(1.0, np.abs(want["pattern"]).max())
    grid_error = np.abs(baked.channels["pattern"].reshape(-1) - want["pattern"])
    points_error = np.abs(evaluate_field(centres.astype(np.float32), spec)["pattern"] - want["pattern"])
    assert grid_error.max() < 2e-5 * scale, name
    if spec.texture.lattice_term:  # planet's centres are float32 sums, as its points are
        assert grid_error.max() <= max(points_error.max(), 3e-6 * scale), name
    steps = ("water", "planet", "swiss_cheese")  # density may differ where the pattern sits on the step
    density_error = np.abs(baked.values.reshape(-1) - want["density"])
    assert (density_error < 1e-4).mean() > (0.999 if name in steps else 1.0 - 1e-9), name
    if spec.texture.vector:
        got = baked.channels[spec.texture.vector].reshape(-1, 3)
        ref_vec = tref.vector(name, centres, spec.values)
        vscale = max(1.0, np.abs(ref_vec).max())
        assert np.abs(got - ref_vec).max() < 5e-4 * vscale, name  # the reference is central differences


def _coord_of_grid(name: str, channels: dict, values: dict, grid: Grid) -> np.ndarray:
    """The colour coordinate of every voxel from the written pattern and density, in float32 as
    the kernels compute it (vb_texture_shades.h)."""
    half, one = np.float32(0.5), np.float32(1.0)
    pattern, density = channels["pattern"], channels["density"]
    if name in ("wood", "marble"):
        return pattern - np.floor(pattern)
    if name in ("clouds", "fire", "swiss_cheese"):
        return density
    if name == "water":
        return np.clip(half + half * pattern, 0, one)
    if name == "planet":  # snow where the latitude's sine passes ice_latitude, at the float32 centres
        idx = np.meshgrid(*[np.arange(n, dtype=np.float32) for n in grid.dims], indexing="ij")
        p = [i * np.float32(grid.voxel_size) + np.float32(o) for i, o in zip(idx, grid.origin)]
        length = np.sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2])
        land = np.clip(half + half * (pattern - np.float32(values["sea_level"])), 0, one)
        return np.where(np.abs(p[2]) / length > np.float32(values["ice_latitude"]), one, land)
    return half + half * pattern  # spotted, bozo, bumpy, stucco, fleshy


@pytest.mark.parametrize("name", sorted(TEXTURES))
def test_grid_colours_are_the_colormap_at_the_written_coordinate(name):
    """The row kernels shade VB_W voxels at once, the colormap as a sum of hinges: every voxel's colour
    (whole rows and the short last row of each column, nz = 20) is the numpy twin's colour at
    the coordinate its own pattern or density gives."""
    grid = Grid.from_bounds((-1.1, -0.9, -1.2), (0.9, 1.0, 0.9), resolution=20)
    spec = TextureSpec.create(name, seed=5, **({"time": 0.4} if name in ("fire", "water") else {}))
    baked = bake_texture(spec, grid)
    assert grid.dims[2] % 8 != 0
    coord = _coord_of_grid(name, baked.channels, spec.values, grid)
    want = evaluate(spec.colormap, coord)
    close = np.abs(baked.colour - want).max(axis=-1) <= 2e-6
    # planet's snow line is a step in a float32 quotient, which may round either way on it
    assert close.mean() >= (0.999 if name == "planet" else 1.0), name
    # the coordinate varies (swiss cheese's is its opacity, 0 or 1): a colormap read, not a constant
    assert len(np.unique(coord)) > (1 if name == "swiss_cheese" else 100), name


TEN_STOPS = [[0.2, 0.9, 0.1, 0.1]] + [[0.2 + 0.6 * k / 9, 0.1 * k % 1, 0.9 - 0.08 * k, 0.5] for k in range(1, 9)] \
    + [[0.8, 0.2, 0.3, 0.9]]


@pytest.mark.parametrize("bands", [0, 5])
@pytest.mark.parametrize("stops", [3, 10])
def test_grid_colours_hold_the_ramp_ends(bands, stops):
    """Coordinates past either end of a ramp whose stops lie inside (0.2, 0.8) take the end
    colours, in whole and short rows alike (spotted at amplitude 2: coordinates from about -0.4
    to 1.4), for a short ramp and a long one (9 segments' hinges summed)."""
    points = [[0.2, 0.9, 0.1, 0.1], [0.45, 0.1, 0.8, 0.2], [0.8, 0.2, 0.3, 0.9]] if stops == 3 else TEN_STOPS
    ramp = from_control_points(points, bands=bands)
    grid = Grid.from_bounds((-1.1, -0.9, -1.2), (0.9, 1.0, 0.9), resolution=20)
    baked = bake_texture(TextureSpec.create("spotted", colormap=ramp, amplitude=2.0, frequency=3.0, seed=2), grid)
    coord = np.float32(0.5) + np.float32(0.5) * baked.channels["pattern"]
    assert np.abs(baked.colour - evaluate(ramp, coord)).max() <= 2e-6
    below, above = coord < 0.0, coord > 1.0  # past the ends even after banding
    assert below.mean() > 0.01 and above.mean() > 0.01
    assert np.all(baked.colour[below] == np.float32([0.9, 0.1, 0.1]))
    assert np.all(baked.colour[above] == np.float32([0.2, 0.3, 0.9]))


def test_lengths_far_from_unit_scale():
    """Planet's surface point and bumpy's normal divide by a length: near the origin (1e-30)
    and far from it (1e25) the squares would underflow or overflow, and the lengths are
    scaled first, as OpenCL's length() and normalize() are."""
    spec = TextureSpec.create("planet", radius=0.8)
    dirs = (PTS[:200] / np.linalg.norm(PTS[:200], axis=1, keepdims=True)).astype(np.float32)
    unit = evaluate_field(dirs, spec)["pattern"]
    for scale in (1e-30, 1e-40, 1e25):  # 1e-40: subnormal, where radius / |p| would overflow
        assert np.abs(evaluate_field((dirs * np.float32(scale)).astype(np.float32), spec)["pattern"] - unit).max() < 1e-4
    tiny = TextureSpec.create("bumpy", bump=0.0, normal=(3e-25, 0.0, 4e-25))
    assert np.allclose(evaluate_texture_vector(PTS[:50], tiny), [0.6, 0.0, 0.8], atol=1e-6)
    assert TextureSpec.create("marble", direction=(1e-300, 0.0, 0.0)).values["direction"] == (1.0, 0.0, 0.0)


def test_points_refuse_what_float32_cannot_evaluate():
    """Non-finite points, a phase moved past float32's fraction by time x speed (points only:
    grids take it exactly), and outputs that overflow are refused, never NaN."""
    with pytest.raises(ParameterError, match="finite float32 coordinates: 2 of them"):
        evaluate_field(np.array([[0, 0, 0], [np.nan, 0, 0], [0, np.inf, 0]], np.float32), TextureSpec.create("wood"))
    for name in ("fire", "water"):
        late = TextureSpec.create(name, time=1e6, speed=1000.0)
        with pytest.raises(ParameterError, match="time x speed, 1e"):
            evaluate_field(PTS[:10], late)
        grid = Grid.from_bounds((-1, -1, -1), (1, 1, 1), resolution=8)
        assert np.isfinite(bake_texture(late, grid).channels["pattern"]).all()
    from voxbake.bake.dense import check_finite  # what reaches no parameter now: the check itself
    with pytest.raises(ParameterError, match=r"the Cd came out non-finite \(NaN or inf\) at 1 points, the first at row 2"):
        check_finite(np.array([[0] * 3, [1] * 3, [np.inf] * 3], np.float32), "Cd", points=True)
    check_finite(np.zeros(3, np.float32), "density", points=True)
    with pytest.raises(ParameterError, match=r"height = 1e-39 is outside \[1e-06"):
        TextureSpec.create("fire", height=1e-39)  # (z - base) / height overflowed float32


@pytest.mark.parametrize("name", ["fire", "water"])
def test_derived_terms_keep_periods_and_late_times(name):
    """Fire and water bake their own noise term (TextureSpec.term_noise): with a period (a
    periodic sum scales it with each octave), and at a time whose phase passes the range users'
    phases keep to, grid bakes follow the reference at the exact voxel centres; points (float32,
    so at a modest time) follow it too."""
    grid = Grid.from_bounds((-1.1, -0.9, -1.2), (0.9, 1.0, 0.8), resolution=12)
    late = TextureSpec.create(name, period=(4, 3, 5), time=1e4, speed=200.0, seed=2)
    want = tref.channels(name, _centres(grid), late.values)["pattern"]
    scale = max(1.0, np.abs(want).max())
    assert np.abs(bake_texture(late, grid).channels["pattern"].reshape(-1) - want).max() < 2e-5 * scale
    early = late.replace_values(time=1.0)
    want = tref.channels(name, PTS[:500], early.values)["pattern"]
    assert np.abs(evaluate_field(PTS[:500], early)["pattern"] - want).max() < 2e-4 * max(1.0, np.abs(want).max())


def test_clouds_coverage():
    clear = evaluate_texture(PTS, TextureSpec.create("clouds", coverage=0.0))[0]
    overcast = evaluate_texture(PTS, TextureSpec.create("clouds", coverage=1.0))[0]
    half = evaluate_texture(PTS, TextureSpec.create("clouds", coverage=0.5))[0]
    assert clear.mean() < half.mean() < overcast.mean()
    assert (clear == 0).mean() > 0.9 and (overcast == 1).mean() > 0.9


def test_bad_texture_parameters():
    with pytest.raises(ParameterError, match="unknown; one of"):
        TextureSpec.create("granite")
    with pytest.raises(ParameterError, match="has no parameter 'veins'"):
        TextureSpec.create("wood", veins=3)
    with pytest.raises(ParameterError, match=r"coverage = 2 is outside \[0, 1\]"):
        TextureSpec.create("clouds", coverage=2)
    with pytest.raises(ParameterError, match="direction must not be zero"):
        TextureSpec.create("marble", direction=(0, 0, 0))


def test_colormap_rules():
    gray = COLORMAPS["gray"]
    assert np.allclose(evaluate(gray, [0.0, 0.25, 1.0, 2.0, -1.0]),
                       [[0] * 3, [0.25] * 3, [1] * 3, [1] * 3, [0] * 3])
    bozo = COLORMAPS["bozo"]  # 8 bands: each band takes the colour at its middle
    assert np.array_equal(evaluate(bozo, [0.01, 0.12]), evaluate(bozo, [0.0625, 0.0625]))
    custom = from_control_points([[0, 1, 0, 0], [0.5, 0, 1, 0], [1, 0, 0, 1]])
    assert np.allclose(evaluate(custom, [0.25, 0.75]), [[0.5, 0.5, 0], [0, 0.5, 0.5]])
    # the kernel's colours equal the numpy rule
    spec = TextureSpec.create("bozo", colormap=custom)
    values, colour = evaluate_texture(PTS, spec)
    assert np.allclose(colour, evaluate(custom, values), atol=1e-6)
    # the kernels sum the segments' hinges: a colour held between equal stops at the ramp's
    # bounds stays exactly there (clamped), and every colour within [0, 1]
    held = from_control_points([[0, 0.3, 0.7, 0.1], [0.7, 0, 1, 0], [0.9, 0, 1, 0], [1, 0.5, 0.5, 0.5]])
    values, colour = evaluate_texture(PTS, TextureSpec.create("bozo", colormap=held))
    flat = (values > 0.7) & (values < 0.9)
    assert flat.sum() > 10 and np.all(colour[flat] == np.float32([0, 1, 0]))
    assert colour.min() >= 0 and colour.max() <= 1
    for bad in ([[0, 1, 0, 0]], [[0.5, 0, 0, 0], [0.2, 1, 1, 1]], [[0, 2, 0, 0], [1, 0, 0, 0]],
                [[0, 0, 0], [1, 1, 1]],
                [[0.5, 0, 0, 0], [0.5 + 1e-12, 1, 1, 1]]):  # distinct in float64, one position in float32
        with pytest.raises(ParameterError):
            from_control_points(bad)
    with pytest.raises(ParameterError, match="too close for float32"):  # a slope past float32's range
        from_control_points([[0, 0, 0, 0], [1e-39, 1, 1, 1], [1, 1, 1, 1]])
    assert from_control_points([[0, 0, 0, 0], [1, 1, 1, 1]], bands=np.int64(4)).bands == 4
    for bands in (False, 0.0, 4.0, True):  # a count of bands, not something read as one
        with pytest.raises(ParameterError, match="bands"):
            from_control_points([[0, 0, 0, 0], [1, 1, 1, 1]], bands=bands)
    with pytest.raises(ParameterError, match="numbers"):  # true is not 1.0 in a ramp
        from_control_points([[0, True, 0.5, 0.5], [1, 1, 1, 1]])
    rows = [[0, 0, 0, 0], [1, 1, 1, 1]]  # any iterable of rows, read once
    assert from_control_points(iter(rows)) == from_control_points(rows)
    assert Colormap("g", iter(((0.0, (0, 0, 0)), (1.0, (1, 1, 1))))).stops == from_control_points(rows).stops
    # a Colormap made directly keeps the same rules
    for stops, bands in ((((0, (5, 0, 0)), (1, (0, 0, -3))), 0), (((1, (0, 0, 0)), (0, (1, 1, 1))), 0),
                         (((0, (0, 0, 0)), (1, (1, 1, 1))), -1), (((0, (0, 0, 0)),), 0),
                         (((0, (math.nan, 0, 0)), (1, (1, 1, 1))), 0)):
        with pytest.raises(ParameterError):
            Colormap("x", stops, bands)
    # control points and names are taken where a colormap is; anything else is refused by name
    assert TextureSpec.create("bozo", colormap=[[0, 0, 0, 0], [1, 1, 1, 1]]).colormap.stops[1] == (1.0, (1.0, 1.0, 1.0))
    with pytest.raises(ParameterError, match="a name .* or a list of"):
        TextureSpec.create("bozo", colormap={"name": "gray"})


def test_cli_texture_bake_equals_api(tmp_path, capsys):
    from voxbake.openvdb_binding import vdb
    from voxbake.cli.main import main

    out = tmp_path / "wood.vdb"
    assert main(["bake", "wood", "--rings", "3", "--seed", "2", "--bounds", "-1", "-1", "-1", "1", "1", "1",
                 "--res", "20", "-o", str(out), "-q"]) == 0
    grid = Grid.from_bounds((-1, -1, -1), (1, 1, 1), resolution=20)
    api = bake_texture(TextureSpec.create("wood", rings=3.0, seed=2), grid)
    density, cd = vdb.read(str(out), "density"), vdb.read(str(out), "Cd")
    d = np.zeros(grid.dims, np.float32)
    density.copyToArray(d)
    c = np.zeros(grid.dims + (3,), np.float32)
    cd.copyToArray(c)
    assert np.array_equal(d, api.values) and np.array_equal(c, api.colour)
    import json

    assert json.loads(vdb.readMetadata(str(out))["parameters"])["texture"]["name"] == "wood"
    capsys.readouterr()
    assert main(["bake", "wood", "--veins", "2", "--bounds", "0", "0", "0", "1", "1", "1", "--res", "4",
                 "-o", str(tmp_path / "x.vdb")]) == 1
    assert "wood has no parameter 'veins'" in capsys.readouterr().err
    assert main(["bake", "perlin", "--colormap", "fire", "--bounds", "0", "0", "0", "1", "1", "1", "--res", "4",
                 "-o", str(tmp_path / "x.vdb")]) == 1
    assert "apply to textures only" in capsys.readouterr().err
    # streamed: every brick in batches, the same voxels as the dense bake
    st = tmp_path / "wood_streamed.vdb"
    assert main(["bake", "wood", "--rings", "3", "--seed", "2", "--bounds", "-1", "-1", "-1", "1", "1", "1",
                 "--res", "20", "--streamed", "-o", str(st), "-q"]) == 0
    s = np.zeros(grid.dims, np.float32)
    vdb.read(str(st), "density").copyToArray(s)
    assert np.array_equal(s, api.values)
    assert not (tmp_path / "x.vdb").exists()


def test_sparse_texture_bake_in_a_band(tmp_path):
    import pyvista

    from voxbake.bake.bricks import bricks_near_surface
    from voxbake.domain.mesh import torus
    from voxbake.openvdb_binding import vdb
    from voxbake.cli.main import main

    donut = torus(1.0, 0.35, 64)
    mesh = tmp_path / "donut.ply"
    pyvista.PolyData(donut.points, np.hstack([np.full((len(donut.triangles), 1), 3), donut.triangles]).ravel()
                     ).save(str(mesh))
    out = tmp_path / "marble_band.vdb"
    assert main(["bake", "marble", "--bounds", "-1.5", "-1.5", "-0.5", "1.5", "1.5", "0.5", "--res", "64",
                 "--sparse", "band", "--mesh", str(mesh), "--band", "0.1", "-o", str(out), "-q"]) == 0
    grid = Grid.from_bounds((-1.5, -1.5, -0.5), (1.5, 1.5, 0.5), resolution=64)
    bricks = bricks_near_surface(donut, grid, 0.1)
    g = vdb.read(str(out), "Cd")
    assert g.activeVoxelCount() == bricks.voxel_count < grid.voxel_count


def test_texture_preset_errors(tmp_path, capsys):
    from voxbake.cli.main import main

    bad = tmp_path / "bad.toml"
    bad.write_text('[texture]\nname = "wood"\nrings = -1\n[grid]\nbounds_min=[0,0,0]\nbounds_max=[1,1,1]\n'
                   'resolution=4\n[output]\nfiles=["x.vdb"]\n')
    assert main(["bake", str(bad)]) == 1
    err = capsys.readouterr().err
    assert str(bad) in err and "[texture] rings = -1 is outside (0, 10000]" in err
    bad.write_text('[texture]\nname = "bozo"\ncolormap = [[0.5, 0, 0, 0], [0.2, 1, 1, 1]]\n')
    assert main(["bake", str(bad), "-o", str(tmp_path / "x.vdb")]) == 1
    assert "positions must rise" in capsys.readouterr().err


def test_rings_and_veins_that_float32_cannot_shade_are_refused():
    """Wood's rings and marble's veins are the fraction of a field shaded in float32 at the
    points: 2000 units off wood's axis its field rings (s^2 + t^2) passes 2^23 and keeps no
    fraction (every density was 0), so grid bakes and points there are refused, naming rings;
    along the axis, as far out, the rings are whole; marble likewise by its veins."""
    wood = TextureSpec.create("wood")
    off_axis = Grid.from_bounds((2000.0, 0.0, 0.0), (2000.5, 0.5, 0.5), resolution=8)
    with pytest.raises(ParameterError, match=r"wood's rings field values up to 1\.6e\+07.*lower rings \(now 4\)"):
        bake_texture(wood, off_axis)
    with pytest.raises(ParameterError, match="points 2000 world units from wood's axis .*nearer that axis"):
        evaluate_texture(np.array([[0.0, 2000.0, 0.0]], np.float32), wood)
    along = bake_texture(wood, Grid.from_bounds((0.0, 0.0, 2000.0), (0.5, 0.5, 2000.5), resolution=8))
    density = along.channels["density"]
    assert density.min() < 0.1 and density.max() > 0.9 and len(np.unique(density)) > 100  # rings, not zeros
    marble = TextureSpec.create("marble", veins=5000.0, direction=(0.0, 1.0, 0.0))
    with pytest.raises(ParameterError, match=r"marble's veins field.*lower veins \(now 5000\)"):
        evaluate_texture(np.array([[0.0, 3400.0, 0.0]], np.float32), marble)
    evaluate_texture(np.array([[1e5, 1000.0, 0.0]], np.float32), marble)  # across its direction: no veins to lose


def test_texture_grid_bakes_far_out_take_their_term_off_the_lattice():
    """A grid bake reads every texture's term but planet's off the exact lattice table, so far
    out along wood's axis, or across marble's direction, nothing float32 cannot hold is left:
    the bakes equal the same bakes shifted back by whole periods of the noise's 256 cells
    (frequency 2: 128 units), and are not refused; points there, which read the noise at float
    points, are (unless the noise is unused: wood without warp)."""
    def box(offset):
        lo = np.array([0.1, 0.2, 0.3]) + offset
        return Grid.from_bounds(tuple(lo), tuple(lo + 0.5), resolution=8)

    shift = 128.0 * 40000  # 5.12e6 world units, 40000 periods of the noise
    for spec, offset in ((TextureSpec.create("wood"), (0.0, 0.0, shift)),
                         (TextureSpec.create("wood", axis="x"), (shift, 0.0, 0.0)),
                         (TextureSpec.create("marble", direction=(1.0, 0.0, 0.0)), (0.0, 0.0, 128.0 * 1000))):
        far, near = bake_texture(spec, box(np.array(offset))), bake_texture(spec, box(np.zeros(3)))
        for name in ("density", "pattern"):
            assert far.channels[name].tobytes() == near.channels[name].tobytes(), (spec.name, name)
    with pytest.raises(ParameterError, match="reach lattice coordinate"):
        evaluate_texture(np.array([[0.0, 0.0, shift]], np.float32), TextureSpec.create("wood"))
    evaluate_texture(np.array([[0.0, 0.0, 1e7]], np.float32), TextureSpec.create("wood", warp=0.0))


# a plain noise term (wood), an fBm (marble), fire's (its own term, and the heat outputs) and
# a vector field from the term's gradient (stucco); each compiles the row and the run kernel
# of its program
@pytest.mark.parametrize("name", ["wood", "marble", "fire", "stucco"])
def test_texture_runs_shade_the_rows_texels(name, monkeypatch):
    """Textures whose term is Perlin noise or fBm on the lattice bake dense grids on runs of 8
    rows (vb_bake_texture_runs, each lattice plane's blend shared along the run; with a vector
    field from the term's gradient, vb_bake_texture_runs_vector) where rows are 8 lanes: every
    channel the row kernel's bit for bit, over a run cut short by the grid's end."""
    from voxbake.bake import dense

    grid = Grid.from_bounds((-1.1, -0.9, -1.2), (-0.5, -0.6, 0.9), voxel_size=0.02)  # 30 x 15 x 105
    spec = TextureSpec.create(name, seed=5, **({"time": 0.7} if name == "fire" else {}))
    assert dense.takes_runs(spec.term_noise(), 8)
    runs = bake_texture(spec, grid)
    monkeypatch.setattr(dense, "takes_runs", lambda *args: False)
    rows = bake_texture(spec, grid)
    for channel, values in rows.channels.items():
        assert runs.channels[channel].tobytes() == values.tobytes(), channel


# bands within a row's 8 lanes (the runs look each colour up by band), past them (the hinges
# in a banded program), coordinates within [0, 1) (every row looked up) and past both ends
# (rows back on the hinges), and a vector field's runs (stucco)
@pytest.mark.parametrize("name,bands,amplitude", [("spotted", 8, 0.9), ("spotted", 1, 0.9), ("spotted", 5, 2.0),
                                                  ("spotted", 12, 0.9), ("stucco", 3, 0.9)])
def test_banded_runs_colour_as_the_rows_hinges(name, bands, amplitude, monkeypatch):
    """The runs of a banded ramp take each voxel's colour from its band's, made once a run
    (vb_band_colours): the row kernel's colours, which sum every segment's hinge, bit for bit."""
    from voxbake.bake import dense
    from voxbake.opencl.kernels import field_kernels
    from voxbake.opencl.runtime import get_runtime

    points = [[0.0, 0.9, 0.1, 0.1], [0.3, 1.0, 0.8, 0.1], [0.55, 0.1, 0.6, 0.2], [1.0, 0.6, 0.1, 0.7]]
    spec = TextureSpec.create(name, colormap=from_control_points(points, bands=bands), amplitude=amplitude,
                              frequency=6.0, seed=3)
    grid = Grid.from_bounds((-1.1, -0.9, -1.2), (-0.5, -0.6, 0.9), voxel_size=0.02)  # 30 x 15 x 105
    assert dense.takes_runs(spec.term_noise(), 8)
    runs_kernel = "vb_bake_texture_runs" + ("_vector" if spec.texture.vector_on_lattice else "")
    if not field_kernels(spec, get_runtime()).program.has_kernel(runs_kernel):
        pytest.skip("this device's texture programs have no runs (no shared-cell reads)")
    runs = bake_texture(spec, grid)
    coord = np.float32(0.5) + np.float32(0.5) * runs.channels["pattern"]
    inside = (coord >= 0) & (coord < 1)
    assert inside.all() if amplitude < 1 else 0.5 < inside.mean() < 1
    assert np.abs(runs.colour - evaluate(spec.colormap, coord)).max() <= 2e-6
    assert len(np.unique(runs.colour.reshape(-1, 3), axis=0)) >= min(bands, 4)
    monkeypatch.setattr(dense, "takes_runs", lambda *args: False)
    rows = bake_texture(spec, grid)
    for channel, values in rows.channels.items():
        assert runs.channels[channel].tobytes() == values.tobytes(), channel


@pytest.mark.parametrize("name", ["spotted", "bumpy"])
def test_gray_ramps_store_one_channel_thrice_with_the_same_bits(name, monkeypatch):
    """A ramp whose stops are gray (r = g = b) makes one channel of the colour and stores it as
    all three (VB_GRAY_RAMP): every channel the three-channel path's bits, in runs and rows,
    whole rows and the grid's short last rows, a vector texture's too, and the point lanes."""
    from voxbake.opencl import kernels
    from voxbake.opencl.runtime import get_runtime

    gray = from_control_points([[0.1, 0.2, 0.2, 0.2], [0.6, 0.9, 0.9, 0.9], [0.9, 0.3, 0.3, 0.3]])
    assert gray.gray and COLORMAPS["gray"].gray and not COLORMAPS["bozo"].gray
    above = float(np.nextafter(np.float32(0.2), np.float32(1)))
    assert not from_control_points([[0.1, 0.2, 0.2, above], [0.9, 1, 1, 1]]).gray
    # a stop's -0.0 is read as 0.0: the ramps are equal bit for bit, so one kept program serves both
    signed = from_control_points([[0.0, 0.5, 0.5, 0.5], [0.5, 0.0, -0.0, 0.0]])
    assert signed.gray and signed == from_control_points([[0.0, 0.5, 0.5, 0.5], [0.5, 0.0, 0.0, 0.0]])
    assert signed.device_stops().view(np.uint32).tolist() == \
        from_control_points([[0.0, 0.5, 0.5, 0.5], [0.5, 0.0, 0.0, 0.0]]).device_stops().view(np.uint32).tolist()
    spec = TextureSpec.create(name, colormap=gray, seed=4, amplitude=1.5)
    assert "VB_GRAY_RAMP" in kernels.field_kernels(spec, get_runtime()).program.defines
    grid = Grid.from_bounds((-1.1, -0.9, -1.2), (-0.5, -0.6, 0.9), voxel_size=0.02)  # 30 x 15 x 105
    gray_grid = bake_texture(spec, grid).channels
    gray_points = evaluate_field(PTS[:203], spec)
    assert np.array_equal(gray_grid["Cd"][..., 0], gray_grid["Cd"][..., 2])
    monkeypatch.setattr(Colormap, "gray", property(lambda self: False))
    monkeypatch.setattr(kernels, "_KERNELS", {})  # its kept programs were built with the flag
    assert "VB_GRAY_RAMP" not in spec.build_defines()
    assert "VB_GRAY_RAMP" not in kernels.field_kernels(spec, get_runtime()).program.defines
    for channel, values in bake_texture(spec, grid).channels.items():
        assert gray_grid[channel].tobytes() == values.tobytes(), channel
    for channel, values in evaluate_field(PTS[:203], spec).items():
        assert gray_points[channel].tobytes() == values.tobytes(), channel


def _brick_runs_here(spec) -> bool:
    from voxbake.opencl.kernels import field_kernels
    from voxbake.opencl.runtime import get_runtime

    kernels = field_kernels(spec, get_runtime(), row_width=8)
    vector = "_vector" if spec.texture.vector_on_lattice else ""
    return kernels.program.has_kernel("vb_bake_texture_brick_runs" + vector)


@pytest.mark.parametrize("name", ["wood", "fire", "stucco", "bozo"])  # bozo: colours by band
def test_texture_brick_runs_shade_the_brick_rows_texels(name, monkeypatch):
    """Sparse bakes of such textures take the bricks of a column on runs (vb_bake_texture_brick_runs;
    with a vector field from the term's gradient, vb_bake_texture_brick_runs_vector): every
    channel's tree the brick rows' bit for bit, over a column with gaps."""
    from voxbake.bake import dense, sparse
    from voxbake.bake.bricks import BrickSet, all_bricks

    grid = Grid.from_bounds((-0.15, -0.15, -0.2), (0.15, 0.15, 1.9), voxel_size=0.02)  # 15 x 15 x 105, fire lit
    spec = TextureSpec.create(name, seed=5, **({"time": 0.7} if name == "fire" else {}))
    assert dense.takes_runs(spec.term_noise(), 8)
    everything = all_bricks(grid)
    bricks = BrickSet(grid, everything.origins[np.arange(everything.count) % 4 != 2], "gaps")
    made = []
    monkeypatch.setattr(sparse, "_runs_buffer", lambda *args, _made=sparse._runs_buffer: made.append(1) or _made(*args))
    runs = sparse.bake_bricks(spec, bricks, batch_bricks=9).trees
    assert made or not _brick_runs_here(spec)  # the runs were baked, on devices that have them
    monkeypatch.setattr(dense, "takes_runs", lambda *args: False)
    rows = sparse.bake_bricks(spec, bricks, batch_bricks=9).trees
    for channel, tree in rows.grids.items():
        shape = grid.dims + ((3,) if rows.components[channel] == 3 else ())
        want, got = np.zeros(shape, np.float32), np.zeros(shape, np.float32)
        tree.copyToArray(want, ijk=(0, 0, 0))
        runs.grids[channel].copyToArray(got, ijk=(0, 0, 0))
        assert got.tobytes() == want.tobytes() and want.any(), channel
