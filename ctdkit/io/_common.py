"""Helpers shared by the loaders: opening (compressed) files, numeric tables, names."""

from __future__ import annotations

import bz2
import gzip
import io
import os
import re
import unicodedata
import zipfile
import zlib
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ctdkit._files import check_input_file
from ctdkit.exceptions import CtdkitError, FileFormatError, LimitExceededError
from ctdkit.limits import check_limit, inflation_cap

__all__ = [
    "PathLike",
    "find_column",
    "normalize_name",
    "open_bytes",
    "parse_table",
    "read_text",
    "sanitize_name",
    "unique_name",
]

PathLike = str | os.PathLike

_COMPRESSED = (".gz", ".bz2", ".zip")


def open_bytes(path: PathLike) -> tuple[bytes, str]:
    """Read ``path`` and decompress gzip/bzip2/zip transparently (by magic bytes).

    Returns
    -------
    tuple of (bytes, str)
        The (decompressed) content and the name of the inner file, without the
        compression suffix (used to dispatch on the extension).

    Raises
    ------
    FileNotFoundError
        If ``path`` does not exist.
    IsADirectoryError
        If ``path`` is a folder.
    FileFormatError
        If the file is a damaged archive or a zip with no or several members,
        or not a regular file (FIFO, device).
    LimitExceededError
        If the file, or its inflated content, is larger than the caps of
        :mod:`ctdkit.limits` (``max_input_bytes``, ``max_inflation_ratio``).
    """
    p = Path(path)
    st = check_input_file(p)
    check_limit("max_input_bytes", st.st_size, f"{p}: file size [bytes]")
    raw = p.read_bytes()
    name = p.name
    try:
        if raw[:2] == b"\x1f\x8b":
            raw = _inflate(gzip.GzipFile(fileobj=io.BytesIO(raw)), len(raw), p)
        elif raw[:3] == b"BZh":
            raw = _inflate(bz2.BZ2File(io.BytesIO(raw)), len(raw), p)
        elif raw[:4] == b"PK\x03\x04":
            with zipfile.ZipFile(io.BytesIO(raw)) as zf:
                members = [m for m in zf.namelist() if not m.endswith("/")]
                if len(members) != 1:
                    raise FileFormatError(
                        f"{p}: expected a zip archive with exactly one file; found {members}"
                    )
                with zf.open(members[0]) as member:
                    raw = _inflate(member, len(raw), p)
                return raw, Path(members[0]).name
    except (OSError, EOFError, ValueError, zipfile.BadZipFile, zlib.error) as exc:
        if isinstance(exc, CtdkitError):
            raise
        raise FileFormatError(f"{p}: damaged compressed file ({exc})") from None
    if name.lower().endswith(_COMPRESSED):
        name = name[: name.rfind(".")]
    return raw, name


def _inflate(stream: Any, compressed: int, path: Path) -> bytes:
    """Read a decompressing ``stream`` up to :func:`ctdkit.limits.inflation_cap` bytes."""
    cap = inflation_cap(compressed)
    raw = stream.read(cap + 1)
    if len(raw) > cap:
        raise LimitExceededError(
            f"{path}: inflates to more than {cap} bytes from {compressed} compressed (a "
            f"decompression bomb?); the cap is min(max_input_bytes, max(max_inflation_ratio × "
            "compressed size, min_inflation_cap)): raise it with CTDKIT_MAX_INFLATION_RATIO or "
            "CTDKIT_MAX_INPUT_BYTES"
        )
    return raw


def read_text(path: PathLike) -> tuple[str, str]:
    """Read ``path`` as text (UTF-8, else latin-1), rejecting empty and binary files.

    Returns
    -------
    tuple of (str, str)
        The text and the inner file name (see :func:`open_bytes`).
    """
    raw, name = open_bytes(path)
    check_text(raw, path)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        text = raw.decode("latin-1")
    return text, name


#: Control bytes that do not occur in text (all below 32 but tab, newline, form feed, CR).
_CONTROLS = bytes(b for b in range(32) if b not in (9, 10, 12, 13))


