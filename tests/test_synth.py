"""Texture synthesis from exemplars: searches against numpy brute force, quilting invariants
(copied pixels, seam errors), transfer and analogy quality bounds, determinism, bad input and
the CLI. Photographs are scikit-image's bundled ones, downscaled (nothing is downloaded)."""

import itertools
import json

import numpy as np
import pytest
from numpy.lib.stride_tricks import sliding_window_view
from scipy import ndimage

from voxbake.cli.main import main
from voxbake.errors import ParameterError
from voxbake.synth import analogy as an
from voxbake.synth.images import photo, read_image, to_uint8, write_image
from voxbake.synth.pixel import grow
from voxbake.synth.quilt import cut_mask, min_cut_path, quilt, seam_error
from voxbake.synth.search import NumpyVectorSearch, NumpyWindowSearch, VectorSearch, WindowSearch
from voxbake.synth.transfer import correlation, correspondence, transfer


def psnr(x, y):
    return 10 * np.log10(1.0 / np.mean((np.asarray(x, np.float64) - np.asarray(y, np.float64)) ** 2))


def blur(x):
    return ndimage.gaussian_filter(x, 1.5)


@pytest.fixture(scope="module")
def brick():
    return to_uint8(photo("brick", 8)) / np.float32(255)  # 64x64 grey, 8-bit as a PNG exemplar


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("synth")
    paths = {"brick": d / "brick.png", "gravel": d / "gravel.png", "coffee": d / "coffee.jpg"}
    write_image(paths["brick"], photo("brick", 8))
    write_image(paths["gravel"], photo("gravel", 8))
    from PIL import Image
    Image.fromarray(to_uint8(photo("coffee", 8))).save(paths["coffee"], quality=95)
    return paths


# --- searches: device against an independent float64 numpy brute force ----------------------

@pytest.mark.parametrize("channels", [1, 3, 7])
def test_window_search_equals_numpy_brute_force(runtime, channels):
    rng = np.random.default_rng(channels)
    ex = rng.random((37, 45, channels), dtype=np.float32)
    h, w = 7, 9
    query = rng.random((h, w, channels), dtype=np.float32)
    weights = rng.random((h, w, channels)).astype(np.float32) * (rng.random((h, w, 1)) > 0.4)
    windows = sliding_window_view(ex.astype(np.float64), (h, w), axis=(0, 1))  # (i, j, C, h, w)
    brute = (np.moveaxis(weights, 2, 0) * (windows - np.moveaxis(query, 2, 0)) ** 2).sum(axis=(2, 3, 4))
    search = WindowSearch(ex, (h, w), runtime)
    errors = search.errors(query, weights)
    assert errors.shape == (37 - h + 1, 45 - w + 1)
    np.testing.assert_allclose(errors, brute, rtol=2e-5, atol=1e-6)
    i, j, e = search.best(query, weights)
    assert (i, j) == np.unravel_index(np.argmin(brute), brute.shape)
    assert e == pytest.approx(brute.min(), rel=1e-5)
    # the numpy twin sums in the device's order (without its fma)
    np.testing.assert_allclose(NumpyWindowSearch(ex, (h, w)).errors(query, weights), errors, rtol=1e-5, atol=1e-6)


def test_window_search_finds_an_exact_copy(runtime, brick):
    search = WindowSearch(brick, (11, 11), runtime)
    mask = np.zeros((11, 11), np.float32)
    mask[:4] = 1  # only the top rows known, as in quilting's overlap
    i, j, e = search.best(brick[20:31, 33:44], mask)
    assert (i, j, e) == (20, 33, 0.0)


@pytest.mark.parametrize("masked", [False, True])
def test_vector_search_equals_numpy_brute_force(runtime, masked):
    rng = np.random.default_rng(5)
    cands = rng.random((1003, 41), dtype=np.float32)  # not a multiple of the run or query block
    queries = rng.random((19, 41), dtype=np.float32)
    weights = rng.random(41, dtype=np.float32)
    mask = (rng.random((19, 41)) > 0.3).astype(np.float32) if masked else np.ones((19, 41), np.float32)
    brute = ((weights * mask)[:, None, :].astype(np.float64) * (cands[None] - queries[:, None]) ** 2).sum(axis=2)
    vs = VectorSearch(cands, weights, runtime)
    np.testing.assert_allclose(vs.errors(queries, mask if masked else None), brute, rtol=2e-5)
    index, error = vs.best(queries, mask if masked else None)
    assert np.array_equal(index, brute.argmin(axis=1))
    np.testing.assert_allclose(error, brute.min(axis=1), rtol=2e-5)
    np.testing.assert_allclose(NumpyVectorSearch(cands, weights).best(queries, mask)[1], error, rtol=2e-5)
    # an exact copy among the candidates is found at zero error, lowest index on ties
    dup = np.concatenate([cands, cands[:3]])
    index, error = VectorSearch(dup, runtime=runtime).best(cands[[2, 700]])
    assert index.tolist() == [2, 700] and error.tolist() == [0.0, 0.0]


