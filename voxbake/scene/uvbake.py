"""Texture mapping: bake a solid (a texture, a noise, or a baked VDB volume) into a mesh's UV map.

Each triangle is rasterized in UV space; each texel whose centre lies inside it takes the
solid's value at the texel's point on the rest-pose surface (barycentric interpolation of the
triangle's rest positions), so a deformed frame with the same UVs gives the same map.

Conventions:
- a map of W x H texels is an image indexed [row, column]; texel (row j, column i) has its
  centre at (u, v) = ((i + 0.5) / W, 1 - (j + 0.5) / H): v up, row 0 at v = 1, as OBJ, Blender
  and USD have it;
- UVs outside [0, 1] wrap (the map repeats, as DCC tools and engines address it): each
  triangle is moved by whole tiles to start in [0, 1) and its texels are taken modulo the map;
  a triangle wider than one tile in u or v is refused (one map cannot hold it);
- a texel centre on the edge of two triangles (or inside overlapping UV islands) takes the
  triangle of the highest index;
- padding: texels inside no triangle but within `padding` texels (Euclidean, across the wrap)
  of one take the nearest inside texel's value, so mip-maps do not bleed the background in;
- colours are linear RGB; PNGs are written sRGB-encoded (IEC 61966-2-1), EXRs linear;
- normal maps are tangent space, OpenGL convention (green along +v), per-triangle frames from
  the UV derivatives: n' = normalize(N - s (g - (g.N) N)) for the solid's gradient g and
  s = height_scale, the normal of the surface displaced by s * scalar along N; stored as
  n/2 + 1/2 (PNG: not sRGB).
"""

from __future__ import annotations

import contextlib
import dataclasses
import json
import math
from pathlib import Path
from typing import Protocol

import numpy as np

from voxbake.bake.points import evaluate_points, evaluate_texture
from voxbake.checks import check_text_path
from voxbake.domain.mesh import UV_NOTE, MeshError, TriangleMesh
from voxbake.errors import GridTooLargeError, OutputError, ParameterError, not_a_file
from voxbake.fields.colormaps import evaluate as colormap_evaluate, get_colormap
from voxbake.fields.noise import NoiseSpec
from voxbake.fields.textures import TextureSpec
from voxbake.files.atomic import IncompleteFile, atomic_output, check_distinct, check_output_path
from voxbake.files.verify import read_vdb_descriptors
from voxbake.opencl.memory import host_available_bytes
from voxbake.opencl.runtime import Runtime

MAX_SIDE = 32768     # texels per side: far beyond a real map, keeps flat indices in int32 range
MAX_PADDING = 1024   # texels
# Working memory per texel at the peak, measured (peak RSS of a 2048 x 2048 bake and write):
# 149 bytes, 168 with a normal map; the triangle index and surface point of every texel, the
# value and colour, the padding's distances and nearest indices, the sRGB conversion in float64.
BYTES_PER_TEXEL = 160
NORMAL_BYTES_PER_TEXEL = 32
EVAL_BATCH = 1 << 21  # points per device call: bounds the device buffers, not the map
RASTER_BATCH = 1 << 20  # candidate texels tested per numpy pass (about 100 MB of temporaries)
OUTPUT_SUFFIXES = (".png", ".exr")


class Solid(Protocol):
    """What bake_uv needs of a solid: values and colours at world points, and for normal
    maps the gradient of the values (world units)."""

    scalar_name: str

    def evaluate(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]: ...  # (N,), (N, 3)

    def gradient(self, points: np.ndarray) -> np.ndarray: ...  # (N, 3)

    def describe(self) -> dict: ...


@dataclasses.dataclass(frozen=True)
class TextureSolid:
    """A solid texture on the device; its normal-map height is the texture's noise (for the
    textures with a sum, the sum S), gradient by DNoise."""

    spec: TextureSpec
    runtime: Runtime | None = None
    scalar_name: str = "density"

    def evaluate(self, points):
        return evaluate_texture(points, self.spec, runtime=self.runtime)

    def gradient(self, points):
        return evaluate_points(points, self.spec.noise, gradient=True, runtime=self.runtime)[1]

    def describe(self):
        return self.spec.to_dict()


