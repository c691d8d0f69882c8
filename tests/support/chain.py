"""Reduced real-model scenarios and central-difference helpers shared by the whole-chain
tests (tests/coupling/test_coupling_run.py, tests/coupling/rigid/test_coupling_gradient.py and the
principal-stress chain)."""

import copy

import numpy as np

from coupling.rigid.gradient import evaluate_with_adjoint
from coupling.rigid.one_pass import PassOperator
from coupling.run import Pipeline
from coupling.shared.axle_forces import AxleForces
from coupling.shared.models import Case

#: the base case with fewer slabs and years (whole-chain identities and findings)
REDUCED = {"analysis.n_slabs_simulated": 10, "traffic.years": 5}

RTOL, ATOL = 1e-9, 1e-11
# No built-in curl: bottom-up damage, which the truck's dynamics drive, dominates. With the
# default -10 degF the curling-driven top-down damage dominates and the elasticity of
# damage to, e.g., beta falls to 1e-4: then central differences carry IDAS's noise
# (0.080 / 0.076 / 0.094 at steps 1e-3 / 1e-4 / 1e-5) while the adjoint gives 0.0798.
#: the chain tests' small scenario, on the full-contact foundation: its 5 gradient bins'
#: contact states would make every pass five (tests/coupling/rigid/test_tensionless_chain.py
#: and the tests that set pavement.foundation = "tensionless" test that foundation)
SMALL = {
    "pavement.foundation": "full_contact",
    "climate.built_in_curl": "0 degF",
    "analysis.n_slabs_simulated": 7,
    "analysis.transient_slabs": 2,
    "traffic.years": 3,
    "analysis.fault_levels": ["0.4 in", "0.6 in"],
}


def outputs_at(pipe, name, step, base_scenario):
    """The three outputs with parameter ``name`` moved by ``step`` (SI), all else equal."""
    sim = pipe.simulator
    nv = len(pipe.vehicle.model.parameter_names)
    if name == "fatigue_scatter":  # the probability of cracking's lognormal scatter
        moved = copy.copy(pipe)
        scatter = base_scenario.analysis.fatigue_scatter + step
        moved.case = Case(base_scenario.with_overrides({"analysis.fatigue_scatter": scatter}))
        return evaluate_with_adjoint(moved, pipe.forces())[0]
    if name == "built_in_curl":  # a temperature difference: the curling of every bin
        moved = copy.copy(pipe)
        slab = pipe.case.slab
        g0 = slab.built_in_gradient + step / pipe.case.pavement.thickness
        moved.thermal = slab.thermal_stress(pipe.thermal_unit, g0)
        if pipe.tensor is not None:  # the principal-stress criterion's curling tensor
            moved.thermal_tensor = slab.thermal_stress(pipe.thermal_unit_tensor, g0)
        forces = pipe.forces()
        return evaluate_with_adjoint(moved, forces)[0]
    if name == "fault_height":
        moved = base_scenario.with_overrides(
            {"pavement.fault_height": base_scenario.pavement.fault_height + step}
        )
        pipe = Pipeline.build(moved, lambda m: None, rtol=RTOL, atol=ATOL)
        P = [pipe.parameter_values(f) for f in pipe.levels]
    else:
        P = [pipe.parameter_values(f) for f in pipe.levels]
        i = sim.parameter_names.index(name)
        for p in P:
            p[i] += step
    geometry = pipe.vehicle.model.f_geometry
    offsets, _, static, _ = (np.asarray(a).ravel() for a in geometry(P[0][:nv]))
    if not np.array_equal(offsets, np.asarray(pipe.vehicle.axle_offsets, float)):
        infl, _, _ = pipe.case.slab.influences(pipe.vehicle)
        pipe = copy.copy(pipe)
        pipe.operator = PassOperator.build(
            infl.positions,
            infl.by_axle,
            offsets,
            float(sim.distance[1] - sim.distance[0]),
            groups=pipe.operator.groups,
        )
        if pipe.contact is not None:  # the tensionless foundation's operators too
            spacing = float(sim.distance[1] - sim.distance[0])
            pipe.contact = pipe.contact.with_offsets(offsets, spacing)
    forces = [AxleForces(sim.distance, np.asarray(sim.function(p)), offsets, static) for p in P]
    return evaluate_with_adjoint(pipe, forces)[0]


STEPS = {
    "drive.beta": 1e-4,
    "drive.stiffness": 1e-4,
    "speed": 1e-4,
    "fault_height": 1e-4,
    # axle positions: at 1e-6 the central differences carried about 1e-4 of IDAS noise
    # against a derivative made small by the calibrated friction (1e-5 agrees to 0.05 %)
    "trailer.position": 1e-5,
    "built_in_curl": 1e-4,
    "fatigue_scatter": 1e-4,
}


def step_of(name, relative, value):
    """A central-difference step: relative to the parameter, or (the built-in curl, 0 K
    in these scenarios) that many kelvin."""
    return relative * (abs(value) if value else 1.0)


def assert_gradient_matches_central_differences(pipe, scenario, g, name, relative):
    """Every output of the gradient ``g`` (positive) against central differences of
    the chain in parameter ``name`` (step ``relative`` of its value), within 1 %."""
    import pytest

    h = step_of(name, relative, g.parameters[name])
    up = outputs_at(pipe, name, h, scenario)
    down = outputs_at(pipe, name, -h, scenario)
    for out, value in g.values.items():
        assert value > 0, out
        fd = (up[out] - down[out]) / (2 * h)
        assert g.gradient[out][name] == pytest.approx(fd, rel=1e-2), (out, name)


def assert_threads_give_the_serial_run(pipe, monkeypatch, threads: int = 3):
    """``pipe``'s results with its lives on ``threads`` threads equal one thread's, to the
    bit (coupling.rigid.point_threads: the thread count from DYNAPAVE_THREADS)."""
    from coupling.rigid.point_threads import THREADS_ENV

    forces = pipe.forces()
    monkeypatch.setenv(THREADS_ENV, "1")
    serial = pipe.evaluate(forces)
    monkeypatch.setenv(THREADS_ENV, str(threads))
    threaded = pipe.evaluate(forces)
    for name in serial.data_vars:
        np.testing.assert_array_equal(threaded[name].values, serial[name].values, err_msg=name)
