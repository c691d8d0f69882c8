"""The flexible pavement's inputs obey the input rules: units required in files, study
files and ``--set`` (layers, [pavement.flexible] quantities, temperatures), SI floats in
Python, plausible ranges with sources (the layers by position), allowed and recorded."""

import dataclasses

import pytest

from coupling import cli
from coupling.cli.common import load_scenario
from coupling.scenario import Scenario, example_scenario_toml
from coupling.scenario.flexible import FIELD_ROWS, TEMPERATURE_FIELDS, FlexibleSection
from coupling.scenario.plausibility import (
    flexible_implausible,
    implausible_values,
    plausibility_attrs,
)
from coupling.study import Study
from dynapave.errors import ScenarioError
from dynapave.units import INCH, PSI
from pavement.flexible.parameters import (
    FLEXIBLE_PARAMETERS,
    celsius_text,
    convert_temperature,
    instantaneous_modulus,
    layer_rows,
)

KSI = 1000 * PSI
BASE_SUBGRADE = [("10 in", "40 ksi", 0.4), ("10 ksi", 0.45)]
FLEX = {"pavement.type": "flexible"}
HEAD = '[pavement]\ntype = "flexible"\n'
LAYERS = (
    "[[pavement.layers]]\nthickness = {h1}\nmodulus = {e1}\npoisson = 0.35\n"
    '[[pavement.layers]]\nthickness = "10 in"\nmodulus = "40 ksi"\npoisson = 0.4\n'
    "[[pavement.layers]]\nmodulus = {e3}\npoisson = 0.45\n"
)


def flexible(**overrides) -> Scenario:
    return Scenario().with_overrides({**FLEX, **overrides})


def layers_toml(h1='"6 in"', e1='"500 ksi"', e3='"10 ksi"') -> str:
    return HEAD + LAYERS.format(h1=h1, e1=e1, e3=e3)


# ------------------------------------------------------------------ units required: files


@pytest.mark.parametrize(
    "toml, message",
    [
        (layers_toml(e1="500e3"), 'pavement.layers[0].modulus = 500000: give a unit, e.g. '
         '"500000 ksi"'),
        (layers_toml(h1="6"), 'pavement.layers[0].thickness = 6: give a unit, e.g. "6 in"'),
        (layers_toml(e3="10"), 'pavement.layers[2].modulus = 10: give a unit, e.g. "10 ksi"'),
        (layers_toml(e3="nan"), "pavement.layers[2].modulus = nan: must be finite, with a unit"),
        (HEAD + 'layers = [["6 in", 500, 0.35], ["10 ksi", 0.45]]\n',
         'pavement.layers[0].modulus = 500: give a unit, e.g. "500 ksi"'),
        (HEAD + 'layers = [["6 in", "500 ksi", 0.35], [10, 0.45]]\n',
         'pavement.layers[1].modulus = 10: give a unit'),
        (HEAD + "[pavement.flexible]\nseason_temperatures = [5, 18, 35, 20]\n",
         'pavement.flexible.season_temperatures[0] = 5: give a unit, e.g. "5 degC"'),
        (HEAD + "[pavement.flexible]\nreference_temperature = 294.25\n",
         'pavement.flexible.reference_temperature = 294.25: give a unit, e.g. "294.25 degC"'),
        (HEAD + "[pavement.flexible]\nreference_temperature = inf\n",
         "pavement.flexible.reference_temperature = inf: must be finite, with a unit"),
        (HEAD + "[pavement.flexible]\narrhenius_activation_energy = 200\n",
         'pavement.flexible.arrhenius_activation_energy = 200: give a unit, e.g. "200 kJ/mol"'),
        (HEAD + "[pavement.flexible]\nrutting_subgrade_depth = 40\n",
         'pavement.flexible.rutting_subgrade_depth = 40: give a unit, e.g. "40 in"'),
        (HEAD + "[pavement.flexible]\nwlf_c2 = 92\n",
         'pavement.flexible.wlf_c2 = 92: give a unit, e.g. "92 K"'),
        (HEAD + "[pavement.flexible]\nrelaxation_equilibrium = 1e8\n",
         'pavement.flexible.relaxation_equilibrium = 1e+08: give a unit, e.g. "1e+08 GPa"'),
        (HEAD + '[pavement.flexible]\nrelaxation_coefficients = ["6 GPa", 5e9]\n',
         'pavement.flexible.relaxation_coefficients[1] = 5e+09: give a unit, e.g. "5e+09 GPa"'),
        (HEAD + '[pavement.flexible]\nrelaxation_times = [1e-4, "1 ms"]\n',
         'pavement.flexible.relaxation_times[0] = 0.0001: give a unit, e.g. "0.0001 s"'),
    ],
)  # fmt: skip
def test_a_plain_number_for_a_dimensional_flexible_value_in_a_file_is_refused(
    tmp_path, toml, message
):
    path = tmp_path / "asphalt.toml"
    path.write_text(toml, encoding="utf-8")
    with pytest.raises(ScenarioError) as err:
        Scenario.from_toml(path)
    assert message in str(err.value)


