"""``ctdkit reproduce``: files, JSON keys, and every thesis entry against its tolerance.

Every entry of ``ctdkit/thesis/published.toml`` is checked here: the verdicts
are computed by :attr:`ctdkit.thesis.Value.verdict`; this file lists the
expected misses explicitly with their cause, so a changed verdict (a fixed
miss or a new one) fails a test.
"""

import contextlib
import io
import json
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from ctdkit.cli import main
from ctdkit.reproduce import CHAPTERS, PUBLISHED, FigureSpec, Value, reproduce, steps
from ctdkit.thesis import ENTRIES, verdict_counts
from ctdkit.thesis.published import load_entries

CH5_FIGURES = {
    "fig_5_3_sensor_count_error.png",
    "fig_5_4_sensor_count_ratio.png",
    "fig_5_5_three_sensors.png",
    "fig_5_6_spacing_profiles.png",
    "fig_5_7_spacing_error.png",
    "fig_5_8_spacing_error.png",
}

#: The thesis entries ctdkit misses, each with its measured cause (see REPORT.md).
EXPECTED_MISSES = {
    "fig_4_6.wide_windows_lower_peak_real": "SBE 19plus stand-in: the 40-point peak (0.544) "
    "is above the 30-point one (0.522)",
    "fig_5_8.best_spacing": "near tie: 1.25 m beats 1.0 m by less than one standard error",
    "eq_6_8.phase_hpf": "exact atan(0.1) = 5.71°; the thesis read 5.52° off fig. 6.7",
    "fig_6_15.w_third_slower": "ω/3 overshoots but its Ẑ_MAF settles sooner (534 vs 684 s)",
    "fig_6_23.stability_limit": "ctdkit's loop converges up to A1 = A2 = 10",
    "table_6_2.energy_T30": "ctdkit's T100 curve: 4896 J with σ = 0.004 °C (thesis 5851)",
    "table_6_2.energy_T10": "ctdkit's T100 curve: 25540 J with σ = 0.004 °C (thesis 29920)",
    "fig_6_30.approximately_quadratic": "exponent ≈ 1 (the thesis's own table gives 1.06)",
    "sec_7_1_2.gaussian_5m": "ctdkit's Gaussian (σ set from fig. 7.5) rises 0.005 in 1.6 m",
    "fig_7_5.parabola_variation": "exact 2.6²/1000 = 0.0068; the thesis read 0.005",
    "fig_7_9.t_follow": "the steady lag (0.42–0.50 m) sits on the 0.5 m threshold: 775 s",
    "fig_7_10.crosses_solution": "Ẑ_MAF lags the moving peak on one side: no crossing",
    "fig_7_11.sbe19plus_up.found": "from the fixed 15 m start the ESC stays at 13.6 m "
    "(the cast's maximum is at 3.75 m)",
    "fig_7_11.sbe19plus_down.found": "fixed 15 m start: 15.6 m (maximum at 9.25 m)",
    "fig_7_11.p5420304_up.found": "fixed 15 m start: 13.7 m (maximum at 36.25 m)",
    "fig_7_11.p5420304_down.found": "fixed 15 m start: 12.9 m (maximum at 39.25 m)",
}
#: Entries checked on several inputs: entry key → the record keys it produces.
PER_CAST = {
    "fig_7_11.found": {
        f"fig_7_11.{c}_{leg}.found" for c in ("sbe19plus", "p5420304") for leg in ("up", "down")
    }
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
def everything(shared_data):
    """All chapters in process with the recorded casts, no figures written."""
    return reproduce(None, data=shared_data, progress=False)


@pytest.fixture(scope="module")
def by_key(everything):
    return {v.key: v for v in everything.values}


def _entry_of(key):
    for entry, keys in PER_CAST.items():
        if key in keys:
            return entry
    return key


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
        assert set(v) >= {"key", "figure", "ours", "thesis", "tolerance", "verdict", "why"}
    spacing = {row["n"]: row["spacing_m"] for row in saved["tables"]["table_5_1"]}
    assert spacing == pytest.approx({2: 1.0, 3: 0.5, 4: 1 / 3, 5: 0.25, 6: 0.2})
    report = (out / "REPORT.md").read_text(encoding="utf-8").splitlines()
    # the report opens with the verdict summary
    assert report[4] == "| verdict | entries | meaning |"
    assert [line.split("|")[1].strip() for line in report[6:10]] == [
        "**matched**",
        "**missed**",
        "**not reproducible**",
        "**not a check**",
    ]


def test_every_entry_is_reproduced_once(everything):
    keys = [v.key for v in everything.values]
    assert len(keys) == len(set(keys)), "duplicate value keys"
    checked = [v for v in everything.values if v.verdict is not None]
    produced = {_entry_of(v.key) for v in checked}
    assert produced == set(ENTRIES), (
        f"not produced: {set(ENTRIES) - produced}; not in published.toml: {produced - set(ENTRIES)}"
    )
    for entry, expected in PER_CAST.items():
        assert {v.key for v in checked if _entry_of(v.key) == entry} == expected
    # one run counted once: fig. 7.2 is fig. 6.31's run, one entry for both
    assert not any(k.startswith("fig_7_2.z_hat") for k in keys)
    assert "fig. 7.2" in by_key_of(everything)["fig_6_31.z_hat_maf"].figure


def by_key_of(result):
    return {v.key: v for v in result.values}


def test_verdicts_are_the_expected_ones(everything):
    found = {}
    for v in everything.values:
        if v.verdict is None:
            continue
        kind = ENTRIES[_entry_of(v.key)].get("kind", "check")
        if kind == "not reproducible":
            expected = "not reproducible"
        elif kind in ("input", "by construction"):
            expected = "not a check"
        else:
            expected = "missed" if v.key in EXPECTED_MISSES else "matched"
        found[v.key] = (v.verdict, expected)
    wrong = {k: f"{got} (expected {exp})" for k, (got, exp) in found.items() if got != exp}
    assert not wrong, wrong
    assert set(EXPECTED_MISSES) <= set(found)
    counts = verdict_counts(everything)
    assert counts["missed"] == len(EXPECTED_MISSES)
    assert sum(counts.values()) == len(found)


def test_each_number_against_its_tolerance(by_key):
    """Recompute each numeric verdict from ours, the thesis value and the tolerance."""
    for key, e in ENTRIES.items():
        if "value" not in e or e.get("kind", "check") != "check":
            continue
        v = by_key[key]
        assert v.thesis == e["value"] and v.tolerance == e.get("tolerance"), key
        assert v.ours is not None, key
        ours, thesis = float(v.ours), float(e["value"])
        if e["relation"] == "<":
            within = ours < thesis
        elif e["relation"] == ">":
            within = ours > thesis
        else:
            within = abs(ours - thesis) <= e["tolerance"]
        assert within is (key not in EXPECTED_MISSES), (
            f"{key}: ours {ours} vs thesis {thesis} ± {e.get('tolerance')}"
        )


def test_table_6_2(everything, by_key):
    """Table 6.2 under the final scheme's sensor noise, with the causes of the energy misses."""
    rows = {r["T_s"]: r for s in everything.steps for r in s.tables.get("table_6_2", [])}
    assert sorted(rows) == [10.0, 30.0, 90.0]
    for period, cross in ((90, 56), (30, 131), (10, 385)):
        row = rows[float(period)]
        # crossings: ±1 (the thesis's count is an integer)
        assert abs(row["crossings"] - cross) <= 1, period
        # energies with noise lie above the noise-free ones, and include the idle draw
        assert row["energy_J"] > row["energy_J_no_noise"] > row["idle_J"] > 0
        assert row["linear_chart_J"] is not None
    energy = [by_key[f"table_6_2.energy_T{p}"] for p in (90, 30, 10)]
    assert energy[0].verdict == "matched"
    assert [e.verdict for e in energy[1:]] == ["missed", "missed"]
    assert all("without noise" in e.why and "idle term" in e.why for e in energy)
    # the chart's linear interpolation is computed (with --data) and carries its unit
    assert all("interpolation of the T100 chart gives" in e.why and " J" in e.why for e in energy)
    # the misses say, with numbers, why no curve consistent with the chart reaches them
    assert all("No T100 curve consistent with the published chart" in e.why for e in energy[1:])
    # steady state: exactly 3 times the crossings for 3 times the frequency
    assert by_key["sec_6_7.steady_ratio_30_90"].ours == pytest.approx(3.0, abs=1e-12)
    assert by_key["sec_6_7.steady_ratio_10_30"].ours == pytest.approx(3.0, abs=1e-12)


def test_no_circular_checks(by_key):
    # a value chosen from a sentence, or true by construction, is not counted as a match
    assert by_key["fig_7_5.gaussian_variation"].verdict == "not a check"
    assert "used to set σ" in by_key["fig_7_5.gaussian_variation"].conditions
    assert by_key["fig_6_18.a1_kzeta_trade"].verdict == "not a check"
    assert by_key["fig_6_18.a1_kzeta_trade"].ours < 1e-9
    assert {by_key[f"table_5_1.spacing_n{n}"].verdict for n in range(2, 7)} == {"not a check"}
    # the MARES numbers are reported, with a stand-in, as not reproducible
    for key in ("sec_7_3.gradient", "sec_7_3.depth_up", "sec_7_3.depth_down"):
        assert by_key[key].verdict == "not reproducible"


def test_thesis_conditions(everything, by_key):
    # fig. 6.31 / 7.2 run the final scheme with sensor noise
    fig631 = next(f for f in everything.figures if f.number == "6.31")
    assert fig631.replay.config.noise > 0 and fig631.replay.config.dt == 1e-3
    # fig. 7.11-7.12 start at the thesis's fixed 15 m
    real = [f for f in everything.figures if f.number in ("7.11", "7.12")]
    assert len(real) == 4
    assert all(float(f.replay.series["z"].values[0]) == pytest.approx(15.0) for f in real)
    # fig. 6.11-6.12: the open-loop test (K_ζ = 0) of fig. 6.10
    for number in ("6.11", "6.12"):
        spec = next(f for f in everything.figures if f.number == number)
        assert "open loop" in spec.title
    assert by_key["fig_6_31.z_hat_maf"].ours == pytest.approx(15.0, abs=0.05)


def test_report_summary_counts(everything):
    from ctdkit.thesis import report_markdown

    text = report_markdown(everything)
    counts = verdict_counts(everything)
    head = text.splitlines()[:12]
    for verdict, n in counts.items():
        assert f"| **{verdict}** | {n} |" in "\n".join(head)
    # every miss is listed with its cause in the summary
    summary = text.split("## Every entry")[0]
    for v in everything.values:
        if v.verdict == "missed":
            assert v.quantity.replace("|", "\\|") in summary and v.why


def test_all_chapters_and_skips_without_data():
    from ctdkit.thesis import chapter7
    from ctdkit.thesis.context import Context

    r = reproduce(None, only="chapter4", progress=False)
    assert {f.number for f in r.figures} == {"4.4", "4.5", "4.6", "4.7", "4.8"}
    keys = {v.key for v in r.values}
    assert "fig_4_6.wide_windows_lower_peak_ideal" in keys
    assert "fig_4_6.wide_windows_lower_peak_real" not in keys  # no stand-in cast
    skipped = chapter7.real_casts(Context(None, 0, 1))
    assert "MARES" in skipped.skipped and skipped.figures == () and skipped.values == ()
    assert steps() == [
        "_chapter4",
        "_chapter5",
        "_chapter6_vehicle",
        "_chapter6_esc",
        "_chapter6_maf_energy",
        "_chapter7_static",
        "_chapter7_time_varying",
        "_chapter7_real",
    ]
    assert set(CHAPTERS) == {"chapter4", "chapter5", "chapter6", "chapter7"}


def test_figures_of_every_chapter(everything):
    numbers = {f.number for f in everything.figures}
    for n in ("4.4", "4.8", "5.3", "5.8", "6.3", "6.9", "6.11", "6.23", "6.30", "6.31", "7.9"):
        assert n in numbers, n
    names = [f.filename for f in everything.figures]
    assert len(names) == len(set(names)), "two figures share a file name"


def test_published_toml_entries():
    # every numeric entry has a tolerance with its source, every entry a quote
    for key, e in ENTRIES.items():
        assert e.get("quote"), key
        if e["relation"] in ("≈", "="):
            assert e.get("tolerance_why"), key
    assert PUBLISHED["table_6_2.energy_T90"][2] == 4011.4


def test_load_entries_errors(tmp_path):
    bad = tmp_path / "p.toml"
    bad.write_text('[[entry]]\nkey = "a"\nwhere = "x"\nquantity = "q"\nrelation = "≈"\n')
    with pytest.raises(ValueError, match="has no tolerance"):
        load_entries(bad)
    entry = '[[entry]]\nkey = "a"\nwhere = "x"\nquantity = "q"\nrelation = "claim"\n'
    bad.write_text(entry + entry)
    with pytest.raises(ValueError, match="appears twice"):
        load_entries(bad)
    bad.write_text('[[entry]]\nkey = "a"\n')
    with pytest.raises(ValueError, match="lacks"):
        load_entries(bad)


def test_value_relations():
    assert Value("k", "f", "q", 0.1, 0.2, relation="<").agrees is True
    assert Value("k", "f", "q", 0.3, 0.2, relation="<").agrees is False
    assert Value("k", "f", "q", 1.0, 1.0, relation="=").agrees is True
    assert Value("k", "f", "q", 1.1, 1.0, relation="≈").agrees is True  # 15 % without a tolerance
    assert Value("k", "f", "q", 1.2, 1.0, relation="≈").agrees is False
    assert Value("k", "f", "q", 1.2, 1.0, relation="≈", tolerance=0.25).agrees is True  # absolute
    assert Value("k", "f", "q", None, 1.0, relation="≈").agrees is False
    assert Value("k", "f", "q", True).verdict == "matched"
    assert Value("k", "f", "q", False).verdict == "missed"
    assert Value("k", "f", "q", 3.0, relation="value").verdict is None
    assert Value("k", "f", "q", 9.0, 1.0, "", "≈", kind="by construction").verdict == "not a check"
    assert Value("k", "f", "q", 1.0, 1.0, relation="≈", kind="not reproducible").verdict == (
        "not reproducible"
    )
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


@given(ours=finite, thesis=finite, tol=st.floats(0, 1e3, allow_nan=False))
def test_value_difference_and_bounds_property(ours, thesis, tol):
    v = Value("k", "f", "q", ours, thesis, relation="≈", tolerance=tol)
    assert v.difference == ours - thesis
    assert v.agrees is (abs(ours - thesis) <= tol)
    assert v.verdict == ("matched" if v.agrees else "missed")
    assert Value("k", "f", "q", ours, thesis, relation="<").agrees is (ours < thesis)
    assert Value("k", "f", "q", ours, thesis, relation=">").agrees is (ours > thesis)
    # without a tolerance '≈' is within 15 % of the thesis value (absolute 0.15 around 0)
    w = Value("k", "f", "q", ours, thesis, relation="≈")
    assert w.agrees is (abs(ours - thesis) <= (0.15 if thesis == 0 else 0.15 * abs(thesis)))
    assert not math.isnan(v.difference)


def test_figures_are_written_atomically(tmp_path, monkeypatch):
    """A PNG write that fails half-way (disk full) keeps the earlier PNG and leaves no temp file."""
    import errno

    import matplotlib.figure

    from ctdkit.exceptions import WriteError

    real_savefig = matplotlib.figure.Figure.savefig
    names = [f.filename for f in reproduce(None, only="chapter4", progress=False).figures]
    earlier = tmp_path / names[1]
    earlier.write_bytes(b"earlier PNG")
    calls = []

    def failing_savefig(self, path, **kw):  # the second figure fails half-way
        calls.append(path)
        if len(calls) == 2:
            with open(path, "wb") as fh:
                fh.write(b"half a PNG")
            raise OSError(errno.ENOSPC, "No space left on device")
        return real_savefig(self, path, **kw)

    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", failing_savefig)
    with pytest.raises(WriteError, match=rf"cannot write .*{names[1]}: disk full"):
        reproduce(tmp_path, only="chapter4", progress=False)
    assert earlier.read_bytes() == b"earlier PNG"
    assert (tmp_path / names[0]).read_bytes()[:4] == b"\x89PNG"
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(names[:2])
