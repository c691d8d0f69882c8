"""Local workers forked from a preloaded server (coupling.study.worker_start): they have
the pipeline's modules before their first point, and this process's cache setting and
working directory of now, also when the server was started by an earlier cluster (the
working directory comes with each new process, the environment does not)."""

from __future__ import annotations

import json

import pytest
from support.study_runners import where_runner

from coupling.study import Study, run_study
from coupling.study.worker_start import PRELOAD, forkserver_available, worker_environment
from dynapave.errors import ScenarioError


def test_workers_have_the_settings_of_now_and_the_preloaded_modules(tmp_path, monkeypatch):
    study = Study(
        vary={"vehicle.speed": ["35 mph"]},
        fixed={"analysis.fault_feedback": False},
        outputs=["peak_normalised_aggregate_load"],
        name="where",
    )
    for run in (1, 2):  # the second cluster's workers come from the first one's server
        work, cache = tmp_path / f"work{run}", tmp_path / f"cache{run}"
        work.mkdir()
        monkeypatch.chdir(work)
        monkeypatch.setenv("DYNAPAVE_CACHE", str(cache))
        ds = run_study(study, tmp_path / f"out{run}", n_workers=1, runner=where_runner)
        assert ds.attrs["points_failed"] == 0
        (seen,) = work.glob("seen-*.json")  # written in this run's working directory
        info = json.loads(seen.read_text())
        assert info["cache"] == str(cache)
        assert info["preloaded"] is forkserver_available()


def test_an_unset_variable_goes_to_the_workers_as_empty(monkeypatch):
    monkeypatch.delenv("DYNAPAVE_CACHE", raising=False)
    monkeypatch.setenv("DYNAPAVE_JIT", "0")
    assert worker_environment() == {"DYNAPAVE_CACHE": "", "DYNAPAVE_JIT": "0"}
    assert "pavement.rigid" in PRELOAD and "coupling.study.execution" in PRELOAD


def test_spawned_workers_on_request_and_a_bad_value_is_named(monkeypatch):
    monkeypatch.setenv("DYNAPAVE_WORKER_START", "spawn")
    assert not forkserver_available()
    monkeypatch.setenv("DYNAPAVE_WORKER_START", "fork")
    with pytest.raises(ScenarioError, match="DYNAPAVE_WORKER_START = 'fork': valid are"):
        forkserver_available()
