"""Loaders: one call, :func:`read`, for every cast file ctdkit knows.

Sea-Bird ``.cnv`` (:func:`read_cnv`), Argo / ctdkit CF / glider trajectory
netCDF (:func:`read_netcdf`), CSV and ``KEY = value``-headed text casts
(:func:`read_csv`), rLakeAnalyzer ``.wtr`` thermistor chains
(:func:`read_wtr`) and Sippican MK21 XBT files (:func:`read_edf`); gzip,
bzip2 and zip files are opened transparently.  :func:`write_netcdf` writes
the CF netCDF that :func:`read` reads back without loss.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from pathlib import Path
from typing import Literal

import xarray as xr

from ctdkit._validation import check_choice
from ctdkit.exceptions import FileFormatError
from ctdkit.io._common import PathLike, check_text, open_bytes
from ctdkit.io._finish import TIME_DIM, is_time_series, set_nominal_depth
from ctdkit.io.bottle import parse_btl, read_btl
from ctdkit.io.ios import parse_ios, read_ios
from ctdkit.io.netcdf import read_netcdf, write_netcdf
from ctdkit.io.rbr import read_rsk
from ctdkit.io.seabird import parse_cnv, read_cnv
from ctdkit.io.slocum import SLOCUM_EXTENSIONS, read_slocum
from ctdkit.io.text import parse_castaway, parse_csv, read_castaway, read_csv, read_edf, read_wtr

__all__ = [
    "FORMATS",
    "TIME_DIM",
    "detect_format",
    "is_time_series",
    "read",
    "read_stdin",
    "read_btl",
    "read_castaway",
    "read_cnv",
    "read_csv",
    "read_edf",
    "read_ios",
    "read_netcdf",
    "read_rsk",
    "read_slocum",
    "read_wtr",
    "write_netcdf",
]

Format = Literal["cnv", "netcdf", "csv", "wtr", "edf", "castaway", "btl", "slocum", "rsk", "ios"]
#: Formats :func:`read` knows (its ``format=`` choices).
FORMATS = ("cnv", "netcdf", "csv", "wtr", "edf", "castaway", "btl", "slocum", "rsk", "ios")


_BTL_HEADER = re.compile(r"^\s*Bottle\s+Date\b", flags=re.MULTILINE)


def detect_format(path: PathLike) -> str:
    """Format of ``path`` from its content (magic bytes, header), then its extension.

    Returns
    -------
    str
        One of :data:`FORMATS`.

    Raises
    ------
    FileNotFoundError
        If ``path`` does not exist.
    FileFormatError
        Empty, blank or binary non-netCDF file.
    """
    raw, name = open_bytes(path)
    return _detect(raw, name, path)


def _detect(raw: bytes, name: str, path: PathLike) -> str:
    if raw[:3] == b"CDF" or raw[:4] == b"\x89HDF":
        return "netcdf"
    ext = name.lower().rsplit(".", 1)[-1] if "." in name else ""
    if raw[:10] == b"dbd_label:" or ext in SLOCUM_EXTENSIONS:
        return "slocum"
    if raw[:16] == b"SQLite format 3\x00":
        return "rsk"
    check_text(raw, path)
    head = raw[:20000].decode("latin-1")
    ext = name.lower().rsplit(".", 1)[-1] if "." in name else ""
    first = next((line for line in head.splitlines() if line.strip()), "")
    if "*IOS HEADER VERSION" in head[:2000]:
        return "ios"
    if ext == "btl" or ("Bottle" in head and _BTL_HEADER.search(head)):
        return "btl"
    if "# name 0 =" in head or "*END*" in head or first.startswith(("* Sea-Bird", "*END*")):
        return "cnv"
    if first.startswith("% Device") or (first.startswith("% ") and "% Cast time" in head):
        return "castaway"
    if first.lstrip().startswith("// MK21") or ext == "edf":
        return "edf"
    if first.split("\t")[0].strip().lower() == "datetime" and "wtr_" in first.lower():
        return "wtr"
    if ext == "cnv" and first.startswith(("*", "#")):
        return "cnv"
    return "csv"


def read(
    path: PathLike,
    *,
    variables: Mapping[str, str] | None = None,
    latitude: float | None = None,
    format: Format | None = None,
    cache: PathLike | None = None,
    time_units: str | None = None,
    depth: float | None = None,
) -> xr.Dataset:
    r"""Read any cast file ctdkit supports into the ctdkit data model.

    Parameters
    ----------
    path : str or path-like
        The file, plain or ``.gz``/``.bz2``/``.zip`` compressed.
    variables : mapping, optional
        Canonical name -> column/variable name in the file, for names ctdkit
        does not recognise (the CLI's ``--var NAME=COLUMN``).
    latitude : float, optional
        Latitude [°N] for pressure -> depth; overrides the file's.  When the
        file has none and depth must come from pressure, a
        :class:`~ctdkit.exceptions.MissingLatitudeWarning` names the latitude
        assumed.
    format : str, optional
        One of :data:`FORMATS` ('cnv', 'btl', 'castaway', 'netcdf', 'csv', 'wtr', 'edf',
        'slocum', 'rsk', 'ios'): skip detection (:func:`detect_format`).
    cache : str or path-like, optional
        Slocum only: folder of ``.cac`` caches (default ``cac/`` beside or above).
    time_units : str, optional
        CSV only: unit of a numeric time column (``'unix'``, ``'datenum'``,
        ``'days since 2020-01-01'`` … see :func:`ctdkit.io.columns.numeric_time`).
    depth : float, optional
        Nominal depth [m, positive down] of a moored record (a time series):
        overrides the header's; a ``ValueError`` for a profile.

    Returns
    -------
    xarray.Dataset
        A raw cast (dim ``sample``), a stack ``(cast, sample)`` (Argo) or
        ``(cast, depth)`` (``.wtr``); a record with temperature but no depth
        or pressure (SBE 56, RBRsolo T) is a time series (dim ``time``, scalar
        ``depth`` coordinate, NaN when the file does not give it); see the user
        guide for each format.

    Raises
    ------
    FileNotFoundError
        If ``path`` does not exist.
    FileFormatError
        If the file cannot be read; the message names the file, the line or
        variable, and what was expected.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "cast.csv"
    >>> _ = p.write_text("Depth,Temp\n0,20.5\n1,20.1\n2,18.0\n")
    >>> ds = read(p)
    >>> ds["temperature"].values.tolist(), ds["depth"].values.tolist()
    ([20.5, 20.1, 18.0], [0.0, 1.0, 2.0])
    """
    ds = _read(path, variables, latitude, format, cache, time_units)
    if depth is not None:
        set_nominal_depth(ds, depth, "given by the caller (depth=)")
    return ds


def _read(
    path: PathLike,
    variables: Mapping[str, str] | None,
    latitude: float | None,
    format: Format | None,
    cache: PathLike | None,
    time_units: str | None,
) -> xr.Dataset:
    if format is not None:
        check_choice(format, "format", FORMATS)
    raw, name = open_bytes(path)
    fmt = format or _detect(raw, name, path)
    if fmt == "netcdf":
        return read_netcdf(path, variables=variables, latitude=latitude)
    if fmt == "slocum":
        return read_slocum(path, cache=cache, latitude=latitude)
    if fmt == "rsk":
        with open(path, "rb") as head:
            plain = head.read(16) == raw[:16]
        if not plain:
            raise FileFormatError(f"{path}: a compressed .rsk: decompress it first (SQLite)")
        return read_rsk(path, latitude=latitude)
    if fmt == "wtr":
        return read_wtr(path)
    if fmt == "edf":
        return read_edf(path)
    if format is not None:  # else _detect checked it
        check_text(raw, path)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        text = raw.decode("latin-1")
    if fmt == "cnv":
        return parse_cnv(text, path=path, variables=variables, latitude=latitude)
    if fmt == "ios":
        return parse_ios(text, path=path, latitude=latitude)
    if fmt == "btl":
        return parse_btl(text, path=path, variables=variables, latitude=latitude)
    if fmt == "castaway":
        return parse_castaway(text, path=path, variables=variables, latitude=latitude)
    return parse_csv(text, path=path, variables=variables, latitude=latitude, time_units=time_units)


def read_stdin(
    path: PathLike = "-",
    *,
    variables: Mapping[str, str] | None = None,
    latitude: float | None = None,
    format: Format | None = None,
    cache: PathLike | None = None,
    time_units: str | None = None,
    depth: float | None = None,
) -> xr.Dataset:
    """Read a cast file from standard input (the CLI's FILE ``-``); see :func:`read`.

    The bytes are spooled to a temporary file (netCDF and compressed input
    need random access), read with :func:`read` and the temporary file removed;
    ``source_file`` is ``'-'`` (standard input).
    """
    import shutil
    import sys
    import tempfile

    with tempfile.TemporaryDirectory(prefix="ctdkit-stdin-") as tmp:
        spool = Path(tmp) / "stdin"
        with spool.open("wb") as out:
            shutil.copyfileobj(sys.stdin.buffer, out)
        if spool.stat().st_size == 0:
            raise FileFormatError("-: standard input is empty; expected a cast file")
        try:
            ds = read(
                spool,
                variables=variables,
                latitude=latitude,
                format=format,
                cache=cache,
                time_units=time_units,
                depth=depth,
            )
        except FileFormatError as exc:  # name standard input, not the spool file
            raise FileFormatError(str(exc).replace(str(spool), str(path))) from None
        ds.load()
    ds.attrs["source_file"] = str(path)
    return ds
