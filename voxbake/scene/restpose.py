"""Rest-pose texture space: bake a solid texture once around the rest pose, carry the rest
position with the mesh, and look the texture up there in every frame, so it sticks.

Each frame's mesh is written with the rest position under both conventional names, `rest`
(Houdini) and `Pref` (RenderMan, Alembic): as 3-component point arrays in .vtp, and as scalar
vertex properties rest_x rest_y rest_z and Pref_x Pref_y Pref_z in .ply (PLY has no vector
properties); colours: .ply red green blue are 8-bit sRGB (what PLY readers assume), .vtp "Cd"
is float linear RGB. A USD stage (`usd=`) holds the whole animation as one UsdGeom.Mesh with
time-sampled points and normals, primvars:rest and primvars:displayColor (linear), and the
texture volume as a UsdVol.Volume referencing the VDB (voxbake.files.usd). The swim metric of a
frame is the mean and maximum change of each vertex's texture value from the rest frame,
computed from the frames as written: each frame's .ply is read back and the texture looked up
at its Pref attribute (0 when the rest position survived the round trip through the file) and
at its points P (grows with the deformation).
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

from voxbake.files.pictures import image_data, pyvista_offscreen
from voxbake.files.atomic import atomic_output, check_output_paths
from voxbake.job.frames import MAX_FRAMES
from voxbake.files.meshes import save_polydata
from voxbake.files.verify import image_verifier, mesh_verifier
from voxbake.bake.bricks import BRICK, BrickSet, bricks_inside, bricks_near_surface
from voxbake.scene.deform import DEFORMERS, deform
from voxbake.errors import ParameterError
from voxbake.domain.grid import Grid
from voxbake.domain.mesh import MeshError, TriangleMesh
from voxbake.bake.points import evaluate_field
from voxbake.bake.sparse import bake_bricks
from voxbake.fields.textures import TextureSpec
from voxbake.bake.dense import field_channels
from voxbake.files.vdb import VolumeGrid, conventional_class, write_vdb
from voxbake.opencl.memory import check_host_fits


def sample(volume: np.ndarray, grid: Grid, points) -> np.ndarray:
    """Trilinear samples of a [x, y, z(, c)] volume on `grid` at world points (N, 3), in the
    volume's own transform (voxel centres at grid.origin + index * voxel size); 0 outside."""
    pv = pyvista_offscreen()
    image = image_data(volume, (grid.voxel_size,) * 3, grid.origin, name="v")
    probe = pv.PolyData(np.asarray(points, dtype=np.float64)).sample(image)
    return np.asarray(probe.point_data["v"], dtype=np.float32)


def read_sequence(paths, rest: TriangleMesh) -> list[TriangleMesh]:
    """Meshes of the same topology as `rest` (same point count and triangles), in order."""
    from voxbake.domain.mesh import read_mesh

    frames = []
    for p in paths:
        m = read_mesh(p)
        if m.points.shape != rest.points.shape or not np.array_equal(m.triangles, rest.triangles):
            raise MeshError(f"{p}: topology differs from the rest pose ({len(m.points)} points and "
                            f"{len(m.triangles)} triangles against {len(rest.points)} and {len(rest.triangles)})")
        frames.append(m)
    return frames


def write_frame_mesh(folder: Path, name: str, points, rest: TriangleMesh, colours=None) -> list[Path]:
    """`name`.vtp and `name`.ply with the rest position as `rest` and `Pref` (see above);
    `colours` linear RGB (N, 3): float "Cd" in the .vtp, 8-bit sRGB red green blue in the .ply."""
    import meshio

    from voxbake.scene.uvbake import linear_to_srgb, to_8bit

    pv = pyvista_offscreen()
    faces = np.hstack([np.full((len(rest.triangles), 1), 3), rest.triangles]).ravel()
    poly = pv.PolyData(np.asarray(points, dtype=np.float32), faces)
    poly.point_data["rest"] = rest.points
    poly.point_data["Pref"] = rest.points
    if colours is not None:
        poly.point_data["Cd"] = colours
    written = [save_polydata(poly, folder / f"{name}.vtp")]
    data = {f"{n}_{a}": rest.points[:, i].astype(np.float32) for n in ("rest", "Pref") for i, a in enumerate("xyz")}
    if colours is not None:
        srgb = to_8bit(linear_to_srgb(colours))  # PLY readers take 8-bit colour as sRGB
        data.update({c: np.ascontiguousarray(srgb[:, i]) for i, c in enumerate(("red", "green", "blue"))})
    ply = folder / f"{name}.ply"
    with atomic_output(ply, verify=mesh_verifier(len(rest.points), len(rest.triangles))) as tmp:
        meshio.write(str(tmp), meshio.Mesh(np.asarray(points, dtype=np.float32), [("triangle", rest.triangles)],
                                           point_data=data), file_format="ply", binary=True)
    written.append(ply)
    return written


def read_frame_mesh(ply: Path) -> tuple[np.ndarray, np.ndarray]:
    """(points P, rest position Pref) of a frame's .ply as written, each (N, 3) float32."""
    import meshio

    mesh = meshio.ply.read(str(ply))  # verified complete when written (meshio hangs on a cut header)
    pref = np.stack([mesh.point_data[f"Pref_{a}"] for a in "xyz"], axis=1).astype(np.float32)
    return np.asarray(mesh.points, dtype=np.float32), pref


