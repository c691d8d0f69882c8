"""Scenarios: defaults, units, TOML round trip, overrides and every error path."""

import math
import tomllib

import pytest

from coupling.scenario import Scenario, example_scenario_toml, parse_override
from dynapave.units import to_si, ureg

FT, IN, MPH, PSI = 0.3048, 0.0254, 0.44704, 6894.757293168361


THREE_LEVELS = ["-1 degF/in", "0 degF/in", "1.5 degF/in"]


def test_defaults_are_the_papers_base_case():
    s = Scenario()
    assert s.vehicle.type == "single_leaf"
    assert s.vehicle.speed == pytest.approx(35 * MPH, rel=1e-15)
    assert s.pavement.joint_spacing == pytest.approx(30 * FT, rel=1e-15)
    assert s.pavement.thickness == pytest.approx(10 * IN, rel=1e-15)
    assert s.pavement.fault_height == pytest.approx(0.5 * IN, rel=1e-15)
    assert s.pavement.doweled is False
    assert s.traffic.years == 15
    assert s.analysis.n_slabs_simulated == 20
    assert math.isclose(sum(s.climate.shares), 1.0)


def test_values_are_si_whatever_the_input_form():
    a = Scenario().with_overrides({"vehicle.speed": "55 mph", "pavement.thickness": "25.4 cm"})
    b = Scenario().with_overrides({"vehicle.speed": 55 * MPH, "pavement.thickness": 0.254})
    c = Scenario().with_overrides(
        {"vehicle.speed": ureg.Quantity(55, "mph"), "pavement.thickness": ureg.Quantity(10, "in")}
    )
    assert a.vehicle.speed == pytest.approx(b.vehicle.speed, rel=1e-15)
    assert c.vehicle.speed == pytest.approx(b.vehicle.speed, rel=1e-15)
    assert a.pavement.thickness == pytest.approx(b.pavement.thickness, rel=1e-15)
    assert c.pavement.thickness == pytest.approx(b.pavement.thickness, rel=1e-15)
    # temperature rates: 1 degF/in = (5/9) K per 0.0254 m
    s = Scenario().with_overrides({"climate.gradients": ["2 degF/in"], "climate.shares": [1.0]})
    assert s.climate.gradients[0] == pytest.approx(2 * (5 / 9) / IN, rel=1e-14)
    s = Scenario().with_overrides({"pavement.elastic_modulus": "30 GPa"})
    assert s.pavement.elastic_modulus == 30e9
    assert Scenario().pavement.modulus_of_rupture == pytest.approx(650 * PSI, rel=1e-15)


def test_toml_round_trip_of_the_default_and_of_a_changed_scenario(tmp_path):
    s = Scenario()
    assert Scenario.from_toml(s.to_toml()) == s
    assert Scenario.from_toml(s.to_toml(annotated=True)) == s
    changed = s.with_overrides(
        {
            "name": "walking beam, 55 mph",
            "vehicle.type": "walking_beam",
            "vehicle.speed": "88.5 km/h",
            "vehicle.parameters.drive.beta": "2e-3 ft",
            "vehicle.parameters.steer.tire.pressure": 689475.7,
            "pavement.fault_height": "0.1 in",  # doweled eq. 3 reaches it (peak 0.118 in)
            "pavement.joint_spacing": "6.1 m",
            "pavement.doweled": True,
            "pavement.curl": "up",
            "traffic.growth_rate": 0.02,
            "climate.gradients": ["-0.7 degF/in", "1.3 degF/in"],
            "climate.shares": [0.4, 0.6],
            "analysis.fault_levels": ["0.1 in", "0.3 in", "0.7 in"],
            "analysis.fatigue_law": "pca",
        }
    )
    path = tmp_path / "s.toml"
    path.write_text(changed.to_toml(), encoding="utf-8")
    back = Scenario.from_toml(path)
    assert back == changed
    # a plain SI number given in Python is kept as exact text with its unit (files need units)
    assert back.vehicle.parameters == {
        "drive.beta": "2e-3 ft",
        "steer.tire.pressure": "689475.7 Pa",
    }
    assert to_si(back.vehicle.parameters["steer.tire.pressure"], "Pa", "p") == 689475.7
    assert back.key() == changed.key() != s.key()
    # SI-valued dict round trip too
    assert Scenario.from_dict(changed.to_dict(units=False)) == changed


