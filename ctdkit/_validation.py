"""Argument checking shared by all kernels (numpy only)."""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np

from ctdkit._typing import FloatArray, SeedLike

__all__ = [
    "as_float_array",
    "depth_and_values",
    "check_choice",
    "check_positive",
    "check_same_shape",
    "make_rng",
]


def as_float_array(
    value: Any, name: str, *, ndim: int | None = None, min_size: int = 0
) -> FloatArray:
    """Convert ``value`` to a float64 array, naming ``name`` in any error.

    Parameters
    ----------
    value : array_like
        Input values.
    name : str
        Name of the argument, used in error messages.
    ndim : int, optional
        Required number of dimensions.
    min_size : int, default 0
        Minimum number of elements along the last axis.

    Returns
    -------
    numpy.ndarray
        ``value`` as float64 (a copy only when needed).

    Raises
    ------
    TypeError
        If ``value`` cannot be interpreted as numbers.
    ValueError
        If the number of dimensions or size is wrong.

    Examples
    --------
    >>> as_float_array([1, 2, 3], "depth")
    array([1., 2., 3.])
    """
    if isinstance(value, (str, bytes)):
        raise TypeError(
            f"{name} must be numeric array_like; found {type(value).__name__} {value!r}"
        )
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise TypeError(
            f"{name} must be numeric array_like; found {type(value).__name__} ({exc})"
        ) from None
    if ndim is not None and arr.ndim != ndim:
        raise ValueError(f"{name} must be {ndim}-dimensional; found shape {arr.shape}")
    if min_size and (arr.ndim == 0 or arr.shape[-1] < min_size):
        raise ValueError(
            f"{name} needs at least {min_size} values along its last axis; found shape {arr.shape}"
        )
    return arr


def depth_and_values(
    depth: Any, values: Any, *, name: str = "temperature", min_size: int = 0
) -> tuple[FloatArray, FloatArray]:
    """Float arrays of ``depth`` broadcast to the shape of ``values`` (named ``name``).

    Examples
    --------
    >>> z, t = depth_and_values([0.0, 1.0], [[20.0, 19.0], [18.0, 17.0]])
    >>> z.shape
    (2, 2)
    """
    t = as_float_array(values, name, min_size=min_size)
    z = as_float_array(depth, "depth")
    try:
        z = np.broadcast_to(z, t.shape)
    except ValueError:
        raise ValueError(
            f"depth must broadcast to the shape of {name} {t.shape}; found {z.shape}"
        ) from None
    return z, t


def check_same_shape(**arrays: np.ndarray) -> None:
    """Raise ``ValueError`` unless all arrays have the same shape.

    Examples
    --------
    >>> import numpy as np
    >>> check_same_shape(depth=np.zeros(3), temperature=np.zeros(3))
    """
    shapes = {k: np.shape(v) for k, v in arrays.items()}
    if len(set(shapes.values())) > 1:
        found = " and ".join(f"{k} {s}" for k, s in shapes.items())
        raise ValueError(f"Shapes of {', '.join(shapes)} must match; found {found}")


def check_choice(value: Any, name: str, choices: Iterable[Any]) -> None:
    """Raise ``ValueError`` listing the valid ``choices`` when ``value`` is not one of them.

    Examples
    --------
    >>> check_choice("down", "leg", ("down", "up"))
    """
    choices = tuple(choices)
    if value not in choices:
        raise ValueError(
            f"{name} must be one of {', '.join(repr(c) for c in choices)}; found {value!r}"
        )


def check_positive(value: Any, name: str, *, allow_zero: bool = False) -> float:
    """Return ``value`` as float, raising ``ValueError`` unless it is finite and positive.

    A string or a bool is not a number (``TypeError``): ``float("1")`` and
    ``float(True)`` would pass a mistyped argument on silently.

    Examples
    --------
    >>> check_positive(1.5, "spacing")
    1.5
    >>> check_positive("1", "delay")
    Traceback (most recent call last):
    ...
    TypeError: delay must be a number; found '1'
    """
    if isinstance(value, (str, bytes, bool, np.bool_)):
        raise TypeError(f"{name} must be a number; found {value!r}")
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a number; found {value!r}") from None
    if not np.isfinite(x) or x < 0 or (x == 0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise ValueError(f"{name} must be finite and {bound}; found {value!r}")
    return x


def make_rng(rng: SeedLike) -> np.random.Generator:
    """Return a :class:`numpy.random.Generator` from a seed, a Generator or ``None``.

    Examples
    --------
    >>> int(make_rng(0).integers(10)) == int(make_rng(0).integers(10))
    True
    """
    if isinstance(rng, np.random.Generator):
        return rng
    if rng is None or isinstance(rng, (int, np.integer)):
        return np.random.default_rng(rng)
    raise TypeError(f"rng must be an int seed, a numpy Generator or None; found {rng!r}")
