"""Recorded T(z, t) fields (issue #16 item 5): how well-defined the truth is, re-scan on a fade."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ctdkit.esc import ESCConfig, field_from_dataset, field_from_profiles
from ctdkit.esc.recorded import recorded_config, truth_flags
from ctdkit.trackers import ProfiledNewtonESC, make_tracker, track, truth_columns
from ctdkit.trackers.rescan import RescanESC

CFG = ESCConfig(dt=0.01)
Z = np.arange(0.0, 30.0, 0.5)


def _steps(a: float, b: float) -> np.ndarray:
    """Two steps, at 10 m (drop ``2a``) and 20 m (drop ``2b``) [°C]."""
    return 20 - a * np.tanh((Z - 10) / 1.5) - b * np.tanh((Z - 20) / 1.5)


@settings(max_examples=25, deadline=None)
@given(a=st.floats(0.3, 3.0), ratio=st.floats(0.0, 1.0))
def test_truth_is_ambiguous_exactly_when_two_steps_are_within_10_percent(a, ratio):
    q = truth_flags(field_from_profiles([0.0], Z, [_steps(a, ratio * a)]), CFG)
    if ratio < 0.85 or ratio > 0.95:  # away from the 0.9 boundary (peak-shape rounding)
        assert bool(q.ambiguous[0]) == (ratio >= 0.9)
    assert not q.no_thermocline[0]


def test_a_column_warming_with_depth_has_no_thermocline():
    warm = 8 + 2 * np.tanh((Z - 15) / 2) - 0.3 * np.tanh((Z - 8) / 1.0)  # a weak cooling step
    q = truth_flags(field_from_profiles([0.0, 1.0], Z, [_steps(1, 0), warm], substeps=1), CFG)
    assert q.no_thermocline.tolist() == [False, True]
    assert q.at(np.array([0.2, 0.9, 5.0]))[1].tolist() == [False, False, True]


@pytest.fixture(scope="module")
def fading():
    """The strong step moves from 10 m to 20 m between 300 s and 900 s."""
    return field_from_profiles([0, 300, 900, 1500], Z, [_steps(2, 0.5)] * 2 + [_steps(0.5, 2)] * 2)


def test_rescan_on_a_fade_finds_the_step_that_grew(fading):
    scan = track(fading, make_tracker("esc-scan", CFG), CFG, duration=1500, start_depth=8, rng=0)
    rescan = RescanESC(z_top=CFG.z_top, z_bottom=CFG.z_bottom)
    again = track(fading, rescan, CFG, duration=1500, start_depth=8, rng=0)
    # measured: esc-scan 0.39 (holds 10 m), esc-rescan 0.85 (one re-scan, ends at 20 m)
    assert scan.metrics.fraction_within_1m < 0.5 and abs(scan.metrics.estimate_final - 10) < 0.5
    assert again.metrics.fraction_within_1m > 0.8 and abs(again.metrics.estimate_final - 20) < 0.5
    assert rescan.rescans == 1
    cols = truth_columns(again, truth_flags(fading, CFG))
    # the blend passes through two equal steps: a short ambiguous time
    assert 0.0 < cols["ambiguous_share"] < 0.1 and cols["no_thermocline_share"] == 0.0
    assert cols["fraction_within_1m_clear"] >= again.metrics.fraction_within_1m - 0.01


def test_rescan_timer_and_bad_options(fading):
    trk = RescanESC(fraction=0.01, every=200.0, z_top=CFG.z_top, z_bottom=CFG.z_bottom)
    track(fading, trk, CFG, duration=1000, start_depth=8, rng=0)
    assert trk.rescans >= 3  # a traverse ≈ 45 s + transit, then 200 s of Newton ESC
    assert make_tracker("esc-rescan", CFG).name == "esc-rescan"
    for bad in ({"fraction": 1.0}, {"fraction": 0.0}, {"memory": -1.0}):
        with pytest.raises(ValueError, match=next(iter(bad))):
            RescanESC(**bad)


def test_steady_peak_is_never_rescanned():
    f = field_from_profiles([0.0], Z, [_steps(2, 0)])
    trk = RescanESC(z_top=CFG.z_top, z_bottom=CFG.z_bottom)
    r = track(f, trk, CFG, duration=900, start_depth=8, rng=0)
    ref = track(f, ProfiledNewtonESC(speed=0.5, search_range=6.0), CFG, duration=900,
                start_depth=8, rng=0)  # fmt: skip
    assert trk.rescans == 0
    assert r.metrics.fraction_within_1m == pytest.approx(ref.metrics.fraction_within_1m, abs=1e-9)


@pytest.mark.parametrize(
    ("rel", "flat"),
    [("glider/voto_nrt.nc", (0.7, 1.0)), ("glider/p5420304.nc", (0.0, 0.0))],
)
def test_no_thermocline_on_the_baltic_winter_log_only(shared_data, rel, flat):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        from ctdkit.io import read

        field = field_from_dataset(read(shared_data / rel), time_varying=True)
    q = truth_flags(field, recorded_config(field, CFG))
    # measured: voto 0.84 of its rows (T rises into the halocline), SG542 none
    assert flat[0] <= float(np.mean(q.no_thermocline)) <= flat[1]


def test_replay_says_no_thermocline_on_a_column_warming_with_depth():
    from ctdkit.esc import field_from_cast, replay
    from ctdkit.esc.recorded import convergence_note

    z = np.arange(0.0, 40.0, 0.5)
    warm = 8 + 1.5 * np.tanh((z - 20) / 2) - 0.2 * np.tanh((z - 10) / 1.0)
    r = replay(field_from_cast(z, warm), duration=60.0, mission="esc", start_depth=30.0)
    note = convergence_note(r)
    assert note is not None and note.startswith("no thermocline to track"), note


@pytest.mark.parametrize(
    ("rel", "scan", "rescan"),
    [
        ("glider/p5420304.nc", 0.935, 0.924),  # tuning: SG542 (docs/user/trackers_recorded.csv)
        ("zoo/slocum/maria-997-2022-165-0-10.tbd", 0.417, 0.604),  # held back
    ],
)
def test_recorded_table_rows(shared_data, rel, scan, rescan):
    from ctdkit.esc.replay import scaled_field
    from ctdkit.io import read
    from ctdkit.trackers import compare

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        field = field_from_dataset(read(shared_data / rel), time_varying=True)
    cfg = recorded_config(field, CFG)
    c = compare(scaled_field(field)[0], ["esc-scan", "esc-rescan"], cfg, time_scale=1.0)
    got = {k: v.metrics.fraction_within_1m for k, v in c.results.items()}
    # the bench's rows, same seed and step: equal up to the platform's float rounding
    assert got["esc-scan"] == pytest.approx(scan, abs=0.01)
    assert got["esc-rescan"] == pytest.approx(rescan, abs=0.01)
