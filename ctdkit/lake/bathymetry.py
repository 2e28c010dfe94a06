"""rLakeAnalyzer ``.bth`` hypsography files: lake area against depth."""

from __future__ import annotations

import os
import warnings
from dataclasses import dataclass

import numpy as np

from ctdkit._typing import FloatArray
from ctdkit.exceptions import FileFormatError, ImplausibleValueWarning

__all__ = ["Bathymetry", "read_bth"]


@dataclass(frozen=True)
class Bathymetry:
    """Lake hypsography: ``area`` [m2] at each ``depth`` [m, positive down, increasing]."""

    depth: FloatArray
    area: FloatArray

    @property
    def surface_area(self) -> float:
        """Area at the shallowest depth [m2]."""
        return float(self.area[0])

    @property
    def max_depth(self) -> float:
        """Deepest depth of the hypsography [m]."""
        return float(self.depth[-1])


def read_bth(path: str | os.PathLike[str]) -> Bathymetry:
    r"""Read an rLakeAnalyzer ``.bth`` file (``load.bathy``): two comma-separated columns.

    Parameters
    ----------
    path : str or path-like
        A text file whose header names a depth column and an area column
        (``Bathymetry Depths,Bathymetry Areas`` or ``depths,areas``) and whose
        rows hold depth [m] and area [m2].

    Returns
    -------
    Bathymetry
        Depths sorted increasing, areas in m2.

    Raises
    ------
    FileNotFoundError
        If ``path`` does not exist.
    FileFormatError
        Not a regular file, no depth/area header, non-numeric rows, a negative
        area, repeated depths, or fewer than two rows.

    Warns
    -----
    ImplausibleValueWarning
        The area grows with depth somewhere (a basin's area shrinks with
        depth): most often rows whose depth and area columns were mixed up.

    Notes
    -----
    rLakeAnalyzer finds the columns by the words "depth" and "area" in the
    header (Read et al. 2011); so does this reader, so either order works.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "lake.bth"
    >>> _ = p.write_text("Bathymetry Depths,Bathymetry Areas\n0,1000\n5,400\n10,0\n")
    >>> bth = read_bth(p)
    >>> bth.depth.tolist(), bth.surface_area
    ([0.0, 5.0, 10.0], 1000.0)
    """
    from ctdkit._files import check_input_file

    check_input_file(
        path, "a bathymetry (.bth) file"
    )  # a missing file, a folder or a FIFO: one line naming it
    with open(path, encoding="utf-8-sig") as fh:
        lines = [line.strip() for line in fh if line.strip()]
    if not lines:
        raise FileFormatError(f"{path}: empty bathymetry file")
    header = [h.strip().strip('"').lower() for h in lines[0].split(",")]
    try:
        idepth = next(i for i, h in enumerate(header) if "depth" in h)
        iarea = next(i for i, h in enumerate(header) if "area" in h)
    except StopIteration:
        raise FileFormatError(
            f"{path}: header {lines[0][:80]!r} must name a depth and an area column "
            "(e.g. 'Bathymetry Depths,Bathymetry Areas')"
        ) from None
    rows = []
    for n, line in enumerate(lines[1:], start=2):
        cells = line.split(",")
        try:
            rows.append((float(cells[idepth]), float(cells[iarea])))
        except (ValueError, IndexError):
            raise FileFormatError(
                f"{path}: line {n}: expected depth,area numbers; found {line!r}"
            ) from None
    if len(rows) < 2:
        raise FileFormatError(f"{path}: a hypsography needs at least two rows; found {len(rows)}")
    table = np.array(sorted(rows))
    depth, area = table[:, 0], table[:, 1]
    if not np.all(np.isfinite(table)):
        raise FileFormatError(f"{path}: depths and areas must be finite")
    if np.any(area < 0):
        raise FileFormatError(f"{path}: negative area {area.min():g} m2")
    if np.any(np.diff(depth) == 0):
        raise FileFormatError(f"{path}: repeated depth in the hypsography")
    grows = np.flatnonzero(np.diff(area) > 0)
    if grows.size:
        i = int(grows[0])
        warnings.warn(
            f"{path}: the area grows with depth at {depth[i]:g}–{depth[i + 1]:g} m "
            f"({area[i]:g} → {area[i + 1]:g} m2; {grows.size} such step(s)); a lake's area "
            "shrinks with depth: check the depth and area columns",
            ImplausibleValueWarning,
            stacklevel=2,
        )
    return Bathymetry(depth=depth, area=area)
