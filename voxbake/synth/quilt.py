"""Image quilting (Efros and Freeman, SIGGRAPH 2001): blocks of an exemplar stitched in raster
order along minimum-error boundary cuts.

Blocks are windows wholly inside the exemplar (never wrapping round its edges, which would copy
its border seam into the output). Each block overlaps the blocks placed before it; the overlap
error of every candidate block is computed on the device (search.WindowSearch), one is chosen
at random among those within (1 + tolerance) of the least error, and the minimum-error path
through each overlap strip (dynamic programming, vertical, horizontal or both for L-shaped
overlaps) decides which pixels come from the new block. Output pixels are therefore always
exemplar pixels. With `tileable`, the output wraps: the last column and row of blocks also
overlap (and are cut against) the first, so the image tiles without a seam.

The engine here (`synthesize`) also drives texture transfer (transfer.py), which adds terms
to the block error.
"""

from __future__ import annotations

import dataclasses
import math
import time
from typing import Callable

import numpy as np

from voxbake.checks import finite_number, whole_number
from voxbake.errors import ParameterError
from voxbake.progress import Progress
from voxbake.synth.images import check_seed, check_value_range, image_array
from voxbake.synth.search import check_runtime, window_search

DEFAULT_TOLERANCE = 0.1  # the paper: "within 0.1 times the error of the best matching block"


def default_overlap(block: int) -> int:
    """A sixth of the block, as in the paper, at least 1."""
    return max(1, round(whole_number("block", block, 3, 1 << 16) / 6))


def parse_size(size) -> tuple[int, int]:
    """(rows, columns) from N, (rows, columns) or 'WIDTHxHEIGHT'."""
    if isinstance(size, str):
        parts = size.lower().split("x")
        try:
            values = [int(p) for p in parts]
        except ValueError:
            raise ParameterError(f"size = {size!r}: use N or WIDTHxHEIGHT, e.g. 512 or 640x480") from None
        if len(values) == 1:
            size = values[0]
        elif len(values) == 2:
            size = (values[1], values[0])
        else:
            raise ParameterError(f"size = {size!r}: use N or WIDTHxHEIGHT, e.g. 512 or 640x480")
    try:
        rows, cols = (size, size) if np.isscalar(size) else tuple(size)
    except (TypeError, ValueError):  # None, or three numbers
        raise ParameterError(f"size = {size!r}: use N, (rows, columns) or 'WIDTHxHEIGHT'") from None
    rows, cols = whole_number("size (rows)", rows, 0, 2 ** 26), whole_number("size (columns)", cols, 0, 2 ** 26)
    if rows < 1 or cols < 1 or rows * cols > 2**26:
        raise ParameterError(f"output size {cols}x{rows} (width x height) must be whole numbers >= 1 "
                             f"and at most 2^26 pixels")
    return rows, cols


def check_blocks(exemplar_shape, block: int, overlap: int, out_shape=None, tileable: bool = False,
                 name: str = "exemplar") -> None:
    """Refuse a block or overlap out of range, or an exemplar (the image called `name`) smaller
    than the block."""
    block = whole_number("block", block, 3, 1 << 16)  # pixels (NaN or a string failed in int())
    overlap = whole_number("overlap", overlap, 0, 1 << 16)
    if not 1 <= overlap <= block // 2:
        raise ParameterError(f"overlap = {overlap} is outside [1, {block // 2}] (at most half the block {block})")
    rows, cols = exemplar_shape[:2]
    if block > min(rows, cols):
        raise ParameterError(f"the {name} ({cols}x{rows} pixels) is smaller than the block ({block}x{block})")
    if tileable and out_shape is not None and min(out_shape) < 2 * (block - overlap):
        raise ParameterError(f"a tileable output needs at least two blocks per side: size "
                             f"{out_shape[1]}x{out_shape[0]} is less than 2 x (block - overlap) = "
                             f"{2 * (block - overlap)}")


