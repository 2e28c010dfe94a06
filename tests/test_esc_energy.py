"""Table 6.2 energies with the T100 curve and the thesis's sensor noise (issue #16 item 6)."""

from __future__ import annotations

import pytest

from ctdkit.esc.energy_table import TABLE_6_2_NOISE, table_6_2

#: Thesis table 6.2: T [s] → (energy [J], crossings).
THESIS = {90.0: (4011.4, 56), 30.0: (5851.4, 131), 10.0: (29920.0, 385)}


@pytest.fixture(scope="module")
def rows():
    return {r["T_s"]: r for r in table_6_2()}


#: Measured at σ = 0.004 °C (TABLE_6_2_NOISE, chosen without looking at the energies):
#: 4106 / 4896 / 25540 J, 56 / 131 / 384 crossings.
MEASURED = {90.0: 4106.0, 30.0: 4896.0, 10.0: 25540.0}


@pytest.mark.parametrize("period", sorted(THESIS))
def test_table_6_2_energies_and_crossings(rows, period):
    energy, crossings = THESIS[period]
    assert rows[period]["energy_J"] == pytest.approx(MEASURED[period], rel=0.005)
    assert abs(rows[period]["crossings"] - crossings) <= 1
    # the verdict against the thesis: T = 90 s and 10 s within 15 %, T = 30 s a miss (−16 %)
    within = abs(rows[period]["energy_J"] / energy - 1) <= 0.15
    assert within == (period != 30.0)


def test_noise_free_energies_miss_the_slow_missions():
    # without sensor noise the slow missions are 33–44 % low (measured −43.5 / −33.4 %)
    rows = {r["T_s"]: r["energy_J"] for r in table_6_2(0.0, periods=(90.0, 30.0))}
    assert rows[90.0] < 0.6 * THESIS[90.0][0] and rows[30.0] < 0.7 * THESIS[30.0][0]
    assert TABLE_6_2_NOISE == 0.004
