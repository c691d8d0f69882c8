"""The rigid chain on a tensionless foundation (coupling.rigid.contact_passes): its exact
case (everything in contact: the full-contact chain), its gradients against central
differences, and the combinations it refuses."""

import numpy as np
import pytest
from support.chain import ATOL, RTOL, SMALL, assert_gradient_matches_central_differences

from coupling.run import Pipeline, scenario_gradient
from coupling.scenario import Scenario
from dynapave.errors import ScenarioError

pytestmark = pytest.mark.slow

FLAT = {"climate.gradients": ["0 degF/in"], "climate.shares": [1.0]}
#: the small chain scenario on the tensionless foundation (the practice default)
TL = {**SMALL, "pavement.foundation": "tensionless"}

# parameters that move the forces (speed, the suspension) and the axles (the trailer's
# position: the constant rows' offsets); the others' chain is the full-contact one's
STEPS = {"drive.stiffness": 1e-4, "speed": 1e-4, "trailer.position": 1e-5}


def _damage(pipe):
    ds = pipe.evaluate(pipe.forces())
    return ds.damage.sel(case="dynamic").isel(year=-1).values, ds


def test_in_full_contact_the_tensionless_chain_is_the_full_contact_chain():
    """No curl: the 2S1's axles press the slabs down everywhere (their weight keeps the
    far ends on the foundation), so lift-off changes nothing but the uniform settlement."""
    runs = {}
    for foundation in ("tensionless", "full_contact"):
        scenario = Scenario().with_overrides({**TL, **FLAT, "pavement.foundation": foundation})
        pipe = Pipeline.build(scenario, lambda m: None)
        runs[foundation] = (pipe, *_damage(pipe))
    pipe, tensionless, _ = runs["tensionless"]
    assert pipe.contact is not None and runs["full_contact"][0].contact is None
    assert np.all(pipe.contact.passing_contact == pytest.approx(1.0))
    full = runs["full_contact"][1]
    assert full.max() > 0
    assert tensionless == pytest.approx(full, rel=1e-6, abs=1e-9 * full.max())


@pytest.fixture(scope="module")
def night():
    """The practice bins (MEPDG's built-in curl kept off as in the other gradient tests:
    the night bins still lift the slab's ends off)."""
    assert Scenario().pavement.foundation == "tensionless"  # the practice default
    scenario = Scenario().with_overrides(TL)
    pipe = Pipeline.build(scenario, lambda m: None, rtol=RTOL, atol=ATOL)
    g = scenario_gradient(
        scenario,
        wrt=list(STEPS),
        outputs=("slab_damage", "slab_cracking"),
        pipeline=pipe,
        rtol=RTOL,
        atol=ATOL,
    )
    return scenario, pipe, g


def test_the_night_bins_lift_the_slab_off(night):
    _, pipe, _ = night
    frac = pipe.contact.contact_fraction
    gradients = pipe.case.slab.climate().gradients
    assert frac[np.argmin(gradients)] < 0.9
    assert np.all((0 < frac) & (frac <= 1))


@pytest.mark.parametrize("name", list(STEPS))
def test_gradient_through_the_contact_states_matches_central_differences(night, name):
    scenario, pipe, g = night
    assert_gradient_matches_central_differences(pipe, scenario, g, name, STEPS[name])


def test_gradient_values_are_those_of_the_run(night):
    _, pipe, g = night
    final = pipe.evaluate(pipe.forces()).sel(case="dynamic").isel(year=-1)
    assert g.values["slab_damage"] == pytest.approx(float(final["slab_damage"]), rel=1e-12)


def test_built_in_curl_gradient_is_refused_on_a_tensionless_foundation(night):
    scenario, pipe, _ = night
    with pytest.raises(ScenarioError, match="built_in_curl.*tensionless"):
        scenario_gradient(scenario, wrt=["built_in_curl"], pipeline=pipe)


@pytest.mark.parametrize(
    "overrides, match",
    [
        ({"analysis.stress_criterion": "principal"}, "stress_criterion"),
        ({"analysis.thermal_form": "beam"}, "thermal_form"),
    ],
)
def test_unsupported_combinations_are_refused_by_name(overrides, match):
    scenario = Scenario().with_overrides({**TL, **FLAT, **overrides})
    with pytest.raises(ScenarioError, match=match):
        Pipeline.build(scenario, lambda m: None)
