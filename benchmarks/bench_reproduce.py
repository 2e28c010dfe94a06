"""Time ``ctdkit reproduce``: every chapter, with and without writing the figures.

Run on demand from the repository root::

    python benchmarks/bench_reproduce.py

Real casts come from ``../shared/data`` when found (fig. 4.4–4.8, 7.11–7.12).
The first replay in a fresh environment compiles the ESC kernel (numba caches
it); a warm-up run excludes that from the figures.
"""

from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

from ctdkit.thesis import CHAPTERS, reproduce, verdict_counts  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
CANDIDATES = [ROOT.parent / "shared" / "data", ROOT.parent.parent / "shared" / "data"]
if os.environ.get("CTDKIT_SHARED_DATA"):
    CANDIDATES.insert(0, Path(os.environ["CTDKIT_SHARED_DATA"]))


def _timed(**kw):
    t0, c0 = time.perf_counter(), time.process_time()
    r = reproduce(progress=False, **kw)
    return r, time.perf_counter() - t0, time.process_time() - c0


def main() -> None:
    data = next((c for c in CANDIDATES if (c / "MANIFEST.md").is_file()), None)
    print(f"real casts: {data or 'none'}")
    reproduce(None, only="chapter6", progress=False)  # warm-up: compile/load the kernels
    r, wall, cpu = _timed(data=data)
    print(f"all chapters, numbers only: {wall:.1f} s wall, {cpu:.1f} s CPU")
    for s in r.steps:
        print(f"  {s.name:70s} {s.seconds:5.2f} s")
    with tempfile.TemporaryDirectory() as out:
        r, wall, cpu = _timed(out=out, data=data)
        n_png = len(list(Path(out).glob("*.png")))
        size = sum(p.stat().st_size for p in Path(out).iterdir()) / 1e6
    print(
        f"all chapters with figures: {wall:.1f} s wall, {cpu:.1f} s CPU; {n_png} PNG "
        f"({size:.1f} MB), {sum(len(s.tables) for s in r.steps)} tables, "
        f"verdicts {verdict_counts(r)}"
    )
    for ch in CHAPTERS:
        _, wall, _ = _timed(only=ch, data=data)
        print(f"  --only {ch}: {wall:.1f} s (numbers only)")


if __name__ == "__main__":
    main()
