"""Atomic, verified output: write to a temporary file beside the target, flush it to the disk,
check it is complete, and only then rename it to the target; an error, a full disk, Ctrl-C,
SIGTERM or SIGHUP never leaves a partial file under the final name or a stale temporary.

Several native writers (OpenVDB's, VTK's) swallow write errors such as ENOSPC and return as
if all went well, so a file is trusted only once `verify` has read its structure back.
"""

from __future__ import annotations

import contextlib
import errno
import os
import threading
import secrets
from pathlib import Path
from typing import Callable

from voxbake.checks import check_text_path
from voxbake.errors import OutputError, raise_if_signalled

NAME_MAX = 255  # bytes in one file name on Linux file systems (pathconf PC_NAME_MAX)
_PROBE_BYTES = 1 << 16


class IncompleteFile(Exception):
    """Raised by a verifier: the file just written is short or damaged (the message says how)."""


def _name_max(folder: Path) -> int:
    try:
        return int(os.pathconf(folder, "PC_NAME_MAX"))
    except (OSError, ValueError):
        return NAME_MAX


def probe_folder(folder) -> str | None:
    """Why a file cannot be made in `folder` (the system's reason), or None: make a uniquely
    named hidden empty file there and remove it. os.access asks the permission bits only, and
    says yes to root for /proc, a read-only mount or a full inode table."""
    for _ in range(100):
        probe = Path(folder) / f".voxbake-probe.{secrets.token_hex(6)}"
        try:
            fd = os.open(probe, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        except FileExistsError:
            continue
        except OSError as err:
            return err.strerror or type(err).__name__
        try:
            os.close(fd)
        finally:
            with contextlib.suppress(OSError):
                os.unlink(probe)
        return None
    return "cannot make a file there"


def check_output_path(path, suffixes: tuple[str, ...], probe: bool = True) -> Path:
    """Refuse, before any work, a path of another format, a name too long for the file system
    or a folder we cannot write: a probe file is made and removed in the nearest existing
    folder (missing folders are made by atomic_output, not here; `probe` False: the folder
    was probed for an output before)."""
    if isinstance(path, bytes) or not isinstance(path, (str, os.PathLike)) or not isinstance(os.fspath(path), str):
        raise OutputError(f"an output path must be a str or os.PathLike of one, got {type(path).__name__} {path!r}")
    if "\0" in os.fspath(path):
        raise OutputError(f"{os.fspath(path)!r}: a path cannot hold a NUL character")
    check_text_path(os.fspath(path), OutputError)
    path = Path(path)
    if path.suffix.lower() not in suffixes:
        raise OutputError(f"{path}: unknown output format {path.suffix or '(none)'!r}; "
                          f"use {' or '.join(suffixes)}")
    try:
        return _check_output_folder(path, probe)
    except OSError as err:  # a folder on the way we may not look into, a path past PATH_MAX
        raise OutputError(f"{path}: cannot write there ({err.strerror or type(err).__name__})") from None


def check_output_paths(paths, suffixes: tuple[str, ...] | None = None) -> list[Path]:
    """check_output_path for every output of a sequence (each of its own format where
    `suffixes` is None), each folder probed once: a frame's name taken by a folder failed
    after the frames before it were written."""
    probed, checked = set(), []
    for path in paths:
        text = os.fspath(path) if isinstance(path, (str, os.PathLike)) else None
        if not isinstance(text, str):  # not a path: check_output_path says so
            check_output_path(path, ())
        own = suffixes if suffixes is not None else (Path(text).suffix.lower(),)
        folder = os.path.dirname(text)
        checked.append(check_output_path(path, own, probe=folder not in probed))
        probed.add(folder)
    return checked


def _check_output_folder(path: Path, probe: bool = True) -> Path:
    # Missing folders are made when writing; the nearest existing one must be writable.
    missing = _missing_folders(path.parent)
    for folder in missing:  # a link to nowhere (or to itself): mkdir would fail after the bake
        if folder.is_symlink():
            raise OutputError(f"{path}: {folder} is a symbolic link that leads nowhere")
    folder = missing[-1].parent if missing else path.parent
    if not folder.is_dir():
        raise OutputError(f"{path}: {folder} is not a folder")
    limit = _name_max(folder)
    for part in path.parts:
        if len(os.fsencode(part)) > limit:
            raise OutputError(f"{path}: the name {part[:24]!r}... is {len(os.fsencode(part))} bytes long; "
                              f"the file system allows {limit}")
    if path.is_dir():
        raise OutputError(f"{path}: is a folder")
    if not probe:
        return path
    if not os.access(folder, os.W_OK | os.X_OK):
        raise OutputError(f"{path}: folder {folder} is not writable")
    reason = probe_folder(folder)
    if reason is not None:
        raise OutputError(f"{path}: folder {folder} is not writable ({reason})")
    return path


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def temporary_name(name: str, limit: int = NAME_MAX) -> str:
    """`.NAME.RANDOM.part.SUFFIX`, the target's name shortened (at a character boundary) so the
    whole fits `limit` bytes. The suffix is kept: some writers choose the format by it."""
    suffix = Path(name).suffix
    tag = f".{secrets.token_hex(4)}.part{suffix}"
    room = limit - 1 - len(os.fsencode(tag))
    # character by character in the file system's own encoding: bytes cut and decoded as UTF-8
    # gave a name the file system could not encode under an ASCII locale
    stem, used = [], 0
    for ch in name:
        used += len(os.fsencode(ch))
        if used > room:
            break
        stem.append(ch)
    return f".{''.join(stem)}{tag}"


def _create_temporary(path: Path) -> Path:
    limit = _name_max(path.parent)
    for _ in range(100):
        tmp = path.parent / temporary_name(path.name, limit)
        try:
            fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        except FileExistsError:
            continue
        os.close(fd)
        return tmp
    raise OutputError(f"{path}: cannot make a temporary file beside it")


def _space_error(tmp: Path) -> str | None:
    """Why a writer's output came out short, when the cause is the disk: append a probe block to
    the temporary (about to be removed) and report the error the system gives, if any."""
    try:
        fd = os.open(tmp, os.O_WRONLY | os.O_APPEND)
    except OSError as err:
        return err.strerror
    try:
        os.write(fd, b"\0" * _PROBE_BYTES)
        os.fsync(fd)
    except OSError as err:
        return err.strerror
    finally:
        os.close(fd)
    return None


def _sync(tmp: Path) -> int:
    """Flush the temporary to the disk (a late write error, e.g. on NFS, surfaces here); its size."""
    fd = os.open(tmp, os.O_RDONLY)
    try:
        os.fsync(fd)
        return os.fstat(fd).st_size
    finally:
        os.close(fd)


def _sync_folder(folder: Path) -> None:
    with contextlib.suppress(OSError):  # some file systems cannot open or sync a folder
        fd = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


@contextlib.contextmanager
def atomic_output(path, verify: Callable[[Path], None] | None = None):
    """Yield a temporary path in the target's folder for the caller to write. When the caller is
    done, the temporary is synced, must be non-empty and pass `verify(tmp)` (which raises
    IncompleteFile, or any error of its reader, when the file is short or damaged), and is then
    renamed to `path`. On any failure or exception, KeyboardInterrupt and the CLI's
    SIGTERM/SIGHUP exception included, the temporary is removed. Write errors become one-line
    OutputErrors naming the cause (e.g. "No space left on device")."""
    path = Path(path)
    made = _missing_folders(path.parent)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = _create_temporary(path)
    except OSError as err:
        _remove_empty(made)
        raise OutputError(f"{path}: cannot write ({err.strerror})") from None
    try:
        try:
            yield tmp
        except OSError as err:
            if err.errno in (errno.ENOSPC, errno.EDQUOT, errno.EFBIG, errno.EIO, errno.EROFS, errno.EACCES):
                raise OutputError(f"{path}: writing failed ({err.strerror}); nothing was written") from None
            raise
        try:
            size = _sync(tmp)
        except OSError as err:
            raise OutputError(f"{path}: writing failed ({err.strerror}); nothing was written") from None
        problem = "the writer wrote nothing" if size == 0 else None
        if problem is None and verify is not None:
            try:
                verify(tmp)
            except Exception as err:  # whatever a reader raises on a short file means "damaged"
                problem = str(err).splitlines()[0] if str(err) else type(err).__name__
        if problem is not None:
            cause = _space_error(tmp)
            reason = f"{cause}: the file came out incomplete" if cause else "the file came out damaged"
            raise OutputError(f"{path}: writing failed ({reason}: {problem}); nothing was written")
        os.chmod(tmp, 0o666 & ~_umask())  # new files get the usual mode
        if threading.current_thread() is threading.main_thread():
            # a signal a library swallowed (pxr's import) still stops the write; a frame's writer
            # thread lets its write end, as the runner waits for it on a signal
            raise_if_signalled()
        os.replace(tmp, path)
        _sync_folder(path.parent)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        _remove_empty(made)
        raise


def _missing_folders(folder: Path) -> list[Path]:
    """The folders atomic_output is about to make for `folder`, deepest first."""
    missing = []
    while not folder.exists() and folder != folder.parent:
        missing.append(folder)
        folder = folder.parent
    return missing


def _remove_empty(folders: list[Path]) -> None:
    """Remove the folders a failed write made (deepest first), where nothing else has gone in."""
    for folder in folders:
        try:
            folder.rmdir()
        except OSError:
            return


def check_distinct(outputs, inputs=()) -> None:
    """Refuse, before any work, an output given twice (two names of one file included) or an
    output that would replace one of the inputs: `outputs` and `inputs` are paths (inputs
    that name no file, such as built-in meshes, are skipped)."""
    folders: dict[str, str] = {}  # a folder's real path, once per folder (frames share one)

    def real(path: Path) -> str:
        folder = str(path.parent)
        if folder not in folders:
            folders[folder] = os.path.realpath(folder)
        return os.path.join(folders[folder], path.name)

    seen: dict[str, Path] = {}
    for out in map(Path, outputs):
        key = real(out)
        if key in seen:
            same = "" if str(seen[key]) == str(out) else f" (as {seen[key]})"
            raise OutputError(f"{out}: given twice as an output{same}; each output needs its own file")
        seen[key] = out
    for given in (Path(i) for i in inputs if i is not None):
        with contextlib.suppress(OSError):
            key = os.path.realpath(given)  # an input that is a link: the file it names
            if given.is_file() and key in seen:
                raise OutputError(f"{seen[key]}: the output would overwrite the input {given}; write it elsewhere")


@contextlib.contextmanager
def suffix_lowered(tmp: Path):
    """For writers that pick their format by the suffix in lower case only (pyvista's mesh
    writers and screenshots): yield `tmp` with a lower-case suffix, and move what was written
    there over `tmp` when done; removed on any failure."""
    written = tmp.with_suffix(tmp.suffix.lower())
    if written == tmp:
        yield tmp
        return
    try:
        yield written
    except BaseException:
        if not _same_file(written, tmp):
            with contextlib.suppress(OSError):
                os.unlink(written)
        raise
    # on a case-insensitive file system the writer wrote tmp itself; a writer that made no file
    # leaves tmp empty, which atomic_output reports
    if written.exists() and not _same_file(written, tmp):
        os.replace(written, tmp)


def _same_file(a: Path, b: Path) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


def stale_temporaries(path) -> list[Path]:
    """Temporaries atomic_output left beside `path` when its writer was killed (SIGKILL, a lost
    machine) before it could remove them: the names temporary_name gives, any random tag."""
    path = Path(path)
    if not path.parent.is_dir():
        return []
    tail = f".part{path.suffix}"
    head = temporary_name(path.name, _name_max(path.parent))[:-(9 + len(tail))]  # less ".RANDOM.part.SUFFIX"
    return [p for p in path.parent.iterdir()
            if p.name.startswith(head + ".") and p.name.endswith(tail)
            and len(p.name) == len(head) + 9 + len(tail)
            and all(c in "0123456789abcdef" for c in p.name[len(head) + 1:len(head) + 9])]