@dataclasses.dataclass(frozen=True)
class NoiseSolid:
    """A noise on the device, coloured by a colormap of 0.5 + 0.5 * value; gradient analytic."""

    spec: NoiseSpec
    colormap: str = "gray"
    runtime: Runtime | None = None
    scalar_name: str = "density"

    def __post_init__(self):
        get_colormap(self.colormap)  # an unknown (or empty) name is refused here, before any work

    def evaluate(self, points):
        values = evaluate_points(points, self.spec, runtime=self.runtime)
        return values, colormap_evaluate(get_colormap(self.colormap), 0.5 + 0.5 * values)

    def gradient(self, points):
        return evaluate_points(points, self.spec, gradient=True, runtime=self.runtime)[1]

    def describe(self):
        return {**self.spec.to_dict(), "colormap": get_colormap(self.colormap).name}


class _GridRegion:
    """One OpenVDB grid made dense over a box of index space, sampled trilinearly at world
    points through the grid's own (linear) transform: voxel centres at integer index
    coordinates, the background beyond the copied box (OpenVDB's BoxSampler rule)."""

    def __init__(self, path: Path, grid, world_lo, world_hi):
        tr = grid.transform
        if not tr.isLinear:
            raise ParameterError(f"{path}: grid {grid.name!r} has a non-linear (frustum) transform; "
                                 "resample it to a linear one first")
        origin = np.array(tr.indexToWorld((0, 0, 0)), dtype=np.float64)
        axes = np.array([tr.indexToWorld(tuple(e)) for e in np.eye(3)], dtype=np.float64) - origin
        self.origin, self.to_index = origin, np.linalg.inv(axes)  # world row vector -> index row vector
        corners = np.array(np.meshgrid(*zip(world_lo, world_hi), indexing="ij")).reshape(3, -1).T
        idx = (corners - origin) @ self.to_index
        lo = np.floor(idx.min(axis=0)).astype(np.int64) - 2  # a margin for the central differences
        hi = np.ceil(idx.max(axis=0)).astype(np.int64) + 2
        alo, ahi = (np.array(b, np.int64) for b in grid.evalActiveVoxelBoundingBox())
        self.empty = grid.activeVoxelCount() == 0 or (np.minimum(hi, ahi + 2) < np.maximum(lo, alo - 2)).any()
        self.lo = np.maximum(lo, alo - 2)
        hi = np.minimum(hi, ahi + 2)
        self.vector = grid.valueTypeName.startswith("vec3")
        background = grid.background
        self.background = tuple(background) if self.vector else (float(background),)
        if self.empty:
            self.data = None
            return
        shape = tuple(int(v) for v in hi - self.lo + 1) + ((3,) if self.vector else ())
        need = math.prod(shape) * 4 * 4  # the copy, and three gradient components for normal maps
        host = host_available_bytes()
        if host is not None and need > host:
            raise GridTooLargeError(f"{path}: grid {grid.name!r} over the mesh's box is {shape[:3]} voxels, "
                                    f"{need / 2**30:.2f} GiB dense, more than the available host memory "
                                    f"({host / 2**30:.2f} GiB)")
        self.data = np.zeros(shape, np.float32)
        grid.copyToArray(self.data, ijk=tuple(int(v) for v in self.lo))
        self.index_scale = self.to_index  # d index / d world, for gradients

    def index_coords(self, points) -> np.ndarray:
        """(3, N) index coordinates relative to the copied box."""
        return ((np.asarray(points, np.float64) - self.origin) @ self.to_index - self.lo).T

    def sample(self, points) -> np.ndarray:
        """(N,) or (N, 3) trilinear samples at world points (N, 3)."""
        from scipy.ndimage import map_coordinates

        if self.data is None:  # nothing active near the surface: the background everywhere
            return np.tile(np.array(self.background, np.float32), (len(points), 1)).reshape(
                (len(points), 3) if self.vector else (len(points),))
        coords = self.index_coords(points)
        chans = [self.data[..., c] for c in range(3)] if self.vector else [self.data]
        out = [map_coordinates(a, coords, order=1, mode="grid-constant", cval=bg, prefilter=False)
               for a, bg in zip(chans, self.background)]
        return np.stack(out, -1).astype(np.float32) if self.vector else out[0].astype(np.float32)

    def gradient(self, points) -> np.ndarray:
        """(N, 3) world-unit gradient: central differences of the voxels, sampled trilinearly,
        carried from index to world space by the transform."""
        from scipy.ndimage import map_coordinates

        if self.data is None:
            return np.zeros((len(points), 3), np.float32)
        coords = self.index_coords(points)
        g = np.stack([map_coordinates(d, coords, order=1, mode="nearest", prefilter=False)
                      for d in np.gradient(self.data)], -1)
        return (g @ self.index_scale.T).astype(np.float32)  # df/dw = (d idx/d w)^T df/d idx


