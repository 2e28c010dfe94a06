"""Tracker comparison: the suite table, the improved-ESC goal sweep, plots and speed.

Run on demand from the repository root (≈ 1 min on the shared 2-core machine)::

    python benchmarks/bench_trackers.py [--duration 2500] [--dt 0.01] [--quick] [--speed]

Writes ``docs/user/trackers_suite.csv`` (the table of docs/user/70_trackers.rst),
``docs/user/trackers_goal.csv``, ``docs/user/trackers_recorded.csv`` (recorded
T(z, t): the lake chain and glider logs, with the oracle bounds and the
back-off re-scan timer beside the trackers; ``--recorded`` runs only that),
``docs/user/trackers_bounds.csv`` (the oracle at information delays 0-300 s;
``--bounds`` runs only that) and the figures ``docs/_static/trackers_*.png``,
and prints everything.  Real casts are taken from ``../shared/data`` when found.
``--speed`` prints only the speed table (CPU time of ``track()`` per tracker:
compiled loop, Python ``step()`` path, original (for esc-rescan, newer than the
compiled loop: its Python path); ≈ 30 s).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

# this checkout's ctdkit, not an installed one (a worktree would benchmark another branch)
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from ctdkit.analytic import GaussianProfile  # noqa: E402
from ctdkit.esc import ESCConfig, field_from_dataset  # noqa: E402
from ctdkit.plot import plot_tracks  # noqa: E402
from ctdkit.trackers import (  # noqa: E402
    TRACKERS,
    compare,
    compare_suite,
    make_tracker,
    suite_table,
    to_markdown,
    track,
)

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
#: Real casts (file under ../shared/data, label).
REAL = (("ctd/SBE19plus.cnv", "SBE19plus.cnv"), ("ctd/ctd.cnv.gz", "ctd.cnv.gz (Halifax)"))


def shared_data() -> Path | None:
    for c in (ROOT.parent / "shared" / "data", ROOT / ".." / ".." / "shared" / "data"):
        if (c / "MANIFEST.md").is_file():
            return c.resolve()
    return None


def _round(v: object) -> object:
    if not isinstance(v, float) or not np.isfinite(v):
        return v
    return float(f"{v:.3g}") if abs(v) < 1000 else round(v)


def rounded(df: pd.DataFrame) -> pd.DataFrame:
    out = df.copy().astype(object)
    for col in out.columns:
        out[col] = [_round(v) for v in out[col]]
    return out


def real_fields(data: Path | None, cfg: ESCConfig) -> list[tuple[str, object, ESCConfig]]:
    if data is None:
        print("../shared/data not found: no real casts")
        return []
    import warnings

    from ctdkit.io import read

    out = []
    for rel, label in REAL:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            field = field_from_dataset(read(data / rel))
        out.append((label, field, cfg.replace(z_bottom=float(field.depth[-1]))))
    return out


#: Recorded T(z, t) fields of ../shared/data for the moving-thermocline comparison (tuning set).
RECORDED = (
    ("lake/Sparkling.daily.wtr", "Sparkling Lake chain"),
    ("glider/dfo-eva035-20190718.nc", "SeaExplorer dfo-eva035"),
    ("glider/voto_nrt.nc", "SeaExplorer voto (Baltic)"),
    ("glider/p5420304.nc", "Seaglider SG542 dive"),
    ("zoo/glider/oceglider_ga_538-20151124T1730-delayed.nc", "Slocum ga_538"),
    ("zoo/glider/seagliderOG1_p0050003_20080606.nc", "Seaglider sg005 dive"),
)
#: Held back (chosen before the re-scan policy was tuned, run only for the final figures):
#: two Slocum science segments, a SeaExplorer sub-sampled log and one month of the lake
#: chain replayed on its own (``cast`` rows 60-90: 2009-07-01 to 07-31).
HELD_BACK = (
    ("zoo/slocum/electa-2023-143-00-050.tbd", "Slocum electa (held back)"),
    ("zoo/slocum/maria-997-2022-165-0-10.tbd", "Slocum maria-997 (held back)"),
    ("zoo/other/oceglider_sea019.54.gli.sub.100.gz", "SeaExplorer sea019 (held back)"),
    ("lake/Sparkling.daily.wtr#60:91", "Sparkling Lake July (held back)"),
)


def recorded_field(data: Path, rel: str):
    """The T(z, t) of ``rel`` (``path#a:b``: casts a to b − 1 of a chain only)."""
    import warnings

    from ctdkit.io import read

    path, _, rows = rel.partition("#")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = read(data / path)
        if rows:
            a, b = (int(v) for v in rows.split(":"))
            ds = ds.isel(cast=slice(a, b))
        return field_from_dataset(ds, time_varying=True)


def nearest_leg(field):
    """The legs of a yo-yo field held until half-way to the next one (no blend)."""
    from ctdkit.esc import field_from_profiles

    legs, t = field.temperature[::8], field.times[::8]  # field_from_profiles' 8 substeps
    half = (t[:-1] + t[1:]) / 2
    lo, hi = np.r_[t[0], half + 1.0], np.r_[half, t[-1]]
    times = np.column_stack([lo, hi]).ravel()
    rows = np.repeat(legs, 2, axis=0)
    return field_from_profiles(times, field.depth, rows, name="nearest leg", substeps=1)


#: The re-scan timer with back-off, measured beside the defaults (a row, not a default):
#: chosen on the tuning set, where neighbouring settings give the lake chain 87-94 %.
TIMER = {"a2": 0.4, "every": 1200.0, "backoff": 2.0}
TIMER_ROW = "esc-rescan+timer"
#: Information delays [s] of the oracle rows beside the kinematic oracle (delay 0).
ORACLE_DELAYS = (60.0,)


def bounds(field, fcfg: ESCConfig, z0: float, duration: float) -> list:
    """The oracle's runs on ``field`` (kinematic, then each of :data:`ORACLE_DELAYS`)."""
    from ctdkit.trackers import OracleTracker

    runs = []
    for delay in (0.0, *ORACLE_DELAYS):
        o = OracleTracker(field, delay=delay, z_top=fcfg.z_top, z_bottom=fcfg.z_bottom)
        runs.append(track(field, o, fcfg, duration=duration, start_depth=z0, rng=0))
    return runs


#: Information delays [s] of the bound table (:func:`bounds_table`).
SWEEP_DELAYS = (0.0, 30.0, 60.0, 120.0, 300.0)


def bounds_table(cfg: ESCConfig, data: Path | None) -> pd.DataFrame:
    """The oracle's fraction within 1 m on every recorded field: delays, and half the speed.

    Writes ``docs/user/trackers_bounds.csv`` (percent, raw / over the clear time).
    """
    from ctdkit.esc.recorded import recorded_config, truth_flags
    from ctdkit.esc.replay import reachable_truth, scaled_field
    from ctdkit.trackers import OracleTracker, default_start, truth_columns

    if data is None:
        print("../shared/data not found: no recorded fields")
        return pd.DataFrame()
    rows = []
    for rel, label in (*RECORDED, *HELD_BACK):
        field = recorded_field(data, rel)
        fcfg = recorded_config(field, cfg)
        scaled = scaled_field(field)[0]
        truth = reachable_truth(scaled, fcfg)
        flags = truth_flags(truth, fcfg)
        duration = max(2500.0, float(scaled.times[-1]))
        z0 = default_start(truth, fcfg)
        row = {"field": label}
        for speed, delay in [(0.5, d) for d in SWEEP_DELAYS] + [(0.25, 0.0)]:
            o = OracleTracker(truth, speed=speed, delay=delay, z_top=fcfg.z_top,
                              z_bottom=fcfg.z_bottom)  # fmt: skip
            r = track(truth, o, fcfg, duration=duration, start_depth=z0, rng=0)
            clear = truth_columns(r, flags)["fraction_within_1m_clear"]
            key = f"{delay:g} s" if speed == 0.5 else f"{speed:g} m/s"
            row[key] = f"{100 * r.metrics.fraction_within_1m:.1f} / {100 * (clear or 0.0):.1f}"
        rows.append(row)
    df = pd.DataFrame(rows)
    df.to_csv(DOCS / "user" / "trackers_bounds.csv", index=False)
    print(to_markdown(df))
    print("wrote docs/user/trackers_bounds.csv")
    return df


def recorded(cfg: ESCConfig, data: Path | None) -> pd.DataFrame:
    """Every tracker on the recorded T(z, t) fields (chain, glider logs); table + figure.

    Beside the trackers: the oracle bounds (:func:`bounds`) and ``esc-rescan`` with the
    re-scan timer :data:`TIMER` (row :data:`TIMER_ROW`).
    """
    from ctdkit.esc.recorded import recorded_config, truth_flags
    from ctdkit.esc.replay import reachable_truth, scaled_field
    from ctdkit.trackers import truth_columns

    if data is None:
        print("../shared/data not found: no recorded fields")
        return pd.DataFrame()
    rows, runs, timers = [], {}, {}
    for (rel, label), held in [(r, False) for r in RECORDED] + [(r, True) for r in HELD_BACK]:
        t0 = time.perf_counter()
        field = recorded_field(data, rel)
        fcfg = recorded_config(field, cfg)
        scaled, scale = scaled_field(field)
        c = compare(scaled, TRACKERS, fcfg, time_scale=1.0)
        truth = reachable_truth(scaled, fcfg)
        flags = truth_flags(truth, fcfg)
        runs[label] = c
        span = float(scaled.times[-1])
        duration = c.results["esc"].metrics.duration_s
        timer = track(truth, make_tracker("esc-rescan", fcfg, **TIMER), fcfg, duration=duration,
                      start_depth=c.start_depth, rng=0)  # fmt: skip
        timers[label] = timer
        extra = [*bounds(truth, fcfg, c.start_depth, duration), timer]
        for r in [*c.results.values(), *extra]:
            name = TIMER_ROW if r is timer else r.metrics.tracker
            rows.append({"field": label, "held_back": held, "time_scale": round(scale, 2),
                         "span_s": round(span), "z_bottom": fcfg.z_bottom,
                         **r.metrics.row(), "tracker": name,
                         **truth_columns(r, flags)})  # fmt: skip
        print(f"{label}: {time.perf_counter() - t0:.0f} s")
    df = rounded(pd.DataFrame(rows))
    df.to_csv(DOCS / "user" / "trackers_recorded.csv", index=False)
    print(to_markdown(df))
    improved = ["esc-newton", "esc-scan", "esc-profile", "esc-rescan"]
    cols = ["fraction_within_1m", "fraction_within_1m_clear"]
    with_timer = [*improved, TIMER_ROW]
    for what, names in (("improved ESC", improved), ("improved ESC or timer", with_timer)):
        best = df[df["tracker"].isin(names)].groupby("field", sort=False)[cols].max()
        print(f"best {what} per field:\n" + to_markdown(best.reset_index()))
    oracle = df[df["tracker"].str.startswith("oracle")].pivot(index="field", columns="tracker",
                                                                values=cols[0])  # fmt: skip
    print("oracle bounds (fraction within 1 m):\n" + to_markdown(oracle.reset_index()))
    static = DOCS / "_static"
    fields = list(runs)
    fig, axes = plt.subplots(2, 1, figsize=(11, 7.5), layout="constrained", sharex=True)
    bars_of = [*TRACKERS, TIMER_ROW]
    width = 0.8 / len(bars_of)
    x = np.arange(len(fields))
    for i, name in enumerate(bars_of):
        sub = df[df["tracker"] == name].set_index("field").reindex(fields)
        bars = axes[0].bar(x + i * width, sub["fraction_within_1m"].fillna(0.0), width, label=name)
        clear = sub["fraction_within_1m_clear"].astype(float).fillna(0.0)
        axes[0].scatter(x + i * width, clear, s=9, color="k", marker="_", zorder=3)
        axes[1].bar(x + i * width, sub["energy_J"] / sub["span_s"], width,
                    color=bars.patches[0].get_facecolor())  # fmt: skip
    axes[1].set_xticks(x + 0.4 - width / 2, fields, rotation=30, ha="right", fontsize="small")
    for name, style in (("oracle", "-"), *((f"oracle+{d:g}s", "--") for d in ORACLE_DELAYS)):
        sub = df[df["tracker"] == name].set_index("field").reindex(fields)
        axes[0].hlines(sub["fraction_within_1m"].astype(float), x - width, x + 0.8, color="k",
                       ls=style, lw=1.5, label=f"{name} (bound)")  # fmt: skip
    axes[0].axhline(0.9, color="k", ls=":", lw=1)
    axes[0].axvline(len(RECORDED) - 0.1, color="0.5", lw=1)
    axes[0].set(ylabel="fraction of time within 1 m\n(after first lock; –: over the clear time)",
                ylim=(0, 1.05))  # fmt: skip
    axes[1].set(ylabel="mean thruster power [W]")
    axes[1].legend(*axes[0].get_legend_handles_labels(), fontsize="small", ncol=4, loc="upper left",
                   framealpha=0.9)  # fmt: skip
    fig.savefig(static / "trackers_recorded.png", dpi=80)
    plt.close(fig)
    lake = runs.get("Sparkling Lake chain")
    if lake is not None:
        keep = ("esc", "esc-scan", "esc-rescan", "peak")
        sub = {k: v for k, v in lake.results.items() if k in keep}
        sub[TIMER_ROW] = timers["Sparkling Lake chain"]
        fig, ax = plt.subplots(figsize=(10, 4.2), layout="constrained")
        plot_tracks(sub, ax=ax, variable="estimate")
        ax.set_xlabel("replay time [s] (199 days replayed 199× faster)")
        fig.savefig(static / "trackers_lake_chain.png", dpi=80)
        plt.close(fig)
    dfo = recorded_field(data, RECORDED[1][0])
    dcfg = recorded_config(dfo, cfg)
    for build, what in ((lambda f: f, "linear blend"), (nearest_leg, "nearest leg")):
        c = compare(scaled_field(build(dfo))[0], ["esc-scan", "esc-rescan"], dcfg, time_scale=1.0)
        fr = {k: v.metrics.fraction_within_1m for k, v in c.results.items()}
        print(f"dfo-eva035 between legs by {what}: within 1 m {fr}")
    print("wrote docs/user/trackers_recorded.csv, docs/_static/trackers_recorded.png")
    return df


def suite(cfg: ESCConfig, duration: float, data: Path | None) -> pd.DataFrame:
    t0 = time.perf_counter()
    df = compare_suite(config=cfg, duration=duration, progress=True)
    rows = df.to_dict("records")
    for label, field, fcfg in real_fields(data, cfg):
        c = compare(field, TRACKERS, fcfg, duration=duration)
        rows += [{"profile": label, "start_depth": c.start_depth, **r} for r in c.rows()]
    table = rounded(suite_table(rows))
    table.to_csv(DOCS / "user" / "trackers_suite.csv", index=False)
    print(to_markdown(table))
    print(f"suite: {time.perf_counter() - t0:.0f} s")
    return table


def goal_sweep(cfg: ESCConfig, duration: float) -> pd.DataFrame:
    """Thesis ESC vs Newton ESC on Gaussian peaks 0.1–2 °C/m, σ 1–5 m, starts ±5 m."""
    rows = []
    for g in (0.1, 0.5, 1.0, 2.0):
        for sigma in (1.0, 2.0, 5.0):
            prof = GaussianProfile(g=g, sigma=sigma)
            for offset in (-5.0, 5.0):
                c = compare(prof, ["esc", "esc-newton", "esc-scan"], cfg, duration=duration,
                            start_depth=15.0 + offset)  # fmt: skip
                m = {k: v.metrics for k, v in c.results.items()}
                e, n, s = m["esc"], m["esc-newton"], m["esc-scan"]
                rows.append({
                    "g": g, "sigma": sigma, "start": 15.0 + offset,
                    "esc_t_converge_s": e.t_converge_s, "newton_t_converge_s": n.t_converge_s,
                    "scan_t_converge_s": s.t_converge_s,
                    "esc_sse_m": e.steady_state_error_m, "newton_sse_m": n.steady_state_error_m,
                    "esc_crossings": e.crossings, "newton_crossings": n.crossings,
                    "esc_energy_J": e.energy_J, "newton_energy_J": n.energy_J,
                    "scan_energy_J": s.energy_J,
                })  # fmt: skip
    df = rounded(pd.DataFrame(rows))
    df.to_csv(DOCS / "user" / "trackers_goal.csv", index=False)
    print(to_markdown(df))
    tc = df["newton_t_converge_s"]
    ok = tc.notna() & (tc.fillna(np.inf) <= 90)
    print(
        f"Newton ESC: converged ≤ 90 s in {int(ok.sum())}/{len(df)} cases "
        f"(max {tc.max():.0f} s); steady-state error max {df['newton_sse_m'].max():.3f} m; "
        f"energy ≤ thesis ESC in {int((df['newton_energy_J'] <= df['esc_energy_J']).sum())}"
        f"/{len(df)}; crossings ≥ thesis ESC in "
        f"{int((df['newton_crossings'] >= df['esc_crossings']).sum())}/{len(df)}"
    )
    stc = df["scan_t_converge_s"]
    print(
        f"scan + Newton ESC: converged ≤ 90 s in {int((stc.fillna(np.inf) <= 90).sum())}"
        f"/{len(df)} (max {stc.max():.0f} s); energy ≤ thesis ESC in "
        f"{int((df['scan_energy_J'] <= df['esc_energy_J']).sum())}/{len(df)}"
    )
    etc = df["esc_t_converge_s"]
    print(
        f"thesis ESC: converged ≤ 90 s in {int((etc.fillna(np.inf) <= 90).sum())}/{len(df)}, "
        f"never in {int(etc.isna().sum())}/{len(df)}"
    )
    return df


def figures(cfg: ESCConfig, data: Path | None) -> None:
    static = DOCS / "_static"
    static.mkdir(exist_ok=True)
    cases = [
        ("gaussian", "gaussian", 600.0, 20.0, cfg),
        ("time_varying", "time-varying", 2500.0, 7.0, cfg),
    ]
    for _label, field, fcfg in real_fields(data, cfg)[:1]:
        cases.append(("sbe19plus", field, 600.0, None, fcfg))
    for name, source, duration, start, ccfg in cases:
        c = compare(source, TRACKERS, ccfg, duration=duration, start_depth=start)
        fig, axes = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
        plot_tracks(c, ax=axes[0])
        plot_tracks(c, ax=axes[1], variable="estimate")
        axes[0].set_xlabel("")
        fig.tight_layout()
        fig.savefig(static / f"trackers_{name}.png", dpi=80)
        plt.close(fig)
        print(f"wrote docs/_static/trackers_{name}.png")


#: CPU time [s] of track() before the compiled plant (commit 5597a35^, the whole closed loop
#: in Python), measured on this machine by this speed() at 2500 s / Δt = 10 ms and 500 s /
#: Δt = 1 ms (gaussian profile, start 10 m, median of 3 after warm-up).  A tracker newer
#: than the compiled plant (esc-rescan) has no such figure: its original is its Python path.
ORIGINAL = {
    0.01: {"esc": 0.738, "esc-newton": 1.753, "esc-scan": 1.675, "esc-profile": 1.623,
           "threshold": 0.807, "peak": 0.781, "band": 0.787},
    0.001: {"esc": 1.722, "esc-newton": 3.785, "esc-scan": 3.243, "esc-profile": 2.263,
            "threshold": 1.581, "peak": 1.612, "band": 1.923},
}  # fmt: skip


def _cpu(run, repeats: int) -> float:
    """Median CPU time [s] of ``run()`` over ``repeats`` calls (after one warm-up call)."""
    run()
    times = []
    for _ in range(repeats):
        t0 = time.process_time()
        run()
        times.append(time.process_time() - t0)
    return float(np.median(times))


def speed(repeats: int = 5) -> pd.DataFrame:
    """CPU time of track() per tracker: compiled loop vs the Python step() path vs the original.

    The Python path is what a user-defined tracker gets (here: each built-in
    tracker's class subclassed, so track() calls its Python ``step``).  Compile
    time is excluded (warm-up call; numba's cache is on).
    """
    rows = []
    for dt, duration in ((0.01, 2500.0), (0.001, 500.0)):
        cfg = ESCConfig(dt=dt)
        for name in TRACKERS:

            def run(
                python: bool = False, name: str = name, cfg: ESCConfig = cfg, duration=duration
            ) -> None:
                trk = make_tracker(name, cfg)
                if python and name != "esc":
                    trk.__class__ = type("Python" + type(trk).__name__, (type(trk),), {})
                track("gaussian", trk, cfg, duration=duration, start_depth=10.0)

            fast = _cpu(run, repeats)
            slow = fast if name == "esc" else _cpu(lambda: run(True), max(1, repeats // 2))
            orig = ORIGINAL[dt].get(name, slow)
            rows.append({"tracker": name, "dt_s": dt, "duration_s": duration,
                         "original_s": round(orig, 4), "python_step_s": round(slow, 4),
                         "compiled_s": round(fast, 4),
                         "speedup": round(orig / fast, 1) if orig else None})  # fmt: skip
            print(f"speed dt={dt:g} {name:12s}: {fast:.4f} s compiled, {slow:.3f} s Python step, "
                  f"{orig:.3f} s original ({orig / fast:.0f}x)")  # fmt: skip
    return pd.DataFrame(rows)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--duration", type=float, default=2500.0)
    ap.add_argument("--dt", type=float, default=0.01)
    ap.add_argument("--quick", action="store_true", help="only the goal sweep and speed")
    ap.add_argument("--recorded", action="store_true", help="only the recorded T(z, t) comparison")
    ap.add_argument("--no-recorded", action="store_true", help="skip the recorded comparison")
    ap.add_argument("--bounds", action="store_true", help="only the oracle bounds")
    ap.add_argument("--speed", action="store_true", help="only the speed table")
    args = ap.parse_args()
    cfg = ESCConfig(dt=args.dt)
    data = shared_data()
    if args.recorded:
        recorded(cfg, data)
        return
    if args.bounds:
        bounds_table(cfg, data)
        return
    if args.speed:
        print(speed().to_string(index=False))
        return
    speed()
    goal_sweep(cfg, 600.0)
    if args.quick:
        return
    figures(cfg, data)
    suite(cfg, args.duration, data)
    if not args.no_recorded:
        recorded(cfg, data)
        bounds_table(cfg, data)


if __name__ == "__main__":
    main()
