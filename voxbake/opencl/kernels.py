"""The device resources of one field (a noise or a texture) on one runtime: its built program
and its uploaded lattice tables, parameter block and, for textures, texture parameters and
colormap stops. One cache for every field, so repeated bakes (frames, batches, bricks) upload
nothing and build nothing."""

from __future__ import annotations

import numpy as np
import pyopencl as cl

from voxbake.fields import tables
from voxbake.fields.noise import LATTICE_ENTRIES
from voxbake.opencl.programs import Program, get_program
from voxbake.opencl.runtime import Runtime
from voxbake.opencl.tuning import device_defines, padded_launch, row_width as device_row_width

_KERNELS: dict = {}
_KERNELS_KEPT = 32
Z_FILL_GROUP = (16, 1)  # vb_fill_z_rows: blocks by lattice entries, one shape

# vb_bake.cl is built as two programs (VB_KERNELS): the brick rows at VB_W = 8, and everything
# else at the device's row width. Sparse bakes thus share the per-voxel, gradient and point
# kernels of dense bakes instead of compiling all of them a second time at VB_W = 8. Where the
# device's width is 8 anyway, one program holds them all: a program's fixed cost (1.0 s on the
# AMD machine) is more than its kernels add to the build (1.8 s with all of them for Perlin
# fBm), and each kernel is compiled for its work-group shape only when first launched.
BRICK_ROWS = ("vb_bake_bricks", "vb_bake_bricks_rows_d", "vb_bake_brick_runs", "vb_bake_brick_runs_d")
_BRICKS, _REST, _ALL = "80", "47", "127"  # VB_KERNELS masks, vb_bake.cl


class FieldPrograms:
    """``kernel(name)``: a kernel of a field's entry file, from the program that holds it, built
    (or read from the cache) on first use and kept."""

    def __init__(self, runtime: Runtime, entry: str, defines: dict, row_width: int):
        self.runtime, self.entry, self.defines, self.row_width = runtime, entry, defines, row_width
        self._kernels: dict = {}

    def _build(self, name: str) -> tuple[int, str | None]:
        """The row width and VB_KERNELS mask of the program holding kernel `name`."""
        if self.entry != "vb_bake.cl":
            return self.row_width, None
        width = device_row_width(self.runtime)
        if width == 8:
            return 8, _ALL
        return (8, _BRICKS) if name in BRICK_ROWS else (width, _REST)

    def _knobs(self, width: int) -> dict[str, str]:
        return device_defines(self.runtime, self.defines.get("VB_BASIS"), width)

    def program(self, name: str) -> Program:
        """The program holding kernel `name`, with the device's tuned reads (device_defines)."""
        width, mask = self._build(name)
        defines = {**self.defines, **self._knobs(width), **({"VB_KERNELS": mask} if mask else {}), "VB_W": str(width)}
        return get_program(self.runtime, self.entry, defines)

    def kernel(self, name: str) -> cl.Kernel:
        key = (name, tuple(self._knobs(self._build(name)[0]).items()))  # a new choice: its own program
        if key not in self._kernels:
            self._kernels[key] = self.program(name).kernel(name)
        return self._kernels[key]

    def has_kernel(self, name: str) -> bool:
        return self.program(name).has_kernel(name)


