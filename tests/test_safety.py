"""Issue #19: never overwrite or lose data, never read outside a file, bound every resource.

Each case of the issue is here, through the API and the command line (in process
with :func:`ctdkit.cli.main`, so the whole file runs in a few seconds), plus a
fault-injection test of the atomic write.  The caps are lowered with
``monkeypatch`` where a real-size case would be slow.
"""

from __future__ import annotations

import errno
import gzip
import json
import os
import re
import threading
import warnings
from pathlib import Path

import h5py
import netCDF4
import numpy as np
import pytest
import xarray as xr

import ctdkit
from ctdkit import _files, limits
from ctdkit.cli import main
from ctdkit.exceptions import (
    FileFormatError,
    LimitExceededError,
    OutputExistsError,
    UnsafeFileError,
    WriteError,
)

pytestmark = pytest.mark.filterwarnings("ignore::ctdkit.exceptions.CtdkitWarning")

CNV = (
    b"# name 0 = depSM: Depth [salt water, m]\n"
    b"# name 1 = t090C: Temperature [ITS-90, deg C]\n*END*\n"
    b"      1.000    20.0000\n      2.000    19.0000\n      3.000    15.0000\n"
)


def cli(capsys, *args):
    """(status, stdout, stderr) of ``ctdkit ARGS``; a usage error gives status 2."""
    try:
        status = main([str(a) for a in args])
    except SystemExit as exc:
        status = exc.code
    out = capsys.readouterr()
    return status, out.out, out.err


