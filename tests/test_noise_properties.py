"""Properties of the noises: seeds, tiling, one-octave reductions, statistics, spectra."""

import numpy as np
import pytest

from conftest import BASIS_SUM_PAIRS, NOISES, random_points
from voxbake import Grid, NoiseSpec, bake_dense, evaluate_points
from voxbake.analysis.spectrum import fit_loglog_slope, radial_power_spectrum
from voxbake.fields.registry import BASES

PTS = random_points(4000, -20, 20, seed=21)


@pytest.mark.parametrize("noise", NOISES)
def test_seed_is_deterministic_and_changes_the_field(noise):
    a = evaluate_points(PTS, noise=noise, fractal="fbm", seed=12345)
    b = evaluate_points(PTS, noise=noise, fractal="fbm", seed=12345)
    c = evaluate_points(PTS, noise=noise, fractal="fbm", seed=12346)
    assert a.tobytes() == b.tobytes()
    assert abs(np.corrcoef(a, c)[0, 1]) < 0.1


@pytest.mark.parametrize("noise, fractal", [p for p in BASIS_SUM_PAIRS if p[1] in ("none", "fbm", "ridged_multifractal")])
def test_period_tiles(noise, fractal):
    period = (3, 4, 5)
    freq = (2.0, 0.5, 1.0)
    spec = NoiseSpec(noise=noise, fractal=fractal, octaves=4, period=period, frequency=freq, seed=3)
    base = evaluate_points(PTS, spec)
    for axis in range(3):
        shifted = PTS.astype(np.float64)
        shifted[:, axis] += period[axis] / freq[axis]  # one period in world units
        again = evaluate_points(shifted.astype(np.float32), spec)
        # float32 rounding of the shifted point is the only difference
        assert np.abs(again - base).max() < 2e-4, axis
    # and the field is not trivially periodic at a shorter shift
    half = PTS.copy()
    half[:, 0] += 1.0 / freq[0]
    assert np.abs(evaluate_points(half, spec) - base).max() > 0.1


def test_periodic_field_without_period_hits_256():
    # Perlin's own table repeats every 256 lattice cells; a period of 256 changes nothing.
    plain = evaluate_points(PTS, noise="perlin")
    assert np.array_equal(plain, evaluate_points(PTS, noise="perlin", period=(256, 256, 256)))


ONE_OCTAVE = {"fbm": (lambda n: n, {}), "turbulence": (np.abs, {}), "multifractal": (lambda n: n + 1, {}),
              "hetero_terrain": (lambda n: n + 0.3, {"offset": 0.3}),
              "hybrid_multifractal": (lambda n: n + 0.3, {"offset": 0.3}),
              "ridged_multifractal": (lambda n: (0.9 - np.abs(n)) ** 2, {"offset": 0.9})}


@pytest.mark.parametrize("noise, fractal", [p for p in BASIS_SUM_PAIRS if p[1] != "none"])
def test_one_octave_reduces_to_the_noise(noise, fractal):
    n = evaluate_points(PTS, noise=noise).astype(np.float64)
    reduced, kw = ONE_OCTAVE[fractal]
    got = evaluate_points(PTS, noise=noise, fractal=fractal, octaves=1, **kw)
    if fractal in ("fbm", "turbulence"):  # a sum of one term, exactly
        assert np.array_equal(got, reduced(n).astype(np.float32))
    else:
        assert np.allclose(got, reduced(n), atol=1e-6)


def test_fractional_octaves_blend_the_last_octave():
    f2, f3, f25 = (evaluate_points(PTS, fractal="fbm", octaves=o) for o in (2, 3, 2.5))
    assert np.allclose(f25, 0.5 * (f2 + f3), atol=1e-6)
    assert np.array_equal(evaluate_points(PTS, fractal="fbm", octaves=0), np.zeros(len(PTS), np.float32))


def test_amplitude_frequency_phase():
    base = evaluate_points(PTS * np.float32(2.0) + np.float32(0.25), noise="perlin")
    got = evaluate_points(PTS, noise="perlin", amplitude=3.0, frequency=2.0, phase=0.25)
    assert np.allclose(got, 3.0 * base, atol=1e-5)


@pytest.mark.parametrize("noise", NOISES)
def test_gradient_bound_holds(noise):
    """BASES[noise].gradient_bound (the slope bound that lets gradient bakes skip the finiteness
    pass) is above every sampled slope, in lattice units at frequency 1 and scaled by an fBm's
    octaves, and not far above the steepest (within 4x: a bound, not the maximum)."""
    pts = random_points(400_000, -100, 100, seed=5)
    _, g = evaluate_points(pts, NoiseSpec(noise=noise), gradient=True)
    steepest = np.abs(g.astype(np.float64)).max()
    assert steepest <= BASES[noise].gradient_bound < 4 * steepest
    fbm = NoiseSpec(noise=noise, fractal="fbm", octaves=4.5, frequency=(3.0, 0.5, 1.0), amplitude=2.0)
    _, g = evaluate_points(pts * np.float32(0.01), fbm, gradient=True)
    assert np.abs(g.astype(np.float64)).max() <= fbm.gradient_bound()


@pytest.mark.parametrize("noise", NOISES)
def test_statistics_mean_and_bound(noise):
    pts = random_points(1_000_000, -200, 200, seed=31)
    v = evaluate_points(pts, noise=noise).astype(np.float64)
    assert abs(v.mean()) < 0.01
    assert np.abs(v).max() <= BASES[noise].bound
    # not a degenerate field: its variance is what independent lattice corners give
    assert v.std() == pytest.approx(_expected_std(noise), rel=0.05)


