"""Solver failures end in one line (what failed, which truck, where along the road, what
to try), exit code 3 and no traceback unless ``--debug``."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from coupling import cli
from dynapave.errors import SolverError

REPO = Path(__file__).resolve().parents[2]
#: a small run; full contact: the truck fails after the slab stage, whose tensionless
#: contact states (15 s in a fresh cache) these failures are not about
SMALL = [
    "--set", "analysis.n_slabs_simulated=4", "--set", "traffic.years=1",
    "--set", "pavement.foundation=full_contact",
]  # fmt: skip


def _spike_profile(tmp_path):
    """100 m spikes every half metre from the start: no static equilibrium exists."""
    x = np.arange(0.0, 200.0, 0.05)
    z = np.where(np.arange(x.size) % 10 == 0, 100.0, 0.0)
    path = tmp_path / "spikes.csv"
    rows = "".join(f"{a:.2f},{b:g}\n" for a, b in zip(x, z, strict=True))
    path.write_text("distance (m),elevation (m)\n" + rows, encoding="utf-8")
    return path


def _run(tmp_path, before=(), after=()):
    """``dynapave [before] run ... [after]`` on the spike profile, in a subprocess."""
    argv = [
        "run",
        "--set",
        f"pavement.profile_file={_spike_profile(tmp_path)}",
        *SMALL,
        "--set",
        "analysis.allow_implausible=true",
    ]  # past the spike check: the solver

    return subprocess.run(
        [
            sys.executable,
            "-m",
            "coupling.cli",
            *before,
            *argv,
            *after,
            "--out",
            str(tmp_path / "o"),
        ],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=300,
        env={"PYTHONPATH": str(REPO), "PATH": "/usr/bin:/bin", "HOME": str(tmp_path)},
    )


def test_a_profile_of_100_m_spikes_is_refused_before_any_work(tmp_path, capsys):
    from coupling import cli

    argv = ["run", "--set", f"pavement.profile_file={_spike_profile(tmp_path)}", *SMALL]
    assert cli.main([*argv, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "an elevation step of 1e+05 mm between 0 m and 0.05 m" in err
    assert "Traceback" not in err and not (tmp_path / "o").exists()


@pytest.mark.slow
def test_a_profile_of_100_m_spikes_allowed_exits_3_with_one_line(tmp_path):
    proc = _run(tmp_path)
    assert proc.returncode == 3, proc.stderr
    assert "(allowed)" in proc.stderr  # the spike check's warning
    lines = proc.stderr.splitlines()
    errors = [line for line in lines if line.startswith("dynapave: error:")]
    warnings = [line for line in lines if line.startswith("dynapave: warning:")]
    assert len(errors) == 1
    others = [line for line in lines if line not in errors + warnings]
    assert all(line.startswith("[") for line in others)  # progress
    msg = errors[0]
    assert "2S1 single leaf at 15.646 m/s (35.0 mph)" in msg  # which truck
    assert "the static equilibrium solve failed at the start of the road (steer axle at" in msg
    assert "Try: check the profile near its start" in msg  # what to try
    for noise in ("Traceback", "Function equilibrium", "error_on_fail", ".cpp:"):
        assert noise not in proc.stderr
    assert not (tmp_path / "o").exists() or not list((tmp_path / "o").glob("*.nc"))


@pytest.mark.slow
@pytest.mark.parametrize("where", ["before", "after"])
def test_debug_adds_the_traceback_and_the_solvers_output(tmp_path, where):
    proc = _run(tmp_path, **{where: ["--debug"]})  # dynapave --debug run, or run --debug
    assert proc.returncode == 3
    assert "Traceback" in proc.stderr and "SolverError" in proc.stderr
    assert "Function equilibrium" in proc.stderr  # what CasADi printed
    assert proc.stderr.rstrip().splitlines()[-1].startswith("dynapave: error: 2S1")


class _Sim:
    """What the message needs of a simulator."""

    distance = np.array([9.449, 9.549])

    class vehicle:
        name = "3S2 tandem"


def test_an_integrator_failure_names_the_distance_and_what_to_try():
    from vehicles.simulation import solver_error

    err = solver_error(
        RuntimeError("IDAS_CONV_FAIL at t = 123.456\nidas.cpp:99: failed"), _Sim, 20.0
    )
    msg = str(err)
    assert isinstance(err, SolverError) and "\n" not in msg
    assert msg.startswith("3S2 tandem at 20.000 m/s (44.7 mph): IDAS failed at distance 123.456 m")
    assert "Try: check the profile near there for steps or spikes" in msg
    assert msg.endswith("Solver said: failed")


def test_a_multi_line_message_is_printed_on_one_line(monkeypatch, capsys, tmp_path):
    import types

    def run_scenario(*a, **k):
        raise SolverError("IDAS failed at distance 12 m.\nTry: a finer output_spacing.")

    module = types.ModuleType("coupling.run")
    module.run_scenario = run_scenario
    monkeypatch.setitem(sys.modules, "coupling.run", module)
    assert cli.main(["run", "--out", str(tmp_path)]) == 3
    err = capsys.readouterr().err
    assert "dynapave: error: IDAS failed at distance 12 m. Try: a finer output_spacing.\n" in err
    assert "Traceback" not in err
    assert cli.main(["--debug", "run", "--out", str(tmp_path)]) == 3
    assert "Traceback" in capsys.readouterr().err
