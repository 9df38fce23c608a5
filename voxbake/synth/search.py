"""Neighbourhood searches over an exemplar, on the OpenCL device (kernels in vb_synth.cl), with
plain numpy brute forces of the same searches beside them (for tests and benchmarks).

Two searches cover exemplar-based synthesis:

* **Window search** (Efros-Leung, image quilting, texture transfer): the weighted SSD of one
  query window (h, w, C) against every h x w window of an exemplar (H, W, C) that lies wholly
  inside it (windows never wrap around its edges)::

      error[i, j] = sum_{y, x, c} weight[y, x, c] * (exemplar[i + y, j + x, c] - query[y, x, c])^2

  for i in [0, H - h], j in [0, W - w]. Zero weights mark unknown pixels (masked windows); only
  pixels with a weight are sent to the device, so a thin overlap strip costs its own size.
  ``errors`` returns the whole map, ``best`` the first (row-major) least error.
* **Vector search** (image analogies, solid synthesis): the weighted SSD of query feature
  vectors (Q, D) against a set of candidate vectors (N, D), with fixed weights (D,) and an
  optional 0/1 mask per query for dimensions it lacks::

      error[q, n] = sum_d weight[d] * mask[q, d] * (candidates[n, d] - queries[q, d])^2

  (computed with sqrt(weight) folded into both sides, see vb_synth_search.h)
  ``errors`` returns the (Q, N) matrix, ``best`` per query the lowest index of least error and
  that error. Host arrays are item-major (N, D); the device holds them dimension-major (D, N).

Each class takes the exemplar (or candidate set) once and keeps it on the device, so that many
queries reuse it; window searches count their calls and seconds (``calls``, ``seconds``). The ``Numpy*`` classes have the same interface and compute the same sums.
All device programs come from one build of vb_synth.cl per context (sizes are arguments).
"""

from __future__ import annotations

import time

import numpy as np
import pyopencl as cl

from voxbake.errors import GridTooLargeError, ParameterError
from voxbake.opencl.programs import Program, get_program
from voxbake.opencl.runtime import Runtime, get_runtime
from voxbake.opencl.tuning import padded_launch

RUN = 16  # VB_SYNTH_RUN: window candidates per work-item
QUERIES = 8  # VB_SYNTH_QUERIES: queries a work-group of a vector search compares at once
MAX_DIMS = 256  # VB_SYNTH_MAX_DIMS in vb_synth.cl: the local-memory query of vector searches
BACKENDS = ("device", "numpy")
# Work-groups of the window search, (runs, candidate rows): PoCL's own choice was a new shape,
# so a new compile, for each exemplar size, and at 200 x 200 (15 x 15 windows, AMD Zen 2) took
# 1.43 ms a query against 0.73-0.81 for (4, 4), (2, 8) or (1, 16).
WINDOW_GROUP = (4, 4)
ERRORS_GROUP = (64, 1)  # the vector search's error matrix, (candidates, queries)


def program(runtime: Runtime) -> Program:
    """vb_synth.cl built for `runtime` (once per context; no build variants)."""
    return get_program(runtime, "vb_synth.cl", {})


def group_size(runtime: Runtime) -> int:
    """Work-group size of the vector searches: 1 on a CPU, where PoCL's loop over a group's
    work-items spoiled the explicit vectors (1.7 against 5.9 G weighted squared differences
    per second on 2 cores), and the groups (8 queries each) spread over the cores; 64 elsewhere."""
    return int(min(runtime.device.max_work_group_size, 1 if runtime.is_cpu else 64))


