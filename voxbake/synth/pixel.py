"""Non-parametric sampling (Efros and Leung, ICCV 1999): the output grows pixel by pixel from a
seed; each new pixel copies the centre of an exemplar window that matches its neighbourhood.

The distance is the Gaussian-weighted SSD over the neighbours already synthesized (unknown
pixels have weight 0), divided by the sum of the weights used; the pixel is picked at random
among the windows within (1 + epsilon) of the best. Growth follows the paper: a 3x3 seed patch
from a random place of the exemplar at the output's centre, then layer after layer of the
unfilled pixels that touch filled ones, those with most known neighbours first (raster order
on ties). Candidate windows lie wholly inside the exemplar. Seeded and deterministic.
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from voxbake.checks import finite_number, whole_number
from voxbake.errors import ParameterError
from voxbake.progress import Progress
from voxbake.synth.images import check_seed, check_value_range, image_array
from voxbake.synth.quilt import parse_size
from voxbake.synth.search import check_runtime, window_search

DEFAULT_WINDOW = 11
DEFAULT_EPSILON = 0.1  # the paper's
SEED_SIZE = 3


def gaussian_window(window: int, sigma: float) -> np.ndarray:
    """(window, window) Gaussian weights exp(-(dy^2 + dx^2) / (2 sigma^2)), peak 1."""
    r = np.arange(window) - window // 2
    g = np.exp(-(r[:, None] ** 2 + r[None, :] ** 2) / (2.0 * sigma * sigma))
    return g.astype(np.float32)


@dataclasses.dataclass
class PixelResult:
    """image (rows, columns, channels); source (rows, columns, 2) the exemplar pixel each output
    pixel copies; mean_error the mean over grown pixels of the chosen window's distance."""
    image: np.ndarray
    source: np.ndarray
    seconds: float
    searches: int
    mean_error: float
    search_seconds: float = 0.0

    def measures(self) -> dict:
        return {"seconds": round(self.seconds, 4), "search_seconds": round(self.search_seconds, 4),
                "searches": self.searches, "mean_error": self.mean_error}


def check_pixel_options(exemplar_shape, window: int, epsilon: float, sigma: float | None) -> None:
    window = whole_number("window", window, 3, 1 << 10)
    if window % 2 == 0:
        raise ParameterError(f"window = {window} must be an odd whole number >= 3")
    rows, cols = exemplar_shape[:2]
    if window > min(rows, cols):
        raise ParameterError(f"the exemplar ({cols}x{rows} pixels) is smaller than the window ({window}x{window})")
    if not 0 <= finite_number("epsilon", epsilon) <= 10:
        raise ParameterError(f"epsilon = {epsilon} is outside [0, 10]")
    # below 0.01 pixels every weight but the centre's is 0 already (exp(-5000)), and a sigma
    # whose square underflows made the centre's 0/0
    if sigma is not None and not 0.01 <= finite_number("sigma", sigma) <= 1e3:
        raise ParameterError(f"sigma = {sigma} must be in [0.01, 1000] pixels")


def grow(exemplar, size, *, window: int = DEFAULT_WINDOW, epsilon: float = DEFAULT_EPSILON,
         sigma: float | None = None, seed: int = 0, backend: str = "device", runtime=None,
         quiet: bool = True) -> PixelResult:
    """Synthesize `size` (N, (rows, columns) or 'WxH') from `exemplar` (rows, columns[, C]) with
    square neighbourhoods of `window` pixels (odd) weighted by a Gaussian of `sigma` pixels
    (default window / 6.4, the paper's)."""
    ex = image_array(exemplar)
    rows, cols = parse_size(size)
    check_pixel_options(ex.shape, window, epsilon, sigma)
    seed = check_seed(seed)
    check_runtime(runtime)
    # the device sums a window's squared differences in float32
    check_value_range(ex, "exemplar", int(window) ** 2 * ex.shape[2], f"{int(window)}x{int(window)} windows")
    sigma = window / 6.4 if sigma is None else float(sigma)
    half = window // 2
    gauss = gaussian_window(window, sigma)
    search = window_search(ex, (window, window), backend, runtime)
    cand_cols = ex.shape[1] - window + 1
    rng = np.random.default_rng(seed)
    channels = ex.shape[2]
    # canvas padded by half a window of never-known pixels, so every window is a plain slice
    canvas = np.zeros((rows + 2 * half, cols + 2 * half, channels), np.float32)
    known = np.zeros(canvas.shape[:2], bool)
    source = np.zeros((rows, cols, 2), np.int32)
    start = time.perf_counter()
    # seed: a 3x3 (or smaller, for tiny outputs) patch of the exemplar at the output's centre
    sr, sc = min(SEED_SIZE, rows), min(SEED_SIZE, cols)
    er = int(rng.integers(ex.shape[0] - sr + 1))
    ec = int(rng.integers(ex.shape[1] - sc + 1))
    r0, c0 = (rows - sr) // 2, (cols - sc) // 2
    canvas[half + r0:half + r0 + sr, half + c0:half + c0 + sc] = ex[er:er + sr, ec:ec + sc]
    known[half + r0:half + r0 + sr, half + c0:half + c0 + sc] = True
    source[r0:r0 + sr, c0:c0 + sc] = np.stack(np.meshgrid(np.arange(er, er + sr), np.arange(ec, ec + sc),
                                                          indexing="ij"), axis=-1)
    inside = np.zeros_like(known)
    inside[half:half + rows, half:half + cols] = True
    progress = Progress(rows * cols - sr * sc, "growing", quiet=quiet)
    errors_sum, searches = 0.0, 0
    box = np.ones((window, window))
    from scipy import ndimage  # here: at module level it cost every CLI command 0.2 s (the parser reads this module)

    while not known[inside].all():
        frontier = ndimage.binary_dilation(known, structure=np.ones((3, 3), bool)) & ~known & inside
        counts = ndimage.convolve(known.astype(np.int32), box.astype(np.int32), mode="constant")
        fr, fc = np.nonzero(frontier)  # raster order
        order = np.argsort(-counts[fr, fc], kind="stable")
        for k in order:
            r, c = int(fr[k]), int(fc[k])
            win = (slice(r - half, r + half + 1), slice(c - half, c + half + 1))
            weights = gauss * known[win]
            total = float(weights.sum()) * channels
            errors = search.errors(canvas[win], weights)
            searches += 1
            least = float(errors.min())
            ok = np.flatnonzero(errors.ravel() <= least * (1.0 + epsilon))
            i, j = divmod(int(ok[rng.integers(len(ok))]), cand_cols)
            canvas[r, c] = ex[i + half, j + half]
            known[r, c] = True
            source[r - half, c - half] = (i + half, j + half)
            errors_sum += float(errors[i, j]) / total
            progress.advance()
    progress.close()
    seconds = time.perf_counter() - start
    return PixelResult(canvas[half:half + rows, half:half + cols].copy(), source, seconds, searches,
                       errors_sum / max(1, searches), search.seconds)
