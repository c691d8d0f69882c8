"""Scenario fields: each key's kind, meaning, unit and valid range, and its conversion.

A scenario section is a frozen dataclass whose fields are declared with the
helpers below (:func:`quantity`, :func:`number`, :func:`choice`, ...). Each field
keeps its specification in ``dataclasses.field(metadata=...)``; a physical value
keeps a :class:`dynapave.parameters.Parameter` row there, the package's parameter
table where one owns it (:func:`parameter`), so a value is converted and
range-checked in one place (:meth:`Parameter.convert`).
"""

from __future__ import annotations

import difflib
import math
import os
from collections.abc import Mapping
from dataclasses import field

from coupling.scenario.shown import SHOWN, check_length, cut
from dynapave.errors import ScenarioError
from dynapave.parameters import Parameter
from dynapave.units import pint_units, ureg

KINDS = ("quantity", "quantity_list", "number", "number_list", "int", "bool", "choice", "str",
         "mapping", "records")  # fmt: skip


def _spec(kind: str, default, doc: str, **meta):
    """A dataclass field with its kind, documentation and valid range in ``metadata``."""
    meta = {"kind": kind, "doc": doc, "default_text": default, **meta}
    if isinstance(default, (list, tuple)):
        return field(default=tuple(default), metadata=meta)
    if isinstance(default, dict):
        return field(default_factory=dict, metadata=meta, hash=False)
    return field(default=default, metadata=meta)


def parameter(row: Parameter, doc: str | None = None):
    """A physical value whose row (unit, bounds, meaning, default) is a parameter table's."""
    default = row.format(row.default) if row.unit else row.default
    kind = "quantity" if row.unit else "number"
    return _spec(kind, default, doc or row.meaning, parameter=row)


def _plausible(plausible) -> dict:
    """``(low, high, source)`` (SI) -> the row's plausible-range fields; None: none."""
    if plausible is None:
        return {}
    lo, hi, source = plausible
    return {"plausible": (float(lo), float(hi)), "plausible_source": source}


def quantity(default, unit, display, doc, lo=None, hi=None, lo_open=True, hi_open=False,
             plausible=None):  # fmt: skip
    """A physical value stored in SI ``unit``, written in ``display`` units; ``plausible``
    = ``(low, high, source)`` in SI, the range met in practice (narrower than lo/hi)."""
    row = Parameter("", None, unit, doc, display=display, lo=lo, hi=hi, lo_open=lo_open,
                    hi_open=hi_open, **_plausible(plausible))  # fmt: skip
    return _spec("quantity", default, doc, parameter=row)


def quantity_list(default, unit, display, doc, lo=None, hi=None, plausible=None):
    row = Parameter("", None, unit, doc, display=display, lo=lo, hi=hi, **_plausible(plausible))
    return _spec("quantity_list", default, doc, parameter=row)


def number(default, doc, lo=None, hi=None, lo_open=False, hi_open=False, plausible=None):
    row = Parameter("", None, "", doc, lo=lo, hi=hi, lo_open=lo_open, hi_open=hi_open,
                    **_plausible(plausible))  # fmt: skip
    return _spec("number", default, doc, parameter=row)


def number_list(default, doc, lo=None, hi=None):
    row = Parameter("", None, "", doc, lo=lo, hi=hi)
    return _spec("number_list", default, doc, parameter=row)


def integer(default, doc, lo=None, hi=None):
    row = Parameter("", None, "", doc, lo=lo, hi=hi)
    return _spec("int", default, doc, parameter=row)


def boolean(default, doc):
    return _spec("bool", default, doc)


def switch(row: Parameter):
    """A yes-or-no key whose row (meaning, default, source) is a package's
    (``pavement.parameters.STRENGTH_GAIN``), kept as ``row`` (not ``parameter``: it has no
    unit or range); its documentation names the source."""
    return _spec("bool", row.default, f"{row.meaning} (source: {row.source})", row=row)


def choice(default, choices, doc):
    return _spec("choice", default, doc, choices=tuple(choices))


def text(default, doc):
    return _spec("str", default, doc)


def mapping(doc):
    return _spec("mapping", {}, doc)


def custom(kind: str, default, doc: str, convert, show, **meta):
    """A field converted by ``convert(key, value)`` and written by ``show(value)`` (e.g. the
    flexible pavement's layer list and its sub-table, :mod:`coupling.scenario.flexible`)."""
    meta = {"kind": kind, "doc": doc, "default_text": default, "convert": convert,
            "show": show, **meta}  # fmt: skip
    return field(default=default, metadata=meta)


def records(doc, convert, show):
    """An array of tables (``[[section.name]]``), converted by ``convert(key, value)`` into
    a tuple of records and written back by ``show(records)``."""
    meta = {"kind": "records", "doc": doc, "default_text": (), "convert": convert, "show": show}
    return field(default=(), metadata=meta, hash=False)


# --------------------------------------------------------------------------- conversion


def range_text(meta) -> str:
    """The valid range of a field, in its display units (``"any value"`` if unbounded)."""
    row = meta.get("parameter")
    return row.range_text() if row is not None else "any value"


