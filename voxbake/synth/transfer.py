"""Texture transfer (Efros and Freeman 2001, section 3): re-render a target image in the texture
of a source by quilting with a correspondence term.

The correspondence quantity is the luminance blurred by a Gaussian of `blur` pixels (0: plain
luminance), the target's linearly remapped to the source's mean and deviation so that a darker
or paler target still finds its tones in the source. A candidate block's error is

    alpha * (overlap error + previous-pass error) + (1 - alpha) * correspondence error,

each term a mean of squared differences divided by the source's variance of that quantity (so
that alpha weighs dimensionless errors): over the overlap with blocks already placed, over the
whole block against the previous pass's result (from the second pass), and over the whole block
of the correspondence maps. The passes shrink the block by a third each time and raise alpha as
in the paper, alpha_i = 0.8 (i - 1) / (N - 1) + 0.1 (0.1 for a single pass).
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from voxbake.checks import finite_number, whole_number
from voxbake.errors import ParameterError
from voxbake.progress import Progress
from voxbake.synth.images import check_seed, check_value_range, image_array, luminance
from voxbake.synth.quilt import DEFAULT_TOLERANCE, check_blocks, check_tolerance, positions, synthesize
from voxbake.synth.search import check_runtime, window_search

DEFAULT_BLOCK = 24
DEFAULT_PASSES = 3
DEFAULT_BLUR = 2.0


def correspondence(image: np.ndarray, blur: float) -> np.ndarray:
    """The correspondence map: luminance (YIQ Y) blurred by a Gaussian of `blur` pixels."""
    from scipy import ndimage  # here: at module level it cost every CLI command 0.2 s (the parser reads this module)

    y = luminance(np.asarray(image)[:, :, None] if np.ndim(image) == 2 else image)
    return ndimage.gaussian_filter(y, blur, mode="reflect") if blur > 0 else y


def _constant(a: np.ndarray) -> bool:
    """Whether a map has no variation: its spread within rounding of its values (a blurred
    constant image is not exactly constant)."""
    a = np.ravel(np.asarray(a, np.float64))
    return a.size == 0 or float(np.ptp(a)) <= 1e-9 * max(1.0, float(np.abs(a).max()))


def correlation(a: np.ndarray, b: np.ndarray) -> float | None:
    """Pearson correlation of two maps of the same shape; None where it is undefined: a
    constant map has no variation to correlate (see correlation_measures for the reason)."""
    if _constant(a) or _constant(b):
        return None
    return float(np.corrcoef(np.ravel(a), np.ravel(b))[0, 1])


def correlation_measures(output_map: np.ndarray, target_map: np.ndarray) -> dict:
    """{"correlation": r} of the output's and the target's correspondence maps; r None (JSON
    null) with "correlation_reason" naming the constant image where it is undefined."""
    r = correlation(output_map, target_map)
    if r is not None:
        return {"correlation": r}
    constant = [name for name, m in (("the output", output_map), ("the target", target_map)) if _constant(m)]
    return {"correlation": None,
            "correlation_reason": f"undefined (a constant image: {' and '.join(constant)})"}


def schedule(block: int, passes: int) -> list[tuple[int, float]]:
    """(block size, alpha) of each pass: the block shrinks by a third per pass, alpha rises
    from 0.1 to 0.9."""
    out, b = [], float(block)
    for i in range(passes):
        alpha = 0.8 * i / (passes - 1) + 0.1 if passes > 1 else 0.1
        out.append((int(round(b)), alpha))
        b *= 2.0 / 3.0
    return out


@dataclasses.dataclass
class TransferResult:
    """image (target rows, columns, source channels); correlation of its correspondence map
    with the target's; passes [(block, overlap, alpha)]."""
    image: np.ndarray
    correlation: float | None  # None where undefined: the output or the target is constant
    passes: list
    seconds: float
    searches: int
    search_seconds: float

    correlation_reason: str | None = None

    def measures(self) -> dict:
        undefined = {} if self.correlation is not None else {"correlation_reason": self.correlation_reason}
        return {"seconds": round(self.seconds, 4), "search_seconds": round(self.search_seconds, 4),
                "searches": self.searches, "correlation": self.correlation, **undefined,
                "passes": [{"block": b, "overlap": o, "alpha": round(a, 4)} for b, o, a in self.passes]}


