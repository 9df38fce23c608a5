"""OpenCL platforms, device choice and the per-device runtime (context + queue).

The default device is PoCL's CPU device; ``device=`` / ``VOXBAKE_DEVICE`` picks any device by
its index in ``voxbake devices`` or by a case-insensitive substring of "platform: device".
Where several platforms match (two PoCL installs, say), the highest platform version wins,
never the first in the ICD's list.
"""

from __future__ import annotations

import dataclasses
import os
import re

import pyopencl as cl

from voxbake.errors import DeviceError, ParameterError
from voxbake.files.atomic import probe_folder

DEVICE_ENV = "VOXBAKE_DEVICE"


@dataclasses.dataclass(frozen=True)
class DeviceInfo:
    index: int
    platform: str
    platform_version: str
    name: str
    kind: str
    opencl_version: str
    driver_version: str
    compute_units: int
    global_memory_bytes: int
    max_alloc_bytes: int
    fp64: bool

    @property
    def label(self) -> str:
        return f"{self.platform}: {self.name}"


def _version_key(version: str) -> tuple[int, ...]:
    """Numbers of an OpenCL version string ("OpenCL 3.0 PoCL 3.1+debian ...") for ordering."""
    return tuple(int(n) for n in re.findall(r"\d+", version)[:6])


def _kind(device: cl.Device) -> str:
    t = device.type
    if t & cl.device_type.GPU:
        return "GPU"
    if t & cl.device_type.CPU:
        return "CPU"
    if t & cl.device_type.ACCELERATOR:
        return "accelerator"
    return "other"


def _platforms() -> list[cl.Platform]:
    # An empty POCL_CACHE_DIR means "unset" to every tool but PoCL, which aborts the process on
    # an assertion (pocl_cache_init_topdir) when it starts: it gets its default instead.
    if os.environ.get("POCL_CACHE_DIR") == "":
        del os.environ["POCL_CACHE_DIR"]
    try:
        platforms = cl.get_platforms()
    except cl.Error:
        platforms = []
    if not platforms:
        raise DeviceError("no OpenCL platform found: install an OpenCL driver "
                          "(on Debian: apt-get install pocl-opencl-icd ocl-icd-libopencl1)")
    # Highest version first within a name, so index order never depends on ICD file order.
    return sorted(platforms, key=lambda p: (p.name, tuple(-n for n in _version_key(p.version))))


def pocl_cache_hint() -> str:
    """PoCL offers no device, or fails every build, when it cannot make its kernel cache (a
    HOME that does not exist or is not ours, a POCL_CACHE_DIR that is a file): where it looks,
    when that is the cause ("" when the folder is usable)."""
    folder = os.environ.get("POCL_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"), "pocl")
    probe = folder
    while not os.path.exists(probe) and os.path.dirname(probe) != probe:
        probe = os.path.dirname(probe)
    if os.path.isdir(probe) and probe_folder(probe) is None:  # tried: os.access says yes to root
        return ""
    why = "is not writable" if os.path.isdir(probe) else "is not a folder"
    return (f" (PoCL, the CPU driver, cannot make its cache {folder}: {probe} {why}; "
            "set POCL_CACHE_DIR or XDG_CACHE_HOME to a writable folder)")


def _devices() -> list[tuple[cl.Platform, cl.Device]]:
    found = []
    for platform in _platforms():
        try:
            found.extend((platform, d) for d in platform.get_devices())
        except cl.Error:
            continue  # a platform with no usable device
    if not found:
        raise DeviceError("OpenCL platforms exist but none has a usable device" + pocl_cache_hint())
    return found


def list_devices() -> list[DeviceInfo]:
    """Every OpenCL device, in the order `voxbake devices` numbers them."""
    infos = []
    for index, (platform, device) in enumerate(_devices()):
        infos.append(DeviceInfo(
            index=index, platform=platform.name, platform_version=platform.version,
            name=device.name.strip(), kind=_kind(device), opencl_version=device.version,
            driver_version=device.driver_version, compute_units=device.max_compute_units,
            global_memory_bytes=device.global_mem_size, max_alloc_bytes=device.max_mem_alloc_size,
            fp64="cl_khr_fp64" in device.extensions or device.double_fp_config != 0))
    return infos


