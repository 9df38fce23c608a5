"""Solid texture synthesis from 2D exemplars (Kopf, Fu, Cohen-Or, Deussen, Lischinski, Wong,
"Solid Texture Synthesis from 2D Exemplars", SIGGRAPH 2007).

A solid S of res^3 voxels is made whose slices along x, y and z look like the exemplar of that
axis. It minimises the robust energy E = sum over voxels v and axes i of |s_v,i - e_v,i|^r
(r = 0.8), s_v,i being the n x n window of the slice of normal i centred at v and e_v,i the
exemplar window nearest to it, by alternating two steps on the device (vb_solid.cl):

- search: for every voxel and axis, the nearest exemplar window in a PCA basis of the
  exemplar's windows (the components that keep `pca_variance` of their variance, at most
  `max_dims`), among every window wholly inside the exemplar ("exact") or among the
  k-coherent candidates of the previous matches ("coherent", Tong et al. 2002: for each voxel
  of the window, its match shifted back, and the k - 1 windows most like that one); the
  previous match is kept where it is at least as near in the full space, so a search never
  raises the energy;
- update: each voxel the weighted average of the colours that the matches of the 3 n^2 windows
  covering it put there, each window weighted |s - e|^(r - 2) (iteratively re-weighted least
  squares of the robust energy) and each colour divided by 1 + its histogram excess, the
  amount by which the averages over-represent its bin against the exemplar (histogram
  matching, Kopf et al. section 4; 16 bins a channel over the exemplars' range, re-counted
  after every update); then, with `histogram_transfer`, the solid's per-channel histogram is
  moved (that much) to the exemplars' exactly.

Coarse to fine: `levels` resolutions, each half the next along every axis, with a Gaussian
pyramid of the exemplars; the coarsest starts from random exemplar colours (and one exact
search), each finer level from the trilinear upsampling of the one below and its matches
doubled (the coherent search's start). A periodic solid wraps its windows around the faces,
so it tiles; a non-periodic one is synthesized n - 1 voxels larger on every face, using only
windows wholly inside, and cropped, so that every voxel kept is a window centre covered by
whole windows on both sides.

The energy reported per iteration is the mean over windows of |s - e|^r, colours in [0, 1]
in the exemplar's encoding; one search more than updates at each level, so a level of k
iterations reports k + 1 energies (the start, then after each update).

Slices are seen from the positive side of their normal, y up where it lies in the slice: the
slice of normal z has columns along +x and rows down -y (the EXR writer's view), normal x has
columns along -z and rows down -y, normal y has columns along +x and rows down +z. Volumes are
indexed [x, y, z]; exemplars [row, column, channel].
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import time
from typing import Callable

import numpy as np
import pyopencl as cl

from voxbake.checks import is_integer, is_number, plain_python
from voxbake.domain.grid import Grid
from voxbake.errors import OutputError, ParameterError
from voxbake.files.vdb import VolumeGrid
from voxbake.opencl import memory
from voxbake.opencl.memory import check_dense_fits, check_host_fits
from voxbake.opencl.programs import get_program
from voxbake.opencl.runtime import Runtime, get_runtime
from voxbake.opencl.tuning import padded_launch
from voxbake.synth.exemplar import as_exemplar, pyramid, srgb_to_linear
from voxbake.synth.images import check_seed
from voxbake.synth.search import check_runtime

HIST_BINS = 16
# Floor of a window's distance in its IRLS weight |d|^(r-2), which is infinite at d = 0 (a
# window equal to its match); 1e-3 is far below one 8-bit step over a window.
D_MIN = 1e-3
AXES = "xyz"
SEARCHES = ("coherent", "exact")
# Column and row steps of each axis's slices (see the module docstring and vb_solid.cl).
COL = np.array([(0, 0, -1), (1, 0, 0), (1, 0, 0)])
ROW = np.array([(0, -1, 0), (0, 0, 1), (0, -1, 0)])
# Coherence sets leave out windows this near (in pixels, either axis) to the one they serve:
# its shifted neighbours, which the coherent search reaches anyway by its shifts.
COHERENCE_EXCLUDE = 2
# Per voxel on the device: solid in and out (float4 each), and match, distance and weight
# for each of the three axes.
FLOATS_PER_VOXEL = 4 + 4 + 3 * 3
MAX_RESOLUTION = 1 << 20  # far past any memory; a resolution of 10**400 failed in float division
# Host bytes, measured with tracemalloc: the PCA holds about 21 per window float (the windows
# as float32, then float64 and centred), the coherence sets about 30 per (chunk, candidate) pair.
PCA_BYTES = 24
COHERENCE_BYTES = 32
COHERENCE_CHUNK = 1024


@dataclasses.dataclass(frozen=True)
class SolidSettings:
    """Parameters of a synthesis. `resolution`: voxels along each axis of the finest solid;
    `levels`: resolutions coarse to fine (each half the next); `iterations`: search + update
    steps per level (each level ends with one more search, which measures its final energy);
    `neighbourhood`: odd window side n in pixels (voxels); `pca_variance`: fraction of the
    exemplar windows' variance the search basis keeps (1 = the full space, an exact search);
    `max_dims`: at most this many PCA components; `robust_r`: the energy's exponent r;
    `search`: "coherent" (k-coherence candidates, fast) or "exact" (all candidates, brute
    force in the PCA space); `coherence`: k, the candidates per neighbour in the coherent search;
    `histogram_strength`: scale of the histogram excess in the weights (0: none);
    `histogram_transfer`: after every update, blend this much of the solid's per-channel
    histogram transfer to the exemplars' (0: none, 1: the exact histogram);
    `size`: edge of the cube in world units (its lower corner at the origin)."""

    resolution: int = 64
    levels: int = 3
    iterations: int = 3
    neighbourhood: int = 7
    periodic: bool = False
    seed: int = 0
    pca_variance: float = 0.95
    max_dims: int = 32
    robust_r: float = 0.8
    search: str = "coherent"
    coherence: int = 4
    histogram_strength: float = 1.0
    histogram_transfer: float = 1.0
    size: float = 1.0

    def __post_init__(self):
        # numpy's scalars are numbers as Python's are; kept as Python's, which the VDB's
        # metadata and JSON take (json.dumps refused an np.float32)
        def integer(name, low, high):
            v = getattr(self, name)
            if not is_integer(v) or not low <= v <= high:
                raise ParameterError(f"{name} = {v!r} must be an integer in [{low}, {high}]")
            object.__setattr__(self, name, int(v))

        integer("resolution", 1, MAX_RESOLUTION)
        integer("levels", 1, 8)
        integer("iterations", 1, 100)
        integer("neighbourhood", 3, 15)
        integer("max_dims", 1, 256)
        object.__setattr__(self, "seed", check_seed(self.seed))  # < 2^63: the VDB stores it as int64
        integer("coherence", 1, 32)
        if not isinstance(self.periodic, (bool, np.bool_)):  # "no" would be true
            raise ParameterError(f"periodic = {self.periodic!r} must be True or False")
        object.__setattr__(self, "periodic", bool(self.periodic))
        if not isinstance(self.search, str) or self.search not in SEARCHES:
            raise ParameterError(f"search = {self.search!r}: use one of {', '.join(SEARCHES)}")
        if self.neighbourhood % 2 == 0:
            raise ParameterError(f"neighbourhood = {self.neighbourhood} must be odd (a window centred on its voxel)")
        for name, low, high in (("pca_variance", 0.0, 1.0), ("robust_r", 0.1, 2.0),
                                ("histogram_strength", 0.0, 100.0), ("histogram_transfer", 0.0, 1.0)):
            v = getattr(self, name)
            if not is_number(v) or not (low <= v <= high) or (name == "pca_variance" and v == 0.0):
                raise ParameterError(f"{name} = {v!r} must be a number in {'(' if name == 'pca_variance' else '['}"
                                     f"{low}, {high}]")
            object.__setattr__(self, name, float(v))
        if not is_number(self.size) or not self.size > 0:
            raise ParameterError(f"size = {self.size!r} must be a positive number (world units)")
        object.__setattr__(self, "size", float(self.size))

    def level_resolutions(self) -> list[int]:
        return [max(1, round(self.resolution / 2 ** (self.levels - 1 - k))) for k in range(self.levels)]


# ----------------------------------------------------------------------------------------------
# Exemplar windows and their PCA basis


def exemplar_windows(image: np.ndarray, n: int) -> np.ndarray:
    """Every n x n window wholly inside `image` [row, column, 3] as rows of n*n*3 floats, in
    the kernel's order j = (row offset * n + column offset) * 3 + channel; window m is centred
    at row h + m // (columns - n + 1), column h + m % (columns - n + 1), h = n // 2."""
    w = np.lib.stride_tricks.sliding_window_view(image, (n, n), axis=(0, 1))  # (R, C, 3, n, n)
    return np.ascontiguousarray(w.transpose(0, 1, 3, 4, 2).reshape(-1, n * n * 3), dtype=np.float32)


