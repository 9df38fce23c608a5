import os
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))  # the numpy reference beside the tests

from voxbake.opencl.runtime import get_runtime  # noqa: E402

os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")

FRACTALS = ["none", "fbm", "turbulence", "multifractal", "hetero_terrain", "hybrid_multifractal",
            "ridged_multifractal"]
NOISES = ["perlin", "perlin_classic", "value_linear", "value_cubic"]
# Bases and sums in pairs: every basis plain and through fBm, every other sum over Perlin noise,
# and two sums over other bases. A basis's code does not depend on the sum over it, nor a sum's
# on its basis (vb_fractal_body.h is one text for every mode), so the pairs reach all of both;
# the full product was 28 builds per test and build variant (3 to 12 s each on a cold cache),
# most of a cold suite's time. Tests that sweep bases and sums take these pairs, so that they
# share their programs.
BASIS_SUM_PAIRS = ([(n, f) for n in NOISES for f in ("none", "fbm")]
                   + [("perlin", f) for f in FRACTALS if f not in ("none", "fbm")]
                   + [("value_cubic", "ridged_multifractal"), ("perlin_classic", "hybrid_multifractal")])


@pytest.fixture(scope="session")
def runtime():
    return get_runtime()


@pytest.fixture(scope="session")
def rng():
    return np.random.default_rng(20261212)


def random_points(count, low, high, seed=1):
    return np.random.default_rng(seed).uniform(low, high, (count, 3)).astype(np.float32)


def refused(capsys, argv, *words, code=1, alone=False):
    """Run the CLI on `argv`: it exits `code` with one error line holding every one of `words`
    (after the one-line usage for a usage error), no traceback and nothing "unexpected"; with
    `alone`, that line is all of stderr (code 1). Returns the line."""
    from voxbake.cli.main import main

    got = main([str(a) for a in argv])
    err = capsys.readouterr().err
    assert got == code, err
    assert "Traceback" not in err and "unexpected" not in err, err
    lines = [line for line in err.splitlines() if ": error: " in line]
    assert len(lines) == 1, err
    if alone and code != 2:
        assert err.strip() == lines[0], err
    for w in words:
        assert w in lines[0], err
    return lines[0]
