"""Writing surface meshes (.ply, .obj, .vtp) atomically, read back before they are renamed.

VTK's file writers do not check their writes: on a full disk vtkPLYWriter and vtkOBJWriter
leave a short file and report success, and vtkXMLPolyDataWriter crashes the process (a
segmentation fault). So .vtp is made in memory (VTK's XML writer into a string, base64-encoded
binary blocks compressed with zlib, pyvista's default compressor) and written by Python, which
raises on a failed write; .ply and .obj are written by VTK (through pyvista) and trusted only
once read back with the counts expected (voxbake.files.verify.mesh_verifier).
"""

from __future__ import annotations

from pathlib import Path

from voxbake.files.atomic import atomic_output, check_output_path, suffix_lowered
from voxbake.files.verify import mesh_verifier

MESH_OUTPUTS = (".ply", ".obj", ".vtp")


def vtp_bytes(poly) -> bytes:
    """A PolyData as .vtp file contents."""
    from vtkmodules.vtkIOXML import vtkXMLPolyDataWriter

    writer = vtkXMLPolyDataWriter()
    writer.SetInputData(poly)
    writer.SetWriteToOutputString(True)
    writer.SetDataModeToBinary()
    writer.SetCompressorTypeToZLib()
    if not writer.Write():
        raise RuntimeError("VTK's XML writer failed")
    out = writer.GetOutputString()
    return out if isinstance(out, bytes) else out.encode("ascii")


def save_polydata(poly, path) -> Path:
    """Write a triangle PolyData (pyvista) as .ply, .obj or .vtp at `path`, atomically, verified."""
    path = check_output_path(path, MESH_OUTPUTS)
    verify = mesh_verifier(int(poly.n_points), int(poly.n_cells))
    with atomic_output(path, verify=verify) as tmp:
        if path.suffix.lower() == ".vtp":
            data = vtp_bytes(poly)
            with open(tmp, "wb") as f:
                f.write(data)
        else:  # (t.PLY went to .t.PLY.*.part.PLY.ply before)
            with suffix_lowered(tmp) as written:
                poly.save(str(written))
    return path
