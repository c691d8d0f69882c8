"""What every ``dynapave`` command shares: exit codes, messages, progress, scenario loading.

Exceptions become exit codes here and nowhere else (:func:`exit_status`,
:func:`run_command`); a command just raises. Heavy packages are imported only when
a command runs, so that ``dynapave --help`` stays fast.
"""

from __future__ import annotations

import sys
import time
import traceback
from pathlib import Path

from dynapave.errors import SolverError

EXIT_OK = 0  # done
EXIT_FAILURE = 1  # failed: some study points or notebooks failed, no scheduler, a bug
EXIT_BAD_INPUT = 2  # bad scenario, study file or options; nothing was computed
EXIT_SOLVER = 3  # an integrator, rootfinder or factorisation failed
EXIT_INTERRUPTED = 130  # Ctrl-C (128 + SIGINT, the shell's convention)

EXIT_STATUS_HELP = f"""\
exit status:
  {EXIT_OK:<4} done
  {EXIT_FAILURE:<4} failed (some study points or notebooks failed, no Dask scheduler, a bug)
  {EXIT_BAD_INPUT:<4} bad input: scenario, study file or options (nothing computed)
  {EXIT_SOLVER:<4} a solver failed (truck integrator or slab factorisation); the message
       says where and what to try (--debug adds the traceback and the solver's output)
  {EXIT_INTERRUPTED:<4} interrupted (Ctrl-C); files written before it are kept
"""


#: longest word of an error message printed whole (characters); a longer one, a value
#: echoed back, is cut and its length said
LONGEST_WORD = 120


def _cut_words(message: str) -> str:
    words = message.split(" ")
    return " ".join(
        w if len(w) <= LONGEST_WORD else f"{w[: LONGEST_WORD - 3]}... ({len(w):,} characters)"
        for w in words
    )


def error(message: str) -> None:
    """``dynapave: error: message`` on stderr, each over-long word (a long value echoed
    back) cut to :data:`LONGEST_WORD` characters."""
    print(f"dynapave: error: {_cut_words(message)}", file=sys.stderr)


class Progress:
    """Stage lines on stderr with the elapsed time: ``[  12.3 s] 2/5 truck forces``."""

    def __init__(self, stream=None):
        self.stream = stream if stream is not None else sys.stderr
        self.t0 = time.perf_counter()

    def __call__(self, message: str, *args, **kwargs) -> None:
        fraction = kwargs.get("fraction", args[0] if args else None)
        extra = f" ({100 * fraction:.0f} %)" if isinstance(fraction, (int, float)) else ""
        elapsed = time.perf_counter() - self.t0
        print(f"[{elapsed:7.1f} s] {message}{extra}", file=self.stream, flush=True)


def add_scenario_arguments(parser) -> None:
    """The optional scenario file and the repeatable ``--set KEY=VALUE`` overrides."""
    parser.add_argument("scenario", nargs="?", help="scenario TOML file (default: base case)")
    parser.add_argument(
        "--preset",
        choices=("practice", "paper"),
        help="start from a preset base case instead of a file: practice (the defaults) or "
        "paper (the paper's choices where it states them)",
    )
    parser.add_argument(
        "--set",
        action="append",
        metavar="KEY=VALUE",
        help='override a scenario key, e.g. --set pavement.fault_height="0.25 in" (repeatable)',
    )


def add_units_argument(parser) -> None:
    """``--units us|si``: the display units (default: the scenario's ``analysis.units``)."""
    parser.add_argument(
        "--units",
        choices=("us", "si"),
        help="display units of the summary, figures and CSV (default: the scenario's "
        "analysis.units, 'us'); results.nc stays SI",
    )


def with_units(scenario, units: str | None):
    """``scenario`` with ``analysis.units = units`` when given (display only)."""
    return scenario.with_overrides({"analysis.units": units}) if units else scenario


