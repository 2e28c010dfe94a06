"""Benchmark of the batched thermocline fitter (run on demand, never in tests).

1. 10 000 casts × 200 levels (seeded) fitted with the six-parameter model by
   :func:`ctdkit.thermocline.fit_arrays`, against a plain loop of
   ``scipy.optimize.curve_fit`` of the same model on the same casts and starting
   values.  Headline: casts the model did not generate (tanh and logistic
   thermoclines between linear layers with noise; real shared casts shifted,
   stretched, resampled and noised); beside it, casts of the model itself.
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
from pathlib import Path

import numpy as np

from ctdkit.analytic import SigmoidProfile
from ctdkit.thermocline import MODELS, fit_arrays, initial_guess

SIX = MODELS["six-parameter"]
SIX_PEAK = SIX.params.index("z_max_gradient")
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


def sigmoid_casts(n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Tanh and logistic thermoclines (half each) between linear layers, σ = 0.01 °C, 0–199 m.

    Not the six-parameter model: the fit has to describe a shape it was not made from.
    The true peak is the depth of the generator's maximum gradient (on a 1 mm grid).
    """
    rng = np.random.default_rng(seed)
    z = np.arange(LEVELS, dtype=np.float64)
    kind = np.where(np.arange(n) % 2 == 0, "tanh", "logistic")
    zc, h = rng.uniform(20, 150, n), rng.uniform(1.0, 8.0, n)
    t0, dt = rng.uniform(15, 28, n), rng.uniform(2, 8, n)
    gm, gd = rng.uniform(0, 0.01, n), rng.uniform(0, 0.03, n)
    t = np.empty((n, LEVELS))
    peak = np.empty(n)
    fine = np.arange(-30.0, 30.0, 0.001)
    # 200 casts at a time: the 1 mm grid of the whole batch would take 14 GB
    for s in range(0, n, 200):
        j = np.arange(s, min(s + 200, n))
        for k in ("tanh", "logistic"):
            i = j[kind[j] == k]
            prof = SigmoidProfile(
                kind=k,
                z0=zc[i, None],
                h=h[i, None],
                t0=t0[i, None],
                delta_t=dt[i, None],
                g_mixed=gm[i, None],
                g_deep=gd[i, None],
            )
            t[i] = prof.temperature(z[None, :])
            zz = zc[i, None] + fine[None, :]
            peak[i] = zz[np.arange(i.size), np.argmax(prof.gradient(zz), axis=-1)]
    return z, t + rng.normal(0.0, 0.01, t.shape), peak


#: Real casts with a thermocline (MANIFEST.md) that the resampled set is made from.
REAL = [
    ("ctd/CTD-spiked-unfiltered.cnv.bz2", "temperature"),
    ("ctd/ctd.cnv.gz", "temperature"),
    ("ctd/dPIRX010.cnv", "temperature_2"),
    ("ctd/SBE19plus.cnv", "temperature"),
    ("glider/p5420304.nc", "temperature"),
    ("xbt/XBT.EDF", "temperature"),
]


def real_casts(n: int, seed: int, data) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    """Real casts of ``REAL`` (0.25 m bins, down leg) shifted by 0–40 m and stretched by
    0.8–1.25 in depth, resampled on the 1 m grid, with σ = 0.01 °C of noise.

    Two references for the peak: ``"noise-free fit"``, the default fit of the same
    resampled cast without noise (what the noise moves), and ``"source peak"``, the
    default fit of the source cast on its 0.25 m bins mapped by the same shift and
    stretch (independent of the resampling and of the fit of the resampled cast).
    The third array, ``"binned maximum"``, is the 1 m-binned gradient maximum of the
    noise-free resampled cast (:func:`ctdkit.thermocline_depth`): how far the
    resampling itself moves a peak.
    """
    import ctdkit
    from ctdkit.thermocline import thermocline_depth
    from ctdkit.thermocline.api import fit_input  # the fit's own bins

    rng = np.random.default_rng(seed)
    z = np.arange(LEVELS, dtype=np.float64)
    base = []
    for rel, var in REAL:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ds = ctdkit.read(data / rel)
        ds = ds.isel(cast=0) if "cast" in ds.dims else ds
        b = fit_input(ds, 0.25)
        zz, tt = b["depth"].values, b[var].values
        ok = np.isfinite(zz) & np.isfinite(tt)
        base.append((zz[ok], tt[ok]))
    k = rng.integers(0, len(base), n)
    shift, stretch = rng.uniform(0, 40, n), rng.uniform(0.8, 1.25, n)
    t = np.full((n, LEVELS), np.nan)
    for i in range(n):
        zz, tt = base[k[i]]
        src = zz * stretch[i] + shift[i]
        inside = (z >= src[0]) & (z <= src[-1])
        t[i, inside] = np.interp(z[inside], src, tt)
    source = np.array([fit_arrays(zz, tt).values[0, SIX_PEAK] for zz, tt in base])
    clean = fit_arrays(z, t)
    binned, _ = thermocline_depth(np.broadcast_to(z, t.shape), t)
    peaks = {
        "noise-free fit": clean.values[:, SIX_PEAK],
        "source peak": source[k] * stretch + shift,
        "binned maximum": np.asarray(binned),
    }
    return z, t + rng.normal(0.0, 0.01, t.shape), peaks


