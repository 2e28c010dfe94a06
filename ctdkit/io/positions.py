"""Positions and times written as text in cast headers (shared by the text loaders)."""

from __future__ import annotations

import math
import re

__all__ = ["parse_lat_lon", "valid_position"]


def parse_lat_lon(text: str, positive: str, negative: str) -> float | None:
    """Decimal degrees from a header position, or None when it cannot be read.

    Parameters
    ----------
    text : str
        '39 16.23 N', 'N44 41.056', 'w63 38.633', '21;28;17.89 N', '-44.5' …
    positive, negative : str
        Hemisphere letters: ``"N", "S"`` for latitude, ``"E", "W"`` for longitude.

    Returns
    -------
    float or None
        Degrees (negative south/west); None for an empty, unreadable or
        out-of-range value (latitude beyond ±90°, longitude beyond ±360°) — never ``''``.

    Examples
    --------
    >>> parse_lat_lon("39 16.23 N", "N", "S"), parse_lat_lon("w63 30", "E", "W")
    (39.2705, -63.5)
    >>> parse_lat_lon("", "N", "S") is None
    True
    """
    t = str(text).strip().upper()
    hemi = re.findall(r"[NSEW]", t)
    nums = re.findall(r"[-+]?\d+(?:\.\d+)?", t)
    if not nums or len(nums) > 3 or (hemi and hemi[0] not in positive + negative):
        return None
    parts = [float(x) for x in nums]
    value = abs(parts[0]) + sum(p / 60**k for k, p in enumerate(parts[1:], start=1))
    if parts[0] < 0 or t.lstrip().startswith("-") or (hemi and hemi[0] in negative):
        value = -value
    limit = 90.0 if positive == "N" else 360.0
    return value if valid_position(value, limit) else None


def valid_position(value: float | None, limit: float) -> bool:
    """True for a finite value within ±``limit`` degrees."""
    return value is not None and math.isfinite(value) and abs(value) <= limit
