"""The order in which a study's points go to the workers: one point per model set first.

A point's cold cost is its models: the slab influence functions of its pavement and
tire sets and the compiled truck model of its truck over its profile (seconds each,
kept on disk and in each worker's memory, ARCHITECTURE.md "Traffic"); a warm point
costs about a second. Points that differ only in run parameters (the truck's speed, the
fault height: a scale of a unit fault, so one compiled truck serves every fault) share
their models. :func:`leaders_and_followers` puts one point of each such *model set*
first (its leader), so the workers build different model sets at the same time, and
the other points of a set (its followers) once its leader is done, so they load its
models instead of building them again beside it. The order never changes a point's
numbers, only when and where it runs.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping

__all__ = ["RUN_PARAMETERS", "leaders_and_followers", "model_set_key"]

#: scenario keys that are run parameters of the models (no new slab or truck build)
RUN_PARAMETERS = ("vehicle.speed", "pavement.fault_height")


def model_set_key(scenario) -> str:
    """A hash of ``scenario`` without its name and :data:`RUN_PARAMETERS`: equal for
    points that share their slab influence functions and compiled truck model (points
    with different keys may still share some of them)."""
    data = scenario.to_dict(units=False)
    data.pop("name", None)
    for dotted in RUN_PARAMETERS:
        section, name = dotted.split(".")
        data[section].pop(name, None)
    text_ = json.dumps(data, sort_keys=True, default=repr)
    return hashlib.sha256(text_.encode()).hexdigest()[:16]


def leaders_and_followers(scenarios: Mapping[str, object]) -> tuple[list[str], dict[str, list]]:
    """``scenarios``: point key -> scenario, in the study's order. Returns the leaders
    (the first point of each model set, in order of first appearance) and, per leader,
    the other points of its set in the study's order."""
    sets: dict[str, list[str]] = {}
    for key, scenario in scenarios.items():
        sets.setdefault(model_set_key(scenario), []).append(key)
    leaders = [members[0] for members in sets.values()]
    return leaders, {members[0]: members[1:] for members in sets.values()}