def transfer(source, target, *, block: int = DEFAULT_BLOCK, overlap: int | None = None,
             passes: int = DEFAULT_PASSES, blur: float = DEFAULT_BLUR, tolerance: float = DEFAULT_TOLERANCE,
             seed: int = 0, backend: str = "device", runtime=None, quiet: bool = True) -> TransferResult:
    """Render `target` (rows, columns[, 3]) with blocks of `source` (its texture). `block`,
    `overlap` (default block/6) are the first pass's; later passes keep the same ratio."""
    src, tgt = image_array(source, "source", channels=(1, 3)), image_array(target, "target", channels=(1, 3))
    passes = whole_number("passes", passes, 1, 8)  # None or "2" failed in int()
    if not 0 <= finite_number("blur", blur) <= 100:
        raise ParameterError(f"blur = {blur} is outside [0, 100] pixels")
    check_tolerance(tolerance)
    ratio = None if overlap is None else overlap / block
    plan = []
    for i, (b, alpha) in enumerate(schedule(block, passes)):
        o = max(1, round(b / 6)) if ratio is None else max(1, round(b * ratio))
        if i > 0 and b < 3:
            raise ParameterError(f"{passes} passes shrink the block {block} to {b} pixels (< 3): "
                                 f"use fewer passes or a larger block")
        check_blocks(src.shape, b, o, name="source")
        plan.append((b, o, alpha))
    seed = check_seed(seed)
    check_runtime(runtime)
    # the device sums the squared differences of a block's pixels, again for the previous pass
    # and once more for the correspondence, in float32
    check_value_range(src, "source", plan[0][0] ** 2 * (2 * src.shape[2] + 1), f"{plan[0][0]}x{plan[0][0]} blocks")
    c_src = correspondence(src, blur).astype(np.float32)
    c_tgt = correspondence(tgt, blur)
    c_tgt = ((c_tgt - c_tgt.mean()) * (c_src.std() / max(c_tgt.std(), 1e-6)) + c_src.mean()).astype(np.float32)
    # each term divided by its variance in the source, so alpha weighs dimensionless errors
    # (a blurred map varies much less than the pixels: unscaled, the texture terms would win)
    var_texture = max(float(src.var()), 1e-12)
    var_corr = max(float(c_src.var()), 1e-12)
    rows, cols = tgt.shape[:2]
    channels = src.shape[2]
    total = sum(len(positions(rows, b, o, False)[0]) * len(positions(cols, b, o, False)[0]) for b, o, _ in plan)
    progress = Progress(total, "transfer", quiet=quiet)
    start = time.perf_counter()
    previous, searches, search_seconds = None, 0, 0.0
    for i, (b, o, alpha) in enumerate(plan):
        canvas_rows = positions(rows, b, o, False)[1]
        canvas_cols = positions(cols, b, o, False)[1]
        pad = ((0, canvas_rows - rows), (0, canvas_cols - cols))
        corr_canvas = np.pad(c_tgt, pad, mode="edge")
        prev_canvas = None if previous is None else np.pad(previous, pad + ((0, 0),), mode="edge")
        parts = [src] + ([] if previous is None else [src]) + [c_src[:, :, None]]
        features = np.ascontiguousarray(np.concatenate(parts, axis=2))
        c_at = features.shape[2] - 1
        w_prev = alpha / (b * b * channels * var_texture)
        w_corr = (1.0 - alpha) / (b * b * var_corr)

        def extra(rr, cc, values, weights, corr_canvas=corr_canvas, prev_canvas=prev_canvas,
                  w_prev=w_prev, w_corr=w_corr, c_at=c_at):
            window = np.ix_(rr, cc)
            if prev_canvas is not None:
                values[:, :, channels:2 * channels] = prev_canvas[window]
                weights[:, :, channels:2 * channels] = w_prev
            values[:, :, c_at] = corr_canvas[window]
            weights[:, :, c_at] = w_corr

        search = window_search(features, (b, b), backend, runtime)
        image, _, _, _, n = synthesize(features, channels, (rows, cols), b, o, tolerance=tolerance,
                                       seed=seed + i, overlap_weight=alpha / var_texture, extra=extra, search=search,
                                       progress=progress)
        previous, searches, search_seconds = image, searches + n, search_seconds + search.seconds
    progress.close()
    seconds = time.perf_counter() - start
    r = correlation_measures(correspondence(previous, blur), correspondence(tgt, blur))
    return TransferResult(previous, r["correlation"], plan, seconds, searches, search_seconds,
                          r.get("correlation_reason"))
