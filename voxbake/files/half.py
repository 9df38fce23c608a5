"""Half floats: what 16 bits can hold."""

from __future__ import annotations

from voxbake.errors import ParameterError

HALF_MAX = 65504.0  # the largest finite half float


def check_half_range(what: str, max_abs: float) -> None:
    """Refuse values that half floats would store as inf (`what`: "grid 'density'" or the
    like; `max_abs`: the largest |value|)."""
    if not max_abs <= HALF_MAX:
        raise ParameterError(f"{what} holds values up to {max_abs:.6g}, past the largest half float "
                             f"({HALF_MAX:g}): write float32 (drop --half / half = false), or lower the amplitude")