def test_example_scenario_is_annotated_and_loads_to_the_default():
    text = example_scenario_toml()
    data = tomllib.loads(text)
    assert Scenario.from_toml(text) == Scenario()
    lines = text.splitlines()
    n_keys = 0
    for i, line in enumerate(lines):
        if line and not line.startswith(("#", "[")) and "=" in line:
            n_keys += 1
            assert lines[i - 1].startswith("#"), f"key without a comment: {line}"
    expected = 1 + sum(len(v) for v in data.values() if isinstance(v, dict)) - 1  # minus params
    assert n_keys == expected
    assert 'speed = "35 mph"' in text and 'thickness = "10 in"' in text


def test_with_overrides_returns_a_new_scenario():
    s = Scenario()
    t = s.with_overrides({"pavement.fault_height": "0.25 in"})
    assert t.pavement.fault_height == pytest.approx(0.25 * IN, rel=1e-15)
    assert s.pavement.fault_height == pytest.approx(0.5 * IN, rel=1e-15)
    with pytest.raises(AttributeError):
        s.pavement.thickness = 1.0  # frozen


def _write_csv_profile(path, n=200, dx=0.025):
    rows = "\n".join(f"{i * dx:.4f},{0.1 * (i % 7):.3f}" for i in range(n))
    path.write_text("distance (m),elevation (mm)\n" + rows + "\n", encoding="utf-8")


def test_relative_profile_file_is_relative_to_the_scenario_file(tmp_path):
    _write_csv_profile(tmp_path / "road.csv")
    sub = tmp_path / "cases"
    sub.mkdir()
    (sub / "s.toml").write_text('[pavement]\nprofile_file = "../road.csv"\n', encoding="utf-8")
    s = Scenario.from_toml(sub / "s.toml")
    assert (tmp_path / "road.csv").samefile(s.pavement.profile_file)


def test_parse_override_reads_toml_values_or_plain_strings():
    assert parse_override("traffic.years=20") == ("traffic.years", 20)
    assert parse_override("pavement.fault_height=0.25 in") == ("pavement.fault_height", "0.25 in")
    assert parse_override('pavement.fault_height="0.25 in"') == (
        "pavement.fault_height",
        "0.25 in",
    )
    assert parse_override("pavement.doweled=true") == ("pavement.doweled", True)
    assert parse_override("climate.shares=[0.5, 0.5]") == ("climate.shares", [0.5, 0.5])
    with pytest.raises(ValueError, match="expected key=value"):
        parse_override("traffic.years")


# ----------------------------------------------------------------------------- errors


@pytest.mark.parametrize(
    "toml, message",
    [
        (
            "[pavement]\nthicknes = '9 in'\n",
            r"'pavement.thicknes'; did you mean 'pavement.thickness'",
        ),
        ("[pavment]\nthickness = '9 in'\n", r"'pavment'; did you mean 'pavement'"),
        ("speeed = '35 mph'\n", r"'speeed'; did you mean 'vehicle.speed'"),
        ("[analysis]\nfatigue = 'pca'\n", r"did you mean 'analysis.fatigue_law'"),
    ],
)
def test_unknown_keys_name_the_key_and_suggest_the_nearest(toml, message):
    with pytest.raises(ValueError, match=message):
        Scenario.from_toml(toml)


def test_unknown_override_key_is_refused():
    with pytest.raises(
        ValueError, match=r"'traffic.vehicle_per_day'; did you mean 'traffic.vehicles_per_day'"
    ):
        Scenario().with_overrides({"traffic.vehicle_per_day": 10})


