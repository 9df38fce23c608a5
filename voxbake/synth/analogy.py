"""Image analogies (Hertzmann, Jacobs, Oliver, Curless and Salesin, SIGGRAPH 2001): learn the
filter that turns A into A' and apply it to B, giving B'.

The algorithm of the paper's figure 4, on luminance:

* luminance remapping: A's and A''s luminance mapped linearly so that A's mean and deviation
  are B's;
* Gaussian pyramids of A, A', B (`levels`, coarse to fine);
* at each level, the feature of a pixel is the 5x5 neighbourhood of A (or B) and the causal
  half of the 5x5 of A' (or B': the 12 pixels synthesized before it in scan-line order) at that
  level, and the 3x3 neighbourhoods of A and A' (B and B') around its parent at the coarser
  level, each weighted by a Gaussian (sigma 1 pixel) normalised to sum 1 over the full 5x5 or
  3x3; coordinates outside an image are clamped to its edge, except the causal B' pixels,
  which are left out (weight 0) when outside B;
* per pixel q of B', in scan-line order: the best approximate match is the exact nearest
  feature of A (device brute force); the coherence match is the best of s(r) + (q - r) over the
  synthesized neighbours r; the coherence match wins when
  d_coh <= d_app * (1 + 2^(level - finest) * kappa);
* B' copies A''s luminance at the match; its colour is B's chroma (YIQ I and Q) under it.

The device runs a whole wavefront of pixels at once: pixels q = (r, c) with the same 3r + c
depend only on earlier wavefronts, so the result is that of the scan-line order exactly.
"""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np
import pyopencl as cl

from voxbake.checks import finite_number
from voxbake.errors import ParameterError
from voxbake.progress import Progress
from voxbake.synth.images import check_value_range, image_array, luminance, rgb_to_yiq, yiq_to_rgb
from voxbake.synth.search import QUERIES, _check_fits, check_runtime, dimension_major, group_size, padded, program
from voxbake.opencl.runtime import get_runtime

DEFAULT_KAPPA = 0.5
MIN_COARSE_SIDE = 16  # the automatic pyramid stops before a level shorter than this
MAX_LEVELS = 6
FINE = [(dy, dx) for dy in range(-2, 3) for dx in range(-2, 3)]            # 5x5
COARSE = [(dy, dx) for dy in range(-1, 2) for dx in range(-1, 2)]          # 3x3
CAUSAL = [(dy, dx) for dy in (-2, -1) for dx in range(-2, 3)] + [(0, -2), (0, -1)]


def _gauss(offsets, sigma=1.0):
    w = np.array([math.exp(-(dy * dy + dx * dx) / (2 * sigma * sigma)) for dy, dx in offsets])
    return w


G5 = _gauss(FINE) / _gauss(FINE).sum()
G3 = _gauss(COARSE) / _gauss(COARSE).sum()
G_CAUSAL = _gauss(CAUSAL) / _gauss(FINE).sum()


def auto_levels(*shapes) -> int:
    """As many levels as keep the coarsest side of every image >= MIN_COARSE_SIDE (at most 6)."""
    side = min(min(s[:2]) for s in shapes)
    return int(max(1, min(MAX_LEVELS, 1 + math.floor(math.log2(max(side, 1) / MIN_COARSE_SIDE)))))


def pyramid(image: np.ndarray, levels: int) -> list[np.ndarray]:
    """Gaussian pyramid (skimage), finest first; each level ceil(n / 2) of the one below."""
    from skimage.transform import pyramid_gaussian
    return [np.asarray(p, np.float64) for p in
            pyramid_gaussian(image, max_layer=levels - 1, downscale=2, preserve_range=True, channel_axis=None)]


