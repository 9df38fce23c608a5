"""The optional parts of voxbake and the extra (pyproject.toml's optional-dependencies) that
brings each: `pip install -e .` is enough to bake, write VDB and EXR, and benchmark; pictures,
meshes, USD, synthesis and Dask each need their extra. Modules of an extra are imported where
they are used, never while the CLI parses its arguments."""

from __future__ import annotations

import importlib.util

# top-level import name -> extra
EXTRA_OF = {
    "pyvista": "render", "vtk": "render", "vtkmodules": "render", "meshio": "render",
    "matplotlib": "render",
    "pxr": "usd",
    "skimage": "synth", "scipy": "synth", "imageio": "synth", "PIL": "synth",
    "dask": "dask", "distributed": "dask",
    "pyfastnoisesimd": "bench",
}


def install_command(extra: str) -> str:
    """The command that installs `extra` into a checkout's environment."""
    if extra == "bench":  # a source build against the installed numpy (pyproject.toml)
        return "pip install --no-build-isolation -c constraints.txt -e '.[bench]'"
    return f"pip install -c constraints.txt -e '.[{extra}]' (make setup installs it)"


def missing_extra(err: ModuleNotFoundError) -> str | None:
    """The one line for a module of an extra that is not installed (None for any other module,
    and for a missing part of one that is installed: a damaged install, not a missing extra):
    what is missing and the command that installs it."""
    top = (err.name or "").split(".")[0]
    extra = EXTRA_OF.get(top)
    try:
        installed = extra is not None and importlib.util.find_spec(top) is not None
    except (ImportError, ValueError):
        installed = False
    if extra is None or installed:
        return None
    return f"this needs the Python module {top!r}, which voxbake's {extra!r} extra installs: {install_command(extra)}"
