"""Numpy float64 ports of the textures (from their definitions, not from the kernels), on top of
tests/noise_reference.py. Regenerate the golden file with:

    python tests/texture_reference.py --write tests/golden/textures.npz
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import noise_reference as ref  # noqa: E402


def _noise(p, v, summed=False):
    kw = dict(noise=v["noise"], amplitude=v["amplitude"], frequency=v["frequency"], phase=v["phase"],
              seed=v["seed"], period=v["period"])
    if summed:
        kw.update(fractal_name="fbm", octaves=v["octaves"], lacunarity=2.0, beta=3.0)
    return ref.noise(p, **kw)


def texture(name, p, v):
    """(value, colour coordinate) of texture `name` with parameter values `v`."""
    p = np.asarray(p, dtype=np.float64)
    if name == "wood":
        axis = "xyz".index(v["axis"])
        s, t = p[:, (axis + 1) % 3], p[:, (axis + 2) % 3]
        f = v["rings"] * (s * s + t * t) + v["warp"] * _noise(p, v)
        return f, f - np.floor(f)
    if name == "marble":
        f = v["veins"] * (p @ np.asarray(v["direction"])) + v["turbulence"] * _noise(p, v, summed=True)
        return f, f - np.floor(f)
    if name in ("spotted", "bozo"):
        f = 0.5 + 0.5 * _noise(p, v)
        return f, f
    if name == "clouds":
        f = np.clip(v["sharpness"] * (_noise(p, v, summed=True) - (1 - 2 * v["coverage"])), 0, 1)
        return f, f
    raise ValueError(name)


GOLDEN_POINTS = np.random.default_rng(7).uniform(-2, 2, (64, 3)).astype(np.float32)
GOLDEN_CASES = {"wood": {"warp": 0.3}, "marble": {"turbulence": 0.8, "direction": (1.0, 1.0, 0.0)},
                "spotted": {}, "bozo": {"seed": 5}, "clouds": {"coverage": 0.6}}


def golden():
    from voxbake.baker.textures import TextureSpec

    out = {"points": GOLDEN_POINTS}
    for name, params in GOLDEN_CASES.items():
        spec = TextureSpec.create(name, **params)
        out[name] = texture(name, GOLDEN_POINTS, spec.values)[0]
    return out


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "--write":
        np.savez(sys.argv[2], **golden())
    else:
        print(__doc__)
