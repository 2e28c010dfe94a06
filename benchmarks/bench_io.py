"""Read the whole zoo with ctdkit and with each peer: median of repeats, ratios.

Peers (``pip install ctdkit[bench]``): python-ctd (``ctd.from_cnv``),
seabirdscientific (``read_cnv_file(software="seasoft")``) and pycnv.  A peer
"reads" a file when it raises nothing and returns one row per data line.

Run: python benchmarks/bench_io.py [--repeat N] [ZOO_DIR]

Prints one line per file (ctdkit time, each peer's time or its failure, ratio
peer/ctdkit) and a summary with the smallest margin per peer; the docs'
benchmark page quotes the summary.  Each time is the median over ``--repeat``
batches of one call (a batch lasts at least 20 ms: fast files are read several
times in a row).  Times are the CPU time of the process
(``time.process_time``), which other jobs on a shared machine do not inflate;
``--wall`` times the wall clock instead.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import locale
import logging
import os
import statistics
import sys
import time
import warnings
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))  # benchmark this checkout

import ctdkit  # noqa: E402

DEFAULT = ROOT.parent / "shared" / "data" / "zoo"


def _ctd(path: Path) -> int:
    import ctd

    return len(ctd.from_cnv(path))


def _sbs(path: Path) -> int:
    from seabirdscientific.instrument_data import read_cnv_file

    return int(read_cnv_file(path, software="seasoft").sizes["scan"])


def _pycnv(path: Path) -> int:
    import pycnv

    # pycnv restores locale.getlocale() after a failed date parse, which fails under
    # C.UTF-8 ("unsupported locale setting"; see zoo/peer_reads.tsv): run it under C.
    saved = locale.setlocale(locale.LC_ALL)
    locale.setlocale(locale.LC_ALL, "C")
    try:
        with contextlib.redirect_stdout(io.StringIO()):  # it prints "Computing date"
            c = pycnv.pycnv(str(path), verbosity=0)
    finally:
        locale.setlocale(locale.LC_ALL, saved)
    return len(next(iter(c.data.values()))) if c.data else 0


PEERS = {"python-ctd": _ctd, "seabirdscientific": _sbs, "pycnv": _pycnv}


def data_lines(path: Path) -> int:
    """Non-blank lines after ``*END*`` (the row count a correct reader returns)."""
    lines = path.read_bytes().decode("latin-1").splitlines()
    end = next((i for i, line in enumerate(lines) if line.strip() == "*END*"), None)
    return 0 if end is None else sum(1 for line in lines[end + 1 :] if line.strip())


#: Clock of the timings: CPU time of this process (default; on the shared machine the
#: wall clock mostly measures the other jobs) or wall time (``--wall``).
CLOCK = {"cpu": time.process_time, "wall": time.perf_counter}


#: Shortest timed batch [s]: a file read in 1 ms is timed as 20 reads in a row, so that
#: the clock's resolution and one preemption cannot decide a ratio (as ``timeit`` does).
MIN_BATCH = 0.02


def median_time(fn, repeat: int, clock=time.process_time):
    """Median over ``repeat`` batches of the time of one call, and the last result."""
    t0 = clock()
    out = fn()  # the first call also sizes the batch (and warms the caches)
    first = clock() - t0
    n = max(1, int(MIN_BATCH / max(first, 1e-6)))
    times = []
    for _ in range(repeat):
        t0 = clock()
        for _ in range(n):
            out = fn()
        times.append((clock() - t0) / n)
    return statistics.median(times), out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("zoo", nargs="?", type=Path, default=DEFAULT)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--wall", action="store_true", help="time the wall clock, not CPU time")
    args = ap.parse_args()
    logging.disable(logging.CRITICAL)
    warnings.simplefilter("ignore")
    load = os.getloadavg()
    clock = CLOCK["wall" if args.wall else "cpu"]
    print(f"clock: {'wall' if args.wall else 'CPU time of the process'}, median of {args.repeat}")
    files = sorted(p for p in args.zoo.rglob("*") if p.suffix.lower() in (".cnv", ".pcnv", ".ros"))
    margin = {p: (float("inf"), "") for p in PEERS}  # peer -> (smallest peer/ctdkit, file)
    wins = {p: [0, 0] for p in PEERS}  # peer -> [files it reads, files where ctdkit is faster]
    total = {p: [0.0, 0.0] for p in PEERS}  # peer -> [ctdkit s, peer s] on files it reads
    print(f"{'file':58s} {'ctdkit':>8s} " + " ".join(f"{p:>18s}" for p in PEERS))
    for path in files:
        expected = data_lines(path)
        try:
            t_ours, ds = median_time(lambda p=path: ctdkit.read(p), args.repeat, clock)
            ours = f"{t_ours * 1e3:7.1f}ms"
        except ctdkit.FileFormatError:
            t_ours, ours = None, "refused"
        cells = []
        for name, fn in PEERS.items():
            try:
                t, rows = median_time(lambda f=fn, p=path: f(p), args.repeat, clock)
            except Exception as exc:  # a peer's failure is a result, not a crash
                cells.append(f"{'error ' + type(exc).__name__[:11]:>18s}")
                continue
            if rows != expected:
                cells.append(f"{f'{rows}/{expected} rows':>18s}")
                continue
            wins[name][0] += 1
            if t_ours is None:
                cells.append(f"{t * 1e3:7.1f}ms (ours ✗)")
                continue
            wins[name][1] += t_ours < t
            margin[name] = min(margin[name], (t / t_ours, path.name))
            total[name][0] += t_ours
            total[name][1] += t
            cells.append(f"{t * 1e3:7.1f}ms {t / t_ours:5.1f}×")
        print(f"{str(path.relative_to(args.zoo)):58s} {ours:>8s} " + " ".join(cells))
    print()
    after = os.getloadavg()[0]
    print(f"load average before: {load[0]:.2f}, after: {after:.2f} ({os.cpu_count()} cores)")
    for name, (n, faster) in wins.items():
        ours, theirs = total[name]
        ratio = theirs / ours if ours else float("nan")
        print(
            f"{name:18s} reads {n:2d} files; ctdkit faster on {faster}/{n}; "
            f"total {theirs:.3f} s vs ctdkit {ours:.3f} s ({ratio:.1f}×); "
            f"smallest margin {margin[name][0]:.2f}× ({margin[name][1]})"
        )


if __name__ == "__main__":
    main()
