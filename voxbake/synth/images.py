"""Exemplars and results as images: PNG/JPEG (Pillow) and EXR (OpenEXR) in, PNG/EXR out.

Images are float32 arrays [row, column, channel] with 1 (grey) or 3 (RGB) channels; 8- and
16-bit files map to [0, 1], EXR values are kept as they are. Alpha is dropped (synthesis works
on colour only). Outputs go through atomic_output: a failure leaves no file.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import OpenEXR

from voxbake.checks import check_path, check_text_path, finite_number, is_integer, real_field
from voxbake.errors import OutputError, ParameterError, not_a_file
from voxbake.extras import install_command, missing_extra
from voxbake.files.atomic import IncompleteFile, atomic_output, check_distinct, check_output_path
from voxbake.files.verify import check_exr_file, quiet_native_output
from voxbake.version import __version__

INPUT_SUFFIXES = (".png", ".jpg", ".jpeg", ".exr")
OUTPUT_SUFFIXES = (".png", ".exr")


def image_array(image, name: str = "exemplar", channels: tuple | None = None) -> np.ndarray:
    """An image given to a synthesis, (rows, columns) or (rows, columns, channels) of real
    numbers, as float32 (rows, columns, channels), with `channels` one of those counts; an
    empty image, NaN or inf (past float32's range too) refused (a NaN exemplar came back as an
    all-NaN image, or failed inside numpy's sampling)."""
    a = real_field(name, image, None)
    if a.ndim not in (2, 3) or (a.ndim == 3 and a.shape[2] == 0):
        raise ParameterError(f"{name}: an image is (rows, columns[, channels]), got an array of shape {a.shape}")
    if a.shape[0] == 0 or a.shape[1] == 0:  # an empty target failed in numpy after its warnings
        raise ParameterError(f"{name}: the image is empty ({a.shape[1]}x{a.shape[0]} pixels)")
    with np.errstate(over="ignore", invalid="ignore"):  # 1e39 is inf as float32: refused below
        a = a.astype(np.float32, copy=False)  # a float32 exemplar as it is
    if not np.isfinite(a).all():
        raise ParameterError(f"{name}: {int(np.count_nonzero(~np.isfinite(a))):,} pixel values are NaN or inf "
                             "(as float32)")
    a = a[:, :, None] if a.ndim == 2 else a
    if channels is not None and a.shape[2] not in channels:  # luminance needs grey or RGB
        raise ParameterError(f"{name}: {a.shape[2]} channels; give a grey or RGB image "
                             f"({' or '.join(map(str, channels))} channels)")
    return a


def check_value_range(image: np.ndarray, name: str, terms: int, what: str, dtype=np.float32) -> None:
    """Refuse values so far apart that a sum of `terms` of their squared differences, as the
    searches compute it in `dtype`, overflows (inf errors tie, and blocks were then picked at
    random): the widest difference d must keep terms * d^2 within dtype's largest number."""
    lo, hi = float(image.min()), float(image.max())
    limit = math.sqrt(float(np.finfo(dtype).max) / max(1, terms))
    if hi - lo > limit:
        raise ParameterError(f"{name}: values from {lo:.4g} to {hi:.4g} are too far apart: {what} sum {terms:,} "
                             f"squared differences in {np.dtype(dtype).name}, which overflows for a spread over "
                             f"{limit:.4g}; scale the image to a smaller range")


MAX_SEED = 2 ** 63 - 1  # OpenVDB stores the seed as int64 metadata (synth solid): one range for every method


def check_seed(seed, name: str = "seed") -> int:
    """A synthesis seed as an int: an integer (numpy's too) in 0 .. 2^63 - 1, what numpy's
    generators take (a negative one, a string or a float failed there in Python's words) and
    every output's metadata can store."""
    if not is_integer(seed) or not 0 <= seed <= MAX_SEED:
        raise ParameterError(f"{name} = {seed!r} must be an integer >= 0 and below 2^63 "
                             "(the 64-bit integer OpenVDB stores it as)")
    return int(seed)


MAX_IMAGE_PIXELS = 4096 * 4096  # an exemplar, source or target; a photograph of 16 megapixels
MAX_IMAGE_SIDE = math.isqrt(MAX_IMAGE_PIXELS)  # the side of the largest square image


def read_image(path, max_pixels: int | None = MAX_IMAGE_PIXELS) -> np.ndarray:
    """Read an exemplar: float32 (rows, columns, 1 or 3). Raises ParameterError naming the file
    when it is missing, unreadable, empty, not finite, or of more than `max_pixels` pixels
    (told from its header, before its pixels are decoded; None: any size, for reading back an
    output whose size was checked when it was asked for)."""
    path = check_path(path, "an image path")
    if not path.is_file():
        raise ParameterError(f"{path}: {not_a_file(path, 'image file')}")
    if path.stat().st_size == 0:
        raise ParameterError(f"{path}: the file is empty")
    suffix = path.suffix.lower()
    if suffix not in INPUT_SUFFIXES:
        raise ParameterError(f"{path}: unknown image format {suffix or '(none)'!r}; "
                             f"use {', '.join(INPUT_SUFFIXES)}")
    if suffix == ".exr":
        check_text_path(str(path), ParameterError)  # OpenEXR opens UTF-8 names only (Pillow any)
    image = _read_exr(path, max_pixels) if suffix == ".exr" else _read_pillow(path, max_pixels)
    if image.shape[0] == 0 or image.shape[1] == 0:
        raise ParameterError(f"{path}: the image is empty ({image.shape[1]}x{image.shape[0]} pixels)")
    if not np.isfinite(image).all():
        raise ParameterError(f"{path}: the image holds NaN or infinite values")
    return image


def _check_pixels(path: Path, width: int, height: int, max_pixels: int | None) -> None:
    if max_pixels is not None and width * height > max_pixels:
        raise ParameterError(f"{path}: {width} x {height} pixels is more than the {max_pixels:,} an image may "
                             "have here; downscale it")


def _pillow(path: Path, error: type[Exception]):
    """Pillow's Image module, imported when a PNG or JPEG (`path`) is read or written: it comes
    with the synth and render extras, and the commands that touch no such image run without it
    (the CLI's parser imports this module). Missing, it is `error` naming the extra."""
    try:
        from PIL import Image
    except ModuleNotFoundError as err:
        if missing_extra(err) is None:  # not Pillow itself missing (a damaged one): its own error
            raise
        raise error(f"{path}: a PNG or JPEG image needs Pillow, which voxbake's 'synth' extra installs: "
                    f"{install_command('synth')}") from None
    return Image


def _read_pillow(path: Path, max_pixels: int | None) -> np.ndarray:
    Image = _pillow(path, ParameterError)
    try:
        with warnings.catch_warnings():  # Pillow's own warning past 89 megapixels: the cap refuses first
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            im = Image.open(path)
    except (Image.UnidentifiedImageError, OSError, ValueError, Image.DecompressionBombError) as err:
        raise ParameterError(f"{path}: cannot read the image ({err})") from None
    with im:
        _check_pixels(path, im.width, im.height, max_pixels)  # from the header, before the pixels
        try:
            im.load()
            mode = im.mode
            if mode in ("1", "L", "LA", "P", "PA", "RGB", "RGBA", "CMYK", "YCbCr", "LAB", "HSV"):
                if mode in ("P", "PA"):
                    im = im.convert("RGBA")
                elif mode in ("LA",):
                    im = im.convert("L")
                elif mode not in ("L", "1"):
                    im = im.convert("RGB")
                array = np.asarray(im)
                scale = 1.0 if array.dtype == bool else 255.0
            else:  # I;16, I, F: 16-bit or float grey
                array = np.asarray(im)
                scale = 65535.0 if mode.startswith("I") else 1.0
        except (OSError, ValueError) as err:  # a damaged image, found as its pixels are decoded
            raise ParameterError(f"{path}: cannot read the image ({err})") from None
    array = array.astype(np.float32) / np.float32(scale)
    if array.ndim == 2:
        array = array[:, :, None]
    return np.ascontiguousarray(array[:, :, :3] if array.shape[2] >= 3 else array[:, :, :1])


def _read_exr(path: Path, max_pixels: int | None) -> np.ndarray:
    # OpenEXR prints its warnings and EXR_ERR_* lines for a damaged file itself (on fd 1 and 2):
    # silenced, so that the one line below is all the user sees
    try:
        with quiet_native_output():
            (x0, y0), (x1, y1) = OpenEXR.File(str(path), header_only=True).parts[0].header["dataWindow"]
    except (RuntimeError, OSError, ValueError, IndexError, KeyError) as err:
        raise ParameterError(f"{path}: cannot read the EXR image ({(str(err) or repr(err)).splitlines()[0]})") from None
    _check_pixels(path, int(x1) - int(x0) + 1, int(y1) - int(y0) + 1, max_pixels)  # before the pixels
    try:
        f = check_exr_file(path)  # silenced too; OpenEXR drops the parts it cannot read, so compared with the header
        channels = {name: c.pixels for name, c in f.parts[0].channels.items()}
    except IncompleteFile as err:
        raise ParameterError(f"{path}: cannot read the EXR image: the file is truncated or damaged ({err})") from None
    except (RuntimeError, OSError, ValueError, IndexError) as err:
        raise ParameterError(f"{path}: cannot read the EXR image ({err})") from None
    if all(n in channels for n in "RGB"):
        planes = [channels[n] for n in "RGB"]
    elif "Y" in channels:
        planes = [channels["Y"]]
    elif len(channels) >= 1:
        planes = [channels[sorted(channels)[0]]]
    else:
        raise ParameterError(f"{path}: the EXR image has no channels")
    if any(p.ndim != 2 for p in planes):
        raise ParameterError(f"{path}: EXR channels are not 2D images")
    return np.ascontiguousarray(np.stack(planes, axis=-1).astype(np.float32))


def check_image_output(path, inputs=()) -> Path:
    """Refuse, before any work, an output that is not .png/.exr, not writable, or one of the
    `inputs` (image paths) it would overwrite."""
    out = check_output_path(path, OUTPUT_SUFFIXES)
    check_distinct([out], inputs)
    return out


def to_uint8(image: np.ndarray) -> np.ndarray:
    """[0, 1] floats to 8 bits (clipped, rounded): what a PNG output holds."""
    return np.clip(np.rint(np.asarray(image, np.float64) * 255.0), 0, 255).astype(np.uint8)


def write_image(path, image: np.ndarray) -> Path:
    """Write (rows, columns[, 1 or 3]) as an 8-bit PNG (values clipped to [0, 1]) or a float32
    EXR (channels Y or R, G, B), atomically. Real, finite numbers only (NaN was written as it
    is to an EXR and as garbage to a PNG)."""
    path = check_image_output(path)
    image = real_field("image", image, None)  # strings and complex (its imaginary part dropped) refused
    with np.errstate(over="ignore", invalid="ignore"):  # past float32's range: inf, refused below
        image = image.astype(np.float32, copy=False)
    if image.ndim == 3 and image.shape[2] == 1:
        image = image[:, :, 0]
    if image.ndim not in (2, 3) or (image.ndim == 3 and image.shape[2] != 3):
        raise ParameterError(f"images are (rows, columns) or (rows, columns, 3), got {image.shape}")
    if image.size == 0:
        raise ParameterError(f"{path}: the image is empty ({image.shape[1]}x{image.shape[0]} pixels); "
                             "nothing was written")
    if not np.isfinite(image).all():
        bad = int(np.count_nonzero(~np.isfinite(image)))
        raise ParameterError(f"{path}: {bad:,} pixel values are NaN or inf (as float32); nothing was written")
    pillow = _pillow(path, OutputError) if path.suffix.lower() == ".png" else None  # before a temporary is made
    with atomic_output(path) as tmp:
        try:
            if pillow is not None:
                pillow.fromarray(to_uint8(image)).save(tmp, format="PNG")
            else:
                chans = ({"Y": np.ascontiguousarray(image)} if image.ndim == 2 else
                         {n: np.ascontiguousarray(image[:, :, c]) for c, n in enumerate("RGB")})
                header = {"compression": OpenEXR.ZIP_COMPRESSION, "voxbake:version": __version__}
                OpenEXR.File(header, chans).write(str(tmp))
        except (RuntimeError, OSError, ValueError) as err:  # the library names the temporary: name the path
            reason = err.strerror if isinstance(err, OSError) and err.strerror else str(err)
            reason = reason.replace(str(tmp), str(path))
            raise OutputError(f"{path}: writing failed ({reason})") from None
    return path


# Luminance and chroma: the NTSC YIQ transform Hertzmann et al. use (rows: Y, I, Q).
RGB_TO_YIQ = np.array([[0.299, 0.587, 0.114],
                       [0.595716, -0.274453, -0.321263],
                       [0.211456, -0.522591, 0.311135]])


def rgb_to_yiq(image: np.ndarray) -> np.ndarray:
    """(rows, columns, 3) RGB to YIQ; grey (rows, columns, 1) gives Y = grey, I = Q = 0."""
    image = np.asarray(image, np.float64)
    if image.shape[2] == 1:
        return np.concatenate([image, np.zeros(image.shape[:2] + (2,))], axis=2)
    return image @ RGB_TO_YIQ.T


def yiq_to_rgb(image: np.ndarray) -> np.ndarray:
    return np.asarray(image, np.float64) @ np.linalg.inv(RGB_TO_YIQ).T


def luminance(image: np.ndarray) -> np.ndarray:
    """Y of YIQ (rows, columns) float64; the grey value itself for one channel."""
    image = np.asarray(image, np.float64)
    return image[:, :, 0] if image.shape[2] == 1 else image @ RGB_TO_YIQ[0]


def downscale(image: np.ndarray, factor: float) -> np.ndarray:
    """An image shrunk by `factor` with anti-aliasing (skimage), for examples and tests."""
    from skimage.transform import rescale
    image = np.asarray(image, np.float32)
    if image.ndim == 2:
        image = image[:, :, None]
    out = rescale(image, 1.0 / factor, anti_aliasing=True, channel_axis=2, preserve_range=True)
    return np.ascontiguousarray(out.astype(np.float32))


# scikit-image's bundled photographs (grey or RGB, 8-bit): the ones it has without a download
PHOTOS = ("astronaut", "brick", "camera", "cat", "cell", "chelsea", "clock", "coffee", "coins", "grass", "gravel",
          "hubble_deep_field", "immunohistochemistry", "microaneurysms", "moon", "page", "retina", "rocket", "text")


def photo(name: str, factor: float = 1.0) -> np.ndarray:
    """A scikit-image bundled photograph (PHOTOS: brick, grass, gravel, coffee, ...) as a float
    image in [0, 1], downscaled by `factor` (>= 1); nothing is downloaded."""
    import skimage.data
    if not isinstance(name, str) or name not in PHOTOS:
        raise ParameterError(f"photo {name!r} is not one of scikit-image's bundled photographs: use one of "
                             f"{', '.join(PHOTOS)}")
    factor = finite_number("factor", factor)
    if factor < 1:
        raise ParameterError(f"factor = {factor!r} must be a number >= 1 (the photograph is downscaled by it)")
    image = getattr(skimage.data, name)()
    if factor > min(image.shape[:2]):
        raise ParameterError(f"factor = {factor!r} shrinks the {image.shape[1]}x{image.shape[0]} photograph "
                             f"{name!r} below one pixel; use at most {min(image.shape[:2])}")
    image = image.astype(np.float32) / 255.0
    return downscale(image, factor) if factor != 1 else (image[:, :, None] if image.ndim == 2 else image)
