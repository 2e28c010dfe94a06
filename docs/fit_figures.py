"""Draw the before/after figures of docs/user/50_thermocline.rst (run from the repository root).

``python docs/fit_figures.py [--data ../shared/data]`` writes
``docs/_static/fit_column_<name>.png``: top, the one-stage window fit
(``column=False``, the fit before issue 13) drawn over the column, as the plot
used to draw it; bottom, the default two-stage fit drawn over the column it
was fitted to, with its residuals.  ``fit_column_sbe19plus.png``: the default fit
without and with the cold-surface rule (:func:`ctdkit.thermocline.batch.cold_surface`).
"""

import argparse
import dataclasses
import warnings
from pathlib import Path
from unittest import mock

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import ctdkit  # noqa: E402
from ctdkit.fit import fitted_dataset  # noqa: E402
from ctdkit.plot import plot_thermocline_fit  # noqa: E402
from ctdkit.thermocline import batch  # noqa: E402

CASTS = {
    "ctd": ("ctd/CTD-spiked-unfiltered.cnv.bz2", None),
    "lake": ("lake/Sparkling.daily.wtr", 137),
}


def draw(data: Path, name: str) -> None:
    rel, cast = CASTS[name]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = ctdkit.read(data / rel)
    if cast is not None:
        ds = ds.isel(cast=cast)
    before = ctdkit.fit_thermocline(ds, column=False)
    after = ctdkit.fit_thermocline(ds)
    b = fitted_dataset(ds, after)
    # both over the column the default fit describes
    whole = tuple(float(d) for d in after.depth_range)
    fig, axes = plt.subplots(
        2, 3, sharey=True, figsize=(9, 8), layout="constrained", width_ratios=(3, 3, 2)
    )
    plot_thermocline_fit(
        b["depth"], b["temperature"], dataclasses.replace(before, depth_range=whole), axes=axes[0]
    )
    plot_thermocline_fit(b["depth"], b["temperature"], after, axes=axes[1])
    for ax in axes[:, 1:].ravel():
        ax.set_title("")
    axes[0, 0].set_title(
        f"before (window fit): T0 {before.params['surface_temperature']:.2f} °C, "
        f"z_top {before.params['z_top']:.1f} m",
        fontsize="small",
        loc="left",
    )
    axes[1, 0].set_title(
        f"after (column + peak): T0 {after.params['surface_temperature']:.2f} °C, "
        f"z_top {after.params['z_top']:.1f} m, RMSE vs 1 m bins {after.rmse_column:.3f} °C",
        fontsize="small",
        loc="left",
    )
    axes[0, 0].set_ylim(whole[1], whole[0])
    fig.suptitle(Path(rel).name + (f", day {cast}" if cast is not None else ""))
    fig.savefig(f"docs/_static/fit_column_{name}.png", dpi=60)
    plt.close(fig)


def draw_cold_surface(data: Path) -> None:
    """``SBE19plus.cnv`` fitted without (top) and with (bottom) the cold-surface rule."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = ctdkit.read(data / "ctd/SBE19plus.cnv")
    with mock.patch.object(
        batch, "cold_surface", lambda zs, ts, ws, zlo, *_: (zlo, np.full(zlo.shape, np.nan))
    ):
        before = ctdkit.fit_thermocline(ds)
    after = ctdkit.fit_thermocline(ds)
    b = fitted_dataset(ds, after)
    fig, axes = plt.subplots(
        2, 3, sharey=True, figsize=(9, 8), layout="constrained", width_ratios=(3, 3, 2)
    )
    for row, (label, fit) in enumerate((("before", before), ("after", after))):
        plot_thermocline_fit(b["depth"], b["temperature"], fit, axes=axes[row])
        for ax in axes[row, 1:]:
            ax.set_title("")
        p = fit.params
        axes[row, 0].set_title(
            f"{label}: T0 {p['surface_temperature']:.2f} °C, gradient_above "
            f"{p['gradient_above']:.2f} °C/m, z_top {p['z_top']:.1f} m, RMSE vs 1 m bins "
            f"{fit.rmse_column:.3f} °C",
            fontsize="small",
            loc="left",
        )
    axes[0, 0].set_ylim(16.0, 0.0)
    fig.suptitle("SBE19plus.cnv: the cold surface layer (0–1.1 m) left out of the column")
    fig.savefig("docs/_static/fit_column_sbe19plus.png", dpi=60)
    plt.close(fig)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument(
        "--data", type=Path, default=Path(__file__).resolve().parents[2] / "shared" / "data"
    )
    args = p.parse_args()
    for name in CASTS:
        draw(args.data, name)
    draw_cold_surface(args.data)


if __name__ == "__main__":
    main()
