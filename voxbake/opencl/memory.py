"""Memory checks made before a bake allocates anything."""

from __future__ import annotations

from voxbake.errors import GridTooLargeError
from voxbake.opencl.runtime import Runtime


def host_available_bytes() -> int | None:
    """MemAvailable from /proc/meminfo, or None where it cannot be read."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return None


def _gib(n: int) -> str:
    return f"{n / 2**30:.2f} GiB"


def check_dense_fits(runtime: Runtime, voxel_count: int, floats_per_voxel: int, what: str,
                     advice: str = "use a larger voxel size, or a sparse or streamed bake",
                     work: str = "a dense bake") -> None:
    """Refuse a dense bake (or other `work` on dense arrays) whose arrays do not fit the
    device's largest allocation, its memory, or the host's available memory, with the figures
    and `advice` (what to do instead)."""
    array_bytes = voxel_count * 4
    total = array_bytes * floats_per_voxel
    device = runtime.device
    limits = [("the device's largest buffer", device.max_mem_alloc_size, array_bytes * max(1, floats_per_voxel - 1)),
              ("device memory", device.global_mem_size, total)]
    host = host_available_bytes()
    if host is not None:
        limits.append(("available host memory", host, total))
    for name, limit, need in limits:
        if need > limit:
            raise GridTooLargeError(
                f"{what}: {work} of {voxel_count:,} voxels needs {_gib(need)}, more than "
                f"{name} ({_gib(limit)}); {advice}")


# An OpenVDB leaf holds 8^3 values and a 64-byte value mask, and its parents add about 1/64 more:
# measured 4.3 bytes per active float voxel for dense trees, so 1.1 x the values is a fair bound.
TREE_OVERHEAD = 1.1


def tree_bytes(active_voxels: int, floats_per_voxel: int) -> int:
    """Host memory of OpenVDB trees holding `active_voxels` voxels of `floats_per_voxel` floats
    (every channel together)."""
    return int(active_voxels * floats_per_voxel * 4 * TREE_OVERHEAD)


def check_host_fits(need: int, what: str, advice: str) -> None:
    """Refuse work whose host memory `need` (bytes) exceeds the available memory, with the
    figures and `advice`, before it starts."""
    host = host_available_bytes()
    if host is not None and need > host:
        raise GridTooLargeError(f"{what} needs about {_gib(need)}, more than the available host memory "
                                f"({_gib(host)}); {advice}")
