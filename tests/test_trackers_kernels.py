"""The compiled tracker loop (issue #16 item 4): the same trajectories as the Python ``step()``.

:func:`ctdkit.trackers.track` runs a built-in tracker through the compiled
:func:`ctdkit.trackers.kernels.run_tracker`; any other class (here: a subclass
that adds nothing) through its Python ``step()``, which is the reference.
"""

from __future__ import annotations

import copy
import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ctdkit.esc import ESCConfig, field_from_dataset, field_from_profiles
from ctdkit.trackers import TRACKERS, OracleTracker, Tracker, compare_trackers, make_tracker, track
from ctdkit.trackers.kernels import KINDS, pack, pairwise_sum

CFG = ESCConfig(dt=0.01)
BUILT_IN = [name for name in TRACKERS if name != "esc"]
SERIES = ("z", "zref", "estimate", "y", "F", "P")


def python_twin(trk: Tracker) -> Tracker:
    """A copy of ``trk`` whose class is a plain subclass: ``track`` runs its Python ``step()``."""
    twin = copy.deepcopy(trk)
    twin.__class__ = type(f"Python{type(trk).__name__}", (type(trk),), {})
    assert pack(twin) is None
    return twin


def assert_same_run(source, trk, cfg=CFG, **kwargs):
    """Run ``trk`` compiled and its Python twin; require the same series (1e-12) and metrics."""
    twin = python_twin(trk)
    fast = track(source, trk, cfg, **kwargs)
    slow = track(source, twin, cfg, **kwargs)
    for name in SERIES:
        a, b = fast.series[name].values, slow.series[name].values
        assert a.shape == b.shape
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-12, err_msg=name)
    assert fast.metrics.crossings == slow.metrics.crossings
    assert fast.metrics.energy_J == pytest.approx(slow.metrics.energy_J, rel=1e-12)
    for key, value in fast.metrics.row().items():
        other = slow.metrics.row()[key]
        assert (value is None) == (other is None), key
        if value is not None and not isinstance(value, str):
            assert value == pytest.approx(other, rel=1e-12, abs=1e-12, nan_ok=True), key
    # the tracker object ends where its Python twin ends
    assert trk.mode == twin.mode
    assert trk.estimate == pytest.approx(twin.estimate, abs=1e-12, nan_ok=True)
    assert getattr(trk, "rescans", None) == getattr(twin, "rescans", None)
    return fast


@pytest.mark.parametrize("name", BUILT_IN)
@pytest.mark.parametrize(
    ("source", "start", "kwargs"),
    [
        ("gaussian", 10.0, {}),
        ("tanh", 3.0, {"rng": 7}),  # sensor noise (config below), seeded
        ("time-varying", 6.0, {}),  # the thermocline moves: T(z, t)
    ],
)
def test_compiled_loop_equals_python_step(name, source, start, kwargs):
    cfg = CFG.replace(noise=0.002) if "rng" in kwargs else CFG
    trk = make_tracker(name, cfg)
    assert type(trk) in KINDS
    r = assert_same_run(source, trk, cfg, duration=600.0, start_depth=start, **kwargs)
    assert np.isfinite(r.series["z"].values).all()


@pytest.mark.parametrize("name", BUILT_IN)
def test_compiled_loop_on_a_real_cast(shared_data, name):
    from ctdkit.io import read

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        field = field_from_dataset(read(shared_data / "ctd/SBE19plus.cnv"))
    cfg = CFG.replace(z_bottom=float(field.depth[-1]))
    assert_same_run(field, make_tracker(name, cfg), cfg, duration=800.0, start_depth=2.0)


def test_compiled_loop_on_a_recorded_chain(shared_data):
    from ctdkit.io import read

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        chain = read(shared_data / "lake/Sparkling.daily.wtr")
        field = field_from_dataset(chain, time_varying=True)
    cfg = ESCConfig(dt=0.05, z_bottom=15.0)
    trackers = (
        make_tracker("esc-scan", cfg, rescan=300.0),
        make_tracker("band", cfg),
        make_tracker("esc-rescan", cfg, every=300.0),
    )
    for trk in trackers:
        assert_same_run(field, trk, cfg, duration=1200.0, start_depth=3.0)