class VolumeSolid:
    """A baked VDB: the scalar from a float grid (default `density`, else the only float grid)
    and the colour from a Vec3 grid (default `Cd`, else the only one); with `grid` one named
    grid only. Without a colour grid the colour is the scalar clamped to [0, 1] as grey;
    without a scalar grid the scalar is the colour's Rec. 709 luminance."""

    def __init__(self, path, grid: str | None = None):
        from voxbake.openvdb_binding import vdb

        self.path = Path(path)
        if not self.path.is_file():
            raise ParameterError(f"{self.path}: {not_a_file(self.path, 'volume file')}")
        check_text_path(str(self.path), ParameterError)  # OpenVDB and OpenEXR open UTF-8 names only
        try:  # the structure first: OpenVDB reads a cut file's metadata and fails only on its grids
            read_vdb_descriptors(self.path)
            found = {m.name: m.valueTypeName for m in vdb.readAllGridMetadata(str(self.path))}
        except IncompleteFile as err:
            raise ParameterError(f"{self.path}: not a readable OpenVDB file ({err})") from None
        except (OSError, RuntimeError, ValueError, LookupError) as err:
            raise ParameterError(f"{self.path}: cannot read as a VDB file ({err})") from None
        if not found:
            raise ParameterError(f"{self.path}: the file holds no grids")
        # the grid types the Python binding reads
        floats = [n for n, t in found.items() if t == "float"]
        vectors = [n for n, t in found.items() if t == "vec3s"]
        listing = ", ".join(f"{n} ({t})" for n, t in found.items())
        if grid is not None:
            if grid not in found:
                raise ParameterError(f"{self.path}: no grid named {grid!r}; it holds {listing}")
            if grid not in floats + vectors:
                raise ParameterError(f"{self.path}: grid {grid!r} is {found[grid]}: use a float or vec3s grid")
            self.scalar_grid = grid if grid in floats else None
            self.colour_grid = grid if grid in vectors else None
        else:
            self.scalar_grid = "density" if "density" in floats else (floats[0] if len(floats) == 1 else None)
            self.colour_grid = "Cd" if "Cd" in vectors else (vectors[0] if len(vectors) == 1 else None)
            if self.scalar_grid is None and self.colour_grid is None:
                raise ParameterError(f"{self.path}: which grid? it holds {listing}; name one with --grid")
        # the EXR channel of the scalar: the grid's name (an unnamed grid: density)
        self.scalar_name = (self.scalar_grid or "density") if self.scalar_grid is not None else "luminance"
        self._vdb = vdb
        self._scalar = self._colour = None

    def prepare(self, world_lo, world_hi) -> None:
        """Read the grids and make them dense over the box the surface points lie in."""
        def region(name):
            try:
                g = self._vdb.read(str(self.path), name)
            except (OSError, RuntimeError, ValueError, LookupError) as err:  # damaged past its descriptors
                raise ParameterError(f"{self.path}: cannot read grid {name!r} ({err})") from None
            return _GridRegion(self.path, g, world_lo, world_hi)

        self._scalar = region(self.scalar_grid) if self.scalar_grid is not None else None
        self._colour = region(self.colour_grid) if self.colour_grid is not None else None
        if all(r is None or r.empty for r in (self._scalar, self._colour)):
            raise ParameterError(f"{self.path}: the mesh lies outside the volume's active voxels "
                                 f"(mesh box {np.round(world_lo, 4).tolist()} to {np.round(world_hi, 4).tolist()})")

    def evaluate(self, points):
        if self._scalar is None and self._colour is None:
            raise ParameterError("VolumeSolid.prepare must be called before evaluate")
        colour = self._colour.sample(points) if self._colour else None
        values = self._scalar.sample(points) if self._scalar else \
            (colour @ np.array([0.2126, 0.7152, 0.0722], np.float32)).astype(np.float32)
        if colour is None:
            colour = np.repeat(np.clip(values, 0, 1)[:, None], 3, axis=1)
        for name, got in ((self.scalar_grid, values if self._scalar else None), (self.colour_grid, colour)):
            if got is not None and not np.isfinite(got).all():  # a map of NaN texels is no map
                bad = int(np.count_nonzero(~np.isfinite(got).reshape(len(points), -1).all(axis=1)))
                raise ParameterError(f"{self.path}: grid {name!r} holds NaN or inf voxels where the surface lies "
                                     f"({bad:,} of {len(points):,} surface points): a map needs finite values there")
        return values, colour

    def gradient(self, points):
        if self._scalar is None:
            raise ParameterError(f"{self.path}: a normal map needs a float grid; "
                                 f"{self.colour_grid!r} is a colour")
        return self._scalar.gradient(points)

    def describe(self):
        return {"volume": str(self.path), "scalar_grid": self.scalar_grid, "colour_grid": self.colour_grid}