def positions(length: int, block: int, overlap: int, tileable: bool) -> tuple[list[int], int]:
    """Block origins along one axis and the canvas length they cover. Plain: a step of
    block - overlap, the canvas cropped to `length` at the end; tileable: n = ceil(length /
    step) origins spread evenly over `length` (overlaps >= `overlap`), wrapping round."""
    step = block - overlap
    if tileable:
        n = math.ceil(length / step)
        return [round(k * length / n) for k in range(n)], length
    n = max(1, math.ceil((length - overlap) / step))
    return [k * step for k in range(n)], (n - 1) * step + block


def min_cut_path(error: np.ndarray) -> np.ndarray:
    """Minimum-error path from the top to the bottom of `error` (rows, width), moving at most one
    column per row: path[r] is its column in row r (dynamic programming, ties to the left)."""
    rows, width = error.shape
    cost = np.array(error, np.float64)
    for r in range(1, rows):
        prev = cost[r - 1]
        left = np.concatenate([[np.inf], prev[:-1]])
        right = np.concatenate([prev[1:], [np.inf]])
        cost[r] += np.minimum(np.minimum(left, prev), right)
    path = np.empty(rows, np.int64)
    path[-1] = int(np.argmin(cost[-1]))
    for r in range(rows - 2, -1, -1):
        c = path[r + 1]
        lo = max(0, c - 1)
        path[r] = lo + int(np.argmin(cost[r, lo:c + 2]))
    return path


def cut_mask(old: np.ndarray, new: np.ndarray, left: int, top: int, right: int, bottom: int) -> np.ndarray:
    """(block, block) bool: True where the new block shows, from the minimum cuts through the
    strips of the given widths (0 = no overlap on that side) along which old and new overlap.
    The path pixels themselves show the new block; L-shaped overlaps combine both cuts."""
    e = ((old - new) ** 2).sum(axis=2)
    b_rows, b_cols = e.shape
    take = np.ones((b_rows, b_cols), bool)
    cols = np.arange(b_cols)[None, :]
    rows = np.arange(b_rows)[:, None]
    if left:
        p = min_cut_path(e[:, :left])
        take &= cols >= p[:, None]
    if right:
        p = min_cut_path(e[:, b_cols - right:][:, ::-1])  # mirrored: the path counted from the right
        take &= cols <= (b_cols - 1 - p)[:, None]
    if top:
        p = min_cut_path(e[:top].T)
        take &= rows >= p[None, :]
    if bottom:
        p = min_cut_path(e[b_rows - bottom:][::-1].T)
        take &= rows <= (b_rows - 1 - p)[None, :]
    return take


def seam_error(image: np.ndarray, label: np.ndarray, source: np.ndarray, exemplar: np.ndarray,
               wrap: bool = False) -> float:
    """Mean squared difference across block boundaries, against the blocks' own continuation.

    For every pair of 4-neighbours p, q = p + d from different blocks, the block of p would have
    put exemplar[source(p) + d] at q: the seam error of the pair is the mean of
    |image(q) - exemplar[source(p) + d]|^2 and |image(p) - exemplar[source(q) - d]|^2 (each
    term where that pixel lies in the exemplar; mean over channels), zero for a seamless join.
    The mean is over all such pairs; pairs across the image edge count when it wraps
    (tileable). NaN when there is no boundary."""
    image = np.asarray(image, np.float64)
    ex = np.asarray(exemplar, np.float64)
    ex = ex[:, :, None] if ex.ndim == 2 else ex
    image = image[:, :, None] if image.ndim == 2 else image
    total, count = 0.0, 0
    for axis, d in ((0, np.array([1, 0])), (1, np.array([0, 1]))):
        if wrap:
            def roll(a):
                return np.roll(a, -1, axis=axis)
            la, lb = label, roll(label)
            sa, sb = source, roll(source)
            ia, ib = image, roll(image)
        else:
            lo = [slice(None)] * 2
            hi = [slice(None)] * 2
            lo[axis], hi[axis] = slice(None, -1), slice(1, None)
            la, lb = label[tuple(lo)], label[tuple(hi)]
            sa, sb = source[tuple(lo)], source[tuple(hi)]
            ia, ib = image[tuple(lo)], image[tuple(hi)]
        boundary = la != lb
        if not boundary.any():
            continue
        terms = []
        for src, shift, other in ((sa[boundary], d, ib[boundary]), (sb[boundary], -d, ia[boundary])):
            at = src + shift  # where the block of this pixel continues, across the boundary
            inside = (at[:, 0] >= 0) & (at[:, 0] < ex.shape[0]) & (at[:, 1] >= 0) & (at[:, 1] < ex.shape[1])
            e = np.full(len(at), np.nan)
            e[inside] = ((other[inside] - ex[at[inside, 0], at[inside, 1]]) ** 2).mean(axis=1)
            terms.append(e)
        both = np.stack(terms)
        seen = np.isfinite(both).any(axis=0)  # a pair with at least one term
        pair = np.nanmean(both[:, seen], axis=0)
        total += float(pair.sum())
        count += len(pair)
    return total / count if count else float("nan")