def load_scenario(
    path: str | None = None, overrides: list[str] | None = None, preset: str | None = None
):
    """The scenario of ``path`` (the base case, or ``preset``'s, when None) with
    ``KEY=VALUE`` overrides.

    Raises :class:`ValueError` (a :class:`~dynapave.errors.ScenarioError` for a bad
    key or value) naming what is wrong, before anything is computed."""
    from coupling.scenario import Scenario, parse_override
    from coupling.scenario.toml_io import read_toml
    from coupling.scenario.units_required import require_unit
    from dynapave.errors import ScenarioError

    if path and preset:
        raise ScenarioError("give a scenario file or --preset, not both")
    pairs = dict(parse_override(item) for item in overrides or [])
    if path:
        data, _ = read_toml(Path(path), "scenario")
        vehicle = data.get("vehicle")
        truck = vehicle.get("type") if isinstance(vehicle, dict) else None
        truck = truck if isinstance(truck, str) else Scenario().vehicle.type
    else:
        flexible = pairs.get("pavement.type") == "flexible"  # the preset's keys that apply
        base = Scenario.preset(preset or "practice", "flexible" if flexible else "rigid")
        truck = base.vehicle.type
    for key, value in pairs.items():  # --set is text: dimensional values need a unit
        require_unit(key, value, pairs.get("vehicle.type", truck), f"--set {key}")
    if path:  # the overrides go in before the file's scenario is validated
        scenario = Scenario.from_toml(Path(path), pairs)
    else:
        scenario = base.with_overrides(pairs) if pairs else base
    from coupling.scenario.plausibility import implausible_values, input_warnings

    for message in implausible_values(scenario):  # allowed (analysis.allow_implausible)
        print(f"dynapave: warning: {message} (allowed; recorded in the results)", file=sys.stderr)
    for message in input_warnings(scenario):  # accepted, said, recorded in the results
        print(f"dynapave: warning: {message} (recorded in the results)", file=sys.stderr)
    for note in scenario.notes:  # defaults the scenario took without being told
        print(f"dynapave: note: {note}", file=sys.stderr)
    return scenario


def scenario_from_args(args):
    """:func:`load_scenario` of the arguments added by :func:`add_scenario_arguments`."""
    return load_scenario(args.scenario, args.set, getattr(args, "preset", None))


def exit_status(err: BaseException) -> int:
    """The exit code of an exception that ended a command.

    Bad input (:class:`~dynapave.errors.ScenarioError` and any ``ValueError`` from
    input validation) -> 2, :class:`~dynapave.errors.SolverError` -> 3,
    ``KeyboardInterrupt`` -> 130, anything else -> 1."""
    if isinstance(err, KeyboardInterrupt):
        return EXIT_INTERRUPTED
    if isinstance(err, SolverError):
        return EXIT_SOLVER
    if isinstance(err, ValueError):  # ScenarioError is a ValueError
        return EXIT_BAD_INPUT
    return EXIT_FAILURE


# Failures whose message says all (a traceback would only hide it); any other
# exception is a bug and keeps its traceback.
_EXPECTED = (ValueError, RuntimeError, OSError, ImportError)


def run_command(args) -> int:
    """Run ``args.func(args)`` and turn an exception into its message and exit code.

    An expected failure (bad input, a solver failure, a file that cannot be written)
    prints one line and no traceback unless ``args.debug`` (``dynapave --debug``).

    ``args.on_interrupt(args)``, when the command set one, gives the message for
    Ctrl-C (what was kept and how to resume)."""
    try:
        return args.func(args)
    except KeyboardInterrupt as err:
        on_interrupt = getattr(args, "on_interrupt", None)
        error(on_interrupt(args) if on_interrupt else "interrupted")
        return exit_status(err)
    except _EXPECTED as err:
        if getattr(args, "debug", False):  # the traceback and what the solver printed
            traceback.print_exc()
            details = getattr(err, "details", "")
            if details:
                print(details.rstrip(), file=sys.stderr)
        error(" ".join(str(err).split()) or type(err).__name__)
        return exit_status(err)
    except Exception as err:
        traceback.print_exc()
        error(f"unexpected {type(err).__name__} (a bug: the traceback above says where)")
        return exit_status(err)