@dataclasses.dataclass
class UVMap:
    """A baked map, images indexed [row, column(, channel)], row 0 at v = 1: `values` the
    scalar (H, W) float32, `colour` (H, W, 3) linear RGB, `inside` the texels whose centre lies
    in a triangle, `filled` those and the padding, `triangle` (H, W) int32 (-1 outside every
    triangle), `normal` (H, W, 3) unit tangent-space normals (outside: (0, 0, 1)) or None."""

    values: np.ndarray
    colour: np.ndarray
    inside: np.ndarray
    filled: np.ndarray
    triangle: np.ndarray
    padding: int
    scalar_name: str
    solid: dict
    normal: np.ndarray | None = None

    @property
    def size(self) -> tuple[int, int]:
        """(width, height) in texels."""
        return self.values.shape[1], self.values.shape[0]


def check_map_size(size, normal_map: bool = False) -> tuple[int, int]:
    """(width, height) from one side or two; refused when out of range or too big for the
    host's available memory, with the figures."""
    try:
        sides = tuple(size) if np.ndim(size) == 1 else (size, size)
    except TypeError:
        sides = ()
    if len(sides) != 2 or any(isinstance(s, bool) or not isinstance(s, (int, np.integer)) for s in sides):
        raise ParameterError(f"map size = {size!r} must be one or two whole numbers of texels")
    width, height = (int(s) for s in sides)
    if not (1 <= width <= MAX_SIDE and 1 <= height <= MAX_SIDE):
        raise ParameterError(f"map size = {width} x {height} texels: each side must be in 1..{MAX_SIDE}")
    need = width * height * (BYTES_PER_TEXEL + (NORMAL_BYTES_PER_TEXEL if normal_map else 0))
    host = host_available_bytes()
    if host is not None and need > host:
        raise GridTooLargeError(f"a {width} x {height} map needs about {need / 2**30:.2f} GiB of working memory "
                                f"({need // (width * height)} bytes per texel), more than the available host "
                                f"memory ({host / 2**30:.2f} GiB); use a smaller size")
    return width, height


