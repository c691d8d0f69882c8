"""Lateral wander on a tensionless foundation (coupling.rigid.contact_passes): each wander
point's gradient bins' contact states, their damage summed, their adjoints."""

import numpy as np
import pytest
from support.chain import (
    ATOL,
    RTOL,
    SMALL,
    assert_gradient_matches_central_differences,
    assert_threads_give_the_serial_run,
)

from coupling.run import Pipeline, scenario_gradient
from coupling.scenario import Scenario

pytestmark = pytest.mark.slow

#: the small chain scenario on the tensionless foundation (the practice default)
TL = {**SMALL, "pavement.foundation": "tensionless"}


@pytest.fixture(scope="module")
def wandering():
    wander = {"traffic.wander_std": "10 in", "traffic.wander_points": 3}
    scenario = Scenario().with_overrides({**TL, **wander})
    return scenario, Pipeline.build(scenario, lambda m: None, rtol=RTOL, atol=ATOL)


def test_wander_points_on_a_tensionless_foundation_sum_to_the_damage(wandering):
    """Three wander points, each with its own contact states per bin: the damage by
    point adds up to the run's, and the point on the wheel path is the single path's."""
    scenario, pipe = wandering
    assert len(pipe.contact.operators) == 3 and len(pipe.life_points()) == 3 * 5
    ds = pipe.evaluate(pipe.forces())
    total = ds.slab_damage.sel(case="dynamic").isel(year=-1)
    parts = ds.slab_damage_by_wander.sel(case="dynamic").isel(year=-1)
    assert float(parts.sum()) == pytest.approx(float(total), rel=1e-12)
    single = Pipeline.build(Scenario().with_overrides(TL), lambda m: None)
    middle = single.contact.operators[0]
    path = list(pipe.wander.wander.offsets).index(scenario.pavement.wheel_path_offset)
    for b, op in enumerate(pipe.contact.operators[path]):
        assert np.array_equal(op.influence, middle[b].influence)


def test_gradient_with_wander_on_a_tensionless_foundation(wandering):
    """The (wander point, bin) passes' adjoints summed, against central differences."""
    scenario, pipe = wandering
    g = scenario_gradient(
        scenario, wrt=["drive.stiffness"], outputs=("slab_damage",), pipeline=pipe,
        rtol=RTOL, atol=ATOL,
    )  # fmt: skip
    assert_gradient_matches_central_differences(pipe, scenario, g, "drive.stiffness", 1e-4)


def test_points_and_bins_on_threads_equal_the_serial_run_to_the_bit(wandering, monkeypatch):
    """The (wander point, bin) lives on three threads give the one thread's numbers."""
    assert_threads_give_the_serial_run(wandering[1], monkeypatch)
