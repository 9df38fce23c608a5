"""Pictures of volumes with pyvista, off screen through EGL (no X server needed)."""

from __future__ import annotations

import functools
import os

import numpy as np

from voxbake.files.atomic import atomic_output, check_output_path, suffix_lowered
from voxbake.files.verify import image_verifier, quiet_native_output
from voxbake.errors import OutputError, ParameterError

STYLES = ("volume", "iso", "slices")


def pyvista_offscreen():
    """pyvista, with VTK told to make EGL windows: off screen without EGL or X, VTK segfaults
    unless told which window to make."""
    os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    import pyvista

    return pyvista


@functools.lru_cache(maxsize=1)
def volume_texture_limit() -> int | None:
    """The most voxels along an axis that volume rendering takes here: OpenGL's
    MAX_3D_TEXTURE_SIZE (2048 with Mesa's software renderer), as VTK's volume mapper loads the
    whole volume as one 3D texture; None where the driver does not say. Past it VTK prints an
    error and draws nothing: the picture came out blank."""
    pv = pyvista_offscreen()
    from vtkmodules.vtkRenderingOpenGL2 import vtkTextureObject

    plotter = pv.Plotter(off_screen=True, window_size=[8, 8])
    try:
        plotter.ren_win.Initialize()  # the context the limit is asked of
        limit = int(vtkTextureObject.GetMaximumTextureSize3D(plotter.ren_win))
    except Exception:  # no OpenGL context here: the render itself will say why
        limit = -1
    finally:
        plotter.close()
    return limit if limit > 0 else None


def check_volume_fits(shape, name: str | None = None) -> None:
    """ParameterError, naming the grid and its dimensions, when a volume of `shape` (nx, ny,
    nz, ...) is longer along an axis than volume rendering takes here (volume_texture_limit)."""
    limit = volume_texture_limit()
    if limit is not None and max(shape[:3]) > limit:
        dims = " x ".join(f"{n:,}" for n in shape[:3])
        raise ParameterError(f"{f'grid {name!r}' if name else 'the volume'} is {dims} voxels: volume rendering "
                             f"here takes at most {limit:,} along an axis (OpenGL's MAX_3D_TEXTURE_SIZE); "
                             "draw it as slices or an isosurface")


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
    if style == "volume":
        check_volume_fits(values.shape, name)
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
        from voxbake.domain.mesh import _quiet_vtk

        with atomic_output(path, verify=image_verifier("PNG", size=tuple(window))) as tmp, \
                suffix_lowered(tmp) as written:
            # VTK reports a volume it cannot draw (a texture too large, no memory for it) on
            # stderr and in its log, then writes a blank picture: its errors refuse the picture
            with quiet_native_output(), _quiet_vtk() as catcher:
                plotter.screenshot(str(written))
            if catcher.error_events:
                plotter.close()
                event = catcher.error_events[0]  # pyvista's VtkEvent: the class and its message
                alert = (event.alert.strip().splitlines() or ["an error"])[0]
                complaint = f"{event.name + ': ' if event.name else ''}{alert}"
                raise OutputError(f"{path}: VTK could not draw {f'grid {name!r}' if name else 'the volume'} "
                                  f"({complaint[:120]}); nothing was written")
    if show:
        plotter.show()
    plotter.close()
    return path
