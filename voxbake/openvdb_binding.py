"""The OpenVDB Python binding: `openvdb` (OpenVDB 11+, conda-forge, Blender) or Debian's
`pyopenvdb` (OpenVDB 10).

OpenVDB loads a file's voxels when they are first used (delayed loading), from the file mapped
in memory, and to survive the file being rewritten meanwhile it first copies every file under
500 MB whole to a temporary file. voxbake reads what it needs at once, so it turns delayed
loading off for its process (OPENVDB_DISABLE_DELAYED_LOAD, unless the environment sets it):
- the copy was 60 ms of each written file's check (reading its grids' metadata back, 65 MB at
  256^3), and needed the file's size again in free temporary space;
- without the copy, a file mapped while another program cut it short or rewrote it in place
  killed the process with a bus error in the middle of reading it (`voxbake inspect`).
Set here, before any file is opened; OpenVDB reads it at each open.
"""

import os

os.environ.setdefault("OPENVDB_DISABLE_DELAYED_LOAD", "1")

try:
    import openvdb as vdb  # noqa: F401
except ImportError:
    try:
        import pyopenvdb as vdb  # noqa: F401
    except ImportError as err:  # pragma: no cover - the set-up installs it
        raise ImportError("the OpenVDB Python binding is missing: on Debian, "
                          "apt-get install python3-openvdb and use /usr/bin/python3") from err
