"""The :class:`Scenario`: one analysis as five sections of SI values, with cross-checks.

Constructors validate before anything is computed: an unknown key names the
nearest valid key, a bad value names the key, the value and the valid range
(:class:`dynapave.errors.ScenarioError`).
"""

from __future__ import annotations

import dataclasses
import difflib
import functools
import hashlib
import json
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from coupling.scenario.checks import check_doweled_fault as _check_doweled_fault
from coupling.scenario.checks import check_flexible_road, check_path, cut, hourly_gradients
from coupling.scenario.checks import check_profile_file as _check_profile_file
from coupling.scenario.flexible import (
    FlexibleSection,
    check_flexible_traffic,
    check_pavement_type,
)
from coupling.scenario.flexible_roughness import check_rut_levels
from coupling.scenario.item_keys import has_index, set_item, split_key
from coupling.scenario.sections import (
    SECTIONS,
    AnalysisSection,
    ClimateSection,
    PavementSection,
    TrafficSection,
    VehicleSection,
)
from dynapave.errors import ScenarioError
from dynapave.units import FT, INCH

#: longest value and key --set reads (characters)
MAX_SET_VALUE = 10_000
MAX_SET_KEY = 200

FAULTING_MIN_JOINT_SPACING = 13.5 * FT  # m; paper eq. 2 has (J - 13.5 ft)^b


def all_keys() -> list[str]:
    keys = ["name"]
    for sec, cls in SECTIONS.items():
        keys += [f"{sec}.{f.name}" for f in dataclasses.fields(cls)]
    keys += [f"{FlexibleSection.SECTION}.{f.name}" for f in dataclasses.fields(FlexibleSection)]
    return keys


def unknown_key(key: str) -> ScenarioError:
    """The error for a key that is not a scenario key, suggesting the nearest one; a
    section name given as a key (``vehicle = 3``) lists the section's keys instead."""
    if key in SECTIONS:
        names = [f"{key}.{f.name}" for f in dataclasses.fields(SECTIONS[key])]
        names = [f"{n}.<name>" if n == "vehicle.parameters" else n for n in names]
        return ScenarioError(
            f"{key!r} is a section, not a key: give one of its keys, e.g. {names[0]}=...; "
            f"its keys: {', '.join(names)}"
        )
    if len(key) > MAX_SET_KEY:
        return ScenarioError(f"unknown scenario key {cut(key)}")
    keys = all_keys() + list(SECTIONS)
    near = difflib.get_close_matches(key, keys, n=1, cutoff=0.6)
    if not near:  # try the last component alone: "thicknes" -> "pavement.thickness"
        leaf = key.rsplit(".", 1)[-1]
        leaves = {k.rsplit(".", 1)[-1]: k for k in keys}
        m = difflib.get_close_matches(leaf, list(leaves), n=1, cutoff=0.6)
        near = [leaves[m[0]]] if m else []
    hint = f"; did you mean {near[0]!r}?" if near else ""
    return ScenarioError(f"unknown scenario key {key!r}{hint}")


def _check_vehicle_parameters(vehicle: VehicleSection) -> None:
    """Override names must be parameters of the chosen truck, values in their rows' ranges
    (``vehicles.parameters.table``)."""
    if not vehicle.parameters:
        return
    from vehicles.parameters import table

    rows = table(vehicle.type)
    for name, value in vehicle.parameters.items():
        key = f"vehicle.parameters.{name}"
        if name not in rows:
            near = difflib.get_close_matches(name, list(rows), n=1, cutoff=0.6)
            hint = f"; did you mean {near[0]!r}?" if near else ""
            raise ScenarioError(
                f"unknown vehicle parameter {key!r} for vehicle.type = {vehicle.type!r}{hint}"
            )
        rows[name].convert(value, key)


def _names(section: str) -> set[str]:
    return {f.name for f in dataclasses.fields(SECTIONS[section])}


