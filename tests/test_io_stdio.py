"""Unix habits: FILE '-' is standard input, OUT '-' standard output, --format forces a reader."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CNV = "zoo/cnv/smhi_SBE09_1387_20200414_1152_77_10_0336.cnv"


def _cli(*args, stdin=b""):
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run(
        [sys.executable, "-m", "ctdkit", *map(str, args)],
        input=stdin,
        capture_output=True,
        env=env,
        timeout=120,
    )


def test_read_dash_reads_stdin_and_convert_dash_writes_netcdf_bytes(shared_data):
    raw = (shared_data / CNV).read_bytes()
    r = _cli("read", "-", "--json", stdin=raw)
    assert r.returncode == 0, r.stderr
    info = json.loads(r.stdout)
    assert info["samples"] == 143 and info["metadata"]["source_file"] == "-"
    r = _cli("convert", shared_data / CNV, "-")
    assert r.returncode == 0, r.stderr
    assert r.stdout[:4] == b"\x89HDF"  # netCDF-4 bytes, nothing else on stdout
    back = _cli("read", "-", "--json", stdin=r.stdout)
    assert json.loads(back.stdout)["samples"] == 143


def test_stdin_errors_name_standard_input_and_format_forces_a_reader(shared_data):
    r = _cli("read", "-", stdin=b"")
    assert r.returncode == 1 and b"-: standard input is empty" in r.stderr
    raw = (shared_data / CNV).read_bytes()
    r = _cli("read", "-", "--format", "csv", stdin=raw)  # forced: the CSV reader refuses it
    assert r.returncode == 1 and r.stderr.startswith(b"ctdkit read: error: -: line")
    r = _cli("read", "-", "--format", "cnv", "--json", stdin=raw)
    assert r.returncode == 0 and json.loads(r.stdout)["samples"] == 143
    r = _cli("read", shared_data / CNV, "--format", "nope")
    assert r.returncode == 1 and b"format" in r.stderr and b"cnv" in r.stderr
