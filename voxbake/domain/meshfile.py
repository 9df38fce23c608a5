"""Structural checks of mesh files before any native reader sees them.

VTK's readers trust what a file declares: given a truncated binary PLY (`head -c 1000` of a good
one) vtkPLYReader reads past the end of its buffer and the process dies of a segmentation fault;
a truncated legacy .vtk or OBJ reads back as a smaller mesh without a word; meshio's PLY reader
loops forever on a cut header. So PLY, STL and OBJ, simple formats, are checked here in full
(header, sizes, every face's vertex indices against the vertex count) with numpy; the VTK formats
(.vtk, .vtp, .vtu: several dataset types, encodings and compressors) are read once by VTK in a
child process first (`probe_vtk_file`), so that a crash there is an error message here, and what
VTK then reads is compared with the counts the file declares.
"""

from __future__ import annotations

import dataclasses
import re
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np

from voxbake.errors import VoxbakeError


class MeshFileError(VoxbakeError):
    """A mesh file that is truncated, damaged or not of its format (the message says which)."""


@dataclasses.dataclass(frozen=True)
class MeshCounts:
    """What a file holds: its vertex and face (polygon) counts."""

    points: int
    faces: int
    uv_faces: int | None = None  # faces with texture coordinates (OBJ), where the format tells
    no_uv_line: int | None = None  # the first face line without them, where others have them


_PLY_TYPES = {"char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1", "short": "i2", "int16": "i2",
              "ushort": "u2", "uint16": "u2", "int": "i4", "int32": "i4", "uint": "u4", "uint32": "u4",
              "float": "f4", "float32": "f4", "double": "f8", "float64": "f8"}


@dataclasses.dataclass
class _PlyElement:
    name: str
    count: int
    properties: list  # (name, dtype) or (name, count dtype, item dtype) for lists


def _ply_header(data: bytes):
    if not data.startswith(b"ply"):
        raise MeshFileError("not a PLY file (it does not start with 'ply')")
    match = re.search(rb"end_header[ \t]*\r?\n", data)
    if match is None:
        raise MeshFileError("truncated or damaged: no end_header line")
    lines = data[:match.start()].decode("latin-1").splitlines()[1:]
    fmt, elements = None, []
    for number, line in enumerate(lines, start=2):
        words = line.split()
        if not words or words[0] in ("comment", "obj_info"):
            continue
        try:
            if words[0] == "format":
                fmt = words[1]
            elif words[0] == "element":
                elements.append(_PlyElement(words[1], int(words[2]), []))
            elif words[0] == "property" and words[1] == "list":
                elements[-1].properties.append((words[4], _PLY_TYPES[words[2]], _PLY_TYPES[words[3]]))
            elif words[0] == "property":
                elements[-1].properties.append((words[2], _PLY_TYPES[words[1]]))
            else:
                raise ValueError
        except (IndexError, KeyError, ValueError):
            raise MeshFileError(f"damaged header, line {number}: {line.strip()[:60]!r}") from None
    if fmt not in ("ascii", "binary_little_endian", "binary_big_endian"):
        raise MeshFileError(f"unknown PLY format {fmt!r}")
    if any(e.count < 0 for e in elements):
        raise MeshFileError("damaged header: a negative element count")
    return fmt, elements, match.end()


def _face_indices(element: _PlyElement, lists: dict) -> tuple[np.ndarray, np.ndarray] | None:
    for name in ("vertex_indices", "vertex_index"):
        if name in lists:
            return lists[name]
    return None