def require_uvs(mesh: TriangleMesh, what: str = "the mesh") -> np.ndarray:
    """The mesh's UVs, or MeshError saying which meshes have them."""
    if mesh.uv is None and mesh.uv_note is not None:
        raise MeshError(f"{what}: {mesh.uv_note}")
    if mesh.uv is None:
        raise MeshError(f"{what} has no texture coordinates (OBJ vt, PLY u v / s t / texture_u texture_v, "
                        f"USD primvars:st); {UV_NOTE}")
    return mesh.uv


def rasterize(mesh: TriangleMesh, width: int, height: int, positions=None) -> tuple[np.ndarray, np.ndarray]:
    """The triangle covering each texel centre, (H, W) int32 (-1 for none), and each covered
    texel's surface point, (H, W, 3) float32 (barycentric in its triangle of `positions`,
    default the mesh's points; zero where uncovered)."""
    uv = require_uvs(mesh)
    positions = mesh.points if positions is None else positions
    tri = mesh.triangles
    corners = uv.astype(np.float64)[tri]  # (M, 3, 2)
    corners -= np.floor(corners.min(axis=1, keepdims=True))  # wrap: whole tiles off, start in [0, 1)
    extent = corners.max(axis=1) - corners.min(axis=1)
    wide = np.flatnonzero((extent > 1.0).any(axis=1))
    if len(wide):
        t = wide[0]
        raise MeshError(f"triangle {t} spans more than one tile of the UV map (u {uv[tri[t], 0].round(4).tolist()}, "
                        f"v {uv[tri[t], 1].round(4).tolist()}): a wrapped map cannot hold it "
                        f"({len(wide)} such triangles)")
    # texel space: texel (row j, column i) has its centre at (x, y) = (i, j)
    x = corners[..., 0] * width - 0.5
    y = (1.0 - corners[..., 1]) * height - 0.5
    e1x, e1y = x[:, 1] - x[:, 0], y[:, 1] - y[:, 0]
    e2x, e2y = x[:, 2] - x[:, 0], y[:, 2] - y[:, 0]
    area2 = e1x * e2y - e1y * e2x
    i0, i1 = np.ceil(x.min(axis=1)).astype(np.int64), np.floor(x.max(axis=1)).astype(np.int64)
    j0, j1 = np.ceil(y.min(axis=1)).astype(np.int64), np.floor(y.max(axis=1)).astype(np.int64)
    live = np.flatnonzero((np.abs(area2) > 1e-12) & (i1 >= i0) & (j1 >= j0))
    # one work item per bounding-box row of each triangle, in triangle order
    rows = (j1 - j0 + 1)[live]
    item_tri = np.repeat(live, rows)
    item_j = j0[item_tri] + (np.arange(len(item_tri)) - np.repeat(np.cumsum(rows) - rows, rows))
    item_n = (i1 - i0 + 1)[item_tri]
    covered = np.full(width * height, -1, np.int32)
    points = np.zeros((width * height, 3), np.float32)
    p = np.asarray(positions, np.float64)
    ends = np.cumsum(item_n)
    first = 0
    while first < len(item_tri):
        last = int(np.searchsorted(ends, ends[first] - item_n[first] + RASTER_BATCH, side="right"))
        last = max(last, first + 1)
        n = item_n[first:last]
        item = np.repeat(np.arange(first, last), n)
        t = item_tri[item]
        i = i0[t] + (np.arange(len(item)) - np.repeat(np.cumsum(n) - n, n))
        j = item_j[item]
        dx, dy = i - x[t, 0], j - y[t, 0]
        b1 = (dx * e2y[t] - dy * e2x[t]) / area2[t]
        b2 = (e1x[t] * dy - e1y[t] * dx) / area2[t]
        b0 = 1.0 - b1 - b2
        keep = (b0 >= -1e-9) & (b1 >= -1e-9) & (b2 >= -1e-9)
        flat = (j[keep] % height) * width + i[keep] % width
        t, b = t[keep], np.stack([b0[keep], b1[keep], b2[keep]], 1)
        # the highest triangle index wins a texel: the last of each flat index in this pass
        # (candidates run in triangle order), and later passes overwrite earlier ones
        _, last_of = np.unique(flat[::-1], return_index=True)
        sel = len(flat) - 1 - last_of
        flat, t, b = flat[sel], t[sel], b[sel]
        covered[flat] = t
        points[flat] = np.einsum("nk,nkd->nd", b, p[tri[t]])
        first = last
    return covered.reshape(height, width), points.reshape(height, width, 3)


