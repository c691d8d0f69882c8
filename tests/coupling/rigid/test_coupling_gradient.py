"""Exact gradients through the whole chain against tight-tolerance central differences.

ARCHITECTURE.md (Vehicles): finite differences must run at tight integrator tolerance (rtol 1e-9);
at loose tolerance they are wrong by tens of percent. The per-pass maximum is
taken over a discrete grid, so the objective is piecewise smooth in the axle
positions at the millimetre scale: central steps for geometric parameters are
kept well below that (relative 1e-6).
"""

import pytest
from support.chain import (
    ATOL,
    RTOL,
    SMALL,
    STEPS,
    assert_gradient_matches_central_differences,
    outputs_at,
    step_of,
)

from coupling.run import Pipeline, scenario_gradient
from coupling.scenario import Scenario

pytestmark = pytest.mark.slow

# MEPDG's percent slabs cracked at the critical node saturates at this traffic (99.99 %:
# its derivative is about 0 and central differences are noise); it is checked below at
# a traffic that leaves it near 16 % (18 trucks a day with the concrete's strength gain
# with age; 5 a day gave 16 % with the constant 28-day strength)
BASE_OUTPUTS = ("peak_aggregate_load", "slab_damage", "slab_cracking")
# the derivative in built_in_curl needs the full-contact foundation (on a tensionless one
# the contact set moves with the curl; its gradients: test_tensionless_chain.py)
FULL = {"pavement.foundation": "full_contact"}


@pytest.fixture(scope="module")
def base():
    scenario = Scenario().with_overrides({**SMALL, **FULL})
    pipe = Pipeline.build(scenario, lambda m: None, rtol=RTOL, atol=ATOL)
    g = scenario_gradient(
        scenario, wrt=list(STEPS), outputs=BASE_OUTPUTS, pipeline=pipe, rtol=RTOL, atol=ATOL
    )
    return scenario, pipe, g


@pytest.mark.parametrize("name", ["drive.beta", "built_in_curl"])
def test_percent_slabs_cracked_gradient_where_it_does_not_saturate(name):
    scenario = Scenario().with_overrides({**SMALL, **FULL, "traffic.vehicles_per_day": 18})
    pipe = Pipeline.build(scenario, lambda m: None, rtol=RTOL, atol=ATOL)
    g = scenario_gradient(scenario, wrt=[name], outputs=("percent_slabs_cracked",), pipeline=pipe)
    assert 5 < g.values["percent_slabs_cracked"] < 50
    h = step_of(name, 1e-3, g.parameters[name])
    up = outputs_at(pipe, name, h, scenario)["percent_slabs_cracked"]
    down = outputs_at(pipe, name, -h, scenario)["percent_slabs_cracked"]
    fd = (up - down) / (2 * h)
    assert g.gradient["percent_slabs_cracked"][name] == pytest.approx(fd, rel=1e-2)


@pytest.mark.parametrize("name", list(STEPS))
def test_gradient_matches_central_differences(base, name):
    scenario, pipe, g = base
    assert_gradient_matches_central_differences(pipe, scenario, g, name, STEPS[name])


def test_gradient_values_are_those_of_the_scenario_run(base):
    """The gradient runs the same forward stages as Pipeline.evaluate (one copy)."""
    _, pipe, g = base
    final = pipe.evaluate(pipe.forces()).sel(case="dynamic").isel(year=-1)
    run = {
        "peak_aggregate_load": float(final["aggregate_force"].max()),
        "slab_damage": float(final["slab_damage"]),
        "slab_cracking": float(final["slab_cracking"]),
    }
    for out, value in run.items():
        assert g.values[out] == pytest.approx(value, rel=1e-12), out


def test_unknown_parameter_is_refused_with_a_suggestion(base):
    scenario, pipe, _ = base
    with pytest.raises(ValueError, match="did you mean 'drive.beta'"):
        scenario_gradient(scenario, wrt=["drive.betta"], pipeline=pipe)