def _binary_element(body: memoryview, at: int, element: _PlyElement, order: str):
    """Read one element's records from `at`: (scalar columns, list columns, end offset)."""
    scalars = [p for p in element.properties if len(p) == 2]
    if all(len(p) == 2 for p in element.properties):
        dtype = np.dtype([(n, order + t) for n, t in element.properties])
        end = at + element.count * dtype.itemsize
        if end > len(body):
            raise MeshFileError(f"truncated: {element.count:,} {element.name} records need "
                                f"{end:,} bytes after the header, the file holds {len(body):,}")
        rec = np.frombuffer(body, dtype, element.count, at) if element.count else np.zeros(0, dtype)
        return {n: rec[n] for n, _ in scalars}, {}, end
    # Records with lists: the common case, every list of the first record's length, is read as a
    # fixed-size record and checked; anything else walks the records one by one.
    first_counts, pos = [], at
    dtype_fields = []
    for p in element.properties:
        if len(p) == 2:
            dtype_fields.append((p[0], order + p[1]))
            pos += np.dtype(p[1]).itemsize
        else:
            if pos + np.dtype(p[1]).itemsize > len(body):
                raise MeshFileError(f"truncated: the file ends inside the {element.name} records")
            n = int(np.frombuffer(body, order + p[1], 1, pos)[0]) if element.count else 0
            first_counts.append(n)
            dtype_fields.append((p[0] + "#", order + p[1]))
            dtype_fields.append((p[0], order + p[2], (n,)))
            pos += np.dtype(p[1]).itemsize + n * np.dtype(p[2]).itemsize
    dtype = np.dtype(dtype_fields)
    end = at + element.count * dtype.itemsize
    if end <= len(body):
        rec = np.frombuffer(body, dtype, element.count, at) if element.count else np.zeros(0, dtype)
        lists = [p for p in element.properties if len(p) == 3]
        if all((rec[p[0] + "#"] == n).all() for p, n in zip(lists, first_counts)):
            return ({n: rec[n] for n, _ in scalars},
                    {p[0]: (np.full(element.count, n), rec[p[0]].reshape(element.count, n).astype(np.int64))
                     for p, n in zip(lists, first_counts)}, end)
    # mixed list lengths (or a short file): record by record
    pos, counts, items = at, {p[0]: [] for p in element.properties if len(p) == 3}, \
        {p[0]: [] for p in element.properties if len(p) == 3}
    for _ in range(element.count):
        for p in element.properties:
            size = np.dtype(p[1]).itemsize
            if pos + size > len(body):
                raise MeshFileError(f"truncated: the file ends inside the {element.name} records "
                                    f"({len(body):,} bytes after the header)")
            if len(p) == 2:
                pos += size
                continue
            n = int(np.frombuffer(body, order + p[1], 1, pos)[0])
            pos += size
            isize = np.dtype(p[2]).itemsize
            if n < 0 or pos + n * isize > len(body):
                raise MeshFileError(f"truncated: the file ends inside the {element.name} records "
                                    f"({len(body):,} bytes after the header)")
            counts[p[0]].append(n)
            items[p[0]].append(np.frombuffer(body, order + p[2], n, pos).astype(np.int64))
            pos += n * isize
    return {}, {k: (np.array(counts[k]), items[k]) for k in counts}, pos


def _ascii_elements(body: bytes, elements: list[_PlyElement]):
    tokens = body.split()
    at, out = 0, []
    for e in elements:
        if all(len(p) == 2 for p in e.properties):
            n = e.count * len(e.properties)
            if at + n > len(tokens):
                raise MeshFileError(f"truncated: {e.count:,} {e.name} records need {n:,} numbers, "
                                    f"the file holds {len(tokens) - at:,}")
            try:
                values = np.array(tokens[at:at + n], dtype=np.float64).reshape(e.count, len(e.properties))
            except ValueError:
                raise MeshFileError(f"damaged: a {e.name} value is not a number") from None
            out.append(({p[0]: values[:, i] for i, p in enumerate(e.properties)}, {}))
            at += n
            continue
        counts, items = {p[0]: [] for p in e.properties if len(p) == 3}, {p[0]: [] for p in e.properties if len(p) == 3}
        try:
            for _ in range(e.count):
                for p in e.properties:
                    if len(p) == 2:
                        float(tokens[at])
                        at += 1
                        continue
                    n = int(tokens[at])
                    if n < 0 or at + 1 + n > len(tokens):
                        raise IndexError
                    counts[p[0]].append(n)
                    items[p[0]].append(np.array(tokens[at + 1:at + 1 + n], dtype=np.int64))
                    at += 1 + n
        except IndexError:
            raise MeshFileError(f"truncated: the file ends inside the {e.name} records") from None
        except ValueError:
            raise MeshFileError(f"damaged: a {e.name} value is not a number") from None
        out.append(({}, {k: (np.array(counts[k]), items[k]) for k in counts}))
    return out


