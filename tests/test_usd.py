"""USD stages read back with pxr: prim types, fields, time samples that point at files that
exist, the rest-pose mesh (points, normals, primvars:rest), stage metadata, validation (pxr's
UsdValidation validators, the successor of UsdUtils.ComplianceChecker in usd-core 26), and the
refusals that come before any work."""

from pathlib import Path

import numpy as np
import pytest
from pxr import Sdf, Usd, UsdGeom, UsdValidation, UsdVol

from voxbake import TextureSpec
from voxbake.cli.main import main
from voxbake.domain.mesh import torus
from voxbake.files.usd import Mesh, write_stage
from voxbake.job.model import make_job
from voxbake.job.run import run
from voxbake.openvdb_binding import vdb
from voxbake.scene.deform import deform
from voxbake.scene.restpose import animate


def validation_errors(stage) -> list[str]:
    ctx = UsdValidation.ValidationContext(UsdValidation.ValidationRegistry().GetOrLoadAllValidators())
    return [f"{e.GetName()}: {e.GetMessage()}" for e in ctx.Validate(stage)]


def resolved(stage_path: Path, asset: Sdf.AssetPath) -> Path:
    return (stage_path.parent / asset.path).resolve()


@pytest.fixture(scope="module")
def fire(tmp_path_factory):
    folder = tmp_path_factory.mktemp("fire")
    job = make_job(TextureSpec.create("fire"), [folder / "fire_####.vdb", folder / "fire.usda"],
                   bounds=((-1, -1, -1), (1, 1, 1)), resolution=16, frames="3-6", fps=12.0)
    return folder, run(job)


def test_fire_sequence_stage(fire):
    folder, result = fire
    stage_path = folder / "fire.usda"
    assert result.stages == [stage_path] and stage_path in result.paths
    stage = Usd.Stage.Open(str(stage_path))
    assert (stage.GetStartTimeCode(), stage.GetEndTimeCode(), stage.GetTimeCodesPerSecond()) == (3, 6, 12)
    assert UsdGeom.GetStageUpAxis(stage) == UsdGeom.Tokens.z and UsdGeom.GetStageMetersPerUnit(stage) == 1.0
    assert stage.GetDefaultPrim().GetPath() == Sdf.Path("/World")
    volume = UsdVol.Volume(stage.GetPrimAtPath("/World/fire"))
    assert volume and volume.GetPrim().GetTypeName() == "Volume"
    fields = volume.GetFieldPaths()
    assert set(fields) == {"density", "temperature", "flame", "vel", "Cd", "pattern"}
    file_grids = {g.name: g for g in vdb.readAll(str(folder / "fire_0003.vdb"))[0]}
    for name, path in fields.items():
        asset = UsdVol.OpenVDBAsset(stage.GetPrimAtPath(path))
        assert asset.GetPrim().GetTypeName() == "OpenVDBAsset"
        assert asset.GetFieldNameAttr().Get() == name and name in file_grids
        want_type = "vector3f" if file_grids[name].valueTypeName.startswith("vec3") else "float"
        assert asset.GetFieldDataTypeAttr().Get() == want_type
        assert asset.GetFieldClassAttr().Get() == ("fogVolume" if name in ("density", "temperature", "flame")
                                                   else "unknown")
        attr = asset.GetFilePathAttr()
        assert attr.GetTimeSamples() == [3.0, 4.0, 5.0, 6.0]
        for code in attr.GetTimeSamples():  # each frame's sample is that frame's file, which exists
            p = resolved(stage_path, attr.Get(code))
            assert p == (folder / f"fire_{int(code):04d}.vdb").resolve() and p.is_file()
        assert not attr.Get(3.0).path.startswith("/")  # relative: the folder can move
    assert UsdVol.OpenVDBAsset(stage.GetPrimAtPath(fields["Cd"])).GetVectorDataRoleHintAttr().Get() == "Color"
    assert validation_errors(stage) == []


