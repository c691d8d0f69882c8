"""The scenario reference, generated at build time from the parameter tables.

Directives:

- ``.. scenario-keys::``: every scenario key (``coupling.scenario.model.all_keys``)
  by section, with its meaning, unit, default (and the paper preset's value where it
  differs), valid range, plausible range and source, read from the key's field
  specification and its :class:`dynapave.parameters.Parameter` row;
- ``.. layer-keys::``: the keys of one entry of ``pavement.layers``, with the rows that
  apply to the asphalt, a base course and the subgrade;
- ``.. parameter-table:: MODULE:NAME``: every row of a package's parameter table
  (``pavement.parameters:PARAMETERS``), or ``.. truck-parameters::``: every truck's
  (``vehicles.parameters.table(kind)``).

Every term gets an anchor (``scenario-<key>``, ``truck-<kind>-<name>``, ...) built by
:func:`anchor`, which ``tests/test_docs.py`` uses to find each key in the built page.
"""

from __future__ import annotations

import importlib

from doc_nodes import bullets, literal, paragraph, section
from docutils import nodes
from docutils.parsers.rst import Directive

NOT_STATED = "not stated in the table"


def anchor(prefix: str, name: str) -> str:
    """The HTML id of a reference entry (docutils' normalisation of ``prefix-name``)."""
    return nodes.make_id(f"{prefix}-{name}")