def test_dimensionless_flexible_values_stay_plain_in_files():
    s = Scenario.from_toml(
        layers_toml() + "[pavement.flexible]\nwlf_c1 = 20\nfatigue_beta1 = 2\nair_voids = 0.06\n"
        "rutting_mu = [0.3, 0.2, 0.05]\nrutting_alpha = [0.7, 0.8, 0.85]\n"
        "season_shares = [0.1, 0.2, 0.3, 0.4]\nsubgrade_k2 = 4.5\ncracking_c3 = 6000\n"
    )
    f = s.pavement.flexible
    assert (f.wlf_c1, f.fatigue_beta1, f.air_voids, f.subgrade_k2) == (20.0, 2.0, 0.06, 4.5)
    assert f.rutting_alpha == (0.7, 0.8, 0.85) and f.season_shares == (0.1, 0.2, 0.3, 0.4)
    assert [layer[2] for layer in s.pavement.layers] == [0.35, 0.4, 0.45]


def test_the_example_flexible_file_gives_every_dimensional_value_a_unit():
    text = example_scenario_toml(pavement="flexible")
    assert 'reference_temperature = "21.1 degC"' in text and "(absolute; required)" in text
    assert "plain number is in K" not in text
    assert Scenario.from_toml(text) == flexible()


# ------------------------------------------------------------------ units required: --set


@pytest.mark.parametrize(
    "item, message",
    [
        ("pavement.flexible.reference_temperature=20",
         '--set pavement.flexible.reference_temperature = 20: give a unit, e.g. "20 degC"'),
        ("pavement.flexible.season_temperatures=[5, 18, 35, 20]",
         '--set pavement.flexible.season_temperatures[0] = 5: give a unit'),
        ("pavement.flexible.relaxation_times=[1e-4, 1e-3]",
         '--set pavement.flexible.relaxation_times[0] = 0.0001: give a unit, e.g. "0.0001 s"'),
        ("pavement.flexible.arrhenius_activation_energy=200", 'e.g. "200 kJ/mol"'),
        ('pavement.layers=[{thickness = 6, modulus = "500 ksi", poisson = 0.35}, '
         '{modulus = "10 ksi", poisson = 0.45}]',
         '--set pavement.layers[0].thickness = 6: give a unit, e.g. "6 in"'),
        ('pavement.layers=[["6 in", "500 ksi", 0.35], [10000, 0.45]]',
         '--set pavement.layers[1].modulus = 10000: give a unit'),
        ("pavement.flexible={wlf_c2 = 92}", '--set pavement.flexible.wlf_c2 = 92: give a unit'),
    ],
)  # fmt: skip
def test_set_needs_units_for_flexible_values(item, message, capsys):
    with pytest.raises(ScenarioError) as err:
        load_scenario(None, ["pavement.type=flexible", item])
    assert message in str(err.value)
    assert cli.main(["run", "--set", "pavement.type=flexible", "--set", item]) == 2
    assert message in capsys.readouterr().err