@dataclasses.dataclass
class QuiltResult:
    """image (rows, columns, channels) float32; source (rows, columns, 2) the exemplar (row,
    column) each output pixel copies; label (rows, columns) the block it comes from; blocks
    [(output row, output column, exemplar row, exemplar column)] in placement order; seconds
    of synthesis; seam errors (see seam_error) with the cut, and, when compared, of the best
    blocks pasted without the cut and of random blocks."""
    image: np.ndarray
    source: np.ndarray
    label: np.ndarray
    blocks: list
    seconds: float
    seam_error: float
    seam_error_no_cut: float | None = None
    seam_error_random: float | None = None
    searches: int = 0
    search_seconds: float = 0.0

    def measures(self) -> dict:
        out = {"seconds": round(self.seconds, 4), "search_seconds": round(self.search_seconds, 4),
               "blocks": len(self.blocks), "searches": self.searches,
               "seam_error_min_cut": self.seam_error}
        if self.seam_error_no_cut is not None:
            out["seam_error_no_cut"] = self.seam_error_no_cut
            out["seam_error_random"] = self.seam_error_random
        return out


# A term added to the block error: f(rows, cols, values, weights) fills the query's extra
# channels (values, weights are (block, block, channels); the first `colour` channels are the
# overlap term) for the block at canvas rows/cols index arrays.
ExtraTerm = Callable[[np.ndarray, np.ndarray, np.ndarray, np.ndarray], None]


def synthesize(features: np.ndarray, colours: int, out_shape, block: int, overlap: int, *,
               tolerance: float = DEFAULT_TOLERANCE, seed: int = 0, tileable: bool = False,
               cut: bool = True, random_blocks: bool = False, overlap_weight: float | None = None,
               extra: ExtraTerm | None = None, backend: str = "device", runtime=None, search=None,
               progress: Progress | None = None):
    """The quilting engine. `features` (H, W, F): the exemplar's colours in channels [0, colours)
    then any channels the `extra` term compares. `overlap_weight`: None sums squared overlap
    differences (quilting); a number w weighs their mean by w (texture transfer).
    Returns (image, source, label, blocks, searches) for the canvas cropped to out_shape."""
    rows, cols = out_shape
    pr, canvas_rows = positions(rows, block, overlap, tileable)
    pc, canvas_cols = positions(cols, block, overlap, tileable)
    ex_rows, ex_cols, nf = features.shape
    canvas = np.zeros((canvas_rows, canvas_cols, colours), np.float32)
    filled = np.zeros((canvas_rows, canvas_cols), bool)
    source = np.zeros((canvas_rows, canvas_cols, 2), np.int32)
    label = np.full((canvas_rows, canvas_cols), -1, np.int32)
    rng = np.random.default_rng(seed)
    if search is None and not random_blocks:
        search = window_search(features, (block, block), backend, runtime)
    cand_rows, cand_cols = ex_rows - block + 1, ex_cols - block + 1
    blocks, searches = [], 0
    offs = np.arange(block)
    for bi, r0 in enumerate(pr):
        for bj, c0 in enumerate(pc):
            rr, cc = (r0 + offs) % canvas_rows, (c0 + offs) % canvas_cols
            window = np.ix_(rr, cc)
            old, known = canvas[window], filled[window]
            if random_blocks:
                si, sj = int(rng.integers(cand_rows)), int(rng.integers(cand_cols))
            else:
                values = np.zeros((block, block, nf), np.float32)
                weights = np.zeros((block, block, nf), np.float32)
                values[:, :, :colours] = old
                w = known.astype(np.float32)
                if overlap_weight is not None:
                    w *= overlap_weight / max(1, int(known.sum()) * colours)
                weights[:, :, :colours] = w[:, :, None]
                if extra is not None:
                    extra(rr, cc, values, weights)
                errors = search.errors(values, weights)
                searches += 1
                least = float(errors.min())
                ok = np.flatnonzero(errors.ravel() <= least * (1.0 + tolerance))
                si, sj = divmod(int(ok[rng.integers(len(ok))]), cand_cols)
            new = features[si:si + block, sj:sj + block, :colours]
            if cut:
                left = pc[bj - 1] + block - c0 if bj > 0 else 0
                top = pr[bi - 1] + block - r0 if bi > 0 else 0
                right = pc[-1] + block - canvas_cols if tileable and bj == len(pc) - 1 else 0
                bottom = pr[-1] + block - canvas_rows if tileable and bi == len(pr) - 1 else 0
                take = cut_mask(old, new, left, top, right, bottom) | ~known
            else:
                take = np.ones((block, block), bool)
            canvas[window] = np.where(take[:, :, None], new, old)
            src = np.stack(np.meshgrid(si + offs, sj + offs, indexing="ij"), axis=-1)
            source[window] = np.where(take[:, :, None], src, source[window])
            label[window] = np.where(take, len(blocks), label[window])
            filled[window] = True
            blocks.append((int(r0), int(c0), si, sj))
            if progress is not None:
                progress.advance()
    return canvas[:rows, :cols], source[:rows, :cols], label[:rows, :cols], blocks, searches


