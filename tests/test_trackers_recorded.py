"""Trackers on recorded T(z, t) fields (issue #16 items 4, 5): compare over chains and logs."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest
import xarray as xr

from ctdkit.esc import ESCConfig, field_from_dataset
from ctdkit.esc.recorded import recorded_config
from ctdkit.trackers import compare, compare_trackers

CFG = ESCConfig(dt=0.02)


def test_compare_alias():
    assert compare is compare_trackers


@pytest.fixture(scope="module")
def chain():
    """A 3-day thermistor chain whose thermocline sinks 6 → 9 m, with two empty hours."""
    depth = np.array([0.0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 14, 16, 18])
    hours = np.arange(72)
    temp = np.stack([20 - 4 * np.tanh((depth - 6 - h / 24) / 1.5) for h in hours])
    temp[[10, 11]] = np.nan
    ds = xr.Dataset(
        {"temperature": (("cast", "depth"), temp), "time": (("cast",), hours * 3600.0)},
        coords={"depth": depth},
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return field_from_dataset(ds, time_varying=True)


def test_improved_esc_follows_a_moving_chain(chain):
    cfg = recorded_config(chain, CFG)
    c = compare_trackers(chain, ["esc", "esc-newton"], cfg, duration=1800.0, time_scale=144.0)
    m = {k: v.metrics for k, v in c.results.items()}
    # 3 days in 1800 s: the peak sinks 3 m at 1.7 mm/s; measured within 1 m after the lock
    # 97 % for the Newton ESC (lock at 22 s, RMS 0.40 m), 70 % for the thesis ESC
    assert m["esc-newton"].fraction_within_1m >= 0.9 > m["esc"].fraction_within_1m
    assert m["esc-newton"].t_first_lock_s <= 60
    assert m["esc-newton"].rms_error_m < 0.5


def test_cli_compare_chain(shared_data, capsys):
    from ctdkit.cli import main

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        status = main(["compare", str(shared_data / "lake/Sparkling.daily.wtr"), "--time-varying",
                       "--duration", "300", "--dt", "0.05", "--trackers", "esc", "esc-newton",
                       "--json"])  # fmt: skip
    out = capsys.readouterr().out
    rows = json.loads(out)
    assert status == 0 and [r["tracker"] for r in rows] == ["esc", "esc-newton"]
    assert all("t_first_lock_s" in r and "fraction_within_1m" in r for r in rows)


def test_rescan_repeats_the_local_traverse():
    from ctdkit.trackers import make_tracker, track

    cfg = ESCConfig(dt=0.02)
    plain = track("gaussian", make_tracker("esc-scan", cfg), cfg, duration=300.0, start_depth=12.0)
    again = track("gaussian", make_tracker("esc-scan", cfg, rescan=100.0), cfg, duration=300.0,
                  start_depth=12.0)  # fmt: skip
    late = slice(150.0, None)
    # without rescan the reference only dithers (±0.6 m); with it a second ±6 m traverse
    assert float(np.ptp(plain.series["zref"].sel(time=late).values)) < 1.5
    assert float(np.ptp(again.series["zref"].sel(time=late).values)) > 8.0
    assert abs(again.metrics.estimate_final - 15.0) < 0.3
