"""Radially averaged power spectra and their log-log slopes."""

from __future__ import annotations

import dataclasses

import numpy as np

from voxbake.checks import integer_in, positive_number, real_field
from voxbake.errors import ParameterError


def radial_power_spectrum(field: np.ndarray, voxel_size: float = 1.0, bins: int | None = None):
    """Radially averaged power spectrum of a 1D, 2D or 3D field (any axis order).

    Returns (frequency, power): bin-centre frequencies in cycles per world unit and the mean
    |FFT|^2 over each spherical shell, DC excluded. The mean is removed first; no window (the
    fields voxbake bakes are analysed as periodic, which is exact for tiling bakes)."""
    f = real_field("field", field)
    voxel_size = positive_number("voxel_size", voxel_size)  # 0 divided by zero in fftfreq
    if bins is not None:
        bins = integer_in("bins", bins, 1, 1 << 20)
    if f.ndim not in (1, 2, 3) or min(f.shape) < 4:
        raise ParameterError(f"spectrum needs a 1D-3D field at least 4 samples per axis, got {f.shape}")
    power = np.abs(np.fft.fftn(f - f.mean())) ** 2 / f.size
    axes = np.meshgrid(*[np.fft.fftfreq(n, d=voxel_size) for n in f.shape], indexing="ij")
    radius = np.sqrt(sum(a * a for a in axes))
    nyquist = 0.5 / voxel_size
    bins = bins or min(f.shape) // 2
    edges = np.linspace(0.0, nyquist, bins + 1)
    which = np.digitize(radius.ravel(), edges) - 1
    keep = (which >= 0) & (which < bins) & (radius.ravel() > 0)
    total = np.bincount(which[keep], weights=power.ravel()[keep], minlength=bins)
    count = np.bincount(which[keep], minlength=bins)
    centres = 0.5 * (edges[1:] + edges[:-1])
    has = count > 0
    return centres[has], total[has] / count[has]


@dataclasses.dataclass(frozen=True)
class SlopeFit:
    slope: float
    stderr: float  # standard error of the slope from the least-squares fit
    intercept: float
    points: int


def fit_loglog_slope(x, y, x_min: float | None = None, x_max: float | None = None) -> SlopeFit:
    """Least-squares slope of log y against log x over [x_min, x_max]."""
    x, y = real_field("x", x), real_field("y", y)
    if x.ndim != 1 or x.shape != y.shape:
        raise ParameterError(f"x and y must be 1-D and of one length, got shapes {x.shape} and {y.shape}")
    keep = (x > 0) & (y > 0) & np.isfinite(x) & np.isfinite(y)
    if x_min is not None:
        keep &= x >= x_min
    if x_max is not None:
        keep &= x <= x_max
    if keep.sum() < 3:
        raise ParameterError("need at least 3 positive points in the fitted range")
    lx, ly = np.log(x[keep]), np.log(y[keep])
    if np.ptp(lx) == 0:  # LAPACK printed its complaint six times and raised LinAlgError
        raise ParameterError("the fitted points share one x: a slope needs two or more distinct x")
    (slope, intercept), cov = np.polyfit(lx, ly, 1, cov=True)
    return SlopeFit(float(slope), float(np.sqrt(cov[0, 0])), float(intercept), int(keep.sum()))