def toml_text(value) -> str:
    """A default value as it is written in a scenario file."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(toml_text(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k} = {toml_text(v)}" for k, v in value.items()) + "}"
    return repr(value)


def _entry(term_text: str, ids: str, lines: list) -> nodes.definition_list_item:
    """A term with its anchor; strings become paragraphs, ``(label, value)`` a field list."""
    item = nodes.definition_list_item()
    item += nodes.term("", "", literal(term_text), ids=[ids])
    body = nodes.definition()
    fields = nodes.field_list()
    for line in lines:
        if isinstance(line, tuple):
            label, value = line
            entry = nodes.field()
            entry += nodes.field_name(text=label)
            entry += nodes.field_body("", paragraph(value))
            fields += entry
        else:
            body += paragraph(line)
    body += fields
    item += body
    return item


def _field(label: str, value) -> tuple:
    return (label, value)


def row_lines(row, default_text: str | None = None) -> list:
    """The lines of one :class:`~dynapave.parameters.Parameter` row (without its meaning)."""
    lines = []
    if default_text is None:
        default_text = row.show(row.default) if row.default is not None else "none"
    lines.append(_field("Default", literal(default_text)))
    lines.append(_field("Unit", f"{row.display_unit} (SI {row.unit})" if row.unit else "none"))
    lines.append(_field("Valid range", row.range_text()))
    if row.plausible is not None:
        lines.append(_field("Plausible range", row.plausible_text()))
    lines.append(_field("Source", row.source or NOT_STATED))
    return lines


#: the keys whose entries are tables, described in their own sections of the page
SEE_BELOW = {
    "section": "its own keys, in the section [pavement.flexible] below",
    "mapping": "the truck's parameter names (each with a unit), in Truck parameters below",
    "records": "an array of tables [[traffic.fleet]], its keys in Fleet entries below",
    "layers": "an array of tables [[pavement.layers]], in Layers of a flexible pavement below",
}


def _defaults() -> tuple[dict, dict]:
    from coupling.scenario import Scenario
    from coupling.scenario.presets import preset_overrides

    data = Scenario().to_dict(units=True)
    flat = {"name": data.pop("name")}
    for sec, values in data.items():
        for name, value in values.items():
            if sec == "pavement" and name == "flexible":
                for sub, v in value.items():
                    flat[f"pavement.flexible.{sub}"] = v
            flat[f"{sec}.{name}"] = value
    return flat, preset_overrides("paper")


def key_lines(key: str, meta: dict | None, default, paper) -> list:
    """The definition of one scenario key."""
    if meta is None:  # "name"
        return ["the scenario's name (free text, written into the results)",
                _field("Default", literal(toml_text(default)))]  # fmt: skip
    lines = [meta["doc"][:1].upper() + meta["doc"][1:] + "."]
    kind = meta["kind"]
    if kind in SEE_BELOW:
        if kind != "section":
            lines.append(_field("Default", literal(toml_text(default))))
        return lines + [_field("Keys", SEE_BELOW[kind])]
    shown = toml_text(default)
    row = meta.get("parameter")
    if "row" in meta:  # a switch with a row (no unit, no range): its source
        lines += [_field("Default", literal(shown)), _field("One of", "true, false"),
                  _field("Source", meta["row"].source or NOT_STATED)]  # fmt: skip
    elif row is not None:
        lines += row_lines(row, shown)
        if kind in ("quantity", "quantity_list"):
            label, unit = lines[2]
            lines[2] = (label, f"{unit}; required in files and --set (a plain number is refused)")
    else:
        lines.append(_field("Default", literal(shown)))
        if "choices" in meta:
            lines.append(_field("One of", ", ".join(meta["choices"])))
        else:
            lines.append(_field("Kind", kind))
    if key in paper:
        lines.append(_field("Paper preset (--preset paper)", literal(toml_text(paper[key]))))
    return lines


class ScenarioKeys(Directive):
    """Every scenario key by section."""

    def run(self):
        from coupling.scenario.model import all_keys, field_spec

        defaults, paper = _defaults()
        groups: dict[str, list[str]] = {}
        for key in all_keys():
            head = "top level" if "." not in key else key.rsplit(".", 1)[0]
            groups.setdefault(head, []).append(key)
        out = []
        for head, keys in groups.items():
            title = "Top level" if head == "top level" else f"[{head}]"
            node = section(title, f"scenario-section-{head}")
            items = nodes.definition_list()
            for key in keys:
                meta = field_spec(key)
                items += _entry(key, anchor("scenario", key),
                                key_lines(key, meta, defaults.get(key), paper))  # fmt: skip
            node += items
            out.append(node)
        return out


class LayerKeys(Directive):
    """The keys of one ``[[pavement.layers]]`` entry, by position in the list."""

    def run(self):
        from pavement.flexible.parameters import layer_rows

        out = []
        for index, count, where in ((0, 3, "first layer (the asphalt)"),
                                    (1, 3, "a layer between (base or subbase)"),
                                    (2, 3, "last entry (the subgrade, no thickness)")):  # fmt: skip
            node = section(f"pavement.layers: {where}", f"layers-{index}-of-{count}")
            items = nodes.definition_list()
            for name, row in zip(
                ("thickness", "modulus", "poisson"), layer_rows(index, count), strict=True
            ):
                if row is None:
                    continue
                items += _entry(f"pavement.layers[{index}].{name}",
                                anchor("layer", f"{index}-{name}"),
                                [row.meaning + "."] + row_lines(row))  # fmt: skip
            node += items
            out.append(node)
        return out


def table_entries(prefix: str, table) -> nodes.definition_list:
    """A definition list of every row of a :class:`~dynapave.parameters.ParameterTable`."""
    items = nodes.definition_list()
    for name, row in table.items():
        items += _entry(name, anchor(prefix, name), [row.meaning + "."] + row_lines(row))
    return items


class ParameterTableDirective(Directive):
    """Every row of the table ``MODULE:NAME``."""

    required_arguments = 1

    def run(self):
        module, name = self.arguments[0].split(":")
        table = getattr(importlib.import_module(module), name)
        return [table_entries(anchor("table", module), table)]


class TruckParameters(Directive):
    """Every truck kind's parameter table, one section each."""

    def run(self):
        from vehicles.kinds import KINDS
        from vehicles.parameters import table

        out = [paragraph("The truck kinds (", literal("vehicle.type"), "):"),
               bullets(paragraph(literal(k), f": {v}") for k, v in KINDS.items())]  # fmt: skip
        for kind, meaning in KINDS.items():
            node = section(f"{kind}: {meaning}", f"truck-{kind}")
            node += paragraph(
                "Set in a scenario as ", literal('vehicle.parameters."NAME" = "VALUE UNIT"'),
                ", in a fleet entry's ", literal("parameters"), " table, or in Python as ",
                literal(f'make_vehicle("{kind}", **{{"NAME": "VALUE UNIT"}})'), ".",
            )  # fmt: skip
            node += table_entries(f"truck-{kind}", table(kind))
            out.append(node)
        return out


def fleet_keys() -> tuple[tuple, tuple]:
    from coupling.scenario.fleet import ENTRY_KEYS, SPECTRUM_KEYS

    return ENTRY_KEYS, SPECTRUM_KEYS


class FleetKeys(Directive):
    """The keys of a ``[[traffic.fleet]]`` entry and of its ``spectrum`` table."""

    def run(self):
        entry, spectrum = fleet_keys()
        return [
            paragraph("Keys of one ", literal("[[traffic.fleet]]"), " entry:"),
            bullets(paragraph(literal(f"traffic.fleet[i].{k}")) for k in entry),
            paragraph("Keys of its ", literal("spectrum"), " table:"),
            bullets(paragraph(literal(f"traffic.fleet[i].spectrum.{k}")) for k in spectrum),
        ]


def setup(app):
    app.add_directive("scenario-keys", ScenarioKeys)
    app.add_directive("layer-keys", LayerKeys)
    app.add_directive("parameter-table", ParameterTableDirective)
    app.add_directive("truck-parameters", TruckParameters)
    app.add_directive("fleet-keys", FleetKeys)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