# --- quilting --------------------------------------------------------------------------------

def test_min_cut_path_is_the_cheapest_connected_path():
    rng = np.random.default_rng(3)
    for _ in range(20):
        e = rng.random((5, 4))
        best = min((sum(e[r, c] for r, c in enumerate(p)), p)
                   for p in itertools.product(range(4), repeat=5) if all(abs(a - b) <= 1 for a, b in zip(p, p[1:])))
        path = min_cut_path(e)
        assert e[np.arange(5), path].sum() == pytest.approx(best[0])


def test_cut_mask_follows_a_seam_of_agreement():
    old = np.zeros((8, 8, 1), np.float32)
    new = np.ones((8, 8, 1), np.float32)
    new[:, 2, 0] = 0.0  # old and new agree along column 2 of the left overlap
    take = cut_mask(old, new, left=4, top=0, right=0, bottom=0)
    assert take[:, :2].sum() == 0 and take[:, 2:].all()


def test_quilted_pixels_are_exemplar_pixels_and_cuts_lower_seams(tmp_path, brick, runtime):
    r = quilt(brick, (90, 110), block=16, overlap=3, seed=4, compare=True, runtime=runtime)
    assert r.image.shape == (90, 110, 1)
    assert np.array_equal(r.image, brick[r.source[..., 0], r.source[..., 1]])
    out = write_image(tmp_path / "q.png", r.image)
    written, exemplar = to_uint8(read_image(out)), to_uint8(brick)
    assert np.isin(written.ravel(), np.unique(exemplar)).all()
    assert r.seam_error < r.seam_error_no_cut < r.seam_error_random
    assert r.seam_error == pytest.approx(seam_error(read_image(out), r.label, r.source, brick), rel=1e-12)


def test_tileable_output_wraps_round(brick, runtime):
    r = quilt(brick, (80, 72), block=16, overlap=3, seed=1, tileable=True, compare=True, runtime=runtime)
    plain = quilt(brick, (80, 72), block=16, overlap=3, seed=1, runtime=runtime)
    for axis, step in ((0, (1, 0)), (1, (0, 1))):
        same = np.take(r.label, -1, axis=axis) == np.take(r.label, 0, axis=axis)
        # blocks continue across the edge: mostly the same block there, its pixels exemplar
        # neighbours (the next pixel of the exemplar), as anywhere inside a block
        assert same.mean() > 0.5
        step_across = np.take(r.source, 0, axis=axis) - np.take(r.source, -1, axis=axis)
        assert (step_across[same] == step).all()
        assert not (np.take(plain.label, -1, axis=axis) == np.take(plain.label, 0, axis=axis)).any()
    assert r.seam_error < r.seam_error_random  # both count the pairs across the wrap


def test_quilting_is_deterministic(brick, runtime):
    a = quilt(brick, 60, block=12, seed=9, runtime=runtime).image
    assert np.array_equal(a, quilt(brick, 60, block=12, seed=9, runtime=runtime).image)
    assert not np.array_equal(a, quilt(brick, 60, block=12, seed=10, runtime=runtime).image)


def test_quilting_device_and_numpy_backends_agree(brick, runtime):
    a = quilt(brick, 50, block=12, seed=2, runtime=runtime)
    b = quilt(brick, 50, block=12, seed=2, backend="numpy")
    assert a.blocks == b.blocks and np.array_equal(a.image, b.image)


# --- Efros-Leung ---------------------------------------------------------------------------

def test_pixel_growth_copies_exemplar_pixels_deterministically(brick, runtime):
    small = brick[:40, :40]
    r = grow(small, 20, window=7, seed=3, runtime=runtime)
    assert np.array_equal(r.image, small[r.source[..., 0], r.source[..., 1]])
    assert r.searches == 20 * 20 - 9  # every pixel but the 3x3 seed
    assert np.array_equal(r.image, grow(small, 20, window=7, seed=3, runtime=runtime).image)
    # neighbourhoods match: a neighbour's best match continues the exemplar, so most
    # neighbouring output pixels copy neighbouring exemplar pixels (measured 0.57-1.0 for brick
    # and gravel, seeds 0-3); random choices would give about 1 / 34^2
    for axis, step in ((1, (0, 1)), (0, (1, 0))):
        assert (np.diff(r.source, axis=axis) == step).all(axis=-1).mean() > 0.4