def _expected_std(noise: str, n: int = 48) -> float:
    """The standard deviation of a lattice noise whose corners are independent: over the
    fractions f of a cell, E[n^2] = E_f[sum_k w_k(f)^2 E[c_k(f)^2]] (+ the cross terms of the
    lattice values' mean, for value noise), with w_k the blend weights and c_k the corner
    contribution: a lattice value v, or a gradient g dotted with the offset d from corner k,
    E[(g.d)^2] = d^T E[g g^T] d. Tables and gradient sets are voxbake's own (seed 0)."""
    import noise_reference as ref

    t = ref.Tables(0)
    f = (np.arange(n) + 0.5) / n
    if noise == "value_cubic":
        w = np.stack([((-f + 2) * f - 1) * f / 2, ((3 * f - 5) * f * f + 2) / 2,
                      ((-3 * f + 4) * f + 1) * f / 2, (f - 1) * f * f / 2])  # Catmull-Rom, rows: corners
        sq = (w ** 2).sum(axis=0).mean()
        ev2, ev = (t.v ** 2).mean(), t.v.mean()
        return float(np.sqrt(sq ** 3 * ev2 + (1 - sq ** 3) * ev ** 2 - ev ** 2))
    if noise == "value_linear":
        sq = ((1 - f) ** 2 + f ** 2).mean()
        ev2, ev = (t.v ** 2).mean(), t.v.mean()
        return float(np.sqrt(sq ** 3 * ev2 + (1 - sq ** 3) * ev ** 2 - ev ** 2))
    if noise == "perlin":
        fade = f * f * f * (f * (f * 6 - 15) + 10)
        edges = np.array([[1, 1, 0], [-1, 1, 0], [1, -1, 0], [-1, -1, 0], [1, 0, 1], [-1, 0, 1], [1, 0, -1],
                          [-1, 0, -1], [0, 1, 1], [0, -1, 1], [0, 1, -1], [0, -1, -1], [1, 1, 0], [0, -1, 1],
                          [-1, 1, 0], [0, -1, -1]], float)  # Perlin 2002's 16 (12 edges, 4 repeated)
    else:
        fade = f * f * (3 - 2 * f)
        edges = t.g
    m = edges.T @ edges / len(edges)  # E[g g^T]
    fx, fy, fz = np.meshgrid(f, f, f, indexing="ij")
    sx, sy, sz = np.meshgrid(fade, fade, fade, indexing="ij")
    total = np.zeros_like(fx)
    for k in range(8):
        bits = np.array([k & 1, (k >> 1) & 1, (k >> 2) & 1])
        d = np.stack([fx - bits[0], fy - bits[1], fz - bits[2]], -1)
        wk = np.where(bits[0], sx, 1 - sx) * np.where(bits[1], sy, 1 - sy) * np.where(bits[2], sz, 1 - sz)
        total += wk ** 2 * np.einsum("...i,ij,...j->...", d, m, d)
    return float(np.sqrt(total.mean()))


@pytest.mark.parametrize("noise", ["perlin", "value_cubic"])
@pytest.mark.parametrize("beta", [1.0, 2.0, 3.0])
def test_fbm_spectrum_follows_beta(noise, beta):
    """3D radially averaged power of fBm falls as f^-(beta + 2) (beta is the exponent of 1D
    sections; the shell average adds 2). A periodic 128^3 bake has no edge leakage. Fitted over
    the interior octaves 2 to 16 times the base frequency; tolerance 0.25."""
    n, base = 128, 1.0 / 64
    grid = Grid.from_bounds((0, 0, 0), (n, n, n), resolution=n)
    spec = NoiseSpec(noise=noise, fractal="fbm", octaves=7, beta=beta, frequency=base, period=(2, 2, 2))
    freq, power = radial_power_spectrum(bake_dense(spec, grid).values)
    fit = fit_loglog_slope(freq, power, 2 * base, 16 * base)
    assert fit.slope == pytest.approx(-(beta + 2), abs=0.25)


def _best_case_blend(f, fade, best_dot):
    """max over gradient choices of |n(f)|: each corner's gradient along f - corner."""
    s = fade(f)
    total = np.zeros(len(f))
    for k in range(8):
        c = np.array([k & 1, (k >> 1) & 1, (k >> 2) & 1], float)
        w = np.prod(np.where(c == 1, s, 1 - s), axis=1)
        total += w * best_dot(f - c)
    return total


@pytest.mark.parametrize("noise,fade,best_dot", [
    ("perlin", lambda t: t ** 3 * (t * (6 * t - 15) + 10),
     lambda d: np.abs(d).sum(1) - np.abs(d).min(1)),  # best of the 12 edges (+-1,+-1,0)
    ("perlin_classic", lambda t: t * t * (3 - 2 * t), lambda d: np.linalg.norm(d, axis=1)),
])
def test_documented_bound_is_the_true_maximum(noise, fade, best_dot):
    g = np.linspace(0, 1, 81)
    f = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
    best = f[np.argmax(_best_case_blend(f, fade, best_dot))]
    fine = np.linspace(-1 / 80, 1 / 80, 41)
    local = (best + np.stack(np.meshgrid(fine, fine, fine, indexing="ij"), -1).reshape(-1, 3)).clip(0, 1)
    maximum = _best_case_blend(local, fade, best_dot).max()
    assert maximum <= BASES[noise].bound < maximum + 1e-4
