"""Triangle meshes: reading them (with texture coordinates where the file has them), the
built-in meshes (with UVs), and their signed distance as an OpenVDB level set.

Texture coordinates are per point (u, v), v up as in OBJ, Blender and USD; where a file gives
them per face corner (OBJ `vt`, USD face-varying `primvars:st`), points are split so that
every corner of a point has the same (u, v).
"""

from __future__ import annotations

import contextlib
import dataclasses
import logging
import math
from pathlib import Path

import numpy as np

from voxbake.checks import check_text_path, is_integer, is_number, real_field
from voxbake.errors import VoxbakeError, not_a_file
from voxbake.openvdb_binding import vdb

USD_SUFFIXES = (".usd", ".usda", ".usdc", ".usdz")
MESH_SUFFIXES = (".obj", ".ply", ".stl", ".vtk", ".vtp", ".vtu") + USD_SUFFIXES


class MeshError(VoxbakeError):
    """A mesh that cannot be read or used."""


@dataclasses.dataclass(frozen=True)
class TriangleMesh:
    """World-space points (N, 3) float32 and triangles (M, 3) int32 indexing them; optional
    texture coordinates `uv` (N, 2) float32, one (u, v) per point, v up."""

    points: np.ndarray
    triangles: np.ndarray
    uv: np.ndarray | None = None
    uv_note: str | None = None  # why a mesh read from a file has no uv though the file has some

    def __post_init__(self):
        # frozen: the validated float32 and int32 copies replace what was given (lists too)
        object.__setattr__(self, "points", _real_array(self.points, "mesh points", np.float32))
        object.__setattr__(self, "triangles", _index_array(self.triangles))
        if self.points.ndim != 2 or self.points.shape[1] != 3 or len(self.points) < 3:
            raise MeshError(f"a mesh needs at least 3 points of (x, y, z), got shape {self.points.shape}")
        if self.triangles.ndim != 2 or self.triangles.shape[1] != 3 or len(self.triangles) == 0:
            raise MeshError(f"a mesh needs triangles of 3 point indices, got shape {self.triangles.shape}")
        if self.triangles.min() < 0 or self.triangles.max() >= len(self.points):
            raise MeshError("triangle indices point outside the point list")
        if not np.isfinite(self.points).all():
            raise MeshError("mesh points must be finite (as float32)")
        if self.uv is not None:
            uv = _real_array(self.uv, "texture coordinates", np.float32)
            if uv.shape != (len(self.points), 2):
                raise MeshError(f"texture coordinates must be one (u, v) per point, shape ({len(self.points)}, 2); "
                                f"got {np.shape(self.uv)}")
            if not np.isfinite(uv).all():
                raise MeshError("texture coordinates must be finite (as float32)")
            object.__setattr__(self, "uv", uv)  # frozen: the validated float32 copy

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        return self.points.min(axis=0), self.points.max(axis=0)

    def _edge_counts(self) -> np.ndarray:
        """How many triangles share each edge. Points at the same position count as one (files
        often split vertices at texture seams), so a closed surface stored with seams is closed."""
        _, weld = np.unique(self.points, axis=0, return_inverse=True)
        tri = weld.reshape(-1)[self.triangles]
        edges = np.sort(np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]]), axis=1)
        edges = edges[edges[:, 0] != edges[:, 1]]  # degenerate triangles add no edge
        return np.unique(edges, axis=0, return_counts=True)[1]

    @property
    def is_closed(self) -> bool:
        """Watertight: every edge is shared by exactly two triangles."""
        counts = self._edge_counts()
        return bool(len(counts) and (counts == 2).all())

    def open_edges(self) -> int:
        """Edges not shared by exactly two triangles (0 for a closed mesh)."""
        return int((self._edge_counts() != 2).sum())