def field_spec(key: str) -> dict | None:
    """The specification (kind, meaning, unit, range) of scenario key ``section.name``,
    or of a list item (``pavement.layers[0].thickness``, ``climate.gradients[1]``).

    None for keys that are not fields of a section (``name``, vehicle parameters).
    """
    if has_index(key):
        from coupling.scenario.item_keys import item_spec

        return item_spec(key, lambda section, name: field_spec(f"{section}.{name}"))
    parts = key.split(".")
    if len(parts) == 3 and parts[:2] == ["pavement", "flexible"]:
        for f in dataclasses.fields(FlexibleSection):
            if f.name == parts[2]:
                return dict(f.metadata)
        return None
    if len(parts) == 2 and parts[0] in SECTIONS:
        for f in dataclasses.fields(SECTIONS[parts[0]]):
            if f.name == parts[1]:
                return dict(f.metadata)
    return None


# --------------------------------------------------------------------------- scenario


@dataclass(frozen=True)
class Scenario:
    """One analysis: vehicle, pavement, traffic, climate and analysis options (all SI).

    ``Scenario()`` is the base case with the defaults (the ``"practice"`` preset);
    :meth:`preset`, :meth:`from_toml` and :meth:`with_overrides` make the others, with
    values in any unit (``"55 mph"``), converted to SI and range-checked. Every key, its
    unit, valid range and default: ``dynapave example-scenario`` or
    :func:`example_scenario_toml`.

    Parameters
    ----------
    name : str
        A label for the results.
    vehicle : VehicleSection
        The truck: ``type`` (one of ``KINDS``), ``speed`` (m/s) and ``parameters``
        (dotted names of the truck's parameter table, SI).
    pavement : PavementSection
        The pavement: ``type`` (``"rigid"`` or ``"flexible"``), the slabs' geometry
        (m), moduli (Pa), joints and faults (m) or the asphalt layers.
    traffic : TrafficSection
        Trucks a day, growth, years and the fleet.
    climate : ClimateSection
        The temperature gradients (K/m) and their hours, or the asphalt temperatures.
    analysis : AnalysisSection
        The run's sizes and options: slabs simulated, fault levels (m), output
        spacing (m), feedbacks.
    notes : tuple of str
        What the scenario took without being told (the doweled defaults), for the
        run to say; not compared.

    Raises
    ------
    ScenarioError
        A section of the wrong type, or values that do not fit together (e.g. a
        ``pavement.fault_height`` not smaller than ``pavement.thickness``), each
        named with its value and the valid range.

    Examples
    --------
    >>> from dynapave import Scenario
    >>> base = Scenario()
    >>> base.vehicle.type
    'single_leaf'
    >>> fast = base.with_overrides({"vehicle.speed": "55 mph"})
    >>> round(fast.vehicle.speed, 3)  # m/s
    24.587
    >>> Scenario.from_toml(base.to_toml()) == base
    True
    """

    name: str = "base case"
    vehicle: VehicleSection = field(default_factory=VehicleSection)
    pavement: PavementSection = field(default_factory=PavementSection)
    traffic: TrafficSection = field(default_factory=TrafficSection)
    climate: ClimateSection = field(default_factory=ClimateSection)
    analysis: AnalysisSection = field(default_factory=AnalysisSection)
    #: what the scenario took without being told (the doweled defaults), for the run to say
    notes: tuple = field(default=(), compare=False, repr=False)

    def __post_init__(self):
        if not isinstance(self.name, str):
            raise ScenarioError(f"name = {self.name!r}: expected a string")
        for sec, cls in SECTIONS.items():
            if not isinstance(getattr(self, sec), cls):
                raise ScenarioError(f"{sec}: expected a {cls.__name__}, got {getattr(self, sec)!r}")
        self.validate()

    # ------------------------------------------------------------------ checks
    def validate(self) -> None:
        """Cross-field checks (each field's own range is checked on construction)."""
        p, a, c = self.pavement, self.analysis, self.climate
        check_pavement_type(p)
        check_flexible_traffic(p, self.traffic, c)
        check_rut_levels("analysis.rut_levels", a.rut_levels)

        def inch(v):
            return f"{v / INCH:.4g} in"

        if p.fault_height >= p.thickness:
            raise ScenarioError(
                f"pavement.fault_height = {inch(p.fault_height)}: must be smaller than "
                f"pavement.thickness = {inch(p.thickness)}"
            )
        if p.wheel_path_offset >= p.lane_width:
            raise ScenarioError(
                f"pavement.wheel_path_offset = {inch(p.wheel_path_offset)}: must be smaller than "
                f"pavement.lane_width = {inch(p.lane_width)}"
            )
        if a.fault_feedback and p.joint_spacing <= FAULTING_MIN_JOINT_SPACING * (1 + 1e-12):
            raise ScenarioError(
                f"pavement.joint_spacing = {p.joint_spacing / FT:.4g} ft: the faulting model "
                "(paper eq. 2, term (J - 13.5)^b) needs joint spacing > 13.5 ft; use longer "
                "slabs or set analysis.fault_feedback = false (fault held constant)"
            )
        if a.transient_slabs >= a.n_slabs_simulated:
            raise ScenarioError(
                f"analysis.transient_slabs = {a.transient_slabs}: must be smaller than "
                f"analysis.n_slabs_simulated = {a.n_slabs_simulated}"
            )
        if a.output_spacing > p.joint_spacing / 10:
            raise ScenarioError(
                f"analysis.output_spacing = {a.output_spacing:.4g} m: must be at most a tenth of "
                f"pavement.joint_spacing ({p.joint_spacing / 10:.4g} m)"
            )
        levels = a.fault_levels
        if len(levels) < 1 or any(b <= x for x, b in zip(levels, levels[1:], strict=False)):
            raise ScenarioError(
                f"analysis.fault_levels = {[inch(v) for v in levels]}: need one or more "
                "strictly increasing fault heights"
            )
        if levels[-1] >= p.thickness:
            raise ScenarioError(
                f"analysis.fault_levels: {inch(levels[-1])} must be smaller than "
                f"pavement.thickness = {inch(p.thickness)}"
            )
        if not levels[0] <= p.fault_height <= levels[-1]:
            raise ScenarioError(
                f"pavement.fault_height = {inch(p.fault_height)}: must lie within "
                f"analysis.fault_levels ({inch(levels[0])} to {inch(levels[-1])})"
            )
        if a.fault_feedback and len(levels) < 2:
            raise ScenarioError(
                "analysis.fault_levels: fault_feedback needs at least two levels to interpolate"
            )
        if c.hourly_file or self.traffic.hourly_shares:
            hourly_gradients(c, self.traffic.hourly_shares)  # checked before any work
        if not c.hourly_file:
            if len(c.gradients) != len(c.shares) or not c.gradients:
                raise ScenarioError(
                    f"climate.shares: {len(c.shares)} shares for {len(c.gradients)} gradient "
                    "levels (climate.gradients); give one share per level"
                )
            if abs(sum(c.shares) - 1.0) > 1e-9:
                raise ScenarioError(
                    f"climate.shares = {list(c.shares)}: must sum to 1 (sum {sum(c.shares):.12g})"
                )
        if p.curl != "none" and p.warp_radius < 2.5 * p.joint_spacing:
            raise ScenarioError(
                f"pavement.warp_radius = {p.warp_radius / FT:.4g} ft: too tight a curl for "
                f"{p.joint_spacing / FT:.4g} ft slabs (mid-slab rise over L/20); need "
                f"warp_radius >= 2.5 * joint_spacing = {2.5 * p.joint_spacing / FT:.4g} ft"
            )
        _check_doweled_fault(self)
        from coupling.shared.wander import check_wander

        check_wander(self.traffic, p)
        measured_end = None
        if p.profile_file:
            measured_end = _check_profile_file(p.profile_file, p.profile_channel)
        _check_vehicle_parameters(self.vehicle)
        from coupling.scenario.plausibility import check_plausible

        check_plausible(self)  # a bad combination above says more than a range
        check_flexible_road(
            self, measured_end
        )  # builds the truck (its axle layout): valid values only

    # ------------------------------------------------------------------ dicts
    def to_dict(self, units: bool = True) -> dict:
        """Nested plain dict; ``units=True``: quantities as strings with units, else SI floats."""
        out: dict[str, Any] = {"name": self.name}
        for sec in SECTIONS:
            out[sec] = getattr(self, sec).to_dict(units=units)
        return out

    @classmethod
    def from_dict(cls, data: Mapping, base_dir: str | os.PathLike | None = None) -> Scenario:
        """Build from a nested dict (as read from TOML); missing keys take the defaults.

        ``base_dir``: directory that a relative ``pavement.profile_file`` is relative to.
        """
        if not isinstance(data, Mapping):
            raise ScenarioError(f"scenario: expected a table of sections, got {cut(data)}")
        from coupling.scenario.doweled import with_doweled_defaults

        data, notes = with_doweled_defaults(data)
        kwargs: dict[str, Any] = {"notes": notes}
        for key, value in data.items():
            if key == "name":
                kwargs["name"] = value
                continue
            if key not in SECTIONS:
                raise unknown_key(str(key))
            if not isinstance(value, Mapping):
                raise ScenarioError(f"{key}: expected a table [{key}], got {cut(value)}")
            sec_cls = SECTIONS[key]
            names = {f.name for f in dataclasses.fields(sec_cls)}
            for k in value:
                if k not in names:
                    raise unknown_key(f"{key}.{k}")
            values = dict(value)
            for section, path_key in (("pavement", "profile_file"), ("climate", "hourly_file")):
                if key == section and path_key in values:
                    check_path(f"{section}.{path_key}", values[path_key])
                if key == section and base_dir is not None and values.get(path_key):
                    pf = Path(os.fspath(values[path_key]))
                    if not pf.is_absolute():
                        values[path_key] = str(Path(base_dir) / pf)
            if key == "traffic" and base_dir is not None and "fleet" in values:
                from coupling.scenario.fleet import resolve_files

                values["fleet"] = resolve_files(values["fleet"], base_dir)
            kwargs[key] = sec_cls(**values)
        return cls(**kwargs)

    @classmethod
    def from_toml(
        cls, source: str | os.PathLike, overrides: Mapping[str, Any] | None = None
    ) -> Scenario:
        """Read a scenario from a TOML file path or from TOML text, with dotted-key
        ``overrides`` (as :meth:`with_overrides`) applied before it is validated.

        Every dimensional value in the file carries a unit (``speed = "35 mph"``); a
        plain number there is refused (:mod:`coupling.scenario.units_required`)."""
        from coupling.scenario.toml_io import read_toml
        from coupling.scenario.units_required import require_units

        data, base_dir = read_toml(source, "scenario")
        require_units(data)  # a file gives every dimensional value a unit
        if overrides:  # before validation: --set analysis.allow_implausible=true counts
            data = merge_overrides(data, overrides)
        return cls.from_dict(data, base_dir=base_dir)

    def to_toml(self, annotated: bool = False) -> str:
        """TOML text that :meth:`from_toml` reads back to an equal scenario.

        ``annotated=True`` adds a comment with the meaning, unit and valid range of every key.
        """
        from coupling.scenario.toml_io import write_toml

        return write_toml(self.to_dict(units=True), annotated)

    def with_overrides(self, overrides: Mapping[str, Any]) -> Scenario:
        """A copy with values replaced by dotted keys.

        E.g. ``{"pavement.fault_height": "0.25 in", "vehicle.parameters.drive.beta": 1e-3}``.
        """
        data = self.to_dict(units=True)
        for key, value in overrides.items():
            parts = str(key).split(".")
            if has_index(key):
                set_item(data, str(key), value, _default_list(str(key)))
            elif parts == ["name"]:
                data["name"] = value
            elif len(parts) >= 3 and parts[:2] == ["vehicle", "parameters"]:
                data["vehicle"]["parameters"][".".join(parts[2:])] = value
            elif len(parts) == 2 and parts[0] in SECTIONS and parts[1] in _names(parts[0]):
                data[parts[0]][parts[1]] = value
            elif len(parts) == 3 and parts[:2] == ["pavement", "flexible"]:
                if parts[2] not in data["pavement"]["flexible"]:
                    raise unknown_key(str(key))
                data["pavement"]["flexible"][parts[2]] = value
            else:
                raise unknown_key(str(key))
        if data["pavement"].get("doweled") is True and not self.pavement.doweled:
            from coupling.scenario.doweled import drop_undoweled_defaults

            drop_undoweled_defaults(data, {str(k) for k in overrides}, _default_display())
        return Scenario.from_dict(data)

    @classmethod
    def preset(cls, name: str, pavement_type: str = "rigid") -> Scenario:
        """The base case under preset ``name``: ``"practice"`` (the defaults) or ``"paper"``
        (the paper's choices where it states them, :mod:`coupling.scenario.presets`); with
        ``pavement_type = "flexible"`` the flexible base case under the preset's keys that
        apply to it."""
        from coupling.scenario.presets import preset_overrides

        over = preset_overrides(name, pavement_type)
        if pavement_type == "flexible":
            over["pavement.type"] = pavement_type
        return cls().with_overrides(over)

    def key(self) -> str:
        """A stable hash of the scenario's SI values (for caches and file names).

        The keys of :data:`KEY_OMITTED_AT_DEFAULT` (added after scenario keys were first
        used: the pavement type, lateral wander, hourly traffic, ...) are left out while
        they hold their defaults, so a scenario that does not use them keeps the key it
        had before they existed (and a sweep store made then still resumes). A key of
        :data:`KEY_OMITTED_AT_VALUE` (whose default changes the results of before it
        existed) is left out while it holds the value that gives those results, and in a
        flexible scenario (a rigid-only key there does nothing).
        """
        data = self.to_dict(units=False)
        defaults = _default_values()
        for dotted in KEY_OMITTED_AT_DEFAULT:
            section, name = dotted.split(".")
            if name in data[section] and data[section][name] == defaults[section][name]:
                del data[section][name]
        for dotted, before in KEY_OMITTED_AT_VALUE.items():
            section, name = dotted.split(".")
            if data[section][name] == before or self.pavement.type == "flexible":
                del data[section][name]
        data["analysis"].pop("units", None)  # display only: the results are the same
        blob = json.dumps(data, sort_keys=True, default=str)
        return hashlib.sha256(blob.encode()).hexdigest()[:16]


