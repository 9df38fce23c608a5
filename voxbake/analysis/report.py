"""What a field is: spectrum and its slope, histogram, box-counting dimension; and plots."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from voxbake.checks import finite_number, integer_in, positive_number, real_field
from voxbake.analysis.fractal import box_count, level_crossings
from voxbake.analysis.spectrum import fit_loglog_slope, radial_power_spectrum
from voxbake.errors import ParameterError


@dataclasses.dataclass
class Analysis:
    shape: tuple
    voxel_size: float
    mean: float
    variance: float
    min: float
    max: float
    histogram: list
    bin_edges: list
    frequency: list      # cycles per world unit
    power: list
    slope: float         # of log power against log frequency, over fit_range
    slope_stderr: float
    slope_ci95: tuple
    fit_range: tuple
    level: float
    dimension: float | None  # box-counting dimension of the isosurface (or of the set above the level); None in 1D
    dimension_stderr: float | None
    box_sizes: list
    box_counts: list

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


class EmptyLevelSet(ParameterError):
    """The isosurface (or threshold set) at `level` holds no sample: the field's values span
    [low, high] without crossing it, and the set has no box-counting dimension."""

    def __init__(self, level: float, level_set: str, low: float, high: float):
        self.level, self.level_set, self.low, self.high = level, level_set, low, high
        super().__init__(f"level = {level:g}: the {level_set} set is empty (the field's values span "
                         f"[{low:.6g}, {high:.6g}]), so it has no box-counting dimension")


def analyze(values: np.ndarray, voxel_size: float = 1.0, level: float | None = None,
            fit_range: tuple | None = None, bins: int = 32, level_set: str = "isosurface") -> Analysis:
    """Analyse a 1D-3D field: inactive (NaN) samples are set to the mean first. The spectral
    slope is fitted by default from 4 cycles across the shortest side to 1/4 cycle per sample
    (half the Nyquist frequency), away from the largest scales and from the voxel scale."""
    v = real_field("values", values)
    voxel_size = positive_number("voxel_size", voxel_size)
    bins = integer_in("bins", bins, 1, 1 << 20)
    if level is not None:
        level = finite_number("level", level)
    if fit_range is not None:
        if isinstance(fit_range, (str, bytes)) or len(fit_range) != 2:
            raise ParameterError(f"fit_range = {fit_range!r} must be two frequencies (low, high)")
        fit_range = tuple(positive_number("fit_range", f) for f in fit_range)
    infinite = int(np.count_nonzero(np.isinf(v)))
    if infinite:  # NaN marks an inactive sample; an infinite one is a value no statistic holds
        raise ParameterError(f"values hold {infinite:,} infinite samples; their spectrum and dimension are "
                             f"not defined (NaN marks the samples to leave out)")
    finite = v[np.isfinite(v)]
    if finite.size == 0:
        raise ParameterError("values hold no finite sample (NaN marks inactive ones): nothing to analyse")
    v = np.where(np.isfinite(v), v, finite.mean())
    counts, edges = np.histogram(finite, bins=bins)
    freq, power = radial_power_spectrum(v, voxel_size)
    if fit_range is None:
        fit_range = (4.0 / (min(v.shape) * voxel_size), 0.25 / voxel_size)
    fit = fit_loglog_slope(freq, power, *fit_range)
    level = float(finite.mean()) if level is None else float(level)
    if level_set not in ("isosurface", "threshold"):
        raise ParameterError(f"level_set = {level_set!r}: use isosurface or threshold")
    boxes = None  # a 1D field has no box-counting dimension here: None, not NaN
    if v.ndim >= 2:
        the_set = level_crossings(v, level) if level_set == "isosurface" else v > level
        if not the_set.any():
            raise EmptyLevelSet(level, level_set, float(finite.min()), float(finite.max()))
        boxes = box_count(the_set)
    return Analysis(v.shape, voxel_size, float(finite.mean()), float(finite.var()), float(finite.min()),
                    float(finite.max()), counts.tolist(), edges.tolist(), freq.tolist(), power.tolist(),
                    fit.slope, fit.stderr, (fit.slope - 1.96 * fit.stderr, fit.slope + 1.96 * fit.stderr),
                    tuple(fit_range), level, boxes.dimension if boxes else None,
                    boxes.stderr if boxes else None, list(boxes.sizes) if boxes else [],
                    list(boxes.counts) if boxes else [])


def _figure():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot(analysis: Analysis, path, title: str = "") -> Path:
    """Spectrum with its fit, histogram and box counts, side by side, as a PNG."""
    from voxbake.files.atomic import atomic_output, check_output_path
    from voxbake.files.verify import image_verifier

    path = check_output_path(path, (".png",))
    plt = _figure()
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    a = analysis
    f, p = np.array(a.frequency), np.array(a.power)
    axes[0].loglog(f[p > 0], p[p > 0], ".", ms=3, label="radial average")
    lo, hi = a.fit_range
    inside = (f >= lo) & (f <= hi) & (p > 0)
    if inside.any():
        c = np.exp(np.mean(np.log(p[inside]) - a.slope * np.log(f[inside])))
        axes[0].loglog(f[inside], c * f[inside] ** a.slope, "-", label=f"slope {a.slope:.2f} ± {1.96 * a.slope_stderr:.2f}")
    axes[0].set(xlabel="frequency (cycles / unit)", ylabel="power", title="power spectrum")
    axes[0].legend()
    axes[1].stairs(a.histogram, a.bin_edges, fill=True)
    axes[1].set(xlabel="value", ylabel="samples", title=f"mean {a.mean:.3g}, variance {a.variance:.3g}")
    if a.box_sizes:
        axes[2].loglog(a.box_sizes, a.box_counts, "o-")
        axes[2].set(xlabel="box edge (samples)", ylabel="occupied boxes",
                    title=f"level {a.level:.3g}: D = {a.dimension:.2f} ± {1.96 * a.dimension_stderr:.2f}")
    fig.suptitle(title)
    fig.tight_layout()
    with atomic_output(path, verify=image_verifier("PNG")) as tmp:
        fig.savefig(tmp, dpi=90, format="png")
    plt.close(fig)
    return path


def compare_noises(path, size: int = 96, frequency: float = 8.0) -> Path:
    """Spectrum and histogram of every basis noise side by side: value against gradient noise,
    trilinear against tricubic."""
    from voxbake.files.atomic import atomic_output, check_output_path
    from voxbake.files.verify import image_verifier
    from voxbake.bake.dense import bake_dense
    from voxbake.domain.grid import Grid
    from voxbake.fields.noise import NoiseSpec
    from voxbake.fields.registry import BASES

    path = check_output_path(path, (".png",))
    size = integer_in("size", size, 32, 512)  # analyze's 32 samples an axis at least
    frequency = positive_number("frequency", frequency)
    if not float(frequency).is_integer() or frequency > 256:
        raise ParameterError(f"frequency = {frequency!r} must be a whole number of cells in 1..256 (the noise "
                             f"is made periodic over the box, so that the FFT sees no seam)")
    grid = Grid.from_bounds((0, 0, 0), (1, 1, 1), resolution=size)
    plt = _figure()
    fig, axes = plt.subplots(2, len(BASES), figsize=(4 * len(BASES), 6.5))
    for col, name in enumerate(BASES):
        # one lattice period across the box: the FFT sees a periodic field
        spec = NoiseSpec(noise=name, frequency=frequency, period=(int(frequency),) * 3)
        a = analyze(bake_dense(spec, grid).values, grid.voxel_size)
        f, p = np.array(a.frequency), np.array(a.power)
        axes[0, col].loglog(f[p > 0], p[p > 0], ".", ms=3)
        axes[0, col].set(title=f"{name}: slope {a.slope:.2f}", xlabel="cycles / unit", ylabel="power")
        axes[1, col].stairs(a.histogram, a.bin_edges, fill=True)
        axes[1, col].set(title=f"range [{a.min:.2f}, {a.max:.2f}], var {a.variance:.3f}", xlabel="value")
    fig.tight_layout()
    with atomic_output(path, verify=image_verifier("PNG")) as tmp:
        fig.savefig(tmp, dpi=80, format="png")
    plt.close(fig)
    return path