def _real_array(values, what: str, dtype) -> np.ndarray:
    """`values` (an array or nested lists of real numbers) as a contiguous array of `dtype`;
    bools, complex numbers, strings, objects and ragged lists refused as MeshError."""
    array = real_field(what, values, None, kinds="iuf", error=MeshError)
    with np.errstate(over="ignore"):  # past float32 becomes inf, refused as not finite
        # contiguous: the OpenVDB binding reads a strided view's memory as if it were not
        # (a level set from points[:, :3] of an (N, 4) array came out wrong)
        return np.ascontiguousarray(array, dtype=dtype)


def _index_array(values) -> np.ndarray:
    """Triangle corners as int32: integers only (a float index would be truncated)."""
    try:
        array = np.asarray(values)
    except ValueError as exc:
        raise MeshError(f"triangles must be an array of point indices: {exc}") from None
    if array.dtype.kind not in "iu":
        raise MeshError(f"triangles must be integer point indices, got an array of {array.dtype}")
    if array.size and (array.min() < 0 or array.max() > np.iinfo(np.int32).max):
        raise MeshError("triangle indices point outside the point list")
    return np.ascontiguousarray(array, dtype=np.int32)


def from_pyvista(surface) -> TriangleMesh:
    """Triangulated surface of a pyvista dataset, with its active texture coordinates if any."""
    tri = surface.extract_surface(algorithm="dataset_surface").triangulate()
    faces = np.asarray(tri.faces).reshape(-1, 4)
    uv = tri.active_texture_coordinates
    return TriangleMesh(np.asarray(tri.points, dtype=np.float32), faces[:, 1:].astype(np.int32),
                        None if uv is None else np.asarray(uv, dtype=np.float32)[:, :2])


def weld_corners(points, corner_points, corner_uv) -> TriangleMesh:
    """A mesh from per-corner data: `corner_points` (M, 3) indices into `points` and
    `corner_uv` (M, 3, 2); each (point, uv) pair becomes one point, in order of first use."""
    corner_points = np.asarray(corner_points, dtype=np.int64).reshape(-1)
    uv = np.asarray(corner_uv, dtype=np.float32).reshape(-1, 2)
    keys = np.column_stack([corner_points.astype(np.float64), uv.astype(np.float64)])
    _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first)  # np.unique sorts; number the points by first use instead
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    kept = first[order]
    return TriangleMesh(np.asarray(points, dtype=np.float32)[corner_points[kept]],
                        rank[inverse.reshape(-1)].reshape(-1, 3).astype(np.int32), uv[kept])


@contextlib.contextmanager
def _quiet_vtk():
    """VTK's complaints collected (pyvista's VtkErrorCatcher), not printed: its logger, output
    window and Python warnings are silenced while a file is read."""
    import warnings

    import pyvista
    from vtkmodules.vtkCommonCore import vtkLogger

    verbosity = vtkLogger.GetCurrentVerbosityCutoff()
    vtkLogger.SetStderrVerbosity(vtkLogger.VERBOSITY_OFF)
    disabled = logging.root.manager.disable
    logging.disable(logging.CRITICAL)  # pyvista's readers log VTK's errors on the root logger
    try:
        with warnings.catch_warnings(), pyvista.VtkErrorCatcher(send_to_logging=False) as catcher:
            warnings.simplefilter("ignore")
            yield catcher
    finally:
        logging.disable(disabled)
        vtkLogger.SetStderrVerbosity(verbosity)


def _check_connectivity(path: Path, surface) -> None:
    """Every cell's point ids within the points, before any VTK filter walks them."""
    from vtkmodules.util.numpy_support import vtk_to_numpy

    getters = ("GetVerts", "GetLines", "GetPolys", "GetStrips") if hasattr(surface, "GetPolys") else ("GetCells",)
    for getter in getters:
        cells = getattr(surface, getter)()
        if cells is None or cells.GetNumberOfCells() == 0:
            continue
        ids = vtk_to_numpy(cells.GetConnectivityArray())
        if ids.size and (ids.min() < 0 or ids.max() >= surface.n_points):
            raise MeshError(f"{path}: damaged: cells refer to points outside 0..{surface.n_points - 1}")


