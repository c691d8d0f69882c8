"""Shared helpers of the report notebooks: run size, verdicts, small numeric summaries.

``DYNAPAVE_QUICK=1`` (set by ``tests/coupling/test_notebooks.py`` and by ``dynapave report``
without ``--full``) selects the reduced-size mode: fewer slabs simulated, fewer years
of traffic, two fault levels. Every number a notebook prints then comes from that
reduced run and is labelled so. The full mode is the paper's size (20 slabs, 15 years).

Verdicts are computed, never written by hand: :func:`verdict` compares a computed
number with the paper's value under a criterion stated in the same call.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np

# the notebooks live in notebooks/; the packages in the repository root
ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

QUICK = os.environ.get("DYNAPAVE_QUICK", "0").strip().lower() not in ("", "0", "false", "no")
#: the base case's preset (``dynapave report --preset``): "practice" or "paper"
PRESET = os.environ.get("DYNAPAVE_PRESET", "practice").strip() or "practice"
MODE = ("QUICK (reduced-size) mode" if QUICK else "full-size mode") + f", {PRESET} preset"

#: overrides of the reduced-size mode (one slab configuration: the slab FE cache is hit)
QUICK_ANALYSIS = {
    "analysis.n_slabs_simulated": 7,
    "analysis.transient_slabs": 2,
    "traffic.years": 3,
    "analysis.fault_levels": ["0.4 in", "0.6 in"],
}
#: reduced mode for truck-only runs (aggregate load): fewer slabs, same physics
QUICK_LOAD = {"analysis.n_slabs_simulated": 7, "analysis.transient_slabs": 2}


def sized(scenario, overrides=None, *, damage=True):
    """``scenario`` with ``overrides`` and, in quick mode, the reduced analysis size.

    ``damage=False`` for truck-only runs (:func:`coupling.run.aggregate_load`). The
    preset's overrides (``DYNAPAVE_PRESET``) come first, those of the scenario's pavement
    type (a flexible one takes none of the rigid-only keys)."""
    from coupling.scenario.presets import preset_overrides

    given = dict(overrides or {})
    kind = given.get("pavement.type", scenario.pavement.type)  # the preset keys that apply
    over = {**preset_overrides(PRESET, kind), **given}
    if QUICK:
        base = QUICK_ANALYSIS if damage else QUICK_LOAD
        over = {**base, **over}
    return scenario.with_overrides(over) if over else scenario


def banner() -> None:
    """Print the run mode (every number below belongs to it)."""
    print(f"dynapave report, {MODE}")
    if QUICK:
        print(
            "  numbers below come from a reduced run (7 slabs, 3 years, fault levels "
            "0.4/0.6 in): trends only; run `dynapave report --full` for the paper's size."
        )


def verdict(
    finding: str,
    ours: str,
    ok: bool,
    criterion: str,
    trend_ok: bool | None = None,
    *,
    conditions: str = "",
    difference: str = "",
):
    """Print and return one row of the summary table: finding, our result, agreement.

    ``ok``: the stated ``criterion`` holds for the computed numbers. ``trend_ok``
    (optional): the weaker criterion that the sign/direction agrees. ``conditions``: the
    measure and the conditions the row used (the paper's where it states them, else the
    range it implies). ``difference``: the modelling difference that explains the row
    where it does not agree (printed and recorded only then)."""
    if ok:
        word = "agrees"
    elif trend_ok:
        word = "same trend, different magnitude"
    else:
        word = "differs"
    print(f"paper: {finding}\n  dynapave: {ours}")
    if conditions:
        print(f"  conditions: {conditions}")
    print(f"  criterion: {criterion}\n  -> {word}")
    why = difference if word != "agrees" else ""
    if why:
        print(f"  why it differs: {why}")
    return {
        "paper finding": finding,
        "dynapave result": ours,
        "agrees?": word,
        "mode": MODE,
        "conditions": conditions,
        "criterion": criterion,
        "difference": why,
        "difference if not agreeing": difference,
    }


def majority(words: list[tuple[bool, bool]]) -> tuple[bool, bool]:
    """``(ok, trend_ok)`` of a finding tested at several conditions (e.g. the three speeds):
    ``ok`` when the criterion holds at a majority of them, ``trend_ok`` when the trend
    (or the criterion) does."""
    n = len(words)
    ok = sum(bool(o) for o, _ in words) * 2 > n
    trend = sum(bool(o) or bool(t) for o, t in words) * 2 > n
    return ok, trend


#: where the notebooks record their verdict rows (read by ``python -m coupling.findings``)
FINDINGS_DIR = Path(__file__).resolve().parent / "findings"


def record(notebook: str, rows: list[dict], headline: str = "") -> Path | None:
    """Write ``rows`` to ``notebooks/findings/<notebook>.<preset>.json`` in full mode (the
    README's findings table is written from these files by ``python -m coupling.findings``);
    in quick mode to ``DYNAPAVE_FINDINGS_DIR`` when set, else nowhere (a reduced run never
    replaces the full-size rows). ``headline``: a line of the run's headline numbers,
    written under the table."""
    import json

    out = os.environ.get("DYNAPAVE_FINDINGS_DIR")
    if QUICK and not out:
        return None
    folder = Path(out) if out else FINDINGS_DIR
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{notebook}.{PRESET}.json"
    keep = ("paper finding", "conditions", "dynapave result", "criterion", "agrees?", "difference")
    data = {
        "notebook": notebook,
        "preset": PRESET,
        "mode": MODE,
        "rows": [{k: r.get(k, "") for k in keep} for r in rows],
    }
    if headline:
        data["headline"] = headline
    path.write_text(json.dumps(data, indent=1, ensure_ascii=False) + "\n")
    return path


def peak(ds, case="dynamic") -> tuple[float, float]:
    """Peak of the normalised aggregate load and its station (ft from the approach joint)."""
    a = ds["aggregate_force"].sel(case=case)
    i = int(np.argmax(a.values))
    return float(a.values[i]), float(ds["station"].values[i] / 0.3048)


def final_cracking(ds, case="dynamic") -> float:
    """Slab-average fatigue cracking (%) at the last year."""
    return float(ds["slab_cracking"].sel(case=case).isel(year=-1))


def final_damage(ds, case="dynamic") -> float:
    """Slab-average Miner damage at the last year."""
    return float(ds["slab_damage"].sel(case=case).isel(year=-1))


def region_damage(ds, case="dynamic", year=-1) -> np.ndarray:
    """Area-weighted mean Miner damage (bottom-up plus top-down) of each of the paper's
    five slab regions (region 1 at the approach joint), at ``year`` (index)."""
    from coupling.rigid.regions import region_fractions

    x = ds["x"].values
    frac = region_fractions(x, float(x.max()))
    w = frac * ds["node_area"].values[None, :]
    d = ds["damage"].sel(case=case).isel(year=year).values
    return (w * d[None, :]).sum(axis=1) / w.sum(axis=1)


def slope_ratio(years, values) -> float:
    """Late over early slope of ``values`` against ``years``: line fits to the first and
    the second half (the middle year in both). 1 for a straight line, > 1 accelerating."""
    years, values = np.asarray(years, float), np.asarray(values, float)
    h = years.size // 2
    s1 = np.polyfit(years[: h + 1], values[: h + 1], 1)[0]
    s2 = np.polyfit(years[h:], values[h:], 1)[0]
    return float(s2 / s1) if s1 else float("nan")


def region_area_in2(ds, case="dynamic") -> np.ndarray:
    """Cracked area by slab region (in^2) at the last year."""
    return ds["cracked_area"].sel(case=case).isel(year=-1).values / 0.0254**2


def table(rows: list[dict]) -> str:
    """A Markdown table of verdict rows."""
    keys = ["paper finding", "dynapave result", "agrees?"]
    out = ["| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
    for r in rows:
        out.append("| " + " | ".join(str(r[k]).replace("|", "/") for k in keys) + " |")
    return "\n".join(out)
