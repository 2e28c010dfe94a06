"""Benchmark: the Dataset path against the kernels it wraps (despike + 1 m bin gradient).

Run on demand: ``python benchmarks/bench_dataset.py [--samples N] [--repeats R]``.

The same record goes through

* the Dataset path: ``make_profile`` -> ``despike`` -> ``vertical_gradient(ds, 'bin')``, with
  ``leg='all'`` (every sample binned) and with the default ``leg='auto'`` (the legs found
  first, the first down-leg binned);
* the kernels: ``qc.despike_array`` -> mask -> ``gradient.bin_gradient`` on the same arrays;
* ``legs.find_legs`` alone.

Records (10 million samples by default, one raw record each):

* synthetic: the seeded casts of ``bench_qc.py`` (24 Hz at 1 m/s through a thermocline,
  0.002 °C noise, injected spikes) joined as a yo-yo, every other cast upward (1000 legs);
* real (tuning): the whole record of ``ctd/CTD-spiked-unfiltered.cnv.bz2`` (71,325 scans,
  down and up) repeated end to end with seeded 0.1 mm depth jitter; despike with
  ``max_run=10`` on the real records (kernels and Dataset alike): the bare thesis rule
  rejects everything after the first spike of a real cast, leaving nothing to bin;
* real (held back, run only for the final figures): ``ctd/BED0302.CNV`` (773 scans at
  0.14 m) repeated the same way.

Each timing is the median (and min) wall time, and the median CPU time of the process, of
``--repeats`` runs after a warm-up (numba compiled and cached).  On a shared machine the CPU
time is the steadier figure; give medians of several invocations.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
import warnings
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # time this checkout

import numpy as np  # noqa: E402

import ctdkit  # noqa: E402
from ctdkit import gradient, legs, qc  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_qc import _shared_data, synthetic  # noqa: E402

TUNING = "ctd/CTD-spiked-unfiltered.cnv.bz2"
HELD_BACK = "ctd/BED0302.CNV"


def yoyo(n_total: int) -> tuple[np.ndarray, np.ndarray]:
    z, t = synthetic(n_total)
    z[1::2] = z[1::2, ::-1]
    t[1::2] = t[1::2, ::-1]
    return z.ravel(), t.ravel()


def repeated_real(path: Path, n_total: int) -> tuple[np.ndarray, np.ndarray]:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = ctdkit.read(path)
    z, t = ds["depth"].values, ds["temperature"].values
    reps = max(n_total // z.size, 1)
    rng = np.random.default_rng(0)
    zz = np.tile(z, reps) + rng.normal(0, 1e-4, z.size * reps)
    return zz, np.tile(t, reps)


def dataset_path(
    z: np.ndarray, t: np.ndarray, leg: str, max_run: int | None = None, prepare: bool = False
):
    # prepare=False: the same work as the kernels (#18's like-for-like figure); the default
    # of vertical_gradient on a raw cast also runs ctdkit.prepare (#14), timed on its own row
    ds = ctdkit.make_profile(depth=z, temperature=t)
    despiked = ctdkit.despike(ds, max_run=max_run)
    return ctdkit.vertical_gradient(despiked, "bin", leg=leg, prepare=prepare)


def kernel_path(z: np.ndarray, t: np.ndarray, max_run: int | None = None):
    flags = qc.despike_array(t, z, max_run=max_run).flags
    return gradient.bin_gradient(z, np.where(flags == 0, t, np.nan), 1.0)


def timed(fn, repeats: int) -> tuple[float, float, float]:
    """Median and min wall time, and median CPU time of this process [s]."""
    wall, cpu = [], []
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        fn()
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return statistics.median(wall), min(wall), statistics.median(cpu)


def run(name: str, z: np.ndarray, t: np.ndarray, repeats: int, max_run: int | None = None) -> None:
    n = z.size
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # real casts: despike's coarse-sampling warning
        rows = {
            "kernels: despike_array + bin_gradient": timed(
                lambda: kernel_path(z, t, max_run), repeats
            ),
            "Dataset: make_profile + despike + vertical_gradient(bin, leg='all')": timed(
                lambda: dataset_path(z, t, "all", max_run), repeats
            ),
            "Dataset: same, leg='auto' (legs found, first down-leg binned)": timed(
                lambda: dataset_path(z, t, "auto", max_run), repeats
            ),
            "Dataset: the default on a raw cast (+ ctdkit.prepare, #14), leg='all'": timed(
                lambda: dataset_path(z, t, "all", max_run, prepare=True), repeats
            ),
            "legs.find_legs alone": timed(lambda: legs.find_legs(z), repeats),
        }
    n_legs = legs.find_legs(z).n_legs
    print(f"{name}: {n:,} samples, {n_legs} legs")
    kernel = rows["kernels: despike_array + bin_gradient"]
    for label, (med, best, cpu) in rows.items():
        print(
            f"  {label:70s} wall median {med:6.3f} s ({n / med / 1e6:5.1f} M/s), "
            f"min {best:6.3f} s ({n / best / 1e6:5.1f} M/s), x{med / kernel[0]:4.2f} of kernels; "
            f"CPU median {cpu:6.3f} s ({n / cpu / 1e6:5.1f} M/s), x{cpu / kernel[2]:4.2f}"
        )


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--samples", type=int, default=10_000_000)
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--held-back", action="store_true", help="also time the held-back real cast")
    args = p.parse_args()
    print(f"ctdkit {ctdkit.__version__}, numba engine: {qc.numba_available()}")
    z, t = yoyo(20_000)
    dataset_path(z, t, "auto")  # warm-up: compile / read the numba cache
    kernel_path(z, t)
    run("synthetic yo-yo", *yoyo(args.samples), args.repeats)
    data = _shared_data()
    for rel in (TUNING, HELD_BACK) if args.held_back else (TUNING,):
        path = data / rel
        if path.exists():
            z, t = repeated_real(path, args.samples)
            run(f"real {rel} repeated, despike max_run=10", z, t, args.repeats, max_run=10)
        else:
            print(f"real cast not found: {path}")


if __name__ == "__main__":
    main()
