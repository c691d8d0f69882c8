"""One run, one set of files: the output folder checked before any work, staged sets
moved into place with a manifest written last, strays of a killed run removed, the
user's umask (coupling.outputs.files)."""

import json
import os
import signal
import stat
import subprocess
import sys
import types
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from coupling import cli
from coupling.outputs.files import (
    MANIFEST,
    PREVIOUS,
    STAGING_PREFIX,
    ResultSet,
    check_output_folder,
    read_manifest,
    remove_strays,
    user_mode,
)
from coupling.outputs.results import save_netcdf
from dynapave.errors import ScenarioError

REPO = Path(__file__).resolve().parents[3]
TESTS = Path(__file__).resolve().parents[2]


# --------------------------------------------------------------------------- checked first


def test_a_missing_folder_passes_and_is_not_created(tmp_path):
    target = tmp_path / "a" / "b"
    assert check_output_folder(target) == target
    assert not (tmp_path / "a").exists()
    assert not list(tmp_path.iterdir())  # the write probe leaves nothing


def test_a_file_or_a_path_under_a_file_is_refused(tmp_path):
    f = tmp_path / "results.txt"
    f.write_text("x")
    with pytest.raises(ScenarioError, match=r"--out .*results.txt: is a file, not a folder"):
        check_output_folder(f)
    with pytest.raises(ScenarioError, match=r"results.txt is a file, so no folder can be made"):
        check_output_folder(f / "sub" / "dir")


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes everywhere")
def test_an_unwritable_folder_is_refused(tmp_path):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        with pytest.raises(ScenarioError, match="cannot write in .*locked"):
            check_output_folder(locked / "out")
    finally:
        locked.chmod(0o700)


def test_an_unwritable_folder_is_refused_also_as_root(tmp_path, monkeypatch):
    """The check writes a probe file (os.access says yes to root): a failing write is
    what it reports, with the reason."""
    import tempfile

    def refuse(*a, **k):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(tempfile, "mkstemp", refuse)
    with pytest.raises(ScenarioError, match=r"cannot write in .* \(Permission denied\)"):
        check_output_folder(tmp_path / "out")


@pytest.fixture
def no_run(monkeypatch):
    calls = []
    module = types.ModuleType("coupling.run")
    module.run_scenario = lambda *a, **k: calls.append(a)
    monkeypatch.setitem(sys.modules, "coupling.run", module)
    return calls


def test_run_with_out_naming_a_file_exits_2_before_any_work(tmp_path, capsys, no_run):
    f = tmp_path / "file"
    f.write_text("keep me")
    assert cli.main(["run", "--out", str(f)]) == 2
    err = capsys.readouterr().err
    assert f"dynapave: error: --out {f}: is a file" in err and "Traceback" not in err
    assert cli.main(["run", "--out", str(f / "below")]) == 2
    assert "is a file, so no folder can be made under it" in capsys.readouterr().err
    assert no_run == [] and f.read_text() == "keep me"


def test_sweep_with_out_naming_a_file_exits_2(tmp_path, capsys, monkeypatch):
    monkeypatch.syspath_prepend(str(TESTS))
    study = tmp_path / "s.toml"
    study.write_text('[study]\nname = "x"\n[vary]\n"vehicle.speed" = ["35 mph"]\n')
    f = tmp_path / "file"
    f.write_text("")
    argv = ["sweep", str(study), "--out", str(f), "--serial", "--runner"]
    assert cli.main([*argv, "support.study_runners:closed_form_runner"]) == 2
    assert f"--out {f}: is a file" in capsys.readouterr().err


