"""``pavement.strength_gain``: the concrete's strength gain with age as a scenario key.

A yes-or-no key of rigid pavements with its row and source (MEPDG, NCHRP 1-37A Part 2
Ch. 2), true by default (practice), false in the paper preset; each year's modulus of
rupture at its middle age in the rigid chain; the results say which was used.
"""

import dataclasses

import numpy as np
import pytest

from coupling.cli.common import load_scenario
from coupling.rigid.slab_inputs import SlabInputs
from coupling.scenario import PavementSection, Scenario, example_scenario_toml, parse_override
from coupling.scenario.flexible import RIGID_ONLY_KEYS
from coupling.scenario.presets import PRESETS, preset_overrides
from dynapave.errors import ScenarioError
from pavement.damage.strength_gain import modulus_of_rupture_ratio
from pavement.parameters import STRENGTH_GAIN

FLEX = {"pavement.type": "flexible"}


def test_the_key_is_its_row_true_by_default_with_its_source():
    meta = {f.name: f.metadata for f in dataclasses.fields(PavementSection)}["strength_gain"]
    assert meta["kind"] == "bool" and meta["row"] is STRENGTH_GAIN and "parameter" not in meta
    assert STRENGTH_GAIN.default is True and Scenario().pavement.strength_gain is True
    assert "MEPDG" in STRENGTH_GAIN.source and "NCHRP 1-37A Part 2 Ch. 2" in STRENGTH_GAIN.source
    assert STRENGTH_GAIN.source in meta["doc"]  # the annotated file's comment names it
    text = example_scenario_toml()
    assert "strength_gain = true" in text and "NCHRP 1-37A Part 2 Ch. 2" in text
    assert Scenario.from_toml(text) == Scenario()


def test_the_paper_preset_keeps_the_strength_constant():
    assert PRESETS["paper"]["pavement.strength_gain"] is False
    assert Scenario.preset("paper").pavement.strength_gain is False
    assert Scenario.preset("practice").pavement.strength_gain is True
    paper = Scenario.preset("paper")
    assert Scenario.from_toml(paper.to_toml()) == paper
    import coupling.scenario.presets as presets

    assert "pavement.strength_gain = false" in presets.__doc__


@pytest.mark.parametrize("value", ["yes", 1, 0.0, "true", [True]])
def test_a_value_that_is_not_true_or_false_is_refused_naming_the_key(value):
    with pytest.raises(ScenarioError, match=r"^pavement\.strength_gain = .*expected true or false"):
        Scenario().with_overrides({"pavement.strength_gain": value})


def test_the_key_from_a_file_and_from_the_command_line():
    s = Scenario.from_toml("[pavement]\nstrength_gain = false\n")
    assert s.pavement.strength_gain is False
    assert parse_override("pavement.strength_gain=false") == ("pavement.strength_gain", False)
    assert load_scenario(None, ["pavement.strength_gain=false"]).pavement.strength_gain is False
    with pytest.raises(ScenarioError, match=r"pavement\.strength_gain = 'no': expected true"):
        load_scenario(None, ["pavement.strength_gain=no"])
    with pytest.raises(ScenarioError, match=r"pavement\.strength_gain = 1: expected true or"):
        Scenario.from_toml("[pavement]\nstrength_gain = 1\n")


def test_a_flexible_scenario_treats_it_as_the_other_rigid_only_keys():
    assert "strength_gain" in RIGID_ONLY_KEYS
    flexible = Scenario().with_overrides(FLEX)  # at its default: accepted, not used
    assert flexible.pavement.strength_gain is True
    with pytest.raises(ScenarioError, match=r"pavement\.strength_gain: applies to rigid"):
        Scenario().with_overrides({**FLEX, "pavement.strength_gain": False})
    # a preset gives a flexible scenario only the keys that apply to it
    assert "pavement.strength_gain" not in preset_overrides("paper", "flexible")
    paper = Scenario.preset("paper", "flexible")
    assert paper.pavement.type == "flexible" and paper.pavement.strength_gain is True
    assert paper.analysis.thermal_form == "beam"  # the other preset keys are kept
    assert load_scenario(None, ["pavement.type=flexible"], "paper") == paper
    text = example_scenario_toml("paper", "flexible")
    assert "strength_gain" not in text.split("[[pavement.layers]]")[0]


def test_each_year_takes_the_strength_at_its_middle_age():
    years = 15
    gain = SlabInputs(Scenario()).strength_by_year(years)
    mr = Scenario().pavement.modulus_of_rupture
    np.testing.assert_array_equal(gain, mr * modulus_of_rupture_ratio(np.arange(years) + 0.5))
    assert gain[0] == pytest.approx(1.0873 * mr, rel=1e-4)  # half a year old
    assert gain[-1] == pytest.approx(1.1920 * mr, rel=1e-4)  # 14.5 years old
    constant = SlabInputs(Scenario.preset("paper")).strength_by_year(years)
    np.testing.assert_array_equal(constant, np.full(years, mr))
    assert "MEPDG" in SlabInputs(Scenario()).strength_attrs(years)["strength_gain"]
    text = SlabInputs(Scenario.preset("paper")).strength_attrs(years)["strength_gain"]
    assert text.startswith("none (pavement.strength_gain = false)")


@pytest.mark.slow
def test_a_run_says_which_strength_it_used_and_the_gain_lowers_the_damage():
    from support.chain import REDUCED

    from coupling.outputs.results import summary_lines
    from coupling.run import run_scenario

    runs = {
        gain: run_scenario(Scenario().with_overrides({**REDUCED, "pavement.strength_gain": gain}))
        for gain in (True, False)
    }
    for gain, run in runs.items():
        said = run.dataset.attrs["strength_gain"]
        assert said.startswith("MEPDG" if gain else "none (pavement.strength_gain = false)")
        assert run.summary["strength_gain"] == said
        (line,) = [
            x for x in summary_lines(run.summary) if x.measure == "concrete strength with age"
        ]
        assert line.value == said
    assert (
        "1.087 to 1.163 times the 28-day value (year 1 to 5)" in runs[True].summary["strength_gain"]
    )
    gained, constant = (runs[g].summary for g in (True, False))
    for key in ("slab_damage_dynamic", "slab_damage_static"):
        assert gained[key] < 0.5 * constant[key]
    # the truck is the same: only the damage law's strength moved
    assert gained["peak_normalised_aggregate_load"] == constant["peak_normalised_aggregate_load"]