def nearest_inside(inside: np.ndarray, padding: int, wrap: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """For each texel within `padding` texels (Euclidean) of an inside texel: the flat index of
    the nearest inside texel (distances across the map's edges when `wrap`). Returns (filled
    (H, W) bool, source (H, W) int64 flat index; -1 where not filled); inside texels are their
    own source."""
    from scipy.ndimage import distance_transform_edt

    h, w = inside.shape
    own = np.arange(h * w).reshape(h, w)
    if padding == 0 or inside.all():
        return inside.copy(), np.where(inside, own, -1)
    p = padding if wrap else 0
    mask = np.pad(inside, p, mode="wrap") if p else inside
    dist, (ri, ci) = distance_transform_edt(~mask, return_indices=True)
    dist, ri, ci = (a[p:p + h, p:p + w] for a in (dist, ri, ci))
    filled = dist <= padding
    source = np.where(filled, ((ri - p) % h) * w + (ci - p) % w, -1)
    return filled, source


def tangent_frames(points, uv, triangles) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per-triangle orthonormal tangent frames (T, B, N), each (M, 3) float64: N the unit face
    normal (counter-clockwise winding), T along +u made orthogonal to N, B = s N x T along +v,
    s = -1 where the UVs are mirrored. Degenerate triangles get the world frame."""
    p = np.asarray(points, np.float64)[triangles]
    t = np.asarray(uv, np.float64)[triangles]
    e1, e2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    d1, d2 = t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]
    det = d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1]
    safe = np.where(det == 0, 1.0, det)[:, None]
    tu = (e1 * d2[:, 1:2] - e2 * d1[:, 1:2]) / safe  # dP/du
    tv = (e2 * d1[:, 0:1] - e1 * d2[:, 0:1]) / safe  # dP/dv
    n = np.cross(e1, e2)

    def unit(a, fallback):
        length = np.linalg.norm(a, axis=1, keepdims=True)
        return np.where(length > 1e-30, a / np.where(length > 1e-30, length, 1.0), fallback)

    n = unit(n, np.array([0.0, 0.0, 1.0]))
    tt = unit(tu - np.sum(tu * n, axis=1, keepdims=True) * n, np.array([1.0, 0.0, 0.0]))
    nt = np.cross(n, tt)
    sign = np.where(np.sum(nt * tv, axis=1, keepdims=True) < 0, -1.0, 1.0)
    return tt, sign * nt, n


def bake_uv(mesh: TriangleMesh, solid, size=1024, *, padding: int = 4, normal_map: bool = False,
            height_scale: float = 0.05, rest_points=None, wrap_padding: bool = True) -> UVMap:
    """Bake `solid` (TextureSolid, NoiseSolid, VolumeSolid or anything with their methods) into
    `mesh`'s UV map of `size` texels (one side, or (width, height)). Surface points come from
    `rest_points` (N, 3) when given (the rest pose of a deformed `mesh`), else from the mesh's
    own points. With `normal_map`, also the tangent-space normals of the surface displaced by
    height_scale * the solid's scalar (world units) along its normal."""
    width, height = check_map_size(size, normal_map)
    uv = require_uvs(mesh)
    if isinstance(padding, bool) or not isinstance(padding, (int, np.integer)) or not 0 <= padding <= MAX_PADDING:
        raise ParameterError(f"padding = {padding!r} must be a whole number of texels in 0..{MAX_PADDING}")
    if isinstance(height_scale, bool) or not (isinstance(height_scale, (int, float)) and math.isfinite(height_scale)):
        raise ParameterError(f"height scale = {height_scale!r} must be a finite number "
                             "(world units of height per unit of the scalar)")
    rest = mesh.points if rest_points is None else np.asarray(rest_points, np.float32)
    if rest.shape != mesh.points.shape:
        raise MeshError(f"rest positions of shape {rest.shape} do not match the mesh's {mesh.points.shape}")
    if not np.isfinite(rest).all():
        raise MeshError("rest positions must be finite")
    covered, surface = rasterize(mesh, width, height, rest)
    inside = covered >= 0
    if not inside.any():
        raise MeshError(f"no texel centre of the {width} x {height} map falls inside a triangle: the UVs are "
                        "degenerate or the map is too small for them")
    flat_inside = np.flatnonzero(inside)
    pts = surface.reshape(-1, 3)[flat_inside]
    del surface
    if hasattr(solid, "prepare"):
        solid.prepare(pts.min(axis=0), pts.max(axis=0))
    values = np.zeros(width * height, np.float32)
    colour = np.zeros((width * height, 3), np.float32)
    normal = None
    if normal_map:
        normal = np.zeros((width * height, 3), np.float32)
        normal[:, 2] = 1.0
        tt, bb, nn = tangent_frames(rest, uv, mesh.triangles)
    for start in range(0, len(pts), EVAL_BATCH):
        chunk = pts[start:start + EVAL_BATCH]
        at = flat_inside[start:start + EVAL_BATCH]
        values[at], colour[at] = solid.evaluate(chunk)
        if normal_map:
            g = np.asarray(solid.gradient(chunk), np.float64)
            t = covered.reshape(-1)[at]
            n = nn[t]
            with np.errstate(over="ignore", invalid="ignore"):  # refused below
                bent = n - height_scale * (g - np.sum(g * n, axis=1, keepdims=True) * n)
                length = np.linalg.norm(bent, axis=1, keepdims=True)
            if not np.isfinite(g).all():
                named = solid.describe()
                named = named.get("volume") or named.get("name") or "the solid"
                raise ParameterError(f"{named}: its gradient is not finite (inf or NaN) at some texels, so the "
                                     f"normal map cannot be made there")
            if not np.isfinite(length).all():  # |bent| >= 1 (n is unit, the rest across it): overflow only
                # a normal of (0, 0, 0) in the map (R = G = B = 1/2) was written, exit 0
                raise ParameterError(f"height scale = {height_scale!r}: the bent normal's length overflows at "
                                     f"some texels; lower the height scale")
            bent /= length
            normal[at] = np.stack([np.sum(bent * tt[t], 1), np.sum(bent * bb[t], 1), np.sum(bent * n, 1)], 1)
    filled, source = nearest_inside(inside, int(padding), wrap_padding)
    pad = np.flatnonzero(filled.reshape(-1) & ~inside.reshape(-1))
    src = source.reshape(-1)[pad]
    values[pad], colour[pad] = values[src], colour[src]
    if normal is not None:
        normal[pad] = normal[src]
        normal = normal.reshape(height, width, 3)
    return UVMap(values.reshape(height, width), colour.reshape(height, width, 3), inside, filled, covered,
                 int(padding), getattr(solid, "scalar_name", "density"), solid.describe(), normal)


def linear_to_srgb(linear) -> np.ndarray:
    """The sRGB transfer function (IEC 61966-2-1) of linear values, clipped to [0, 1]."""
    c = np.clip(np.asarray(linear, np.float64), 0.0, 1.0)
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * c ** (1 / 2.4) - 0.055)


