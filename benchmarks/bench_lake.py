"""Speed of ctdkit.lake on a 10 000-profile chain (target < 0.1 s per descriptor set).

The chain is the shared Sparkling Lake daily chain (200 real profiles x 20 sensors), resampled
with replacement to 10 000 profiles with 0.02 degC noise, so the timing is on real shapes.
Run: ``python benchmarks/bench_lake.py [path/to/Sparkling.daily.wtr]``.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

import ctdkit
from ctdkit import lake

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    path = (
        Path(sys.argv[1])
        if len(sys.argv) > 1
        else ROOT.parent / "shared/data/lake/Sparkling.daily.wtr"
    )
    ds = ctdkit.read_wtr(path)
    rng = np.random.default_rng(0)
    z = ds["depth"].values
    t = ds["temperature"].values[rng.integers(0, ds.sizes["cast"], 10_000)]
    t = t + rng.normal(0, 0.02, t.shape)
    bth_d, bth_a = np.arange(0.0, 20.0), np.linspace(5.8e5, 0, 20)
    calls = {
        "thermocline_depth": lambda: lake.thermocline_depth(z, t),
        "metalimnion_depths": lambda: lake.metalimnion_depths(z, t),
        "center_buoyancy": lambda: lake.center_buoyancy(z, t),
        "schmidt_stability": lambda: lake.schmidt_stability(z, t, bth_d, bth_a),
    }
    for name, fn in calls.items():
        fn()
        best = min(_time(fn) for _ in range(5))
        print(f"{name:20s} 10 000 profiles: {best * 1e3:7.1f} ms")


def _time(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


if __name__ == "__main__":
    main()
