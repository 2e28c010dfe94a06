"""Fuzzing the readers with mutated real files (hypothesis, deterministic).

Real casts from ``../shared/data`` are mutated (byte flips, truncations, line
duplications and deletions, field shuffles, inserted tokens) and read with
:func:`ctdkit.read`.  The only acceptable outcomes are a Dataset that passes
:func:`ctdkit.validate_profile`, or a :class:`ctdkit.FileFormatError` /
:class:`ctdkit.CtdkitError` with a message naming the file.  Anything else
(IndexError, UnicodeError, zlib.error, a bare numpy ValueError, a numpy or
pandas warning …) is a bug.

The default run is a few seconds (``CTDKIT_FUZZ_EXAMPLES`` examples per
format, 60 by default); a long run::

    CTDKIT_FUZZ_EXAMPLES=5000 pytest tests/test_fuzz_readers.py
"""

from __future__ import annotations

import os
import struct
import warnings
from functools import cache
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import ctdkit
from ctdkit.exceptions import CtdkitError, CtdkitWarning
from ctdkit.io._common import open_bytes

EXAMPLES = int(os.environ.get("CTDKIT_FUZZ_EXAMPLES", "60"))
FUZZ = settings(
    max_examples=EXAMPLES,
    deadline=None,
    derandomize=True,  # the same examples on every run
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
    database=None,
)

SOURCES = {
    "cnv": ["ctd/ctd.cnv.gz", "ctd/sta0860.cnv", "ctd/SBE19plus.cnv", "ctd/d201211_0011.cnv.gz"],
    "csv": ["ctd/d200321-001.ctd.gz"],
    "other": ["lake/Sparkling.daily.wtr", "xbt/XBT.EDF"],
}
TOKENS = [b"nan", b"inf", b"-", b"1e400", b"\xe9", b",", b"  ", b"*END*", b"# name 0 = x: y", b"\t"]


@cache
def _source(shared: Path, rel: str) -> tuple[bytes, str]:
    raw, name = open_bytes(shared / rel)
    return raw, name


@st.composite
def mutations(draw, raw: bytes) -> bytes:
    """One mutation of ``raw``: flips, a cut, duplicated/deleted lines, shuffled fields, tokens."""
    lines = raw.split(b"\n")
    op = draw(st.sampled_from(["flip", "cut", "dup", "delete", "shuffle", "insert"]))
    if op == "flip":
        b = bytearray(raw)
        for _ in range(draw(st.integers(1, 16))):
            b[draw(st.integers(0, len(b) - 1))] = draw(st.integers(0, 255))
        return bytes(b)
    if op == "cut":
        return raw[: draw(st.integers(0, len(raw) - 1))]
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.integers(0, len(lines) - 1))
        if op == "dup":
            lines.insert(i, lines[i])
        elif op == "delete" and len(lines) > 1:
            del lines[i]
        elif op == "shuffle":
            sep = b"," if b"," in lines[i] else None
            fields = lines[i].split(sep)
            order = draw(st.permutations(range(len(fields))))
            lines[i] = (sep or b" ").join(fields[k] for k in order)
        elif op == "insert":
            j = draw(st.integers(0, len(lines[i])))
            lines[i] = lines[i][:j] + draw(st.sampled_from(TOKENS)) + lines[i][j:]
    return b"\n".join(lines)


def _read_must_not_crash(path: Path) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no warning leaks from numpy or pandas …
        warnings.simplefilter("ignore", CtdkitWarning)  # … ctdkit's own are expected here
        try:
            ds = ctdkit.read(path)
        except CtdkitError as exc:
            assert path.name in str(exc), f"message does not name the file: {exc}"
            return
    assert ds["temperature"].dtype == np.float64
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CtdkitWarning)
        ctdkit.validate_profile(ds)


def _fuzz(kind: str, shared: Path, tmp: Path, data) -> None:
    rel = data.draw(st.sampled_from(SOURCES[kind]), label="source")
    raw, name = _source(shared, rel)
    mutated = data.draw(mutations(raw), label="mutation")
    path = tmp / name
    path.write_bytes(mutated)
    _read_must_not_crash(path)


@pytest.mark.parametrize("kind", list(SOURCES))
@FUZZ
@given(data=st.data())
def test_mutated_real_files_give_a_cast_or_a_file_format_error(kind, shared_data, tmp_path, data):
    _fuzz(kind, shared_data, tmp_path, data)


# Regression cases found by fuzzing (each crashed before its fix).
REGRESSIONS = {
    "interval without a number": b"# interval = seconds: 0.&5\n",
    "start_time without '='": b"# start_time Jul 02 2019\n",
    "bad_flag without '='": b"# bad_flag -9.99e-29\n",
    "NMEA Latitude without '='": b"* NMEA Latitude 41 10.80 N\n",
    "NMEA UTC without '='": b"* NMEA UTC (Time) Jul 02 2019\n",
    "System UTC without '='": b"* System UTC Jul 02 2019\n",
}


@pytest.mark.parametrize("line", REGRESSIONS.values(), ids=list(REGRESSIONS))
def test_header_lines_without_values_are_ignored(tmp_path, line):
    p = tmp_path / "cast.cnv"
    p.write_bytes(
        line + b"# name 0 = depSM: Depth [salt water, m]\n"
        b"# name 1 = t090C: Temperature [ITS-90, deg C]\n*END*\n"
        b"      1.000    20.0000\n      2.000    19.0000\n"
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CtdkitWarning)
        assert ctdkit.read(p)["temperature"].values.tolist() == [20.0, 19.0]