# --- texture transfer ------------------------------------------------------------------------

def test_transfer_follows_the_target(runtime):
    # measured at these sizes: r = 0.80-0.91 (gravel, grass, brick sources, seeds 0-2), while
    # plain quilting of the same source correlates |r| <= 0.27 with the target; 0.6 lies between
    source, target = photo("gravel", 6), photo("coffee", 8)
    r = transfer(source, target, block=12, seed=0, runtime=runtime)
    assert r.image.shape == target.shape[:2] + (1,)
    assert [p[0] for p in r.passes] == [12, 8, 5]
    assert [round(p[2], 2) for p in r.passes] == [0.1, 0.5, 0.9]
    assert r.correlation > 0.6
    control = quilt(source, target.shape[:2], block=12, seed=0, runtime=runtime).image
    assert abs(correlation(correspondence(control, 2.0), correspondence(target, 2.0))) < 0.4
    assert np.array_equal(r.image, transfer(source, target, block=12, seed=0, runtime=runtime).image)


# --- image analogies -------------------------------------------------------------------------

@pytest.fixture(scope="module")
def pair():
    return photo("gravel", 10.67)[..., 0], photo("grass", 10.67)[..., 0]  # 48x48 each


def test_analogy_learns_a_blur(pair, runtime):
    # measured (48x48, 2 levels, kappa 0.5): 39.9-44.9 dB for four pairs of the photographs;
    # B itself (no filter) scores 26-28 dB against blur(B). Bound: 36 dB and 8 dB over B.
    a, b = pair
    r = an.analogy(a, blur(a), b, runtime=runtime)
    assert r.levels == 2
    assert psnr(r.luminance, blur(b)) > max(36.0, psnr(b, blur(b)) + 8.0)


def test_analogy_identity_reproduces_b(pair, runtime):
    a, b = pair
    exact = an.analogy(a, a, a, runtime=runtime)  # B = A: every feature has an exact match
    assert np.array_equal(exact.luminance, a.astype(np.float32))
    # B from another photograph: measured 28-32 dB (four pairs); a bound of 25 dB
    r = an.analogy(a, a, b, runtime=runtime)
    assert psnr(r.luminance, b) > 25.0


def test_analogy_device_equals_numpy(pair, runtime):
    a, b = (x[:24, :28] for x in pair)
    d = an.analogy(a, blur(a), b[:20], levels=2, runtime=runtime)
    n = an.analogy(a, blur(a), b[:20], levels=2, backend="numpy")
    assert np.array_equal(d.source, n.source) and np.array_equal(d.luminance, n.luminance)
    assert d.coherent_fraction == n.coherent_fraction


def test_analogy_keeps_b_chroma(pair, runtime):
    a = pair[0]
    b = photo("coffee", 12)  # colour B
    r = an.analogy(a, blur(a), b, levels=1, runtime=runtime)
    from voxbake.synth.images import rgb_to_yiq
    np.testing.assert_allclose(rgb_to_yiq(r.image)[..., 1:], rgb_to_yiq(b)[..., 1:], atol=1e-5)
    np.testing.assert_allclose(rgb_to_yiq(r.image)[..., 0], r.luminance, atol=1e-5)


def test_wavefronts_respect_the_causal_neighbourhood():
    order, starts = an.wavefronts(7, 9)
    wave = np.empty(63, int)
    for t in range(len(starts) - 1):
        wave[order[starts[t]:starts[t + 1]]] = t
    for q in range(63):
        r, c = divmod(q, 9)
        for dy, dx in an.CAUSAL:
            if 0 <= r + dy < 7 and 0 <= c + dx < 9:
                assert wave[(r + dy) * 9 + c + dx] < wave[q]


# --- images ----------------------------------------------------------------------------------

def test_image_round_trips(tmp_path):
    rng = np.random.default_rng(1)
    rgb = rng.random((5, 7, 3), dtype=np.float32) * 4 - 1
    assert np.array_equal(read_image(write_image(tmp_path / "a.exr", rgb)), rgb)
    grey = rng.random((6, 4), dtype=np.float32)
    assert np.array_equal(read_image(write_image(tmp_path / "g.exr", grey)), grey[..., None])
    png = read_image(write_image(tmp_path / "a.png", rgb))
    assert np.array_equal(png, to_uint8(rgb) / np.float32(255))
    from PIL import Image
    Image.fromarray((np.arange(12, dtype=np.uint16).reshape(3, 4) * 5000)).save(tmp_path / "d.png")
    assert read_image(tmp_path / "d.png")[2, 3, 0] == pytest.approx(55000 / 65535)