def remap(a: np.ndarray, a_prime: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A and A' luminance mapped linearly so that A's mean and deviation become B's."""
    scale = b.std() / max(a.std(), 1e-9)
    return (a - a.mean()) * scale + b.mean(), (a_prime - a.mean()) * scale + b.mean()


def _gather(image: np.ndarray, offsets, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """(len(offsets), len(rows)) values of `image` at (rows + dy, cols + dx), clamped."""
    h, w = image.shape
    return np.stack([image[np.clip(rows + dy, 0, h - 1), np.clip(cols + dx, 0, w - 1)] for dy, dx in offsets])


def features(fine, fine_prime, coarse=None, coarse_prime=None) -> tuple[np.ndarray, np.ndarray, list]:
    """Feature vectors (dims, pixels) of every pixel (row-major) and their weights (dims,):
    [fine 5x5 | coarse 3x3 | coarse' 3x3 | causal fine' 12]; `fine_prime` None leaves the causal
    slots zero (B', filled during synthesis). Also the causal slots' first index."""
    h, w = fine.shape
    rows, cols = (a.ravel() for a in np.mgrid[0:h, 0:w])
    parts, weights = [_gather(fine, FINE, rows, cols)], [G5]
    if coarse is not None:
        ch, cw = coarse.shape
        pr, pc = np.minimum(rows // 2, ch - 1), np.minimum(cols // 2, cw - 1)
        parts += [_gather(coarse, COARSE, pr, pc), _gather(coarse_prime, COARSE, pr, pc)]
        weights += [G3, G3]
    first_causal = sum(len(p) for p in parts)
    parts.append(np.zeros((len(CAUSAL), h * w)) if fine_prime is None else _gather(fine_prime, CAUSAL, rows, cols))
    weights.append(G_CAUSAL)
    return (np.ascontiguousarray(np.concatenate(parts).astype(np.float32)),
            np.concatenate(weights).astype(np.float32), first_causal)


def wavefronts(rows: int, cols: int) -> tuple[np.ndarray, np.ndarray]:
    """Pixels (row-major indices) grouped by 3r + c, and the start of each group (+ the end)."""
    r, c = np.mgrid[0:rows, 0:cols]
    t = (3 * r + c).ravel()
    order = np.argsort(t, kind="stable").astype(np.int32)
    starts = np.searchsorted(t[order], np.arange(t.max() + 2)).astype(np.int64)
    return order, starts


@dataclasses.dataclass
class LevelResult:
    b_prime: np.ndarray    # (rows, columns) luminance
    source: np.ndarray     # (rows, columns) row-major index of the A pixel copied
    coherent: np.ndarray   # (rows, columns) bool: the coherence match won


def level_device(fa, fb, weights, first_causal, a_prime, a_shape, b_shape, factor, runtime,
                 progress=None) -> LevelResult:
    """One pyramid level on the device (vb_synth_analogy_wave, one launch per wavefront)."""
    ctx, queue = runtime.context, runtime.queue
    mf = cl.mem_flags
    dims = fa.shape[0]
    _check_fits(runtime, fa.nbytes, "the features of A")
    b_count = b_shape[0] * b_shape[1]
    ro = lambda a: cl.Buffer(ctx, mf.READ_ONLY | mf.COPY_HOST_PTR, hostbuf=np.ascontiguousarray(a))
    a_stride = padded(fa.shape[1])
    scale = np.sqrt(weights).astype(np.float32)  # weights folded into the features
    fa_buf, fb_buf, w_buf = ro(dimension_major((fa * scale[:, None]).T)), ro(fb * scale[:, None]), ro(scale)
    slots = ro(np.arange(first_causal, first_causal + len(CAUSAL), dtype=np.int32))
    offs = ro(np.array(CAUSAL, np.int32))
    ap_buf = ro(a_prime.astype(np.float32).ravel())
    b_prime = np.zeros(b_count, np.float32)
    source = np.zeros(b_count, np.int32)
    coherent = np.zeros(b_count, np.uint8)
    bp_buf, s_buf, c_buf = (cl.Buffer(ctx, mf.READ_WRITE | mf.COPY_HOST_PTR, hostbuf=a)
                            for a in (b_prime, source, coherent))
    order, starts = wavefronts(*b_shape)
    size = group_size(runtime)
    kernel = program(runtime).kernel("vb_synth_analogy_wave")
    local = cl.LocalMemory
    wave_buf = ro(order)
    events = []
    for t in range(len(starts) - 1):
        n = int(starts[t + 1] - starts[t])
        if n == 0:
            continue
        groups = -(-n // QUERIES)
        events.append(kernel(queue, (size * groups,), (size,), fa_buf, np.int32(a_shape[0]), np.int32(a_shape[1]), np.int32(a_stride),
                             fb_buf, np.int32(b_shape[0]), np.int32(b_shape[1]), w_buf, np.int32(dims),
                             slots, offs, np.int32(len(CAUSAL)), ap_buf, bp_buf, s_buf, c_buf, wave_buf, np.int32(starts[t]),
                             np.int32(n), np.float32(factor), local(4 * QUERIES * dims),
                             local(4 * QUERIES * dims), local(4 * QUERIES * size), local(4 * QUERIES * size),
                             local(4)))
        if progress is not None and len(events) % 32 == 0:
            events[-1].wait()  # lets the progress bar follow the device
            progress.advance(32)
    for buf, host in ((bp_buf, b_prime), (s_buf, source), (c_buf, coherent)):
        cl.enqueue_copy(queue, host, buf)
    queue.finish()
    if progress is not None:
        progress.advance(len(events) % 32)
    return LevelResult(b_prime.reshape(b_shape), source.reshape(b_shape), coherent.reshape(b_shape).astype(bool))


def level_numpy(fa, fb, weights, first_causal, a_prime, a_shape, b_shape, factor, progress=None,
                limit: int | None = None) -> LevelResult:
    """The same level as plain numpy, pixel by pixel in scan-line order, with a brute-force
    nearest-neighbour search (float32, as the device). `limit` stops after that many pixels
    (benchmarks time a sample of a level this way)."""
    scale = np.sqrt(weights).astype(np.float32)  # weights folded in, as on the device
    fa_t = np.ascontiguousarray((fa * scale[:, None]).T)  # (pixels, dims)
    fb_t = np.array((fb * scale[:, None]).T)
    a_rows, a_cols = a_shape
    b_rows, b_cols = b_shape
    ap = a_prime.astype(np.float32).ravel()
    b_prime = np.zeros(b_rows * b_cols, np.float32)
    source = np.zeros(b_rows * b_cols, np.int32)
    coherent = np.zeros(b_rows * b_cols, bool)
    slots = np.arange(first_causal, first_causal + len(CAUSAL))
    for q in range(b_rows * b_cols if limit is None else min(limit, b_rows * b_cols)):
        qr, qc = divmod(q, b_cols)
        query, mask = fb_t[q].copy(), np.ones(len(weights), np.float32)
        for k, (dy, dx) in enumerate(CAUSAL):
            r, c = qr + dy, qc + dx
            if 0 <= r < b_rows and 0 <= c < b_cols:
                query[slots[k]] = scale[slots[k]] * b_prime[r * b_cols + c]
            else:
                mask[slots[k]] = 0.0
        d = ((fa_t - query) ** 2) @ mask
        app = int(np.argmin(d))
        best, best_p = np.inf, None
        for dy, dx in CAUSAL:
            r, c = qr + dy, qc + dx
            if not (0 <= r < b_rows and 0 <= c < b_cols):
                continue
            s = int(source[r * b_cols + c])
            pr, pc = s // a_cols - dy, s % a_cols - dx
            if 0 <= pr < a_rows and 0 <= pc < a_cols:
                p = pr * a_cols + pc
                if d[p] < best or (d[p] == best and p < best_p):
                    best, best_p = d[p], p
        coh = best_p is not None and best <= d[app] * np.float32(factor)
        p = best_p if coh else app
        b_prime[q], source[q], coherent[q] = ap[p], p, coh
        if progress is not None:
            progress.advance()
    return LevelResult(b_prime.reshape(b_shape), source.reshape(b_shape), coherent.reshape(b_shape))


@dataclasses.dataclass
class AnalogyResult:
    """image: B' (B's rows, columns, B's channels); luminance: B' luminance (in B's range);
    source: (rows, columns, 2) the A pixel each B' pixel copies at the finest level;
    coherent_fraction per level (coarsest first)."""
    image: np.ndarray
    luminance: np.ndarray
    source: np.ndarray
    levels: int
    kappa: float
    coherent_fraction: list
    seconds: float
    level_seconds: list

    def measures(self) -> dict:
        return {"seconds": round(self.seconds, 4), "levels": self.levels, "kappa": self.kappa,
                "level_seconds": [round(s, 4) for s in self.level_seconds],
                "coherent_fraction": [round(f, 4) for f in self.coherent_fraction]}


def check_analogy_inputs(a, a_prime, b, kappa, levels) -> None:
    if a.shape[:2] != a_prime.shape[:2]:
        raise ParameterError(f"A ({a.shape[1]}x{a.shape[0]}) and A' ({a_prime.shape[1]}x{a_prime.shape[0]}) "
                             f"must be the same size")
    if not 0 <= finite_number("kappa", kappa) <= 1000:
        raise ParameterError(f"kappa = {kappa} is outside [0, 1000]")
    side = min(min(a.shape[:2]), min(b.shape[:2]))
    if side < 3:
        raise ParameterError(f"images must be at least 3x3 pixels (smallest side {side})")
    if levels is not None:
        if int(levels) != levels or not 1 <= levels <= MAX_LEVELS:
            raise ParameterError(f"levels = {levels} is outside [1, {MAX_LEVELS}]")
        if side / 2 ** (levels - 1) < 3:
            most = (side // 3).bit_length()  # the most levels keeping side / 2^(levels - 1) >= 3
            raise ParameterError(f"levels = {levels} shrinks the smallest side ({side} pixels) below 3 "
                                 f"pixels; use at most {most} level{'s' if most > 1 else ''}")


def analogy(a, a_prime, b, *, kappa: float = DEFAULT_KAPPA, levels: int | None = None,
            backend: str = "device", runtime=None, quiet: bool = True) -> AnalogyResult:
    """B' such that A : A' :: B : B'. Images (rows, columns[, channels]); A and A' the same size,
    B any size. `levels` None: auto_levels. `kappa` >= 0: the coherence weight (small for
    filters such as blurs, larger, 2-25, for texture-by-numbers)."""
    a, a_prime, b = (image_array(x, n, channels=(1, 3)) for x, n in ((a, "A"), (a_prime, "A'"), (b, "B")))
    check_analogy_inputs(a, a_prime, b, kappa, levels)
    if backend not in ("device", "numpy"):
        raise ParameterError(f"backend = {backend!r}: use one of device, numpy")
    check_runtime(runtime)
    levels = auto_levels(a.shape, b.shape) if levels is None else int(levels)
    runtime = (runtime or get_runtime()) if backend == "device" else None
    y_a, y_ap = remap(luminance(a), luminance(a_prime), luminance(b))
    y_b = luminance(b)
    # a feature is 5x5 + 3x3 + 3x3 + 12 values (features): spreads whose squared distances
    # overflow float32 made every distance inf (1e30 pixels took one source pixel everywhere)
    terms = 25 + 9 + 9 + 12
    for y, name in ((y_a, "A (remapped to B's luminance)"), (y_ap, "A' (remapped)"), (y_b, "B")):
        check_value_range(y, name, terms, "the analogy's feature distances")
    pa, pap, pb = pyramid(y_a, levels), pyramid(y_ap, levels), pyramid(y_b, levels)
    work = sum(len(wavefronts(*pb[l].shape)[1]) - 1 if backend == "device" else pb[l].size for l in range(levels))
    progress = Progress(work, "analogy", quiet=quiet)
    start = time.perf_counter()
    bp_coarse, fractions, level_seconds = None, [], []
    result = None
    for l in range(levels - 1, -1, -1):  # coarse to fine; l = 0 is the finest
        t0 = time.perf_counter()
        coarse = l + 1 < levels
        fa, weights, first = features(pa[l], pap[l], pa[l + 1] if coarse else None, pap[l + 1] if coarse else None)
        fb, _, _ = features(pb[l], None, pb[l + 1] if coarse else None, bp_coarse)
        factor = 1.0 + 2.0 ** (-l) * kappa  # 2^(level - finest), level counted from the coarsest
        args = (fa, fb, weights, first, pap[l], pa[l].shape, pb[l].shape, factor)
        result = (level_device(*args, runtime, progress) if backend == "device" else
                  level_numpy(*args, progress))
        bp_coarse = result.b_prime.astype(np.float64)
        fractions.append(float(result.coherent.mean()))
        level_seconds.append(time.perf_counter() - t0)
    progress.close()
    seconds = time.perf_counter() - start
    y = result.b_prime.astype(np.float64)
    if b.shape[2] == 3:
        yiq = rgb_to_yiq(b)
        yiq[:, :, 0] = y
        image = yiq_to_rgb(yiq).astype(np.float32)
    else:
        image = y[:, :, None].astype(np.float32)
    src = np.stack(np.divmod(result.source, a.shape[1]), axis=-1).astype(np.int32)
    return AnalogyResult(image, y.astype(np.float32), src, levels, float(kappa), fractions, seconds, level_seconds)
