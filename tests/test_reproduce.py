"""``ctdkit reproduce``: files, JSON keys, and every published number beside ours."""

import contextlib
import io
import json

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from ctdkit.cli import main
from ctdkit.reproduce import CHAPTERS, PUBLISHED, FigureSpec, Value, reproduce, steps

CH5_FIGURES = {
    "fig_5_3_sensor_count_error.png",
    "fig_5_4_sensor_count_ratio.png",
    "fig_5_5_three_sensors.png",
    "fig_5_6_spacing_profiles.png",
    "fig_5_7_spacing_error.png",
    "fig_5_8_spacing_error.png",
}


@pytest.fixture(scope="module")
def chapter5(tmp_path_factory):
    """``ctdkit reproduce --only chapter5 --json`` (in process): the output folder and the JSON."""
    out = tmp_path_factory.mktemp("reproduce")
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        status = main(["reproduce", "--out", str(out), "--only", "chapter5", "--json"])
    assert status == 0
    return out, json.loads(buf.getvalue())


@pytest.fixture(scope="module")
def everything():
    """All chapters in process, no figures written, no real casts."""
    return reproduce(None, progress=False)


def test_chapter5_writes_figures_json_and_report(chapter5):
    out, printed = chapter5
    names = {p.name for p in out.iterdir()}
    assert CH5_FIGURES <= names
    assert {"results.json", "REPORT.md"} <= names
    saved = json.loads((out / "results.json").read_text(encoding="utf-8"))
    assert set(saved) >= {"ctdkit_version", "run_time_s", "chapters", "steps", "values", "tables"}
    assert saved["chapters"] == ["chapter5"] and printed["chapters"] == ["chapter5"]
    assert saved["n_figures"] == len(CH5_FIGURES)
    assert set(saved["tables"]) == {"table_5_1", "spacing_study"}
    for v in saved["values"]:
        assert set(v) >= {"key", "figure", "ours", "thesis", "difference", "agrees", "why"}
    # table 5.1: spacing of n sensors over 1 m
    spacing = {row["n"]: row["spacing_m"] for row in saved["tables"]["table_5_1"]}
    assert spacing == pytest.approx({2: 1.0, 3: 0.5, 4: 1 / 3, 5: 0.25, 6: 0.2})
    report = (out / "REPORT.md").read_text(encoding="utf-8")
    assert "| where | quantity | ours | thesis | difference | agrees | why they differ |" in report
    assert "MARES" in report


def test_chapter5_json_has_every_published_value_beside_ours(chapter5):
    _, printed = chapter5
    by_key = {v["key"]: v for v in printed["values"]}
    expected = {k for k, p in PUBLISHED.items() if k.startswith(("table_5", "fig_5"))}
    assert expected <= set(by_key)
    for key in expected:
        assert by_key[key]["thesis"] == pytest.approx(PUBLISHED[key][2])
        assert by_key[key]["ours"] is not None
    # fig. 5.5: three evenly spaced sensors give exactly the two-sensor slope
    assert by_key["fig_5_5.e_ratio_3"]["ours"] == pytest.approx(1.0, abs=1e-12)
    # fig. 5.7: best spacing 1.75 m for profile 1
    assert by_key["fig_5_7.best_spacing"]["agrees"] is True


def test_every_thesis_value_has_its_published_value_beside_it(everything):
    values = everything.values
    keys = [v.key for v in values]
    assert len(keys) == len(set(keys)), "duplicate value keys"
    published = [v for v in values if v.thesis is not None]
    # every number of PUBLISHED is reproduced, once, with the published value beside it
    assert {v.key for v in published} == set(PUBLISHED)
    for v in published:
        assert v.thesis == pytest.approx(PUBLISHED[v.key][2]), v.key
        assert v.ours is not None, v.key
        assert v.difference == pytest.approx(float(v.ours) - v.thesis)
        if not v.agrees:  # a disagreement must say why
            assert v.why, f"{v.key}: ours {v.ours} vs thesis {v.thesis} without a reason"