def to_8bit(x) -> np.ndarray:
    return np.round(np.clip(x, 0.0, 1.0) * 255.0).astype(np.uint8)


def _png(tmp: Path, rgb8: np.ndarray, srgb: bool) -> None:
    from PIL import Image, ImageCms

    extra = {}
    if srgb:  # tag the colour map as sRGB; normal maps are data and stay untagged
        extra["icc_profile"] = ImageCms.ImageCmsProfile(ImageCms.createProfile("sRGB")).tobytes()
    Image.fromarray(rgb8, "RGB").save(tmp, format="PNG", **extra)


def _exr(tmp: Path, uvmap: UVMap, channels: dict, layout: str) -> None:
    import OpenEXR

    from voxbake.version import __version__

    w, h = uvmap.size
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "voxbake:layout": layout,
              "voxbake:mapSize": np.array([w, h], np.int32), "voxbake:padding": int(uvmap.padding),
              "voxbake:solid": json.dumps(uvmap.solid, sort_keys=True), "voxbake:version": __version__}
    OpenEXR.File(header, {k: np.ascontiguousarray(v, np.float32) for k, v in channels.items()}).write(str(tmp))


def check_outputs(paths, normal_path=None, inputs=()) -> tuple[list[Path], Path | None]:
    """Refuse, before any work, an output of another format or in a folder we cannot write, one
    given twice, or one that would overwrite one of the `inputs` (the mesh, volume, rest pose)."""
    out = [check_output_path(p, OUTPUT_SUFFIXES) for p in paths]
    if not out:
        raise OutputError("nothing to write: give a .png or .exr output")
    normal = check_output_path(normal_path, OUTPUT_SUFFIXES) if normal_path is not None else None
    check_distinct(out + ([normal] if normal else []), inputs)
    return out, normal


