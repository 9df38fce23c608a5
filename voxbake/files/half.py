"""Half floats: what 16 bits can hold."""

from __future__ import annotations

from voxbake.errors import ParameterError

HALF_MAX = 65504.0  # the largest finite half float
HALF_MIN_NORMAL = 2.0 ** -14  # the smallest normal half float; below it fewer bits, then 0


def check_half_range(what: str, max_abs: float) -> None:
    """Refuse values that half floats would store as inf, or a field whose every value lies
    below their normal range, kept as subnormals of a few bits or as zeros (`what`: "grid
    'density'" or the like; `max_abs`: the largest |value|; an all-zero field is exact)."""
    if not max_abs <= HALF_MAX:
        raise ParameterError(f"{what} holds values up to {max_abs:.6g}, past the largest half float "
                             f"({HALF_MAX:g}): write float32 (drop --half / half = false), or lower the amplitude")
    if 0 < max_abs < HALF_MIN_NORMAL:  # an amplitude of 1e-9 came out all zeros, exit 0
        raise ParameterError(f"{what} holds values up to {max_abs:.3g}, below the smallest normal half float "
                             f"({HALF_MIN_NORMAL:.3g}), which would keep them as zeros or subnormals of a few "
                             f"bits: write float32 (drop --half / half = false), or raise the amplitude")