def test_damaged_gzip_is_a_file_format_error(tmp_path):
    p = tmp_path / "cast.cnv.gz"
    p.write_bytes(b"\x1f\x8b\x08\x00" + bytes(range(64)))  # raised zlib.error before
    with pytest.raises(ctdkit.FileFormatError, match="cast.cnv.gz: damaged compressed file"):
        ctdkit.read(p)


# --------------------------------------------------------------------------- netCDF (issue #19)

#: netCDF sources: netCDF-3 Argo profiles, a netCDF-4 glider file, and (built at run
#: time) the ctdkit CF netCDF-4 of a real cast, with its ``ctdkit_encoded_attrs``.
NETCDF = ["argo/D4901079_007.nc", "argo/D4902337_219.nc", "glider/voto_nrt.nc", "ctdkit"]
NC_FUZZ = settings(FUZZ, max_examples=max(1, EXAMPLES // 2))


@cache
def _netcdf_source(shared: Path, rel: str) -> bytes:
    if rel != "ctdkit":
        return (shared / rel).read_bytes()
    import tempfile

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CtdkitWarning)
        ds = ctdkit.despike(ctdkit.read(shared / "ctd" / "SBE19plus.cnv"), max_dz=None)
    ds.attrs.update(flag=True, nothing=None, extra={"a": [1, 2]})
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "cast.nc"
        ctdkit.write_netcdf(ds, out)
        return out.read_bytes()


def _nc3_dimension_lengths(raw: bytes) -> list[int]:
    """Byte offsets of the dimension lengths in a classic (netCDF-3) header."""
    if raw[:3] != b"CDF" or raw[3] not in (1, 2):
        return []
    tag, n = struct.unpack(">II", raw[8:16])
    pos, offsets = 16, []
    if tag != 0x0A:
        return []
    for _ in range(n):
        (length,) = struct.unpack(">I", raw[pos : pos + 4])
        pos += 4 + (length + 3) // 4 * 4
        offsets.append(pos)
        pos += 4
    return offsets


@st.composite
def netcdf_mutations(draw, raw: bytes) -> bytes:
    """A truncation, byte flips (header or anywhere), a netCDF-3 dimension or record count."""
    b = bytearray(raw)
    dims = _nc3_dimension_lengths(raw)
    op = draw(st.sampled_from(["cut", "flip", "header", "dimension" if dims else "cut"]))
    if op == "cut":
        return raw[: draw(st.integers(0, len(raw) - 1))]
    if op == "dimension":
        at = draw(st.sampled_from([4, *dims]))  # offset 4: the number of records
        old = struct.unpack(">I", raw[at : at + 4])[0]
        new = draw(st.sampled_from([0, 1, old + 1, max(old - 1, 0), 2**31 - 1, 200_000_000]))
        b[at : at + 4] = struct.pack(">I", new)
        return bytes(b)
    top = min(len(b), 4096) if op == "header" else len(b)
    for _ in range(draw(st.integers(1, 16))):
        b[draw(st.integers(0, top - 1))] = draw(st.integers(0, 255))
    return bytes(b)


@NC_FUZZ
@given(data=st.data())
def test_mutated_netcdf_gives_a_cast_or_a_file_format_error(shared_data, tmp_path, data):
    rel = data.draw(st.sampled_from(NETCDF), label="source")
    mutated = data.draw(netcdf_mutations(_netcdf_source(shared_data, rel)), label="mutation")
    path = tmp_path / "mutated.nc"
    path.write_bytes(mutated)
    _read_must_not_crash(path)


ATTRIBUTE_MUTATIONS = st.sampled_from(
    [
        ("global", "ctdkit_encoded_attrs", "{not json"),
        ("global", "ctdkit_encoded_attrs", '["a", "list"]'),
        ("global", "ctdkit_encoded_attrs", '{"temperature:units": "json"}'),
        ("global", "ctdkit_encoded_attrs", '{"nosuch:x": "bool"}'),
        ("global", "ctdkit_encoded_attrs", '{":flag": "timestamp"}'),
        ("global", "ctdkit_format", "ctdkit-cf-0"),
        ("temperature", "units", "K"),
        ("temperature", "valid_min", 1e30),
        ("depth", "units", "furlongs"),
        ("qc_flag", "flag_values", "1 2 3"),
        ("qc_flag", "flag_masks", -1),
    ]
)


@NC_FUZZ
@given(mutation=ATTRIBUTE_MUTATIONS, drop=st.booleans())
def test_ctdkit_netcdf_with_mutated_attributes(shared_data, tmp_path, mutation, drop):
    import netCDF4

    path = tmp_path / "attrs.nc"
    path.write_bytes(_netcdf_source(shared_data, "ctdkit"))
    scope, name, value = mutation
    with netCDF4.Dataset(path, "a") as nc:
        target = nc if scope == "global" else nc.variables[scope]
        if drop and name in target.ncattrs():
            target.delncattr(name)
        else:
            target.setncattr(name, value)
    _read_must_not_crash(path)
