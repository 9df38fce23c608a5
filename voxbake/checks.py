"""Arguments refused by name where numpy would fail on them deep inside (a zero voxel size,
0 bins, a string level, a NaN block size) instead of with voxbake's own error."""

from __future__ import annotations

import math

import numpy as np

from voxbake.errors import ParameterError


def positive_number(name: str, value) -> float:
    """`value` as a finite float > 0."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ParameterError(f"{name} = {value!r} must be a positive number")
    try:
        ok = math.isfinite(value) and value > 0
    except OverflowError:  # an int past float64
        ok = False
    if not ok:
        raise ParameterError(f"{name} = {value!r} must be a positive number")
    return float(value)


def finite_number(name: str, value) -> float:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ParameterError(f"{name} = {value!r} must be a finite number")
    try:
        ok = math.isfinite(value)
    except OverflowError:
        ok = False
    if not ok:
        raise ParameterError(f"{name} = {value!r} must be a finite number")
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
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)) or not low <= value <= high:
        raise ParameterError(f"{name} = {value!r} must be an integer in {low}..{high}")
    return int(value)


def real_field(name: str, values) -> np.ndarray:
    """`values` as a float64 array of real numbers (strings, objects and complex refused)."""
    try:
        a = np.asarray(values)
    except (TypeError, ValueError) as err:
        raise ParameterError(f"{name}: not an array of numbers ({err})") from None
    if a.dtype.kind not in "biuf":
        raise ParameterError(f"{name}: values of type {a.dtype} are not real numbers")
    return a.astype(np.float64)