def test_thesis_numbers_reproduced(everything):
    by_key = {v.key: v for v in everything.values}
    # fig. 6.31 / 7.2: 15 m and 0.225 °C/m with table 6.3
    assert by_key["fig_6_31.z_hat_maf"].ours == pytest.approx(15.0, abs=0.05)
    assert by_key["fig_6_31.gradient"].ours == pytest.approx(0.225, abs=0.002)
    # table 6.2 crossings: 56, 131, 385
    for period, cross in ((90, 56), (30, 131), (10, 385)):
        assert by_key[f"table_6_2.crossings_T{period}"].ours == pytest.approx(cross, rel=0.05)
    # eq. 6.7 and §6.3.2: vehicle phase -5.59° (Kp = 25) and -36° (Kp = 5, T = 20 s)
    assert by_key["eq_6_7.phase_kp25"].ours == pytest.approx(-5.59, abs=0.1)
    assert by_key["sec_6_3_2.phase_kp5_T20"].ours == pytest.approx(-36.0, abs=0.5)
    # fig. 6.18: A1/2 with 2·K_ζ gives the same Ẑ
    assert by_key["fig_6_18.max_diff_a1_half_kzeta_x2"].ours < 1e-9
    # §6.4: qualitative claims of the parameter study hold
    for key in (
        "fig_6_14.3w_slower",
        "fig_6_16.a1_1_faster",
        "fig_6_19.a2_02_slower",
        "fig_6_26.maf_reduces_error",
        "fig_7_4.reached",
        "fig_7_7.reached",
    ):
        assert by_key[key].ours is True, key


def test_all_chapters_and_skips_without_data(everything):
    assert {s.chapter for s in everything.steps} == set(CHAPTERS)
    real = [s for s in everything.steps if s.name.startswith("real casts")]
    assert len(real) == 1 and "MARES" in real[0].skipped and real[0].figures == ()
    numbers = {f.number for f in everything.figures}
    for n in (
        "4.4",
        "4.8",
        "5.3",
        "5.8",
        "6.3",
        "6.4",
        "6.9",
        "6.11",
        "6.21",
        "6.25",
        "6.26",
        "6.28",
        "6.30",
        "6.31",
        "7.2",
        "7.4",
        "7.7",
        "7.9",
        "7.10",
    ):
        assert n in numbers, n
    names = [f.filename for f in everything.figures]
    assert len(names) == len(set(names)), "two figures share a file name"
    assert "fig_6_31_replay.png" in names


def test_real_casts_with_data(shared_data, tmp_path):
    r = reproduce(None, only="chapter7", data=shared_data, progress=False)
    real = [s for s in r.steps if s.name.startswith("real casts")][0]
    assert real.skipped is None
    assert {f.number for f in real.figures} == {"7.11", "7.12"}
    found = [v for v in real.values if v.key.endswith(".found")]
    assert found and all(v.ours for v in found)


def test_value_relations():
    assert Value("k", "f", "q", 0.1, 0.2, relation="<").agrees is True
    assert Value("k", "f", "q", 0.3, 0.2, relation="<").agrees is False
    assert Value("k", "f", "q", 1.0, 1.0, relation="=").agrees is True
    assert Value("k", "f", "q", 1.1, 1.0, relation="≈").agrees is True  # 15 % default
    assert Value("k", "f", "q", 1.2, 1.0, relation="≈").agrees is False
    assert Value("k", "f", "q", None, 1.0, relation="≈").agrees is False
    assert Value("k", "f", "q", True).agrees is True
    assert Value("k", "f", "q", 3.0, relation="value").agrees is None
    assert Value("k", "f", "q", np.float64(2.0), 1.0, relation="≈").to_dict()["difference"] == 1.0


def test_errors(run_cli, tmp_path):
    with pytest.raises(ValueError, match="only must be one of"):
        steps("chapter9")
    with pytest.raises(ValueError, match="--data must be a folder"):
        reproduce(None, only="chapter5", data=tmp_path / "missing", progress=False)
    proc = run_cli("reproduce", "--only", "chapter9")
    assert proc.returncode == 2 and "invalid choice" in proc.stderr
    proc = run_cli("reproduce", "--out", tmp_path, "--only", "chapter5", "--realisations", "0")
    assert proc.returncode == 2 and "--realisations: expected an integer >= 1" in proc.stderr


def test_plot_figure_needs_panels():
    from ctdkit.plot import plot_figure

    with pytest.raises(ValueError, match="has no panels"):
        plot_figure(FigureSpec("9.9", "empty", "nothing"))
    assert FigureSpec("6.31", "replay", "t").filename == "fig_6_31_replay.png"


finite = st.floats(-1e6, 1e6, allow_nan=False)


@given(ours=finite, thesis=finite)
def test_value_difference_and_bounds_property(ours, thesis):
    v = Value("k", "f", "q", ours, thesis, relation="≈")
    assert v.difference == ours - thesis
    assert Value("k", "f", "q", ours, thesis, relation="<").agrees is (ours < thesis)
    assert Value("k", "f", "q", ours, thesis, relation=">").agrees is (ours > thesis)
    # '≈' is within 15 % of the thesis value (absolute 0.15 around 0)
    assert v.agrees is (abs(ours - thesis) <= (0.15 if thesis == 0 else 0.15 * abs(thesis)))