def read_mesh(path) -> TriangleMesh:
    """Read OBJ, PLY, STL or VTK (.vtk, .vtp, .vtu) and triangulate it. The file's structure is
    checked first (voxbake.domain.meshfile), so a truncated or damaged file is a MeshError
    naming the problem, never a crash of VTK's reader."""
    from voxbake.domain.meshfile import MeshFileError, check_mesh_file, declared_vtk_counts

    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in MESH_SUFFIXES:
        raise MeshError(f"{path}: unknown mesh format {path.suffix or '(none)'!r}; use one of "
                        + ", ".join(MESH_SUFFIXES))
    if not path.is_file():
        raise MeshError(f"{path}: {not_a_file(path, 'mesh file')}")
    check_text_path(str(path), MeshError)  # VTK and USD open UTF-8 names only
    if path.suffix.lower() in USD_SUFFIXES:
        return read_usd(path)
    try:
        counts = check_mesh_file(path)
    except MeshFileError as err:
        raise MeshError(f"{path}: cannot read mesh ({err})") from None
    except OSError as err:
        raise MeshError(f"{path}: cannot read mesh ({err.strerror})") from None
    import pyvista

    try:
        with _quiet_vtk() as catcher:
            surface = pyvista.read(str(path))
    except Exception as err:  # pyvista/VTK raise many types for a damaged file
        raise MeshError(f"{path}: cannot read mesh ({str(err).splitlines()[0] if str(err) else type(err).__name__})") from None
    complaints = [str(e).strip().splitlines()[-1] for e in catcher.error_events] + \
                 [str(e).strip().splitlines()[-1] for e in catcher.warning_events if "rror" in str(e)]
    if complaints:  # e.g. "Error reading binary data!" from a cut legacy file, which still "reads"
        raise MeshError(f"{path}: cannot read mesh (VTK: {complaints[0][:120]})")
    if surface is None or surface.n_points == 0 or surface.n_cells == 0:
        raise MeshError(f"{path}: the file holds no surface")
    if suffix in (".vtk", ".vtp", ".vtu"):
        points, cells = declared_vtk_counts(path.read_bytes(), suffix)
        if cells is None or (points is not None and points != surface.n_points) or cells != surface.n_cells:
            raise MeshError(f"{path}: cannot read mesh (truncated or damaged: the file declares "
                            f"{points} points and {cells} cells, VTK read {surface.n_points} and {surface.n_cells})")
        _check_connectivity(path, surface)
    try:
        mesh = from_pyvista(surface)
    except MeshError as err:
        raise MeshError(f"{path}: {err}") from None
    if counts is not None and counts.no_uv_line is not None:  # VTK gives those faces UV (-1, -1)
        missing = counts.faces - counts.uv_faces
        mesh = TriangleMesh(mesh.points, mesh.triangles, uv_note=(
            f"{missing:,} of its {counts.faces:,} faces {'has' if missing == 1 else 'have'} no texture "
            f"coordinates (line {counts.no_uv_line} first): give every face its vt references"))
    return mesh


def level_set(mesh: TriangleMesh, transform, half_width_voxels: float):
    """Narrow-band signed distance of `mesh` (world units, negative inside) on `transform`'s
    index space, by OpenVDB's mesh-to-volume; interior tiles are flood-filled negative."""
    if not half_width_voxels >= 1 or not math.isfinite(half_width_voxels):
        raise MeshError(f"half width = {half_width_voxels} voxels must be >= 1")
    return vdb.FloatGrid.createLevelSetFromPolygons(
        mesh.points, triangles=mesh.triangles, transform=transform, halfWidth=float(half_width_voxels))