#: scenario keys added after scenario keys were first used, left out of
#: :meth:`Scenario.key` while at their defaults
KEY_OMITTED_AT_DEFAULT = (
    "pavement.type", "pavement.layers", "pavement.flexible", "pavement.profile_channel",
    "analysis.allow_implausible", "traffic.wander_std", "traffic.wander_points",
    "traffic.wander_rule", "traffic.wander_offsets", "traffic.wander_weights",
    "traffic.hourly_shares", "pavement.unit_weight", "analysis.rut_levels",
    "analysis.roughness_feedback",
)  # fmt: skip
#: rigid-only scenario keys added after scenario keys were first used whose default changes
#: the results, with the value that gives the results of before: left out of
#: :meth:`Scenario.key` at that value (the default is hashed: its results differ)
KEY_OMITTED_AT_VALUE = {"pavement.strength_gain": False, "pavement.foundation": "full_contact"}


@functools.cache
def _default_display() -> dict:
    """The default scenario's values as written in a file (strings with units)."""
    return Scenario().to_dict(units=True)


def _default_list(key: str) -> list:
    """The default scenario's list that an indexed ``key`` indexes ([] if none)."""
    parts = split_key(key)
    section = _default_display().get(parts[0])
    value = section.get(parts[1], []) if isinstance(section, Mapping) else []
    return value if isinstance(value, list) else []


