"""The optional parts of voxbake and the extra (pyproject.toml's optional-dependencies) that
brings each: `pip install -e .` is enough to bake, write VDB and EXR, and benchmark; pictures,
meshes, USD, synthesis and Dask each need their extra. Modules of an extra are imported where
they are used, never while the CLI parses its arguments."""

from __future__ import annotations

# top-level import name -> extra
EXTRA_OF = {
    "pyvista": "render", "vtk": "render", "vtkmodules": "render", "meshio": "render",
    "pxr": "usd",
    "skimage": "synth", "scipy": "synth", "imageio": "synth", "PIL": "synth",
    "dask": "dask", "distributed": "dask",
    "pyfastnoisesimd": "bench",
}


def missing_extra(err: ModuleNotFoundError) -> str | None:
    """The one line for a module of an extra that is not installed (None for any other module):
    what is missing and the command that installs it."""
    top = (err.name or "").split(".")[0]
    extra = EXTRA_OF.get(top)
    if extra is None:
        return None
    return (f"this needs the Python module {top!r}, which voxbake's {extra!r} extra installs: "
            f"pip install -e '.[{extra}]' (make setup installs every extra)")