def test_report_with_out_naming_a_file_exits_2(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("")
    assert cli.main(["report", "--out", str(f)]) == 2
    assert f"--out {f}: is a file" in capsys.readouterr().err


def test_run_scenario_checks_the_folder_before_building_anything(tmp_path, monkeypatch):
    from coupling import run

    def never(*a, **k):
        raise AssertionError("the pipeline was built")

    monkeypatch.setattr(run.Pipeline, "build", never)
    f = tmp_path / "f"
    f.write_text("")
    with pytest.raises(ScenarioError, match="out_dir .*: is a file"):
        run.run_scenario(out_dir=f)


# --------------------------------------------------------------------------- one set


def _dataset(value):
    return xr.Dataset({"damage": ("node", np.full(3, float(value)))})


def _write_set(folder, value):
    with ResultSet(folder, scenario_key=f"k{value}") as staged:
        save_netcdf(_dataset(value), staged.folder / "results.nc")
        (staged.folder / "plot.png").write_bytes(b"png %d" % value)
    return staged


def test_a_set_is_moved_into_place_with_its_manifest(tmp_path):
    staged = _write_set(tmp_path, 1)
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == [MANIFEST, "plot.png", "results.nc"]
    # the netCDF first, the manifest last
    assert staged.files == [tmp_path / "results.nc", tmp_path / "plot.png", tmp_path / MANIFEST]
    m = read_manifest(tmp_path)
    assert m["scenario_key"] == "k1"
    assert m["files"]["plot.png"]["bytes"] == 5
    import hashlib

    digest = hashlib.sha256((tmp_path / "results.nc").read_bytes()).hexdigest()
    assert m["files"]["results.nc"]["sha256"] == digest


def test_a_failure_while_staging_keeps_the_previous_set(tmp_path):
    _write_set(tmp_path, 1)
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    with pytest.raises(RuntimeError, match="plotting failed"):
        with ResultSet(tmp_path) as staged:
            save_netcdf(_dataset(2), staged.folder / "results.nc")
            raise RuntimeError("plotting failed")
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before


def test_files_the_new_set_lacks_are_removed(tmp_path):
    _write_set(tmp_path, 1)
    with ResultSet(tmp_path) as staged:
        (staged.folder / "results.nc").write_bytes(b"new")
    assert sorted(p.name for p in tmp_path.iterdir()) == [MANIFEST, "results.nc"]
    (tmp_path / "notes.txt").write_text("the user's own file")
    _write_set(tmp_path, 3)
    assert (tmp_path / "notes.txt").read_text() == "the user's own file"


@pytest.mark.parametrize("mask, mode", [(0o022, 0o644), (0o027, 0o640), (0o002, 0o664)])
def test_files_get_the_users_umask(tmp_path, mask, mode):
    old = os.umask(mask)
    try:
        assert user_mode() == mode
        _write_set(tmp_path, 1)
        # a single-file atomic write outside a set (study.nc) too
        save_netcdf(_dataset(1), tmp_path / "study.nc")
    finally:
        os.umask(old)
    for p in tmp_path.iterdir():
        assert stat.S_IMODE(p.stat().st_mode) == mode, p.name


def test_a_study_point_gets_the_users_umask(tmp_path):
    from coupling.study.store import PointStore

    old = os.umask(0o022)
    try:
        store = PointStore(tmp_path, ["damage"])
        store.save("abc", _dataset(1))
        store.save_error("bad", "", "boom", "")
    finally:
        os.umask(old)
    for name in ("abc.nc", "bad.error.json"):
        assert stat.S_IMODE((tmp_path / "points" / name).stat().st_mode) == 0o644


# --------------------------------------------------------------------------- strays


def _dead_pid():
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return proc.pid


def test_strays_of_older_runs_are_removed(tmp_path):
    legacy = ["results.nc.k2j3_x9.tmp", "aggregate_force.png.abc123.png", "study.nc.q1w2e3.tmp"]
    for name in legacy:
        (tmp_path / name).write_bytes(b"")
    keep = ["results.nc", "aggregate_force.png", "my.tmp", "notes.png"]
    for name in keep:
        (tmp_path / name).write_bytes(b"x")
    removed = remove_strays(tmp_path)
    assert sorted(p.name for p in removed) == sorted(legacy)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(keep)


def test_a_dead_runs_staging_is_removed_or_finished_a_live_ones_kept(tmp_path):
    _write_set(tmp_path, 1)
    dead = _dead_pid()
    half = tmp_path / f"{STAGING_PREFIX}{dead}-half"  # killed while writing: no manifest
    half.mkdir()
    (half / "results.nc").write_bytes(b"half")
    live = tmp_path / f"{STAGING_PREFIX}{os.getppid()}-busy"  # another run still writing
    live.mkdir()
    complete = tmp_path / f"{STAGING_PREFIX}{dead}-done"  # killed while moving into place
    complete.mkdir()
    (complete / "results.nc").write_bytes(b"new set")
    manifest = {"files": {"results.nc": {"bytes": 7, "sha256": "-"}}, "scenario_key": "k9"}
    (complete / MANIFEST).write_text(json.dumps(manifest))
    (complete / PREVIOUS).write_text((tmp_path / MANIFEST).read_text())
    (tmp_path / MANIFEST).unlink()  # the move had begun
    removed = remove_strays(tmp_path)
    assert sorted(removed) == sorted([half, complete])
    assert live.is_dir() and not half.exists() and not complete.exists()
    assert (tmp_path / "results.nc").read_bytes() == b"new set"
    assert read_manifest(tmp_path)["scenario_key"] == "k9"
    assert not (tmp_path / "plot.png").exists()  # of the previous set, not the new one


def test_a_sweep_removes_a_killed_points_temporary_file(tmp_path):
    from coupling.study.store import PointStore

    points = tmp_path / "points"
    points.mkdir()
    (points / "abc.nc.x1y2z3.tmp").write_bytes(b"")
    (points / "abc.nc").write_bytes(b"kept")
    PointStore(tmp_path, ["damage"])
    assert sorted(p.name for p in points.iterdir()) == ["abc.nc"]


KILLED = """
import sys, time
import numpy as np, xarray as xr
from coupling.outputs.files import ResultSet
from coupling.outputs.results import save_netcdf
out = sys.argv[1]
with ResultSet(out, scenario_key="second") as staged:
    save_netcdf(xr.Dataset({"damage": ("node", np.full(3, 2.0))}), staged.folder / "results.nc")
    (staged.folder / "plot.png").write_bytes(b"half a plo")
    print("staged", flush=True)
    time.sleep(60)
"""


def test_a_run_killed_while_writing_leaves_the_previous_complete_set(tmp_path):
    """SIGKILL during plotting: the folder keeps the first run's files and manifest; the
    next run removes the killed run's staging folder."""
    _write_set(tmp_path, 1)
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    proc = subprocess.Popen(
        [sys.executable, "-c", KILLED, str(tmp_path)], stdout=subprocess.PIPE, text=True, env=env
    )
    try:
        assert proc.stdout.readline().strip() == "staged"
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    staging = [p for p in tmp_path.iterdir() if p.name.startswith(STAGING_PREFIX)]
    assert len(staging) == 1  # what the kill left
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir() if p.is_file()} == before
    _write_set(tmp_path, 3)
    assert sorted(p.name for p in tmp_path.iterdir()) == [MANIFEST, "plot.png", "results.nc"]
    assert read_manifest(tmp_path)["scenario_key"] == "k3"