def test_still_bake_stage_and_usdc(tmp_path):
    spec = TextureSpec.create("marble")
    result = run(make_job(spec, [tmp_path / "m.vdb", tmp_path / "m.usdc"], resolution=12))
    stage = Usd.Stage.Open(str(tmp_path / "m.usdc"))
    assert Sdf.FileFormat.FindByExtension("usdc") == stage.GetRootLayer().GetFileFormat()
    attr = UsdVol.OpenVDBAsset(stage.GetPrimAtPath("/World/marble/density")).GetFilePathAttr()
    assert attr.GetTimeSamples() == [] and resolved(tmp_path / "m.usdc", attr.Get()) == (tmp_path / "m.vdb").resolve()
    assert result.stages == [tmp_path / "m.usdc"]
    assert validation_errors(stage) == []


def test_deform_stage_holds_the_animation_with_rest(tmp_path):
    rest = torus(1.0, 0.35, 24)
    spec = TextureSpec.create("wood", seed=3)
    frames = 4
    result = animate(rest, spec, None, deformer="twist", frames=frames, resolution=32, render=False,
                     usd=tmp_path / "scene.usda", fps=25.0)
    assert result.stage == tmp_path / "scene.usda" and result.volume == tmp_path / "scene_texture.vdb"
    assert result.meshes == [] and not list(tmp_path.glob("*.ply"))
    stage = Usd.Stage.Open(str(result.stage))
    assert (stage.GetStartTimeCode(), stage.GetEndTimeCode(), stage.GetTimeCodesPerSecond()) == (1, frames, 25)
    mesh = UsdGeom.Mesh(stage.GetPrimAtPath("/World/mesh"))
    assert mesh.GetPrim().GetTypeName() == "Mesh"
    points = mesh.GetPointsAttr()
    assert points.GetTimeSamples() == [float(f) for f in range(1, frames + 1)]
    for f in range(frames):
        got = np.asarray(points.Get(f + 1))
        assert got.shape == rest.points.shape
        assert np.allclose(got, deform(rest.points, "twist", f / (frames - 1)), atol=1e-6)
        normals = np.asarray(mesh.GetNormalsAttr().Get(f + 1))
        assert normals.shape == rest.points.shape and np.allclose(np.linalg.norm(normals, axis=1), 1, atol=1e-4)
    assert mesh.GetNormalsInterpolation() == UsdGeom.Tokens.vertex
    pv = UsdGeom.PrimvarsAPI(mesh)
    rest_pv = pv.GetPrimvar("rest")
    assert rest_pv.GetTypeName() == Sdf.ValueTypeNames.Point3fArray
    assert rest_pv.GetInterpolation() == UsdGeom.Tokens.vertex
    assert np.array_equal(np.asarray(rest_pv.Get()), rest.points)  # the rest points, exactly
    colour = np.asarray(mesh.GetDisplayColorPrimvar().Get())
    assert colour.shape == rest.points.shape and 0 <= colour.min() and colour.max() <= 1 and colour.std() > 0.01
    assert np.array_equal(np.asarray(pv.GetPrimvar("st").Get()), rest.uv)
    assert np.asarray(mesh.GetFaceVertexIndicesAttr().Get()).reshape(-1, 3).tolist() == rest.triangles.tolist()
    volume = UsdVol.Volume(stage.GetPrimAtPath("/World/texture"))
    assert set(volume.GetFieldPaths()) == {"density", "Cd", "pattern"}
    assert validation_errors(stage) == []


def test_deform_cli_usd(tmp_path, capsys):
    out = tmp_path / "s" / "scene.usda"
    assert main(["deform", "torus", "--texture", "marble", "--frames", "3", "--res", "24",
                 "-o", str(out), "-q"]) == 0
    printed = capsys.readouterr().out.split()
    assert str(out) in printed and str(out.with_name("scene_texture.vdb")) in printed
    stage = Usd.Stage.Open(str(out))
    assert stage.GetEndTimeCode() == 3 and stage.GetPrimAtPath("/World/mesh").IsA(UsdGeom.Mesh)