def padded(count: int) -> int:
    """`count` rounded up to a whole number of runs (the stride of dimension-major sets)."""
    return -(-count // RUN) * RUN


def dimension_major(items: np.ndarray) -> np.ndarray:
    """(count, dims) item-major to the device's (dims, padded(count)) layout, zero-padded."""
    count, dims = items.shape
    out = np.zeros((dims, padded(count)), np.float32)
    out[:, :count] = items.T
    return out


def _check_fits(runtime: Runtime, nbytes: int, what: str) -> None:
    limit = runtime.device.max_mem_alloc_size
    if nbytes > limit:
        raise GridTooLargeError(f"{what} needs a {nbytes / 2**20:.0f} MiB device buffer, more than the "
                                f"device's largest ({limit / 2**20:.0f} MiB); use a smaller exemplar")


def _as_image(array, what: str) -> np.ndarray:
    a = np.asarray(array, dtype=np.float32)
    if a.ndim == 2:
        a = a[:, :, None]
    if a.ndim != 3:
        raise ParameterError(f"{what} must be (rows, columns) or (rows, columns, channels), got {a.shape}")
    return np.ascontiguousarray(a)


class WindowSearch:
    """Every `window` = (h, w) window of `exemplar` (rows, columns[, channels]) on the device."""

    backend = "device"

    def __init__(self, exemplar, window: tuple[int, int], runtime: Runtime | None = None):
        self.exemplar = _as_image(exemplar, "exemplar")
        self.h, self.w = (int(v) for v in window)
        rows, cols, self.channels = self.exemplar.shape
        if not (1 <= self.h <= rows and 1 <= self.w <= cols):
            raise ParameterError(f"a {self.h}x{self.w} window does not fit in a {rows}x{cols} exemplar")
        self.shape = (rows - self.h + 1, cols - self.w + 1)  # candidate windows (top-left corners)
        self.runtime = runtime or get_runtime()
        _check_fits(self.runtime, self.exemplar.nbytes, "the exemplar")
        self.kernel = program(self.runtime).kernel("vb_synth_window_errors")
        mf = cl.mem_flags
        ctx = self.runtime.context
        # planar, each plane padded by a run so the last run of the last row stays in the buffer
        self.plane = rows * cols + RUN
        planar = np.zeros((self.channels, self.plane), np.float32)
        planar[:, :rows * cols] = np.moveaxis(self.exemplar, 2, 0).reshape(self.channels, -1)
        self.ex_buf = cl.Buffer(ctx, mf.READ_ONLY | mf.COPY_HOST_PTR, hostbuf=planar)
        self.stride = -(-self.shape[1] // RUN) * RUN
        self.errors_host = np.empty((self.shape[0], self.stride), np.float32)
        self.err_buf = cl.Buffer(ctx, mf.WRITE_ONLY, self.errors_host.nbytes)
        taps = self.h * self.w  # room for every tap: reused by each query
        self.tap_bufs = [cl.Buffer(ctx, mf.READ_ONLY, taps * 4 * n) for n in (1, self.channels, self.channels)]
        self.calls, self.seconds = 0, 0.0

    def _taps(self, values, weights):
        values = np.asarray(values, np.float32).reshape(self.h, self.w, -1)
        weights = np.asarray(weights, np.float32)
        if weights.ndim == 2:  # one weight per pixel, the same for every channel
            weights = np.repeat(weights[:, :, None], self.channels, axis=2)
        weights = weights.reshape(self.h, self.w, -1)
        if values.shape[2] != self.channels or weights.shape[2] != self.channels:
            raise ParameterError(f"query has {values.shape[2]} channels, the exemplar {self.channels}")
        flat_w = weights.reshape(-1, self.channels)
        active = np.flatnonzero(flat_w.any(axis=1))
        ys, xs = np.divmod(active, self.w)
        offsets = (ys * self.exemplar.shape[1] + xs).astype(np.int32)
        return (offsets, np.ascontiguousarray(values.reshape(-1, self.channels)[active]),
                np.ascontiguousarray(flat_w[active]), ys, xs)

    def errors(self, values, weights) -> np.ndarray:
        """Error map (rows - h + 1, columns - w + 1) of the query window `values` (h, w, C) with
        `weights` (h, w, C) or (h, w); all zeros when no weight is set."""
        start = time.perf_counter()
        offsets, tv, tw, _, _ = self._taps(values, weights)
        rows, cols = self.shape
        if len(offsets) == 0:
            out = np.zeros(self.shape, np.float32)
        else:
            queue = self.runtime.queue
            for buf, host in zip(self.tap_bufs, (offsets, tv, tw)):
                cl.enqueue_copy(queue, buf, host, is_blocking=False)  # the blocking read below waits
            launch = padded_launch((self.stride // RUN, rows), WINDOW_GROUP)
            event = self.kernel(queue, *launch, self.ex_buf, np.int32(self.channels), np.int32(self.plane),
                                np.int32(self.exemplar.shape[1]), np.int32(rows), np.int32(self.stride),
                                *self.tap_bufs, np.int32(len(offsets)), self.err_buf)
            cl.enqueue_copy(queue, self.errors_host, self.err_buf, wait_for=[event])
            out = self.errors_host[:, :cols].copy()
        self.calls += 1
        self.seconds += time.perf_counter() - start
        return out

    def best(self, values, weights) -> tuple[int, int, float]:
        """(row, column, error) of the least-error window (the first in row-major order on ties)."""
        e = self.errors(values, weights)
        i = int(np.argmin(e))
        return (*divmod(i, e.shape[1]), float(e.flat[i]))


class NumpyWindowSearch(WindowSearch):
    """The same window search as plain numpy: one vectorised pass over all candidate windows per
    known tap, summed in the device's order (taps, then channels) in float32."""

    backend = "numpy"

    def __init__(self, exemplar, window: tuple[int, int], runtime=None):
        self.exemplar = _as_image(exemplar, "exemplar")
        self.h, self.w = (int(v) for v in window)
        rows, cols, self.channels = self.exemplar.shape
        if not (1 <= self.h <= rows and 1 <= self.w <= cols):
            raise ParameterError(f"a {self.h}x{self.w} window does not fit in a {rows}x{cols} exemplar")
        self.shape = (rows - self.h + 1, cols - self.w + 1)
        self.planes = np.ascontiguousarray(np.moveaxis(self.exemplar, 2, 0))  # as the device's
        self.calls, self.seconds = 0, 0.0

    def errors(self, values, weights) -> np.ndarray:
        start = time.perf_counter()
        _, tv, tw, ys, xs = self._taps(values, weights)
        rows, cols = self.shape
        e = np.zeros(self.shape, np.float32)
        for k in range(len(ys)):
            win = self.planes[:, ys[k]:ys[k] + rows, xs[k]:xs[k] + cols]
            for c in range(self.channels):
                d = win[c] - tv[k, c]
                e += tw[k, c] * (d * d)
        self.calls += 1
        self.seconds += time.perf_counter() - start
        return e


def _as_vectors(array, what: str) -> np.ndarray:
    a = np.asarray(array, dtype=np.float32)
    if a.ndim != 2:
        raise ParameterError(f"{what} must be (count, dims), got {a.shape}")
    if a.shape[1] > MAX_DIMS:
        raise ParameterError(f"{what} has {a.shape[1]} dims; vector searches take at most {MAX_DIMS}")
    return a


class VectorSearch:
    """Nearest feature vectors among `candidates` (N, D) under fixed `weights` (D,) (default
    all 1), kept on the device dimension-major with sqrt(weights) folded in."""

    backend = "device"

    def __init__(self, candidates, weights=None, runtime: Runtime | None = None):
        self.candidates = _as_vectors(candidates, "candidates")
        self.count, self.dims = self.candidates.shape
        w = np.ones(self.dims, np.float32) if weights is None else np.asarray(weights, np.float32)
        if w.shape != (self.dims,) or not (np.isfinite(w).all() and (w >= 0).all()):
            raise ParameterError(f"weights must be {self.dims} finite values >= 0")
        self.scale = np.sqrt(w).astype(np.float32)
        self.scaled = self.candidates * self.scale
        self._device(runtime)

    def _device(self, runtime):
        self.runtime = runtime or get_runtime()
        _check_fits(self.runtime, self.candidates.nbytes, "the candidate features")
        self.program = program(self.runtime)
        mf = cl.mem_flags
        self.stride = padded(self.count)
        self.buf = cl.Buffer(self.runtime.context, mf.READ_ONLY | mf.COPY_HOST_PTR,
                             hostbuf=dimension_major(self.scaled))

    def _queries(self, queries, mask):
        q = _as_vectors(queries, "queries")
        if q.shape[1] != self.dims:
            raise ParameterError(f"queries have {q.shape[1]} dims, the candidates {self.dims}")
        m = np.ones_like(q) if mask is None else np.broadcast_to(np.asarray(mask, np.float32), q.shape)
        if not np.isin(m, (0.0, 1.0)).all():
            raise ParameterError("a mask holds only 0 (dimension left out) and 1")
        return q * self.scale, m

    def _upload(self, q, m):
        mf = cl.mem_flags
        ctx = self.runtime.context
        return [cl.Buffer(ctx, mf.READ_ONLY | mf.COPY_HOST_PTR, hostbuf=np.ascontiguousarray(a.T))
                for a in (q, m)]

    def errors(self, queries, mask=None) -> np.ndarray:
        """Error matrix (Q, N): sum_d weight[d] * mask[q, d] * (candidates[n, d] - queries[q, d])^2,
        `mask` (D,) or (Q, D) of 0/1 (default all 1)."""
        q, m = self._queries(queries, mask)
        out = np.empty((len(q), self.count), np.float32)
        _check_fits(self.runtime, out.nbytes, "the error matrix")
        ctx, queue = self.runtime.context, self.runtime.queue
        qbuf, mbuf = self._upload(q, m)
        obuf = cl.Buffer(ctx, cl.mem_flags.WRITE_ONLY, out.nbytes)
        event = self.program.kernel("vb_synth_vector_errors")(
            queue, *padded_launch((self.count, len(q)), ERRORS_GROUP), self.buf, np.int32(self.count),
            np.int32(self.stride), qbuf, mbuf, np.int32(len(q)), np.int32(self.dims), obuf)
        cl.enqueue_copy(queue, out, obuf, wait_for=[event])
        return out

    def best(self, queries, mask=None) -> tuple[np.ndarray, np.ndarray]:
        """(index (Q,) int32, error (Q,) float32) of each query's nearest candidate, the lowest
        index on ties."""
        q, m = self._queries(queries, mask)
        ctx, queue = self.runtime.context, self.runtime.queue
        qbuf, mbuf = self._upload(q, m)
        index, error = np.empty(len(q), np.int32), np.empty(len(q), np.float32)
        ibuf = cl.Buffer(ctx, cl.mem_flags.WRITE_ONLY, index.nbytes)
        ebuf = cl.Buffer(ctx, cl.mem_flags.WRITE_ONLY, error.nbytes)
        size = group_size(self.runtime)
        local = cl.LocalMemory
        groups = -(-len(q) // QUERIES)
        event = self.program.kernel("vb_synth_vector_best")(
            queue, (size * groups,), (size,), self.buf, np.int32(self.count), np.int32(self.stride), qbuf, mbuf,
            np.int32(len(q)), np.int32(self.dims), np.int32(not (m == 1).all()), ibuf, ebuf,
            local(4 * QUERIES * self.dims), local(4 * QUERIES * self.dims), local(4 * QUERIES * size),
            local(4 * QUERIES * size))
        cl.enqueue_copy(queue, index, ibuf, wait_for=[event])
        cl.enqueue_copy(queue, error, ebuf)
        return index, error


class NumpyVectorSearch(VectorSearch):
    """The same vector search as plain numpy brute force, one query at a time, float32."""

    backend = "numpy"

    def _device(self, runtime):
        pass

    def errors(self, queries, mask=None) -> np.ndarray:
        q, m = self._queries(queries, mask)
        return np.stack([((self.scaled - q[i]) ** 2) @ m[i] for i in range(len(q))])

    def best(self, queries, mask=None) -> tuple[np.ndarray, np.ndarray]:
        q, m = self._queries(queries, mask)
        index, error = np.empty(len(q), np.int32), np.empty(len(q), np.float32)
        for i in range(len(q)):
            e = ((self.scaled - q[i]) ** 2) @ m[i]
            index[i] = np.argmin(e)
            error[i] = e[index[i]]
        return index, error


def check_runtime(runtime) -> None:
    """Refuse a `runtime` that is neither a Runtime nor None (a string failed as an
    AttributeError deep in the search)."""
    if runtime is not None and not isinstance(runtime, Runtime):
        raise ParameterError(f"runtime = {runtime!r} must be a Runtime (voxbake.get_runtime), or None")


def window_search(exemplar, window, backend: str = "device", runtime: Runtime | None = None) -> WindowSearch:
    """A WindowSearch on the device or its numpy twin."""
    if backend not in BACKENDS:
        raise ParameterError(f"backend = {backend!r}: use one of {', '.join(BACKENDS)}")
    check_runtime(runtime)
    return (WindowSearch if backend == "device" else NumpyWindowSearch)(exemplar, window, runtime)
