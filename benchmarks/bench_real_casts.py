"""Accuracy of the six-parameter fit on every real cast in ../shared/data (run on demand).

The peak (issue 5): ``z_max_gradient`` within 1 m of the maximum of the 1 m-binned
gradient of the down cast, ``z_top < z_max_gradient < z_bottom`` and the RMSE of
the peak (window) stage below 0.1 °C.  The column (issue 13): ``surface_temperature``
within 0.5 °C of the mixed-layer temperature, ``z_top``/``z_bottom`` within 3 m / 6 m
of the first/last depth of the run of 1 m-binned gradients above 10 % of the peak
around it, and ``rmse_column`` (model vs the 1 m-binned cast from the surface to
``z_bottom + (z_bottom - z_top)``) at most 0.4 °C; "sampling-aware" widens the two
depth tolerances to the level spacing at the reference's 10 % points (``max(3 m, gap)``,
``max(6 m, gap)``; the same as the four targets on a dense cast).  The reference is computed here
with plain numpy, not by ctdkit.  This script fits every single cast with the
defaults of :func:`ctdkit.fit_thermocline` and prints one row per cast
(markdown), then the share of the profiles of the multi-profile files (glider
legs, lake days, Argo profiles) that meet each target; then the same for the
held-back files (:data:`HELD_BACK`, chosen before the column stage was tuned and
run only to report).

    python benchmarks/bench_real_casts.py [--data ../shared/data] [--tuning]

The output is kept in ``docs/user/bench_real_casts.txt``.
"""

from __future__ import annotations

import argparse
import time
import warnings
from pathlib import Path

import numpy as np

import ctdkit
from ctdkit import fit_thermocline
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

#: Held back (zoo/MANIFEST.md): single casts, then multi-profile files fitted profile by profile.
HELD_BACK = [
    ("zoo/cnv/hyo2_ITF17019_SBE9_Solander.cnv", "temperature", "Timor Sea, 24 Hz, to 470 m"),
    ("zoo/cnv/us191_ctdPostProcessing_test_FR26.cnv", "temperature", "SBE 911"),
    ("zoo/cnv/odp_hakai_8_binAvg_SBE19plus_01907674_2024_04_11_0009.cnv", "temperature", "1 dbar"),
    ("zoo/cnv/smhi_SBE09_1387_20200414_1152_77_10_0336.cnv", "temperature", "Skagerrak, 0.5 dbar"),
    ("zoo/cnv/mcappola_LMG1701_004.cnv", "temperature", "Antarctic, 1 dbar"),
]
HELD_BACK_MULTI = ["zoo/argo/argopydata_2901780_prof.nc", "zoo/argo/argopydata_5900865_prof.nc"]


def reference(z, t, frac=0.1):
    """1 m-binned reference of a down cast, in plain numpy (independent of ctdkit).

    Bins ``[k, k+1)`` m; G = −ΔT/Δz between consecutive non-empty bins at the
    midpoint of their centres; the peak; the run of G above ``frac`` of the peak
    around it (its first and last depth: ``top``, ``bottom``); the mean binned
    temperature above ``top`` (the mixed layer); the distance between the two bins
    whose midpoint is ``top`` / ``bottom`` (``top_gap``, ``bottom_gap``: 1 m on a dense
    cast, the level spacing of a coarse one).  None for fewer than 3 bins.
    """
    z, t = np.ravel(np.asarray(z, float)), np.ravel(np.asarray(t, float))
    ok = np.isfinite(z) & np.isfinite(t) & (z >= 0)
    z, t = z[ok], t[ok]
    k = np.floor(z).astype(int)
    ks = np.unique(k)
    if ks.size < 3:
        return None
    tb = np.array([t[k == j].mean() for j in ks])
    zb = ks + 0.5
    g = -np.diff(tb) / np.diff(zb)
    zm = 0.5 * (zb[1:] + zb[:-1])
    p = int(np.argmax(g))
    i = j = p
    while i > 0 and g[i - 1] > frac * g[p]:
        i -= 1
    while j < g.size - 1 and g[j + 1] > frac * g[p]:
        j += 1
    above = tb[zb <= zm[i]]
    return {
        "peak": zm[p],
        "top": zm[i],
        "bottom": zm[j],
        "t_mixed": float(above.mean()) if above.size else np.nan,
        "top_gap": zb[i + 1] - zb[i],
        "bottom_gap": zb[j + 1] - zb[j],
    }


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