# --- command line ----------------------------------------------------------------------------

def test_cli_quilt_json_and_written_image(files, tmp_path, capsys):
    out = tmp_path / "wall.png"
    argv = ["synth", "quilt", str(files["brick"]), "--size", "96x80", "--block", "16", "--overlap", "3",
            "-o", str(out), "--json", "--seed", "2"]
    assert main(argv) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["output"] == str(out) and report["size"] == [96, 80]
    assert report["seam_error_min_cut"] < report["seam_error_no_cut"] < report["seam_error_random"]
    img = read_image(out)
    assert img.shape == (80, 96, 1)
    api = quilt(read_image(files["brick"]), "96x80", block=16, overlap=3, seed=2)
    assert np.array_equal(img, api.image)  # the CLI is the API
    assert np.isin(to_uint8(img), to_uint8(read_image(files["brick"]))).all()


def test_cli_other_methods(files, tmp_path, capsys):
    runs = [
        ["pixel", str(files["gravel"]), "--size", "16", "--window", "7", "-o", str(tmp_path / "p.png")],
        ["transfer", str(files["gravel"]), str(files["coffee"]), "--block", "12", "-o", str(tmp_path / "t.exr")],
        ["analogy", str(files["gravel"]), str(files["gravel"]), str(files["coffee"]), "--levels", "1",
         "-o", str(tmp_path / "a.png")],
    ]
    for argv in runs:
        assert main(["synth", *argv, "--json", "-q"]) == 0, argv
        report = json.loads(capsys.readouterr().out)
        assert read_image(report["output"]).shape[:2] == tuple(report["size"][::-1])
    assert json.loads(json.dumps(report))["levels"] == 1
    assert main(["synth", *runs[1][:-2], "-o", str(tmp_path / "t2.png"), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["correlation"] > 0.5


@pytest.mark.parametrize("command", [["synth"], ["synth", "pixel"], ["synth", "quilt"], ["synth", "transfer"],
                                     ["synth", "analogy"]])
def test_help_has_examples(command, capsys):
    with pytest.raises(SystemExit) as exit_:
        main(command + ["--help"])
    assert exit_.value.code == 0
    assert "examples:" in capsys.readouterr().out


def bad_cases(files, tmp):
    empty = tmp / "empty.png"
    empty.write_bytes(b"")
    junk = tmp / "junk.png"
    junk.write_bytes(b"not a png at all")
    big = tmp / "big.png"
    write_image(big, photo("gravel", 4))
    b, g = str(files["brick"]), str(files["gravel"])
    return [
        (["quilt", b, "--block", "80"], "is smaller than the block"),
        (["quilt", b, "--block", "2"], "block = 2 must be"),
        (["quilt", b, "--block", "16", "--overlap", "9"], "overlap = 9 is outside [1, 8]"),
        (["quilt", b, "--overlap", "0"], "overlap = 0 is outside"),
        (["quilt", b, "--tolerance", "-1"], "tolerance = -1.0 is outside"),
        (["quilt", b, "--size", "0"], "output size"),
        (["quilt", str(empty)], "the file is empty"),
        (["quilt", str(junk)], "cannot read the image"),
        (["quilt", str(tmp / "missing.png")], "no such image file"),
        (["pixel", b, "--window", "8"], "window = 8 must be an odd"),
        (["transfer", g, b, "--passes", "9"], "passes = 9 must be a whole number in 1..8"),
        (["transfer", g, b, "--block", "6", "--passes", "4"], "shrink the block 6"),
        (["analogy", g, str(big), b], "must be the same size"),
        (["analogy", g, g, b, "--kappa", "-2"], "kappa = -2.0 is outside"),
        (["analogy", g, g, b, "--levels", "9"], "levels = 9 is outside"),
    ]


def test_bad_input_one_message_nothing_written(files, tmp_path, capsys):
    for args, message in bad_cases(files, tmp_path):
        out = tmp_path / "out" / "never.png"
        assert main(["synth", *args, "-o", str(out)]) == 1, args
        err = capsys.readouterr().err.strip()
        assert message in err and len(err.splitlines()) == 1, (args, err)
        assert not (tmp_path / "out").exists()
    assert main(["synth", "quilt", str(files["brick"]), "-o", str(tmp_path / "x.jpg")]) == 1
    assert "unknown output format '.jpg'" in capsys.readouterr().err


def test_api_refuses_bad_sizes(brick):
    with pytest.raises(ParameterError, match="tileable output needs at least two blocks"):
        quilt(brick, 20, block=16, overlap=3, tileable=True)
    with pytest.raises(ParameterError, match="A .* and A' .* must be the same size"):
        an.analogy(brick, brick[:30], brick)
