"""Analytic gradients (DNoise) against central differences: of the kernel's own float32 value,
and of the float64 reference. Points where a one-sided difference disagrees with the other
side straddle a kink (cell faces of trilinear value noise, |n| = 0 in turbulence and ridged,
the clamps of the multifractals) and are left out; they must be a small minority."""

import numpy as np
import pytest

import noise_reference as ref
from conftest import BASIS_SUM_PAIRS, NOISES, random_points
from voxbake.fields.noise import NoiseSpec
from voxbake.bake.points import evaluate_points

PTS = random_points(2000, -3, 3, seed=11)
H = 1e-5


def smooth_mask(fn, pts, tol=1e-3):
    """Points with no kink within 1e-4: central differences at steps from 1e-4 down to 1e-6
    all agree (a smooth function makes them differ by O(h^2), a kink in between by O(1)),
    and so do forward and backward differences at 1e-7 (a kink right at the point fools
    central differences)."""
    steps = [ref.central_gradient(fn, pts, h) for h in (1e-4, 3e-5, 1e-5, 3e-6, 1e-6)]
    spread = np.max(steps, axis=0) - np.min(steps, axis=0)
    ok = np.all(spread < tol * (1 + np.abs(steps[-1])), axis=1)
    p, tiny = pts.astype(np.float64), 1e-7
    f0 = fn(p)
    for a in range(3):
        e = np.zeros(3)
        e[a] = tiny
        fwd, bwd = (fn(p + e) - f0) / tiny, (f0 - fn(p - e)) / tiny
        ok &= np.abs(fwd - bwd) < 1e-2 * (1 + np.abs(fwd))
    return ok


@pytest.mark.parametrize("noise, fractal", BASIS_SUM_PAIRS)
def test_gradient_matches_differences(noise, fractal):
    kw = dict(noise=noise, fractal=fractal, octaves=3.5, frequency=(1.0, 0.7, 1.3), phase=(0.2, 0.1, 0.4),
              amplitude=0.8)
    if fractal == "none":
        kw.update(warp_amplitude=0.5)
    spec = NoiseSpec(**kw)
    ref_kw = {("fractal_name" if k == "fractal" else k): v for k, v in kw.items()}
    fn = lambda q: ref.noise(q, **ref_kw)  # noqa: E731
    ok = smooth_mask(fn, PTS)
    assert ok.mean() > 0.8, f"only {ok.mean():.0%} of points are away from kinks"
    pts = PTS[ok]
    _, grad = evaluate_points(pts, spec, gradient=True)
    scale = max(1.0, np.abs(grad).max())
    want = ref.central_gradient(fn, pts, H)
    assert np.abs(grad - want).max() < 2e-3 * scale
    # The kernel's own value, differenced in float32 with a step that beats its rounding.
    h = 2e-3
    own = np.empty_like(grad)
    for a in range(3):
        e = np.zeros(3, np.float32)
        e[a] = h
        plus, minus = pts + e, pts - e
        own[:, a] = (evaluate_points(plus, spec) - evaluate_points(minus, spec)) / (plus[:, a] - minus[:, a])
    smooth = np.all(np.abs(ref.central_gradient(fn, pts, h) - want) < 1e-2 * scale, axis=1)
    assert np.median(np.abs(grad - own)[smooth]) < 2e-3 * scale
    assert np.quantile(np.abs(grad - own)[smooth], 0.99) < 5e-2 * scale


def test_value_of_gradient_call_equals_value_call():
    for noise in NOISES:
        v = evaluate_points(PTS, noise=noise, fractal="fbm")
        v2, _ = evaluate_points(PTS, noise=noise, fractal="fbm", gradient=True)
        assert np.abs(v - v2).max() < 1e-6