def read_usd(path) -> TriangleMesh:
    """Every UsdGeom.Mesh of a USD stage, in world space (each prim's local-to-world transform at
    the default time), polygons fanned into triangles, with `primvars:st` (vertex, varying or
    face-varying, indexed or not) as texture coordinates when every mesh has it."""
    try:
        from pxr import Usd, UsdGeom
    except ImportError:
        raise MeshError(f"{path}: reading USD needs the usd-core package (pxr)") from None
    try:
        if Path(path).stat().st_size == 0:
            raise MeshError(f"{path}: cannot read mesh (the file is empty)")
        stage = Usd.Stage.Open(str(path))
    except OSError as err:
        raise MeshError(f"{path}: cannot read mesh ({err.strerror})") from None
    except MeshError:
        raise
    except Exception as err:  # pxr.Tf.ErrorException for a damaged or cut file: its last line says why
        lines = [line.strip() for line in str(err).splitlines() if line.strip()]
        raise MeshError(f"{path}: cannot read mesh (damaged or not USD: {lines[-1][:160] if lines else type(err).__name__})") from None
    if stage is None:
        raise MeshError(f"{path}: cannot open the USD stage")
    xforms = UsdGeom.XformCache(Usd.TimeCode.Default())
    all_points, corners, corner_uv, offset, with_st = [], [], [], 0, []
    for prim in stage.Traverse():
        if not prim.IsA(UsdGeom.Mesh):
            continue
        mesh = UsdGeom.Mesh(prim)
        pts = np.asarray(mesh.GetPointsAttr().Get() or [], dtype=np.float64).reshape(-1, 3)
        counts = np.asarray(mesh.GetFaceVertexCountsAttr().Get() or [], dtype=np.int64)
        indices = np.asarray(mesh.GetFaceVertexIndicesAttr().Get() or [], dtype=np.int64)
        if len(pts) == 0 or len(counts) == 0:
            continue
        if counts.min() < 3 or counts.sum() != len(indices) or indices.min() < 0 or indices.max() >= len(pts):
            raise MeshError(f"{path}: {prim.GetPath()}: face vertex counts and indices do not agree")
        matrix = np.asarray(xforms.GetLocalToWorldTransform(prim), dtype=np.float64)  # row vectors
        if not (np.isfinite(pts).all() and np.isfinite(matrix).all()):
            raise MeshError(f"{path}: {prim.GetPath()}: points or transform that are not finite numbers")
        with np.errstate(over="ignore", invalid="ignore"):  # refused below, in one line
            pts = pts @ matrix[:3, :3] + matrix[3, :3]
        if not np.isfinite(pts).all():
            raise MeshError(f"{path}: {prim.GetPath()}: points past float range once transformed to world space")
        # fan (0, k, k+1) over each polygon's corners: `fan` holds corner numbers (face-varying order)
        starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
        fan_face = np.repeat(np.arange(len(counts)), counts - 2)
        k = np.arange(len(fan_face)) - np.repeat(np.cumsum(counts - 2) - (counts - 2), counts - 2)
        first = starts[fan_face]
        fan = np.stack([first, first + k + 1, first + k + 2], 1)
        if mesh.GetOrientationAttr().Get() == UsdGeom.Tokens.leftHanded:
            fan = fan[:, ::-1]  # our triangles wind counter-clockwise seen from outside
        st = UsdGeom.PrimvarsAPI(prim).GetPrimvar("st")
        has_st = bool(st) and st.HasValue()
        with_st.append(has_st)
        if has_st:
            values = np.asarray(st.ComputeFlattened(), dtype=np.float64).reshape(-1, 2)
            interp = st.GetInterpolation()
            if interp == UsdGeom.Tokens.faceVarying and len(values) == len(indices):
                corner_uv.append(values[fan])
            elif interp in (UsdGeom.Tokens.vertex, UsdGeom.Tokens.varying) and len(values) == len(pts):
                corner_uv.append(values[indices[fan]])
            else:
                raise MeshError(f"{path}: {prim.GetPath()}: primvars:st of interpolation {interp} with "
                                f"{len(values)} values cannot give each corner a (u, v)")
        corners.append(indices[fan] + offset)
        all_points.append(pts)
        offset += len(pts)
    if not all_points:
        raise MeshError(f"{path}: the stage holds no UsdGeom.Mesh with faces")
    points = np.concatenate(all_points).astype(np.float32)
    corners = np.concatenate(corners)
    if all(with_st):
        return weld_corners(points, corners, np.concatenate(corner_uv))
    return TriangleMesh(points, corners.astype(np.int32))