@functools.cache
def _default_values() -> dict:
    """The default scenario's values (SI), for :meth:`Scenario.key`."""
    return Scenario().to_dict(units=False)


def merge_overrides(data: Mapping, overrides: Mapping[str, Any]) -> dict:
    """A copy of the nested scenario dict ``data`` (as read from a file, keys may be
    missing) with the dotted-key ``overrides`` set in it; unknown keys are refused as
    :meth:`Scenario.with_overrides` refuses them."""
    out = {k: (dict(v) if isinstance(v, Mapping) else v) for k, v in data.items()}
    for key, value in overrides.items():
        parts = str(key).split(".")
        if has_index(key):
            if parts[0] not in SECTIONS:
                raise unknown_key(str(key).split("[", 1)[0])
            set_item(out, str(key), value, _default_list(str(key)))
            continue
        if parts == ["name"]:
            out["name"] = value
            continue
        if parts[0] not in SECTIONS or len(parts) < 2:
            raise unknown_key(str(key))
        section = out.setdefault(parts[0], {})
        if not isinstance(section, dict):
            raise ScenarioError(f"{parts[0]}: expected a table [{parts[0]}], got {section!r}")
        if parts[:2] == ["vehicle", "parameters"] and len(parts) >= 3:
            table = dict(section.get("parameters") or {})
            table[".".join(parts[2:])] = value
            section["parameters"] = table
        elif parts[:2] == ["pavement", "flexible"] and len(parts) == 3:
            table = dict(section.get("flexible") or {})
            table[parts[2]] = value
            section["flexible"] = table
        elif len(parts) == 2:
            section[parts[1]] = value
        else:
            raise unknown_key(str(key))
    return out
