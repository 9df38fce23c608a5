"""Perlin 2002 conformance: the float32 kernel against a float64 port of his reference."""

import numpy as np
import pytest

import noise_reference as ref
from conftest import random_points
from voxbake.bake.points import evaluate_points
from voxbake.fields.tables import PERLIN_PERMUTATION, device_tables, permutation


def test_seed_zero_is_perlins_permutation():
    perm = permutation(0)
    assert perm[:4].tolist() == [151, 160, 137, 91] and perm[-1] == 180
    assert sorted(perm.tolist()) == list(range(256))
    assert tuple(perm.tolist()) == PERLIN_PERMUTATION


@pytest.mark.parametrize("seed", [0, 7])
def test_xy_columns_are_perlins_two_hash_levels(seed):
    """Entry x*256 + y of the lanes' one-read table packs p[p[x + dx] + y + dy] in byte
    dy*2 + dx, Perlin's A = p[X] + Y, AA = p[A] ... written out for every y of five x, the
    table's first, middle and last."""
    p = np.concatenate([permutation(seed)] * 2).astype(np.int64)
    packed = device_tables(seed)["xy_columns"].view(np.uint32).astype(np.int64).reshape(256, 256)
    for x in (0, 1, 128, 254, 255):
        for dy in (0, 1):
            for dx in (0, 1):
                want = p[p[x + dx] + np.arange(256) + dy]
                assert np.array_equal((packed[x] >> (8 * (dy * 2 + dx))) & 255, want), (seed, x, dx, dy)


def test_known_value_of_the_reference():
    # ImprovedNoise.noise(3.14, 42, 7) in Perlin's Java reference prints 0.13691995878400012.
    value = evaluate_points(np.array([[3.14, 42.0, 7.0]]), noise="perlin")[0]
    assert value == pytest.approx(0.13691995878400012, abs=1e-6)


@pytest.mark.parametrize("low,high", [(-4, 4), (-300, -250), (1000, 1300), (-20000, 20000)])
def test_matches_float64_reference(low, high):
    pts = random_points(20000, low, high, seed=abs(low) + 3)
    got = evaluate_points(pts, noise="perlin")
    want = ref.perlin_improved(pts.astype(np.float64), ref.Tables(0))
    assert np.abs(got - want).max() < 1e-6


def test_zero_at_lattice_points():
    ijk = np.stack(np.meshgrid(*[np.arange(-40, 41, 3)] * 3, indexing="ij"), -1).reshape(-1, 3)
    for seed in (0, 1, 99):
        assert np.all(evaluate_points(ijk.astype(np.float32), noise="perlin", seed=seed) == 0.0)
    big = np.array([[1e4, -2e4, 65536.0], [-1.0, 0.0, 255.0], [256.0, 257.0, -256.0]], np.float32)
    assert np.all(evaluate_points(big, noise="perlin") == 0.0)