def reference_scatter(peaks: dict[str, np.ndarray]) -> None:
    """How well the references of the resampled real casts agree with each other."""
    src = peaks["source peak"]
    for name in ("noise-free fit", "binned maximum"):
        err = np.abs(peaks[name] - src)
        print(
            f"  reference scatter: {name} vs source peak: within 0.25 m "
            f"{np.mean(err <= 0.25):.1%}, 0.5 m {np.mean(err <= 0.5):.1%}, "
            f"1 m {np.mean(err <= 1.0):.1%}"
        )


def generator_floor(z, t, peak) -> None:
    """What the generating family itself gets: the peak within 0.25 m at this noise.

    The tanh casts of :func:`sigmoid_casts` fitted with the ``tanh`` model and the
    logistic ones with ``logistic`` (peak stage, defaults): the share of peaks within
    0.25 m that the noise leaves to a fit of the right shape.  Below 95 % the target
    would be out of reach on this set; above it, the six-parameter figure is the bias
    of its shape (parabolic gradient arcs) on a sech² gradient.
    """
    kind = np.where(np.arange(t.shape[0]) % 2 == 0, "tanh", "logistic")
    for k in ("tanh", "logistic"):
        m = kind == k
        load = open("/proc/loadavg").read().split()[0]
        c0 = time.process_time()
        res = fit_arrays(z, t[m], model=k, column=False)
        cpu = time.process_time() - c0
        zm = res.values[:, res.names.index("z_max_gradient")]
        print(
            f"  floor: the generating family ({k} model on the {m.sum()} {k} casts, peak stage): "
            f"{cpu:.2f} s CPU (load {load}); peaks within 0.25 m "
            f"{np.mean(np.abs(zm - peak[m]) <= 0.25):.1%}"
        )


def _timed(z, t, kw):
    """Best of three wall times (the machine is shared) of fit_arrays(z, t, **kw)."""
    best = None
    for _ in range(3):
        load = open("/proc/loadavg").read().split()[0]
        t0, c0 = time.perf_counter(), time.process_time()
        res = fit_arrays(z, t, **kw)
        dt, cpu = time.perf_counter() - t0, time.process_time() - c0
        if best is None or dt < best[0]:
            best = (dt, cpu, load, res)
    return best


def _curve_fit_loop(z, t, m: int) -> float:
    """Wall seconds per cast of scipy.optimize.curve_fit of the six-parameter model.

    The same model function and starting values (:func:`initial_guess`), the whole cast.
    """
    from scipy.optimize import curve_fit

    g = initial_guess(z, t[:m])
    p0 = SIX.to_public(SIX.guess(g))

    def model(zz, *p):
        return SIX.temperature(zz, **dict(zip(SIX.params, p, strict=True)))

    t0 = time.perf_counter()
    for k in range(m):
        ok = np.isfinite(t[k])
        try:
            curve_fit(model, z[ok], t[k, ok], p0=p0[k], maxfev=2000)
        except (RuntimeError, ValueError):
            pass
    return (time.perf_counter() - t0) / m


VARIANTS = {
    "default (peak + column stages)": {},
    "default, six-parameter peak (peak_models=())": {"peak_models": ()},
    "peak stage only (column=False)": {"column": False},
    "one start, no hold, peak stage only": {"starts": (1.0,), "anchor": None, "column": False},
}


def bench_batch(n: int, data) -> None:
    z, t, peak = sigmoid_casts(n, seed=2)
    sets = {"tanh/logistic between linear layers": (z, t, {"generator": peak})}
    sets["resampled real casts"] = real_casts(n, seed=3, data=data)
    z, t, pub = synthetic(n, seed=1)
    sets["six-parameter model itself (model-generated)"] = (z, t, {"generator": pub[:, 5]})
    fit_arrays(z, t[:50])  # warm-up (and numba compilation)
    for name, (z, t, peaks) in sets.items():
        print(f"\n{name}: {n} casts x {LEVELS} levels")
        if "generator" in peaks and name.startswith("tanh"):
            generator_floor(z, t, peaks["generator"])
        if "source peak" in peaks:
            reference_scatter(peaks)
            peaks = {k: v for k, v in peaks.items() if k != "binned maximum"}
        single = _curve_fit_loop(z, t, min(n, 300))
        print(
            f"  scipy.optimize.curve_fit loop: {single * 1e3:.2f} ms per cast -> "
            f"{single * n:.1f} s for {n} casts"
        )
        for label, kw in VARIANTS.items():
            dt, cpu, load, res = _timed(z, t, kw)
            i = res.names.index("z_max_gradient")
            within = ", ".join(
                f"{np.mean(np.abs(res.values[:, i] - ref) <= 0.25):.1%}"
                + ("" if len(peaks) == 1 else f" of the {key}")
                for key, ref in peaks.items()
            )
            sig = np.mean(res.peak_model[res.success] != "six-parameter")
            print(
                f"  {label}: {dt:.2f} s wall, {cpu:.2f} s CPU (load {load}); "
                f"{single * n / dt:.1f}x the curve_fit loop; success {res.success.mean():.1%}; "
                f"peaks within 0.25 m {within}; mean iterations {res.n_iter.mean():.0f}; "
                f"peak from the sigmoid {sig:.1%}"
            )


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
    here = Path(__file__).resolve().parents[1]
    p.add_argument("--data", type=Path, default=here.parent / "shared" / "data")
    args = p.parse_args()
    print(
        f"{os.cpu_count()} CPUs, load average {' '.join(open('/proc/loadavg').read().split()[:3])}"
    )
    if args.casts:
        bench_batch(args.casts, args.data)
    if args.archive:
        bench_archive(args.archive)


if __name__ == "__main__":
    main()
