"""Displacement: fractal terrain (fBm heights and midpoint displacement), heightfield and
normal-map EXRs, and displaced surfaces as narrow-band level sets."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

from voxbake.checks import is_integer, is_number, real_field
from voxbake.files.atomic import atomic_output, check_output_path
from voxbake.errors import OutputError, ParameterError
from voxbake.bake.points import evaluate_points
from voxbake.fields.noise import NoiseSpec
from voxbake.fields.registry import NOISE_PARAMS_BY_NAME


@dataclasses.dataclass
class Terrain:
    """Heights h[i, j] over the plane points (x_i, y_j) (world units), with normals."""

    x: np.ndarray        # (nx,) world x of the columns
    y: np.ndarray        # (ny,) world y of the rows
    height: np.ndarray   # (nx, ny) [x, y]
    normal: np.ndarray   # (nx, ny, 3), unit, z up

    def __post_init__(self):
        # checked as made: a NaN height went into a .vtp, and mismatched axes failed in numpy
        # inside the writers (the EXR's written anyway)
        for name in ("x", "y"):
            axis = real_field(f"terrain {name}", getattr(self, name), None)  # as given: no float64 copy
            if axis.ndim != 1 or len(axis) < 2 or not np.isfinite(axis).all() or not (np.diff(axis) > 0).all():
                raise ParameterError(f"terrain {name} must be 2 or more finite, increasing positions")
        shape = (len(self.x), len(self.y))
        for name, want in (("height", shape), ("normal", shape + (3,))):
            values = real_field(f"terrain {name}", getattr(self, name), None)
            if values.shape != want:
                raise ParameterError(f"terrain {name} must have shape {want} (x, y), got {values.shape}")
            if not np.isfinite(values).all():
                bad = int(np.count_nonzero(~np.isfinite(values)))
                raise ParameterError(f"terrain {name}: {bad:,} values are not finite numbers (NaN or inf)")

    @property
    def size(self) -> tuple[float, float]:
        return float(self.x[-1] - self.x[0]), float(self.y[-1] - self.y[0])


def _plane(size: float, resolution: int):
    if isinstance(resolution, (bool, np.bool_)) or not isinstance(resolution, (int, np.integer)) \
            or not 2 <= resolution <= 16385:
        raise ParameterError(f"resolution = {resolution!r} must be an integer in 2..16385")
    try:
        size = float(size)  # an int past float64 (10**400) raised OverflowError below
    except (TypeError, ValueError, OverflowError):
        raise ParameterError(f"size = {size!r} must be a positive distance") from None
    resolution = int(resolution)
    if not (size > 0 and math.isfinite(size)):
        raise ParameterError(f"size = {size!r} must be a positive distance")
    # the points are float32: their spacing a normal float32 (1e-320 gave 0 spacing and NaN
    # texture coordinates), the plane's half within its range
    f32 = np.finfo(np.float32)
    step = size / (resolution - 1)
    if not (size / 2 <= f32.max and step >= f32.tiny):
        raise ParameterError(f"size = {size!r}: {resolution} points {step:.3g} apart are outside float32's normal "
                             f"range [{float(f32.tiny):.3g}, {float(f32.max):.3g}]")
    axis = np.linspace(-size / 2, size / 2, resolution).astype(np.float32)
    if not np.all(np.diff(axis) > 0):
        raise ParameterError(f"size = {size!r}: {resolution} points across it are not distinct in float32")
    return axis, axis.copy()


def fbm_terrain(spec: NoiseSpec, size: float = 10.0, resolution: int = 257, runtime=None) -> Terrain:
    """Heights h = F(x, y, 0) of a noise (any basis and fractal sum; amplitude scales it) over a
    size x size plane centred on the origin, resolution^2 points; normals from the analytic
    gradient: n = normalize(-dh/dx, -dh/dy, 1)."""
    x, y = _plane(size, resolution)
    pts = np.stack(np.meshgrid(x, y, np.zeros(1, np.float32), indexing="ij"), -1).reshape(-1, 3)
    h, g = evaluate_points(pts, spec, gradient=True, runtime=runtime)
    n = np.stack([-g[:, 0], -g[:, 1], np.ones(len(g), np.float32)], 1)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    return Terrain(x, y, h.reshape(len(x), len(y)), n.reshape(len(x), len(y), 3).astype(np.float32))


def diamond_square(levels: int, roughness: float, seed: int = 0, size: float = 10.0,
                   amplitude: float = 1.0) -> Terrain:
    """Midpoint displacement on a (2^levels + 1)^2 grid: each level halves the step, sets
    square centres (diamond step) and edge midpoints (square step) to the mean of their
    neighbours plus a Gaussian offset whose deviation shrinks by 2^-H per level, H the
    roughness exponent. The structure function E[(h(x + d) - h(x))^2] grows like d^(2H); 1D
    sections then have spectrum 1/f^(2H + 1), i.e. fBm's beta = 2H + 1."""
    if not is_integer(levels) or not 1 <= levels <= 13:
        raise ParameterError(f"levels = {levels!r} must be an integer in 1..13 (grid of 2^levels + 1)")
    if not is_number(roughness) or not 0.0 < roughness <= 1.0:
        raise ParameterError(f"roughness H = {roughness!r} must be a number in (0, 1]")
    levels, roughness = int(levels), float(roughness)
    # the ranges of the noise's own seed and amplitude, which fbm terrain checks through its spec
    seed = NOISE_PARAMS_BY_NAME["seed"].check(seed)
    amplitude = NOISE_PARAMS_BY_NAME["amplitude"].check(amplitude)
    rng = np.random.default_rng(seed)
    n = 2 ** levels + 1
    h = np.zeros((n, n))
    h[::n - 1, ::n - 1] = rng.standard_normal((2, 2))
    step, sigma = n - 1, 1.0
    while step > 1:
        half = step // 2
        sigma *= 0.5 ** roughness
        # diamond: centres of the squares
        corners = (h[:-1:step, :-1:step] + h[step::step, :-1:step] + h[:-1:step, step::step] + h[step::step, step::step])
        h[half::step, half::step] = corners / 4 + sigma * rng.standard_normal(corners.shape)
        # square: edge midpoints, from the (up to 4) neighbours at distance half
        for oi, oj in ((half, 0), (0, half)):
            ii, jj = np.meshgrid(np.arange(oi, n, step), np.arange(oj, n, step), indexing="ij")
            total, count = np.zeros(ii.shape), np.zeros(ii.shape)
            for di, dj in ((-half, 0), (half, 0), (0, -half), (0, half)):
                a, b = ii + di, jj + dj
                ok = (a >= 0) & (a < n) & (b >= 0) & (b < n)
                total[ok] += h[a[ok], b[ok]]
                count[ok] += 1
            h[ii, jj] = total / count + sigma * rng.standard_normal(ii.shape)
        step = half
    h *= amplitude / max(h.std(), 1e-12)
    x, y = _plane(size, n)
    dx = x[1] - x[0]
    gx, gy = np.gradient(h, dx, dx)  # grid data: differences are all there is
    nrm = np.stack([-gx, -gy, np.ones_like(h)], -1)
    nrm /= np.linalg.norm(nrm, axis=-1, keepdims=True)
    return Terrain(x, y, h.astype(np.float32), nrm.astype(np.float32))


