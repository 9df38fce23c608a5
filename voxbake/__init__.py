"""voxbake: bake procedural solid textures with OpenCL into OpenVDB and OpenEXR volumes.

Arrays returned by the API are C-ordered and indexed ``[x, y, z]`` (z varies fastest in
memory, offset ``(x*ny + y)*nz + z``), the order OpenVDB's ``copyFromArray`` reads.
"""

__version__ = "0.1.0"

from voxbake.baker.errors import VoxbakeError  # noqa: E402
from voxbake.baker.grid import Grid  # noqa: E402
from voxbake.baker.noise import NoiseSpec, evaluate_points  # noqa: E402
from voxbake.baker.dense import bake_dense  # noqa: E402
from voxbake.baker.vdb import write_vdb, VolumeGrid  # noqa: E402

__all__ = ["VoxbakeError", "Grid", "NoiseSpec", "evaluate_points", "bake_dense", "write_vdb",
           "VolumeGrid", "__version__"]
