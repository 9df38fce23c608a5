"""Texture synthesis refuses bad input with voxbake's own error and one clear line (a hostile-
input probe of the synthesis API and CLI): seeds past what a VDB stores, exemplar sizes and
resolutions past memory, a truncated EXR exemplar, arguments of the wrong kind, values whose
squared differences overflow, and the wording of two messages. Tiny sizes throughout."""

import warnings
from pathlib import Path

import numpy as np
import pytest

from voxbake.cli.main import main
from voxbake.domain.grid import Grid
from voxbake.errors import GridTooLargeError, OutputError, ParameterError
from voxbake.synth.analogy import check_analogy_inputs
from voxbake.synth.exemplar import read_exemplar, resize_exemplar
from voxbake.synth.images import MAX_SEED, PHOTOS, photo, read_image, write_image
from voxbake.synth.pixel import grow
from voxbake.synth.quilt import quilt
from voxbake.synth.solid import SolidSettings, SolidTexture, synthesize_solid, write_solid
from voxbake.synth.transfer import transfer

RNG = np.random.default_rng(0)
EX = RNG.random((16, 16, 3)).astype(np.float32)
TINY = SolidSettings(resolution=8, levels=1, iterations=1, neighbourhood=3)


def _one_line(captured, *words):
    """The one error line of a refused command (no traceback, nothing "unexpected")."""
    lines = [line for line in captured.err.strip().splitlines() if not line.startswith("usage:")]
    assert len(lines) == 1, captured.err
    assert "Traceback" not in captured.err and "unexpected" not in captured.err, captured.err
    for w in words:
        assert w in lines[0], lines[0]
    return lines[0]


def _refused(capsys, argv, code, *words):
    assert main([str(a) for a in argv]) == code
    return _one_line(capsys.readouterr(), *words)


@pytest.fixture
def ex_png(tmp_path):
    path = tmp_path / "in" / "ex.png"
    path.parent.mkdir()
    write_image(path, EX)
    return path


def _texture():
    return SolidTexture(RNG.random((4, 4, 4, 3)).astype(np.float32),
                        Grid.from_bounds((0.0, 0.0, 0.0), (1.0, 1.0, 1.0), resolution=4))


def _files(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.rglob("*") if p.is_file())


# 1. seeds outside what a VDB's int64 metadata stores, refused before any work or file

def test_synth_solid_refuses_a_seed_past_int64_before_any_work(tmp_path, capsys, ex_png):
    out = tmp_path / "so3"
    _refused(capsys, ["synth", "solid", ex_png, "--levels", "1", "--iterations", "1", "--res", "8",
                      "--seed", 2 ** 63, "-o", out / "a.exr", "-o", out / "a.vdb"], 1,
             f"seed = {2 ** 63}", ">= 0", "2^63")
    assert not out.exists()


@pytest.mark.parametrize("seed", [-1, 2 ** 63, 2 ** 70, "1", 1.5, None, True])
def test_solid_settings_refuse_a_seed_out_of_range_or_not_an_integer(seed):
    with pytest.raises(ParameterError, match=r"seed = .* must be an integer >= 0 and below 2\^63"):
        SolidSettings(seed=seed)


def test_solid_settings_take_the_largest_seed_and_numpy_scalars_as_python_numbers():
    s = SolidSettings(seed=np.int64(MAX_SEED), resolution=np.int32(8), size=np.float32(2.0),
                      pca_variance=np.float64(0.9), periodic=np.bool_(True))
    assert (s.seed, s.resolution, s.size, s.pca_variance, s.periodic) == (MAX_SEED, 8, 2.0, 0.9, True)
    assert type(s.seed) is int and type(s.size) is float and type(s.periodic) is bool
    with pytest.raises(ParameterError, match="size = .* must be a positive number"):
        SolidSettings(size=np.float32(0.0))
    with pytest.raises(ParameterError, match="periodic = 'no' must be True or False"):
        SolidSettings(periodic="no")


