"""Scenarios as a user writes them: the annotated example file and ``--set key=value``.

:func:`example_scenario_toml` is the file ``dynapave example-scenario`` prints (every
key, its unit, valid range and default); :func:`parse_override` reads one ``--set``.
"""

from __future__ import annotations

import tomllib
from typing import Any

from coupling.scenario.checks import cut
from coupling.scenario.model import MAX_SET_KEY, MAX_SET_VALUE, Scenario
from dynapave.errors import ScenarioError


def parse_override(text_: str) -> tuple[str, Any]:
    """``"key=value"`` (as given to ``--set``) -> ``(key, value)``.

    The value is read as a TOML value when it is one (``20``, ``true``,
    ``[0.5, 0.5]``, ``"0.25 in"``), otherwise taken as a plain string (``0.25 in``).
    """
    if "=" not in text_:
        raise ScenarioError(
            f"--set {cut(text_)}: expected key=value, e.g. pavement.fault_height=0.25in"
        )
    key, raw = text_.split("=", 1)
    key, raw = key.strip(), raw.strip()
    if not key:
        raise ScenarioError(f"--set {cut(text_)}: empty key")
    if len(key) > MAX_SET_KEY:
        raise ScenarioError(
            f"--set {cut(key)}=...: a key of {len(key):,} characters; valid: a scenario key "
            "(dynapave example-scenario lists them)"
        )
    if len(raw) > MAX_SET_VALUE:
        raise ScenarioError(
            f"--set {key}={cut(raw)}: a value of {len(raw):,} characters; valid: at most "
            f"{MAX_SET_VALUE:,} (a scenario value is a number, a quantity, a name or a short "
            "list; put long lists in the scenario file)"
        )
    try:
        parsed = tomllib.loads(f"v = {raw}")
        value = parsed["v"] if list(parsed) == ["v"] else raw  # one value, not more TOML
    except tomllib.TOMLDecodeError:
        value = raw
    return key, value


def example_scenario_toml(preset: str = "practice", pavement: str = "rigid") -> str:
    """An annotated TOML scenario (every key, its unit and range) that loads to the base
    case under ``preset`` (the defaults for ``"practice"``), on a ``pavement`` of type
    ``"rigid"`` or ``"flexible"`` (the keys of the other type left out).

    Parameters
    ----------
    preset : {"practice", "paper"}
        The base case: the defaults (current practice) or the paper's choices where
        it states them (:mod:`coupling.scenario.presets`).
    pavement : {"rigid", "flexible"}
        The pavement type whose keys the file holds.

    Returns
    -------
    str
        TOML text, every physical value with its unit (``"35 mph"``, ``"10 in"``) and
        a comment giving each key's meaning, unit and valid range;
        :meth:`Scenario.from_toml` reads it back to the base case.

    Raises
    ------
    ScenarioError
        An unknown ``preset`` or ``pavement``, naming the valid ones.

    Examples
    --------
    >>> from dynapave import Scenario, example_scenario_toml
    >>> Scenario.from_toml(example_scenario_toml()) == Scenario()
    True
    >>> Scenario.from_toml(example_scenario_toml(pavement="flexible")).pavement.type
    'flexible'
    """
    scenario = Scenario.preset(preset, "flexible" if pavement == "flexible" else "rigid")
    if pavement not in ("rigid", "flexible"):  # refused, naming the valid types
        scenario = scenario.with_overrides({"pavement.type": pavement})
    return scenario.to_toml(annotated=True)
