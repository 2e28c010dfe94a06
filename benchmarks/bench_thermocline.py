"""Benchmark of the batched thermocline fitter (run on demand, never in tests).

1. 10 000 binned synthetic casts (200 levels, seeded) fitted with the six-parameter
   model by :func:`ctdkit.thermocline.fit_arrays`, against a plain loop of
   ``scipy.optimize.curve_fit`` on the same model, data and starting values.
2. 100 000 casts stored chunked in a netCDF file in /tmp, fitted out of core with
   :func:`ctdkit.fit_thermocline` on a dask ``LocalCluster(n_workers=2)``; prints
   the throughput and the peak memory (client + workers).

    python benchmarks/bench_thermocline.py [--casts 10000] [--archive 100000]
"""

from __future__ import annotations

import argparse
import os
import resource
import tempfile
import time
import warnings

import numpy as np

from ctdkit.thermocline import MODELS, fit_arrays, initial_guess

SIX = MODELS["six-parameter"]
LEVELS = 200


def synthetic(n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Six-parameter thermoclines on a 1 m grid (0–199 m) with σ = 0.01 °C noise."""
    rng = np.random.default_rng(seed)
    z = np.arange(LEVELS, dtype=np.float64)
    zm = rng.uniform(20, 150, n)
    span = rng.uniform(5, 40, n)
    frac = rng.uniform(0.3, 0.7, n)
    pub = np.stack(
        [
            rng.uniform(15, 28, n),
            rng.uniform(0, 0.02, n),
            rng.uniform(0.05, 1.0, n),
            rng.uniform(0, 0.02, n),
            np.maximum(zm - frac * span, 1.0),
            zm,
            zm + (1 - frac) * span,
        ],
        axis=-1,
    )
    t = SIX.temperature(np.broadcast_to(z, (n, LEVELS)), **SIX._kw(pub))
    return z, t + rng.normal(0.0, 0.01, t.shape), pub


def bench_batch(n: int) -> None:
    from scipy.optimize import curve_fit

    z, t, pub = synthetic(n, seed=1)
    fit_arrays(z, t[:50])  # warm-up (and numba compilation)
    variants = {
        "default (adaptive multi-start)": {},
        "one start": {"starts": (1.0,)},
        "every start (25 width pairs) for every cast": {"restart": None, "chunk_size": 400},
    }
    batched = {}
    for label, kw in variants.items():
        best = None
        for _ in range(3):  # best of 3: other jobs share the machine
            load = open("/proc/loadavg").read().split()[0]
            t0, c0 = time.perf_counter(), time.process_time()
            res = fit_arrays(z, t, **kw)
            dt, cpu = time.perf_counter() - t0, time.process_time() - c0
            if best is None or dt < best[0]:
                best = (dt, cpu, load, res)
        dt, cpu, load, res = best
        batched[label] = dt
        i = res.names.index("z_max_gradient")
        err = np.abs(res.values[:, i] - pub[:, 5])
        print(
            f"batched LM, {label}: {n} casts in {dt:.3f} s wall, {cpu:.3f} s CPU "
            f"(load {load}; {n / dt:,.0f} casts/s); success {res.success.mean():.1%}, "
            f"median |z_max error| {np.nanmedian(err):.3f} m, "
            f"mean iterations {res.n_iter.mean():.1f}"
        )

    # plain curve_fit loop: same model function, same starting values, whole cast
    m = min(n, 1000)
    g = initial_guess(z, t[:m])
    p0 = SIX.to_public(SIX.guess(g))

    def model(zz, *p):
        return SIX.temperature(zz, **dict(zip(SIX.params, p, strict=True)))

    ok = 0
    c0 = time.process_time()
    t0 = time.perf_counter()
    for k in range(m):
        try:
            curve_fit(model, z, t[k], p0=p0[k], maxfev=2000)
            ok += 1
        except (RuntimeError, ValueError):
            pass
    dt_single = (time.perf_counter() - t0) / m
    cpu_single = (time.process_time() - c0) / m
    print(
        f"scipy.optimize.curve_fit loop: {dt_single * 1e3:.2f} ms wall, "
        f"{cpu_single * 1e3:.2f} ms CPU per cast ({ok}/{m} converged) "
        f"-> {dt_single * n:.1f} s for {n} casts"
    )
    for label, dt in batched.items():
        print(f"speed-up of the batched fit, {label}: {dt_single * n / dt:.1f}x")


def bench_archive(n: int, chunk: int = 10_000) -> None:
    import dask.array as da
    import xarray as xr
    from dask.distributed import Client, LocalCluster

    from ctdkit import fit_thermocline

    path = os.path.join(tempfile.gettempdir(), f"ctdkit_bench_{n}.nc")
    if not os.path.exists(path):
        t0 = time.perf_counter()
        z = np.arange(LEVELS, dtype=np.float64)
        blocks = [
            da.from_delayed(
                __import__("dask").delayed(lambda s: synthetic(chunk, s)[1].astype(np.float32))(s),
                shape=(chunk, LEVELS),
                dtype=np.float32,
            )
            for s in range(n // chunk)
        ]
        temp = da.concatenate(blocks)
        ds = xr.Dataset(
            {"temperature": (("cast", "depth"), temp, {"units": "degree_Celsius"})},
            coords={
                "depth": ("depth", z, {"units": "m", "positive": "down"}),
                "cast": np.arange(n),
            },
        )
        enc = {"temperature": {"chunksizes": (chunk, LEVELS), "zlib": False}}
        ds.to_netcdf(path, engine="netcdf4", encoding=enc)
        print(f"wrote {n} casts × {LEVELS} levels to {path} in {time.perf_counter() - t0:.1f} s")
    size = os.path.getsize(path) / 1e6
    with LocalCluster(n_workers=2, threads_per_worker=1, memory_limit="1GB") as cluster:
        with Client(cluster) as client:
            ds = xr.open_dataset(path, engine="netcdf4", chunks={"cast": chunk})
            t0 = time.perf_counter()
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                fit = fit_thermocline(ds)
            dt = time.perf_counter() - t0

            def peak() -> float:
                return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024

            workers = client.run(peak)
    client_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    total = client_mb + sum(workers.values())
    print(
        f"dask LocalCluster(n_workers=2): {n} casts ({size:.0f} MB on disk, chunks of {chunk}) "
        f"in {dt:.1f} s -> {n / dt:,.0f} casts/s; success {np.mean(fit.success):.1%}"
    )
    print(
        f"peak memory: client {client_mb:.0f} MB + workers "
        f"{', '.join(f'{v:.0f}' for v in workers.values())} MB = {total:.0f} MB"
    )


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--casts", type=int, default=10_000)
    p.add_argument("--archive", type=int, default=100_000)
    args = p.parse_args()
    print(
        f"{os.cpu_count()} CPUs, load average {' '.join(open('/proc/loadavg').read().split()[:3])}"
    )
    if args.casts:
        bench_batch(args.casts)
    if args.archive:
        bench_archive(args.archive)


if __name__ == "__main__":
    main()
