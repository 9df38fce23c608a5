"""Arguments refused by name where numpy would fail on them deep inside (a zero voxel size,
0 bins, a string level, a NaN block size) instead of with voxbake's own error."""

from __future__ import annotations

import math
import os

import numpy as np

from voxbake.errors import ParameterError


def is_number(value) -> bool:
    """A finite real number, numpy's scalars too (bools are no numbers; an int past float64,
    10**400, is none either: math.isfinite raised OverflowError on it)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        return False
    try:
        return math.isfinite(value)
    except OverflowError:
        return False


def plain_python(value):
    """numpy's scalars and arrays as Python's numbers and lists, through nested dicts, lists and
    tuples (TOML and OpenVDB's metadata take no np.int64 or ndarray)."""
    if isinstance(value, dict):
        return {k: plain_python(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return type(value)(plain_python(v) for v in value)
    if isinstance(value, np.ndarray):
        return value.tolist()
    return value.item() if isinstance(value, np.generic) else value


def is_integer(value) -> bool:
    """An int or numpy integer, not a bool."""
    return isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))


def positive_number(name: str, value) -> float:
    """`value` as a finite float > 0."""
    return finite_number(name, value, positive=True)


def finite_number(name: str, value, positive: bool = False) -> float:
    """`value` (numpy's scalars too) as a finite float; with `positive`, > 0."""
    if not is_number(value) or (positive and not value > 0):
        raise ParameterError(f"{name} = {value!r} must be {'a positive number' if positive else 'a finite number'}")
    return float(value)


def whole_number(name: str, value, low: int, high: int) -> int:
    """An integer, or a float that is one (the synthesis options' sizes): `int(value)` of NaN or
    a string failed in Python's own words."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ParameterError(f"{name} = {value!r} must be a whole number in {low}..{high}")
    try:
        ok = float(value).is_integer() and low <= value <= high
    except OverflowError:
        ok = False
    if not ok:
        raise ParameterError(f"{name} = {value!r} must be a whole number in {low}..{high}")
    return int(value)


def integer_in(name: str, value, low: int, high: int) -> int:
    if not is_integer(value) or not low <= value <= high:
        raise ParameterError(f"{name} = {value!r} must be an integer in {low}..{high}")
    return int(value)


def real_field(name: str, values, dtype=np.float64, kinds: str = "biuf", error=ParameterError) -> np.ndarray:
    """`values` as an array of `dtype` (None: as given) from real numbers, of numpy's dtype
    `kinds` (strings, objects and complex, whose imaginary part would be dropped, refused as
    `error`); not copied where it is of `dtype` already."""
    try:
        a = np.asarray(values)
    except (TypeError, ValueError) as err:  # ragged lists and the like
        raise error(f"{name} must be an array of numbers ({err})") from None
    if a.dtype.kind not in kinds:
        raise error(f"{name} must be real numbers, got an array of {a.dtype}")
    return a if dtype is None else a.astype(dtype, copy=False)


def check_text_path(path: str, error=ParameterError) -> None:
    """Refuse (as `error`) a path the volume libraries cannot open: OpenVDB, OpenEXR, VTK and USD
    take their file names as UTF-8 text, and a name whose bytes are not UTF-8 in this locale
    (Python holds them as surrogate escapes) failed in them after the bake; nor text the file
    system's encoding cannot hold (an ASCII locale with UTF-8 mode off)."""
    try:
        path.encode("utf-8")
        os.fsencode(path)  # text an ASCII locale's file system cannot name (a preset's café.vdb)
    except UnicodeEncodeError:
        shown = path.encode("utf-8", "surrogateescape").decode("utf-8", "backslashreplace")
        raise error(f"{shown}: the name holds bytes that are not UTF-8 text here; OpenVDB, OpenEXR, VTK "
                    "and USD take UTF-8 file names: rename it, or run with a UTF-8 locale "
                    "(LANG=C.UTF-8 or PYTHONUTF8=1)") from None


def check_path(path, what: str = "a path", error=ParameterError):
    """`path` (a str or os.PathLike of one) as a Path; anything else refused as `error` (None
    failed in pathlib with a TypeError, a PathLike of bytes later in the libraries)."""
    from pathlib import Path

    if isinstance(path, bytes) or not isinstance(path, (str, os.PathLike)) or not isinstance(os.fspath(path), str):
        raise error(f"{what} must be a str or os.PathLike of one, got {type(path).__name__} {path!r}")
    return Path(path)