@dataclasses.dataclass
class NeighbourhoodPCA:
    """PCA basis of an exemplar's windows: `mean` (dfull,), `basis` (dfull, D) whose first
    `dims` columns are the principal directions and the rest zero (D a multiple of 8, the
    kernel's float8 width), the candidates' coefficients `coeff` (M, D) and squared norms."""

    mean: np.ndarray
    basis: np.ndarray
    dims: int
    explained: float
    coeff: np.ndarray
    norm2: np.ndarray

    @property
    def width(self) -> int:
        return self.basis.shape[1]


def neighbourhood_pca(image: np.ndarray, n: int, variance: float = 0.95, max_dims: int = 32,
                      width: int | None = None) -> NeighbourhoodPCA:
    """The PCA search space of `image`'s n x n windows: the fewest components keeping
    `variance` of the variance (all of them when variance >= 1: an exact search), at most
    `max_dims` (unless variance >= 1), zero-padded to `width` (default the next multiple of 8)."""
    X = exemplar_windows(image, n).astype(np.float64)
    mean = X.mean(axis=0)
    centred = X - mean
    # eigh of the (dfull x dfull) covariance: cheaper than an SVD of the (M x dfull) windows
    evals, evecs = np.linalg.eigh(centred.T @ centred)
    order = np.argsort(evals)[::-1]
    evals, evecs = np.clip(evals[order], 0, None), evecs[:, order]
    total = float(evals.sum())
    if variance >= 1.0:
        dims = X.shape[1]
    else:
        kept = np.cumsum(evals) / total if total > 0 else np.ones_like(evals)
        dims = int(min(max_dims, np.searchsorted(kept, variance) + 1))
    explained = float(evals[:dims].sum() / total) if total > 0 else 1.0
    width = width or 8 * math.ceil(dims / 8)
    basis = np.zeros((X.shape[1], width), dtype=np.float64)
    basis[:, :dims] = evecs[:, :dims]
    coeff = centred @ basis
    return NeighbourhoodPCA(mean.astype(np.float32), basis.astype(np.float32), dims, explained,
                            coeff.astype(np.float32), (coeff ** 2).sum(axis=1).astype(np.float32))