def _column_ok(p, fit, ref, top_tol, bottom_tol):
    return (
        bool(fit.success)
        and bool(fit.column)
        and abs(p["surface_temperature"] - ref["t_mixed"]) <= 0.5
        and abs(p["z_top"] - ref["top"]) <= top_tol
        and abs(p["z_bottom"] - ref["bottom"]) <= bottom_tol
        and fit.rmse_column <= 0.4
    )


def _scores(fit, ref):
    """Peak (within 1 m, order, peak RMSE < 0.1 °C) and column targets of a one-cast fit.

    ``col`` is the issue's four column targets; ``col_s`` the same with the depth
    tolerances widened to the level spacing at the reference's 10 % points
    (``max(3 m, top_gap)``, ``max(6 m, bottom_gap)``): a 1 m-binned "10 % point" of
    levels 10 m apart is the midpoint of a 10 m gap, so no fit can be held to 3 m of it.
    """
    p = {k: float(v) for k, v in fit.params.items()}
    ok = bool(fit.success)
    peak = ok and abs(p["z_max_gradient"] - ref["peak"]) <= 1.0
    order = ok and p["z_top"] < p["z_max_gradient"] < p["z_bottom"]
    good = ok and fit.rmse_peak < 0.1
    col = _column_ok(p, fit, ref, 3.0, 6.0)
    col_s = _column_ok(p, fit, ref, max(3.0, ref["top_gap"]), max(6.0, ref["bottom_gap"]))
    return p, ok, peak, order, good, col, col_s


def _f(v, fmt=".1f"):
    return format(v, fmt) if np.isfinite(v) else "–"