def _check_terrain(terrain) -> None:
    if not isinstance(terrain, Terrain):
        raise ParameterError(f"terrain must be a Terrain (fbm_terrain, diamond_square), got {type(terrain).__name__}")


def terrain_uv(terrain: Terrain) -> np.ndarray:
    """Texture coordinates (nx, ny, 2) [x, y] of the terrain's grid: u along x and v along y,
    each 0 to 1 edge to edge (v up: the top row of the heightfield EXR is v = 1)."""
    _check_terrain(terrain)
    u = (terrain.x - terrain.x[0]) / (terrain.x[-1] - terrain.x[0])
    v = (terrain.y - terrain.y[0]) / (terrain.y[-1] - terrain.y[0])
    return np.stack(np.meshgrid(u, v, indexing="ij"), -1).astype(np.float32)


def terrain_mesh(terrain: Terrain):
    """The terrain as a TriangleMesh with its grid's UVs (terrain_uv), two triangles per cell."""
    _check_terrain(terrain)
    from voxbake.domain.mesh import TriangleMesh

    nx, ny = terrain.height.shape
    xx, yy = np.meshgrid(terrain.x, terrain.y, indexing="ij")
    points = np.stack([xx, yy, terrain.height], -1).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(nx - 1), np.arange(ny - 1), indexing="ij")
    a = (i * ny + j).ravel()
    tris = np.concatenate([np.stack([a, a + ny, a + ny + 1], 1), np.stack([a, a + ny + 1, a + 1], 1)])
    return TriangleMesh(points.astype(np.float32), tris.astype(np.int32), terrain_uv(terrain).reshape(-1, 2))


