"""voxbake without its extras: `pip install -e .` bakes and writes volumes, and a command that
needs a missing extra says which one in one line. `make setup` builds the programs while pip
installs the extras, which holds only while a bake imports none of them."""

import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

from conftest import refused
from voxbake.extras import EXTRA_OF

ROOT = Path(__file__).parent.parent


def test_every_extra_named_is_one_of_pyproject():
    extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    assert set(EXTRA_OF.values()) <= set(extras), set(EXTRA_OF.values()) - set(extras)


def test_parsing_and_baking_import_no_extra(tmp_path):
    """The CLI's parser and a bake of the default preset to VDB import no module of an extra
    (in a fresh interpreter: this process has imported them all)."""
    script = (
        "import sys\n"
        "from voxbake.cli.main import build_parser, main\n"
        "from voxbake.extras import EXTRA_OF\n"
        "build_parser()\n"
        f"assert main(['bake', {str(ROOT / 'examples/presets/default.toml')!r}, '--res', '8', '-q',"
        f" '-o', {str(tmp_path / 'perlin.vdb')!r}]) == 0\n"
        "print(sorted({m.split('.')[0] for m in sys.modules} & set(EXTRA_OF)))\n")
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines()[-1] == "[]", done.stdout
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
                   "needs the Python module 'pyvista'", "'render' extra", "pip install -e '.[render]'", alone=True)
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
            "e.png", "needs Pillow", "'synth' extra", "pip install -e '.[synth]'", alone=True)
    refused(capsys, ["synth", "quilt", tmp_path / "e.exr", "--size", "32", "--block", "8", "-o", tmp_path / "q.png"],
            "q.png", "needs Pillow", "'synth' extra", alone=True)
    assert not (tmp_path / "q.png").exists() and not (tmp_path / "q.exr").exists()
    assert np.array_equal(read_image(tmp_path / "e.exr"), exemplar)
    assert main(["synth", "quilt", str(tmp_path / "e.exr"), "--size", "32", "--block", "8", "-q",
                 "-o", str(tmp_path / "q.exr")]) == 0
    quilt = read_image(tmp_path / "q.exr")
    assert quilt.shape == (32, 32, 3) and set(np.unique(quilt)) <= set(np.unique(exemplar))
