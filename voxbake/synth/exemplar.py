"""Exemplar images for solid synthesis: reading, checks, colour encoding and pyramids.

An exemplar is float32 [row, column, 3] in [0, 1], in the image's own encoding (sRGB for the
8- and 16-bit files images come in); grey images are repeated into the three channels and an
alpha channel is dropped. Synthesis runs in that encoding, where distances follow what the eye
sees; `srgb_to_linear` turns the result into the linear RGB written as `Cd`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from voxbake.errors import ParameterError

MIN_SIDE = 4


def as_exemplar(image, name: str = "exemplar") -> np.ndarray:
    """An image array ([row, column] grey or [row, column, 3|4]; integers are scaled by their
    type's maximum, floats must lie in [0, 1]) as float32 [row, column, 3] in [0, 1]."""
    a = np.asarray(image)
    if a.ndim == 3 and a.shape[2] in (2, 4):
        a = a[..., :-1]  # drop alpha (grey + alpha, RGB + alpha)
    if a.ndim == 3 and a.shape[2] == 1:
        a = a[..., 0]
    if a.ndim == 2:
        a = np.repeat(a[..., None], 3, axis=2)
    if a.ndim != 3 or a.shape[2] != 3:
        raise ParameterError(f"{name}: an image must be grey, RGB or RGBA, got an array of shape {a.shape}")
    if min(a.shape[:2]) < MIN_SIDE:
        raise ParameterError(f"{name}: {a.shape[1]}x{a.shape[0]} pixels is too small (at least "
                             f"{MIN_SIDE} pixels a side)")
    if np.issubdtype(a.dtype, np.integer):
        out = a.astype(np.float32) / np.float32(np.iinfo(a.dtype).max)
    elif np.issubdtype(a.dtype, np.floating):
        out = a.astype(np.float32)
        if not np.isfinite(out).all() or out.min() < 0.0 or out.max() > 1.0:
            raise ParameterError(f"{name}: float pixel values must be finite and in [0, 1], got "
                                 f"[{np.nanmin(out):.4g}, {np.nanmax(out):.4g}]")
    elif a.dtype == bool:
        out = a.astype(np.float32)
    else:
        raise ParameterError(f"{name}: pixels of type {a.dtype} are not an image")
    return np.ascontiguousarray(out)


def read_exemplar(path) -> np.ndarray:
    """Read an image file (PNG, JPEG through Pillow; EXR, whose linear values are encoded to
    sRGB here, the space synthesis runs in) as an exemplar (see as_exemplar)."""
    from voxbake.synth.images import read_image

    image = read_image(path)  # one clear ParameterError for a missing, empty or unreadable file
    if Path(path).suffix.lower() == ".exr":
        if image.min() < 0.0 or image.max() > 1.0:
            raise ParameterError(f"{path}: EXR exemplar values must lie in [0, 1] (linear colour), got "
                                 f"[{image.min():.4g}, {image.max():.4g}]")
        image = linear_to_srgb(image)
    return as_exemplar(image, str(path))


def check_exemplar_size(longest) -> int:
    """The longer side resize_exemplar is asked for, as an int: a whole number of pixels from
    MIN_SIDE up to the side of the largest input image (5000 pixels a side ended in a
    MemoryError of 27 GiB in the PCA, after the reading)."""
    from voxbake.checks import is_integer
    from voxbake.synth.images import MAX_IMAGE_SIDE

    if not is_integer(longest) or not MIN_SIDE <= longest <= MAX_IMAGE_SIDE:
        raise ParameterError(f"exemplar size = {longest!r} must be a whole number of pixels in "
                             f"{MIN_SIDE}..{MAX_IMAGE_SIDE} (the longest side an input image may have)")
    return int(longest)


def resize_exemplar(image: np.ndarray, longest: int) -> np.ndarray:
    """`image` (as as_exemplar takes it) scaled so that its longer side has `longest` pixels
    (anti-aliased), at most the side of the largest input image (MAX_IMAGE_SIDE)."""
    from skimage.transform import resize

    longest = check_exemplar_size(longest)
    image = as_exemplar(image)
    rows, cols = image.shape[:2]
    scale = longest / max(rows, cols)
    shape = (max(MIN_SIDE, round(rows * scale)), max(MIN_SIDE, round(cols * scale)))
    out = resize(image, shape, order=1, anti_aliasing=scale < 1, preserve_range=True)
    return np.ascontiguousarray(np.clip(out, 0, 1), dtype=np.float32)


def pyramid(image: np.ndarray, levels: int) -> list[np.ndarray]:
    """Gaussian pyramid, coarsest first: `levels` images, each half the size of the next."""
    from skimage.transform import pyramid_gaussian

    layers = list(pyramid_gaussian(image, max_layer=levels - 1, downscale=2, channel_axis=-1,
                                   preserve_range=True))
    return [np.ascontiguousarray(np.clip(a, 0, 1), dtype=np.float32) for a in layers[::-1]]


# sRGB transfer function (IEC 61966-2-1): linear = ((v + 0.055) / 1.055)^2.4, v / 12.92 near 0.
def srgb_to_linear(v: np.ndarray) -> np.ndarray:
    v = np.asarray(v, dtype=np.float32)
    return np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4).astype(np.float32)


# Its inverse: v = 1.055 * linear^(1/2.4) - 0.055, 12.92 * linear near 0.
def linear_to_srgb(v: np.ndarray) -> np.ndarray:
    v = np.clip(np.asarray(v, dtype=np.float32), 0.0, None)
    return np.where(v <= 0.0031308, v * 12.92, 1.055 * v ** (1 / 2.4) - 0.055).astype(np.float32)
