"""voxbake without its extras: `pip install -e .` bakes and writes volumes, and a command that
needs a missing extra says which one in one line. `make setup` builds the programs while pip
installs the extras, which holds only while a bake imports none of them."""

import ast
import contextlib
import inspect
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

from conftest import refused
from voxbake.extras import EXTRA_OF

ROOT = Path(__file__).parent.parent


def _core_modules() -> set[str]:
    """Top-level import names of voxbake's core: its requirements without extras, and theirs."""
    from importlib import metadata

    def name(requirement: str) -> str:
        return re.split(r"[ ;<>=!~\[(]", requirement, maxsplit=1)[0].lower().replace("_", "-")

    seen, todo = set(), [name(r) for r in metadata.requires("voxbake") if "extra ==" not in r]
    while todo:
        dist = todo.pop()
        if dist in seen:
            continue
        seen.add(dist)
        with contextlib.suppress(metadata.PackageNotFoundError):
            todo += [name(r) for r in metadata.requires(dist) or () if "extra ==" not in r]
    tops = set()
    for dist in metadata.distributions():
        if (dist.metadata["Name"] or "").lower().replace("_", "-") in seen:
            for f in dist.files or ():  # packages_distributions misses extension modules (OpenEXR)
                top = f.parts[0] if len(f.parts) > 1 else inspect.getmodulename(f.name)
                if top and not top.endswith((".dist-info", ".data")):
                    tops.add(top)
    return tops


def test_every_extra_named_is_one_of_pyproject():
    extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    assert set(EXTRA_OF.values()) <= set(extras), set(EXTRA_OF.values()) - set(extras)


def test_every_module_voxbake_imports_is_core_or_an_extras():
    """Every module voxbake's code imports, at its top or inside a function, is the standard
    library's, the core's, OpenVDB's (Debian's binding) or one of an extra named in EXTRA_OF:
    an unnamed one would fail as "unexpected" where its extra is missing."""
    allowed = set(sys.stdlib_module_names) | _core_modules() | set(EXTRA_OF) | {"voxbake", "openvdb", "pyopenvdb"}
    unnamed = set()
    for path in (ROOT / "voxbake").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import) else
                     [node.module] if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module else [])
            unnamed |= {f"{n.split('.')[0]} ({path.relative_to(ROOT)})" for n in names if n.split(".")[0] not in allowed}
    assert not unnamed, sorted(unnamed)


def test_parsing_and_baking_import_no_extra(tmp_path):
    """The CLI's parser and a bake of the default preset to VDB import only the standard
    library, the core and OpenVDB (in a fresh interpreter: this process has imported every
    extra): `make setup` builds the programs while pip installs the extras."""
    script = (
        "import sys\n"
        "from voxbake.cli.main import build_parser, main\n"
        "build_parser()\n"
        f"assert main(['bake', {str(ROOT / 'examples/presets/default.toml')!r}, '--res', '8', '-q',"
        f" '-o', {str(tmp_path / 'perlin.vdb')!r}]) == 0\n"
        "print(' '.join(sorted({m.split('.')[0] for m in sys.modules})))\n")
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert done.returncode == 0, done.stderr
    imported = set(done.stdout.splitlines()[-1].split())
    bare = subprocess.run([sys.executable, "-c", "import sys; print(' '.join(m.split('.')[0] for m in sys.modules))"],
                          capture_output=True, text=True, timeout=60).stdout.split()  # the interpreter's own start
    # pytools (pyopencl's) imports attrs and siphash24 where they are installed (here the extras
    # bring them), and Cython's modules register cython_runtime
    optional = {"attr", "attrs", "siphash24", "cython_runtime"}
    allowed = (set(sys.stdlib_module_names) | _core_modules() | set(bare) | optional
               | {"voxbake", "openvdb", "pyopenvdb"})
    outside = {m for m in imported - allowed if not m.startswith("_")}  # private: built-in parts
    assert not outside, sorted(outside)
    assert not imported & set(EXTRA_OF), sorted(imported & set(EXTRA_OF))
    assert (tmp_path / "perlin.vdb").stat().st_size > 0


def _without(monkeypatch, *modules):
    """Imports of `modules` (and their submodules) fail as they would were they not installed."""
    for name in list(sys.modules):
        if name.split(".")[0] in modules:
            monkeypatch.delitem(sys.modules, name)
    for name in modules:
        monkeypatch.setitem(sys.modules, name, None)  # `import name` raises ModuleNotFoundError


def test_a_missing_extra_is_named_with_its_install(capsys, monkeypatch, tmp_path):
    from voxbake.cli.main import main

    vdb = tmp_path / "v.vdb"
    assert main(["bake", "perlin", "--res", "8", "-q", "-o", str(vdb)]) == 0
    _without(monkeypatch, "pyvista", "vtk", "vtkmodules")
    line = refused(capsys, ["inspect", vdb, "--render", tmp_path / "v.png"],
                   "needs the Python module 'pyvista'", "'render' extra", "-e '.[render]'", alone=True)
    assert "unexpected" not in line and not (tmp_path / "v.png").exists()


def test_images_without_pillow(capsys, monkeypatch, tmp_path):
    """A PNG exemplar or output names Pillow and its extra; EXR in and out need no Pillow."""
    from voxbake.cli.main import main
    from voxbake.synth.images import read_image, write_image

    exemplar = np.random.default_rng(3).uniform(0.0, 1.0, (24, 24, 3)).astype(np.float32)
    write_image(tmp_path / "e.png", exemplar)
    write_image(tmp_path / "e.exr", exemplar)
    _without(monkeypatch, "PIL")
    refused(capsys, ["synth", "quilt", tmp_path / "e.png", "--size", "32", "--block", "8", "-o", tmp_path / "q.exr"],
            "e.png", "needs Pillow", "'synth' extra", "-e '.[synth]'", alone=True)
    refused(capsys, ["synth", "quilt", tmp_path / "e.exr", "--size", "32", "--block", "8", "-o", tmp_path / "q.png"],
            "q.png", "needs Pillow", "'synth' extra", alone=True)
    assert not (tmp_path / "q.png").exists() and not (tmp_path / "q.exr").exists()
    assert np.array_equal(read_image(tmp_path / "e.exr"), exemplar)
    assert main(["synth", "quilt", str(tmp_path / "e.exr"), "--size", "32", "--block", "8", "-q",
                 "-o", str(tmp_path / "q.exr")]) == 0
    quilt = read_image(tmp_path / "q.exr")
    assert quilt.shape == (32, 32, 3) and set(np.unique(quilt)) <= set(np.unique(exemplar))
