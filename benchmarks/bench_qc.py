"""Benchmark: despike + 1 m bin gradient, ctdkit vs python-ctd (``despike`` + ``bindata``).

Run on demand: ``python benchmarks/bench_qc.py [--samples N] [--real PATH]``.

* synthetic: N samples (default 10 million, seeded) as 1000 casts of 24 Hz samples at 1 m/s
  (0.04 m apart) through a thermocline, with 0.002 °C noise and injected spikes;
* real: the largest shared cast, ``ctd/CTD-spiked-unfiltered.cnv.bz2`` (71,325 scans, down-leg);
  and the raw-cast preparation (``ctdkit.prepare``), QARTOD and the default gradient on all
  its scans.

ctdkit: thesis despike (numba) + bin gradient on all casts at once (and the Wild Edit for the
same algorithm as python-ctd).  python-ctd: ``ctd.despike`` (Wild Edit, rolling window) +
``ctd.bindata`` per cast, as a pandas Series indexed by depth; on the synthetic data it runs on
a subset of casts and its rate is extrapolated (it scales linearly).  Timings are the best of
several repeats on one core (BLAS/OpenMP threads set to 1).
"""

from __future__ import annotations

import os

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import argparse  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402
from pathlib import Path  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # time this checkout

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

import ctdkit  # noqa: E402
from ctdkit import gradient, qc  # noqa: E402

CAST_SAMPLES = 10_000
ROOT = Path(__file__).resolve().parent.parent


def _shared_data() -> Path:
    env = os.environ.get("CTDKIT_SHARED_DATA")
    for c in (
        [Path(env)]
        if env
        else [ROOT.parent / "shared" / "data", ROOT.parents[1] / "shared" / "data"]
    ):
        if (c / "MANIFEST.md").is_file():
            return c
    return ROOT.parent / "shared" / "data"


def synthetic(n_total: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    n_casts = max(n_total // CAST_SAMPLES, 1)
    z = np.arange(CAST_SAMPLES) * 0.04  # 24 Hz at 1 m/s: 0 … 400 m
    mld = rng.uniform(20, 80, (n_casts, 1))
    t = 24.0 - 8.0 / (1 + np.exp(-(z - mld) / 4.0)) - 0.005 * z
    t += rng.normal(0, 0.002, t.shape)
    spikes = rng.random(t.shape) < 1e-4
    t[spikes] += rng.choice([-3.0, 3.0], spikes.sum())
    return np.broadcast_to(z, t.shape).copy(), t


def best(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def ctdkit_pipeline(z, t, method="thesis"):
    if method == "thesis":
        flags = qc.despike_array(t, z).flags
    else:
        flags = qc.wild_edit_array(t).flags
    clean = np.where(flags == 0, t, np.nan)
    return gradient.bin_gradient(z, clean, 1.0)


def pyctd_pipeline(z_rows, t_rows):
    import ctd  # noqa: F401  (registers the pandas methods)

    out = []
    for z, t in zip(z_rows, t_rows, strict=True):
        s = pd.Series(t, index=pd.Index(z, name="depth"))
        out.append(s.despike(n1=2, n2=20, block=100).bindata(delta=1.0))
    return out


def report(name, n, t_ctdkit, t_we, t_pyctd, n_pyctd):
    rate_k = n / t_ctdkit / 1e6
    rate_we = n / t_we / 1e6
    rate_p = n_pyctd / t_pyctd / 1e6
    print(f"{name}: {n:,} samples")
    print(
        f"  ctdkit despike (thesis, numba) + bin 1 m : {t_ctdkit:8.3f} s  {rate_k:9.2f} M samples/s"
    )
    print(f"  ctdkit wild edit + bin 1 m               : {t_we:8.3f} s  {rate_we:9.2f} M samples/s")
    print(
        f"  python-ctd despike + bindata ({n_pyctd:,} samples): {t_pyctd:8.3f} s  "
        f"{rate_p:9.4f} M samples/s"
    )
    print(
        f"  ratio ctdkit/python-ctd: thesis {rate_k / rate_p:8.0f}x   wild edit "
        f"{rate_we / rate_p:8.0f}x"
    )


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--samples", type=int, default=10_000_000)
    p.add_argument("--pyctd-casts", type=int, default=10, help="casts timed with python-ctd")
    p.add_argument("--real", default=str(_shared_data() / "ctd" / "CTD-spiked-unfiltered.cnv.bz2"))
    args = p.parse_args()
    print(f"ctdkit {ctdkit.__version__}, numba engine: {qc.numba_available()}")

    z, t = synthetic(args.samples)
    n = t.size
    ctdkit_pipeline(z[:2], t[:2])  # compile (numba caches on disk)
    ctdkit_pipeline(z[:2], t[:2], "wild")
    t_k = best(lambda: ctdkit_pipeline(z, t), 5)
    t_we = best(lambda: ctdkit_pipeline(z, t, "wild"), 3)
    k = min(args.pyctd_casts, t.shape[0])
    t_p = best(lambda: pyctd_pipeline(z[:k], t[:k]), 2)
    report("synthetic", n, t_k, t_we, t_p, k * t.shape[1])

    real = Path(args.real)
    if real.exists():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            down = ctdkit.select_leg(ctdkit.read(real), "down")
        zr, tr = down["depth"].values, down["temperature"].values
        t_k = best(lambda: ctdkit_pipeline(zr, tr), 20)
        t_we = best(lambda: ctdkit_pipeline(zr, tr, "wild"), 20)
        t_p = best(lambda: pyctd_pipeline([zr], [tr]), 3)
        report(f"real ({real.name}, down-leg)", tr.size, t_k, t_we, t_p, tr.size)
        ds = best(lambda: ctdkit.vertical_gradient(ctdkit.despike(down), "bin", prepare=False), 10)
        print(
            f"  Dataset API despike + vertical_gradient('bin'): {ds:.4f} s "
            f"({tr.size / ds / 1e6:.2f} M samples/s)"
        )
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            whole = ctdkit.read(real)
        n_all = whole.sizes["sample"]
        for label, fn in (
            ("prepare", lambda: ctdkit.prepare(whole)),
            ("prepare + qartod", lambda: ctdkit.qartod(ctdkit.prepare(whole))),
            (
                "vertical_gradient (default: prepare + 1 m bins)",
                lambda: ctdkit.vertical_gradient(whole),
            ),
        ):
            dt = best(fn, 3)
            print(
                f"  {label} on all {n_all:,} scans: {dt:.3f} s ({n_all / dt / 1e6:.2f} M scans/s)"
            )
    else:
        print(f"real cast not found: {real}")


if __name__ == "__main__":
    main()
