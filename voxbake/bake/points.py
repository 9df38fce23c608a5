"""Any field at arbitrary world points: the one point evaluator of noises and textures."""

from __future__ import annotations

import numpy as np
import pyopencl as cl

from voxbake.bake.dense import check_finite, proven_finite, texel_outputs
from voxbake.errors import ParameterError
from voxbake.fields.noise import NoiseSpec
from voxbake.opencl.kernels import field_kernels
from voxbake.opencl.runtime import Runtime, given_runtime
from voxbake.opencl.tuning import row_width as device_row_width

POINTS_GROUP = 64  # work-items per group of the point kernels


def _points(points) -> np.ndarray:
    try:
        given = np.asarray(points)
    except (TypeError, ValueError) as err:  # ragged lists and the like
        raise ParameterError(f"points must be an (N, 3) array of numbers ({err})") from None
    if given.dtype.kind not in "iuf":  # complex lost its imaginary part, bools became 0 and 1, strings failed
        raise ParameterError(f"points must be real coordinates (x, y, z), got {given.dtype}")
    pts = np.ascontiguousarray(given, dtype=np.float32)
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise ParameterError(f"points must have shape (N, 3), got {pts.shape}")
    return pts


def _texture(spec, what: str):
    if getattr(spec, "kind", None) != "texture":
        raise ParameterError(f"{what} takes a TextureSpec, got {type(spec).__name__}")
    return spec


def _refuse_non_finite_points(pts: np.ndarray) -> None:
    bad = ~np.isfinite(pts).all(axis=1)
    raise ParameterError(f"points must be finite float32 coordinates: {int(bad.sum()):,} of them are NaN or "
                         f"inf (or past float32's range), the first at row {int(np.argmax(bad))}")


POINT_ROW_GROUPS = 512  # at most, groups per row of a point launch: rows of 32,768 items


