"""One chain per scenario behind one protocol: the pick, the solver settings resolved
once, the memory pre-check in every chain's build, one error type for a bad request,
and the fleet gradient with lateral wander against central differences."""

from __future__ import annotations

import numpy as np
import pytest
from support.chain import ATOL, RTOL, SMALL

from coupling.chains import build_chain, chain_for
from coupling.flexible.chain import FlexibleChain
from coupling.rigid.chain import RigidChain
from coupling.run import scenario_gradient
from coupling.scenario import Scenario
from coupling.shared import run_size
from coupling.shared.solver import SolverSettings
from coupling.traffic.chain import FleetChain
from dynapave.errors import ScenarioError

FLEET = [{"type": "single_leaf", "share": 0.5}, {"type": "walking_beam", "share": 0.5}]


def test_chain_for_picks_the_chain_of_each_pavement_and_traffic():
    base = Scenario()
    assert chain_for(base) is RigidChain
    assert chain_for(base.with_overrides({"pavement.type": "flexible"})) is FlexibleChain
    assert chain_for(base.with_overrides({"traffic.fleet": FLEET})) is FleetChain
    assert RigidChain.splits_truck_side and not FleetChain.splits_truck_side
    assert not FlexibleChain.splits_truck_side


@pytest.mark.parametrize(("env", "jit"), [("0", False), ("1", True), ("off", False)])
def test_the_solver_settings_follow_one_jit_rule(monkeypatch, env, jit):
    monkeypatch.setenv("DYNAPAVE_JIT", env)
    s = SolverSettings.resolve(1e-8, 1e-10)
    assert (s.rtol, s.atol, s.jit) == (1e-8, 1e-10, jit)
    assert SolverSettings.resolve(jit=not jit).jit is (not jit)  # given: kept
    with pytest.raises(AttributeError):
        s.jit = not jit  # frozen: resolved once


@pytest.mark.parametrize(
    "overrides",
    [{}, {"traffic.fleet": FLEET}, {"pavement.type": "flexible"}],
    ids=["rigid", "fleet", "flexible"],
)
def test_every_chain_checks_memory_before_building(monkeypatch, overrides):
    monkeypatch.setattr(run_size, "available_memory", lambda: 50e6)  # 50 MB: nothing fits
    scenario = Scenario().with_overrides(overrides)
    with pytest.raises(ScenarioError, match="more than the 50 MB of memory"):
        build_chain(scenario)


def test_a_fleet_estimate_counts_every_truck_it_keeps():
    s = Scenario()
    one = run_size.estimate(s)
    assert run_size.estimate(s, [("single_leaf", 1)]) == one
    two = run_size.estimate(s, [("single_leaf", 1), ("single_leaf", 1)])
    three = run_size.estimate(s, [("single_leaf", 2), ("single_leaf", 1)])
    per_truck = two.bytes - one.bytes
    assert per_truck > 0.2 * one.bytes  # the pass arrays, not the shared slab solution
    assert three.bytes - two.bytes == pytest.approx(per_truck, rel=1e-12)
    tandem = run_size.estimate(s, [("single_leaf", 1), ("walking_beam", 1)])
    assert tandem.bytes > two.bytes and tandem.axles == 5  # the larger truck's counts


@pytest.mark.parametrize(
    ("overrides", "wrt", "outputs", "what"),
    [
        ({}, ["drive.betta"], None, "did you mean 'drive.beta'"),
        ({}, ["drive.beta"], ["rut_depth"], "output 'rut_depth' unknown"),
        ({"pavement.type": "flexible"}, ["drive.betta"], None, "did you mean 'drive.beta'"),
        ({"pavement.type": "flexible"}, ["fault_height"], None, "with respect to 'fault_height'"),
        ({"pavement.type": "flexible"}, ["speed"], ["slab_damage"], "'slab_damage' unknown"),
        ({"traffic.fleet": FLEET}, ["drive.beta"], None, "for a fleet use"),
    ],
)
def test_a_bad_gradient_request_is_a_scenario_error_before_any_model(
    monkeypatch, overrides, wrt, outputs, what
):
    def no_build(*args, **kwargs):
        raise AssertionError("built a model for a request that was refused")

    for chain in (RigidChain, FlexibleChain, FleetChain):
        monkeypatch.setattr(chain, "build", no_build)
    scenario = Scenario().with_overrides(overrides)
    with pytest.raises(ScenarioError, match=what):
        scenario_gradient(scenario, wrt=wrt, outputs=outputs)