@dataclasses.dataclass
class FrameSwim:
    frame: int
    pref_mean: float
    pref_max: float
    p_mean: float
    p_max: float


@dataclasses.dataclass
class Animation:
    volume: Path
    meshes: list[Path]
    pictures: list[Path]
    animation: Path | None
    swim: list[FrameSwim]
    interpolation_error: float  # mean |sampled - evaluated| at the rest points
    stage: Path | None = None  # the USD stage, when one was asked for


# The names animate writes, which animation_outputs lists.
TEXTURE_VDB, ANIMATION_GIF = "texture.vdb", "animation.gif"


def _frame_stem(f: int) -> str:
    return f"frame_{f:04d}"


def _stage_volume(usd: Path) -> Path:
    """A stage's texture VDB where there is no output folder: beside it."""
    return usd.with_name(f"{usd.stem}_texture.vdb")


def animation_outputs(folder, usd, frames: int, render: bool = True) -> list[Path]:
    """The files `animate` writes for `frames` poses: into `folder` (texture.vdb, each frame's
    .vtp and .ply, with `render` its .png and animation.gif) and the USD stage `usd` (with its
    <stem>_texture.vdb where there is no folder); either may be None."""
    out = []
    if folder is not None:
        folder = Path(folder)
        out.append(folder / TEXTURE_VDB)
        for f in range(frames):
            out += [folder / f"{_frame_stem(f)}.vtp", folder / f"{_frame_stem(f)}.ply"]
            if render:
                out.append(folder / f"{_frame_stem(f)}.png")
        if render:
            out.append(folder / ANIMATION_GIF)
    if usd is not None:
        out.append(Path(usd))
        if folder is None:
            out.append(_stage_volume(Path(usd)))
    return out


