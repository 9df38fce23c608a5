"""The texture gallery: bake every texture at a small size and render it off screen.

    python examples/gallery.py [--res 96] [--out docs/gallery]

Writes NAME.png for every registered texture: the colour field on three orthogonal slices,
or, for clouds, a volume rendering of the density.
"""

import argparse
from pathlib import Path

from voxbake import Grid
from voxbake.analysis.render import render
from voxbake.baker.textures import TEXTURES, TextureSpec, bake_texture


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--res", type=int, default=96)
    parser.add_argument("--out", type=Path, default=Path("docs/gallery"))
    args = parser.parse_args(argv)
    grid = Grid.from_bounds((-1, -1, -1), (1, 1, 1), resolution=args.res)
    written = []
    for name in TEXTURES:
        baked = bake_texture(TextureSpec.create(name), grid)
        volume = name == "clouds"
        written.append(render(baked.values if volume else baked.colour, (grid.voxel_size,) * 3, grid.origin,
                              args.out / f"{name}.png", style="volume" if volume else "slices",
                              cmap="bone", window=(480, 360), title=name))
        print(written[-1])
    return written


if __name__ == "__main__":
    main()