def write_uv_map(uvmap: UVMap, paths, normal_path=None) -> list[Path]:
    """Write the colour map (.png: 8-bit sRGB; .exr: linear float R G B, A = 1 on filled texels,
    and the scalar as its own channel named uvmap.scalar_name) and the normal map (.png 8-bit
    or .exr float, n/2 + 1/2); a scalar named R, G, B or A is written as "<name>.scalar". All
    files are written to temporaries and renamed together, only when every one is complete."""
    paths, normal_path = check_outputs(paths, normal_path)
    if normal_path is not None and uvmap.normal is None:
        raise ParameterError("a normal map output needs a map baked with normal_map=True")
    scalar = uvmap.scalar_name if uvmap.scalar_name not in ("R", "G", "B", "A") else f"{uvmap.scalar_name}.scalar"
    colour_channels = {"R": uvmap.colour[..., 0], "G": uvmap.colour[..., 1], "B": uvmap.colour[..., 2],
                       "A": uvmap.filled.astype(np.float32), scalar: uvmap.values}
    with contextlib.ExitStack() as stack:
        for path in paths:
            tmp = stack.enter_context(atomic_output(path))
            try:
                if path.suffix.lower() == ".png":
                    _png(tmp, to_8bit(linear_to_srgb(uvmap.colour)), srgb=True)
                else:
                    _exr(tmp, uvmap, colour_channels, "uv map")
            except (OSError, RuntimeError) as err:
                raise OutputError(f"{path}: writing failed ({err})") from None
        if normal_path is not None:
            tmp = stack.enter_context(atomic_output(normal_path))
            encoded = uvmap.normal * 0.5 + 0.5
            try:
                if normal_path.suffix.lower() == ".png":
                    _png(tmp, to_8bit(encoded), srgb=False)
                else:
                    _exr(tmp, uvmap, {c: encoded[..., i] for i, c in enumerate("RGB")}, "tangent-space normal map")
            except (OSError, RuntimeError) as err:
                raise OutputError(f"{normal_path}: writing failed ({err})") from None
    return paths + ([normal_path] if normal_path else [])