def check_ply(data: bytes) -> MeshCounts:
    """Header, sizes and face indices of a PLY file (ASCII or binary)."""
    fmt, elements, start = _ply_header(data)
    names = [e.name for e in elements]
    if "vertex" not in names:
        raise MeshFileError("no vertex element")
    vertex = elements[names.index("vertex")]
    if not {"x", "y", "z"} <= {p[0] for p in vertex.properties}:
        raise MeshFileError("the vertex element has no x, y, z")
    if fmt == "ascii":
        parsed = _ascii_elements(data[start:], elements)
    else:
        order = "<" if fmt == "binary_little_endian" else ">"
        body, at, parsed = memoryview(data)[start:], 0, []
        for e in elements:
            scalars, lists, at = _binary_element(body, at, e, order)
            parsed.append((scalars, lists))
    nv, faces = vertex.count, 0
    for e, (scalars, lists) in zip(elements, parsed):
        if e is vertex:
            xyz = np.stack([np.asarray(scalars[a], np.float64) for a in "xyz"], axis=1) if nv else np.zeros((0, 3))
            if not np.isfinite(xyz).all():
                raise MeshFileError("damaged: vertex coordinates that are not finite numbers")
        if e.name == "face":
            found = _face_indices(e, lists)
            if found is None:
                raise MeshFileError("the face element has no vertex_indices list")
            counts, idx = found
            faces = e.count
            if faces and counts.min() < 3:
                raise MeshFileError("damaged: a face with fewer than 3 vertices")
            flat = idx.ravel() if isinstance(idx, np.ndarray) else (np.concatenate(idx) if idx else np.zeros(0, np.int64))
            if flat.size and (flat.min() < 0 or flat.max() >= nv):
                raise MeshFileError(f"damaged: face vertex indices outside 0..{nv - 1} "
                                    f"(found {int(flat.min())}..{int(flat.max())})")
    return MeshCounts(nv, faces)


