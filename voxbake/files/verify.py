"""Reading files back: checks that a file just written (or about to be read) is complete.

Each `*_verifier` returns a function for `atomic_output(path, verify=...)` that raises
IncompleteFile when the temporary is short or damaged. The same checks guard inputs: inspect and
analyze read a .vdb or .exr only after `check_vdb_file` / `check_exr_file` pass.
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import os
import struct
import sys
from pathlib import Path

from voxbake.errors import VoxbakeError
from voxbake.files.atomic import IncompleteFile


class UnreadableFile(VoxbakeError):
    """An input file that is truncated, damaged or of an unsupported kind (one line says which)."""

VDB_MAGIC = 0x56444220  # " BDV"


@contextlib.contextmanager
def quiet_native_output():
    """Silence what native libraries print on file descriptors 1 and 2 (OpenEXR's "Warning:"
    and EXR_ERR_* lines for a damaged file), so the user sees our one line instead."""
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    saved = []
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
    except OSError:
        yield
        return
    try:
        for fd in (1, 2):
            with contextlib.suppress(OSError):
                saved.append((fd, os.dup(fd)))
                os.dup2(devnull, fd)
        # the binding prints its warnings through Python's sys.stdout, which may not be fd 1
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
            yield
    finally:
        for fd, copy in saved:
            with contextlib.suppress(OSError):
                os.dup2(copy, fd)
                os.close(copy)
        os.close(devnull)


@dataclasses.dataclass(frozen=True)
class GridDescriptor:
    """One grid's entry in a .vdb file: name, tree type (e.g. Tree_float_5_4_3, with a
    _HalfFloat suffix when stored as half) and the byte offsets of its data."""

    name: str
    type_name: str
    grid_pos: int
    block_pos: int
    end_pos: int

    @property
    def value_type(self) -> str:
        """float, vec3s, bool, int32, double, ptdataidx32 ... (from Tree_<type>_5_4_3)."""
        core = self.type_name.removesuffix("_HalfFloat")
        parts = core.split("_")
        return parts[1] if len(parts) > 1 and parts[0] == "Tree" else core


class _Reader:
    """Fields read from an open file as far as they are needed (a header's metadata can pass
    64 KiB and a grid name 4 KiB; the grids' data, gigabytes, is never read). `where` names
    the part being read in the message for a file that ends inside it."""

    def __init__(self, f, size: int, at: int, where: str):
        self.f, self.size, self.at, self.where = f, size, at, where

    def _need(self, n: int) -> None:
        if n < 0 or self.at + n > self.size:
            raise IncompleteFile(f"truncated: the file ends at byte {self.size:,} inside {self.where}")

    def take(self, n: int) -> bytes:
        self._need(n)
        self.f.seek(self.at)
        out = self.f.read(n)
        if len(out) != n:  # shorter than its size said a moment ago: cut while being read
            raise IncompleteFile(f"truncated: the file ends at byte {self.at + len(out):,} inside {self.where}")
        self.at += n
        return out

    def skip(self, n: int) -> None:
        self._need(n)
        self.at += n

    def unpack(self, fmt: str):
        return struct.unpack("<" + fmt, self.take(struct.calcsize("<" + fmt)))

    def string(self) -> str:
        (n,) = self.unpack("I")
        if n > 1 << 20:
            raise IncompleteFile(f"damaged: an implausible string length in {self.where}")
        try:  # OpenVDB writes names as they are in C++: UTF-8
            return self.take(n).decode("utf-8")
        except UnicodeDecodeError:
            raise IncompleteFile(f"damaged: a name in {self.where} that is not UTF-8 text") from None

    def skip_string(self) -> None:
        (n,) = self.unpack("I")
        if n > 1 << 20:  # as string(): a damaged length, not a cut file
            raise IncompleteFile(f"damaged: an implausible string length in {self.where}")
        self.skip(n)


def read_vdb_descriptors(path) -> tuple[list[GridDescriptor], int]:
    """The grid descriptors of a .vdb file (OpenVDB's file layout: header, file metadata, grid
    count, then per grid its name, type, instance parent and the grid/block/end offsets) and the
    file's size. The binding gives names and types but not the offsets, which tell a truncated
    file from a complete one. Raises IncompleteFile."""
    path = Path(path)
    with open(path, "rb") as f:
        size = os.fstat(f.fileno()).st_size
        r = _Reader(f, size, 0, "its header")
        magic, version = r.unpack("qI")
        if magic != VDB_MAGIC:
            raise IncompleteFile("not an OpenVDB file (bad magic number)")
        if version < 222:
            raise IncompleteFile(f"OpenVDB file format {version} is older than 222, which voxbake reads")
        r.unpack("II")  # library major, minor
        (has_offsets,) = r.unpack("B")
        r.skip(36)  # UUID
        (meta_count,) = r.unpack("i")
        if not 0 <= meta_count < 1 << 16:
            raise IncompleteFile("damaged header: an implausible metadata count")
        for _ in range(meta_count):  # name, type name, value: skipped, not read
            r.skip_string()
            r.skip_string()
            (n,) = r.unpack("i")
            r.skip(n)
        if not has_offsets:
            raise IncompleteFile("a .vdb file without grid offsets (not written by OpenVDB 2+)")
        (count,) = r.unpack("i")
        if not 0 <= count < 1 << 16:
            raise IncompleteFile("damaged header: an implausible grid count")
        grids = []
        for _ in range(count):
            # each descriptor sits right before its grid; the next one starts at this one's end
            d = _Reader(f, size, r.at if not grids else grids[-1].end_pos, f"grid {len(grids) + 1}'s descriptor")
            try:
                name, type_name, _parent = d.string(), d.string(), d.string()
                grid_pos, block_pos, end_pos = d.unpack("qqq")
            except IncompleteFile as err:
                if not str(err).startswith("truncated"):
                    raise
                raise IncompleteFile(f"truncated: the file ends inside grid {len(grids) + 1}'s descriptor "
                                     f"({size:,} bytes)") from None
            if not (0 < grid_pos <= block_pos <= end_pos):
                raise IncompleteFile(f"damaged: grid {name!r} has inconsistent offsets")
            if end_pos > size:
                raise IncompleteFile(f"truncated: grid {name!r} needs bytes up to {end_pos:,}, "
                                     f"the file holds {size:,}")
            grids.append(GridDescriptor(name, type_name, grid_pos, block_pos, end_pos))
    return grids, size


def vdb_verifier(names: list[str]):
    """The file holds exactly `names`, every grid's data ends within the file, the last one at
    its end, and OpenVDB itself reads every grid's metadata and transform back."""
    def verify(path: Path) -> None:
        from voxbake.openvdb_binding import vdb

        grids, size = read_vdb_descriptors(path)
        if [g.name for g in grids] != list(names):
            raise IncompleteFile(f"it holds grids {[g.name for g in grids]}, not {list(names)}")
        if grids and grids[-1].end_pos != size:
            raise IncompleteFile(f"{size:,} bytes where its grids end at {grids[-1].end_pos:,}")
        back = vdb.readAllGridMetadata(str(path))
        if sorted(g.name for g in back) != sorted(names):  # the binding lists them in its own order
            raise IncompleteFile("OpenVDB reads other grids back")
    return verify


def exr_verifier(parts: int, channels: list[str]):
    """Every part is there with its pixels (OpenEXR drops the parts it cannot read, with a
    warning, rather than failing) and carries `channels`."""
    def verify(path: Path) -> None:
        check_exr_file(path, parts=parts, channels=channels)
    return verify


def _part_name(part) -> str:
    """An OpenEXR part's name (a method in this binding; its repr was printed)."""
    name = part.name
    return name() if callable(name) else name


def check_exr_file(path, parts: int | None = None, channels=None):
    """Open an EXR fully; IncompleteFile unless every part the header lists has its pixels (and,
    when given, `parts` parts with `channels`). Returns the OpenEXR.File."""
    import OpenEXR

    with quiet_native_output():
        try:
            declared = len(OpenEXR.File(str(path), header_only=True).parts)
        except RuntimeError as err:
            raise IncompleteFile(f"not a readable OpenEXR file ({str(err).splitlines()[0]})") from None
        try:
            full = OpenEXR.File(str(path), separate_channels=True)
        except RuntimeError as err:
            raise IncompleteFile(f"damaged pixel data ({str(err).splitlines()[0]})") from None
    if len(full.parts) != declared:
        raise IncompleteFile(f"truncated: {len(full.parts)} of its {declared} parts have their pixels")
    if parts is not None and declared != parts:
        raise IncompleteFile(f"{declared} parts instead of {parts}")
    for p in full.parts:
        if channels is not None and sorted(p.channels) != sorted(channels):
            raise IncompleteFile(f"part {_part_name(p)!r} holds channels {sorted(p.channels)}, not {sorted(channels)}")
        for c in p.channels.values():
            if c.pixels is None:
                raise IncompleteFile(f"part {_part_name(p)!r} has no pixels")
    return full


def image_verifier(fmt: str, frames: int | None = None, size: tuple[int, int] | None = None):
    """Pillow reads it as `fmt` (its verify() checks PNG chunk CRCs up to IEND), every frame
    decodes (`frames` of them when given), of `size` (width, height) when given; a GIF ends with
    its trailer byte. (Pillow merges identical consecutive GIF frames, so a GIF is not held to a
    frame count.)"""
    def verify(path: Path) -> None:
        from PIL import Image

        if fmt == "GIF":
            with open(path, "rb") as f:
                f.seek(-1, os.SEEK_END)
                if f.read(1) != b";":
                    raise IncompleteFile("truncated: no GIF trailer")
        with Image.open(path) as img:
            if img.format != fmt:
                raise IncompleteFile(f"a {img.format} image, not {fmt}")
            img.verify()
        with Image.open(path) as img:
            count = getattr(img, "n_frames", 1)
            if frames is not None and count != frames:
                raise IncompleteFile(f"{count} frames instead of {frames}")
            if size is not None and img.size != tuple(size):
                raise IncompleteFile(f"{img.size[0]} x {img.size[1]} pixels instead of {size[0]} x {size[1]}")
            for k in range(count):
                img.seek(k)
                img.load()
    return verify


def mesh_verifier(points: int, faces: int):
    """Read back the counts the mesh file holds (the structural checks of the mesh readers:
    voxbake.domain.meshfile); for .vtp (written by Python from memory, voxbake.files.meshes) the
    closing tag and the counts of the XML header."""
    def verify(path: Path) -> None:
        from voxbake.domain.meshfile import MeshFileError, check_mesh_file, declared_vtk_counts

        if Path(path).suffix.lower() in (".vtk", ".vtp", ".vtu"):
            data = Path(path).read_bytes()
            if not data.rstrip().endswith(b"</VTKFile>"):
                raise IncompleteFile("truncated: no closing </VTKFile> tag")
            got_points, got_cells = declared_vtk_counts(data, Path(path).suffix.lower())
            if (got_points, got_cells) != (points, faces):
                raise IncompleteFile(f"it declares {got_points} points and {got_cells} cells, "
                                     f"not {points} and {faces}")
            return
        try:
            counts = check_mesh_file(path)
        except MeshFileError as err:
            raise IncompleteFile(str(err)) from None
        if (counts.points, counts.faces) != (points, faces):
            raise IncompleteFile(f"it holds {counts.points:,} points and {counts.faces:,} faces, "
                                 f"not {points:,} and {faces:,}")
    return verify