@settings(max_examples=12, deadline=None)
@given(
    name=st.sampled_from(BUILT_IN),
    start=st.floats(1.0, 29.0),
    sample_dt=st.sampled_from([0.01, 0.05, 0.1, 0.25]),
    seed=st.integers(0, 2**16),
    sigma=st.floats(0.7, 4.0),
)
def test_compiled_loop_equals_python_step_any_start(name, start, sample_dt, seed, sigma):
    from ctdkit.analytic import GaussianProfile

    cfg = CFG.replace(noise=0.001)
    prof = GaussianProfile(g=0.3, sigma=sigma)
    assert_same_run(prof, make_tracker(name, cfg), cfg, duration=300.0, start_depth=start,
                    rng=seed, sample_dt=sample_dt, record_dt=0.05)  # fmt: skip


@settings(max_examples=10, deadline=None)
@given(
    options=st.sampled_from(
        [
            ("esc-newton", {"a2": 0.3, "omega": 0.4, "k_newton": 0.3, "trust": 1.0}),
            ("esc-newton", {"memory": 30.0, "warmup": 0.0, "flat_gradient": 0.05}),
            ("esc-profile", {"bin_size": 0.25, "speed": 0.4, "rescan": 150.0}),
            ("threshold", {"g_ref": 0.2, "z_span": 0.0, "bin_size": 1.0}),
            ("threshold", {"thr_tc": 0.8, "thr_bot": 0.5, "thr_top": 0.1}),
            ("peak", {"g_ref": 1.0, "extension": 0.0, "fraction": 0.3}),
            ("peak", {"g_min": 0.9, "speed": 0.5}),
            ("band", {"reprofile_period": 100.0, "min_band": 6.0}),
        ]
    ),
    start=st.floats(0.0, 30.0),
)
def test_compiled_loop_equals_python_step_any_parameters(options, start):
    name, kwargs = options
    assert_same_run("gaussian", make_tracker(name, CFG, **kwargs), CFG, duration=400.0,
                    start_depth=start)  # fmt: skip


Z = np.arange(0.0, 30.0, 0.5)


def _two_steps(a: float, b: float) -> np.ndarray:
    """Two temperature steps, at 10 m (drop ``2a``) and 20 m (drop ``2b``) [°C]."""
    return 20 - a * np.tanh((Z - 10) / 1.5) - b * np.tanh((Z - 20) / 1.5)


@pytest.fixture(scope="module")
def fading():
    """The strong step moves from 10 m to 20 m between 300 s and 900 s (esc-rescan re-scans)."""
    from ctdkit.esc import field_from_profiles

    steps = [_two_steps(2, 0.5)] * 2 + [_two_steps(0.5, 2)] * 2
    return field_from_profiles([0, 300, 900, 1500], Z, steps)


@pytest.mark.parametrize(
    ("options", "rescans"),
    [
        ({}, 1),  # the fade at 10 m: one re-scan, then it holds 20 m
        ({"fraction": 0.01, "every": 200.0}, 5),  # the timer
        ({"every": 250.0, "rescan_range": None, "rescan": 400.0}, 4),  # full traverses; inner timer
        # the timer backs off: at 245 s (same peak: next in 400 s), 743 s (moves to 20 m: 200 s
        # again), 1020 s (same: 400 s, past the end); a fixed 200 s timer: 5 re-scans
        ({"fraction": 0.01, "every": 200.0, "backoff": 2.0}, 3),
    ],
)
def test_compiled_rescan_on_a_fading_step(fading, options, rescans):
    trk = make_tracker("esc-rescan", CFG, **options)
    r = assert_same_run(fading, trk, CFG, duration=1500.0, start_depth=8.0, rng=0)
    assert trk.rescans == rescans  # measured, the same on the Python path (above)
    assert abs(r.metrics.estimate_final - 20.0) < 0.5