def point_launch(items: int) -> tuple[tuple, tuple]:
    """Global and local size for `items` work-items of the point kernels (vb_point_item in
    vb_grid.h): groups of POINTS_GROUP, in as few rows of at most POINT_ROW_GROUPS groups
    along dimension 0 as hold them, the groups spread evenly over the rows (fewer than one
    group a row pads; padding items store nothing, but the lane kernels' compute a row of
    points first). One group size for every count, and each dimension under 65,536: the
    driver compiles a kernel once per group size (PoCL picked one per count), whatever the
    global size, and PoCL compiled a second variant of each point kernel for a dimension of
    65,536 items or more (524,288 points at 8 an item)."""
    groups = max(1, -(-items // POINTS_GROUP))
    rows = -(-groups // POINT_ROW_GROUPS)
    per_row = -(-groups // rows)
    return (per_row * POINTS_GROUP, rows), (POINTS_GROUP, 1)


def evaluate_field(points, spec, *, gradient: bool = False, vector: bool = False,
                   runtime: Runtime | None = None) -> dict[str, np.ndarray]:
    """The channels of `spec` at world points (N, 3) (x y z, world units), by channel name as
    in a bake: "density" (N,) always; for noises "gradient" (N, 3) in world units with
    `gradient`; for textures "Cd" (N, 3) linear RGB, "pattern" (N,) (and fire's "temperature"
    and "flame"), and their vector field (N, 3) under its name with `vector`."""
    if getattr(spec, "kind", None) not in ("noise", "texture"):
        raise ParameterError(f"evaluate_field takes a NoiseSpec or TextureSpec, got {type(spec).__name__}")
    pts = _points(points)
    if pts.size:  # points are float world positions: their lattice coordinates must keep a fraction
        axes = tuple(float(r) for r in np.abs(pts).max(axis=0))  # NaN or inf where a coordinate is
        if not all(np.isfinite(axes)):
            _refuse_non_finite_points(pts)
        reach = max(axes)
        if spec.kind == "texture":
            spec.check_float_lattice(reach, "points", axis_reach=axes)
        else:
            spec.check_float_lattice(reach, "points")
    runtime = given_runtime(runtime)
    n = len(pts)
    k = field_kernels(spec, runtime)
    ctx, queue, mf = runtime.context, runtime.queue, cl.mem_flags
    out: dict[str, np.ndarray] = {"density": np.empty(n, np.float32)}
    if spec.kind == "noise" and gradient:
        out["gradient"] = np.empty((n, 3), np.float32)
    if spec.kind == "texture":
        if gradient:
            raise ParameterError(f"{spec.name} is a texture: it has no analytic gradient")
        for name, comps in spec.texture.channels:
            if name != spec.texture.vector and name != "density":
                out[name] = np.empty((n, 3) if comps == 3 else n, np.float32)
        if vector:
            if not spec.texture.vector_fn:
                raise ParameterError(f"{spec.texture.name} has no vector field")
            out[spec.texture.vector] = np.empty((n, 3), np.float32)
    elif vector:
        raise ParameterError("vector fields belong to textures")
    if n == 0:
        return out
    xyz = cl.Buffer(ctx, mf.READ_ONLY | mf.COPY_HOST_PTR, hostbuf=pts)
    bufs = {name: cl.Buffer(ctx, mf.WRITE_ONLY, a.nbytes) for name, a in out.items()}
    count = np.int32(n)
    launch = point_launch(n)
    if spec.kind == "noise":
        lanes = point_launch(-(-n // device_row_width(runtime)))  # VB_W points per work-item
        if gradient:  # lane-wise in warped builds, one point per work-item otherwise
            k.program.kernel("vb_eval_points_d")(queue, *(lanes if spec.warp_amplitude > 0.0 else launch),
                                                 bufs["density"], bufs["gradient"], xyz, k.params, k.tables, count)
        else:
            k.program.kernel("vb_eval_points")(queue, *lanes, bufs["density"], xyz, k.params, k.tables, count)
    else:
        lanes = point_launch(-(-n // k.program.row_width))  # VB_W points per work-item
        k.program.kernel("vb_texture_point_lanes")(queue, *lanes, None, *[bufs[c] for c in texel_outputs(spec)],
                                                   xyz, k.params, k.tables, *k.texture_args, count)  # None: no flag
        if vector:
            k.program.kernel("vb_texture_vector_points")(queue, *launch, bufs[spec.texture.vector], xyz,
                                                         k.params, k.tables, k.tex, count)
    for name, a in out.items():
        cl.enqueue_copy(queue, a, bufs[name])
    queue.finish()
    for name, a in out.items():  # point values must be finite, as a bake's are
        if not proven_finite(spec, name, lattice=False):
            check_finite(a, name, points=True)
    return out


def evaluate_points(points, spec: NoiseSpec | None = None, *, gradient: bool = False,
                    runtime: Runtime | None = None, **params):
    """A noise at world points (N, 3): float32 values (N,), and with ``gradient=True`` also the
    analytic gradient (N, 3) in world units. Parameters come from `spec` or keyword arguments."""
    if spec is not None and not isinstance(spec, NoiseSpec):
        raise ParameterError(f"evaluate_points takes a NoiseSpec, got {type(spec).__name__} (a texture's points: "
                             "evaluate_texture or evaluate_field)")
    spec = spec.replace(**params) if spec is not None else NoiseSpec.from_params(params)
    out = evaluate_field(points, spec, gradient=gradient, runtime=runtime)
    return (out["density"], out["gradient"]) if gradient else out["density"]


def evaluate_texture(points, spec, *, runtime: Runtime | None = None):
    """(values (N,), colours (N, 3) linear RGB) of a texture at world points (N, 3)."""
    out = evaluate_field(points, _texture(spec, "evaluate_texture"), runtime=runtime)
    return out["density"], out["Cd"]


def evaluate_texture_vector(points, spec, *, runtime: Runtime | None = None) -> np.ndarray:
    """The vector field (N, 3) of a texture that has one, at world points (N, 3)."""
    if not _texture(spec, "evaluate_texture_vector").texture.vector_fn:
        raise ParameterError(f"{spec.texture.name} has no vector field")
    return evaluate_field(points, spec, vector=True, runtime=runtime)[spec.texture.vector]  # (N, 3) as given