def check_text(raw: bytes, path: PathLike) -> None:
    """Raise :class:`FileFormatError` for a zero-byte, blank or binary file."""
    if not raw:
        raise FileFormatError(f"{path}: empty file (0 bytes); expected a cast file")
    if not raw.strip():
        raise FileFormatError(f"{path}: file holds only whitespace; expected a cast file")
    head = raw[:4096]
    controls = len(head) - len(head.translate(None, _CONTROLS))  # counted in C
    if b"\x00" in head or controls > 0.05 * len(head):
        raise FileFormatError(
            f"{path}: binary content (not text); expected a text cast file or netCDF"
        )


_SAFE_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]*(?<!_)")


def sanitize_name(name: str) -> str:
    """An ASCII-safe variable name: accents stripped, other symbols become ``_``.

    Examples
    --------
    >>> sanitize_name("sigma-é00"), sanitize_name("c0S/m"), sanitize_name("1st")
    ('sigma_e00', 'c0S_m', 'v_1st')
    """
    if _SAFE_NAME.fullmatch(name):  # most names already are (t090C, scan, sal00)
        return name
    ascii_ = unicodedata.normalize("NFKD", name).encode("ascii", "ignore").decode("ascii")
    out = re.sub(r"[^A-Za-z0-9_]+", "_", ascii_).strip("_") or "var"
    return out if out[0].isalpha() else f"v_{out}"


def unique_name(name: str, taken: Iterable[str]) -> str:
    """``name``, or ``name_2``, ``name_3``… if already taken.

    Examples
    --------
    >>> unique_name("scan", {"scan"})
    'scan_2'
    """
    if not isinstance(taken, (set, frozenset, dict)):
        taken = set(taken)  # a set given is used as is: copying it made wide files quadratic
    if name not in taken:
        return name
    k = 2
    while f"{name}_{k}" in taken:
        k += 1
    return f"{name}_{k}"


def normalize_name(name: str) -> str:
    """Lower-case column name without units in brackets, for alias matching.

    Examples
    --------
    >>> normalize_name(" Depth (m) "), normalize_name("TEMP [degC]")
    ('depth', 'temp')
    """
    base = re.sub(r"[\(\[].*?[\)\]]", "", name).strip().lower()
    return re.sub(r"[\s\-]+", "_", base)


def find_column(
    columns: Sequence[str], aliases: Sequence[str], *, exclude: Iterable[str] = ()
) -> str | None:
    """First column whose normalized name equals one of ``aliases`` (in alias order).

    Examples
    --------
    >>> find_column(["Time", "DEPTH", "Temp"], ["temperature", "temp"])
    'Temp'
    """
    excluded = set(exclude)
    norm = {c: normalize_name(c) for c in columns if c not in excluded}
    for alias in aliases:
        for col, n in norm.items():
            if n == alias:
                return col
    return None


def resolve_mapping(
    variables: Mapping[str, str] | None, columns: Sequence[str], path: PathLike
) -> dict[str, str]:
    """Check a caller mapping canonical name -> column (case-insensitive column match)."""
    out: dict[str, str] = {}
    lower = {c.lower(): c for c in columns}
    for canonical, column in (variables or {}).items():
        found = column if column in columns else lower.get(str(column).lower())
        if found is None:
            raise FileFormatError(
                f"{path}: variables={{{canonical!r}: {column!r}}}: no column {column!r}; "
                f"columns found: {list(columns)}"
            )
        out[str(canonical)] = found
    return out


_FIXED_WIDTH = 11


