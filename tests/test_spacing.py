import json
import re
from collections import Counter

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ctdkit
from ctdkit import bin_average, datasets
from ctdkit.analytic import ParabolaProfile, SigmoidProfile
from ctdkit.sensors.spacing import (
    SPACINGS_PROFILE_1,
    SPACINGS_PROFILE_2,
    GaussianNoise,
    GradientNoise,
    OffsetNoise,
    sensor_count_error,
    spacing_error,
    thesis_spacings,
)

THESIS_BEST = {"logistic": 1.75, "tanh": 1.0}  # fig. 5.7 (profile 1), fig. 5.8 (profile 2)
GRIDS = {"logistic": SPACINGS_PROFILE_1, "tanh": SPACINGS_PROFILE_2}


def _within_one_step(grid, best, thesis):
    i = grid.index(thesis)
    return best in grid[max(i - 1, 0) : i + 2]


# ---------------------------------------------------------------- §5.1.1 sensor count
@pytest.mark.parametrize("name", ["tanh", "logistic", "thesis-parabola"])
def test_sensor_count_fig_5_3_5_4_5_5(name):
    r = sensor_count_error(datasets.analytic(name), rng=0)
    np.testing.assert_allclose(r.spacing, [1.0, 0.5, 1 / 3, 0.25, 0.2])  # table 5.1
    # fig. 5.5: the middle sensor of three has zero weight -> same error as two sensors
    assert r.e_mean[1] == pytest.approx(r.e_mean[0], rel=1e-12, abs=0)
    # fig. 5.3: more sensors, less error (strictly from 3 to 6)
    assert np.all(np.diff(r.e_mean[1:]) < 0)
    # fig. 5.4: six sensors improve on two by less than 20 %
    assert 0.8 < r.e_ratio[-1] < 1.0
    assert r.e_ratio[0] == 1.0


def test_sensor_count_pinned_values():
    # seeded regression of fig. 5.4 on the built-in tanh profile (ratio 0.91 ± 0.02)
    r = sensor_count_error(datasets.analytic("tanh"), rng=0)
    np.testing.assert_allclose(r.e_ratio, [1.0, 1.0, 0.963, 0.937, 0.912], atol=0.02)
    assert r.error_profile.shape == (5, r.depth.size)
    assert r.depth[0] == 29.5 and r.depth[-1] == pytest.approx(0.5, abs=0.016)


def test_noisy_reference_swamps_the_comparison():
    # eq. 5.8 against the noisy profile's own first difference: every count gets the same error
    r = sensor_count_error(datasets.analytic("tanh"), n_realisations=20, reference="noisy", rng=0)
    np.testing.assert_allclose(r.e_ratio, 1.0, atol=0.01)
    assert r.e_mean[0] > 10 * sensor_count_error(datasets.analytic("tanh"), rng=0).e_mean[0]


def test_offset_noise_bias_is_not_removed_by_more_sensors():
    # a 0.01 °C calibration offset over a 1 m body biases every count by 0.01 °C/m
    r = sensor_count_error(
        lambda z: 20.0 - 0.1 * z, noise=OffsetNoise(0.01), n_realisations=1, rng=0
    )
    np.testing.assert_allclose(r.e_mean, 0.01, rtol=1e-6)


def test_gaussian_noise_and_combination():
    p = datasets.analytic("tanh")
    g = sensor_count_error(p, noise=GaussianNoise(0.002), n_realisations=10, rng=0)
    both = sensor_count_error(
        p, noise=[GradientNoise(), GaussianNoise(0.002)], n_realisations=10, rng=0
    )
    assert g.e_mean[1] == pytest.approx(g.e_mean[0], rel=1e-12)
    assert np.all(g.e_mean < both.e_mean)


def test_sensor_count_reproducible_and_table():
    p = ParabolaProfile()
    a = sensor_count_error(p, (2, 4), n_realisations=5, rng=3)
    b = sensor_count_error(p, (2, 4), n_realisations=5, rng=np.random.default_rng(3))
    c = sensor_count_error(p, (2, 4), n_realisations=5, rng=4)
    np.testing.assert_array_equal(a.e_mean, b.e_mean)
    assert not np.array_equal(a.e_mean, c.e_mean)
    df = a.to_dataframe()
    assert df.index.name == "n" and list(df.columns) == ["spacing_m", "e_mean", "e_ratio"]
    assert df.attrs["profile"] == "thesis-parabola"
    ds = a.to_dataset()
    assert ds["error_profile"].dims == ("n_sensors", "depth")
    assert ds["e_mean"].values.tolist() == a.e_mean.tolist()