def test_write_solid_checks_its_metadata_before_writing_any_file(tmp_path):
    tex = _texture()
    with pytest.raises(ParameterError, match=r"parameters\['seed'\] = 18446744073709551616 must be an integer"):
        write_solid(tex, [tmp_path / "e.exr", tmp_path / "e.vdb"], {"seed": 2 ** 64})
    with pytest.raises(ParameterError, match="parameters: cannot be stored as JSON"):
        write_solid(tex, [tmp_path / "e.exr", tmp_path / "e.vdb"], {"where": tmp_path})
    with pytest.raises(ParameterError, match="cannot be stored as JSON"):
        write_solid(tex, [tmp_path / "e.exr", tmp_path / "e.vdb"], {"blur": float("nan")})
    assert _files(tmp_path) == []
    # numpy's values are stored as Python's
    written = write_solid(tex, [tmp_path / "e.exr", tmp_path / "e.vdb"], {"seed": np.int64(MAX_SEED)})
    assert [p.name for p in written] == ["e.exr", "e.vdb"]


@pytest.mark.parametrize("method", ["quilt", "grow", "transfer"])
@pytest.mark.parametrize("seed", [-1, "1", 1.5, 2 ** 63])
def test_synthesis_methods_refuse_a_bad_seed(method, seed):
    run = {"quilt": lambda: quilt(EX, 12, block=8, seed=seed),
           "grow": lambda: grow(EX, 4, window=5, seed=seed),
           "transfer": lambda: transfer(EX, EX[:8, :8], block=8, passes=1, seed=seed)}[method]
    with pytest.raises(ParameterError, match=r"seed = .* must be an integer >= 0 and below 2\^63"):
        run()


def test_synth_quilt_refuses_a_seed_past_int64(tmp_path, capsys, ex_png):
    _refused(capsys, ["synth", "quilt", ex_png, "--size", "12", "--block", "8", "--seed", 2 ** 63,
                      "-o", tmp_path / "q" / "q.png"], 1, "seed = 9223372036854775808", "2^63")
    assert not (tmp_path / "q").exists()


# 2. exemplar sizes and resolutions past memory, refused before work with advice that fits

def test_synth_solid_caps_the_exemplar_size_as_input_images_are(tmp_path, capsys, ex_png):
    _refused(capsys, ["synth", "solid", ex_png, "--levels", "1", "--iterations", "1", "--res", "8",
                      "--exemplar-size", "5000", "-o", tmp_path / "so" / "a.vdb"], 1,
             "exemplar size = 5000", "4..4096")
    assert not (tmp_path / "so").exists()
    for bad in (5000, 3, None, 8.5, "64"):
        with pytest.raises(ParameterError, match="exemplar size = .* must be a whole number of pixels in 4..4096"):
            resize_exemplar(EX, bad)
    assert resize_exemplar(EX, np.int64(8)).shape == (8, 8, 3)


def test_solid_exemplar_past_host_memory_is_refused_with_synth_solid_advice(monkeypatch, runtime):
    from voxbake.opencl import memory

    monkeypatch.setattr(memory, "host_available_bytes", lambda: 1 << 20)  # 1 MiB
    with pytest.raises(GridTooLargeError, match=r"16x16 exemplar's .* windows needs about .* more than the available "
                                                r"host memory .*--exemplar-size") as err:
        synthesize_solid(EX, TINY, runtime=runtime)
    assert "sparse" not in str(err.value)


def test_synth_solid_resolution_past_memory_advises_a_smaller_res(tmp_path, capsys, ex_png):
    line = _refused(capsys, ["synth", "solid", ex_png, "--levels", "1", "--iterations", "1", "--res", "100000",
                             "-o", tmp_path / "so" / "a.vdb"], 1,
                    "a solid of 100000^3 voxels", "use a smaller resolution (synth solid --res)")
    assert "sparse" not in line and "streamed" not in line and "dense bake" not in line
    assert not (tmp_path / "so").exists()
    with pytest.raises(ParameterError, match=r"resolution = 10000000 must be an integer in \[1, 1048576\]"):
        SolidSettings(resolution=10 ** 7)


# 3. a truncated EXR exemplar: one line naming it, nothing from OpenEXR itself

