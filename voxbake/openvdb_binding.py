"""The OpenVDB Python binding: `openvdb` (OpenVDB 11+, conda-forge, Blender) or Debian's
`pyopenvdb` (OpenVDB 10).

Opening a .vdb file, OpenVDB copies it whole to a temporary file first when it is under
500 MB (OPENVDB_DELAYED_LOAD_COPY_MAX_BYTES), so that grids it loads later (delayed loading)
survive the file being overwritten in place. voxbake replaces files by renaming (the old
inode, still mapped, stays intact) and copies what it reads into arrays at once, so the copy
bought nothing here: it was 60 ms of each written file's check (reading its grids' metadata
back, 65 MB at 256^3) and needed the file's size again in free temporary space. Set here,
before any file is opened, unless the environment already sets it.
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