def test_set_with_units_and_plain_dimensionless_values():
    s = load_scenario(
        None,
        [
            "pavement.type=flexible",
            "pavement.flexible.reference_temperature=20 degC",
            'pavement.flexible.season_temperatures=["41 degF", "25 degC"]',
            "pavement.flexible.season_shares=[0.5, 0.5]",
            "pavement.flexible.wlf_c1=20",
            'pavement.layers=[{thickness = "5 in", modulus = "3 GPa", poisson = 0.35}, '
            '{modulus = "60 MPa", poisson = 0.45}]',
            "pavement.flexible.rutting_mu=[0.3, 0.05]",
            "pavement.flexible.rutting_alpha=[0.75, 0.85]",
        ],
    )
    f = s.pavement.flexible
    assert f.reference_temperature == pytest.approx(293.15, rel=1e-15)
    assert f.season_temperatures == pytest.approx((278.15, 298.15), rel=1e-15)
    (h, e1, nu1), (none, e2, nu2) = s.pavement.layers
    assert (h, e1, nu1, none, e2, nu2) == (pytest.approx(5 * INCH), 3e9, 0.35, None, 60e6, 0.45)


# ------------------------------------------------------------------ units required: studies


@pytest.mark.parametrize(
    "study, message",
    [
        ('[set]\n"pavement.type" = "flexible"\n[vary]\n'
         '"pavement.flexible.reference_temperature" = [20, "25 degC"]\n',
         "[vary] 'pavement.flexible.reference_temperature'[0] = 20: give a unit, e.g. "
         '"20 degC"'),
        ('[set]\n"pavement.type" = "flexible"\n[vary]\n'
         '"pavement.flexible.rutting_subgrade_depth" = { start = 20, stop = 40, num = 3 }\n',
         "'pavement.flexible.rutting_subgrade_depth'.start = 20: give a unit"),
        ('[set.pavement]\ntype = "flexible"\n[set.pavement.flexible]\n'
         'arrhenius_activation_energy = 200\n[vary]\n"pavement.flexible.wlf_c1" = [19, 20]\n',
         "[set] pavement.flexible.arrhenius_activation_energy = 200: give a unit"),
        ('[set.pavement]\ntype = "flexible"\nlayers = [["6 in", 500, 0.35], ["10 ksi", 0.45]]\n'
         '[vary]\n"pavement.flexible.wlf_c1" = [19, 20]\n',
         "[set] pavement.layers[0].modulus = 500: give a unit"),
    ],
)  # fmt: skip
def test_study_files_need_units_for_flexible_values(tmp_path, study, message):
    path = tmp_path / "study.toml"
    path.write_text(study, encoding="utf-8")
    with pytest.raises(ScenarioError) as err:
        Study.from_toml(path)
    assert message in str(err.value)


def test_a_study_file_with_units_varies_a_flexible_temperature(tmp_path):
    path = tmp_path / "study.toml"
    path.write_text(
        '[set]\n"pavement.type" = "flexible"\n[vary]\n'
        '"pavement.flexible.reference_temperature" = ["20 degC", "25 degC"]\n'
    )
    temps = [s.pavement.flexible.reference_temperature for s in Study.from_toml(path).scenarios]
    assert temps == pytest.approx([293.15, 298.15], rel=1e-15)


# ------------------------------------------------------------------ Python: SI floats


def test_the_python_api_keeps_si_floats_and_kelvin():
    s = flexible(
        **{
            "pavement.layers": [(0.15, 3.4e9, 0.35), (0.25, 2.8e8, 0.4), (None, 7e7, 0.45)],
            "pavement.flexible.reference_temperature": 293.15,
            "pavement.flexible.season_temperatures": [278.15, 308.15],
            "pavement.flexible.season_shares": [0.5, 0.5],
            "pavement.flexible.relaxation_times": [1e-3] * 7,
            "pavement.flexible.arrhenius_activation_energy": 2e5,
        }
    )
    assert s.pavement.layers[0] == (0.15, 3.4e9, 0.35)
    assert s.pavement.flexible.reference_temperature == 293.15
    assert s.pavement.flexible.season_temperatures == (278.15, 308.15)
    assert s.pavement.flexible.arrhenius_activation_energy == 2e5
    # a Python float in degC by mistake is kelvin there: below -60 degC, refused
    with pytest.raises(ScenarioError, match=r"reference_temperature = 20.0: out of range"):
        flexible(**{"pavement.flexible.reference_temperature": 20.0})


