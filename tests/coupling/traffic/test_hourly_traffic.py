"""Traffic by hour of day met by the hourly gradients: the bins' traffic shares."""

import numpy as np
import pytest
from support.chain import REDUCED

from coupling import cli
from coupling.run import Pipeline
from coupling.scenario import Scenario
from coupling.traffic.climate import climate_bins, read_hourly_climate
from dynapave.errors import ScenarioError

HOURS = np.arange(24)
#: a day: warm afternoon, cool night (degF/in), each hour its own value
GRADIENT = np.round(1.6 * np.cos(2 * np.pi * (HOURS - 14) / 24) - 0.3, 2).tolist()
UNIFORM = [1 / 24] * 24
#: more trucks at night (a freight corridor)
NIGHT = np.where((HOURS < 6) | (HOURS >= 20), 2.0, 1.0)
NIGHT = (NIGHT / NIGHT.sum()).tolist()


def write_hourly(path, shares=None):
    """An hourly climate file; with ``shares`` a truck_share column, else without."""
    if shares is None:
        rows = [
            "hour,gradient [degF/in]",
            *[f"{h},{g!r}" for h, g in zip(HOURS, GRADIENT, strict=True)],
        ]
    else:
        rows = ["hour,gradient [degF/in],truck_share"]
        rows += [f"{h},{g!r},{s!r}" for h, g, s in zip(HOURS, GRADIENT, shares, strict=True)]
    path.write_text("\n".join(rows) + "\n")
    return str(path)


def test_a_file_without_truck_shares_is_uniform_and_the_key_sets_them(tmp_path):
    bare = write_hourly(tmp_path / "bare.csv")
    bins = read_hourly_climate(bare)
    assert bins.hourly and bins.traffic == "uniform"
    np.testing.assert_array_equal(bins.shares, np.full(24, 1 / 24))
    with_column = read_hourly_climate(write_hourly(tmp_path / "col.csv", NIGHT))
    s = Scenario().with_overrides({"climate.hourly_file": bare, "traffic.hourly_shares": NIGHT})
    keyed = climate_bins(s.climate, s.traffic.hourly_shares)
    assert keyed.traffic == "traffic.hourly_shares" and with_column.traffic == "file"
    np.testing.assert_array_equal(keyed.shares, with_column.shares)
    np.testing.assert_array_equal(keyed.gradients, with_column.gradients)


def test_gradient_levels_keep_their_shares_without_hourly_traffic():
    s = Scenario()
    bins = climate_bins(s.climate, s.traffic.hourly_shares)
    assert not bins.hourly and bins.traffic == "levels"
    np.testing.assert_array_equal(bins.shares, s.climate.shares)


@pytest.mark.parametrize(
    "shares, message",
    [
        ([1 / 23] * 23, "traffic.hourly_shares: 23 values; give 24"),
        ([0.1] * 24, "traffic.hourly_shares = .*must sum to 1"),
        ([-0.1, 0.1 + 1 / 24] + [1 / 24] * 22, r"traffic.hourly_shares\[0\] = -0.1: out of range"),
    ],
)
def test_bad_hourly_shares_are_refused_naming_the_key(tmp_path, shares, message):
    bare = write_hourly(tmp_path / "bare.csv")
    with pytest.raises(ScenarioError, match=message):
        Scenario().with_overrides({"climate.hourly_file": bare, "traffic.hourly_shares": shares})


def test_hourly_shares_need_an_hourly_climate_given_once(tmp_path):
    with pytest.raises(ScenarioError, match="traffic.hourly_shares: the climate's gradient levels"):
        Scenario().with_overrides({"traffic.hourly_shares": UNIFORM})
    column = write_hourly(tmp_path / "col.csv", UNIFORM)
    with pytest.raises(ScenarioError, match="traffic.hourly_shares: .*truck_share column"):
        Scenario().with_overrides({"climate.hourly_file": column, "traffic.hourly_shares": UNIFORM})


def test_bad_hourly_shares_exit_2_on_the_command_line(capsys):
    assert cli.main(["run", "--set", "traffic.hourly_shares=[0.5, 0.5]"]) == 2
    assert "traffic.hourly_shares" in capsys.readouterr().err


def evaluate(over):
    s = Scenario().with_overrides({**REDUCED, "traffic.years": 3, **over})
    pipe = Pipeline.build(s, lambda m: None)
    return pipe.evaluate(pipe.forces())


#: the curled slab of each gradient bin (tensionless foundation): one entry per bin, so
#: a climate of 24 hourly bins and one of a single gradient differ there by construction
PER_BIN = {"contact_fraction", "lift_off_fraction", "passing_contact_fraction", "curled_deflection"}


def assert_same_results(a, b):
    assert set(a.data_vars) == set(b.data_vars)
    for name in set(a.data_vars) - PER_BIN:
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)


#: the full-contact foundation where the identity is the traffic's alone: 24 hourly bins
#: of tensionless contact states would cost a minute of CPU (the night-hour test below
#: keeps the tensionless default: one bin with traffic, the others skipped)
FULL_CONTACT = {"pavement.foundation": "full_contact"}


@pytest.mark.slow
def test_uniform_hourly_traffic_equals_the_uniform_file_column(tmp_path):
    column = write_hourly(tmp_path / "col.csv", UNIFORM)
    today = evaluate({**FULL_CONTACT, "climate.hourly_file": column})
    bare = write_hourly(tmp_path / "bare.csv")
    assert_same_results(evaluate({**FULL_CONTACT, "climate.hourly_file": bare}), today)
    keyed = evaluate(
        {**FULL_CONTACT, "climate.hourly_file": bare, "traffic.hourly_shares": UNIFORM}
    )
    assert_same_results(keyed, today)
    assert keyed.attrs["hourly_traffic"] == "traffic.hourly_shares"


@pytest.mark.slow
def test_all_traffic_in_one_hour_meets_that_hours_gradient_alone(tmp_path):
    """Night traffic meets the night gradient: every truck at 03:00 gives the damage of a
    climate of the 03:00 gradient alone (and differs from the same trucks at 15:00)."""
    bare = write_hourly(tmp_path / "bare.csv")
    results = {}
    for hour in (3, 15):
        shares = np.zeros(24)
        shares[hour] = 1.0
        hourly = evaluate({"climate.hourly_file": bare, "traffic.hourly_shares": shares.tolist()})
        alone = evaluate(
            {"climate.gradients": [f"{GRADIENT[hour]!r} degF/in"], "climate.shares": [1.0]}
        )
        assert_same_results(hourly, alone)
        results[hour] = float(hourly["slab_damage"].sel(case="dynamic").isel(year=-1))
    assert results[3] != pytest.approx(results[15], rel=1e-3)