RUN_KILLED_WHILE_PLOTTING = """
import sys, time
from coupling.outputs import figures
from coupling.run import run_scenario
from coupling.scenario import Scenario
out = sys.argv[1]
s = Scenario().with_overrides(
    {"analysis.n_slabs_simulated": 4, "traffic.years": 1, "analysis.fault_feedback": False}
)
run_scenario(s, out_dir=out)  # a complete first set
plot = figures.plot_cracking_growth

def slow_plot(ds, ax=None, units="us"):
    print("plotting", flush=True)
    time.sleep(60)

figures.plot_cracking_growth = slow_plot
run_scenario(s.with_overrides({"traffic.years": 2}), out_dir=out)
"""


@pytest.mark.slow
def test_a_real_run_killed_while_plotting_leaves_the_first_runs_set(tmp_path):
    """The issue's case: killed during plotting, results.nc of the new run stood beside
    the previous run's PNGs. Now the folder holds the first run's files, as its
    manifest lists them, and the next run removes the killed run's staging folder."""
    import hashlib

    env = {**os.environ, "PYTHONPATH": str(REPO), "DYNAPAVE_CACHE": str(tmp_path / "cache")}
    out = tmp_path / "out"
    proc = subprocess.Popen(
        [sys.executable, "-c", RUN_KILLED_WHILE_PLOTTING, str(out)],
        stdout=subprocess.PIPE,
        text=True,
        env=env,
    )
    try:
        assert proc.stdout.readline().strip() == "plotting"
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    files = read_manifest(out)["files"]
    assert sorted(files) == [
        "aggregate_force.png",
        "cracking_by_region.png",
        "cracking_growth.png",
        "damage_by_region.png",
        "damage_by_year.png",
        "results.nc",
        "slab_contact.png",  # the tensionless foundation's curled slab
    ]
    for name, row in files.items():
        assert hashlib.sha256((out / name).read_bytes()).hexdigest() == row["sha256"]
    assert xr.load_dataset(out / "results.nc").sizes["year"] == 1  # the first run's
    (staging,) = [p for p in out.iterdir() if p.name.startswith(STAGING_PREFIX)]
    assert (staging / "results.nc").is_file()  # the killed run's, never in place
    assert remove_strays(out) == [staging] and not staging.exists()
