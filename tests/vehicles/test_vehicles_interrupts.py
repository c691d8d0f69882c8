"""CasADi's Ctrl+C check suspended around compiled truck runs (vehicles._casadi.interrupts): the
pointer swapped and restored (nested, on errors), the same forces to the bit, and a Ctrl+C
during a run still stops it."""

from __future__ import annotations

import os
import shutil
import signal
import threading
import time

import numpy as np
import pytest
from support.quarter_car import quarter_car

import vehicles
from vehicles._casadi import interrupts, patching

needs_hook = pytest.mark.skipif(
    shutil.which("gcc") is None or interrupts.check_pointer() is None,
    reason="needs a C compiler and a libcasadi exporting its interrupt check",
)


def _rough_road(length=150.0):
    rng = np.random.default_rng(1)
    x = np.arange(0.0, length, 0.05)
    return x, np.cumsum(rng.standard_normal(x.size)) * 1e-4


@pytest.fixture(autouse=True)
def _patching_asked_for(monkeypatch):
    """The patches of libcasadi are opt-in: these tests ask for them (but the last)."""
    monkeypatch.setenv(patching.ENV, "1")


@pytest.fixture(autouse=True)
def _ctrl_c_raises():
    """Python's own Ctrl+C handler, as in a terminal: a process started in the background
    by a non-interactive shell inherits SIGINT ignored, and no KeyboardInterrupt would come."""
    before = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, before)


@pytest.fixture
def simulator(tmp_path, monkeypatch):
    """The quarter car compiled over a rough road (about 0.5 s a run at rtol 1e-8)."""
    monkeypatch.setenv("DYNAPAVE_CACHE", str(tmp_path))
    return vehicles.Simulator(
        quarter_car(), _rough_road(), speed=25.0, jit=True, rtol=1e-8, atol=1e-10
    )


@needs_hook
def test_the_check_is_swapped_inside_and_restored_after_nesting_and_errors(tmp_path, monkeypatch):
    monkeypatch.setenv("DYNAPAVE_CACHE", str(tmp_path))
    pointer = interrupts.check_pointer()
    before = pointer.value
    assert interrupts.available()
    with interrupts.unchecked():
        inside = pointer.value
        assert inside != before
        with interrupts.unchecked():
            assert pointer.value == inside
        assert pointer.value == inside  # the outer block still suspends it
    assert pointer.value == before
    with pytest.raises(ValueError, match="inside"), interrupts.unchecked():
        raise ValueError("inside")
    assert pointer.value == before


@needs_hook
def test_a_compiled_run_gives_the_same_forces_with_the_check_suspended(simulator):
    p = simulator.parameter_vector()
    plain = np.asarray(simulator.function(p))
    with interrupts.unchecked():
        suspended = np.asarray(simulator.function(p))
    assert np.array_equal(plain, suspended)
    forces = simulator.run().tire_force  # run() suspends the check itself (compiled)
    assert np.array_equal(forces, plain.reshape(forces.shape))


@needs_hook
def test_a_ctrl_c_during_a_compiled_run_stops_it_when_the_run_returns(simulator):
    pointer = interrupts.check_pointer()
    before, stderr = pointer.value, os.fstat(2)
    timer = threading.Timer(0.05, os.kill, (os.getpid(), signal.SIGINT))
    start = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        simulator.run()
        time.sleep(5)  # not reached: Python raises as soon as the run returns
    timer.join()
    assert time.perf_counter() - start < 4
    assert pointer.value == before
    assert os.fstat(2).st_ino == stderr.st_ino  # the run's capture of stderr was undone


def test_by_default_libcasadi_is_left_alone_and_a_ctrl_c_stops_the_run(simulator, monkeypatch):
    """Without the opt-in CasADi keeps its own check: the pointer never moves, and a
    Ctrl+C during a run ends it with KeyboardInterrupt (no solver error)."""
    monkeypatch.delenv(patching.ENV)
    assert not interrupts.available()
    pointer = interrupts.check_pointer()
    before = None if pointer is None else pointer.value
    with interrupts.unchecked():
        assert pointer is None or pointer.value == before
    timer = threading.Timer(0.05, os.kill, (os.getpid(), signal.SIGINT))
    start = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        simulator.run()
        time.sleep(5)  # not reached
    timer.join()
    assert time.perf_counter() - start < 4
    assert pointer is None or pointer.value == before
