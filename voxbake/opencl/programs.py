"""Building OpenCL programs from the .cl/.h files in voxbake/kernels.

A program is built once per context and kept in memory with its Kernel objects for the
process's life (an edit to the sources reaches the programs built after it, not those already
built); its binary
is also cached on disk (``$VOXBAKE_CACHE_DIR``, else ``$XDG_CACHE_HOME/voxbake``, else
``~/.cache/voxbake``) under a key of: every kernel source file, the entry file, the build
options, the device name and OpenCL and driver versions, the platform version and the
voxbake version.

PoCL keeps its own disk cache of built programs (``$POCL_CACHE_DIR``, else
``~/.cache/pocl``), keyed by the preprocessed source (so every included header) and the build
options, and it also caches each kernel's compiled work-group function. On PoCL voxbake
therefore stores no binary of its own: asking PoCL for one (CL_PROGRAM_BINARIES) compiles every
kernel of the program for a generic work-group size first, which cost 3.3 s of a 9 s cold build
of vb_bake.cl, and a second process then built the same program from PoCL's cache in 0.15 s
(measured in docs/performance.md).
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib.resources
import os
import sys
import tempfile
import warnings
from pathlib import Path

import pyopencl as cl

from voxbake.version import __version__
from voxbake.errors import KernelBuildError, OutputError
from voxbake.files.atomic import probe_folder
from voxbake.opencl.runtime import Runtime, pocl_cache_hint

CACHE_ENV = "VOXBAKE_CACHE_DIR"


def kernels_dir() -> Path:
    """The folder holding the kernel sources (a real folder: the package ships them as files)."""
    return Path(str(importlib.resources.files("voxbake.kernels")))


def cache_dir() -> Path:
    if os.environ.get(CACHE_ENV):
        return Path(os.environ[CACHE_ENV])
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "voxbake"


_digests: dict[tuple, bytes] = {}


def _sources_digest() -> bytes:
    """Digest of every kernel source, so an edit to any included header changes every key.
    Kept per listing of the sources' names, inodes, sizes and change and modification times
    (the change time moves even where a copy keeps the modification time): reading and hashing
    the 28 files for every key cost 1.8 ms of a 13.6 ms texture bake."""
    paths = sorted(p for p in kernels_dir().iterdir() if p.suffix in (".cl", ".h"))
    stamp = tuple((str(p), st.st_ino, st.st_size, st.st_mtime_ns, st.st_ctime_ns)
                  for p in paths for st in (p.stat(),))
    if stamp not in _digests:
        h = hashlib.sha256()
        for path in paths:
            h.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
        _digests[stamp] = h.digest()
    return _digests[stamp]


def build_options(defines: dict[str, str | None]) -> list[str]:
    """-D options for `defines` (None means a bare -DNAME), sorted so keys are stable."""
    return [f"-D{k}" if v is None else f"-D{k}={v}" for k, v in sorted(defines.items())]


class Program:
    """A built program and the kernels taken from it (each created once)."""

    def __init__(self, program: cl.Program, key: str, from_disk: bool):
        self.program = program
        self.key = key
        self.from_disk = from_disk
        self._kernels: dict[str, cl.Kernel] = {}
        self._names: set[str] | None = None

    def kernel(self, name: str) -> cl.Kernel:
        if name not in self._kernels:
            self._kernels[name] = cl.Kernel(self.program, name)
        return self._kernels[name]

    def has_kernel(self, name: str) -> bool:
        """Whether the program holds kernel `name` (some exist only for some builds and targets)."""
        if self._names is None:
            self._names = set(self.program.get_info(cl.program_info.KERNEL_NAMES).split(";"))
        return name in self._names


_programs: dict[tuple, Program] = {}


def program_key(runtime: Runtime, entry: str, options: list[str]) -> str:
    d, p = runtime.device, runtime.platform
    h = hashlib.sha256(_sources_digest())
    for part in (entry, " ".join(options), d.name, d.version, d.driver_version, p.name, p.version,
                 __version__):
        h.update(part.encode() + b"\0")
    return h.hexdigest()


def get_program(runtime: Runtime, entry: str, defines: dict[str, str | None]) -> Program:
    """The program `entry` (a .cl file in voxbake/kernels) built with `defines` for `runtime`."""
    options = build_options(defines)
    # the context itself (an id could be reused once it is freed), and the sources' folder: a
    # process keeps what it built from them, so an edit to them reaches only later builds
    memo = (runtime.context, str(kernels_dir()), entry, tuple(options))
    if memo not in _programs:
        _programs[memo] = _load_or_build(runtime, entry, options, program_key(runtime, entry, options))
    return _programs[memo]


def check_writable_cache(folder: Path, what: str, variable: str) -> None:
    """Refuse (OutputError) a cache `folder` where no file can be made: the folder or a file in
    it made and removed again. What is cached there (`what`) would be lost unsaid otherwise;
    `variable` names the setting that moves it."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
        reason = probe_folder(folder)
    except OSError as err:
        reason = err.strerror or str(err)
    if reason is not None:
        raise OutputError(f"cannot keep {what} in {folder} ({reason}): set {variable} to a writable folder")


