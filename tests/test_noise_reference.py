"""Every noise and fractal sum (BASIS_SUM_PAIRS) against the independent numpy reference
(tests/noise_reference.py).

Tolerances: 1e-5 relative to the field's range for the sums at raw points (float32 rounding of 6 octaves); with
frequency, phase and warp applied the float32 point itself differs from the float64 one by an
ulp of |q|, so 3e-4 relative to the field's range.
"""

import numpy as np
import pytest

import noise_reference as ref
from conftest import BASIS_SUM_PAIRS, random_points
from voxbake.bake.points import evaluate_points

PTS = random_points(3000, -40, 40, seed=5)
SMALL = random_points(3000, -4, 4, seed=6)


@pytest.mark.parametrize("noise, fractal", BASIS_SUM_PAIRS)
def test_plain_and_seeded_and_periodic(noise, fractal):
    for kw in ({}, {"seed": 7, "period": (3, 5, 256)}, {"octaves": 2.5, "lacunarity": 1.9, "beta": 1.6}):
        got = evaluate_points(PTS, noise=noise, fractal=fractal, **kw)
        want = ref.noise(PTS, noise=noise, fractal_name=fractal, **kw)
        assert np.abs(got - want).max() < 1e-5 * (1 + np.abs(want).max()), kw


@pytest.mark.parametrize("noise, fractal", BASIS_SUM_PAIRS)
def test_controls_and_warp(noise, fractal):
    kw = dict(warp_amplitude=0.7, warp_frequency=(1.0, 0.5, 2.0), octaves=3.5, beta=2.0,
              frequency=(0.5, 1.0, 2.0), phase=(0.1, 2.0, -3.0), amplitude=1.5, gain=1.5, offset=0.8,
              lacunarity=2.1)
    got = evaluate_points(SMALL, noise=noise, fractal=fractal, **kw)
    want = ref.noise(SMALL, noise=noise, fractal_name=fractal, **kw)
    assert np.abs(got - want).max() < 3e-4 * max(1.0, np.abs(want).max())
