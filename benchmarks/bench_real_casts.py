"""Accuracy of the six-parameter fit on every real cast in ../shared/data (run on demand).

Issue 5 asks, on the real casts that have a thermocline, for ``z_max_gradient``
within 1 m of the maximum of the 1 m-binned gradient of the down cast, ``z_top <
z_max_gradient < z_bottom`` and an RMSE below 0.1 °C.  This script fits every
single cast with the defaults of :func:`ctdkit.fit_thermocline` and prints one
row per cast (markdown), then the share of the profiles of the multi-profile
files (glider legs, lake days, Argo's second profiles) that meet each target.

    python benchmarks/bench_real_casts.py [--data ../shared/data]

The output is kept in ``docs/user/bench_real_casts.txt``.
"""

from __future__ import annotations

import argparse
import time
import warnings
from pathlib import Path

import numpy as np

import ctdkit
from ctdkit import fit_thermocline, thermocline_depth
from ctdkit.processing import apply_flags

#: (file, variable, what MANIFEST.md says)
SINGLE = [
    ("ctd/CTD_with_sigma_e00.cnv", "temperature", "seasonal thermocline, steps at 35/38/41 m"),
    ("ctd/CTD-spiked-unfiltered.cnv.bz2", "temperature", "24 Hz, -0.74 °C/m at 60 m"),
    ("ctd/small.cnv.bz2", "temperature", "shallow, weak, in-air scans"),
    ("ctd/ctd.cnv.gz", "temperature", "Halifax, -1.61 °C/m at 5 m"),
    ("ctd/BED0302.CNV", "temperature", "same cast untrimmed, garbage first scan"),
    ("ctd/dPIRX010.cnv", "temperature_2", "secondary sensor, steps at 61 and 69 m"),
    ("ctd/SBE19plus.cnv", "temperature", "4 Hz, soak and loops, steps at 6 and 10 m"),
    ("glider/p5420304.nc", "temperature", "Seaglider dive, down cast"),
    ("argo/D4901079_007.nc", "temperature", "10 dbar levels"),
    ("argo/D2902269_009.nc", "temperature", "10 dbar QC'd levels"),
    ("argo/D4902337_219.nc", "temperature", "2 dbar, two steps, surface artefact"),
    ("argo/D4903224_012.nc", "temperature", "2 dbar, diffuse 100-200 m"),
    ("ctd/d201211_0011.cnv.gz", "temperature", "Arctic: T rises with depth"),
    ("ctd/d200321-001.ctd.gz", "temperature", "no classic thermocline"),
    ("ctd/sta0860.cnv", "temperature", "well mixed (negative control)"),
    ("ctd/missing_whitespace.cnv", "temperature", "well mixed"),
    ("xbt/XBT.EDF", "temperature", "wire break at 84 m"),
]


def _read(path: Path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return ctdkit.read(path)


def _down(ds):
    """The down leg (all samples when there is none) with the QC flags applied."""
    try:
        ds = ctdkit.select_leg(ds, "down")
    except ValueError:
        pass
    return apply_flags(ds)


def _meets(fit, i, ref):
    p = {k: float(np.ravel(v)[i]) for k, v in fit.params.items()}
    rmse = float(np.ravel(fit.rmse)[i])
    ok = bool(np.ravel(fit.success)[i])
    peak = ok and abs(p["z_max_gradient"] - ref) <= 1.0
    order = ok and p["z_top"] < p["z_max_gradient"] < p["z_bottom"]
    good = ok and rmse < 0.1
    return p, rmse, ok, peak, order, good


def single(data: Path) -> None:
    print(
        "| cast | variable | 1 m max [m] | z_max [m] | top–bottom [m] | RMSE [°C] | levels |"
        " all three | message |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for rel, var, _ in SINGLE:
        ds = _read(data / rel)
        if "cast" in ds.dims:
            ds = ds.isel(cast=0)
        fit = fit_thermocline(ds, variable=var)
        d = _down(ds)
        ref = float(thermocline_depth(d["depth"].values, d[var].values, spacing=1.0)[0])
        p, rmse, ok, peak, order, good = _meets(fit, 0, ref)
        span = f"{p['z_top']:.1f}–{p['z_bottom']:.1f}" if ok else "–"
        zm = f"{p['z_max_gradient']:.2f}" if ok else "–"
        rm = f"{rmse:.3f}" if np.isfinite(rmse) else "–"
        msg = str(np.ravel(fit.message)[0])
        msg = msg if len(msg) < 60 else msg[:57] + "..."
        print(
            f"| {rel} | {var} | {ref:.1f} | {zm} | {span} | {rm} | {int(np.ravel(fit.n)[0])} |"
            f" {'yes' if peak and order and good else 'no'} | {msg} |"
        )


def _legs(ds):
    """Every leg of a raw glider file as its own raw cast."""
    ds = ds.isel(sample=np.flatnonzero(np.isfinite(ds["depth"].values)))
    legs = ctdkit.split_legs(ds, min_span=5.0)
    return [
        legs.isel(sample=np.flatnonzero(legs["leg"].values == k)) for k in range(legs.sizes["legs"])
    ]


def multi(data: Path) -> None:
    print()
    print(
        "| profiles | n | fitted | z_max within 1 m | top < z_max < bottom | RMSE < 0.1 °C |"
        " all three |"
    )
    print("|---|---|---|---|---|---|---|")
    sets = []
    lake = _read(data / "lake/Sparkling.daily.wtr")
    sets.append(
        ("lake/Sparkling.daily.wtr (days)", [lake.isel(cast=i) for i in range(lake.sizes["cast"])])
    )
    for rel in ("glider/dfo-eva035-20190718.nc", "glider/p5420304.nc", "glider/voto_nrt.nc"):
        sets.append((f"{rel} (legs)", _legs(_read(data / rel))))
    for rel in ("argo/D4902337_219.nc", "argo/D4903224_012.nc"):
        a = _read(data / rel)
        sets.append((f"{rel} (profiles)", [a.isel(cast=i) for i in range(a.sizes["cast"])]))
    for name, casts in sets:
        counts = np.zeros(5, dtype=int)
        for c in casts:
            fit = fit_thermocline(c)
            d = _down(c)
            ref = float(thermocline_depth(d["depth"].values, d["temperature"].values)[0])
            _, _, ok, peak, order, good = _meets(fit, 0, ref)
            counts += [ok, peak, order, good, peak and order and good]
        print(f"| {name} | {len(casts)} | " + " | ".join(str(c) for c in counts) + " |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    here = Path(__file__).resolve().parents[1]
    parser.add_argument("--data", type=Path, default=here.parent / "shared" / "data")
    args = parser.parse_args()
    t0 = time.perf_counter()
    single(args.data)
    multi(args.data)
    print(f"\n({time.perf_counter() - t0:.1f} s)")


if __name__ == "__main__":
    main()