def check_program_cache(runtime: Runtime) -> None:
    """Refuse a cache that `runtime`'s built programs cannot go into: PoCL's own (where it keeps
    them, driver_caches) or voxbake's (cache_dir)."""
    if driver_caches(runtime):
        hint = pocl_cache_hint()
        if hint:
            raise OutputError(f"cannot keep the built programs{hint}")
    else:
        check_writable_cache(cache_dir(), "the built programs", CACHE_ENV)


def driver_caches(runtime: Runtime) -> bool:
    """True when the driver keeps its own disk cache of built programs (PoCL, unless its
    kernel cache is switched off with POCL_KERNEL_CACHE=0), so voxbake stores no binaries."""
    return ("portable computing language" in runtime.platform.name.lower()
            and os.environ.get("POCL_KERNEL_CACHE", "1") != "0")


def _load_or_build(runtime: Runtime, entry: str, options: list[str], key: str) -> Program:
    include = ["-I", str(kernels_dir())]
    cached = cache_dir() / f"{key}.bin"
    ours = not driver_caches(runtime)
    if ours and cached.is_file():
        try:
            prg = cl.Program(runtime.context, [runtime.device], [cached.read_bytes()])
            prg.build(options=options + include)
            return Program(prg, key, from_disk=True)
        except (cl.Error, OSError):
            pass  # a stale or damaged cache entry: rebuild from source below
    source = (kernels_dir() / entry).read_text()
    try:
        with warnings.catch_warnings(), _compiler_output() as printed:
            warnings.simplefilter("ignore", cl.CompilerWarning)
            # cache_dir=False: our own cache (below) replaces pyopencl's, which would keep a second copy.
            prg = cl.Program(runtime.context, source).build(options=options + include, cache_dir=False)
    except cl.Error as err:
        # PoCL fails a build it cannot cache with no word of why: the likely cause first, the
        # compiler's own words after it (a real compile error on such a machine too)
        hint = pocl_cache_hint() if driver_caches(runtime) else ""
        extra = "".join(printed).strip()
        if hint and not extra:  # no compiler message: the cache is the cause, in one line
            raise KernelBuildError(f"building {entry} failed on {runtime.label}{hint}") from None
        raise KernelBuildError(f"building {entry} with {' '.join(options)} failed on "
                               f"{runtime.label}{hint}:\n{err}" + (f"\n{extra}" if extra else "")) from None
    if ours:
        _store(cached, prg.get_info(cl.program_info.BINARIES)[0])
    return Program(prg, key, from_disk=False)


@contextlib.contextmanager
def _compiler_output():
    """File descriptor 2 into a temporary file while the driver builds; yields a list that
    holds the text printed once the block is left. PoCL's compiler prints its diagnostics'
    summary straight to stderr: a signal in mid-build (LLVM's handler removes the output file
    it is writing, then passes the signal on) printed "1 error generated." beside the
    command's one line. A failed build's message carries what was printed; a successful
    one's (warnings only) is dropped."""
    printed: list[str] = []
    try:
        saved = os.dup(2)
    except OSError:  # no stderr to redirect: build as is
        yield printed
        return
    with tempfile.TemporaryFile() as capture:
        with contextlib.suppress(OSError, ValueError, AttributeError):
            sys.stderr.flush()
        os.dup2(capture.fileno(), 2)
        try:
            yield printed
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            capture.seek(0)
            printed.append(capture.read().decode(errors="replace"))


def _store(path: Path, binary: bytes) -> None:
    """Write a cache entry atomically; an unwritable cache only costs a rebuild next time."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".", suffix=".tmp")
        with os.fdopen(fd, "wb") as f:
            f.write(binary)
        os.replace(tmp, path)
    except OSError:
        pass
