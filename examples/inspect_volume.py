"""Inspect a VDB in pyvista: statistics and three pictures (volume, isosurface, slices).

    python examples/inspect_volume.py [FILE.vdb] [--out out/examples]

Without FILE it bakes a small ridged multifractal first.
"""

import argparse
from pathlib import Path

from voxbake import Grid, NoiseSpec
from voxbake.analysis.inspect import inspect_file
from voxbake.files.pictures import render
from voxbake import make_job, run


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("file", nargs="?", type=Path)
    parser.add_argument("--res", type=int, default=96)
    parser.add_argument("--out", type=Path, default=Path("out/examples"))
    args = parser.parse_args(argv)
    path = args.file
    if path is None:
        grid = Grid.from_bounds((0, 0, 0), (2, 2, 1), resolution=args.res)
        spec = NoiseSpec(noise="perlin", fractal="ridged_multifractal", octaves=5, frequency=1.5)
        (path,) = run(make_job(spec, [args.out / "ridged.vdb"], grid=grid)).paths
    written = []
    for report in inspect_file(path):
        print(f"{report.name}: {report.active_voxels:,} active, range [{report.min:.4g}, {report.max:.4g}], "
              f"mean {report.mean:.4g}")
        # a scalar grid three ways; a colour or vector grid (Cd, gradient) as slices, the one
        # style that draws its three components
        for style in ("volume", "iso", "slices") if report.values.ndim == 3 else ("slices",):
            written.append(render(report.values, report.voxel_size, report.origin,
                                  args.out / f"{path.stem}_{report.name}_{style}.png", style=style,
                                  title=f"{report.name}: {style}"))
    for p in written:
        print(p)
    return written


if __name__ == "__main__":
    main()