@settings(max_examples=10, deadline=None)
@given(
    fraction=st.floats(0.3, 0.95),
    memory=st.floats(2.0, 60.0),
    settle=st.floats(0.0, 120.0),
    every=st.one_of(st.none(), st.floats(60.0, 400.0)),
    backoff=st.sampled_from([1.0, 1.5, 2.0, 4.0]),
    search_range=st.one_of(st.none(), st.floats(2.0, 10.0)),
    rescan_range=st.one_of(st.none(), st.floats(2.0, 20.0)),
    start=st.floats(1.0, 29.0),
)
def test_compiled_rescan_any_parameters(
    fading, fraction, memory, settle, every, backoff, search_range, rescan_range, start
):
    backoff = backoff if every is not None else 1.0  # no timer: nothing to back off
    options = {"fraction": fraction, "memory": memory, "settle": settle, "every": every,
               "backoff": backoff}  # fmt: skip
    ranges = {"search_range": search_range, "rescan_range": rescan_range}
    trk = make_tracker("esc-rescan", CFG, **options, **ranges)
    assert_same_run(fading, trk, CFG, duration=1000.0, start_depth=start, rng=1, sample_dt=0.05)


def test_user_trackers_run_their_python_step():
    class Counting(Tracker):
        name = "counting"

        def reset(self, t, z):
            self.calls, self.estimate = 0, math.nan

        def step(self, t, z, y):
            self.calls += 1
            return 12.0

    trk = Counting()
    r = track("gaussian", trk, CFG, duration=10.0, start_depth=10.0)
    assert trk.calls == 100 and pack(trk) is None
    assert r.series["zref"].values[-1] == pytest.approx(12.0)
    with pytest.raises(RuntimeError, match=r"call reset\(t, z\) first"):
        Counting().step(0.0, 1.0, 0.0)


@pytest.mark.parametrize("name", BUILT_IN)
def test_step_before_reset_still_refused(name):
    with pytest.raises(RuntimeError, match=r"call reset\(t, z\) first"):
        make_tracker(name, CFG).step(0.0, 1.0, 0.0)


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(-1e3, 1e3), min_size=1, max_size=600))
def test_pairwise_sum_is_numpy_mean(values):
    a = np.array(values)
    assert pairwise_sum(a, 0, a.size) / a.size == np.mean(a)


# -- the oracle bound (issue #16 item 5): a tracker told the true max-gradient depth --------
#
# :class:`ctdkit.trackers.OracleTracker` moves the plant towards z*(t) at the traverse
# speed; its fraction of time within 1 m is the upper bound quoted in
# docs/user/70_trackers.rst.  Compiled and Python paths agree (1e-12), it beats the
# trackers on a moving field, and its delay variant loses what it should.


def _step(c: float) -> np.ndarray:
    return 20 - 2 * np.tanh((Z - c) / 1.5)


@pytest.fixture(scope="module")
def jumping():
    """The step sits at 10 m, jumps to 20 m between 300 s and 360 s, back to 12 m by 900 s."""
    return field_from_profiles([0, 300, 360, 900], Z, [_step(10), _step(10), _step(20), _step(12)])


def test_oracle_is_compiled_and_equals_its_python_step(jumping):
    o = OracleTracker(jumping)
    assert type(o) in KINDS and pack(o) is not None
    r = assert_same_run(jumping, o, CFG, duration=900.0, start_depth=4.0)
    assert r.metrics.t_first_lock_s == 0.0
    # told the truth: its estimate is z*(t) itself
    np.testing.assert_allclose(r.series["estimate"], r.series["z_true"], atol=1e-9)


@settings(max_examples=8, deadline=None)
@given(
    speed=st.floats(0.05, 1.0),
    delay=st.sampled_from([0.0, 5.0, 60.0]),
    start=st.floats(1.0, 29.0),
    sample_dt=st.sampled_from([0.01, 0.1, 0.25]),
)
def test_oracle_compiled_any_parameters(jumping, speed, delay, start, sample_dt):
    o = OracleTracker(jumping, speed=speed, delay=delay, z_bottom=29.0)
    assert_same_run(jumping, o, CFG, duration=700.0, start_depth=start, sample_dt=sample_dt,
                    rng=3)  # fmt: skip


