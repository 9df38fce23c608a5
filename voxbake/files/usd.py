"""USD stages (Pixar's usd-core, `pxr`) that reference voxbake's VDB files and hold its meshes.

Layout of a stage (defaultPrim /World, an Xform):

    /World/<volume>        UsdVol.Volume; field:<grid> relationships to its children
        /<grid>            UsdVol.OpenVDBAsset: filePath (time-sampled over a sequence, one
                           VDB per frame, relative to the stage), fieldName = the grid's name,
                           fieldDataType (float, vector3f), fieldClass (fogVolume, levelSet,
                           unknown), vectorDataRoleHint (Color for Cd, Vector for vel, Normal
                           for N)
    /World/<mesh>          UsdGeom.Mesh: points and normals (vertex interpolation), time-sampled
                           when animated; primvars:rest (point3f, vertex: the rest position,
                           Houdini's name), primvars:displayColor (linear RGB, vertex),
                           primvars:st (texCoord2f, vertex) where the mesh has UVs

Stage metadata: upAxis (voxbake's world is Z-up), metersPerUnit (1: a world unit is a metre),
startTimeCode/endTimeCode (the first and last frame), timeCodesPerSecond and framesPerSecond
(the job's fps). Time code F is frame F, at time (F - 1) / fps seconds as in the job model.
"""

from __future__ import annotations

import dataclasses
import os
from pathlib import Path

import numpy as np

from voxbake.checks import is_integer, positive_number, real_field
from voxbake.errors import OutputError, ParameterError, raise_if_signalled
from voxbake.files.atomic import atomic_output, check_output_path

USD_SUFFIXES = (".usda", ".usdc", ".usd")

# OpenVDB grid class (files.vdb names) -> UsdVol fieldClass token
FIELD_CLASSES = {"fog": "fogVolume", "level_set": "levelSet", "unknown": "unknown"}
# vectorDataRoleHint of the vector grids voxbake writes (others: "None")
VECTOR_ROLES = {"Cd": "Color", "vel": "Vector", "gradient": "Vector", "displacement": "Vector", "N": "Normal"}


@dataclasses.dataclass
class Field:
    """One grid of a volume: its name in the VDB files, components (1 or 3) and grid class."""

    name: str
    components: int = 1
    grid_class: str = "fog"

    def __post_init__(self):
        _check_name("a field", self.name)
        if self.components not in (1, 3) or not is_integer(self.components):
            raise ParameterError(f"field {self.name!r}: components = {self.components!r} must be 1 or 3")
        if self.grid_class not in FIELD_CLASSES:
            raise ParameterError(f"field {self.name!r}: grid_class = {self.grid_class!r} must be one of "
                                 f"{', '.join(FIELD_CLASSES)}")


@dataclasses.dataclass
class Volume:
    """A UsdVol.Volume named `name`: `fields` read from `files`, a VDB path per time code (a
    dict) or one path for a still."""

    name: str
    fields: list[Field]
    files: dict[int, Path] | Path

    def __post_init__(self):
        _check_name("a volume", self.name)
        if not isinstance(self.fields, (list, tuple)) or not self.fields or \
                not all(isinstance(f, Field) for f in self.fields):
            raise ParameterError(f"volume {self.name!r}: fields must be a list of one or more Field")
        _check_unique(f"volume {self.name!r}'s fields", [f.name for f in self.fields])
        files = self.files.items() if isinstance(self.files, dict) else [(None, self.files)]
        for code, f in files:
            if code is not None and not is_integer(code):
                raise ParameterError(f"volume {self.name!r}: time code {code!r} must be an integer")
            if not isinstance(f, (str, os.PathLike)) or not str(f):
                raise ParameterError(f"volume {self.name!r}: a VDB file path, got {f!r}")