@pytest.mark.parametrize(
    "key, value, message",
    [
        ("pavement.flexible.reference_temperature", "20",
         "pavement.flexible.reference_temperature = '20': give a unit, e.g. \"20 degC\""),
        ("pavement.flexible.season_temperatures", ["5 degC", " 18 "],
         "season_temperatures[1] = ' 18 ': give a unit, e.g. \"18 degC\""),
        ("pavement.flexible.reference_temperature", "nan",
         "reference_temperature = 'nan': must be finite, with a unit"),
        ("pavement.layers", [("6 in", "500000", 0.35), ("10 ksi", 0.45)],
         "pavement.layers[0].modulus = '500000': give a unit"),
        ("pavement.flexible.rutting_subgrade_depth", "40", "rutting_subgrade_depth = '40': give"),
    ],
)  # fmt: skip
def test_the_python_api_refuses_text_without_a_unit(key, value, message):
    with pytest.raises(ScenarioError) as err:
        flexible(**{key: value})
    assert message in str(err.value)


def test_convert_temperature_refuses_text_without_a_unit_and_keeps_kelvin_floats():
    assert convert_temperature("season_temperature", 300.0) == 300.0
    assert convert_temperature("season_temperature", "300 K") == 300.0
    with pytest.raises(ScenarioError, match="x = '300': give a unit, e.g. \"300 degC\""):
        convert_temperature("season_temperature", "300", "x")


# ------------------------------------------------------------------ plausible ranges: rows


def test_every_flexible_row_has_a_plausible_range_with_a_source_inside_its_bounds():
    for name, row in FLEXIBLE_PARAMETERS.items():
        assert row.plausible is not None and row.plausible_source, name
        lo, hi = row.plausible
        assert lo < hi, name
        assert row.contains(lo) or lo == row.lo, name
        assert row.contains(hi), name
        assert row.implausible(row.default) is None, name  # defaults pass


def test_every_physical_flexible_field_has_a_row():
    physical = {
        f.name
        for f in dataclasses.fields(FlexibleSection)
        if f.metadata["kind"] not in ("bool", "choice", "str")  # a text: no table row
    }
    assert set(FIELD_ROWS) == physical
    assert set(TEMPERATURE_FIELDS) <= set(FIELD_ROWS)
    for field, name in FIELD_ROWS.items():
        assert name in FLEXIBLE_PARAMETERS, field
    # a table row's field uses that row itself
    for f in dataclasses.fields(FlexibleSection):
        row = f.metadata.get("parameter")
        if row is not None and row.name:
            assert row is FLEXIBLE_PARAMETERS[FIELD_ROWS[f.name]], f.name


def test_the_instantaneous_modulus_row_is_the_default_prony_series():
    f = FlexibleSection()
    assert FLEXIBLE_PARAMETERS["relaxation_instantaneous"].default == pytest.approx(
        instantaneous_modulus(f.relaxation_equilibrium, f.relaxation_coefficients), rel=1e-15
    )


def test_the_default_flexible_scenario_is_plausible():
    text = example_scenario_toml(pavement="flexible")
    assert implausible_values(Scenario.from_toml(text)) == []
    assert flexible_implausible(flexible().pavement) == []
    assert implausible_values(Scenario.preset("paper", "flexible")) == []
    assert plausibility_attrs(flexible()) == {}


# ------------------------------------------------------------------ plausible ranges: values