def check_stl(data: bytes) -> MeshCounts:
    """Binary STL: 80-byte header, triangle count, 50 bytes per triangle, exactly; ASCII STL:
    solid ... endsolid with 3 vertices per facet."""
    if len(data) >= 84:
        n = int(np.frombuffer(data, "<u4", 1, 80)[0])
        if 84 + 50 * n == len(data):
            tri = np.frombuffer(data, np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")]), n, 84)
            if not np.isfinite(tri["v"]).all():
                raise MeshFileError("damaged: vertex coordinates that are not finite numbers")
            return MeshCounts(3 * n, n)
    head = data[:512].lstrip()
    if head[:5].lower() == b"solid" and b"facet" in data[:4096].lower():
        text = data.lower()
        if not text.rstrip().split(b"\n")[-1].strip().startswith(b"endsolid"):
            raise MeshFileError("truncated: an ASCII STL without its closing 'endsolid' line")
        facets, ends = text.count(b"facet normal"), text.count(b"endfacet")
        vertices = len(re.findall(rb"^\s*vertex\s", text, re.M))
        if facets != ends or vertices != 3 * facets:
            raise MeshFileError(f"damaged: {facets} facets, {ends} endfacet lines and {vertices} vertices")
        return MeshCounts(vertices, facets)
    if len(data) < 84:
        raise MeshFileError(f"truncated: {len(data)} bytes, less than a binary STL header (84)")
    n = int(np.frombuffer(data, "<u4", 1, 80)[0])
    raise MeshFileError(f"truncated or damaged: the header declares {n:,} triangles ({84 + 50 * n:,} bytes), "
                        f"the file holds {len(data):,} bytes")


def check_obj(data: bytes) -> MeshCounts:
    """Every vertex line has 3 finite numbers and every face line 3 or more vertex references
    within the vertices (1-based, or negative: relative to the last one); a face's texture
    coordinate and normal references (v/vt/vn) lie within the vt and vn lines, and either every
    face has texture coordinates or none does. OBJ declares no counts, so a file cut at a line
    boundary cannot be told from a smaller mesh."""
    # VTK's OBJ reader reads a reference past its list from memory it never wrote: garbage UVs
    # that differed from run to run; a face without vt among faces with them got (-1, -1)
    counts = {b"v": 0, b"vt": 0, b"vn": 0}
    refs = {b"v": [], b"vt": [], b"vn": []}
    faces, uv_faces, first_without, first_with = 0, 0, None, None
    for number, raw in enumerate(data.split(b"\n"), start=1):
        words = raw.split()
        if not words:
            continue
        if words[0] == b"v":
            try:
                xyz = [float(w) for w in words[1:4]]
            except ValueError:
                xyz = []
            if len(xyz) != 3 or not all(np.isfinite(xyz)):
                raise MeshFileError(f"damaged: line {number}: a vertex needs 3 finite numbers")
            counts[b"v"] += 1
        elif words[0] in (b"vt", b"vn"):
            counts[words[0]] += 1
        elif words[0] == b"f":
            corners = [w.split(b"/") for w in words[1:]]
            try:
                idx = [int(c[0]) for c in corners]
            except ValueError:
                idx = []
            if len(idx) < 3 or 0 in idx:
                raise MeshFileError(f"damaged: line {number}: a face needs 3 or more vertex numbers")
            textured = [len(c) > 1 and c[1] != b"" for c in corners]
            if any(textured) != all(textured):
                raise MeshFileError(f"damaged: line {number}: a face with texture coordinates at some corners only")
            uv_faces += textured[0]
            if textured[0] and first_with is None:
                first_with = number
            if not textured[0] and first_without is None:
                first_without = number
            for kind, column, values in ((b"v", 0, idx), (b"vt", 1, None), (b"vn", 2, None)):
                if values is None:
                    try:
                        values = [int(c[column]) for c in corners if len(c) > column and c[column] != b""]
                    except ValueError:
                        raise MeshFileError(f"damaged: line {number}: a face's {kind.decode()} references "
                                            f"must be whole numbers") from None
                for i in values:
                    if i == 0:
                        raise MeshFileError(f"damaged: line {number}: {kind.decode()} reference 0 (they count from 1)")
                    if i < 0 and counts[kind] + i < 0:
                        raise MeshFileError(f"damaged: line {number}: {kind.decode()} reference {i} "
                                            f"outside the {counts[kind]:,} {kind.decode()} lines before it")
                    refs[kind].append(i - 1 if i > 0 else counts[kind] + i)
            faces += 1
    for kind, what in ((b"v", "vertex"), (b"vt", "texture coordinate"), (b"vn", "normal")):
        if refs[kind] and max(refs[kind]) >= counts[kind]:
            raise MeshFileError(f"damaged or truncated: a face refers to {what} {max(refs[kind]) + 1:,}, "
                                f"the file has {counts[kind]:,}")
    # faces of an object without a UV map beside faces with them (a multi-object export) are
    # valid OBJ: the mesh is read, and its UVs left out (read_mesh says why)
    return MeshCounts(counts[b"v"], faces, uv_faces, first_without if 0 < uv_faces < faces else None)


_PROBE = """
import sys
from vtkmodules.vtkIOLegacy import vtkDataSetReader
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader, vtkXMLUnstructuredGridReader
path = sys.argv[1]
reader = {".vtk": vtkDataSetReader, ".vtp": vtkXMLPolyDataReader, ".vtu": vtkXMLUnstructuredGridReader}[sys.argv[2]]()
reader.SetFileName(path)
reader.Update()
"""


def probe_vtk_file(path: Path, timeout: float = 120.0) -> None:
    """Read a VTK file once in a child process: a reader that crashes on a damaged file takes
    that process down, not ours."""
    try:
        done = subprocess.run([sys.executable, "-c", _PROBE, str(path), path.suffix.lower()],
                              stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL, timeout=timeout)
    except subprocess.TimeoutExpired:
        raise MeshFileError(f"VTK's reader did not finish in {timeout:g} s") from None
    if done.returncode < 0:
        name = signal.Signals(-done.returncode).name
        raise MeshFileError(f"damaged file: VTK's reader crashed on it ({name})")


def check_mesh_file(path) -> MeshCounts | None:
    """Check a mesh file's structure; the counts it holds (None for VTK formats, which are probed).
    Raises MeshFileError naming what is wrong."""
    path = Path(path)
    suffix = path.suffix.lower()
    data = path.read_bytes()
    if not data:
        raise MeshFileError("the file is empty")
    if suffix == ".ply":
        return check_ply(data)
    if suffix == ".stl":
        return check_stl(data)
    if suffix == ".obj":
        return check_obj(data)
    probe_vtk_file(path)
    return None


def declared_vtk_counts(data: bytes, suffix: str) -> tuple[int | None, int | None]:
    """(points, cells) a VTK file declares: the legacy POINTS and cell-section lines (from file
    version 5 a section of n offsets holds n - 1 cells), or the XML pieces' attributes."""
    if suffix == ".vtk":
        match = re.search(rb"^POINTS\s+(\d+)", data, re.M)
        sections = re.findall(rb"^(?:VERTICES|LINES|POLYGONS|TRIANGLE_STRIPS|CELLS)\s+(\d+)\s+\d+", data, re.M)
        offsets = re.search(rb"^OFFSETS\s", data, re.M) is not None
        cells = sum(int(n) - (1 if offsets else 0) for n in sections) if sections else None
        return (int(match.group(1)) if match else None), cells
    head = data[:1 << 20]
    points = re.findall(rb'NumberOfPoints="(\d+)"', head)
    names = (rb"NumberOfCells",) if suffix == ".vtu" else \
        (rb"NumberOfVerts", rb"NumberOfLines", rb"NumberOfStrips", rb"NumberOfPolys")
    cells = [int(c) for n in names for c in re.findall(n + rb'="(\d+)"', head)]
    return (sum(int(p) for p in points) if points else None), (sum(cells) if cells else None)
