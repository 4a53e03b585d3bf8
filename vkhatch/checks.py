"""Argument checks for the public dataclasses: each returns the value normalized (plain
floats, tuples) or raises a one-line InputError naming the argument."""

from __future__ import annotations

import errno
import math
import numbers
import operator
import os

from vkhatch.errors import InputError


def real(name: str, value: object) -> float:
    """A real number (Python or NumPy; not a bool, not a string), as a float. NaN and
    infinities pass: the caller states the range it needs."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InputError(f"{name} must be a number, got {value!r}")
    return float(value)


def integer(name: str, value: object) -> int:
    """A whole number (Python or NumPy integer; not a bool, not a float)."""
    if isinstance(value, bool):
        raise InputError(f"{name} must be a whole number, got {value!r}")
    try:
        return operator.index(value)  # type: ignore[arg-type]
    except TypeError:
        raise InputError(f"{name} must be a whole number, got {value!r}") from None


def finite(name: str, value: object, low: float = -math.inf, high: float = math.inf) -> float:
    """A finite real number in [low, high]."""
    number = real(name, value)
    if not (math.isfinite(number) and low <= number <= high):
        where = "" if (low, high) == (-math.inf, math.inf) else f" in [{low:g}, {high:g}]"
        raise InputError(f"{name} must be a finite number{where}, got {value!r}")
    return number


def vector(name: str, value: object, length: int = 3) -> tuple[float, ...]:
    """`length` finite real numbers (a tuple, list or 1-D array), as a tuple of floats."""
    items = None
    if not isinstance(value, (str, bytes)):
        try:
            items = list(value)  # type: ignore[call-overload]
        except TypeError:
            pass
    if items is None or len(items) != length:
        raise InputError(f"{name} must be {length} finite numbers, got {value!r}")
    numbers_ = []
    for item in items:
        if isinstance(item, bool) or not isinstance(item, numbers.Real) or not math.isfinite(item):
            raise InputError(f"{name} must be {length} finite numbers, got {value!r}")
        numbers_.append(float(item))
    return tuple(numbers_)


def colour(name: str, value: object) -> tuple[float, float, float]:
    """Three numbers in [0, 1]."""
    try:
        rgb = vector(name, value, 3)
    except InputError:
        rgb = None
    if rgb is None or not all(0.0 <= c <= 1.0 for c in rgb):
        raise InputError(f"{name} must be three numbers in [0, 1], got {value!r}")
    return rgb  # type: ignore[return-value]


def flag(name: str, value: object) -> bool:
    """True or False (a NumPy bool too); not a number or a string."""
    if isinstance(value, bool) or type(value).__name__ == "bool_":
        return bool(value)
    raise InputError(f"{name} must be True or False, got {value!r}")


def choice(name: str, value: object, options: tuple[str, ...]) -> str:
    if not isinstance(value, str) or value not in options:
        raise InputError(f"{name} must be one of {', '.join(options)}, got {value!r}")
    return value


# The GPU draws in float32. World coordinates, sizes and distances are kept to WORLD_LIMIT in
# magnitude and objects to at least 1 / WORLD_LIMIT across: within that range every product
# the passes form (squared view-space distances, 1 / range^2) stays a normal float32, and a
# scene draws as the same scene at scale 1 (tests/test_fuzz.py).
WORLD_LIMIT = 1e15
FLOAT32_MAX = 3.4028234663852886e38


def positive(name: str, value: object) -> float:
    """A finite number above 0."""
    number = real(name, value)
    if not (math.isfinite(number) and number > 0):
        raise InputError(f"{name} must be a positive number, got {value!r}")
    return number


def world_vector(name: str, value: object) -> tuple[float, float, float]:
    """Three finite numbers of at most WORLD_LIMIT in magnitude (a world position)."""
    xyz = vector(name, value)
    largest = max(abs(v) for v in xyz)
    if largest > WORLD_LIMIT:
        raise InputError(f"{name} {largest:g} is beyond the ±{WORLD_LIMIT:g} world units the GPU draws in float32")
    return xyz  # type: ignore[return-value]


def world_length(name: str, value: object) -> float:
    """A world-space length: a number from 1 / WORLD_LIMIT to WORLD_LIMIT."""
    number = positive(name, value)
    if not 1.0 / WORLD_LIMIT <= number <= WORLD_LIMIT:
        raise InputError(
            f"{name} {number:g} is outside the {1.0 / WORLD_LIMIT:g} to {WORLD_LIMIT:g} world units "
            "the GPU draws in float32"
        )
    return number


def path_exists(path: str | os.PathLike, what: str) -> bool:
    """Whether `path` exists. A name the system cannot look up (too long, a NUL character) is
    refused in one line naming `what` and the path, not raised as an OSError or ValueError."""
    try:
        os.stat(path)
    except ValueError:
        raise InputError(f"{what} {os.fspath(path)!r} is not a usable path (it holds a NUL character)") from None
    except OSError as exc:
        if exc.errno in (errno.ENOENT, errno.ENOTDIR, errno.ELOOP):
            return False
        raise InputError(f"cannot look up {what} {os.fspath(path)!r}: {exc.strerror or exc}") from None
    return True