def animate(rest: TriangleMesh, spec: TextureSpec, folder, *, deformer: str | None = None, frames: int | None = None,
            amount: float | None = None, sequence: list[TriangleMesh] | None = None, resolution: int = 128,
            band: float | None = None, inside: bool = False, render: bool = True, runtime=None,
            usd=None, fps: float = 24.0) -> Animation:
    """The whole rest-pose pipeline: sparse bake in a band around the rest surface (with
    `inside`, of the bricks inside it and that band), `frames` frames (default 24) deformed by
    `deformer` (default twist, at its default `amount` unless given), or the meshes of
    `sequence` (then deformer, frames and amount do not apply), meshes with rest/Pref, swim
    metrics, pictures, into `folder`; with `usd` (a .usda/.usdc/.usd path) also one USD stage
    of the animation (frame f at time code f + 1, `fps` per second, in (0, 10000]), its texture
    VDB beside it as <stem>_texture.vdb when there is no folder. `folder` may be None when
    `usd` is given (no per-frame meshes, no pictures). Every parameter is checked before any work."""
    if sequence is not None:
        given = [n for n, v in (("deformer", deformer), ("frames", frames), ("amount", amount)) if v is not None]
        if given:
            raise ParameterError(f"{', '.join(given)}: the poses come from the sequence; "
                                 f"{'it does' if len(given) == 1 else 'they do'} not apply")
    else:
        deformer = "twist" if deformer is None else deformer
        frames = 24 if frames is None else frames
        if isinstance(frames, bool) or not isinstance(frames, (int, np.integer)) or not 2 <= frames <= MAX_FRAMES:
            raise ParameterError(f"frames = {frames!r} must be an integer in 2..{MAX_FRAMES:,}")
        if not isinstance(deformer, str) or deformer not in DEFORMERS:
            raise ParameterError(f"deformer = {deformer!r} is unknown; one of {', '.join(DEFORMERS)}")
        if amount is not None:  # before the bake, not at the first frame
            DEFORMERS[deformer].amount.check(amount)
    if isinstance(resolution, bool) or not isinstance(resolution, (int, np.integer)) or resolution < 1:
        raise ParameterError(f"resolution = {resolution!r} must be an integer >= 1")
    if band is not None and not (isinstance(band, (int, float, np.number)) and math.isfinite(band) and band > 0):
        raise ParameterError(f"band = {band!r} must be a positive number (world units)")
    if folder is None and usd is None:
        raise ParameterError("nothing to write: give an output folder or a USD stage")
    if usd is not None and not (isinstance(fps, (int, float, np.number)) and math.isfinite(fps) and 0 < fps <= 1e4):
        raise ParameterError(f"fps = {fps!r} must be a number in (0, 10000]")
    folder = Path(folder) if folder is not None else None
    usd = Path(usd) if usd is not None else None
    # every file's name before any work: a frame's name taken by a folder failed after the
    # texture and the frames before it were written
    check_output_paths(animation_outputs(folder, usd, len(sequence) if sequence is not None else frames, render))
    lo, hi = rest.bounds
    size = float(np.max(hi - lo))
    voxel = size / resolution
    band = band if band is not None else 3 * voxel
    pad = band + 2 * BRICK * voxel
    grid = Grid.from_bounds(lo - pad, hi + pad, voxel_size=voxel)
    # the lookups sample a dense copy of the density and colour (4 floats a voxel)
    check_host_fits(grid.voxel_count * 16, f"the rest-pose volume of {grid.dims} voxels",
                    "use a smaller --res")
    bricks = bricks_near_surface(rest, grid, band)
    if inside:  # the band and the interior: vertices move inwards as well as outwards
        inner = bricks_inside(rest, grid)
        both = np.unique(np.concatenate([bricks.origins, inner.origins]), axis=0)
        bricks = BrickSet(grid, both, f"{bricks.how} and inside")
    trees = bake_bricks(spec, bricks, runtime=runtime, quiet=True).trees.grids
    # the swim is measured on the raw pattern (the texture's value; its density is a mapping of it)
    pattern, colour = trees["pattern"], trees["Cd"]
    channels = field_channels(spec)
    volume_path = folder / TEXTURE_VDB if folder is not None else _stage_volume(usd)
    volume_path = write_vdb(volume_path, [VolumeGrid(n, None, grid, grid_class=conventional_class(n, c == 3),
                                                     tree=trees[n]) for n, c in channels], spec.to_dict())
    dense = np.zeros(grid.dims, np.float32)
    pattern.copyToArray(dense, ijk=(0, 0, 0))
    dense_colour = np.zeros(grid.dims + (3,), np.float32)
    colour.copyToArray(dense_colour, ijk=(0, 0, 0))
    at_rest = sample(dense, grid, rest.points)
    direct = evaluate_field(rest.points, spec, runtime=runtime)["pattern"]
    poses = [m.points for m in sequence] if sequence is not None else \
        [deform(rest.points, deformer, f / (frames - 1), amount) for f in range(frames)]
    swim, meshes, pictures = [], [], []
    pref_colours = sample(dense_colour, grid, rest.points)
    for f, points in enumerate(poses):
        if folder is not None:
            written = write_frame_mesh(folder, _frame_stem(f), points, rest, pref_colours)
            meshes += written
            back_points, back_pref = read_frame_mesh(written[1])  # what a renderer will get
        else:  # a stage alone writes no frame meshes: the points as the stage holds them
            back_points, back_pref = points, rest.points
        via_pref = np.abs(sample(dense, grid, back_pref) - at_rest)
        via_p = np.abs(sample(dense, grid, back_points) - at_rest)
        swim.append(FrameSwim(f, float(via_pref.mean()), float(via_pref.max()),
                              float(via_p.mean()), float(via_p.max())))
        if render and folder is not None:
            pictures.append(_render_pair(folder / f"{_frame_stem(f)}.png", points, rest, pref_colours,
                                         sample(dense_colour, grid, points), f))
    gif = write_gif(folder / ANIMATION_GIF, pictures) if pictures else None
    stage = None
    if usd is not None:
        from voxbake.files.usd import Field, Mesh, Volume, write_stage

        fields = [Field(n, c, conventional_class(n, c == 3)) for n, c in channels]
        stage = write_stage(usd, fps=fps, volumes=[Volume("texture", fields, volume_path)],
                            meshes=[Mesh("mesh", rest.triangles, {f + 1: pts for f, pts in enumerate(poses)},
                                         rest=rest.points, colour=pref_colours, uv=rest.uv)])
    return Animation(volume_path, meshes, pictures, gif, swim, float(np.abs(at_rest - direct).mean()), stage)


def write_gif(path: Path, pictures: list[Path], frame_ms: int = 80) -> Path:
    """An animated GIF of the PNG `pictures`, looping, `frame_ms` per frame; atomic, read back."""
    from PIL import Image  # pyvista's own dependency

    images = [Image.open(p).convert("RGB") for p in pictures]
    with atomic_output(path, verify=image_verifier("GIF")) as tmp:
        images[0].save(tmp, format="GIF", save_all=True, append_images=images[1:], duration=frame_ms, loop=0)
    return path


def _render_pair(path: Path, points, rest: TriangleMesh, stuck, swimming, frame: int) -> Path:
    pv = pyvista_offscreen()
    faces = np.hstack([np.full((len(rest.triangles), 1), 3), rest.triangles]).ravel()
    plotter = pv.Plotter(off_screen=True, shape=(1, 2), window_size=(960, 420))
    for col, (colours, title) in enumerate(((stuck, "looked up at Pref: sticks"),
                                            (swimming, "looked up at P: swims"))):
        plotter.subplot(0, col)
        plotter.set_background("white")
        mesh = pv.PolyData(np.asarray(points, dtype=np.float64), faces)
        plotter.add_mesh(mesh, scalars=(np.clip(colours, 0, 1) * 255).astype(np.uint8), rgb=True,
                         smooth_shading=True)
        plotter.add_text(f"{title} (frame {frame})", font_size=9, color="black")
        plotter.camera_position = "iso"
    plotter.link_views()
    with atomic_output(path, verify=image_verifier("PNG", size=(960, 420))) as tmp:
        plotter.screenshot(str(tmp))
    plotter.close()
    return path
