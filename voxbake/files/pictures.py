"""Pictures of volumes with pyvista, off screen through EGL (no X server needed)."""

from __future__ import annotations

import os

import numpy as np

from voxbake.files.atomic import atomic_output, check_output_path, suffix_lowered
from voxbake.files.verify import image_verifier
from voxbake.errors import OutputError, ParameterError

STYLES = ("volume", "iso", "slices")


def pyvista_offscreen():
    """pyvista, with VTK told to make EGL windows: off screen without EGL or X, VTK segfaults
    unless told which window to make."""
    os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    import pyvista

    return pyvista


def image_data(values: np.ndarray, voxel_size, origin, name: str = "values"):
    """pyvista ImageData with one point per voxel centre; `values` indexed [x, y, z(, c)]."""
    pv = pyvista_offscreen()
    img = pv.ImageData(dimensions=values.shape[:3], spacing=tuple(voxel_size), origin=tuple(origin))
    flat = values.reshape(-1, *values.shape[3:], order="F") if values.ndim == 3 else \
        values.reshape(-1, values.shape[3], order="F")
    img.point_data[name] = np.nan_to_num(flat, nan=0.0)
    return img


def render(values: np.ndarray, voxel_size, origin, path=None, *, style: str | None = None,
           level: float | None = None, cmap: str = "magma", window=(800, 600), show: bool = False,
           title: str | None = None, name: str | None = None, clim=None, axes: bool = False):
    """Draw a volume: "volume" rendering, an "iso"surface at `level` (default: the mean) or
    three orthogonal "slices"; `style` None draws "slices" for a colour volume and "volume"
    otherwise. Colour volumes ([x, y, z, 3] in [0, 1]) are drawn as colours, in slices only
    (an explicit "volume" or "iso" for one is refused, never swapped).
    `name` titles the colour bar, `clim` (low, high) is its range in every style (default: the
    values' range), `axes` labels the bounds in world units. Writes a PNG at `path`
    (atomically) and/or opens a window with `show`."""
    colour = values.ndim == 4
    if style is None:
        style = "slices" if colour else "volume"
    if style not in STYLES:
        raise ParameterError(f"style = {style!r}: use one of {', '.join(STYLES)}")
    if colour and style != "slices":  # volume rendering needs an opacity channel, an isosurface a scalar
        raise ParameterError(f"style = {style!r} draws scalar volumes; a colour (or vector) volume is drawn "
                             "as style = 'slices'")
    if level is not None and style != "iso":
        raise ParameterError(f"level = {level:g} is an isosurface's level; style = {style!r} draws none")
    if path is not None:
        path = check_output_path(path, (".png",))
    if show and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise OutputError("--show needs a display (DISPLAY or WAYLAND_DISPLAY is not set); use --render PNG")
    pv = pyvista_offscreen()
    img = image_data(values, voxel_size, origin)
    finite = values[np.isfinite(values)]
    if finite.size == 0:  # nothing a colour scale or a level could be made from
        raise ParameterError(f"{name or 'the grid'}: no finite values to draw")
    if clim is None and not colour and finite.size:
        clim = (float(finite.min()), float(finite.max()))
    bar = {"title": name or "values", "color": "black"}
    plotter = pv.Plotter(off_screen=not show, window_size=list(window))
    plotter.set_background("white")
    if colour:
        rgb = (np.clip(img.point_data["values"], 0, 1) * 255).astype(np.uint8)
        img.point_data["rgb"] = rgb
    if style == "volume":
        plotter.add_volume(img, scalars="values", cmap=cmap, show_scalar_bar=True, clim=clim, scalar_bar_args=bar)
    elif style == "iso":
        iso = img.contour([float(level if level is not None else finite.mean())], scalars="values")
        if iso.n_points == 0:
            raise ParameterError(f"no surface at level {level}: the values span "
                                 f"[{finite.min():.4g}, {finite.max():.4g}]")
        plotter.add_mesh(iso, color="tan", smooth_shading=True)
    else:
        slices = img.slice_orthogonal()
        if colour:  # unlit, so the slices show the colours as baked
            plotter.add_mesh(slices, scalars="rgb", rgb=True, lighting=False)
        else:
            plotter.add_mesh(slices, scalars="values", cmap=cmap, clim=clim, scalar_bar_args=bar)
    plotter.add_bounding_box(color="gray")
    if axes:  # the grid's bounds labelled in world units
        plotter.show_bounds(color="black", xtitle="x", ytitle="y", ztitle="z", font_size=9, fmt="%.2f")
    if title:
        plotter.add_text(title, font_size=10, color="black")
    plotter.camera_position = "iso"
    if path is not None:
        with atomic_output(path, verify=image_verifier("PNG", size=tuple(window))) as tmp, \
                suffix_lowered(tmp) as written:
            plotter.screenshot(str(written))
    if show:
        plotter.show()
    plotter.close()
    return path