@pytest.mark.parametrize(
    "overrides, shown",
    [
        ({"pavement.layers": [("6 in", "500 Pa", 0.35), *BASE_SUBGRADE]},
         "pavement.layers[0].modulus = 7.25189e-05 ksi: outside the plausible range 20 ksi to "
         "5000 ksi"),
        ({"pavement.layers": [("6 mm", "500 ksi", 0.35), *BASE_SUBGRADE]},
         "pavement.layers[0].thickness = 0.23622 in: outside the plausible range 1 in"),
        ({"pavement.layers": [("6 in", "500 ksi", 0.35), ("10 in", "40 psi", 0.4),
                              ("10 ksi", 0.45)],
          "pavement.flexible.rutting_mu": [0.3, 0.2, 0.05],
          "pavement.flexible.rutting_alpha": [0.75, 0.85, 0.85]},
         "pavement.layers[1].modulus = 0.04 ksi: outside the plausible range 3 ksi"),
        ({"pavement.layers": [("6 in", "500 ksi", 0.35), ("10 in", "40 ksi", 0.4),
                              ("10 GPa", 0.45)]},
         "pavement.layers[2].modulus = 1450.38 ksi: outside the plausible range 1.5 ksi to "
         "1000 ksi"),
        ({"pavement.layers": [("6 in", "500 ksi", 0.035), *BASE_SUBGRADE]},
         "pavement.layers[0].poisson = 0.035: outside the plausible range 0.15 to 0.45"),
        ({"pavement.flexible.season_temperatures": ["68 degC", "20 degC"],
          "pavement.flexible.season_shares": [0.5, 0.5]},
         "pavement.flexible.season_temperatures[0] = 68 degC: outside the plausible range "
         "-35 degC to 50 degC"),
        ({"pavement.flexible.reference_temperature": "70 degC"},
         "pavement.flexible.reference_temperature = 70 degC: outside the plausible range "
         "-10 degC to 40 degC"),
        ({"pavement.flexible.arrhenius_activation_energy": "200 J/mol"},
         "pavement.flexible.arrhenius_activation_energy = 0.2 kJ/mol: outside"),
        ({"pavement.flexible.relaxation_coefficients": ["6 MPa"] * 7},
         "pavement.flexible.relaxation_coefficients: E(0) = relaxation_equilibrium + sum of "
         "the coefficients = 0.142 GPa: outside the plausible range 5 GPa to 50 GPa"),
        ({"pavement.flexible.relaxation_equilibrium": "0.1 MPa"},
         "pavement.flexible.relaxation_equilibrium = 0.0001 GPa: outside"),
        ({"pavement.flexible.relaxation_times": ["1e-4 s"] * 6 + ["1e12 s"]},
         "pavement.flexible.relaxation_times[6] = 1e+12 s: outside the plausible range"),
        ({"pavement.flexible.wlf_c2": "920 K", "pavement.flexible.shift": "wlf"},
         "pavement.flexible.wlf_c2 = 920 K: outside the plausible range 20 K to 300 K"),
        ({"pavement.flexible.rutting_mu": [0.3, 0.2, 5.0]},
         "pavement.flexible.rutting_mu[2] = 5: outside the plausible range 0.001 to 2"),
        ({"pavement.flexible.rutting_alpha": [0.75, 0.1, 0.85]},
         "pavement.flexible.rutting_alpha[1] = 0.1: outside"),
        ({"pavement.flexible.subgrade_k1": 1.365e-3},
         "pavement.flexible.subgrade_k1 = 0.001365: outside the plausible range 1e-11 to 1e-05"),
        ({"pavement.flexible.air_voids": 0.25}, "pavement.flexible.air_voids = 0.25: outside"),
        ({"pavement.flexible.rutting_subgrade_depth": "8 m"},
         "pavement.flexible.rutting_subgrade_depth = 314.961 in: outside"),
    ],
)  # fmt: skip
def test_absurd_flexible_values_are_refused_unless_allowed_and_then_recorded(overrides, shown):
    with pytest.raises(ScenarioError) as err:
        flexible(**overrides)
    text = str(err.value)
    assert shown in text and "analysis.allow_implausible = true" in text
    allowed = flexible(**overrides, **{"analysis.allow_implausible": True})
    (message,) = implausible_values(allowed)
    assert shown in message
    assert plausibility_attrs(allowed) == {"implausible_inputs": message}