def test_a_truncated_exr_exemplar_is_one_line(tmp_path, capfd):
    good = tmp_path / "good.exr"
    write_image(good, EX)
    data = good.read_bytes()
    trunc = tmp_path / "trunc.exr"
    trunc.write_bytes(data[:len(data) // 2])
    capfd.readouterr()
    argv = ["synth", "quilt", str(trunc), "--size", "16", "--block", "8", "-o", str(tmp_path / "eq" / "t.png")]
    assert main(argv) == 1
    captured = capfd.readouterr()  # fd 1 and 2: OpenEXR's C++ printed its warning and EXR_ERR_ lines there
    assert captured.out == ""
    _one_line(captured, str(trunc), "truncated or damaged")
    assert "EXR_ERR" not in captured.err and "list index" not in captured.err
    assert not (tmp_path / "eq").exists()
    with pytest.raises(ParameterError, match="trunc.exr: cannot read the EXR image: the file is truncated or damaged"):
        read_image(trunc)


# 4. bare exceptions of the synthesis API are ParameterError (or OutputError) with a message

@pytest.mark.parametrize("call,words", [
    (lambda: quilt(EX, 12, block=8, runtime="cpu"), "runtime = 'cpu' must be a Runtime"),
    (lambda: grow(EX, 4, window=5, runtime="cpu"), "runtime = 'cpu' must be a Runtime"),
    (lambda: synthesize_solid(EX, TINY, runtime="cpu"), "runtime = 'cpu' must be a Runtime"),
    (lambda: synthesize_solid(EX, {"resolution": 8}), "settings = {'resolution': 8} must be a SolidSettings"),
    (lambda: synthesize_solid(EX, TINY, on_iteration=3), "on_iteration = 3 must be a function"),
    (lambda: transfer(EX, np.zeros((0, 5, 3)), block=8), "target: the image is empty (5x0 pixels)"),
    (lambda: quilt(np.zeros((16, 0)), 12, block=8), "exemplar: the image is empty"),
    (lambda: read_image(None), "an image path must be a str or os.PathLike of one, got NoneType"),
    (lambda: read_exemplar(None), "an image path must be a str or os.PathLike of one, got NoneType"),
    (lambda: read_image(b"ex.png"), "got bytes"),
    (lambda: photo("bogus"), "photo 'bogus' is not one of scikit-image's bundled photographs: use one of astronaut"),
    (lambda: photo("astronaut", factor=0), "factor = 0.0 must be a number >= 1"),
    (lambda: photo("brick", factor=float("nan")), "factor = nan must be a finite number"),
    (lambda: photo("page", factor=1000), "below one pixel"),
])
def test_synthesis_api_refuses_bad_arguments_by_name(call, words):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # refused before numpy warns
        with pytest.raises(ParameterError) as err:
            call()
    assert words in str(err.value)


def test_every_listed_photo_is_a_bundled_grey_or_rgb_photograph():
    for name in PHOTOS:  # offline here: a name scikit-image would download fails
        image = photo(name)
        assert image.dtype == np.float32 and image.ndim == 3 and image.shape[2] in (1, 3), name
        assert 0.0 <= image.min() and image.max() <= 1.0, name
    assert photo("microaneurysms", factor=2).shape == (51, 51, 1)


@pytest.mark.parametrize("image,words", [
    ("abc", "image must be real numbers, got an array of <U3"),
    (np.ones((4, 4, 3), complex), "image must be real numbers, got an array of complex128"),
    (np.full((4, 4, 3), np.nan), "48 pixel values are NaN or inf (as float32); nothing was written"),
    (np.full((4, 4), 1e39), "16 pixel values are NaN or inf (as float32)"),
])
@pytest.mark.parametrize("suffix", [".png", ".exr"])
def test_write_image_refuses_what_it_cannot_write_exactly(tmp_path, image, words, suffix):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no ComplexWarning, no cast warning
        with pytest.raises(ParameterError) as err:
            write_image(tmp_path / f"w{suffix}", image)
    assert words in str(err.value)
    assert _files(tmp_path) == []


def test_write_solid_takes_one_path_and_refuses_duplicates_and_non_textures(tmp_path):
    tex = _texture()
    assert write_solid(tex, str(tmp_path / "ws" / "a.vdb")) == [tmp_path / "ws" / "a.vdb"]
    assert write_solid(tex, tmp_path / "ws" / "p.exr") == [tmp_path / "ws" / "p.exr"]
    with pytest.raises(OutputError, match="b.vdb: given twice as an output"):
        write_solid(tex, [tmp_path / "b.vdb", str(tmp_path / "b.vdb")])
    with pytest.raises(OutputError, match="must be an output path or a non-empty list of them"):
        write_solid(tex, [])
    with pytest.raises(OutputError, match="must be an output path or a non-empty list of them"):
        write_solid(tex, None)
    with pytest.raises(ParameterError, match="texture must be a SolidTexture .*got NoneType"):
        write_solid(None, [tmp_path / "c.vdb"])
    bad = _texture()
    bad.colour[0, 0, 0, 0] = np.nan
    with pytest.raises(ParameterError, match="texture: 1 colour values are NaN or inf .*nothing was written"):
        write_solid(bad, [tmp_path / "d.exr", tmp_path / "d.vdb"])
    assert _files(tmp_path) == ["a.vdb", "p.exr"]


# 5. values whose squared differences overflow the float32 sums of the searches

def test_quilt_refuses_values_whose_squared_differences_overflow_float32():
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # was: overflow encountered in square, then random blocks
        with pytest.raises(ParameterError, match=r"exemplar: values from .* to .* are too far apart: 8x8 blocks "
                                                 r"sum 192 squared differences in float32, which overflows"):
            quilt(EX * 1e30, 12, block=8)
        with pytest.raises(ParameterError, match="too far apart: 5x5 windows sum 75 squared differences"):
            grow(EX * 1e30, 4, window=5)
        with pytest.raises(ParameterError, match="source: values .* too far apart: 8x8 blocks sum 448"):
            transfer(EX * 1e30, EX[:8, :8], block=8, passes=1)
        with pytest.raises(ParameterError, match="pixel values are NaN or inf"):
            quilt(EX.astype(np.float64) * 1e39, 12, block=8)  # inf as float32


def test_quilt_takes_wide_but_safe_values(runtime):
    r = quilt(EX * 1e15 - 5e14, 12, block=8, runtime=runtime)  # 8x8x3 squares of 1e15: 2e32, within float32
    assert np.isfinite(r.image).all() and r.image.shape == (12, 12, 3)


# 6. wording: the analogy's level range, the transfer's source named as such

def test_analogy_names_the_most_levels_it_can_use(tmp_path, capsys):
    small = RNG.random((5, 5, 3)).astype(np.float32)
    with pytest.raises(ParameterError) as err:
        check_analogy_inputs(small, small, small, 0.5, 2)
    assert "use at most 1 level" in str(err.value) and "1-1" not in str(err.value)
    with pytest.raises(ParameterError, match=r"levels = 4 shrinks the smallest side \(16 pixels\) below 3 pixels; "
                                             r"use at most 3 levels$"):
        check_analogy_inputs(EX, EX, EX, 0.5, 4)
    paths = []
    for name in ("a", "ap", "b"):
        paths.append(tmp_path / f"{name}.png")
        write_image(paths[-1], small)
    line = _refused(capsys, ["synth", "analogy", *paths, "--levels", "2", "-o", tmp_path / "out.png"], 1,
                    "levels = 2", "use at most 1 level")
    assert "1-1" not in line
    assert not (tmp_path / "out.png").exists()


def test_transfer_calls_a_small_source_the_source():
    with pytest.raises(ParameterError, match=r"^the source \(6x6 pixels\) is smaller than the block \(8x8\)$"):
        transfer(EX[:6, :6], EX, block=8, passes=1)


@pytest.mark.parametrize("passes", [None, "2", 0, 9, 2.5])
def test_transfer_passes_must_be_a_whole_number_in_range(passes):
    from voxbake.synth.transfer import transfer

    with pytest.raises(ParameterError, match=r"passes = .* must be a whole number in 1\.\.8"):
        transfer(EX, EX, block=8, passes=passes)


@pytest.mark.parametrize("scale", [1e30, 1e38])
def test_analogy_refuses_luminances_whose_squared_distances_overflow(scale):
    """Every feature distance came out inf: one source pixel everywhere (device), or Python's
    error (numpy)."""
    from voxbake.synth.analogy import analogy

    with pytest.raises(ParameterError, match=r"too far apart: the analogy's feature distances sum 55 squared"):
        analogy(EX * scale, EX * scale, EX * scale, levels=1)