def single(data: Path, casts) -> None:
    print(
        "| cast | variable | 1 m max [m] | z_max [m] | peak RMSE [°C] | peak ok |"
        " T mixed / T0 [°C] | 10 % top / z_top [m] | 10 % bottom / z_bottom [m] |"
        " column RMSE [°C] | column ok | sampling-aware | message |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for rel, var, _ in casts:
        ds = _read(data / rel)
        if "cast" in ds.dims:
            ds = ds.isel(cast=0)
        fit = fit_thermocline(ds, variable=var)
        d = _down(ds)
        ref = reference(np.broadcast_to(d["depth"].values, d[var].shape), d[var].values)
        p, ok, peak, order, good, col, col_s = _scores(fit, ref)
        msg = str(fit.message)
        msg = msg if len(msg) < 60 else msg[:57] + "..."
        print(
            f"| {rel} | {var} | {ref['peak']:.1f} | {_f(p['z_max_gradient'], '.2f')} |"
            f" {_f(fit.rmse_peak, '.3f')} | {'yes' if peak and order and good else 'no'} |"
            f" {ref['t_mixed']:.2f} / {_f(p['surface_temperature'], '.2f')} |"
            f" {ref['top']:.1f} / {_f(p['z_top'])} | {ref['bottom']:.1f} / {_f(p['z_bottom'])} |"
            f" {_f(fit.rmse_column, '.3f')} | {'yes' if col else 'no'} |"
            f" {'yes' if col_s else 'no'} | {msg} |"
        )


def _legs(ds):
    """Every leg of a raw glider file as its own raw cast."""
    ds = ds.isel(sample=np.flatnonzero(np.isfinite(ds["depth"].values)))
    legs = ctdkit.split_legs(ds, min_span=5.0)
    return [
        legs.isel(sample=np.flatnonzero(legs["leg"].values == k)) for k in range(legs.sizes["legs"])
    ]


def _resampled(data: Path, casts, spacing: float) -> list:
    """Each cast of ``casts`` (1 m-binned down cast) as levels ``spacing`` m apart, 4 offsets.

    Linear interpolation of the 1 m bins at ``spacing`` [m] from the first bin plus
    0, 1/4, 1/2, 3/4 of the spacing: real casts at an Argo core float's 10 dbar.
    """
    import xarray as xr

    out = []
    for rel, var, _ in casts:
        ds = _read(data / rel)
        if "cast" in ds.dims:
            ds = ds.isel(cast=0)
        d = _down(ds)
        z = np.ravel(np.broadcast_to(d["depth"].values, d[var].shape))
        t = np.ravel(d[var].values)
        ok = np.isfinite(z) & np.isfinite(t) & (z >= 0)
        k = np.floor(z[ok]).astype(int)
        ks = np.unique(k)
        tb = np.array([t[ok][k == j].mean() for j in ks])
        for off in np.arange(4) * spacing / 4:
            lv = np.arange(ks[0] + 0.5 + off, ks[-1] + 0.5, spacing)
            out.append(
                xr.Dataset(
                    {"temperature": ("depth", np.interp(lv, ks + 0.5, tb))}, coords={"depth": lv}
                )
            )
    return out


def _profiles(ds):
    return [ds.isel(cast=i) for i in range(ds.sizes["cast"])]


def multi(sets) -> None:
    print()
    print(
        "| profiles | n | fitted | z_max within 1 m | top < z_max < bottom | peak RMSE < 0.1 °C |"
        " peak: all three | column fitted | column: all four | sampling-aware |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for name, casts in sets:
        counts = np.zeros(8, dtype=int)
        for c in casts:
            fit = fit_thermocline(c)
            d = _down(c)
            ref = reference(
                np.broadcast_to(d["depth"].values, d["temperature"].shape), d["temperature"].values
            )
            if ref is None:
                continue
            _, ok, peak, order, good, col, col_s = _scores(fit, ref)
            counts += [
                ok,
                peak,
                order,
                good,
                peak and order and good,
                ok and fit.column,
                col,
                col_s,
            ]
        print(f"| {name} | {len(casts)} | " + " | ".join(str(c) for c in counts) + " |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    here = Path(__file__).resolve().parents[1]
    parser.add_argument("--data", type=Path, default=here.parent / "shared" / "data")
    parser.add_argument(
        "--tuning", action="store_true", help="the tuning set only (not the held-back files)"
    )
    args = parser.parse_args()
    data = args.data
    t0 = time.perf_counter()
    print("Tuning set\n")
    single(data, SINGLE)
    sets = []
    lake = _read(data / "lake/Sparkling.daily.wtr")
    sets.append(("lake/Sparkling.daily.wtr (days)", _profiles(lake)))
    for rel in ("glider/dfo-eva035-20190718.nc", "glider/p5420304.nc", "glider/voto_nrt.nc"):
        sets.append((f"{rel} (legs)", _legs(_read(data / rel))))
    for rel in ("argo/D4902337_219.nc", "argo/D4903224_012.nc"):
        sets.append((f"{rel} (profiles)", _profiles(_read(data / rel))))
    dense = SINGLE[:8] + [SINGLE[-1]]  # the CTD, glider and XBT casts
    sets.append(
        ("the 9 dense casts above at 10 m levels (4 offsets)", _resampled(data, dense, 10.0))
    )
    multi(sets)
    if args.tuning:
        return
    print("\nHeld-back set\n")
    single(data, HELD_BACK)
    multi([(f"{rel} (profiles)", _profiles(_read(data / rel))) for rel in HELD_BACK_MULTI])
    print(f"\n({time.perf_counter() - t0:.1f} s)")


if __name__ == "__main__":
    main()