# ---------------------------------------------------------------- §5.1.2 spacing
@pytest.mark.parametrize("name", ["logistic", "tanh"])
def test_best_spacing_fig_5_7_5_8(name):
    p = datasets.analytic(name)
    grid = GRIDS[name]
    best = Counter()
    for seed in range(10):
        r = spacing_error(p, grid, 100, rng=seed)
        assert _within_one_step(grid, r.best_spacing, THESIS_BEST[name]), (seed, r.best_spacing)
        best[r.best_spacing] += 1
        # "for the same error there is a greater margin to the right of the optimum"
        left, right = r.margins(0.5 * r.errors[0])
        assert right > left
    # the thesis's spacing is the most frequent optimum over seeds
    assert best.most_common(1)[0][0] == THESIS_BEST[name]


@pytest.mark.parametrize("name", ["logistic", "tanh"])
def test_true_logging_step_within_one_grid_step(name):
    # 1 m/s x 15 ms = 1.5 cm between samples (the thesis text says 15 cm)
    r = spacing_error(datasets.analytic(name), GRIDS[name], 100, step=0.015, rng=0)
    assert _within_one_step(GRIDS[name], r.best_spacing, THESIS_BEST[name])


def test_spacing_error_components():
    p = SigmoidProfile.from_span("tanh", 3.5)
    r = spacing_error(p, [0.25, 1.0, 4.0], 50, rng=0)
    assert r.max_ideal == pytest.approx(float(p.max_gradient()), rel=1e-5)  # 5.9e-6: grid
    # small spacings overshoot (noise / d, eq. 5.3), large ones smooth the peak away
    assert r.max_noisy[0] > r.max_ideal > r.max_noisy[-1]
    assert r.span == pytest.approx(3.5) and r.profile == "tanh"
    df = r.to_dataframe()
    assert df.index.name == "spacing_m" and df.attrs["best_spacing_m"] == r.best_spacing
    ds = r.to_dataset()
    assert ds.attrs["best_spacing_m"] == 1.0 and ds["error"].dims == ("spacing",)
    assert r.margins(10.0) == (float("inf"), float("inf"))


def test_realistic_sensor_noise_prefers_shorter_spacing():
    # an SBE-class sensor (sigma 0.002 °C) is far quieter than eq. 5.4: the optimum moves left
    p = datasets.analytic("tanh")
    thesis = spacing_error(p, SPACINGS_PROFILE_2, 100, rng=0)
    quiet = spacing_error(p, SPACINGS_PROFILE_2, 100, noise=GaussianNoise(0.002), rng=0)
    assert quiet.best_spacing < thesis.best_spacing


def test_thesis_spacings():
    assert thesis_spacings(3.5) == SPACINGS_PROFILE_2 and thesis_spacings(None)[-1] == 7.0
    assert len(SPACINGS_PROFILE_1) == 21 and len(SPACINGS_PROFILE_2) == 16


def test_real_binned_cast(shared_data):
    # MANIFEST: CTD_with_sigma_e00.cnv, max |dT/dz| 0.63 °C/m at 42 m (1 m bins)
    ds = bin_average(ctdkit.read(shared_data / "ctd" / "CTD_with_sigma_e00.cnv"), 1.0)
    kw = {"start_depth": 120.0, "end_depth": 5.0}
    r = spacing_error(ds, SPACINGS_PROFILE_1, 20, rng=0, **kw)
    assert r.max_ideal == pytest.approx(0.63, abs=0.1)
    assert np.all(np.isfinite(r.errors)) and r.best_spacing in SPACINGS_PROFILE_1
    c = sensor_count_error(ds, n_realisations=5, rng=0, **kw)
    assert c.e_mean[1] == pytest.approx(c.e_mean[0], rel=1e-12)
    with pytest.raises(ValueError, match=r"the profile covers .* but the simulation needs 0…30 m"):
        spacing_error(ds, [1.0], 2)


def test_progress_bar_only_on_slow_terminal_runs(monkeypatch, capsys):
    import sys

    import ctdkit.sensors.spacing as sp

    assert sum(sp._chunks(60, "x")) == 60
    assert capsys.readouterr().err == ""
    clock = iter(range(0, 1000, 3))
    monkeypatch.setattr(sp.time, "perf_counter", lambda: float(next(clock)))
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True, raising=False)
    assert list(sp._chunks(60, "slow")) == [25, 25, 10]
    assert "slow" in capsys.readouterr().err