def _choose(spec: str | None) -> tuple[cl.Platform, cl.Device, int]:
    if spec is not None and spec.strip() == "":  # never the default: that is no device named at all
        raise DeviceError(f"device {spec!r} is empty: give a device index or part of its name ('voxbake "
                          "devices' lists them), or no device for the default")
    devices = _devices()
    indexed = list(enumerate(devices))
    if spec is None:
        pocl_cpu = [(i, (p, d)) for i, (p, d) in indexed
                    if "portable computing language" in p.name.lower() and _kind(d) == "CPU"]
        i, (p, d) = (pocl_cpu or indexed)[0]  # platforms are sorted highest version first
        return p, d, i
    spec = spec.strip()
    if spec.isdigit():
        i = int(spec)
        if i >= len(devices):
            raise DeviceError(f"no OpenCL device with index {i}; {_available(devices)}")
        return (*devices[i], i)
    needle = spec.lower()
    matches = [(i, (p, d)) for i, (p, d) in indexed if needle in f"{p.name}: {d.name}".lower()]
    if not matches:
        raise DeviceError(f"no OpenCL device matches {spec!r}; {_available(devices)}")
    i, (p, d) = matches[0]
    return p, d, i


def _available(devices) -> str:
    listed = ", ".join(f"{i}: {p.name.strip()}: {d.name.strip()}" for i, (p, d) in enumerate(devices))
    return f"available: {listed}"


class Runtime:
    """A context and in-order queue (with profiling) on one device."""

    def __init__(self, platform: cl.Platform, device: cl.Device, index: int):
        self.platform = platform
        self.device = device
        self.index = index
        self.context = cl.Context([device])
        self.queue = cl.CommandQueue(self.context, device,
                                     properties=cl.command_queue_properties.PROFILING_ENABLE)
        self._leaving: dict[int, Runtime | None] = {}

    @property
    def compute_units(self) -> int:
        return int(self.device.max_compute_units)

    def leaving_cores(self, cores: int = 1) -> Runtime | None:
        """This CPU device less `cores` compute units: a runtime of its own on a sub-device
        (an OpenCL partition by counts), whose kernels run on the other cores' threads, so that
        host work beside a bake (a frame's write) keeps its cores. Programs build for it from
        the driver's cache of this device's (PoCL: 0.08 s). None where the device is not a
        CPU, has no more than `cores` compute units, or cannot be partitioned. Made once."""
        if cores not in self._leaving:
            self._leaving[cores] = None
            if self.is_cpu and self.compute_units > cores:
                counts = cl.device_partition_property
                try:
                    sub = self.device.create_sub_devices(
                        [counts.BY_COUNTS, self.compute_units - cores, counts.BY_COUNTS_LIST_END])
                    if len(sub) == 1:
                        self._leaving[cores] = Runtime(self.platform, sub[0], self.index)
                except cl.Error:
                    pass  # a driver without partitions by counts, or one refusing a context on them
        return self._leaving[cores]

    def runtimes(self) -> list[Runtime]:
        """This runtime and the sub-device runtimes made from it."""
        return [self, *(r for r in self._leaving.values() if r is not None)]

    @property
    def label(self) -> str:
        return f"{self.platform.name}: {self.device.name.strip()}"

    @property
    def is_cpu(self) -> bool:
        return _kind(self.device) == "CPU"

    def __repr__(self) -> str:
        return f"Runtime({self.index}: {self.label})"


_runtimes: dict[int, Runtime] = {}


def given_runtime(runtime) -> Runtime:
    """A bake's `runtime=` argument: a Runtime, or None for the default device's."""
    if runtime is None:
        return get_runtime()
    if not isinstance(runtime, Runtime):  # a device name here failed later, as "no attribute 'device'"
        raise ParameterError(f"runtime = {runtime!r} must be a Runtime (voxbake.get_runtime(device)), or None")
    return runtime


def get_runtime(device: str | int | None = None) -> Runtime:
    """The shared runtime for a device spec (index, name substring, or None for the default,
    which reads VOXBAKE_DEVICE first). Raises DeviceError with one clear line."""
    # an exported but empty or blank $VOXBAKE_DEVICE means unset, as an empty variable does by
    # custom (and $DASK_SCHEDULER_ADDRESS); an empty device given here (--device "") names no
    # device and is refused by _choose
    spec = ((os.environ.get(DEVICE_ENV) or "").strip() or None) if device is None else str(device)
    platform, dev, index = _choose(spec)
    if index not in _runtimes:
        _runtimes[index] = Runtime(platform, dev, index)
    return _runtimes[index]


def finish_queues() -> None:
    """Wait for every kernel still running on the runtimes' queues. A signal stops the host
    while a kernel writes into a numpy array (USE_HOST_PTR); leaving then frees the array under
    the driver's threads, and the process ended with a segfault after its one-line message."""
    for runtime in [r for parent in list(_runtimes.values()) for r in parent.runtimes()]:
        try:
            runtime.queue.finish()
        except (Exception, KeyboardInterrupt):  # noqa: BLE001 - leaving anyway: a failing driver or
            pass                                # a second Ctrl-C must not hide the first signal