class FieldKernels:
    """Programs and buffers of `spec` (NoiseSpec or TextureSpec); `row_width` is the VB_W of a
    texture's build (noises: FieldPrograms picks it per kernel)."""

    def __init__(self, spec, runtime: Runtime, row_width: int = 16):
        self.spec = spec
        self.runtime = runtime
        self.program = FieldPrograms(runtime, spec.entry, spec.build_defines(), row_width)
        mf, ctx = cl.mem_flags, runtime.context
        noise = spec.noise_spec
        self.tables = cl.Buffer(ctx, mf.READ_ONLY | mf.COPY_HOST_PTR, hostbuf=tables.device_tables(noise.seed))
        self.params = cl.Buffer(ctx, mf.READ_ONLY | mf.COPY_HOST_PTR, hostbuf=noise.device_params())
        self.texture_args: tuple = ()
        self.tex = None
        self._lattices: dict = {}
        # the noise located through the lattice table: a texture's term (TextureSpec.term_noise)
        self.lattice_noise = noise if spec.kind != "texture" else spec.term_noise()
        self.term_params = None  # a texture's row kernels' noise: its term's, or its own (planet)
        if spec.kind == "texture":
            self.term_params = self.params if self.lattice_noise is None else cl.Buffer(
                ctx, mf.READ_ONLY | mf.COPY_HOST_PTR, hostbuf=self.lattice_noise.device_params())
            self.tex = cl.Buffer(ctx, mf.READ_ONLY | mf.COPY_HOST_PTR, hostbuf=spec.texture_params())
            stops = spec.colormap.device_stops()
            self.stops = cl.Buffer(ctx, mf.READ_ONLY | mf.COPY_HOST_PTR, hostbuf=stops)
            # the arguments every texture kernel takes after (params, tables)
            self.texture_args = (self.tex, self.stops, np.int32(len(spec.colormap.stops)),
                                 np.int32(spec.colormap.bands))


    @property
    def texture_route(self) -> tuple[str, str | None]:
        """How grid bakes of a texture run, as (texels, vector): texels "rows_vector" (texels and
        vector field from one value-and-gradient row of the term, on runs of rows where the
        term's gradient runs: vb_bake_texture_runs_vector), "columns_vector" (the same
        from the term once per (x, y) column: water, whose term does not depend on z; brick
        rows, one per column, take "rows_vector"), "rows" (the term on lattice rows) or "lanes"
        (planet: the row kernels read its term at the voxel centres, with no lattice); the
        vector field, where not from that row, "points" (one voxel per work-item, at its
        centre) or None."""
        tex = self.spec.texture
        if tex.vector and tex.vector_on_lattice and self.lattice_noise is not None:
            return ("columns_vector" if tex.term_2d else "rows_vector"), None
        vector = None if not tex.vector else "points"
        return ("rows" if self.lattice_noise is not None else "lanes"), vector

    def lattice(self, origin, voxel_size: float, nz: int = 0) -> cl.Buffer:
        """The uploaded exact lattice table (NoiseSpec.lattice_table) of a grid for the noise's
        grid kernels, with the tables of z rows of a grid `nz` voxels deep (NoiseSpec.
        lattice_buffer; 0: none) made on the device; kept for the last few grids (a streamed
        bake asks for the same one for every slab, a frame sequence for every frame)."""
        key = (tuple(float(o) for o in origin), float(voxel_size), int(nz))
        if key not in self._lattices:
            if len(self._lattices) >= 4:
                self._lattices.pop(next(iter(self._lattices)))
            host, blocks = self.lattice_noise.lattice_buffer(origin, voxel_size, nz)
            buf = cl.Buffer(self.runtime.context, cl.mem_flags.READ_WRITE | cl.mem_flags.COPY_HOST_PTR, hostbuf=host)
            if blocks:  # in order before any kernel that reads them
                self.program.kernel("vb_fill_z_rows")(
                    self.runtime.queue, *padded_launch((blocks, LATTICE_ENTRIES), Z_FILL_GROUP), buf,
                    np.int32(LATTICE_ENTRIES))
            self._lattices[key] = buf
        return self._lattices[key]


def field_kernels(spec, runtime: Runtime, row_width: int | None = None) -> FieldKernels:
    """FieldKernels of `spec` on `runtime`, kept for the most recent specs (a small bake spent
    0.6 ms making and filling these buffers). Every bake and point evaluation reaches the device
    through here, with the runtime its job chose. `row_width` defaults to the device's
    (voxbake.opencl.tuning.row_width)."""
    row_width = row_width or device_row_width(runtime)
    if spec.kind == "texture":
        row_width = 8  # one program: the brick rows are 8 wide, and so the dense rows
    key = (spec.kind, spec, runtime.context, row_width)  # the context itself: an id could be reused
    if key not in _KERNELS:
        if len(_KERNELS) >= _KERNELS_KEPT:
            _KERNELS.pop(next(iter(_KERNELS)))
        _KERNELS[key] = FieldKernels(spec, runtime, row_width)
    return _KERNELS[key]