def test_errors():
    p = datasets.analytic("tanh")
    with pytest.raises(ValueError, match="reference must be one of 'ideal', 'noisy'; found 'x'"):
        sensor_count_error(p, reference="x")
    with pytest.raises(ValueError, match="n_realisations must be an integer >= 1; found 0"):
        sensor_count_error(p, n_realisations=0)
    with pytest.raises(ValueError, match="n_sensors must be a non-empty sequence of integers"):
        sensor_count_error(p, n_sensors=[])
    with pytest.raises(ValueError, match="n_sensors must be >= 2; found 1"):
        sensor_count_error(p, n_sensors=[1, 2])
    with pytest.raises(TypeError, match="noise must be a NoiseModel .* found str"):
        spacing_error(p, [1.0], noise=["thesis"])
    with pytest.raises(ValueError, match=r"spacings must be finite and > 0 \[m\]; found \[-1.0\]"):
        spacing_error(p, [-1.0])
    with pytest.raises(ValueError, match="spacings must be <= the crossing"):
        spacing_error(p, [31.0])
    with pytest.raises(ValueError, match="step must be finite and > 0"):
        spacing_error(p, [1.0], step=0)
    with pytest.raises(ValueError, match="dz must be finite and > 0"):
        spacing_error(p, [1.0], dz=-1)
    with pytest.raises(ValueError, match="must give finite temperatures"):
        spacing_error(lambda z: np.where(z > 10, np.nan, z), [1.0])
    with pytest.raises(ValueError, match="sigma must be finite and >= 0"):
        GaussianNoise(-1)
    with pytest.raises(ValueError, match="scale must be finite"):
        GradientNoise(np.inf)
    with pytest.raises(ValueError, match="offset must be finite"):
        OffsetNoise(np.nan)


# ---------------------------------------------------------------- CLI and plots
def test_cli_json_keys(run_cli):
    res = run_cli("spacing", "--json", "--realisations", "20", "--seed", "1")
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert set(out) == {"sensor_count", "spacing_study"}
    assert [row["n"] for row in out["sensor_count"]] == [2, 3, 4, 5, 6]
    assert set(out["sensor_count"][0]) == {"n", "spacing_m", "e_mean", "e_ratio"}
    assert [s["profile"] for s in out["spacing_study"]] == ["logistic", "tanh"]
    for s in out["spacing_study"]:
        assert set(s) == {"profile", "span_m", "best_spacing_m", "spacings_m", "errors"}
        assert len(s["spacings_m"]) == len(s["errors"])
    assert out["spacing_study"][1]["spacings_m"] == list(SPACINGS_PROFILE_2)


def test_cli_text_and_plot(run_cli, tmp_path):
    png = tmp_path / "ch5.png"
    res = run_cli("spacing", "--profile", "thesis-parabola", "--realisations", "5", "--plot", png)
    assert res.returncode == 0, res.stderr
    assert re.search(r"^\s+6\s+0\.200\s", res.stdout, re.M)
    assert "spacing study thesis-parabola" in res.stdout and png.stat().st_size > 10_000


def test_cli_errors(run_cli):
    res = run_cli("spacing", "--realisations", "0")
    assert (
        res.returncode == 2 and "--realisations: expected an integer >= 1; found '0'" in res.stderr
    )
    res = run_cli("spacing", "--profile", "time-varying")
    assert res.returncode == 1 and "time-varying field has no single T(z)" in res.stderr


def test_plots():
    import matplotlib.pyplot as plt

    from ctdkit.plot import plot_sensor_count, plot_spacing_error, plot_spacing_study

    c = sensor_count_error(ParabolaProfile(), n_realisations=2, rng=0)
    s = spacing_error(datasets.analytic("tanh"), [0.5, 1.0, 2.0], 2, rng=0)
    fig, ax = plt.subplots()
    assert plot_sensor_count(c, ratio=True, ax=ax) is ax
    assert ax.get_ylabel().startswith("e_ratio")
    assert plot_spacing_error(s, ax=ax) is ax
    axes = plot_spacing_study(c, [s, s])
    assert len(axes) == 4
    with pytest.raises(ValueError, match="axes must hold at least 3 Axes; found 1"):
        plot_spacing_study(c, [s], axes=[ax])
    with pytest.raises(ValueError, match="nothing to plot"):
        plot_spacing_study(None, [])
    plt.close("all")


@settings(max_examples=15, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    span=st.floats(2.0, 8.0),
    shift=st.floats(-5.0, 5.0),
    kind=st.sampled_from(["tanh", "logistic"]),
)
def test_properties_of_the_studies(seed, span, shift, kind):
    p = SigmoidProfile.from_span(kind, span)
    c = sensor_count_error(p, (2, 3, 6), n_realisations=2, rng=seed)
    assert c.e_mean[1] == pytest.approx(c.e_mean[0], rel=1e-12)  # fig. 5.5, any noise draw
    # the eq. 5.4 noise depends on dT/dz only: a warmer column gives the same errors
    r = spacing_error(p.temperature, [0.5, 1.0, 2.0], 3, rng=seed)
    warm = spacing_error(lambda z: p.temperature(z) + shift, [0.5, 1.0, 2.0], 3, rng=seed)
    np.testing.assert_allclose(warm.errors, r.errors, atol=1e-9)
    assert np.all(r.errors >= 0) and r.best_spacing in (0.5, 1.0, 2.0)


def test_cli_netcdf_profile_file(run_cli, tmp_path):
    path = tmp_path / "tanh.nc"
    datasets.load("tanh").to_netcdf(path)
    res = run_cli("spacing", "--profile", path, "--json", "--realisations", "3")
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert out["spacing_study"][0]["span_m"] == pytest.approx(3.5)
    assert out["spacing_study"][0]["spacings_m"][-1] == 4.5
