"""The OpenVDB Python binding: `openvdb` (OpenVDB 11+, conda-forge, Blender) or Debian's
`pyopenvdb` (OpenVDB 10).

OpenVDB loads a file's voxels when they are first used (delayed loading), from the file mapped
in memory; to survive the file being rewritten meanwhile, it first copies every file under
500 MB whole to a temporary file (OPENVDB_DELAYED_LOAD_COPY_MAX_BYTES). voxbake replaces files
by renaming (an old inode, still mapped, stays intact), so it sets that limit to 0 for its
process unless the environment sets it:
- the copy was 60 ms of each written file's check (reading its grids' metadata back, 65 MB at
  256^3), and needed the file's size again in free temporary space;
- delayed loading stays: a region of a large grid (uvbake) reads only its leaves (turning it
  off loaded a 368 MB file whole for a 32^3 region: 0.5 s and 390 MB against 0.09 s and
  160 MB).
What OpenVDB already does for every file over 500 MB now holds for all: another program that
cuts a file short or rewrites it in place while voxbake reads it can end the process (a bus
error). Set here, before any file is opened; OpenVDB reads it at each open.
"""

import os

os.environ.setdefault("OPENVDB_DELAYED_LOAD_COPY_MAX_BYTES", "0")

try:
    import openvdb as vdb  # noqa: F401
except ImportError:
    try:
        import pyopenvdb as vdb  # noqa: F401
    except ImportError as err:  # pragma: no cover - the set-up installs it
        raise ImportError("the OpenVDB Python binding is missing: on Debian, "
                          "apt-get install python3-openvdb and use /usr/bin/python3") from err
