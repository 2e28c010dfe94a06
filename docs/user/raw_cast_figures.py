"""Figures of ``25_raw_cast.rst``: one raw 24 Hz SBE 9 cast, step by step.

Run from the repository root (needs ../shared/data, or CTDKIT_SHARED_DATA)::

    python docs/user/raw_cast_figures.py

It writes ``docs/_static/raw_cast_<n>_<step>.png``.
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import ctdkit  # noqa: E402
import ctdkit.plot  # noqa: E402
from ctdkit.qc import PREPARE_BITS, apply_flags  # noqa: E402
from ctdkit.qc.prepare import sample_seconds  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "docs" / "_static"
DATA = Path(os.environ.get("CTDKIT_SHARED_DATA", ROOT.parent / "shared" / "data"))
if not DATA.exists():
    DATA = ROOT.parent.parent / "shared" / "data"
CAST = DATA / "ctd" / "small.cnv.bz2"
COLOURS = {
    "in_air": "tab:red",
    "pressure_glitch": "magenta",
    "surface_soak": "tab:orange",
    "loop": "tab:cyan",
    "not_down_leg": "tab:blue",
}


def _save(fig, name: str) -> None:
    fig.tight_layout()
    fig.savefig(OUT / f"raw_cast_{name}.png", dpi=90)
    plt.close(fig)


def _depth_time(ax, s, z, flags, *, which=None, title="") -> None:
    ax.plot(s, z, "-", color="0.85", lw=0.6)
    used = flags == 0
    ax.plot(s[used], z[used], ".", ms=1.2, color="k", label=f"down profile ({used.sum()})")
    for name, bit in PREPARE_BITS.items():
        if which is not None and name not in which:
            continue
        m = (flags & bit) != 0
        if m.any():
            ax.plot(s[m], z[m], ".", ms=1.5, color=COLOURS[name], label=f"{name} ({m.sum()})")
    ax.invert_yaxis()
    ax.set_xlabel("time since the first scan [s]")
    ax.set_ylabel("depth [m]")
    ax.set_title(title)
    ax.legend(loc="lower right", fontsize=8, markerscale=6)


def main() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = ctdkit.read(CAST)
        prepared = ctdkit.prepare(ds)
        checked = ctdkit.qartod(prepared)
    s = sample_seconds(ds)
    z = ds["depth"].values
    t = ds["temperature"].values
    flags = prepared["prepare_flag"].values

    # 1. the raw record
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2))
    a.plot(s, z, "k-", lw=0.6)
    a.invert_yaxis()
    a.set(xlabel="time since the first scan [s]", ylabel="depth [m]", title="raw record: depth")
    b.plot(t, z, "k.", ms=1)
    b.invert_yaxis()
    b.set(xlabel="temperature [°C]", ylabel="depth [m]", title="raw record: every scan")
    _save(fig, "1_raw")

    # 2. in air and pressure glitches
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2))
    _depth_time(a, s, z, flags & 3, which=("in_air", "pressure_glitch"), title="in air, glitches")
    a.set_ylim(3, -3)
    bad = (flags & 3) != 0
    b.plot(t[~bad], z[~bad], ".", ms=1, color="k", label="kept")
    b.plot(t[bad], z[bad], ".", ms=2, color="tab:red", label=f"in air / glitch ({bad.sum()})")
    b.invert_yaxis()
    b.set(xlabel="temperature [°C]", ylabel="depth [m]", title="the −90…−37 °C scans are in air")
    b.legend(fontsize=8, markerscale=6)
    _save(fig, "2_air")

    # 3. surface soak, down leg, loops, up leg
    fig, ax = plt.subplots(figsize=(11, 4.2))
    _depth_time(ax, s, z, flags, title="Loop Edit: soak, loops and the up leg")
    _save(fig, "3_legs")

    # 4. QARTOD on the prepared cast: the whole record in time order
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.6))
    agg = checked["temperature_qartod_flag"].values
    air = (flags & 3) != 0
    a.plot(s, t, "-", color="0.6", lw=0.6)
    a.plot(s[air], t[air], ".", ms=2, color="tab:red", label=f"in air ({air.sum()})")
    m = agg == 4
    a.plot(s[m], t[m], "o", ms=6, mfc="none", color="k", label=f"QARTOD fail ({m.sum()})")
    a.set(xlabel="time since the first scan [s]", ylabel="temperature [°C]")
    a.set_title("gross range fails the −90…−37 °C scans")
    a.legend(fontsize=8)
    t2 = prepared["temperature_2"].values
    w = (s > 124) & (s < 130)
    a.set_ylim(-100, 40)
    b.plot(s[w], t2[w], "-", color="0.6", lw=0.6)
    b.plot(s[w & air], t2[w & air], ".", ms=4, color="tab:red", label="in air (prepare)")
    b.plot(s[w & ~air], t2[w & ~air], ".", ms=4, color="k", label="in water")
    b.set(xlabel="time since the first scan [s]", ylabel="temperature_2 [°C]")
    b.set_title("temperature_2 dips to 3 °C before the water")
    b.legend(fontsize=8)
    _save(fig, "4_qartod")

    # 5. the gradient: raw first difference against 1 m bins of the prepared down leg
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        naive = ctdkit.vertical_gradient(ds, "diff", prepare=False, leg="all")
        good = ctdkit.vertical_gradient(checked)
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.6))
    a.plot(naive["gradient"].values, naive["depth"].values, "-", color="0.4", lw=0.5)
    a.invert_yaxis()
    a.set(
        xlabel="G = −dT/dz [°C/m]",
        ylabel="depth [m]",
        title=f"raw first difference: max {float(naive.max_gradient):.0f} °C/m "
        f"at {float(naive.z_max_gradient):.1f} m",
    )
    ctdkit.plot.plot_gradient(good, ax=b, label="1 m bins, prepared down leg")
    b.set_title(
        f"prepared: max {float(good.max_gradient):.2f} °C/m at {float(good.z_max_gradient):.1f} m"
    )
    _save(fig, "5_gradient")

    # 6. the thermocline
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        fit = ctdkit.fit_thermocline(checked)
    clean = apply_flags(checked)
    keep = np.isfinite(clean["temperature"].values) & np.isfinite(clean["depth"].values)
    axes = ctdkit.plot.plot_thermocline_fit(
        clean["depth"].values[keep],
        clean["temperature"].values[keep],
        fit,
        title="thermocline of the prepared down leg",
    )
    _save(axes[0].figure, "6_fit")


if __name__ == "__main__":
    main()