@pytest.mark.slow
def test_the_fleet_gradient_with_wander_matches_central_differences_of_the_fleet_run():
    """Two 2S1 entries (the second at 22 kip) over three wander points: the gradient's
    values are the forward fleet run's, its derivative the central difference of it."""
    from coupling.traffic.fleet import FleetPipeline
    from coupling.traffic.fleet_gradient import fleet_gradient

    spectrum = {"loads": ["22 kip"], "frequencies": [1.0]}
    entries = [FLEET[0], {**FLEET[0], "spectrum": spectrum}]
    wander = {"traffic.wander_std": "10 in", "traffic.wander_points": 3}
    s = Scenario().with_overrides({**SMALL, **wander, "traffic.fleet": entries})
    fp = FleetPipeline.build(s, rtol=RTOL, atol=ATOL)
    assert len(fp.variants[0].pipeline.lateral_points()) == 3
    outputs = ("slab_damage",)
    res = fleet_gradient(fp, ["drive.beta"], entry=1, outputs=outputs)
    ds = fp.evaluate(fp.forces())
    forward = float(ds["slab_damage"].sel(case="dynamic").isel(year=-1))
    assert res.values["slab_damage"] == pytest.approx(forward, rel=1e-12)
    beta = res.parameters["drive.beta"]
    h = 1e-4 * beta
    up = fleet_gradient(fp, [], entry=1, outputs=outputs, parameters={"drive.beta": beta + h})
    down = fleet_gradient(fp, [], entry=1, outputs=outputs, parameters={"drive.beta": beta - h})
    fd = (up.values["slab_damage"] - down.values["slab_damage"]) / (2 * h)
    exact = res.gradient["slab_damage"]["drive.beta"]
    assert exact == pytest.approx(fd, rel=0.01)
    # the wander matters here: the single wheel path's derivative is another number
    single = FleetPipeline.build(s.with_overrides({"traffic.wander_std": "0 in"}), rtol=RTOL,
                                 atol=ATOL)  # fmt: skip
    alone = fleet_gradient(single, ["drive.beta"], entry=1, outputs=outputs)
    assert not np.isclose(alone.gradient["slab_damage"]["drive.beta"], exact, rtol=0.02)


def test_each_pavement_type_is_the_protocol_its_chain_uses():
    from coupling.flexible.build import flexible_pavement
    from pavement.interface import MovingLoadPavement, PavementType
    from pavement.rigid import RigidPavement

    flexible = flexible_pavement(Scenario().with_overrides({"pavement.type": "flexible"}))
    assert isinstance(flexible, MovingLoadPavement)
    assert "damage_per_repetition" not in dir(PavementType)  # coupling never calls it
    assert {"influence", "state_response", "lateral_range", "nodes"} <= set(dir(PavementType))
    assert hasattr(RigidPavement, "influence") and not isinstance(object(), PavementType)


@pytest.mark.parametrize(
    "overrides",
    [{}, {"traffic.fleet": FLEET}, {"pavement.type": "flexible"},
     {"pavement.type": "flexible", "traffic.fleet": FLEET}],
    ids=["rigid", "fleet", "flexible", "flexible-fleet"],
)  # fmt: skip
def test_a_study_keeps_the_outputs_its_chain_names(overrides):
    """The study asks the base scenario's chain (chain_for) which outputs a point keeps,
    before any model is built; a dimension may not take one of their names."""
    from coupling.study import Study

    base = Scenario().with_overrides(overrides)
    chain = chain_for(base)
    study = Study(vary={"vehicle.speed": ["35 mph"]}, base=base)
    assert tuple(study.outputs) == chain.study_outputs
    flexible = overrides.get("pavement.type") == "flexible"
    assert ("rut_depth" in chain.study_outputs) is flexible
    assert ("slab_damage" in chain.study_outputs) is not flexible
    with pytest.raises(ScenarioError, match="is an output name"):
        Study(vary={"vehicle.speed": {"values": ["35 mph"], "dim": chain.study_outputs[0]}},
              base=base)  # fmt: skip