@dataclasses.dataclass
class Mesh:
    """A UsdGeom.Mesh of triangles (M, 3) over `points`: one (N, 3) array, or a dict time code
    -> (N, 3) for an animation (normals computed per sample); `rest` (N, 3), `colour` (N, 3)
    linear RGB and `uv` (N, 2) optional, constant over time."""

    name: str
    triangles: np.ndarray
    points: dict[int, np.ndarray] | np.ndarray
    rest: np.ndarray | None = None
    colour: np.ndarray | None = None
    uv: np.ndarray | None = None

    def __post_init__(self):
        # checked here: VTK's normals (vertex_normals) and pxr read a triangle index past the
        # points, or frames of different point counts, from memory they do not own
        _check_name("a mesh", self.name)
        what = f"mesh {self.name!r}"
        tris = real_field(f"{what}: triangles", self.triangles, None, kinds="iu")
        if tris.ndim != 2 or tris.shape[1] != 3 or not len(tris):
            raise ParameterError(f"{what}: triangles must be an (M, 3) array of point indices, M >= 1, "
                                 f"got shape {tris.shape}")
        samples = self.points if isinstance(self.points, dict) else {None: self.points}
        if not samples:
            raise ParameterError(f"{what}: points must be an (N, 3) array or a dict time code -> (N, 3)")
        counts = set()
        for code, pts in samples.items():
            if code is not None and not is_integer(code):
                raise ParameterError(f"{what}: time code {code!r} must be an integer")
            counts.add(len(_finite_rows(f"{what}: points", pts, 3)))
        if len(counts) > 1:
            raise ParameterError(f"{what}: every frame needs the same points, got {sorted(counts)} points")
        n = counts.pop()
        if tris.min() < 0 or tris.max() >= n:
            raise ParameterError(f"{what}: triangle indices must lie in 0..{n - 1}, "
                                 f"found {int(tris.min())}..{int(tris.max())}")
        for name, values, width in (("rest", self.rest, 3), ("colour", self.colour, 3), ("uv", self.uv, 2)):
            if values is not None and len(_finite_rows(f"{what}: {name}", values, width)) != n:
                raise ParameterError(f"{what}: {name} needs one row per point ({n})")


def _check_name(what: str, name) -> None:
    if not isinstance(name, str) or not name:
        raise ParameterError(f"{what} needs a name (a non-empty string), got {name!r}")


def _check_unique(what: str, names) -> None:
    """Prim names as USD makes them (Tf.MakeValidIdentifier: 'a-b' and 'a_b' are one name)."""
    seen = {}
    for name in names:
        prim = _prim_name(name)
        if prim in seen:
            raise ParameterError(f"{what}: {seen[prim]!r} and {name!r} would be the same prim {prim!r}")
        seen[prim] = name


def _finite_rows(what: str, values, width: int) -> np.ndarray:
    """`values` as the float32 rows the stage stores, finite as float32 (past its range is inf)."""
    a = real_field(what, values, None)
    if a.ndim != 2 or a.shape[1] != width:
        raise ParameterError(f"{what} must be an (N, {width}) array, got shape {a.shape}")
    with np.errstate(over="ignore", invalid="ignore"):
        if not np.isfinite(a.astype(np.float32, copy=False)).all():
            raise ParameterError(f"{what} must be finite numbers (as float32)")
    return a

def _pxr():
    try:
        from pxr import Sdf, Usd, UsdGeom, UsdVol, Vt
    except ImportError:  # usd-core is a dependency; say so plainly if it is missing
        raise OutputError("writing USD needs the usd-core package (pxr)") from None
    return Sdf, Usd, UsdGeom, UsdVol, Vt


def load_pxr() -> None:
    """Import pxr's modules now (a job with a USD output, before its first frame), with their
    output silenced: pxr's module set-up catches an exception raised in it, so a SIGTERM that
    landed there printed pxr's warning and traceback and was lost; voxbake.errors keeps it, and
    it is raised again as this returns."""
    from voxbake.files.verify import quiet_native_output

    with quiet_native_output():
        _pxr()
        from pxr import Gf, Tf  # noqa: F401 (what the stage's writer uses besides)
    raise_if_signalled()


def _prim_name(name: str) -> str:
    _pxr()  # usd-core missing: said plainly, not as an ImportError of Tf
    from pxr import Tf

    return Tf.MakeValidIdentifier(name)


