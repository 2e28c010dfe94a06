"""Caps on the work one input or one option can ask for (documented, overridable).

A file or an option should never make ctdkit exhaust memory or run for ever: a
1 MB ``.gz`` that inflates to 10 GB, a 44 kB netCDF that declares 2e8 levels, a
CSV with a million columns, a replay of ``--duration inf`` or down to
``--z-bottom 1e9``.  Each cap below is checked before the work starts and
raises a :class:`~ctdkit.exceptions.LimitExceededError` naming the file or
option, the size found, the cap and how to raise it.

Every cap can be changed for the whole process, in Python
(``ctdkit.limits.LIMITS["max_samples"] = 10**8``) or with an environment
variable of the upper-case name prefixed by ``CTDKIT_``
(``CTDKIT_MAX_SAMPLES=100000000 ctdkit read big.nc``); the environment wins.

=========================  ===============  =====================================
cap                        default          what it bounds
=========================  ===============  =====================================
``max_input_bytes``        2 GiB            bytes read from one (inflated) file
``max_inflation_ratio``    50               inflated / compressed size of a
                                            ``.gz``/``.bz2``/``.zip`` beyond
                                            ``min_inflation_cap``
``min_inflation_cap``      64 MiB           inflated size always allowed
``max_samples``            50 000 000       samples (levels) along one dimension
``max_columns``            50 000           columns of a text table, variables
                                            of a netCDF file
``max_replay_steps``       50 000 000       ESC time steps (duration / dt)
``max_depth_m``            12 000 m         depth options (deepest ocean ≈ 11 km)
=========================  ===============  =====================================

Examples
--------
>>> from ctdkit.limits import get_limit
>>> get_limit("max_columns")
50000
"""

from __future__ import annotations

import os

from ctdkit.exceptions import CtdkitError, LimitExceededError

__all__ = ["DEFAULTS", "LIMITS", "check_limit", "get_limit", "inflation_cap"]

#: The documented defaults (see the table above).
DEFAULTS: dict[str, float] = {
    "max_input_bytes": 2 * 1024**3,
    "max_inflation_ratio": 50,
    "min_inflation_cap": 64 * 1024**2,
    "max_samples": 50_000_000,
    "max_columns": 50_000,
    "max_replay_steps": 50_000_000,
    "max_depth_m": 12_000.0,
}
#: The caps in force (change an entry to raise or lower a cap for this process).
LIMITS: dict[str, float] = dict(DEFAULTS)


def get_limit(name: str) -> float:
    """The cap ``name`` in force: ``$CTDKIT_<NAME>`` if set, else :data:`LIMITS`.

    Raises
    ------
    KeyError
        ``name`` is not one of :data:`DEFAULTS`.
    CtdkitError
        The environment variable is not a positive number (a ``ValueError``).
    """
    if name not in DEFAULTS:
        raise KeyError(f"unknown limit {name!r}; limits: {sorted(DEFAULTS)}")
    env = f"CTDKIT_{name.upper()}"
    text = os.environ.get(env)
    if text is None:
        return LIMITS[name]
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not value > 0 or value == float("inf"):
        # a CtdkitError, so that readers pass it on rather than blame the file being read
        raise CtdkitError(f"${env} must be a positive number; found {text!r}")
    return int(value) if value.is_integer() else value


def check_limit(name: str, value: float, what: str) -> None:
    """Raise :class:`LimitExceededError` if ``value`` exceeds the cap ``name``.

    ``what`` names the thing measured (file, option) for the message.

    Examples
    --------
    >>> check_limit("max_columns", 12, "cast.csv: columns")
    >>> check_limit("max_columns", 10**6, "cast.csv: columns")
    Traceback (most recent call last):
    ...
    ctdkit.exceptions.LimitExceededError: cast.csv: columns: 1000000 exceeds the cap ... = 50000 ...
    """
    cap = get_limit(name)
    if value > cap:
        raise LimitExceededError(
            f"{what}: {_fmt(value)} exceeds the cap {name} = {_fmt(cap)} (raise it with "
            f"CTDKIT_{name.upper()} or ctdkit.limits.LIMITS)"
        )


def inflation_cap(compressed_bytes: int) -> int:
    """Largest inflated size [bytes] allowed for a compressed file of ``compressed_bytes``.

    ``min(max_input_bytes, max(max_inflation_ratio × compressed, min_inflation_cap))``.

    Examples
    --------
    >>> inflation_cap(10 * 1024**2) // 1024**2
    500
    """
    ratio_cap = get_limit("max_inflation_ratio") * compressed_bytes
    return int(min(get_limit("max_input_bytes"), max(ratio_cap, get_limit("min_inflation_cap"))))


def _fmt(value: float) -> str:
    return str(int(value)) if float(value).is_integer() else f"{value:g}"