def quilt(exemplar, size, *, block: int = 32, overlap: int | None = None, tolerance: float = DEFAULT_TOLERANCE,
          seed: int = 0, tileable: bool = False, compare: bool = False, backend: str = "device",
          runtime=None, quiet: bool = True) -> QuiltResult:
    """Quilt an output of `size` (N, (rows, columns) or 'WxH') from `exemplar` (rows, columns[,
    channels]) with square blocks of `block` pixels overlapping by `overlap` (default block/6).
    With `compare`, also measure the seam error of the best blocks pasted without the cut
    (a second synthesis) and of random blocks without it."""
    ex = image_array(exemplar)
    out_shape = parse_size(size)
    overlap = default_overlap(block) if overlap is None else overlap
    check_blocks(ex.shape, block, overlap, out_shape, tileable)
    check_tolerance(tolerance)
    seed = check_seed(seed)
    check_runtime(runtime)
    # the device sums a block's squared differences in float32 (1e30 gave inf errors, and random blocks)
    check_value_range(ex, "exemplar", int(block) ** 2 * ex.shape[2], f"{int(block)}x{int(block)} blocks")
    total = len(positions(out_shape[0], block, overlap, tileable)[0]) * \
        len(positions(out_shape[1], block, overlap, tileable)[0])
    search = window_search(ex, (block, block), backend, runtime)
    progress = Progress(total * (2 if compare else 1), "quilting", quiet=quiet)
    start = time.perf_counter()
    image, source, label, blocks, searches = synthesize(
        ex, ex.shape[2], out_shape, block, overlap, tolerance=tolerance, seed=seed, tileable=tileable,
        search=search, progress=progress)
    seconds = time.perf_counter() - start
    result = QuiltResult(image, source, label, blocks, seconds, seam_error(image, label, source, ex, tileable),
                         searches=searches, search_seconds=search.seconds)
    if compare:
        plain = synthesize(ex, ex.shape[2], out_shape, block, overlap, tolerance=tolerance, seed=seed,
                           tileable=tileable, cut=False, search=search, progress=progress)
        rand = synthesize(ex, ex.shape[2], out_shape, block, overlap, seed=seed, tileable=tileable,
                          cut=False, random_blocks=True)
        result.seam_error_no_cut = seam_error(plain[0], plain[2], plain[1], ex, tileable)
        result.seam_error_random = seam_error(rand[0], rand[2], rand[1], ex, tileable)
    progress.close()
    return result


def check_tolerance(tolerance: float) -> None:
    if not 0 <= finite_number("tolerance", tolerance) <= 10:
        raise ParameterError(f"tolerance = {tolerance} is outside [0, 10]")