def test_write_stage_refusals(tmp_path):
    tri = np.array([[0, 1, 2]])
    pts = np.eye(3, dtype=np.float32)
    with pytest.raises(Exception, match="unknown output format"):
        write_stage(tmp_path / "x.usdz", meshes=[Mesh("m", tri, pts)])
    from voxbake.files.usd import Volume, Field

    with pytest.raises(Exception, match="missing VDB"):
        write_stage(tmp_path / "x.usda", volumes=[Volume("v", [Field("density")], tmp_path / "none.vdb")])
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("argv, message", [
    (["bake", "clouds", "-o", "{}/c.usda"], "add a .vdb output"),
    (["bake", "clouds", "-o", "{}/c.exr", "-o", "{}/c.usda"], "add a .vdb output"),
    (["bake", "fire", "--frames", "1-3", "-o", "{}/f_####.vdb", "-o", "{}/f_####.usda"], "one stage"),
    (["bake", "fire", "--frames", "1-3", "-o", "{}/f.vdb", "-o", "{}/f.usda"], "frame placeholder"),
    (["bake", "clouds", "-o", "{}/c.vdb", "-o", "{}/blocker/c.usda"], "is not a folder"),
    (["deform", "torus", "--texture", "wood", "-o", "{}/blocker/s.usda"], "is not a folder"),
])
def test_bad_usd_outputs_are_refused_before_any_work(tmp_path, capsys, argv, message):
    (tmp_path / "blocker").write_text("a file where a folder would be")
    assert main([a.format(tmp_path) for a in argv]) != 0
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1
    assert [p.name for p in tmp_path.iterdir()] == ["blocker"]  # nothing written


TRIANGLE = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)


@pytest.mark.parametrize("make, words", [
    (lambda: Mesh("m", np.array([[0, 1, 5]]), TRIANGLE), r"triangle indices must lie in 0\.\.2, found 0\.\.5"),
    (lambda: Mesh("m", np.array([[0, 1, 2]]), {1: TRIANGLE, 2: TRIANGLE[:2]}), r"every frame needs the same points"),
    (lambda: Mesh("m", np.array([[0, 1, 2]]), TRIANGLE * np.nan), r"points must be finite numbers"),
    (lambda: Mesh("m", np.array([[0, 1, 2]]), TRIANGLE, uv=np.zeros((3, 3))), r"uv must be an \(N, 2\) array"),
    (lambda: Mesh("m", np.zeros((0, 3), int), TRIANGLE), r"triangles must be an \(M, 3\) array"),
    (lambda: __import__("voxbake.files.usd", fromlist=["Field"]).Field("d", grid_class="bogus"),
     r"grid_class = 'bogus' must be one of fog, level_set, unknown"),
    (lambda: __import__("voxbake.files.usd", fromlist=["Field"]).Field(None), r"a field needs a name"),
])
def test_stage_parts_are_checked_as_made(make, words):
    """An index past the points or frames of different point counts segfaulted in VTK's normals
    (and left the stage's temporary file); the others failed in pxr or numpy's own words."""
    from voxbake.errors import ParameterError

    with pytest.raises(ParameterError, match=words):
        make()


@pytest.mark.parametrize("kwargs, words", [
    ({"fps": float("nan")}, r"fps = nan must be a positive number"), ({"fps": "x"}, r"fps = 'x'"),
    ({"meters_per_unit": 0}, r"meters_per_unit = 0 must be a positive number"),
    ({"meshes": [Mesh("a-b", np.array([[0, 1, 2]]), TRIANGLE), Mesh("a_b", np.array([[0, 1, 2]]), TRIANGLE)]},
     r"'a-b' and 'a_b' would be the same prim 'a_b'"),
])
def test_write_stage_refuses_rates_and_names_before_writing(tmp_path, kwargs, words):
    from voxbake.errors import ParameterError

    kwargs = {"meshes": [Mesh("m", np.array([[0, 1, 2]]), TRIANGLE)], **kwargs}
    with pytest.raises(ParameterError, match=words):
        write_stage(tmp_path / "s.usda", **kwargs)
    assert list(tmp_path.iterdir()) == []