UP_AXES = ("y", "z")


def z_up_to_y_up(v: np.ndarray) -> np.ndarray:
    """(x, y, z) of voxbake's Z-up world as (x, z, -y): the Y-up frame of the OBJ convention,
    the rotation Blender's OBJ exporter applies (up +Y, forward -Z) and its importer undoes."""
    v = np.asarray(v)
    return np.stack([v[..., 0], v[..., 2], -v[..., 1]], -1)


def write_terrain(terrain: Terrain, path, up: str | None = None) -> Path:
    """A mesh of the terrain (.ply, .obj or .vtp) with point normals and the grid's texture
    coordinates (terrain_uv: OBJ vt, PLY u v), through pyvista. `up`: the up axis of an OBJ,
    "y" (the OBJ convention, default) or "z" (voxbake's world as is); PLY and VTP are Z-up."""
    _check_terrain(terrain)
    from voxbake.files.pictures import pyvista_offscreen

    from voxbake.files.meshes import MESH_OUTPUTS, save_polydata

    path = check_output_path(path, MESH_OUTPUTS)
    obj = path.suffix.lower() == ".obj"
    if up is not None and up not in UP_AXES:
        raise ParameterError(f"up = {up!r}: use y or z")
    if up is not None and not obj:
        raise ParameterError(f"{path}: the up axis is for OBJ files; PLY and VTP are written Z-up")
    y_up = obj and (up or "y") == "y"
    pyvista = pyvista_offscreen()

    nx, ny = terrain.height.shape
    xx, yy = np.meshgrid(terrain.x, terrain.y, indexing="ij")
    points = np.stack([xx, yy, terrain.height], -1)
    normals = terrain.normal
    if y_up:
        points, normals = z_up_to_y_up(points), z_up_to_y_up(normals)
    grid = pyvista.StructuredGrid(points[..., 0], points[..., 1], points[..., 2])
    # on the grid (points in x-fastest order), before extract_surface renumbers the points
    grid.point_data.active_normals = normals.reshape(-1, 3, order="F")  # written as vn in OBJ
    grid.active_texture_coordinates = terrain_uv(terrain).reshape(-1, 2, order="F")  # vt in OBJ
    surface = grid.extract_surface(algorithm="dataset_surface").triangulate()
    return save_polydata(surface, path)


def write_heightfield_exr(terrain: Terrain, path, normal_map: bool = False) -> Path:
    """The heights as one float32 channel Y (row 0 at +y, columns along x), or with `normal_map`
    the normals as R G B = n / 2 + 1/2; the world size and height range in the header."""
    _check_terrain(terrain)
    import OpenEXR

    from voxbake.files.exr import write_exr_file
    from voxbake.files.verify import exr_verifier

    path = check_output_path(path, (".exr",))
    # as the mesh writers' read-back refuses them: NaN or inf heights are no heightfield
    values = terrain.normal if normal_map else terrain.height
    if not np.isfinite(values).all():
        bad = int(np.count_nonzero(~np.isfinite(values)))
        raise OutputError(f"{path}: {bad:,} {'normal components' if normal_map else 'heights'} are not finite "
                          "numbers (NaN or inf); nothing was written")
    img = np.swapaxes(terrain.normal if normal_map else terrain.height, 0, 1)[::-1]
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "voxbake:worldSize": np.array(terrain.size, np.float32),
              "voxbake:heightRange": np.array([terrain.height.min(), terrain.height.max()], np.float32),
              "voxbake:layout": "normal map" if normal_map else "heightfield"}
    if normal_map:
        rgb = np.ascontiguousarray(img * 0.5 + 0.5, dtype=np.float32)
        channels = {c: np.ascontiguousarray(rgb[..., i]) for i, c in enumerate("RGB")}
    else:
        channels = {"Y": np.ascontiguousarray(img, dtype=np.float32)}
    with atomic_output(path, verify=exr_verifier(1, list(channels))) as tmp:
        write_exr_file(OpenEXR.File(header, channels), tmp, path)
    return path


def displaced_level_set(mesh, spec: NoiseSpec, grid, band: float, runtime=None):
    """The surface of `mesh` moved along its normal by the noise F(p) (world units; the spec's
    amplitude sets the height), as a narrow-band level set on `grid` (see bake/shape.py):
    phi = phi0 - F, |phi| < band active, background +band outside and -band inside."""
    from voxbake.bake.shape import bake_shape

    return bake_shape(spec, mesh, grid, band, displace=True, runtime=runtime, quiet=True).surface
