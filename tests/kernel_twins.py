"""The scalar per-voxel kernels (vb_bake_dense, vb_bake_dense_d: one voxel per work-item), which
no bake launches any more: the twins that the row, lane and brick kernels must equal bit for
bit. They locate each voxel in the grid's exact lattice table; warped builds read the warp off
the table too and take the sum at the moved float point (the float centre, index * voxel_size
+ origin in float32, plus the warp). And the one-point kernels that point lanes must equal."""

import numpy as np
import pyopencl as cl

from voxbake.opencl.kernels import field_kernels
from voxbake.opencl.runtime import get_runtime
from voxbake.bake.points import point_launch
from voxbake.opencl.tuning import voxel_launch


def voxel_kernel(spec, grid, gradient: bool = False):
    """Values [x, y, z] of `spec` on `grid` from the per-voxel kernel; with `gradient`, (values,
    gradient [x, y, z, 3]) from its value-and-gradient twin."""
    rt = get_runtime()
    k = field_kernels(spec, rt)
    nx, ny, nz = grid.dims
    arrays = [np.empty(grid.dims, np.float32)] + ([np.empty(grid.dims + (3,), np.float32)] if gradient else [])
    bufs = [cl.Buffer(rt.context, cl.mem_flags.WRITE_ONLY, a.nbytes) for a in arrays]
    k.program.kernel("vb_bake_dense_d" if gradient else "vb_bake_dense")(
        rt.queue, *voxel_launch(nx, ny, nz), *bufs, k.params, k.tables, k.lattice(grid.origin, grid.voxel_size),
        np.array([*grid.origin, 0], np.float32), np.float32(grid.voxel_size), np.zeros(4, np.int32),
        np.array([nx, ny, nz, 0], np.int32))
    for a, b in zip(arrays, bufs):
        cl.enqueue_copy(rt.queue, a, b)
    rt.queue.finish()
    return tuple(arrays) if gradient else arrays[0]


def point_kernel(spec, points, gradient: bool = False):
    """Values (N,) of warped noise `spec` at float points (N, 3) from the one-point kernel
    (vb_eval_points_scalar); with `gradient`, (values, gradient (N, 3))."""
    rt = get_runtime()
    k = field_kernels(spec, rt)
    pts = np.ascontiguousarray(points, np.float32)
    n = len(pts)
    value, grad = np.empty(n, np.float32), np.empty((n, 3), np.float32)
    bufs = [cl.Buffer(rt.context, cl.mem_flags.WRITE_ONLY, a.nbytes) for a in (value, grad)]
    xyz = cl.Buffer(rt.context, cl.mem_flags.READ_ONLY | cl.mem_flags.COPY_HOST_PTR, hostbuf=pts)
    k.program.kernel("vb_eval_points_scalar")(rt.queue, *point_launch(n), *bufs, xyz, k.params, k.tables,
                                              np.int32(n), np.int32(gradient))
    cl.enqueue_copy(rt.queue, value, bufs[0])
    cl.enqueue_copy(rt.queue, grad, bufs[1])
    rt.queue.finish()
    return (value, grad) if gradient else value


def float_centres(grid) -> np.ndarray:
    """The voxel centres (N, 3) as the kernels compute them: index * voxel_size + origin in float32."""
    idx = np.stack(np.meshgrid(*[np.arange(n) for n in grid.dims], indexing="ij"), -1).reshape(-1, 3)
    return idx.astype(np.float32) * np.float32(grid.voxel_size) + np.array(grid.origin, np.float32)


def texture_point_kernel(spec, points) -> dict:
    """The texels of texture `spec` at float points (N, 3) from the one-point kernel
    (vb_texture_points: the scalar vb_tex_* functions), by channel name as evaluate_field."""
    from voxbake.bake.dense import texel_outputs

    rt = get_runtime()
    k = field_kernels(spec, rt)
    pts = np.ascontiguousarray(points, np.float32)
    n = len(pts)
    comps = dict(spec.texture.channels)
    names = texel_outputs(spec)
    out = {name: np.empty((n, 3) if comps[name] == 3 else n, np.float32) for name in names}
    bufs = [cl.Buffer(rt.context, cl.mem_flags.WRITE_ONLY, out[name].nbytes) for name in names]
    xyz = cl.Buffer(rt.context, cl.mem_flags.READ_ONLY | cl.mem_flags.COPY_HOST_PTR, hostbuf=pts)
    k.program.kernel("vb_texture_points")(rt.queue, *point_launch(n), None, *bufs, xyz, k.params, k.tables,
                                          *k.texture_args, np.int32(n))
    for name, b in zip(names, bufs):
        cl.enqueue_copy(rt.queue, out[name], b)
    rt.queue.finish()
    return out