@pytest.mark.parametrize(
    "overrides, message",
    [
        (
            {"vehicle.speed": "-35 mph"},
            r"vehicle.speed = '-35 mph': out of range; valid: 0 mph < value",
        ),
        ({"vehicle.speed": "35 kg"}, r"vehicle.speed.*wrong dimension"),
        (
            {"vehicle.type": "single-leaf"},
            r"vehicle.type = 'single-leaf'.*did you mean 'single_leaf'",
        ),
        (
            {"pavement.thickness": "0 in"},
            r"pavement.thickness = '0 in': out of range; valid: 0 in < value <= 30 in",
        ),
        (
            {"pavement.fault_height": "0.6 in", "pavement.thickness": "0.5 in"},
            r"pavement.fault_height = 0.6 in: must be smaller than pavement.thickness = 0.5 in",
        ),
        (
            {"pavement.poisson_ratio": 0.5},
            r"pavement.poisson_ratio = 0.5: out of range; valid: 0 < value < 0.5",
        ),
        ({"pavement.poisson_ratio": 0.0}, r"pavement.poisson_ratio"),
        ({"pavement.poisson_ratio": "abc"}, r"pavement.poisson_ratio = 'abc': expected a number"),
        (
            {"climate.gradients": THREE_LEVELS, "climate.shares": [0.5, 0.3, 0.1]},
            r"climate.shares = \[0.5, 0.3, 0.1\]: must sum to 1",
        ),
        (
            {"climate.gradients": THREE_LEVELS, "climate.shares": [0.5, 0.5]},
            r"2 shares for 3 gradient levels",
        ),
        (
            {"climate.gradients": ["12 degF/in"], "climate.shares": [1.0]},
            r"climate.gradients\[0\].*valid: -5 degF/in <= value <= 5 degF/in",
        ),
        (
            {"pavement.joint_spacing": "13 ft"},
            r"joint_spacing = 13 ft: the faulting model.*> 13.5 ft.*fault_feedback = false",
        ),
        ({"pavement.joint_spacing": "13.5 ft"}, r"needs joint spacing > 13.5 ft"),
        ({"pavement.doweled": "yes"}, r"pavement.doweled = 'yes': expected true or false"),
        ({"traffic.years": 2.5}, r"traffic.years = 2.5: expected a whole number"),
        ({"traffic.years": 0}, r"traffic.years = 0: out of range; valid: 1 <= value <= 100"),
        ({"traffic.vehicles_per_day": 0}, r"traffic.vehicles_per_day = 0: out of range"),
        (
            {"analysis.transient_slabs": 20},
            r"analysis.transient_slabs = 20: must be smaller than analysis.n_slabs_simulated = 20",
        ),
        ({"analysis.fault_levels": ["0.5 in", "0.25 in"]}, r"strictly increasing"),
        (
            {"analysis.fault_levels": ["0 in", "0.25 in"]},
            r"pavement.fault_height = 0.5 in: must lie within analysis.fault_levels",
        ),
        ({"analysis.fatigue_law": "aashto"}, r"analysis.fatigue_law = 'aashto': unknown value"),
        ({"analysis.output_spacing": "2 m"}, r"analysis.output_spacing"),
        (
            {"pavement.wheel_path_offset": "13 ft"},
            r"pavement.wheel_path_offset.*smaller than pavement.lane_width",
        ),
        (
            {"pavement.profile_file": "/nonexistent/road.csv"},
            r"pavement.profile_file = '/nonexistent/road.csv': file not found",
        ),
        (
            {"vehicle.parameters.drive.beta": "four mm"},
            r"vehicle.parameters.drive.beta = 'four mm'",
        ),
        ({"vehicle.parameters.drive.beta": True}, r"vehicle.parameters.drive.beta = True"),
        (
            {"vehicle.parameters.drive.bta": "2e-3 ft"},
            r"unknown vehicle parameter 'vehicle.parameters.drive.bta'.*did you mean 'drive.beta'",
        ),
        ({"vehicle.parameters.drive.beta": "3 kg"}, r"vehicle.parameters.drive.beta.*dimension"),
        (
            {"vehicle.parameters.drive.beam_mass": 100.0},
            r"unknown vehicle parameter.*vehicle.type = 'single_leaf'",
        ),
        (
            {"pavement.curl": "up", "pavement.warp_radius": "60 ft"},
            r"pavement.warp_radius = 60 ft: too tight.*>= 2.5 \* joint_spacing = 75 ft",
        ),
    ],
)
def test_bad_values_name_key_value_and_range(overrides, message):
    with pytest.raises(ValueError, match=message):
        Scenario().with_overrides(overrides)