def test_compiled_model_and_an_unused_fault_level_give_the_same_gradient(base):
    """JIT-compiled truck model (C) against the CasADi virtual machine; a fault level
    below every year's fault gets zero weight, so it needs no adjoint sweep."""
    from vehicles.simulation import jit_available

    if not jit_available():
        pytest.skip("no C compiler (gcc) for CasADi's JIT")
    scenario, _, g = base
    levels = ["0.2 in"] + list(SMALL["analysis.fault_levels"])
    wider = scenario.with_overrides({"analysis.fault_levels": levels})
    pipe = Pipeline.build(wider, lambda m: None, rtol=RTOL, atol=ATOL, jit=True)
    gj = scenario_gradient(wider, wrt=["drive.beta", "speed"], outputs=BASE_OUTPUTS, pipeline=pipe)
    assert gj.timings["adjoint sweeps"] == 2
    assert pipe.simulator.reverse(3) is pipe.simulator.reverse(3)  # compiled once
    for out, grads in gj.gradient.items():
        assert gj.values[out] == pytest.approx(g.values[out], rel=1e-6), out
        for name, value in grads.items():
            assert value == pytest.approx(g.gradient[out][name], rel=1e-4), (out, name)


def test_parameter_overrides_on_one_pipeline_equal_a_rebuilt_pipeline(base):
    scenario, pipe, g = base
    beta = 1.5 * g.parameters["drive.beta"]
    reused = scenario_gradient(
        scenario,
        wrt=["drive.beta"],
        outputs=BASE_OUTPUTS,
        pipeline=pipe,
        parameters={"drive.beta": beta},
    )
    moved = scenario.with_overrides({"vehicle.parameters": {"drive.beta": beta}})
    rebuilt = scenario_gradient(
        moved, wrt=["drive.beta"], outputs=BASE_OUTPUTS, rtol=RTOL, atol=ATOL, jit=False
    )
    assert reused.parameters["drive.beta"] == beta
    for out, value in rebuilt.values.items():
        assert reused.values[out] == pytest.approx(value, rel=1e-12), out
        assert reused.values[out] != pytest.approx(g.values[out], rel=1e-6), out
        d = reused.gradient[out]["drive.beta"]
        assert d == pytest.approx(rebuilt.gradient[out]["drive.beta"], rel=1e-12), out


@pytest.mark.parametrize(
    "over, what",
    [({"trailer.position": "9 m"}, "axle positions"), ({"drive.tire.pressure": "80 psi"}, "tire")],
)
def test_overrides_that_change_the_slab_loading_are_refused(base, over, what):
    scenario, pipe, _ = base
    with pytest.raises(ValueError, match=what):
        scenario_gradient(scenario, wrt=["drive.beta"], pipeline=pipe, parameters=over)


FOUR_LEAF_STEPS = {
    "drive.lsc": 1e-4,
    "trailer.spacing": 1e-4,  # 1e-6: IDAS noise of 17 % in the peak load; 1e-4: 0.1 %
    "tractor.mass": 1e-4,
    "drive.tire.pressure": 1e-4,
}


@pytest.fixture(scope="module")
def four_leaf():
    scenario = Scenario().with_overrides({**SMALL, "vehicle.type": "four_leaf"})
    pipe = Pipeline.build(scenario, lambda m: None, rtol=RTOL, atol=ATOL, jit=False)
    # cracking's own chain (from damage) is checked on the single leaf above
    outputs = ("peak_aggregate_load", "slab_damage")
    g = scenario_gradient(scenario, wrt=list(FOUR_LEAF_STEPS), outputs=outputs, pipeline=pipe)
    return scenario, pipe, g


@pytest.mark.parametrize("name", list(FOUR_LEAF_STEPS))
def test_four_leaf_gradient_in_load_sharing_spacing_mass_and_tire_pressure(four_leaf, name):
    """Load sharing and masses move the static axle loads, the tandem spacing the axles:
    the normalisation by static load and the axle offsets are in the chain. Tire
    pressure acts through the tire model (the slab's tire patch stays nominal on both
    sides, as documented in coupling.rigid.gradient)."""
    scenario, pipe, g = four_leaf
    h = FOUR_LEAF_STEPS[name] * abs(g.parameters[name])
    up = outputs_at(pipe, name, h, scenario)
    down = outputs_at(pipe, name, -h, scenario)
    for out in g.values:
        fd = (up[out] - down[out]) / (2 * h)
        assert g.gradient[out][name] == pytest.approx(fd, rel=1e-2), (out, name)
