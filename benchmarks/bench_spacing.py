"""Benchmark: the full thesis chapter 5 (``python benchmarks/bench_spacing.py``).

Sensor-count study (n = 2…6 over 1 m, 1 m/s, 15 ms logging, upward from 30 m)
and the spacing study on both thesis profiles (21 + 16 spacings), 100 noisy
realisations each, seeded, on one core.  Goal: < 10 s in total.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")

import time  # noqa: E402
from collections import Counter  # noqa: E402

from ctdkit import datasets  # noqa: E402
from ctdkit.sensors.spacing import (  # noqa: E402
    SPACINGS_PROFILE_1,
    SPACINGS_PROFILE_2,
    sensor_count_error,
    spacing_error,
)

N_REALISATIONS = 100
SEED = 0


def main() -> None:
    timings = {}
    t0 = time.perf_counter()
    for name in ("tanh", "logistic", "thesis-parabola"):
        t = time.perf_counter()
        r = sensor_count_error(datasets.analytic(name), n_realisations=N_REALISATIONS, rng=SEED)
        timings[f"sensor count {name}"] = time.perf_counter() - t
        ratios = ", ".join(f"{n}:{q:.3f}" for n, q in zip(r.n_sensors, r.e_ratio, strict=True))
        print(f"sensor count {name:16s} e_ratio {ratios}  ({r.depth.size} samples)")
    for name, grid in (("logistic", SPACINGS_PROFILE_1), ("tanh", SPACINGS_PROFILE_2)):
        for step in (0.15, 0.015):
            t = time.perf_counter()
            r = spacing_error(datasets.analytic(name), grid, N_REALISATIONS, step=step, rng=SEED)
            timings[f"spacing {name} step {step}"] = time.perf_counter() - t
            print(
                f"spacing {name:9s} step {step:5.3f} m: best {r.best_spacing:g} m "
                f"(error {r.errors.min():.4f} °C/m, {len(grid)} spacings)"
            )
    for name, grid in (("logistic", SPACINGS_PROFILE_1), ("tanh", SPACINGS_PROFILE_2)):
        best = Counter(
            spacing_error(datasets.analytic(name), grid, N_REALISATIONS, rng=s).best_spacing
            for s in range(20)
        )
        print(f"best spacing {name:9s} over 20 seeds: {dict(sorted(best.items()))}")
    total = time.perf_counter() - t0
    print()
    for k, v in timings.items():
        print(f"{k:32s} {v:7.3f} s")
    print(f"{'full chapter (all of the above)':32s} {total:7.3f} s  (goal < 10 s on one core)")


if __name__ == "__main__":
    main()