def coherence_sets(pca: NeighbourhoodPCA, cand_shape: tuple[int, int], k: int,
                   chunk: int = COHERENCE_CHUNK) -> np.ndarray:
    """(M, k) int32: for each candidate m, m itself and the k - 1 candidates nearest to it in
    the PCA space among those more than COHERENCE_EXCLUDE pixels away (nearest first)."""
    rows, cols = cand_shape
    M = rows * cols
    out = np.empty((M, k), dtype=np.int32)
    out[:, 0] = np.arange(M)
    if k == 1:
        return out
    r_all, c_all = np.divmod(np.arange(M), cols)
    coeff = pca.coeff.astype(np.float32)
    for lo in range(0, M, chunk):
        hi = min(M, lo + chunk)
        scores = pca.norm2[None, :] - 2.0 * (coeff[lo:hi] @ coeff.T)  # |c|^2 - 2 q.c
        near = (np.abs(r_all[lo:hi, None] - r_all[None, :]) <= COHERENCE_EXCLUDE) & (
            np.abs(c_all[lo:hi, None] - c_all[None, :]) <= COHERENCE_EXCLUDE)
        scores[near] = np.inf
        take = min(k - 1, M - 1)
        part = np.argpartition(scores, take - 1, axis=1)[:, :take] if take < M else np.argsort(scores, axis=1)
        order = np.take_along_axis(scores, part, axis=1).argsort(axis=1, kind="stable")
        best = np.take_along_axis(part, order, axis=1)
        out[lo:hi, 1:1 + take] = best
        if take < k - 1:  # an exemplar with fewer candidates than k: repeat the nearest
            out[lo:hi, 1 + take:] = best[:, :1]
    return out


def upsample_matches(match: np.ndarray, coarse_dims, fine_dims, coarse_cand: tuple[int, int],
                     fine_cand: tuple[int, int], n: int, periodic: bool, pad_coarse: int = 0,
                     pad_fine: int = 0) -> np.ndarray:
    """Matches (voxels, 3) of a coarse level carried to the finer one: fine voxel v takes the
    match of the coarse voxel under it (or, where that has none, of the nearest one that has),
    doubled and shifted by v's offset within it along the slice's rows and columns. The pads
    are the voxels added on each face at the two levels (level_padding)."""
    h = n // 2
    cd = np.array(coarse_dims)
    v = np.stack(np.meshgrid(*[np.arange(d) for d in fine_dims], indexing="ij"), axis=-1).reshape(-1, 3)
    under = np.floor_divide(v - pad_fine, 2) + pad_coarse
    out = np.empty((len(v), 3), dtype=np.int32)
    for a in range(3):
        vc = np.mod(under, cd) if periodic else np.clip(under, 0, cd - 1)
        if not periodic:  # coarse voxels near the faces have no window: the nearest that has
            plane = np.abs(COL[a]) + np.abs(ROW[a])
            vc = np.where(plane > 0, np.clip(vc, h, np.maximum(h, cd - 1 - h)), vc)
        m = match[(vc[:, 0] * cd[1] + vc[:, 1]) * cd[2] + vc[:, 2], a].astype(np.int64)
        m = np.maximum(m, 0)
        rc, cc = np.divmod(m, coarse_cand[1])
        delta = (v - pad_fine) - 2 * (vc - pad_coarse)
        if periodic:  # the wrap is a whole number of coarse voxels: keep only the offset within
            delta = np.mod(delta, 2)
        rf = 2 * (rc + h) + delta @ ROW[a] - h
        cf = 2 * (cc + h) + delta @ COL[a] - h
        out[:, a] = np.clip(rf, 0, fine_cand[0] - 1) * fine_cand[1] + np.clip(cf, 0, fine_cand[1] - 1)
    return out


# ----------------------------------------------------------------------------------------------
# The device steps