def _asset(path: Path, stage_dir: Path) -> str:
    """`path` relative to the stage's folder, as USD writes relative asset paths ("./...")."""
    rel = os.path.relpath(Path(path).resolve(), stage_dir.resolve())
    return rel if rel.startswith("..") else "./" + rel


def vertex_normals(points: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """Unit point normals (N, 3) of a triangle mesh, area-weighted (VTK's polyDataNormals
    through pyvista, points kept in order and orientation as given)."""
    from voxbake.files.pictures import pyvista_offscreen

    pv = pyvista_offscreen()
    faces = np.hstack([np.full((len(triangles), 1), 3), triangles]).ravel()
    poly = pv.PolyData(np.asarray(points, dtype=np.float64), faces)
    out = poly.compute_normals(cell_normals=False, point_normals=True, split_vertices=False,
                               consistent_normals=False, auto_orient_normals=False)
    return np.asarray(out.point_data["Normals"], dtype=np.float32)


def _vec3(Vt, a) -> object:
    return Vt.Vec3fArray.FromNumpy(np.ascontiguousarray(a, dtype=np.float32))


def _extent(points: np.ndarray):
    from pxr import Gf, Vt

    lo, hi = points.min(axis=0), points.max(axis=0)
    return Vt.Vec3fArray([Gf.Vec3f(*map(float, lo)), Gf.Vec3f(*map(float, hi))])


def _define_volume(stage, root: str, volume: Volume, stage_dir: Path, Sdf, UsdVol) -> None:
    vol = UsdVol.Volume.Define(stage, f"{root}/{_prim_name(volume.name)}")
    for f in volume.fields:
        asset = UsdVol.OpenVDBAsset.Define(stage, vol.GetPath().AppendChild(_prim_name(f.name)))
        attr = asset.CreateFilePathAttr()
        if isinstance(volume.files, dict):
            for code, path in sorted(volume.files.items()):
                attr.Set(Sdf.AssetPath(_asset(path, stage_dir)), float(code))
        else:
            attr.Set(Sdf.AssetPath(_asset(volume.files, stage_dir)))
        asset.CreateFieldNameAttr(f.name)
        asset.CreateFieldDataTypeAttr("float" if f.components == 1 else "vector3f")
        asset.CreateFieldClassAttr(FIELD_CLASSES[f.grid_class])
        if f.components == 3:
            asset.CreateVectorDataRoleHintAttr(VECTOR_ROLES.get(f.name, "None"))
        vol.CreateFieldRelationship(f.name, asset.GetPath())


def _define_mesh(stage, root: str, mesh: Mesh, Sdf, UsdGeom, Vt) -> None:
    m = UsdGeom.Mesh.Define(stage, f"{root}/{_prim_name(mesh.name)}")
    tris = np.asarray(mesh.triangles, dtype=np.int32)
    m.CreateFaceVertexCountsAttr(Vt.IntArray.FromNumpy(np.full(len(tris), 3, np.int32)))
    m.CreateFaceVertexIndicesAttr(Vt.IntArray.FromNumpy(tris.reshape(-1)))
    m.CreateSubdivisionSchemeAttr(UsdGeom.Tokens.none)  # a polygon mesh, not a subdivision cage
    m.SetNormalsInterpolation(UsdGeom.Tokens.vertex)
    samples = mesh.points if isinstance(mesh.points, dict) else {None: mesh.points}
    points_attr, normals_attr, extent_attr = m.CreatePointsAttr(), m.CreateNormalsAttr(), m.CreateExtentAttr()
    for code, pts in sorted(samples.items(), key=lambda kv: -1 if kv[0] is None else kv[0]):
        pts = np.asarray(pts, dtype=np.float32)
        t = () if code is None else (float(code),)
        points_attr.Set(_vec3(Vt, pts), *t)
        normals_attr.Set(_vec3(Vt, vertex_normals(pts, tris)), *t)
        extent_attr.Set(_extent(pts), *t)
    pv = UsdGeom.PrimvarsAPI(m)
    if mesh.rest is not None:
        rest = pv.CreatePrimvar("rest", Sdf.ValueTypeNames.Point3fArray, UsdGeom.Tokens.vertex)
        rest.Set(_vec3(Vt, mesh.rest))
    if mesh.colour is not None:
        m.CreateDisplayColorPrimvar(UsdGeom.Tokens.vertex).Set(_vec3(Vt, mesh.colour))
    if mesh.uv is not None:
        st = pv.CreatePrimvar("st", Sdf.ValueTypeNames.TexCoord2fArray, UsdGeom.Tokens.vertex)
        st.Set(Vt.Vec2fArray.FromNumpy(np.ascontiguousarray(mesh.uv, dtype=np.float32)))


def _codes(volumes, meshes) -> list[int]:
    codes = set()
    for v in volumes:
        if isinstance(v.files, dict):
            codes.update(v.files)
    for m in meshes:
        if isinstance(m.points, dict):
            codes.update(m.points)
    return sorted(codes)


def write_stage(path, *, volumes=(), meshes=(), fps: float = 24.0, up_axis: str = "Z",
                meters_per_unit: float = 1.0) -> Path:
    """Write a stage holding `volumes` (Volume) and `meshes` (Mesh) under /World, atomically
    (.usda text, .usdc or .usd crate). The VDB files a volume names must exist already: they
    are referenced by paths relative to the stage. Returns the path."""
    path = check_output_path(path, USD_SUFFIXES)
    volumes, meshes = list(volumes), list(meshes)
    if not volumes and not meshes:
        raise ParameterError("nothing to write: a stage needs a volume or a mesh")
    if not all(isinstance(v, Volume) for v in volumes) or not all(isinstance(m, Mesh) for m in meshes):
        raise ParameterError("volumes must be Volume and meshes Mesh (voxbake.files.usd)")
    _check_unique("the stage's volumes and meshes", [v.name for v in volumes] + [m.name for m in meshes])
    if up_axis not in ("Y", "Z"):
        raise ParameterError(f"up_axis = {up_axis!r}: USD stages are Y or Z up")
    fps = positive_number("fps", fps)
    meters_per_unit = positive_number("meters_per_unit", meters_per_unit)
    for v in volumes:
        files = v.files.values() if isinstance(v.files, dict) else [v.files]
        missing = [str(f) for f in files if not Path(f).is_file()]
        if missing:
            raise OutputError(f"{path}: the stage would reference missing VDB files: {', '.join(missing[:3])}")
    Sdf, Usd, UsdGeom, UsdVol, Vt = _pxr()
    codes = _codes(volumes, meshes)
    with atomic_output(path) as tmp:
        # the stage is built in memory and exported under the temporary name (same folder,
        # same suffix), so its relative asset paths hold for the final name
        stage = Usd.Stage.CreateInMemory(str(path.name))
        root = UsdGeom.Xform.Define(stage, "/World")
        stage.SetDefaultPrim(root.GetPrim())
        UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.z if up_axis == "Z" else UsdGeom.Tokens.y)
        UsdGeom.SetStageMetersPerUnit(stage, float(meters_per_unit))
        stage.SetStartTimeCode(float(codes[0]) if codes else 1.0)
        stage.SetEndTimeCode(float(codes[-1]) if codes else 1.0)
        stage.SetTimeCodesPerSecond(float(fps))
        stage.SetFramesPerSecond(float(fps))
        stage_dir = path.parent if path.parent.exists() else Path(tmp).parent
        for v in volumes:
            _define_volume(stage, "/World", v, stage_dir, Sdf, UsdVol)
        for m in meshes:
            _define_mesh(stage, "/World", m, Sdf, UsdGeom, Vt)
        if not stage.GetRootLayer().Export(str(tmp), args={"format": "usda" if path.suffix.lower() == ".usda"
                                                                  else "usdc"}):
            raise OutputError(f"{path}: writing the USD stage failed")
    return path