def test_oracle_bounds_the_trackers_on_a_jumping_step(jumping):
    c = compare_trackers(jumping, ["esc-newton", "esc-scan", "esc-rescan"], CFG, duration=900.0,
                         start_depth=5.0)  # fmt: skip
    oracle = track(jumping, OracleTracker(jumping), CFG, duration=900.0, start_depth=5.0)
    best = max(r.metrics.fraction_within_1m or 0.0 for r in c.results.values())
    f = oracle.metrics.fraction_within_1m
    # measured: oracle 0.971 (the 10 s transit from 5 m at 0.5 m/s and the vehicle's lag
    # behind the 10 m jump); the trackers 0.65 (esc-newton), 0.67 (esc-scan), 0.76 (esc-rescan)
    assert f == pytest.approx(0.971, abs=0.01)
    assert f > best
    # the reference never moves faster than the speed: 0.5 m/s × 0.1 s per sample
    zref = oracle.series["zref"].values
    assert np.max(np.abs(np.diff(zref))) <= 0.5 * 0.1 + 1e-9


def test_a_late_oracle_loses_the_jumps(jumping):
    on = track(jumping, OracleTracker(jumping), CFG, duration=900.0, start_depth=10.0)
    late = track(jumping, OracleTracker(jumping, delay=60.0), CFG, duration=900.0,
                 start_depth=10.0)  # fmt: skip
    assert late.metrics.tracker == "oracle+60s"
    # 60 s late at each of the two moves (10 → 20 m, 20 → 12 m): measured 0.980 → 0.790
    assert on.metrics.fraction_within_1m > 0.97
    assert late.metrics.fraction_within_1m == pytest.approx(0.790, abs=0.02)


def test_oracle_on_a_static_field_goes_to_the_peak():
    o = OracleTracker(field_from_profiles([0.0], Z, [_step(15)]))
    r = track("gaussian", o, CFG, duration=100.0, start_depth=5.0)
    assert abs(float(r.series["z"].values[-1]) - 15.0) < 0.05


def test_oracle_on_a_real_dive(shared_data):
    from ctdkit.esc.recorded import recorded_config
    from ctdkit.esc.replay import reachable_truth
    from ctdkit.io import read

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        field = field_from_dataset(read(shared_data / "glider/p5420304.nc"), time_varying=True)
    cfg = recorded_config(field, CFG)
    field = reachable_truth(field, cfg)
    o = OracleTracker(field, z_top=cfg.z_top, z_bottom=cfg.z_bottom)
    r = assert_same_run(field, o, cfg, duration=1500.0, start_depth=float(field.z_true[0]) - 5)
    # the docs' table: 0.999 over the whole dive; over its first 1500 s measured 0.993
    assert r.metrics.fraction_within_1m > 0.98


def test_oracle_errors():
    with pytest.raises(TypeError, match="needs a ctdkit.esc.Field"):
        OracleTracker("gaussian")
    f = field_from_profiles([0.0], Z, [_step(15)])
    with pytest.raises(ValueError, match="delay"):
        OracleTracker(f, delay=-1.0)
    with pytest.raises(ValueError, match="speed"):
        OracleTracker(f, speed=0.0)
    # a string or a bool is not a number (float("60") and float(True) passed them on)
    with pytest.raises(TypeError, match="delay must be a number; found '60'"):
        OracleTracker(f, delay="60")
    with pytest.raises(TypeError, match="speed must be a number; found True"):
        OracleTracker(f, speed=True)
    with pytest.raises(ValueError, match="z_top must be shallower than z_bottom"):
        OracleTracker(f, z_top=30.0, z_bottom=1.0)
    with pytest.raises(RuntimeError, match="call reset"):
        OracleTracker(f).step(0.0, 1.0, 0.0)
    months = field_from_profiles([0.0, 90 * 86400.0], Z, [_step(10), _step(15)])
    months = type(months)(**{**months.__dict__, "recorded": True})
    with pytest.raises(ValueError, match="scaled_field"):  # track() would replay it faster
        OracleTracker(months)
    assert math.isnan(OracleTracker(f).estimate)