def has_range(meta) -> bool:
    row = meta.get("parameter")
    return row is not None and (row.lo is not None or row.hi is not None)


def _number(key: str, value, meta) -> float:
    if isinstance(value, bool):
        raise ScenarioError(f"{key} = {cut(value)}: expected a number")
    try:
        v = float(value)
    except (TypeError, ValueError) as err:
        raise ScenarioError(f"{key} = {cut(value)}: expected a number") from err
    if not math.isfinite(v) or not meta["parameter"].contains(v):
        raise ScenarioError(f"{key} = {cut(value)}: out of range; valid: {range_text(meta)}")
    return v


def _items(key: str, value, what: str):
    if isinstance(value, (str, bytes)) or not hasattr(value, "__iter__"):
        raise ScenarioError(f"{key} = {cut(value)}: expected a list of {what}")
    check_length(key, value)
    return enumerate(value)


def coerce(key: str, value, meta):
    """Convert ``value`` of field ``key`` to its stored form, or raise :class:`ScenarioError`."""
    kind = meta["kind"]
    if "convert" in meta:
        return meta["convert"](key, value)
    if kind == "quantity":
        return meta["parameter"].convert(value, key)
    if kind == "quantity_list":
        unit = meta["parameter"].unit
        return tuple(
            meta["parameter"].convert(v, f"{key}[{i}]")
            for i, v in _items(key, value, f"quantities in {unit}")
        )
    if kind == "number":
        return _number(key, value, meta)
    if kind == "number_list":
        return tuple(_number(f"{key}[{i}]", v, meta) for i, v in _items(key, value, "numbers"))
    if kind == "int":
        if isinstance(value, bool) or not (
            isinstance(value, int) or (isinstance(value, float) and value.is_integer())
        ):
            raise ScenarioError(f"{key} = {cut(value)}: expected a whole number")
        v = int(value)
        if not meta["parameter"].contains(v):
            raise ScenarioError(f"{key} = {cut(value)}: out of range; valid: {range_text(meta)}")
        return v
    if kind == "bool":
        if not isinstance(value, bool):
            raise ScenarioError(f"{key} = {cut(value)}: expected true or false")
        return value
    if kind == "choice":
        choices = meta["choices"]
        if not isinstance(value, str) or value not in choices:
            near = difflib.get_close_matches(str(value)[:SHOWN], choices, n=1)
            hint = f" (did you mean {near[0]!r}?)" if near else ""
            raise ScenarioError(
                f"{key} = {cut(value)}: unknown value{hint}; valid: {', '.join(map(repr, choices))}"
            )
        return value
    if kind == "str":
        if not isinstance(value, (str, os.PathLike)):
            raise ScenarioError(f"{key} = {cut(value)}: expected a string")
        return os.fspath(value)
    if kind == "mapping":
        return _coerce_mapping(key, value)
    if kind == "records":
        return meta["convert"](key, value)
    raise AssertionError(kind)  # pragma: no cover


def _coerce_mapping(key: str, value) -> dict:
    """A table of ``name = number or quantity text`` (kept as given: checked by its owner)."""
    if not isinstance(value, Mapping):
        raise ScenarioError(
            f"{key} = {cut(value)}: expected a table of name = value; on the command line set one "
            f'parameter at a time, e.g. --set {key}.drive.beta="4e-3 ft"'
        )
    out = {}
    for name, v in value.items():
        sub = f"{key}.{name}"
        if isinstance(v, bool) or not isinstance(v, (int, float, str)) and not hasattr(v, "to"):
            raise ScenarioError(f"{sub} = {cut(v)}: expected a number or a quantity string")
        if isinstance(v, str):
            try:
                ureg.Quantity(pint_units(v))
            except Exception as err:
                raise ScenarioError(
                    f"{sub} = {cut(v)}: not a number or a quantity with units (e.g. '4e-3 ft')"
                ) from err
        if hasattr(v, "to"):  # pint quantity: keep it as text for TOML
            v = f"{v:~}" if not isinstance(v, str) else v
        out[str(name)] = v
    return out


def display(value, meta):
    """The TOML form of a stored value (strings with units for quantities)."""
    kind = meta["kind"]
    if "show" in meta:
        return meta["show"](value)
    if kind == "quantity":
        return meta["parameter"].format(value)
    if kind == "quantity_list":
        return [meta["parameter"].format(v) for v in value]
    if kind == "number_list":
        return list(value)
    if kind == "mapping":
        return dict(value)
    if kind == "records":
        return meta["show"](value)
    return value


def describe(meta) -> str:
    """The field's meaning with its unit, valid range or choices (for annotated TOML)."""
    kind, doc = meta["kind"], meta["doc"]
    if kind in ("quantity", "quantity_list"):
        row = meta["parameter"]
        doc += f". Unit: {row.display_unit} (required)"
        if has_range(meta):
            doc += f". Valid: {range_text(meta)}"
    elif kind in ("number", "number_list", "int") and has_range(meta):
        doc += f". Valid: {range_text(meta)}"
    elif kind == "choice":
        doc += f". One of: {', '.join(meta['choices'])}"
    return doc