def test_short_slabs_are_allowed_without_the_faulting_model():
    s = Scenario().with_overrides(
        {"pavement.joint_spacing": "12 ft", "analysis.fault_feedback": False}
    )
    assert s.pavement.joint_spacing == pytest.approx(12 * FT, rel=1e-15)


def test_a_bad_profile_file_is_refused_before_any_run(tmp_path):
    bad = tmp_path / "road.csv"
    bad.write_text("distance,elevation\n0,0\n0.025,1\n", encoding="utf-8")
    with pytest.raises(ValueError, match=r"pavement.profile_file = .*road.csv.*no unit"):
        Scenario().with_overrides({"pavement.profile_file": str(bad)})


def test_tandem_parameters_are_valid_for_tandem_trucks():
    s = Scenario().with_overrides(
        {"vehicle.type": "walking_beam", "vehicle.parameters.drive.spacing": "52 in"}
    )
    assert s.vehicle.parameters == {"drive.spacing": "52 in"}


def test_scenarios_pickle_and_hash():
    import pickle

    s = Scenario().with_overrides({"vehicle.parameters.drive.beta": "2e-3 ft"})
    assert pickle.loads(pickle.dumps(s)) == s
    assert hash(Scenario()) == hash(Scenario())


def test_bad_files_and_sections():
    with pytest.raises(ValueError, match="invalid TOML"):
        Scenario.from_toml("[pavement\nthickness = 1\n")
    with pytest.raises(ValueError, match="scenario file not found: 'nope.toml'"):
        Scenario.from_toml("nope.toml")
    with pytest.raises(ValueError, match=r"pavement: expected a table \[pavement\]"):
        Scenario.from_dict({"pavement": 3})


def test_the_paper_preset_follows_the_paper_where_it_states_its_choice():
    from coupling.scenario.presets import PRESETS

    paper, practice = Scenario.preset("paper"), Scenario.preset("practice")
    assert practice == Scenario()
    assert paper.analysis.thermal_form == "beam" and practice.analysis.thermal_form == "plate"
    assert paper.climate.built_in_curl == 0.0 and practice.climate.built_in_curl < 0
    assert Scenario.from_toml(paper.to_toml()) == paper
    assert set(PRESETS) == {"practice", "paper"}
    with pytest.raises(ValueError, match="preset = 'mepdg': unknown"):
        Scenario.preset("mepdg")


def test_keys_added_later_leave_a_scenario_key_unchanged_while_at_their_defaults():
    # the keys these scenarios had before the pavement type, lateral wander, hourly
    # traffic, profile channels and allow_implausible existed (commit cb4539e); the
    # concrete's strength gain with age (pavement.strength_gain, default true) and the
    # tensionless foundation (pavement.foundation) change the results, so a scenario
    # keeps its key where it keeps the constant strength and the full contact
    constant = {"pavement.strength_gain": False, "pavement.foundation": "full_contact"}
    assert Scenario().with_overrides(constant).key() == "9a85c33ad7d83938"
    assert Scenario.preset("paper").key() == "93b209b3a931bafd"  # the paper's: both as before
    changed = {"pavement.fault_height": "0.25 in", "vehicle.type": "four_leaf"}
    assert Scenario().with_overrides({**changed, **constant}).key() == "aceeb02a3f9125af"
    # the default's results differ from those of before: so does its key
    assert Scenario().key() == "30003caaa962d7dc"
    # a flexible scenario does not use it (at its default there): left out of its key
    flexible = Scenario().with_overrides({"pavement.type": "flexible"})
    assert flexible.pavement.strength_gain is True
    assert flexible.pavement.foundation == "tensionless"
    assert flexible.key() == "f9cd71e9f4008132"  # as before the key existed
    # a key in use is hashed: a non-default value changes the key
    for key, value in (
        ("traffic.wander_std", "10 in"),
        ("analysis.allow_implausible", True),
        ("traffic.wander_points", 3),
        ("pavement.type", "flexible"),
    ):
        assert Scenario().with_overrides({key: value}).key() != Scenario().key(), key