def test_the_layers_are_checked_by_position():
    assert [tuple(r.name if r else None for r in layer_rows(i, 4)) for i in range(4)] == [
        ("asphalt_thickness", "asphalt_modulus", "asphalt_poisson"),
        ("base_thickness", "base_modulus", "base_poisson"),
        ("base_thickness", "base_modulus", "base_poisson"),
        (None, "subgrade_modulus", "subgrade_poisson"),
    ]
    mu, alpha = [0.3, 0.3, 0.2, 0.05], [0.75, 0.75, 0.85, 0.85]
    lists = {"pavement.flexible.rutting_mu": mu, "pavement.flexible.rutting_alpha": alpha}

    def four(top, second, third, subgrade):
        return flexible(**{"pavement.layers": [top, second, third, subgrade]}, **lists)

    # a second asphalt course and a cement-treated base between: plausible there
    s = four(("2 in", "450 ksi", 0.35), ("4 in", "450 ksi", 0.35), ("8 in", "1500 ksi", 0.2),
             ("8 ksi", 0.45))  # fmt: skip
    assert implausible_values(s) == []
    # 3 ksi is a plausible subbase but not an asphalt surface
    four(("4 in", "400 ksi", 0.35), ("6 in", "40 ksi", 0.4), ("12 in", "3 ksi", 0.4),
         ("8 ksi", 0.45))  # fmt: skip
    with pytest.raises(ScenarioError, match=r"pavement.layers\[0\].modulus = 3 ksi"):
        four(("4 in", "3 ksi", 0.35), ("6 in", "40 ksi", 0.4), ("12 in", "30 ksi", 0.4),
             ("8 ksi", 0.45))  # fmt: skip
    # 2 ksi is a plausible wet subgrade but not a base; 30 in a base but not an asphalt
    four(("4 in", "400 ksi", 0.35), ("6 in", "40 ksi", 0.4), ("12 in", "30 ksi", 0.4),
         ("2 ksi", 0.45))  # fmt: skip
    with pytest.raises(ScenarioError, match=r"pavement.layers\[1\].modulus = 2 ksi"):
        four(("4 in", "400 ksi", 0.35), ("6 in", "2 ksi", 0.4), ("12 in", "30 ksi", 0.4),
             ("8 ksi", 0.45))  # fmt: skip
    four(("4 in", "400 ksi", 0.35), ("30 in", "40 ksi", 0.4), ("12 in", "30 ksi", 0.4),
         ("8 ksi", 0.45))  # fmt: skip
    with pytest.raises(ScenarioError, match=r"pavement.layers\[0\].thickness = 30 in"):
        four(("30 in", "400 ksi", 0.35), ("6 in", "40 ksi", 0.4), ("12 in", "30 ksi", 0.4),
             ("8 ksi", 0.45))  # fmt: skip


def test_the_plausible_boundaries_pass_and_just_outside_does_not():
    row = FLEXIBLE_PARAMETERS["asphalt_modulus"]
    lo, hi = row.plausible
    for modulus in (lo, hi):
        assert flexible(**{"pavement.layers": [(0.15, modulus, 0.35), *BASE_SUBGRADE]})
    with pytest.raises(ScenarioError, match="20 ksi to 5000 ksi"):
        flexible(**{"pavement.layers": [(0.15, hi * (1 + 1e-9), 0.35), *BASE_SUBGRADE]})
    t_lo, t_hi = FLEXIBLE_PARAMETERS["season_temperature"].plausible
    key = "pavement.flexible.season_temperatures"
    shares = {"pavement.flexible.season_shares": [0.5, 0.5]}
    assert flexible(**{key: [t_lo, t_hi]}, **shares)
    with pytest.raises(ScenarioError, match=r"season_temperatures\[1\] = 50 degC: outside"):
        flexible(**{key: [t_lo, t_hi + 1e-9]}, **shares)
    assert celsius_text(t_lo) == "-35 degC"


def test_a_file_with_an_implausible_layer_is_refused_then_allowed_with_a_warning(capsys, tmp_path):
    path = tmp_path / "asphalt.toml"
    path.write_text(layers_toml(e1='"500 Pa"'), encoding="utf-8")
    assert cli.main(["run", str(path)]) == 2
    err = capsys.readouterr().err
    assert "pavement.layers[0].modulus = 7.25189e-05 ksi: outside the plausible range" in err
    assert "analysis.allow_implausible = true" in err
    path.write_text(
        layers_toml(e1='"500 Pa"') + "[analysis]\nallow_implausible = true\n", encoding="utf-8"
    )
    s = load_scenario(str(path))
    assert s.pavement.layers[0][1] == 500.0
    assert "pavement.layers[0].modulus = 7.25189e-05 ksi" in capsys.readouterr().err
    assert "pavement.layers[0].modulus" in plausibility_attrs(s)["implausible_inputs"]


def test_a_rigid_scenario_does_not_check_the_unused_flexible_defaults():
    assert implausible_values(Scenario()) == []
    assert flexible_implausible(Scenario().pavement) == []  # the defaults are plausible too
