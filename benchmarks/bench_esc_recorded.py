"""ESC replay with the recorded-data defaults on real casts: distance to the 1 m-binned maximum.

Run on demand from the repository root (a few minutes)::

    python benchmarks/bench_esc_recorded.py [--held-back]

For each cast ``replay(ds)`` runs with its defaults (thesis §7.3 gains, four
profiles, ESC from the largest measured gradient, limits from the data's
useful range) and the final Ẑ_MAF is compared with the depth of the largest
1 m-binned gradient of the cast (``thermocline_depth(..., spacing=1)``) below
3 m and within the mission limits.  The same maximum with the bin edges
shifted by 0.25, 0.5 and 0.75 m (:data:`PHASES`) says when that reference is
itself ill-defined (two near-equal steps that 1 m bins split differently).
The casts were split into a tuning set
(:data:`TUNING`, used while choosing the defaults) and a held-back set
(:data:`HELD_BACK`, run only at the end).
"""

from __future__ import annotations

import argparse
import sys
import time
import warnings
from pathlib import Path

import numpy as np

from ctdkit.esc import ESCConfig, field_from_dataset, replay
from ctdkit.esc.replay import cast_leg
from ctdkit.io import read
from ctdkit.thermocline import thermocline_depth

ROOT = Path(__file__).resolve().parent.parent
#: Casts used while choosing the defaults (file, lake day indices or None).
TUNING = (
    ("ctd/CTD_with_sigma_e00.cnv", None),
    ("ctd/SBE19plus.cnv", None),
    ("argo/D4901079_007.nc", None),
    ("argo/D4902337_219.nc", None),
    ("lake/Sparkling.daily.wtr", range(0, 200, 20)),
    ("glider/dfo-eva035-20190718.nc", None),
)
#: Casts run only at the end.
HELD_BACK = (
    ("ctd/dPIRX010.cnv", None),
    ("ctd/small.cnv.bz2", None),
    ("ctd/ctd.cnv.gz", None),
    ("argo/D2902269_009.nc", None),
    ("argo/D4903224_012.nc", None),
    ("glider/p5420304.nc", None),
    ("lake/Sparkling.daily.wtr", range(10, 200, 20)),
    ("zoo/other/hyo2_aml_seacast_440_sample.csv", None),
    ("zoo/glider/seagliderOG1_p0050003_20080606.nc", None),
    ("zoo/argo/argopydata_D6901929_001D.nc", None),
)


def shared_data() -> Path | None:
    for c in (ROOT.parent / "shared" / "data", ROOT / ".." / ".." / "shared" / "data"):
        if (c / "MANIFEST.md").is_file():
            return c.resolve()
    return None


#: Offsets of the 1 m bins' edges [m] for the bin-phase check (:func:`binned_max`).
PHASES = (0.0, 0.25, 0.5, 0.75)


def binned_max(ds, z_lo: float, z_hi: float, phase: float = 0.0) -> tuple[float, float]:
    """Depth and value of the largest 1 m-binned gradient of the replayed leg within [z_lo, z_hi].

    The leg is the one the replay bins (:func:`ctdkit.esc.replay.cast_leg`:
    the down profile ``prepare`` keeps), not the file's first down leg.
    """
    if "depth" in ds.dims:
        z, t = ds["depth"].values, ds["temperature"].values
    else:
        leg = cast_leg(ds, "down")
        z, t = leg["depth"].values, leg["temperature"].values
    ok = np.isfinite(z) & np.isfinite(t) & (z >= z_lo) & (z <= z_hi)
    d, g = thermocline_depth(z[ok] + phase, t[ok], spacing=1.0)
    return float(d) - phase, float(g)


def casts(data: Path, items):
    for name, days in items:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ds = read(data / name)
        if "cast" in ds.dims and days is not None:
            for i in days:
                yield f"{name}[{i}]", ds.isel(cast=i)
        else:
            if "cast" in ds.dims:
                ds = ds.isel(cast=0)
            yield name, ds


def run(data: Path, items, dt: float) -> list[dict]:
    rows = []
    for name, ds in casts(data, items):
        t0 = time.perf_counter()
        try:
            field = field_from_dataset(ds)
            from ctdkit.esc.recorded import recorded_config

            cfg = recorded_config(field, ESCConfig(dt=dt))
            r = replay(field, cfg)
        except ValueError as e:
            print(f"{name:48s} skipped: {e}")
            continue
        s = r.summary()
        z_b, g_b = binned_max(ds, cfg.z_top - cfg.dist, cfg.z_bottom + cfg.dist)
        err = s["z_hat_maf_final"] - z_b
        z_ph = [binned_max(ds, cfg.z_top - cfg.dist, cfg.z_bottom + cfg.dist, p)[0] for p in PHASES]
        err_any = min(abs(s["z_hat_maf_final"] - zp) for zp in z_ph)
        rows.append({"cast": name, "err": err, "err_any": err_any, "phase_spread": np.ptp(z_ph)})
        print(
            f"{name[-48:]:48s} z {cfg.z_top:5.2f}-{cfg.z_bottom:6.1f} m  1 m max {z_b:6.1f} m "
            f"({g_b:5.2f} °C/m)  Ẑ_MAF {s['z_hat_maf_final']:6.2f}  err {err:+6.2f}  "
            f"{s['maximum_held']:6s} conv {s['converged']!s:5s} phases ±{np.ptp(z_ph) / 2:4.2f} m "
            f"{time.perf_counter() - t0:4.1f} s"
        )
    return rows


def report(label: str, rows: list[dict]) -> None:
    err = np.abs([r["err"] for r in rows])
    print(
        f"{label}: {int((err <= 1.0).sum())}/{err.size} casts within 1 m of the 1 m-binned "
        f"maximum (median |error| {np.median(err):.2f} m, worst {err.max():.2f} m)"
    )
    any_ = np.array([r["err_any"] for r in rows])
    moved = [r["cast"] for r in rows if r["phase_spread"] > 1.0]
    print(
        f"{label}: {int((any_ <= 1.0).sum())}/{any_.size} within 1 m of the maximum at one of "
        f"the bin phases {PHASES} m; the maximum moves > 1 m with the phase on: "
        + (", ".join(moved) or "none")
    )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--held-back", action="store_true", help="also run the held-back casts")
    ap.add_argument("--dt", type=float, default=0.01, help="step [s] (default 0.01)")
    args = ap.parse_args(argv)
    data = shared_data()
    if data is None:
        print("../shared/data not found", file=sys.stderr)
        return 1
    tune = run(data, TUNING, args.dt)
    report("tuning", tune)
    if args.held_back:
        held = run(data, HELD_BACK, args.dt)
        report("tuning", tune)
        report("held back", held)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
