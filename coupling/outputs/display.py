"""One display system per run: US customary or SI units for the summary, figures and CSV.

The results (``results.nc``, ``study.nc``) are always SI with a ``units`` attribute on
every variable; only what a person reads is converted, by :func:`convert` with a
*kind* of quantity (:data:`KINDS`). The summary is a list of :class:`Line` (a measure,
its SI value and its kind, a note) that :func:`render` lays out with each line's unit,
or ``(unitless)`` for a ratio, so no line can leave its unit unsaid. Every chain's
summary can use these helpers: build its lines, then :func:`render` them with the
run's ``analysis.units``.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass

from dynapave.errors import ScenarioError
from dynapave.units import FT, INCH, KIP, MPH, PSI

#: m in a statute mile
MI = 1609.344

#: the display systems (``analysis.units``, ``--units``)
UNIT_SYSTEMS = ("us", "si")
DEFAULT_UNITS = "us"
UNITLESS = "(unitless)"

#: kind of quantity -> {system: (unit label, factor from the SI value)}
KINDS: dict[str, dict[str, tuple[str, float]]] = {
    "length": {"us": ("ft", 1 / FT), "si": ("m", 1.0)},
    "thickness": {"us": ("in", 1 / INCH), "si": ("mm", 1e3)},
    "area": {"us": ("ft^2", 1 / FT**2), "si": ("m^2", 1.0)},
    "force": {"us": ("kip", 1 / KIP), "si": ("kN", 1e-3)},
    "speed": {"us": ("mph", 1 / MPH), "si": ("km/h", 3.6)},
    "stress": {"us": ("psi", 1 / PSI), "si": ("MPa", 1e-6)},
    "modulus": {"us": ("ksi", 1e-3 / PSI), "si": ("MPa", 1e-6)},
    "subgrade_modulus": {"us": ("psi/in", INCH / PSI), "si": ("MPa/m", 1e-6)},
    "percent": {"us": ("%", 1.0), "si": ("%", 1.0)},
    "roughness": {"us": ("in/mi", 1e-3 / INCH * MI), "si": ("m/km", 1.0)},
    "slope_variance": {"us": ("rad^2", 1.0), "si": ("rad^2", 1.0)},
    "gradient": {"us": ("degF/in", INCH * 1.8), "si": ("K/m", 1.0)},
    "ratio": {"us": ("", 1.0), "si": ("", 1.0)},
    "count": {"us": ("", 1.0), "si": ("", 1.0)},
    "years": {"us": ("years", 1.0), "si": ("years", 1.0)},
    "text": {"us": ("", 1.0), "si": ("", 1.0)},
}
#: the SI unit of each kind (what results.nc holds)
SI_UNITS = {
    "length": "m", "thickness": "m", "area": "m^2", "force": "N", "speed": "m/s",
    "stress": "Pa", "modulus": "Pa", "subgrade_modulus": "Pa/m", "percent": "percent",
    "roughness": "m/km", "slope_variance": "rad^2", "gradient": "K/m",
    "ratio": "1", "count": "1", "years": "year", "text": "",
}  # fmt: skip


def check_units(units: str, where: str = "analysis.units") -> str:
    """``units`` if it is a display system, else a :class:`ScenarioError` naming ``where``."""
    if units not in UNIT_SYSTEMS:
        raise ScenarioError(
            f"{where} = {str(units)[:40]!r}: unknown display units; valid: 'us', 'si'"
        )
    return units


def unit_label(kind: str, units: str) -> str:
    """The display unit of ``kind`` in ``units`` ("" for a ratio, a count or text)."""
    return KINDS[kind][check_units(units, "units")][0]


def convert(value_si, kind: str, units: str):
    """``value_si`` (SI; an array works too) in the display unit of ``kind``."""
    return value_si * KINDS[kind][check_units(units, "units")][1]


def axis_label(measure: str, kind: str, units: str) -> str:
    """``"measure (unit)"`` for a figure axis or a CSV column; ``"measure (-)"`` unitless."""
    label = unit_label(kind, units)
    return f"{measure} ({label.replace('^2', '$^2$') if label else '-'})"


def column_name(measure: str, kind: str, units: str) -> str:
    """A CSV column header: ``"measure [unit]"`` (``[1]`` for a unitless one)."""
    label = unit_label(kind, units)
    return f"{measure} [{label or '1'}]"


@dataclass(frozen=True)
class Line:
    """One line of a summary: what is measured, its SI value and kind, a note.

    Parameters
    ----------
    measure : str
        What the number is, in words (a reader should not need the manual).
    value : float or str
        The SI value (text for a ``"text"`` line).
    kind : str
        A key of :data:`KINDS`: fixes the display unit.
    note : str
        Context: the static value, where, how it is counted.
    digits : str
        The number's format (``".3g"``).
    """

    measure: str
    value: float | str
    kind: str
    note: str = ""
    digits: str = ".4g"

    def shown(self, units: str) -> tuple[str, str]:
        """``(value, unit)`` as printed; the unit is ``(unitless)`` for ratios and counts."""
        if self.kind == "text":
            return str(self.value), ""
        value = float(self.value)
        label = unit_label(self.kind, units)
        if not math.isfinite(value):
            text = str(value)
        else:
            text = format(convert(value, self.kind, units), self.digits)
        return text, label or UNITLESS


def render(lines: list[Line], units: str, head: str = "", tail: str = "") -> str:
    """The summary as text: ``head``, one aligned row per line, then ``tail``."""
    rows = [
        (ln.measure, "", "", str(ln.value))
        if ln.kind == "text"  # a description, not a quantity: in the note column
        else (ln.measure, *ln.shown(units), ln.note)
        for ln in lines
    ]
    w0 = max(len(r[0]) for r in rows)
    w1 = max(len(r[1]) for r in rows)
    w2 = max(len(r[2]) for r in rows)
    body = "\n".join(f"{a:<{w0}}  {b:>{w1}} {c:<{w2}}  {d}".rstrip() for a, b, c, d in rows)
    return "\n\n".join(part for part in (head, body, tail) if part)


def _si(text, unit: str) -> float:
    from dynapave.units import to_si

    return to_si(text, unit, "scenario")


def _show(text, unit: str, kind: str, units: str, digits: str = ".3g") -> str:
    try:
        value = convert(_si(text, unit), kind, units)
    except (ValueError, TypeError):
        return str(text)
    return f"{value:{digits}} {unit_label(kind, units)}"


def scenario_paragraph(scenario_toml: str, units: str = DEFAULT_UNITS) -> str:
    """The scenario of a run in one paragraph (truck, speed, pavement, traffic, years,
    preset, foundation) from its TOML (``results.nc``'s ``scenario_toml``)."""
    from coupling.scenario.presets import PRESETS

    data = tomllib.loads(scenario_toml)
    veh, pav = data.get("vehicle", {}), data.get("pavement", {})
    tra, cli = data.get("traffic", {}), data.get("climate", {})
    speed = _show(veh.get("speed", "35 mph"), "m/s", "speed", units)
    if tra.get("fleet"):
        trucks = ", ".join(
            f"{e.get('type')} ({100 * e.get('share', 0):.0f} %)" for e in tra["fleet"]
        )
        truck = f"a fleet of {trucks}"
    else:
        truck = f"a {veh.get('type', 'single_leaf')} truck"
    if pav.get("type", "rigid") == "flexible":
        layers = pav.get("layers", [])
        shown = " over ".join(
            _show(layer["thickness"], "m", "thickness", units) + " at "
            + _show(layer["modulus"], "Pa", "modulus", units)
            for layer in layers if "thickness" in layer
        )  # fmt: skip
        sub = next((lay for lay in layers if "thickness" not in lay), {})
        pavement = f"a flexible pavement of {shown or 'its layers'}"
        foundation = f"subgrade {_show(sub.get('modulus', '?'), 'Pa', 'modulus', units)}"
        rough = pav.get("flexible", {}).get("initial_roughness", "default")
        fed = data.get("analysis", {}).get("roughness_feedback", True)
        surface = f"initial roughness {rough}, rut {'fed back' if fed else 'not fed back'}"
    else:
        dowels = "doweled" if pav.get("doweled") else "undoweled"
        pavement = (
            f"{_show(pav.get('thickness', '10 in'), 'm', 'thickness', units)} jointed "
            f"concrete slabs, {_show(pav.get('joint_spacing', '30 ft'), 'm', 'length', units)}"
            f" long, {dowels}, initial fault "
            f"{_show(pav.get('fault_height', '0.5 in'), 'm', 'thickness', units)}"
        )
        k = _show(pav.get("foundation_k", "200 psi/in"), "Pa/m", "subgrade_modulus", units)
        foundation = f"foundation k = {k} ({pav.get('subbase', 'granular')} subbase)"
        surface = f"built-in curl {cli.get('built_in_curl', 'default')}"
    preset = "practice (the defaults)"
    for name, over in PRESETS.items():
        if over and all(_lookup(data, k) == v for k, v in over.items()):
            preset = f"{name} (the paper's choices where it states them)"
    return (
        f"Scenario '{data.get('name', '')}': {truck} at {speed} over {pavement}; "
        f"{foundation}; {float(tra.get('vehicles_per_day', 0)):g} trucks per day growing "
        f"{100 * float(tra.get('growth_rate', 0)):.3g} % a year for {tra.get('years', '?')} "
        f"years; {surface}; preset {preset}."
    )


def _lookup(data: dict, dotted: str):
    node = data
    for part in dotted.split("."):
        if not isinstance(node, dict) or part not in node:
            return None
        node = node[part]
    return node
