"""One-dimensional Brownian motion as in the theory: white noise, its integral (Brownian motion,
spectrum 1/f^2), and fractional Brownian motion 1/f^beta by spectral synthesis."""

from __future__ import annotations

import numpy as np

from voxbake.checks import finite_number, integer_in
from voxbake.errors import ParameterError


def white_noise(n: int, seed: int = 0) -> np.ndarray:
    """n independent standard normal samples (flat spectrum)."""
    n = integer_in("n", n, 1, 1 << 26)
    return np.random.default_rng(integer_in("seed", seed, 0, 2 ** 63 - 1)).standard_normal(n)


def brownian_motion(n: int, seed: int = 0) -> np.ndarray:
    """The running sum of white noise: spectrum 1/f^2."""
    return np.cumsum(white_noise(n, seed))


def fractional_brownian_motion(n: int, beta: float, seed: int = 0) -> np.ndarray:
    """Spectral synthesis: Fourier amplitudes f^(-beta/2) with Gaussian random phase and
    modulus, inverse real FFT; periodic, zero mean, unit variance. H = (beta - 1) / 2."""
    n = integer_in("n", n, 2, 1 << 26)  # one sample has no variance: its series was [nan]
    beta = finite_number("beta", beta)
    if not 0.0 <= beta <= 4.0:
        raise ParameterError(f"beta = {beta} must lie in [0, 4]")
    rng = np.random.default_rng(integer_in("seed", seed, 0, 2 ** 63 - 1))
    f = np.fft.rfftfreq(n)
    amplitude = np.zeros_like(f)
    amplitude[1:] = f[1:] ** (-beta / 2)
    coeff = amplitude * (rng.standard_normal(len(f)) + 1j * rng.standard_normal(len(f)))
    series = np.fft.irfft(coeff, n)
    return (series - series.mean()) / series.std()
