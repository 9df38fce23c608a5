"""Brownian motion in one dimension: white noise, Brownian motion (its integral, 1/f^2) and
fractional Brownian motion 1/f^beta by spectral synthesis, with their measured spectra.

    python examples/brownian.py [--n 16384] [--out docs]

Writes brownian.png (series and spectra) and noise_comparison.png (every basis noise's
spectrum and histogram side by side).
"""

import argparse
from pathlib import Path

import numpy as np

from voxbake.analysis.brownian import brownian_motion, fractional_brownian_motion, white_noise
from voxbake.analysis.report import compare_noises
from voxbake.analysis.spectrum import fit_loglog_slope, radial_power_spectrum


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=16384)
    parser.add_argument("--out", type=Path, default=Path("docs"))
    parser.add_argument("--compare-size", type=int, default=96)
    args = parser.parse_args(argv)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    series = [("white noise (beta 0)", white_noise(args.n, 1), 0.0),
              ("Brownian motion (beta 2)", brownian_motion(args.n, 2), 2.0)]
    series += [(f"fBm beta {b:g}", fractional_brownian_motion(args.n, b, 3), b) for b in (1.0, 1.5, 2.5, 3.0)]
    fig, axes = plt.subplots(len(series), 2, figsize=(11, 2.1 * len(series)))
    for row, (name, s, beta) in enumerate(series):
        f, p = radial_power_spectrum(s)
        fit = fit_loglog_slope(f, p, 1e-3, 0.1)
        axes[row, 0].plot(s, lw=0.5)
        axes[row, 0].set_title(name, fontsize=9)
        axes[row, 1].loglog(f, p, lw=0.4)
        axes[row, 1].set_title(f"spectrum: slope {fit.slope:.2f} (expected {-beta:g})", fontsize=9)
        print(f"{name}: measured slope {fit.slope:.3f}, expected {-beta:g}")
    fig.tight_layout()
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / "brownian.png"
    fig.savefig(path, dpi=80)
    plt.close(fig)
    comparison = compare_noises(args.out / "noise_comparison.png", size=args.compare_size)
    print(path)
    print(comparison)
    return [path, comparison]


if __name__ == "__main__":
    main()