def parse_table(
    lines: Sequence[str],
    line_numbers: Sequence[int] | np.ndarray,
    ncols: int,
    *,
    path: PathLike,
    sep: str | None = None,
    fixed_width: int | None = None,
    na_values: Iterable[str] = (),
) -> np.ndarray:
    """Parse data lines into a float array of shape ``(len(lines), ncols)``.

    Parameters
    ----------
    lines : sequence of str
        The data lines (no header).
    line_numbers : sequence of int
        1-based line number of each line in the file (for error messages).
    ncols : int
        Expected number of fields per line.
    path : str or path
        File name for error messages.
    sep : str, optional
        Field separator; default any whitespace.
    fixed_width : int, optional
        Width of fixed-width fields (Sea-Bird writes 11 characters) used for
        lines whose fields run together.
    na_values : iterable of str
        Tokens read as NaN (e.g. ``'NA'``, ``''``).

    Raises
    ------
    FileFormatError
        Inconsistent field counts or non-numeric values, naming the line.
    LimitExceededError
        More than ``max_columns`` columns (:mod:`ctdkit.limits`).
    """
    check_limit("max_columns", ncols, f"{path}: columns")
    if not na_values and lines:
        # Fast path (numpy's C parser); any irregularity falls through to the checks below.
        try:
            fast = np.loadtxt(
                io.StringIO("\n".join(lines)),
                delimiter=sep,
                comments=None,
                ndmin=2,
                dtype=np.float64,
            )
        except ValueError:
            fast = None
        if fast is not None and fast.shape == (len(lines), ncols):
            return fast
        if fixed_width:
            mixed = _fast_except_broken(lines, ncols, sep, fixed_width)
            if mixed is not None:
                return mixed
    if sep is None:
        tokens = [line.split() for line in lines]
    else:
        tokens = [[t.strip() for t in line.split(sep)] for line in lines]
    counts = np.fromiter((len(t) for t in tokens), dtype=np.int64, count=len(tokens))
    for i in np.flatnonzero(counts != ncols):
        fields = _split_fixed(lines[i], ncols, fixed_width) if fixed_width else None
        if fields is None:
            raise FileFormatError(
                f"{path}: line {line_numbers[i]}: found {counts[i]} fields, expected {ncols} "
                f"(inconsistent column count)"
            )
        tokens[i] = fields
    flat = [tok for row in tokens for tok in row]
    na = set(na_values)
    if na:
        flat = ["nan" if tok in na else tok for tok in flat]
    try:
        values = np.array(flat, dtype=np.float64)
    except ValueError:
        for i, row in enumerate(tokens):
            for j, tok in enumerate(row):
                if tok in na:
                    continue
                try:
                    float(tok)
                except ValueError:
                    raise FileFormatError(
                        f"{path}: line {line_numbers[i]}, field {j + 1}: non-numeric value "
                        f"{tok!r}; expected a number"
                    ) from None
        raise  # pragma: no cover - np.array and float() agree
    return values.reshape(len(lines), ncols)


def _fast_except_broken(
    lines: Sequence[str], ncols: int, sep: str | None, width: int
) -> np.ndarray | None:
    """Parse regular lines with numpy's C parser and split only the broken ones at the width.

    Lines with another field count (fields that run together, e.g.
    ``13.5181-218.764914``) are split at the fixed width; None when any line
    still fails, so that the caller's checked path names it.
    """
    counts = np.fromiter((len(line.split(sep)) for line in lines), np.int64, len(lines))
    broken = np.flatnonzero(counts != ncols)
    if broken.size == 0 or broken.size > len(lines) // 2:
        return None
    good = np.ones(len(lines), dtype=bool)
    good[broken] = False
    out = np.empty((len(lines), ncols))
    try:
        body = np.loadtxt(
            io.StringIO("\n".join(line for line, ok in zip(lines, good, strict=True) if ok)),
            delimiter=sep,
            comments=None,
            ndmin=2,
            dtype=np.float64,
        )
    except ValueError:
        return None
    if body.shape != (int(good.sum()), ncols):
        return None
    out[good] = body
    for i in broken:
        fields = _split_fixed(lines[i], ncols, width)
        if fields is None:
            return None
        out[i] = [float(f) for f in fields]
    return out


def _split_fixed(line: str, ncols: int, width: int | None) -> list[str] | None:
    body = line.rstrip("\r\n")
    if width is None or len(body.rstrip()) > ncols * width or len(body) < (ncols - 1) * width:
        return None
    fields = [body[k * width : (k + 1) * width].strip() for k in range(ncols)]
    if any(not f for f in fields):
        return None
    try:
        [float(f) for f in fields]
    except ValueError:
        return None
    return fields


def as_attr_value(value: Any) -> Any:
    """Plain Python scalar for metadata attributes (numpy scalars unwrapped)."""
    if isinstance(value, np.generic):
        return value.item()
    return value
