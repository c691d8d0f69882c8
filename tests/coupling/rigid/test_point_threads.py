"""The wander points on threads: the serial results to the bit, in the points' order,
the stage's progress counted, the thread count from DYNAPAVE_THREADS checked."""

import threading
import time

import pytest
from support.chain import REDUCED, assert_threads_give_the_serial_run

from coupling.outputs import progress
from coupling.rigid.point_threads import THREADS_ENV, map_points, point_threads
from coupling.run import Pipeline
from coupling.scenario import Scenario
from dynapave.errors import ScenarioError


def test_results_come_back_in_the_points_order_from_several_threads(monkeypatch):
    monkeypatch.setenv(THREADS_ENV, "3")
    names = []

    def slow_first(k):
        time.sleep(0.05 * (5 - k))  # the first point finishes last
        names.append(threading.current_thread().name)
        return k * k

    assert map_points(slow_first, range(5)) == [0, 1, 4, 9, 16]
    assert len(set(names)) > 1 and all(n.startswith("dynapave-point") for n in names)


def test_one_thread_runs_in_the_caller(monkeypatch):
    monkeypatch.setenv(THREADS_ENV, "1")
    here = threading.current_thread().name
    assert map_points(lambda k: threading.current_thread().name, [0, 1]) == [here, here]


def test_thread_count_is_at_most_one_per_point(monkeypatch):
    monkeypatch.setenv(THREADS_ENV, "8")
    assert point_threads(3) == 3
    assert point_threads(1) == 1
    monkeypatch.delenv(THREADS_ENV)
    assert 1 <= point_threads(100) <= 100


@pytest.mark.parametrize("text", ["0", "-2", "two", "1.5"])
def test_bad_thread_count_names_the_variable(monkeypatch, text):
    monkeypatch.setenv(THREADS_ENV, text)
    with pytest.raises(ScenarioError, match=rf"{THREADS_ENV} = '{text}'.*>= 1"):
        point_threads(4)


def test_the_stage_progress_counts_the_threads_steps(monkeypatch):
    monkeypatch.setenv(THREADS_ENV, "2")
    lines = []
    with progress.stage(lines.append, "5/5 test", 4) as stage:
        map_points(lambda k: progress.advance(f"slab {k}"), range(4))
    assert stage.done == 4


@pytest.mark.slow
def test_wander_points_on_threads_equal_the_serial_run_to_the_bit(monkeypatch):
    # full contact: one operator per point (the tensionless foundation's (point, bin)
    # operators on threads: tests/coupling/rigid/test_tensionless_wander.py)
    over = {**REDUCED, "traffic.years": 2, "traffic.wander_std": "10 in"}
    over["pavement.foundation"] = "full_contact"
    over["traffic.wander_points"] = 3
    pipe = Pipeline.build(Scenario().with_overrides(over), lambda m: None)
    assert_threads_give_the_serial_run(pipe, monkeypatch)
