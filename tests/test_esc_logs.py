"""Moving thermoclines from files (issue #16 item 2): yo-yo logs and chains replayed as T(z, t)."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pandas as pd
import pytest

from ctdkit.esc import ESCConfig, field_from_dataset, field_from_profiles, replay
from ctdkit.exceptions import ImplausibleValueWarning
from ctdkit.profile import make_profile

FAST = ESCConfig(dt=0.01)


def _yoyo(n_legs=8, leg_s=200.0, rate=0.1, numeric=False):
    """A yo-yo log (0-20 m) through a thermocline sinking from 8 m at ``rate`` m per leg."""
    per = 81
    z, t, c = [], [], []
    for k in range(n_legs):
        leg = np.linspace(0, 20, per) if k % 2 == 0 else np.linspace(20, 0, per)
        z.append(leg)
        t.append(k * leg_s + np.linspace(0, leg_s, per, endpoint=False))
        c.append(np.full(per, 8.0 + rate * k))
    z, t, c = map(np.concatenate, (z, t, c))
    temp = 20 - 2 * np.tanh((z - c) / 1.5)
    # two placeholder records of the logger: all zero, time at the epoch
    z, temp = np.r_[z[:100], 0.0, 0.0, z[100:]], np.r_[temp[:100], 0.0, 0.0, temp[100:]]
    unix = np.r_[t[:100] + 1.7e9, 0.0, 0.0, t[100:] + 1.7e9]
    time = unix if numeric else pd.to_datetime(unix, unit="s").values
    return make_profile(depth=z, temperature=temp, extra={"time": time})


@pytest.mark.parametrize("numeric", [False, True])
def test_yoyo_log_skips_placeholder_records(numeric):
    ds = _yoyo(numeric=numeric)
    with pytest.warns(ImplausibleValueWarning, match="skipped 2 bad records"):
        field = field_from_dataset(ds, time_varying=True)
    assert "(8 legs)" in field.name and field.recorded
    assert field.times[0] == 0.0 and field.times[-1] == pytest.approx(1400.0)
    zt = field.truth(field.times[[0, -1]])[0]
    assert zt[0] == pytest.approx(8.0, abs=0.3) and zt[-1] == pytest.approx(8.7, abs=0.3)


def test_chain_with_empty_profiles_is_a_warning_not_a_crash():
    depth = np.array([0.0, 1, 2, 3, 4, 6, 8, 10, 12, 15])
    hours = np.arange(48)
    temp = np.stack([20 - 4 * np.tanh((depth - 5 - 0.05 * h) / 1.5) for h in hours])
    temp[[3, 4, 30]] = np.nan  # all-NaN profiles (the sensors were out of the water)
    import xarray as xr

    ds = xr.Dataset(
        {"temperature": (("cast", "depth"), temp), "time": (("cast",), hours * 3600.0)},
        coords={"depth": depth},
    )
    with pytest.warns(ImplausibleValueWarning, match="skipped 3 profiles .* of 48"):
        field = field_from_dataset(ds, time_varying=True)
    assert np.isfinite(field.temperature).all() and np.allclose(np.diff(field.depth), 1.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ImplausibleValueWarning)
        r = replay(ds, FAST, time_varying=True, duration=2000.0, time_scale=50.0)
    s = r.summary()
    assert r.time_scale == 50.0 and s["config"]["time_scale"] == 50.0
    # the thermocline sinks 2.35 m in 47 h (3384 s at ×50): errors against the moving truth
    zt = r.series["z_true"].values
    assert zt[-1] - zt[0] > 1.0
    assert {"fraction_within_1m", "rms_error_m", "t_first_lock_s"} <= set(s)


def test_blend_truth_jumps_between_peaks():
    z = np.arange(0.0, 20.5, 0.5)
    temp = np.stack([20 - np.tanh((z - c) / 0.5) for c in (6.0, 14.0)])
    f = field_from_profiles([0, 80], z, temp)
    # the blend of two separate steps keeps the stronger one's depth: no linear 6 → 14 m walk
    zt = f.truth(np.arange(0.0, 81.0, 10.0))[0]
    assert set(np.round(zt).tolist()) <= {6.0, 14.0}
    assert f.times.size == 9 and field_from_profiles([0, 80], z, temp, substeps=1).times.size == 2
    with pytest.raises(ValueError, match="substeps"):
        field_from_profiles([0, 80], z, temp, substeps=0)


def test_cli_time_varying_glider_netcdf(cli_main, shared_data, tmp_path):
    png = tmp_path / "section.png"
    status, out, err = cli_main(
        "replay", shared_data / "glider/dfo-eva035-20190718.nc", "--time-varying", "--dt", "0.02",
        "--duration", "1500", "--json", "--plot", png,
    )  # fmt: skip
    assert status == 0, err
    data = json.loads(out)
    assert data["duration_s"] == 1500.0 and data["config"]["time_scale"] == pytest.approx(
        1.2866, 1e-3
    )
    assert data["t_first_lock_s"] is None or data["t_first_lock_s"] >= 0
    assert png.stat().st_size > 20_000


def test_cli_chain_replays(cli_main, shared_data):
    status, out, err = cli_main(
        "replay", shared_data / "lake/Sparkling.daily.wtr", "--time-varying", "--dt", "0.02",
        "--duration", "1200", "--json",
    )  # fmt: skip
    assert status == 0, err
    data = json.loads(out)
    assert data["config"]["time_scale"] == pytest.approx(199.0)  # 199 days in one replay day
    assert data["mission"] == "profiles-surface-esc"


@pytest.fixture
def cli_main(capsys):
    from ctdkit.cli import main

    def _run(*args):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            status = main([str(a) for a in args])
        captured = capsys.readouterr()
        return status, captured.out, captured.err

    return _run
