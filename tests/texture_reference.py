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


def band(f):
    return 0.5 - 0.5 * np.cos(2 * np.pi * f)


def channels(name, p, v):
    """The scalar channels of texture `name` with parameter values `v`, by name: "pattern",
    "coord" (the colour coordinate), "density" and, for fire, "temperature" and "flame"."""
    p = np.asarray(p, dtype=np.float64)
    if name == "wood":
        axis = "xyz".index(v["axis"])
        s, t = p[:, (axis + 1) % 3], p[:, (axis + 2) % 3]
        f = v["rings"] * (s * s + t * t) + v["warp"] * _noise(p, v)
        return {"pattern": f, "coord": f - np.floor(f), "density": band(f)}
    if name == "marble":
        f = v["veins"] * (p @ np.asarray(v["direction"])) + v["turbulence"] * _noise(p, v, summed=True)
        return {"pattern": f, "coord": f - np.floor(f), "density": band(f)}
    if name in ("spotted", "bozo", "bumpy", "stucco", "fleshy"):
        n = _noise(p, v)
        return {"pattern": n, "coord": 0.5 + 0.5 * n, "density": np.clip(0.5 + 0.5 * n, 0, 1)}
    if name == "clouds":
        f = v["sharpness"] * (_noise(p, v, summed=True) - (1 - 2 * v["coverage"]))
        return {"pattern": f, "coord": np.clip(f, 0, 1), "density": np.clip(f, 0, 1)}
    if name == "fire":
        T = ref.Tables(v["seed"])
        q = p * np.asarray(v["frequency"]) + np.asarray(v["phase"])
        r = np.stack([q[:, 0], q[:, 1], 0.5 * (q[:, 2] - v["time"] * v["speed"])], axis=1)
        total = np.zeros(len(p))
        for i in range(int(v["octaves"])):  # a period grows with the octave, as in every fractal sum
            per = None if v["period"] is None else np.maximum(np.rint(np.asarray(v["period"]) * 2.0 ** i), 1)
            total += 2.0 ** -i * ref.BASES[v["noise"]](2.0 ** i * r, T, per)
        h = (p[:, 2] - v["base"]) / v["height"]
        w = v["radius"] * (1 - 0.7 * np.clip(h, 0, 1))
        F = 1 - np.hypot(p[:, 0], p[:, 1]) / w - h + v["turbulence"] * v["amplitude"] * total * (0.25 + h)
        flame = np.clip(F, 0, 1) * np.clip(1 - h, 0, 1) * np.clip(1 + 8 * h, 0, 1)
        return {"pattern": F, "coord": flame, "density": flame, "temperature": np.sqrt(flame), "flame": flame}
    if name == "water":
        h = _water_height(p, v)
        return {"pattern": h, "coord": np.clip(0.5 + 0.5 * h, 0, 1), "density": (p[:, 2] <= h).astype(float)}
    if name == "planet":
        length = np.linalg.norm(p, axis=1, keepdims=True)
        s_ = _noise(np.where(length > 0, p * v["radius"] / np.maximum(length, 1e-300), p), v, summed=True)
        c = np.clip(0.5 + 0.5 * (s_ - v["sea_level"]), 0, 1)
        polar = np.abs(p[:, 2]) > v["ice_latitude"] * np.linalg.norm(p, axis=1)
        return {"pattern": s_, "coord": np.where(polar, 1.0, c),
                "density": (length[:, 0] <= v["radius"]).astype(float)}
    if name == "swiss_cheese":
        n = _noise(p, v)
        f = np.where(n > v["threshold"], 0.0, 1.0)
        return {"pattern": n, "coord": f, "density": f}
    raise ValueError(name)


def texture(name, p, v):
    """(pattern, colour coordinate) of texture `name` with parameter values `v`."""
    c = channels(name, p, v)
    return c["pattern"], c["coord"]


def _water_height(p, v):
    flat = np.stack([p[:, 0], p[:, 1], np.zeros(len(p))], axis=1)
    w = dict(v)
    w["phase"] = (v["phase"][0], v["phase"][1], v["phase"][2] + v["time"] * v["speed"])
    return _noise(flat, w, summed=True)


def vector(name, p, v):
    """The vector field, from central differences of the float64 reference."""
    p = np.asarray(p, dtype=np.float64)
    if name == "water":
        g = ref.central_gradient(lambda q: _water_height(q, v), p, 1e-5)
        n = np.stack([-g[:, 0], -g[:, 1], np.ones(len(p))], axis=1)
        return n / np.linalg.norm(n, axis=1, keepdims=True)
    g = ref.central_gradient(lambda q: _noise(q, v), p, 1e-5)
    if name == "fire":
        return np.tile([0.0, 0.0, v["speed"] / v["frequency"][2]], (len(p), 1))
    if name == "bumpy":
        n = np.asarray(v["normal"]) + v["bump"] * g
        return n / np.linalg.norm(n, axis=1, keepdims=True)
    if name in ("stucco", "fleshy"):
        return _noise(p, v)[:, None] * g
    raise ValueError(name)


GOLDEN_POINTS = np.random.default_rng(7).uniform(-2, 2, (64, 3)).astype(np.float32)
GOLDEN_CASES = {"wood": {"warp": 0.3}, "marble": {"turbulence": 0.8, "direction": (1.0, 1.0, 0.0)},
                "spotted": {}, "bozo": {"seed": 5}, "clouds": {"coverage": 0.6}, "fire": {"time": 1.25},
                "water": {"time": 0.5}, "planet": {"sea_level": 0.1}, "bumpy": {}, "stucco": {}, "fleshy": {},
                "swiss_cheese": {"threshold": 0.2}}


def golden():
    from voxbake.fields.textures import TextureSpec

    out = {"points": GOLDEN_POINTS}
    for name, params in GOLDEN_CASES.items():
        spec = TextureSpec.create(name, **params)
        c = channels(name, GOLDEN_POINTS, spec.values)
        out[name] = c["pattern"]
        out[name + ".density"] = c["density"]
    return out


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "--write":
        np.savez(sys.argv[2], **golden())
    else:
        print(__doc__)