def _quads(nu: int, nv: int, first: int = 0) -> np.ndarray:
    """Triangles of a (nu + 1) x (nv + 1) grid of points numbered i * (nv + 1) + j, two per
    cell, counter-clockwise in (i, j)."""
    i, j = np.meshgrid(np.arange(nu), np.arange(nv), indexing="ij")
    a = (i * (nv + 1) + j).ravel() + first
    b, c, d = a + nv + 1, a + nv + 2, a + 1
    return np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)]).astype(np.int32)


def _join(parts) -> TriangleMesh:
    offsets = np.cumsum([0] + [len(p) for p, _, _ in parts[:-1]])
    return TriangleMesh(np.concatenate([p for p, _, _ in parts]).astype(np.float32),
                        np.concatenate([t + o for (_, t, _), o in zip(parts, offsets)]).astype(np.int32),
                        np.concatenate([uv for _, _, uv in parts]).astype(np.float32))


def torus(ring_radius: float = 1.0, tube_radius: float = 0.35, resolution: int = 96) -> TriangleMesh:
    """A torus around the z axis (the "donut"): `resolution` segments around the ring and half
    as many around the tube. UVs: u = angle around z / 2 pi, v = angle around the tube / 2 pi
    (v = 0 on the outer equator, then up over the top); the seam points are doubled (u = 0 and
    1, v = 0 and 1), so no triangle straddles the seam."""
    if not all(is_number(r) and r > 0 for r in (ring_radius, tube_radius)):
        raise MeshError(f"ring_radius = {ring_radius!r} and tube_radius = {tube_radius!r} must be positive numbers")
    nu, nv = int(resolution), max(3, int(resolution) // 2)
    if nu < 3 or nu > 4096:
        raise MeshError(f"resolution = {resolution} must be in 3..4096")
    u, v = np.meshgrid(np.linspace(0, 1, nu + 1), np.linspace(0, 1, nv + 1), indexing="ij")
    # the doubled seam points (u = 1, v = 1) get the very positions of u = 0, v = 0: bit for bit,
    # so that welding by position closes the surface
    theta, phi = 2 * np.pi * np.mod(u, 1.0), 2 * np.pi * np.mod(v, 1.0)
    ring = ring_radius + tube_radius * np.cos(phi)
    points = np.stack([ring * np.cos(theta), ring * np.sin(theta), tube_radius * np.sin(phi)], -1)
    return TriangleMesh(points.reshape(-1, 3).astype(np.float32), _quads(nu, nv),
                        np.stack([u, v], -1).reshape(-1, 2))


def cylinder(radius: float = 0.4, height: float = 2.0, resolution: int = 48) -> TriangleMesh:
    """A closed cylinder along z, centred on the origin, with rings along its height (so that
    deformers have vertices to move). UVs: the side fills v in [0.35, 1] (u = angle / 2 pi,
    v rising with z, seam points doubled); the bottom and top caps are planar discs centred at
    (0.25, 0.175) and (0.75, 0.175), radius 0.16, each seen from outside."""
    n = int(resolution)
    if n < 3:
        raise MeshError(f"resolution = {resolution} must be at least 3")
    u, t = np.meshgrid(np.linspace(0, 1, n + 1), np.linspace(0, 1, n + 1), indexing="ij")
    around = 2 * np.pi * (np.arange(n + 1) % n) / n  # the same angles as the caps' rims, seam doubled
    around = np.broadcast_to(around[:, None], u.shape)
    side = np.stack([radius * np.cos(around), radius * np.sin(around), height * (t - 0.5)], -1)
    parts = [(side.reshape(-1, 3), _quads(n, n), np.stack([u, 0.35 + 0.65 * t], -1).reshape(-1, 2))]
    rings = max(2, n // 8)
    angle = 2 * np.pi * np.arange(n) / n
    r = radius * np.arange(1, rings + 1) / rings
    for z, centre in ((-height / 2, 0.25), (height / 2, 0.75)):
        rim = np.stack([np.outer(r, np.cos(angle)), np.outer(r, np.sin(angle))], -1).reshape(-1, 2)
        xy = np.concatenate([[[0.0, 0.0]], rim])
        up = z > 0
        uv = np.column_stack([centre + 0.16 * xy[:, 0] / radius,
                              0.175 + (1 if up else -1) * 0.16 * xy[:, 1] / radius])  # bottom seen from below
        k = np.arange(n)
        tris = [np.stack([np.zeros(n, int), 1 + k, 1 + (k + 1) % n], 1)]  # the centre fan
        for ring in range(rings - 1):
            a, b = 1 + ring * n + k, 1 + ring * n + (k + 1) % n
            tris += [np.stack([a, a + n, b + n], 1), np.stack([a, b + n, b], 1)]
        tris = np.concatenate(tris)
        parts.append((np.column_stack([xy, np.full(len(xy), z)]), tris if up else tris[:, ::-1], uv))
    return _join(parts)


def sphere(radius: float = 1.0, subdivisions: int = 4) -> TriangleMesh:
    """A subdivided icosahedron (evenly spread vertices), with equirectangular UVs:
    u = longitude / 2 pi + 1/2, v = latitude / pi + 1/2 (v = 1 at the north pole, +z). Corners
    of triangles across the seam at u = 0 get u + 1 (the map wraps there), corners at a pole
    take the mean u of their triangle's other corners; points are split where their corners'
    UVs differ."""
    import pyvista

    # 4^subdivisions * 20 triangles: past 8 (1.3 M) VTK ran out of memory and aborted the process
    if not is_integer(subdivisions) or not 0 <= subdivisions <= 8:
        raise MeshError(f"subdivisions = {subdivisions!r} must be an integer in 0..8")
    if not (is_number(radius) and radius > 0):
        raise MeshError(f"radius = {radius!r} must be a positive number")
    ico = from_pyvista(pyvista.Icosphere(radius=radius, nsub=subdivisions))
    p = ico.points.astype(np.float64)[ico.triangles]  # (M, 3 corners, 3)
    u = np.arctan2(p[..., 1], p[..., 0]) / (2 * np.pi) + 0.5
    v = np.arcsin(np.clip(p[..., 2] / np.linalg.norm(p, axis=-1), -1, 1)) / np.pi + 0.5
    pole = np.hypot(p[..., 0], p[..., 1]) < 1e-6 * radius
    u = np.where(pole, np.nan, u)
    seam = (np.nanmax(u, axis=1) - np.nanmin(u, axis=1)) > 0.5
    u = np.where(seam[:, None] & (u < 0.5), u + 1.0, u)
    u = np.where(pole, np.nanmean(u, axis=1, keepdims=True), u)
    return weld_corners(ico.points, ico.triangles, np.stack([u, v], -1))


BUILT_IN_MESHES = {"torus": lambda: torus(1.0, 0.35, 96), "cylinder": cylinder, "sphere": sphere}
UV_NOTE = ("the built-in meshes " + ", ".join(BUILT_IN_MESHES) + " have UVs, and so do the meshes "
           "'voxbake terrain' writes")


def load_mesh(name_or_path) -> TriangleMesh:
    """A built-in mesh by name (torus, cylinder, sphere) or a mesh file (OBJ, PLY, STL, VTK, USD)."""
    if str(name_or_path) in BUILT_IN_MESHES:
        return BUILT_IN_MESHES[str(name_or_path)]()
    return read_mesh(name_or_path)