def one_line_error(err: str, *needles: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    for n in needles:
        assert n in lines[0], lines[0]
    return lines[0]


@pytest.fixture
def cast(tmp_path) -> Path:
    p = tmp_path / "cast.cnv"
    p.write_bytes(CNV)
    return p


def _profile() -> xr.Dataset:
    return ctdkit.make_profile(depth=[0.0, 1.0, 2.0], temperature=[10.0, 9.0, 8.0])


# --------------------------------------------------------------------------- 1. overwrite


def test_write_netcdf_refuses_an_existing_file_unless_overwrite(tmp_path):
    out = tmp_path / "cast.nc"
    ctdkit.write_netcdf(_profile(), out)
    before = out.read_bytes()
    with pytest.raises(OutputExistsError, match=r"cast.nc exists; pass --overwrite"):
        ctdkit.write_netcdf(_profile(), out)
    assert out.read_bytes() == before
    ds = _profile().assign_attrs(note="second")
    ctdkit.write_netcdf(ds, out, overwrite=True)
    assert ctdkit.read(out).attrs["note"] == "second"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cast.nc"]  # no temporary left


def test_write_netcdf_never_replaces_its_input(cast, tmp_path):
    ds = ctdkit.read(cast)  # source_file = cast
    for target in (cast, tmp_path / "link.cnv"):
        if target != cast:
            os.link(cast, target)  # another name, the same inode
        with pytest.raises(OutputExistsError, match=r"is the input .*cast.cnv \(the same file\)"):
            ctdkit.write_netcdf(ds, target, overwrite=True)
    with pytest.raises(OutputExistsError, match="the same file"):
        ctdkit.write_netcdf(_profile(), cast, overwrite=True, inputs=[cast])
    assert cast.read_bytes() == CNV


def test_cli_convert_onto_its_input_exits_1_naming_both(capsys, cast):
    status, out, err = cli(capsys, "convert", cast, cast)
    assert status == 1 and out == ""
    one_line_error(err, f"output {cast}", f"the input {cast}")
    status, _, err = cli(capsys, "convert", cast, cast, "--overwrite")
    assert status == 1 and "the same file" in err
    assert cast.read_bytes() == CNV  # the raw cast is untouched


def test_cli_writers_refuse_existing_outputs(capsys, cast, tmp_path):
    out = tmp_path / "old.nc"
    out.write_bytes(b"precious")
    table = tmp_path / "table.csv"
    table.write_bytes(b"precious")
    runs = [
        ("convert", cast, out),
        ("qc", cast, "--out", out),
        ("fit", cast, "--out", out),
        ("replay", "--profile", "tanh", "--duration", "5", "--dt", "0.01", "--out", out),
        ("compare", "--profile", "tanh", "--duration", "5", "--out", table),
    ]
    for argv in runs:
        status, stdout, err = cli(capsys, *argv)
        assert status == 1 and stdout == "", argv
        one_line_error(err, "exists; pass --overwrite")
    assert out.read_bytes() == b"precious" and table.read_bytes() == b"precious"
    status, _, err = cli(capsys, "convert", cast, out, "--overwrite")
    assert status == 0, err
    assert ctdkit.read(out)["temperature"].values.tolist() == [20.0, 19.0, 15.0]


def test_cli_reproduce_refuses_an_earlier_report(capsys, tmp_path):
    (tmp_path / "REPORT.md").write_text("earlier run")
    status, _, err = cli(capsys, "reproduce", "--out", tmp_path, "--only", "chapter4")
    assert status == 1
    one_line_error(err, "REPORT.md exists")
    assert (tmp_path / "REPORT.md").read_text() == "earlier run"


def test_reproduce_out_that_is_a_file_is_one_line(capsys, tmp_path):
    """``reproduce --out FILE``: was a raw ``[Errno 17] File exists``; now names the file."""
    report = tmp_path / "report"
    report.write_text("a file, not a folder")
    status, stdout, err = cli(capsys, "reproduce", "--out", report, "--only", "chapter4")
    assert status == 1 and stdout == ""
    one_line_error(err, f"output folder {report} is a file; expected a folder")
    assert "Errno" not in err
    status, _, err = cli(capsys, "reproduce", "--out", report / "sub", "--only", "chapter4")
    assert status == 1
    one_line_error(err, f"cannot create folder {report / 'sub'}", f"{report} is a file")
    assert report.read_text() == "a file, not a folder"
    with pytest.raises(OutputExistsError, match="is a file"):
        ctdkit.thesis.reproduce(report, only="chapter4", progress=False)


def test_cli_replay_and_compare_write_with_overwrite(capsys, tmp_path):
    out, table = tmp_path / "series.nc", tmp_path / "t.md"
    for _ in range(2):  # the second run replaces the first
        status, _, err = cli(
            capsys, "replay", "--profile", "tanh", "--duration", "2", "--dt", "0.01",
            "--out", out, "--overwrite", "--json",
        )  # fmt: skip
        assert status == 0, err
        status, _, err = cli(
            capsys, "compare", "--profile", "tanh", "--duration", "2", "--trackers", "esc",
            "--out", table, "--overwrite", "--json",
        )  # fmt: skip
        assert status == 0, err
    assert xr.open_dataset(out).sizes and "esc" in table.read_text()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["series.nc", "t.md"]


# --------------------------------------------------------------------------- 4. atomic writes


class Boom(OSError):
    pass


def _half_then_fail(code: int):
    def write(tmp: Path) -> None:
        tmp.write_bytes(b"half of a file")
        raise OSError(code, os.strerror(code))

    return write


@pytest.mark.parametrize(
    ("code", "reason"),
    [
        (errno.ENOSPC, "disk full"),
        (errno.EACCES, "no permission to write in folder"),
        (errno.EROFS, "read-only file system"),
    ],
)
def test_a_write_failing_half_way_leaves_the_old_file_and_says_why(tmp_path, code, reason):
    out = tmp_path / "cast.nc"
    out.write_bytes(b"old complete file")
    with pytest.raises(WriteError) as exc:
        _files.write_atomic(out, _half_then_fail(code), overwrite=True)
    msg = str(exc.value)
    assert msg.startswith(f"cannot write {out}: {reason}") and "the old file is kept" in msg
    assert exc.value.errno == code and "\n" not in msg
    assert out.read_bytes() == b"old complete file"
    assert [p.name for p in tmp_path.iterdir()] == ["cast.nc"]  # the temporary is removed


def test_a_failed_new_file_leaves_nothing(tmp_path):
    out = tmp_path / "new.nc"
    with pytest.raises(WriteError, match="disk full.*nothing was written"):
        _files.write_atomic(out, _half_then_fail(errno.ENOSPC))
    assert list(tmp_path.iterdir()) == []


def test_netcdf_hdf_error_on_a_full_disk_is_named(tmp_path, monkeypatch):
    """The netCDF library reports a full disk as ``RuntimeError: NetCDF: HDF error``."""
    out = tmp_path / "cast.nc"
    ctdkit.write_netcdf(_profile(), out)
    before = out.read_bytes()

    def failing_to_netcdf(self, path, *a, **k):
        Path(path).write_bytes(b"\x89HDF partial")
        raise RuntimeError("NetCDF: HDF error")

    class Full:
        f_bavail, f_frsize = 0, 4096

    monkeypatch.setattr(xr.Dataset, "to_netcdf", failing_to_netcdf)
    monkeypatch.setattr(os, "statvfs", lambda p: Full())
    with pytest.raises(WriteError, match="disk full") as exc:
        ctdkit.write_netcdf(_profile(), out, overwrite=True)
    assert exc.value.errno == errno.ENOSPC
    assert out.read_bytes() == before and len(list(tmp_path.iterdir())) == 1


def test_data_errors_of_the_writer_propagate_unchanged(tmp_path):
    out = tmp_path / "x.nc"
    with pytest.raises(TypeError, match="attribute 'bad'"):
        ctdkit.write_netcdf(_profile().assign_attrs(bad=object()), out)
    assert list(tmp_path.iterdir()) == []


def test_missing_folder_is_named_as_such_not_permission(capsys, cast, tmp_path, monkeypatch):
    out = tmp_path / "no" / "such" / "out.nc"
    with pytest.raises(WriteError, match=r"folder .*no/such does not exist") as exc:
        ctdkit.write_netcdf(_profile(), out)
    assert exc.value.errno == errno.ENOENT
    status, _, err = cli(capsys, "convert", cast, out)
    assert status == 1
    one_line_error(err, "does not exist")
    monkeypatch.setattr(os, "access", lambda p, mode: False)  # as non-root without write rights
    with pytest.raises(WriteError, match="no permission to write in folder"):
        ctdkit.write_netcdf(_profile(), tmp_path / "out.nc")


@pytest.mark.parametrize("round_", range(10))
def test_concurrent_writers_leave_one_complete_file(tmp_path, round_):
    # ten rounds: without write_netcdf's WRITE_LOCK, netCDF-C crashed the process
    # (segfault) within a few dozen rounds of four threads
    out = tmp_path / "shared.nc"
    gate = threading.Barrier(4)
    errors: list[BaseException] = []

    def writer(k: int) -> None:
        ds = _profile().assign_attrs(writer=k)
        gate.wait()
        try:
            ctdkit.write_netcdf(ds, out, overwrite=True)
        except BaseException as exc:  # pragma: no cover - reported below
            errors.append(exc)

    threads = [threading.Thread(target=writer, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    assert ctdkit.read(out).attrs["writer"] in range(4)
    assert [p.name for p in tmp_path.iterdir()] == ["shared.nc"]


def test_without_overwrite_a_file_appearing_meanwhile_is_not_replaced(tmp_path):
    out = tmp_path / "x.txt"

    def write(tmp: Path) -> None:
        tmp.write_text("mine")
        out.write_text("someone else's")  # another process got there first

    with pytest.raises(OutputExistsError, match="created by another process"):
        _files.write_atomic(out, write)
    assert out.read_text() == "someone else's" and len(list(tmp_path.iterdir())) == 1


def test_permissions_of_a_replaced_file_are_kept(tmp_path):
    out = tmp_path / "x.txt"
    out.write_text("old")
    out.chmod(0o640)
    _files.write_text_atomic(out, "new", overwrite=True)
    assert out.read_text() == "new" and (out.stat().st_mode & 0o777) == 0o640


# --------------------------------------------------------------------------- 3. inside the file


def _h5(path: Path, make) -> Path:
    with h5py.File(path, "w") as f:
        f.create_dataset("depth", data=np.arange(5.0))
        make(f)
    return path


UNSAFE = {
    "external storage": (
        lambda f: f.create_dataset(
            "temperature", shape=(5,), dtype="u1", external=[("/etc/passwd", 0, 5)]
        ),
        r"variable 'temperature' has external storage in \['/etc/passwd'\]",
    ),
    "external link": (
        lambda f: f.__setitem__("temperature", h5py.ExternalLink("/etc/other.h5", "/t")),
        r"'temperature' is an external link to /etc/other.h5:/t",
    ),
    "user-defined filter": (
        lambda f: f.create_dataset(
            "temperature",
            data=np.arange(5.0),
            chunks=(5,),
            compression=32015,  # zstd: a plugin library
            allow_unknown_filter=True,
        ),
        r"variable 'temperature' needs the user-defined HDF5 filter 32015",
    ),
    "virtual dataset": (
        lambda f: f.create_virtual_dataset("temperature", _layout(), fillvalue=0.0),
        r"variable 'temperature' is a virtual dataset mapped onto \['/etc/data.h5'\]",
    ),
}


def _layout():
    layout = h5py.VirtualLayout(shape=(5,), dtype="f8")
    layout[:] = h5py.VirtualSource("/etc/data.h5", "t", shape=(5,))
    return layout


@pytest.mark.parametrize("case", list(UNSAFE))
def test_netcdf4_reaching_outside_itself_is_refused(capsys, tmp_path, case):
    make, msg = UNSAFE[case]
    path = _h5(tmp_path / "crafted.nc", make)
    with pytest.raises(UnsafeFileError, match=msg):
        ctdkit.read(path)
    status, _, err = cli(capsys, "convert", path, tmp_path / "out.nc")
    assert status == 1 and not (tmp_path / "out.nc").exists()
    one_line_error(err, "crafted.nc", "reads only data stored inside the file")


def test_netcdf4_with_builtin_filters_reads(tmp_path):
    path = tmp_path / "ok.nc"
    with netCDF4.Dataset(path, "w") as nc:
        nc.createDimension("sample", 50)
        for name, values in (("depth", np.arange(50.0)), ("temperature", 20 - np.arange(50.0))):
            v = nc.createVariable(name, "f8", ("sample",), zlib=True, shuffle=True, fletcher32=True)
            v[:] = values
    assert ctdkit.read(path)["temperature"].values[-1] == -29.0


@pytest.mark.parametrize(
    ("kind", "msg"),
    [("fifo", "a named pipe (FIFO), not a regular file"), ("dir", "is a directory")],
)
def test_only_regular_files_are_read(capsys, tmp_path, kind, msg):
    path = tmp_path / "input"
    if kind == "fifo":
        os.mkfifo(path)  # reading it would block for ever
    else:
        path.mkdir()
    with pytest.raises((FileFormatError, IsADirectoryError), match=re.escape(msg)):
        ctdkit.read(path)
    status, _, err = cli(capsys, "read", path)
    assert status == 1
    one_line_error(err, str(path), msg)


def test_devices_are_not_read(capsys):
    with pytest.raises(FileFormatError, match="/dev/zero: a character device"):
        ctdkit.read("/dev/zero")  # never ends: MemoryError at 7.6 GB before
    status, _, err = cli(capsys, "read", "/dev/urandom")
    assert status == 1
    one_line_error(err, "/dev/urandom: a character device, not a regular file")


# --------------------------------------------------------------------------- 5. bounded work


def test_gzip_bomb_is_refused_before_it_inflates(capsys, tmp_path, monkeypatch):
    monkeypatch.setitem(limits.LIMITS, "min_inflation_cap", 1024**2)  # 1 MiB for the test
    bomb = tmp_path / "bomb.cnv.gz"
    bomb.write_bytes(gzip.compress(CNV + b"      4.000    14.0000\n" * 400_000))  # 9 MB → 30 kB
    with pytest.raises(
        LimitExceededError, match=r"bomb.cnv.gz: inflates to more than \d+ bytes from \d+"
    ):
        ctdkit.read(bomb)  # the cap: 50 × 22 kB = 1.1 MB
    status, _, err = cli(capsys, "read", bomb)
    assert status == 1
    one_line_error(err, "decompression bomb", "CTDKIT_MAX_INFLATION_RATIO")
    monkeypatch.setenv("CTDKIT_MAX_INFLATION_RATIO", "1000")  # raised: it reads
    assert ctdkit.read(bomb).sizes["sample"] == 400_003


def test_real_compressed_casts_are_far_below_the_cap(shared_data):
    for rel in ("ctd/ctd.cnv.gz", "ctd/d200321-001.ctd.gz", "ctd/d201211_0011.cnv.gz"):
        path = shared_data / rel
        inflated = len(gzip.decompress(path.read_bytes()))
        assert inflated < 10 * path.stat().st_size  # 3.6×, 5.6×, 3.4×: the cap is 50×
        ctdkit.read(path)


def test_netcdf_declaring_2e8_levels_is_refused_at_once(capsys, tmp_path):
    path = tmp_path / "huge.nc"  # 12 kB on disk, 3.2 GB declared
    with netCDF4.Dataset(path, "w") as nc:
        nc.createDimension("sample", 200_000_000)
        for name in ("depth", "temperature"):
            v = nc.createVariable(name, "f8", ("sample",), zlib=True, chunksizes=(100_000,))
            v[:10] = np.arange(10.0)
    assert path.stat().st_size < 100_000
    with pytest.raises(LimitExceededError, match="dimension 'sample' length: 200000000"):
        ctdkit.read(path)
    status, _, err = cli(capsys, "read", path)
    assert status == 1
    one_line_error(err, "huge.nc", "max_samples")


def test_netcdf_declared_bytes_are_capped(tmp_path, monkeypatch):
    path = tmp_path / "big.nc"
    ctdkit.write_netcdf(
        ctdkit.make_profile(depth=np.arange(20_000.0), temperature=np.zeros(20_000)), path
    )
    monkeypatch.setitem(limits.LIMITS, "min_inflation_cap", 1000)
    monkeypatch.setitem(limits.LIMITS, "max_inflation_ratio", 0.5)
    with pytest.raises(LimitExceededError, match="its variables declare 320000 bytes"):
        ctdkit.read(path)


def test_columns_are_capped(tmp_path, monkeypatch):
    p = tmp_path / "wide.csv"
    p.write_text(
        "depth,temperature," + ",".join(f"c{i}" for i in range(20)) + "\n" + "1," * 21 + "1\n"
    )
    monkeypatch.setenv("CTDKIT_MAX_COLUMNS", "10")
    with pytest.raises(LimitExceededError, match="wide.csv: columns: 22 exceeds the cap max_col"):
        ctdkit.read(p)


def test_a_wide_csv_reads_every_column(tmp_path):
    """20 000 columns: 269 s before (quadratic in the columns), about 1 s now (issue #19)."""
    n = 20_000
    p = tmp_path / "wide.csv"
    head = "depth,temperature," + ",".join(f"c{i}" for i in range(n))
    rows = [",".join([str(z), str(20.0 - z)] + ["1.5"] * n) for z in range(3)]
    p.write_text(head + "\n" + "\n".join(rows) + "\n")
    ds = ctdkit.read(p)
    assert len(ds.data_vars) == n + 2
    assert ds["c19999"].attrs["source_name"] == "c19999" and ds["c0"].values.tolist() == [1.5] * 3


def test_limits_are_documented_and_overridable(monkeypatch):
    assert limits.get_limit("max_samples") == 50_000_000
    monkeypatch.setenv("CTDKIT_MAX_SAMPLES", "1e9")
    assert limits.get_limit("max_samples") == 10**9
    monkeypatch.setenv("CTDKIT_MAX_SAMPLES", "lots")
    with pytest.raises(ValueError, match="CTDKIT_MAX_SAMPLES must be a positive number"):
        limits.get_limit("max_samples")
    with pytest.raises(KeyError, match="unknown limit"):
        limits.get_limit("max_fun")


def test_a_bad_limit_variable_is_not_blamed_on_the_file(monkeypatch, capsys, shared_data):
    """Was blamed on the netCDF: 'a variable cannot be decoded with its CF attributes'."""
    monkeypatch.setenv("CTDKIT_MAX_SAMPLES", "lots")
    status, _, err = cli(capsys, "read", shared_data / "argo" / "D4901079_007.nc")
    assert status == 1
    assert (
        err.strip()
        == "ctdkit read: error: $CTDKIT_MAX_SAMPLES must be a positive number; found 'lots'"
    )
    assert limits.inflation_cap(1) == 64 * 1024**2 and limits.inflation_cap(10**9) == 2 * 1024**3


def test_replay_steps_and_depths_are_capped(capsys):
    status, _, err = cli(capsys, "replay", "--profile", "tanh", "--duration", "1e7")
    assert status == 1
    one_line_error(err, "steps: 10000000000 exceeds the cap max_replay_steps = 50000000")
    status, _, err = cli(capsys, "compare", "--profile", "tanh", "--duration", "1e9")
    assert status == 1 and "max_replay_steps" in err
    status, _, err = cli(capsys, "replay", "--profile", "tanh", "--start-depth", "100")
    assert status == 1
    one_line_error(err, "--start-depth 100 m is outside [z_top, z_bottom] = [0.675, 30] m")


def test_memory_error_never_reaches_the_user(capsys, monkeypatch):
    def exhausted(*a, **k):
        raise MemoryError

    monkeypatch.setattr("ctdkit.cli.read.summary", exhausted)
    status, _, err = cli(capsys, "read", "--profile", "tanh")
    assert status == 1
    one_line_error(err, "ctdkit read: error: out of memory", "ctdkit.limits")


# --------------------------------------------------------------------------- 7. options


USAGE_ERRORS = [
    (["replay", "--profile", "tanh", "--duration", "inf"], "--duration: expected a finite number"),
    (["replay", "--profile", "tanh", "--duration", "nan"], "--duration: expected a finite number"),
    (["replay", "--profile", "tanh", "--z-bottom", "1e9"], "number in [0, 12000]"),
    (["replay", "--profile", "tanh", "--dt", "0"], "--dt: expected a finite number > 0"),
    (["compare", "--profile", "tanh", "--dt", "-0.1"], "--dt: expected a finite number > 0"),
    (["replay", "--profile", "tanh", "--start-depth", "-100"], "--start-depth: expected"),
    (["replay", "--profile", "tanh", "--seed", "-1"], "--seed: expected an integer >= 0"),
    (["replay", "--profile", "tanh", "--omega", "0"], "--omega: expected a finite number > 0"),
    (["read", "--profile", "tanh", "--cast", "-1"], "--cast: expected an integer >= 0"),
    (["read", "--profile", "tanh", "--cast", "1.5"], "--cast: expected an integer >= 0"),
    (["read", "--profile", "tanh", "--latitude", "200"], "number in [-90, 90]"),
    (["read", "--profile", "tanh", "--latitude", "nan"], "number in [-90, 90]"),
    (["read", "x.csv", "--var", "temperature"], "NAME=COLUMN; found 'temperature'"),
    (["read", "x", "--var", "temperature=A", "--var", "depth=A"], "column 'A' is already mapped"),
    (["read", "x", "--var", "temperature=A", "--var", "temperature=B"], "to column 'A'"),
    (["qc", "--profile", "tanh", "--max-dt", "nan"], "number > 0 or 'none'"),
    (["qc", "--profile", "tanh", "--max-run", "0"], "--max-run: expected an integer >= 1"),
    (["gradient", "--profile", "tanh", "--spacing", "0"], "--spacing: expected"),
    (["spacing", "--realisations", "0"], "--realisations: expected an integer >= 1"),
    (["reproduce", "--realisations", "-3"], "--realisations: expected an integer >= 1"),
]  # fmt: skip


@pytest.mark.parametrize(
    ("argv", "msg"), USAGE_ERRORS, ids=[" ".join(a[2:] or a) for a, _ in USAGE_ERRORS]
)
def test_bad_option_values_are_usage_errors(capsys, argv, msg):
    status, out, err = cli(capsys, *argv)
    assert status == 2 and out == ""
    assert msg in err.strip().splitlines()[-1], err


@pytest.mark.parametrize("option", ["--K-zeta", "--A1", "--phi"])
def test_negative_numbers_parse_in_both_forms(option):
    from ctdkit.cli import build_parser

    parser = build_parser()
    spaced = parser.parse_args(["replay", "--profile", "tanh", option, "-1e3"])
    joined = parser.parse_args(["replay", "--profile", "tanh", f"{option}=-1e3"])
    dest = {"--K-zeta": "k_zeta", "--A1": "a1", "--phi": "phi"}[option]
    assert getattr(spaced, dest) == getattr(joined, dest) == -1000.0
    assert getattr(parser.parse_args(["replay", option, "-.5"]), dest) == -0.5


def test_valid_var_mappings_still_work(capsys, tmp_path):
    p = tmp_path / "x.csv"
    p.write_text("Z,T1,T2\n0,20,21\n1,19,20\n2,15,16\n")
    status, out, err = cli(
        capsys,
        "read",
        p,
        "--var",
        "depth=Z",
        "--var",
        "temperature=T2",
        "--var",
        "depth=Z",
        "--json",
    )
    assert status == 0, err
    assert json.loads(out)["temperature_max_c"] == 21.0


# --------------------------------------------------------------------------- 6. clear messages


def test_truncated_netcdf_is_one_line_naming_the_file(capsys, shared_data, tmp_path):
    for rel in ("argo/D4901079_007.nc", "glider/voto_nrt.nc"):
        raw = (shared_data / rel).read_bytes()
        for frac in (0.1, 0.5, 0.9):
            p = tmp_path / f"cut_{Path(rel).name}"
            p.write_bytes(raw[: int(len(raw) * frac)])
            with pytest.raises(FileFormatError, match=f"{p.name}: .*(damaged|truncated)"):
                ctdkit.read(p)
    status, _, err = cli(capsys, "read", p)
    assert status == 1
    one_line_error(err, p.name, "truncated")


@pytest.mark.parametrize(
    "tampered",
    ['{"temperature:units": "json"', '["not", "an", "object"]', '{"nosuch:units": "none"}',
     '{":created": "json"}', "{}{"],
)  # fmt: skip
def test_tampered_encoded_attrs_are_a_file_format_error(tmp_path, tampered):
    path = tmp_path / "cast.nc"
    ds = _profile().assign_attrs(created="yesterday", flag=True)
    ctdkit.write_netcdf(ds, path)
    with netCDF4.Dataset(path, "a") as nc:
        nc.setncattr("ctdkit_encoded_attrs", tampered)
    with pytest.raises(FileFormatError, match="cast.nc: damaged global attribute 'ctdkit_encod"):
        ctdkit.read(path)


def test_argo_file_without_profiles(capsys, tmp_path):
    path = tmp_path / "argo.nc"
    xr.Dataset(
        {
            "PRES": (("N_PROF", "N_LEVELS"), np.zeros((0, 5))),
            "TEMP": (("N_PROF", "N_LEVELS"), np.zeros((0, 5))),
        }
    ).to_netcdf(path)
    with pytest.raises(FileFormatError, match=r"argo.nc: Argo file with no profile \(N_PROF = 0\)"):
        ctdkit.read(path)
    status, _, err = cli(capsys, "read", path)
    assert status == 1
    one_line_error(err, "N_PROF = 0")


def test_unsafe_and_limit_errors_are_ctdkit_errors():
    assert issubclass(UnsafeFileError, FileFormatError)
    assert issubclass(LimitExceededError, ctdkit.CtdkitError)
    assert issubclass(OutputExistsError, ValueError) and issubclass(WriteError, OSError)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert str(WriteError(errno.ENOSPC, "cannot write x: disk full")) == (
            "cannot write x: disk full"
        )


CF_TAMPERING = {
    "time units": (("time", "units", "furlongs since never"), "cannot be decoded with its CF"),
    "calendar": (("time", "calendar", "martian"), "cannot be decoded with its CF"),
    "scale_factor": (("temperature", "scale_factor", "abc"), "cannot be decoded with its CF"),
    "valid_range": (("temperature", "valid_range", "abc"), "'temperature': valid_min/valid_max"),
    "valid_min": (("temperature", "valid_min", "abc"), "'temperature': valid_min/valid_max"),
}


@pytest.mark.parametrize("case", list(CF_TAMPERING))
def test_glider_netcdf_with_bad_cf_attributes_names_the_file(shared_data, tmp_path, case):
    (var, name, value), msg = CF_TAMPERING[case]
    path = tmp_path / "glider.nc"
    path.write_bytes((shared_data / "glider" / "voto_nrt.nc").read_bytes())
    with netCDF4.Dataset(path, "a") as nc:
        nc.variables[var].setncattr(name, value)
    with pytest.raises(FileFormatError, match=f"glider.nc: .*{re.escape(msg)}"):
        ctdkit.read(path)


@pytest.mark.parametrize(
    "argv",
    [
        ("gradient", "--profile", "thesis-parabola"),
        ("replay", "--profile", "tanh", "--duration", "2", "--dt", "0.01"),
    ],
)
def test_cli_plot_refuses_an_existing_figure(capsys, tmp_path, argv):
    # --plot is an output like --out: refused unless --overwrite, before any work
    png = tmp_path / "figure.png"
    png.write_bytes(b"an earlier figure")
    status, _, err = cli(capsys, *argv, "--plot", png)
    assert status == 1
    one_line_error(err, str(png), "--overwrite")
    assert png.read_bytes() == b"an earlier figure"
    status, _, err = cli(capsys, *argv, "--plot", png, "--overwrite")
    assert status == 0, err
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_plot_save_is_atomic(tmp_path, monkeypatch):
    # a figure that fails half-way leaves the earlier file and no temporary file
    import matplotlib.figure

    from ctdkit.plot import save

    png = tmp_path / "f.png"
    png.write_bytes(b"old")
    fig = matplotlib.figure.Figure()
    fig.add_subplot().plot([0, 1])

    def broken(self, path, **kw):
        Path(path).write_bytes(b"half")
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", broken)
    with pytest.raises(WriteError, match="disk full|space"):
        save(fig, str(png))
    assert png.read_bytes() == b"old" and sorted(p.name for p in tmp_path.iterdir()) == ["f.png"]


def test_reproduce_api_keeps_an_earlier_report(tmp_path):
    (tmp_path / "REPORT.md").write_text("earlier")
    with pytest.raises(OutputExistsError, match="REPORT.md"):
        ctdkit.thesis.reproduce(tmp_path, only="chapter4", progress=False)
    assert (tmp_path / "REPORT.md").read_text() == "earlier"


def test_replay_api_is_bounded_too():
    # the caps hold for Python callers, not only for the command line
    from ctdkit.esc import ESCConfig, replay

    with pytest.raises(LimitExceededError, match="max_replay_steps"):
        replay("tanh", ESCConfig(dt=1e-3), duration=1e9)
    with pytest.raises(LimitExceededError, match="max_depth_m"):
        replay("tanh", ESCConfig(z_bottom=1e9), duration=1.0)
    with pytest.raises(ValueError, match="finite"):
        replay("tanh", ESCConfig(), duration=float("inf"))