class SolidSearch:
    """Device state for one resolution: the exemplars (one per axis, all the same size), their
    PCA bases and candidates, and buffers for a solid of `dims` voxels. `search` and `update`
    are the two steps of an iteration; arrays in and out are on the host."""

    GROUP = 16  # work-items per group, the voxels padded to whole groups (PoCL's own choice measured no faster)

    def __init__(self, runtime: Runtime, exemplars, pcas, n: int, dims, periodic: bool):
        self.runtime, self.n, self.periodic = runtime, int(n), bool(periodic)
        self.dims = tuple(int(d) for d in dims)
        self.voxels = self.dims[0] * self.dims[1] * self.dims[2]
        check_dense_fits(runtime, self.voxels, FLOATS_PER_VOXEL, f"a solid of {self.dims} voxels",
                         "use a smaller resolution (synth solid --res)", "its synthesis")
        rows, cols = exemplars[0].shape[:2]
        self.ex_shape = (rows, cols)
        self.cand_w = cols - n + 1
        self.cand_h = rows - n + 1
        self.cand_count = self.cand_h * self.cand_w
        self.pcas = pcas
        width = max(p.width for p in pcas)
        self.width = width
        pad = lambda a, axis_len: np.pad(a, [(0, 0)] * (a.ndim - 1) + [(0, axis_len - a.shape[-1])])  # noqa: E731
        ctx = runtime.context
        ro = cl.mem_flags.READ_ONLY | cl.mem_flags.COPY_HOST_PTR
        rw = cl.mem_flags.READ_WRITE
        ex4 = np.zeros((3, rows, cols, 4), dtype=np.float32)
        for a, e in enumerate(exemplars):
            ex4[a, ..., :3] = e
        self.exemplar4 = ex4
        self.buf_exemplar = cl.Buffer(ctx, ro, hostbuf=ex4)
        self.buf_mean = cl.Buffer(ctx, ro, hostbuf=np.stack([p.mean for p in pcas]))
        self.buf_basis = cl.Buffer(ctx, ro, hostbuf=np.ascontiguousarray(np.stack([pad(p.basis, width) for p in pcas])))
        self.buf_coeff = cl.Buffer(ctx, ro, hostbuf=np.ascontiguousarray(np.stack([pad(p.coeff, width) for p in pcas])))
        self.buf_norm2 = cl.Buffer(ctx, ro, hostbuf=np.stack([p.norm2 for p in pcas]))
        v = self.voxels
        self.buf_solid = cl.Buffer(ctx, rw, v * 16)
        self.buf_solid_out = cl.Buffer(ctx, rw, v * 16)
        self.buf_prev = cl.Buffer(ctx, rw, v * 12)
        self.buf_match = cl.Buffer(ctx, rw, v * 12)
        self.buf_d2 = cl.Buffer(ctx, rw, v * 12)
        self.buf_weight = cl.Buffer(ctx, rw, v * 12)
        self.buf_excess = cl.Buffer(ctx, rw, 3 * HIST_BINS * 4)
        self.buf_kset, self.k = None, 0
        self.program = get_program(runtime, "vb_solid.cl", {"VB_SOLID_DIMS": str(width)})
        self.search_seconds = 0.0
        self.update_seconds = 0.0

    def _args_common(self):
        return (np.array([*self.dims, 0], dtype=np.int32), np.int32(self.periodic), np.int32(self.n))

    def _ex(self):
        return np.array([self.ex_shape[1], self.ex_shape[0]], dtype=np.int32)

    def search(self, solid: np.ndarray, prev: np.ndarray | None = None, r: float = 0.8):
        """Matches (voxels, 3) int32 (-1 where no window fits), the full squared window
        distances (voxels, 3) and the IRLS weights (voxels, 3) for `solid` [x, y, z, 3]."""
        q = self.runtime.queue
        cl.enqueue_copy(q, self.buf_solid, _solid4(solid, self.dims))
        if prev is not None:
            cl.enqueue_copy(q, self.buf_prev, np.ascontiguousarray(prev, dtype=np.int32))
        k = self.program.kernel("vb_solid_search")
        event = k(q, *padded_launch((self.voxels, 3), (self.GROUP, 1)), self.buf_solid, *self._args_common(),
                  self.buf_exemplar, self._ex(), np.int32(self.cand_w), np.int32(self.cand_count),
                  self.buf_mean, self.buf_basis, self.buf_coeff, self.buf_norm2, self.buf_prev,
                  np.int32(prev is not None), self.buf_match, self.buf_d2)
        return self._results(event, r)

    def set_coherence(self, k: int) -> None:
        """Compute the coherence sets of k candidates (once per exemplar) for search_coherent."""
        sets, done = [], {}
        for p in self.pcas:
            if id(p) not in done:
                done[id(p)] = coherence_sets(p, (self.cand_h, self.cand_w), k)
            sets.append(done[id(p)])
        self.buf_kset = cl.Buffer(self.runtime.context, cl.mem_flags.READ_ONLY | cl.mem_flags.COPY_HOST_PTR,
                                  hostbuf=np.ascontiguousarray(np.stack(sets)))
        self.k = k

    def search_coherent(self, solid: np.ndarray, prev: np.ndarray, r: float = 0.8):
        """As `search`, over the k-coherent candidates of `prev` (a match for every voxel
        whose window fits); set_coherence first."""
        if self.buf_kset is None:
            raise ParameterError("search_coherent needs set_coherence(k) first")
        q = self.runtime.queue
        cl.enqueue_copy(q, self.buf_solid, _solid4(solid, self.dims))
        cl.enqueue_copy(q, self.buf_prev, np.ascontiguousarray(prev, dtype=np.int32))
        k = self.program.kernel("vb_solid_search_coherent")
        event = k(q, *padded_launch((self.voxels, 3), (self.GROUP, 1)), self.buf_solid, *self._args_common(),
                  self.buf_exemplar, self._ex(), np.int32(self.cand_w), np.int32(self.cand_h),
                  np.int32(self.cand_count), self.buf_mean, self.buf_basis, self.buf_coeff, self.buf_norm2,
                  self.buf_kset, np.int32(self.k), self.buf_prev, self.buf_match, self.buf_d2)
        return self._results(event, r)

    def _results(self, event, r: float):
        q = self.runtime.queue
        match = np.empty((self.voxels, 3), dtype=np.int32)
        d2 = np.empty((self.voxels, 3), dtype=np.float32)
        cl.enqueue_copy(q, match, self.buf_match, wait_for=[event])
        cl.enqueue_copy(q, d2, self.buf_d2)
        q.finish()
        self.search_seconds += (event.profile.end - event.profile.start) * 1e-9
        # IRLS weights of the robust energy sum |d|^r: |d|^(r - 2) (Kwatra et al. 2005)
        weight = np.where(match >= 0, np.maximum(np.sqrt(d2), D_MIN) ** (r - 2.0), 0.0).astype(np.float32)
        return match, d2, weight

    def update(self, solid: np.ndarray, match: np.ndarray, weight: np.ndarray,
               excess: np.ndarray, bins: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
        """The optimisation step: the new solid [x, y, z, 3] from the matches and weights of
        `search`, the histogram excess (3, HIST_BINS) and its `bins` (histogram_bins)."""
        q = self.runtime.queue
        cl.enqueue_copy(q, self.buf_solid, _solid4(solid, self.dims))
        cl.enqueue_copy(q, self.buf_match, np.ascontiguousarray(match, dtype=np.int32))
        cl.enqueue_copy(q, self.buf_weight, np.ascontiguousarray(weight, dtype=np.float32))
        cl.enqueue_copy(q, self.buf_excess, np.ascontiguousarray(excess, dtype=np.float32))
        k = self.program.kernel("vb_solid_update")
        event = k(q, *padded_launch((self.voxels,), (self.GROUP,)), self.buf_solid, self.buf_solid_out,
                  *self._args_common(), self.buf_exemplar, self._ex(), np.int32(self.cand_w), self.buf_match, self.buf_weight,
                  self.buf_excess, np.int32(HIST_BINS), np.array([*bins[0], 0], dtype=np.float32),
                  np.array([*bins[1], 0], dtype=np.float32))
        out = np.empty((self.voxels, 4), dtype=np.float32)
        cl.enqueue_copy(q, out, self.buf_solid_out, wait_for=[event])
        q.finish()
        self.update_seconds += (event.profile.end - event.profile.start) * 1e-9
        return out[:, :3].reshape(*self.dims, 3)


def _solid4(solid: np.ndarray, dims) -> np.ndarray:
    out = np.zeros((*dims, 4), dtype=np.float32)
    out[..., :3] = solid
    return out


def histogram_bins(exemplars) -> tuple[np.ndarray, np.ndarray]:
    """Per-channel bin origin and scale (bins per unit) spanning the exemplars' colour range,
    so a low-contrast photograph still spreads over all HIST_BINS bins."""
    flat = np.concatenate([np.asarray(e, dtype=np.float32).reshape(-1, 3) for e in exemplars])
    lo, hi = flat.min(axis=0), flat.max(axis=0)
    scale = np.where(hi > lo, HIST_BINS / np.maximum(hi - lo, 1e-12), 0.0)
    return lo.astype(np.float32), scale.astype(np.float32)


def histograms(values: np.ndarray, lo: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """Per-channel histograms (3, HIST_BINS) of (..., 3) values in the bins of histogram_bins,
    as fractions; values outside the range count in the end bins (as the kernel bins them)."""
    flat = np.asarray(values, dtype=np.float32).reshape(-1, 3)
    bins = np.clip(((flat - lo) * scale).astype(np.int64), 0, HIST_BINS - 1)
    return np.stack([np.bincount(bins[:, c], minlength=HIST_BINS) for c in range(3)]) / len(flat)


def histogram_excess(solid: np.ndarray, target: np.ndarray, lo, scale, strength: float) -> np.ndarray:
    """max(0, H_solid - H_target) per channel and bin, in units of a uniform histogram's bin
    (1 / HIST_BINS), times `strength`."""
    return (strength * HIST_BINS * np.maximum(0.0, histograms(solid, lo, scale) - target)).astype(np.float32)


def energy(d2: np.ndarray, match: np.ndarray, r: float) -> float:
    """The robust energy per window: mean over the windows searched of |s - e|^r."""
    valid = match >= 0
    return float(np.mean(np.sqrt(d2[valid].astype(np.float64)) ** r)) if valid.any() else 0.0


# ----------------------------------------------------------------------------------------------
# The solid as a texture, its files, and the synthesis


@dataclasses.dataclass
class SolidTexture:
    """A synthesized solid usable like any baked texture: `colour` float32 [x, y, z, 3] linear
    RGB on `grid` (voxel centres at grid.origin + index * voxel size); tiles when `periodic`."""

    colour: np.ndarray
    grid: Grid
    periodic: bool = False

    @property
    def density(self) -> np.ndarray:
        """Luminance [x, y, z] of the linear colour (Rec. 709 weights)."""
        from skimage.color import rgb2gray

        return np.ascontiguousarray(rgb2gray(self.colour), dtype=np.float32)

    def sample(self, points) -> np.ndarray:
        """Trilinear colour (N, 3) at world points (N, 3), e.g. rest positions: wrapped around
        the box when periodic, else clamped to the nearest voxel centre outside it."""
        from scipy.ndimage import map_coordinates

        p = np.asarray(points, dtype=np.float64)
        index = (p - np.asarray(self.grid.origin)) / self.grid.voxel_size
        mode = "grid-wrap" if self.periodic else "nearest"
        return np.stack([map_coordinates(self.colour[..., c], index.T, order=1, mode=mode)
                         for c in range(3)], axis=-1).astype(np.float32)

    def volume_grids(self, metadata: dict | None = None) -> list[VolumeGrid]:
        """`Cd` (Vec3, linear RGB) and `density` (luminance) for write_vdb or any other writer."""
        meta = {"voxbake:source": "solid synthesis", "voxbake:periodic": bool(self.periodic), **(metadata or {})}
        return [VolumeGrid("Cd", self.colour, self.grid, metadata=dict(meta)),
                VolumeGrid("density", self.density, self.grid, metadata=dict(meta))]


def read_solid(path) -> SolidTexture:
    """A solid written by write_solid (or any VDB with a dense Vec3 `Cd` grid of cubic voxels)
    back as a SolidTexture: its colour, grid (from the file's transform) and periodic flag."""
    from pathlib import Path

    from voxbake.openvdb_binding import vdb

    path = Path(path)
    if not path.is_file():
        raise ParameterError(f"{path}: no such VDB file")
    try:
        g = vdb.read(str(path), "Cd")
    except (KeyError, RuntimeError, ValueError, OSError) as err:
        raise ParameterError(f"{path}: no Vec3 grid 'Cd' to read ({err})") from None
    lo, hi = g.evalActiveVoxelBoundingBox()
    dims = tuple(int(h - l + 1) for l, h in zip(lo, hi))
    if min(dims) < 1 or g.activeVoxelCount() != dims[0] * dims[1] * dims[2]:
        raise ParameterError(f"{path}: grid 'Cd' is not dense ({g.activeVoxelCount()} active voxels in {dims})")
    size = g.transform.voxelSize()
    if not np.allclose(size, size[0]):
        raise ParameterError(f"{path}: grid 'Cd' has non-cubic voxels {tuple(size)}")
    colour = np.zeros((*dims, 3), dtype=np.float32)
    g.copyToArray(colour, ijk=lo)
    centre = np.asarray(g.transform.indexToWorld(tuple(int(v) for v in lo)), dtype=np.float64)
    grid = Grid(tuple(float(c - 0.5 * size[0]) for c in centre), float(size[0]), dims)
    return SolidTexture(colour, grid, bool(g["voxbake:periodic"]) if "voxbake:periodic" in g else False)


@dataclasses.dataclass
class LevelReport:
    resolution: int
    exemplar_shape: tuple[int, int]
    neighbourhood: int
    pca_dims: list[int]          # per axis
    pca_explained: list[float]   # fraction of the window variance the basis keeps, per axis
    energies: list[float]        # after 0, 1, ..., iterations updates
    search_seconds: float        # device time of the searches
    update_seconds: float
    seconds: float

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


@dataclasses.dataclass
class SolidSynthesis:
    """Result: the `texture`, the solid in the exemplars' encoding `encoded` [x, y, z, 3],
    one report a level (coarse first), slice statistics a axis and the total time."""

    texture: SolidTexture
    encoded: np.ndarray
    settings: SolidSettings
    levels: list[LevelReport]
    slice_stats: dict
    seconds: float
    device: str

    def to_dict(self) -> dict:
        return {"settings": dataclasses.asdict(self.settings), "device": self.device,
                "seconds": self.seconds, "grid": self.texture.grid.to_dict(),
                "levels": [lv.to_dict() for lv in self.levels], "slices": self.slice_stats}


def check_exemplars(exemplars, settings: SolidSettings) -> list[np.ndarray]:
    """Three exemplars (x, y, z) from one image or three, checked against the settings."""
    if isinstance(exemplars, np.ndarray) or not isinstance(exemplars, (list, tuple)):
        exemplars = [exemplars] * 3
    if len(exemplars) != 3:
        raise ParameterError(f"give one exemplar or three (x, y, z), got {len(exemplars)}")
    ex = [as_exemplar(e, f"exemplar {AXES[a]}") for a, e in enumerate(exemplars)]
    shapes = {e.shape for e in ex}
    if len(shapes) > 1:
        listed = ", ".join(f"{AXES[a]} {e.shape[1]}x{e.shape[0]}" for a, e in enumerate(ex))
        raise ParameterError(f"the exemplars must have the same size (one pyramid serves all three "
                             f"axes), got {listed}; resize them or use --exemplar-size")
    n, levels = settings.neighbourhood, settings.levels
    coarse_res = settings.level_resolutions()[0]
    if coarse_res < n:
        raise ParameterError(f"resolution {settings.resolution} over {levels} levels starts at "
                             f"{coarse_res}^3 voxels, fewer than the {n}x{n} neighbourhood: use fewer "
                             f"levels, a smaller neighbourhood or a larger resolution")
    rows, cols = ex[0].shape[:2]
    coarse = min(rows, cols) // 2 ** (levels - 1)
    if coarse < n + 1:
        raise ParameterError(f"a {cols}x{rows} exemplar over {levels} levels is {coarse} pixels at the "
                             f"coarsest, too few for {n}x{n} windows (at least {n + 1}): use fewer levels "
                             f"or a smaller neighbourhood")
    check_exemplar_memory(rows, cols, settings)
    return ex


def check_exemplar_memory(rows: int, cols: int, settings: SolidSettings) -> None:
    """Refuse, before any work, an exemplar whose windows' PCA (and, for the coherent search,
    coherence sets) would not fit the host's available memory (a 5000-pixel exemplar ended in
    a MemoryError of 27 GiB)."""
    n = settings.neighbourhood
    windows = (rows - n + 1) * (cols - n + 1)
    pca = PCA_BYTES * windows * n * n * 3
    coherent = settings.search == "coherent"
    need = max(pca, COHERENCE_BYTES * min(COHERENCE_CHUNK, windows) * windows) if coherent else pca
    host = memory.host_available_bytes()
    exact = coherent and host is not None and pca <= host  # the exact search would fit
    check_host_fits(need, f"the search of a {cols}x{rows} exemplar's {windows:,} {n}x{n} windows",
                    "use a smaller exemplar (synth solid --exemplar-size)" + (", or --search exact" if exact else ""))


def level_padding(settings: SolidSettings) -> list[int]:
    """Voxels added on every face at each level (coarse first) of a non-periodic solid, 2h =
    n - 1 (cropped at the end): every voxel of the result is the centre of a window on each
    axis and is covered by whole windows on both sides (with a pad of h, the outermost kept
    voxels, covered from one side only, came out faintly streaked)."""
    return [0 if settings.periodic else settings.neighbourhood - 1] * settings.levels


def window_mask(dims, n: int, periodic: bool) -> np.ndarray:
    """(voxels, 3) bool: whether the window of each voxel on each axis's slice fits in the
    solid (always, when periodic), as vb_solid_window_inside decides."""
    h = n // 2
    v = np.stack(np.meshgrid(*[np.arange(d) for d in dims], indexing="ij"), axis=-1).reshape(-1, 3)
    if periodic:
        return np.ones((len(v), 3), dtype=bool)
    inside = (v >= h) & (v <= np.array(dims) - 1 - h)  # per coordinate
    return np.stack([np.all(inside | ((np.abs(COL[a]) + np.abs(ROW[a])) == 0), axis=1) for a in range(3)], axis=1)


def _coarse_coordinate(i_fine: np.ndarray, pad_fine: int, pad_coarse: int) -> np.ndarray:
    """Padded coarse voxel coordinate (fractional) of the centre of padded fine voxel i."""
    return (i_fine - pad_fine + 0.5) / 2.0 - 0.5 + pad_coarse


def _upsample(solid: np.ndarray, size: int, pad_coarse: int, pad_fine: int, periodic: bool) -> np.ndarray:
    """Trilinear upsampling of a coarse solid [x, y, z, 3] to `size`^3 voxels of half the edge."""
    from scipy.ndimage import map_coordinates

    axis = _coarse_coordinate(np.arange(size, dtype=np.float64), pad_fine, pad_coarse)
    coords = np.stack(np.meshgrid(axis, axis, axis, indexing="ij"))
    mode = "grid-wrap" if periodic else "nearest"
    out = np.stack([map_coordinates(solid[..., c], coords, order=1, mode=mode) for c in range(3)], axis=-1)
    return np.clip(out, 0.0, 1.0).astype(np.float32)


def _transfer_histogram(solid: np.ndarray, pixels: np.ndarray, amount: float) -> np.ndarray:
    """Blend `amount` of the solid's per-channel histogram transfer to the exemplar pixels."""
    from skimage.exposure import match_histograms

    moved = match_histograms(solid.reshape(1, -1, 3), pixels[None], channel_axis=-1).reshape(solid.shape)
    return np.clip((1.0 - amount) * solid + amount * moved, 0.0, 1.0).astype(np.float32)


def slice_statistics(encoded: np.ndarray, exemplars, d2: np.ndarray, match: np.ndarray, n: int) -> dict:
    """Per axis: the 1-Wasserstein distance between each slice's colour distribution and the
    exemplar's (the largest over channels; median and maximum over slices) and the RMS colour
    difference per pixel between the windows and their matches."""
    from scipy.stats import wasserstein_distance

    stats = {}
    for a, ex in enumerate(exemplars):
        slices = np.moveaxis(encoded, a, 0)
        ref = ex.reshape(-1, 3)
        w = [max(wasserstein_distance(s.reshape(-1, 3)[:, c], ref[:, c]) for c in range(3)) for s in slices]
        valid = match[:, a] >= 0
        stats[AXES[a]] = {
            "histogram_w1_median": float(np.median(w)), "histogram_w1_max": float(np.max(w)),
            "window_rms": float(np.sqrt(d2[valid, a].astype(np.float64).mean() / (n * n * 3))),
            "mean": [float(v) for v in encoded.reshape(-1, 3).mean(axis=0)],
            "exemplar_mean": [float(v) for v in ref.mean(axis=0)],
            "std": [float(v) for v in encoded.reshape(-1, 3).std(axis=0)],
            "exemplar_std": [float(v) for v in ref.std(axis=0)]}
    return stats


def synthesize_solid(exemplars, settings: SolidSettings | None = None, *, runtime: Runtime | None = None,
                     on_iteration: Callable[[int, int, float], None] | None = None) -> SolidSynthesis:
    """Synthesize a solid from one exemplar image or three ([x, y, z]: the slices of normal x,
    y, z look like each). Images as `as_exemplar` takes them (in their own encoding, sRGB for
    photographs). `on_iteration(level, iteration, energy)` is called after every search."""
    start = time.perf_counter()
    if settings is not None and not isinstance(settings, SolidSettings):  # a dict failed as an AttributeError
        raise ParameterError(f"settings = {settings!r} must be a SolidSettings, or None for the defaults")
    check_runtime(runtime)
    if on_iteration is not None and not callable(on_iteration):  # it failed after the first search
        raise ParameterError(f"on_iteration = {on_iteration!r} must be a function of (level, iteration, energy), "
                             "or None")
    settings = settings or SolidSettings()
    ex = check_exemplars(exemplars, settings)
    runtime = runtime or get_runtime()
    padded = settings.resolution + 2 * level_padding(settings)[-1]
    check_dense_fits(runtime, padded ** 3, FLOATS_PER_VOXEL, f"a solid of {settings.resolution}^3 voxels",
                     "use a smaller resolution (synth solid --res)", "its synthesis")  # no sparse or streamed form
    same = all(e is ex[0] for e in ex) or all(np.array_equal(e, ex[0]) for e in ex)
    pyramids = [pyramid(e, settings.levels) for e in (ex[:1] if same else ex)]
    if same:
        pyramids = pyramids * 3
    rng = np.random.default_rng(settings.seed)
    n, r = settings.neighbourhood, settings.robust_r
    reports, solid, match, d2, prev_step = [], None, None, None, None
    pads = level_padding(settings)
    for level, (res, pad) in enumerate(zip(settings.level_resolutions(), pads)):
        size = res + 2 * pad
        t0 = time.perf_counter()
        level_ex = [p[level] for p in pyramids]
        pcas = [neighbourhood_pca(level_ex[0], n, settings.pca_variance, settings.max_dims)]
        pcas = pcas * 3 if same else pcas + [neighbourhood_pca(e, n, settings.pca_variance, settings.max_dims)
                                             for e in level_ex[1:]]
        step = SolidSearch(runtime, level_ex, pcas, n, (size,) * 3, settings.periodic)
        coherent = settings.search == "coherent"
        if coherent:
            step.set_coherence(settings.coherence)
        bins = histogram_bins(level_ex)
        target = np.mean([histograms(e, *bins) for e in level_ex], axis=0)
        pixels = np.concatenate([e.reshape(-1, 3) for e in level_ex])
        if solid is None:  # random exemplar colours; the first search is exact
            solid = pixels[rng.integers(0, len(pixels), size ** 3)].reshape(size, size, size, 3)
            prev = None
            raw = solid
        else:
            # The coarse matches, doubled, seed the coherent search. (Averaging their colours
            # into the new solid instead of the trilinear upsampling extrudes every slice's
            # pattern along its normal: two voxels a level, streaks.)
            prev = upsample_matches(match, prev_step.dims, step.dims, (prev_step.cand_h, prev_step.cand_w),
                                    (step.cand_h, step.cand_w), n, settings.periodic, pads[level - 1], pad)
            prev[~window_mask(step.dims, n, settings.periodic)] = -1
            solid = raw = _upsample(solid, size, pads[level - 1], pad, settings.periodic)
            if settings.histogram_transfer > 0:  # before the first search: its energy is the start
                solid = _transfer_histogram(solid, pixels, settings.histogram_transfer)
        energies = []
        for it in range(settings.iterations + 1):
            if coherent and prev is not None:
                match, d2, weight = step.search_coherent(solid, prev, r)
            else:
                match, d2, weight = step.search(solid, prev, r)
            energies.append(energy(d2, match, r))
            if on_iteration:
                on_iteration(level, it, energies[-1])
            if it == settings.iterations:
                break
            # The excess of the averages before any transfer: where the averaging pulls colours
            # to the middle, the re-weighting pushes back (after a transfer it would be ~0).
            excess = histogram_excess(raw, target, *bins, settings.histogram_strength)
            solid = raw = step.update(solid, match, weight, excess, bins)
            if settings.histogram_transfer > 0:
                solid = _transfer_histogram(solid, pixels, settings.histogram_transfer)
            prev = match
        reports.append(LevelReport(res, level_ex[0].shape[:2], n, [p.dims for p in pcas],
                                   [p.explained for p in pcas], energies, step.search_seconds,
                                   step.update_seconds, time.perf_counter() - t0))
        prev_step = step
    grid = Grid.from_bounds((0.0, 0.0, 0.0), (settings.size,) * 3, resolution=settings.resolution)
    pad, res = pads[-1], settings.resolution
    crop = (slice(pad, pad + res),) * 3
    solid = np.ascontiguousarray(solid[crop])
    d2 = d2.reshape(size, size, size, 3)[crop].reshape(-1, 3)
    match = match.reshape(size, size, size, 3)[crop].reshape(-1, 3)
    texture = SolidTexture(srgb_to_linear(solid), grid, settings.periodic)
    stats = slice_statistics(solid, ex, d2, match, n)
    return SolidSynthesis(texture, solid, settings, reports, stats, time.perf_counter() - start, runtime.label)


def solid_parameters(parameters: dict | None) -> dict | None:
    """`parameters` as write_solid stores them (JSON in the VDB's metadata, the seed on its own
    as int64), numpy's values as Python's; refused before any file is written (a seed of 2^64
    failed in OpenVDB after the EXR was on disk)."""
    if parameters is None:
        return None
    if not isinstance(parameters, dict):
        raise ParameterError(f"parameters = {parameters!r} must be a dict, or None")
    plain = plain_python(parameters)
    try:
        json.dumps(plain, sort_keys=True, allow_nan=False)
    except (TypeError, ValueError) as err:  # a Path, a set, NaN; keys of mixed types
        raise ParameterError(f"parameters: cannot be stored as JSON ({err})") from None
    if "seed" in plain:
        check_seed(plain["seed"], "parameters['seed']")
    return plain


def write_solid(texture: SolidTexture, paths, parameters: dict | None = None) -> list:
    """Write the solid to each path (one path, or a list): .vdb (`Cd` and `density` grids),
    .exr (z slices with channels R, G, B (linear) and Y (the density)), or a USD stage
    (.usda/.usdc/.usd: a UsdVol.Volume referencing the first .vdb output, which the list must
    hold). Everything is checked before the first file is written. Returns the paths written."""
    from voxbake.files.atomic import check_distinct, check_output_path
    from voxbake.files.exr import write_exr
    from voxbake.files.usd import USD_SUFFIXES, Field, Volume, write_stage
    from voxbake.files.vdb import write_vdb

    if not isinstance(texture, SolidTexture):
        raise ParameterError(f"texture must be a SolidTexture (synthesize_solid(...).texture, or read_solid), "
                             f"got {type(texture).__name__}")
    if isinstance(paths, (str, os.PathLike)):  # one path, not its characters
        paths = [paths]
    if isinstance(paths, bytes) or not isinstance(paths, (list, tuple)) or not paths:
        raise OutputError(f"paths = {paths!r} must be an output path or a non-empty list of them")
    paths = [check_output_path(p, (".vdb", ".exr", *USD_SUFFIXES)) for p in paths]
    check_distinct(paths)
    vdbs = [p for p in paths if p.suffix.lower() == ".vdb"]
    stages = [p for p in paths if p.suffix.lower() in USD_SUFFIXES]
    if stages and not vdbs:
        raise OutputError(f"{stages[0]}: a USD stage references the solid's VDB file; add a .vdb output")
    parameters = solid_parameters(parameters)
    colour = np.asarray(texture.colour)
    if colour.ndim != 4 or colour.shape[-1] != 3 or colour.dtype.kind not in "biuf":  # complex, strings
        raise ParameterError(f"texture: colour must be real numbers [x, y, z, 3], got {colour.dtype} {colour.shape}")
    with np.errstate(over="ignore", invalid="ignore"):
        stored = colour.astype(np.float32, copy=False)
    if not np.isfinite(stored).all():  # each writer refuses them, but only when its turn comes
        raise ParameterError(f"texture: {int(np.count_nonzero(~np.isfinite(stored))):,} colour values are NaN or "
                             "inf (as float32); nothing was written")
    grids = texture.volume_grids()  # checked as they are made, before any file
    written = []
    for p in paths:
        if p.suffix.lower() == ".vdb":
            written.append(write_vdb(p, grids, parameters))
        elif p.suffix.lower() == ".exr":
            rgby = np.concatenate([texture.colour, texture.density[..., None]], axis=-1)
            written.append(write_exr(p, rgby, texture.grid, channel_names=["R", "G", "B", "Y"]))
    fields = [Field(g.name, 3 if g.values.ndim == 4 else 1, "fog" if g.name == "density" else "unknown")
              for g in grids]
    for p in stages:  # after the VDB they reference
        written.append(write_stage(p, volumes=[Volume("solid", fields, vdbs[0])]))
    return written
