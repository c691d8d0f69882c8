"""The flexible pavement's scenario fields: the layer list and the ``[pavement.flexible]`` table.

``pavement.type = "flexible"`` selects a layered asphalt pavement
(:mod:`pavement.flexible`). Its keys:

- ``[[pavement.layers]]``, top to bottom, each ``thickness``, ``modulus``, ``poisson``;
  the last table is the subgrade half-space and has no ``thickness``. Stored as a tuple
  of ``(thickness m, modulus Pa, poisson)`` with ``None`` as the subgrade's thickness.
  The first layer is the asphalt: its ``modulus`` is used in an elastic analysis; a
  viscoelastic one takes the Prony series of ``[pavement.flexible]`` at the season's
  temperature.
- ``[pavement.flexible]`` (:class:`FlexibleSection`): interface bonding, the asphalt's
  Prony relaxation series and time-temperature shift, the damage-law coefficients
  (:mod:`pavement.damage.asphalt_fatigue`, :mod:`pavement.damage.rutting`), the seasons
  (asphalt temperature and traffic share), the new road's roughness and the Prony fit.

The physical rows are those of :data:`pavement.flexible.parameters.FLEXIBLE_PARAMETERS`
(:data:`FIELD_ROWS` names the row of each physical field). In files, study files and
``--set`` every dimensional value needs a unit, also each layer's thickness and modulus
and every temperature (``"20 degC"``: :mod:`coupling.scenario.units_required`); Python
keeps SI floats (temperatures in kelvin). Values outside their rows' plausible ranges
are refused unless allowed (:mod:`coupling.scenario.plausibility`; the layers by
position, :func:`pavement.flexible.parameters.layer_rows`).

Rule for the keys of the other pavement type (:func:`check_pavement_type`): a key that
only one type uses must keep its default in a scenario of the other type, otherwise the
scenario is refused (a changed ``pavement.joint_spacing`` in a flexible scenario, a
changed ``pavement.layers`` in a rigid one). The rigid chain's ``analysis`` and
``climate`` options (fault levels, slabs simulated, thermal gradients, the concrete
fatigue law) are not used by a flexible analysis.
"""

from __future__ import annotations

import dataclasses
import difflib
from collections.abc import Mapping
from dataclasses import dataclass

from coupling.scenario.fields import (
    boolean,
    choice,
    coerce,
    custom,
    display,
    number_list,
    parameter,
    quantity_list,
    text,
)
from coupling.scenario.flexible_roughness import check_initial_roughness
from coupling.scenario.shown import check_length
from dynapave.errors import ScenarioError
from pavement.damage.asphalt_fatigue import ASPHALT_FATIGUE_LAWS
from pavement.flexible.parameters import (
    DEFAULT_LAYERS,
    DEFAULT_RELAXATION_COEFFICIENTS,
    DEFAULT_RELAXATION_TIMES,
    DEFAULT_RUTTING_ALPHA,
    DEFAULT_RUTTING_MU,
    DEFAULT_SEASON_SHARES,
    DEFAULT_SEASON_TEMPERATURES,
    FLEXIBLE_PARAMETERS,
    convert_temperature,
    layer_rows,
)
from pavement.flexible.pavement_type import PRONY_METHODS

__all__ = [
    "PAVEMENT_TYPES",
    "RIGID_ONLY_KEYS",
    "FLEXIBLE_ONLY_KEYS",
    "SHIFTS",
    "FlexibleSection",
    "convert_layers",
    "show_layers",
    "layers_field",
    "flexible_field",
    "check_pavement_type",
    "check_flexible_traffic",
    "other_type_keys",
    "FIELD_ROWS",
    "TEMPERATURE_FIELDS",
]

PAVEMENT_TYPES = ("rigid", "flexible")
SHIFTS = ("arrhenius", "wlf", "none")
#: ``[pavement]`` keys of the concrete slab model only.
RIGID_ONLY_KEYS = (
    "joint_spacing", "thickness", "elastic_modulus", "poisson_ratio", "modulus_of_rupture",
    "strength_gain", "foundation_k", "thermal_expansion", "doweled", "joint_lte",
    "fault_height", "curl", "warp_radius", "subgrade", "subbase", "foundation",
)  # fmt: skip
#: ``[pavement]`` keys of the layered model only.
FLEXIBLE_ONLY_KEYS = ("layers", "flexible")

_ROWS = FLEXIBLE_PARAMETERS
#: most entries of pavement.layers (the subgrade included): pavements have fewer than
#: ten; the layered solution's systems grow with the count
MAX_LAYERS = 30
_LAYER_KEYS = ("thickness", "modulus", "poisson")

#: The :data:`FLEXIBLE_PARAMETERS` row of each physical field of :class:`FlexibleSection`
#: (a list field: the row of each item).
FIELD_ROWS = {
    "relaxation_equilibrium": "relaxation_equilibrium",
    "relaxation_coefficients": "relaxation_coefficient",
    "relaxation_times": "relaxation_time",
    "reference_temperature": "reference_temperature",
    "arrhenius_activation_energy": "arrhenius_activation_energy",
    "wlf_c1": "wlf_c1",
    "wlf_c2": "wlf_c2",
    "fatigue_beta1": "fatigue_beta1",
    "fatigue_beta2": "fatigue_beta2",
    "fatigue_beta3": "fatigue_beta3",
    "air_voids": "air_voids",
    "binder_volume": "binder_volume",
    "cracking_c1": "cracking_c1",
    "cracking_c2": "cracking_c2",
    "cracking_c3": "cracking_c3",
    "rutting_mu": "rutting_mu",
    "rutting_alpha": "rutting_alpha",
    "rutting_subgrade_depth": "rutting_subgrade_depth",
    "subgrade_k1": "subgrade_k1",
    "subgrade_k2": "subgrade_k2",
    "season_temperatures": "season_temperature",
    "season_shares": "season_share",
    "initial_slope_variance": "initial_slope_variance",
}
#: Fields holding absolute temperatures (kinds ``temperature``, ``temperature_list``).
TEMPERATURE_FIELDS = ("reference_temperature", "season_temperatures")


# --------------------------------------------------------------------------- layers


def _layer_entry(key: str, i: int, entry, last: bool) -> tuple:
    where = f"{key}[{i}]"
    if isinstance(entry, Mapping):
        for k in entry:
            if k not in _LAYER_KEYS:
                near = difflib.get_close_matches(str(k), _LAYER_KEYS, n=1, cutoff=0.6)
                hint = f"; did you mean {near[0]!r}?" if near else ""
                raise ScenarioError(
                    f"{where}: unknown key {k!r}{hint}; valid: thickness, modulus, poisson"
                )
        values = dict(entry)
    elif isinstance(entry, (list, tuple)):
        if last and len(entry) == 3 and entry[0] is None:  # the stored form
            entry = entry[1:]
        n = 2 if last else 3
        if len(entry) != n:
            what = "(modulus, poisson)" if last else "(thickness, modulus, poisson)"
            raise ScenarioError(
                f"{where} = {entry!r}: wrong shape, {len(entry)} values; valid: {what}"
                + (" (the last entry is the subgrade half-space)" if last else "")
            )
        values = dict(zip(_LAYER_KEYS[3 - n :], entry, strict=True))
    else:
        raise ScenarioError(
            f"{where} = {entry!r}: expected a table {{thickness, modulus, poisson}}"
        )
    for k in ("modulus", "poisson"):
        if k not in values:
            raise ScenarioError(f"{where}: missing {k!r}")
    if last and values.get("thickness") is not None:
        raise ScenarioError(
            f"{where}.thickness = {values['thickness']!r}: the last entry is the subgrade "
            "half-space; valid: no thickness"
        )
    if not last and values.get("thickness") is None:
        raise ScenarioError(f"{where}: missing 'thickness' (only the last entry, the subgrade, "
                            "has none)")  # fmt: skip
    thickness = (
        None
        if last
        else _ROWS["layer_thickness"].convert(values["thickness"], f"{where}.thickness")
    )
    modulus = _ROWS["layer_modulus"].convert(values["modulus"], f"{where}.modulus")
    poisson = _ROWS["layer_poisson"].convert(values["poisson"], f"{where}.poisson")
    return (thickness, modulus, poisson)


def convert_layers(key: str, value) -> tuple:
    """The layer list (tables or tuples, top to bottom, the subgrade last) -> a tuple of
    ``(thickness m | None, modulus Pa, poisson)``; :class:`ScenarioError` naming the key,
    the value and the valid range otherwise."""
    if isinstance(value, (str, bytes, Mapping)) or not hasattr(value, "__iter__"):
        raise ScenarioError(
            f"{key} = {value!r}: expected a list of layer tables {{thickness, modulus, "
            "poisson}}, top to bottom, the last one the subgrade (no thickness)"
        )
    check_length(key, value, MAX_LAYERS)
    entries = list(value)
    if len(entries) < 2:
        raise ScenarioError(
            f"{key}: {len(entries)} entries; valid: at least one layer and the subgrade"
        )
    return tuple(_layer_entry(key, i, e, i == len(entries) - 1) for i, e in enumerate(entries))


def show_layers(layers) -> list:
    """The TOML form of a layer list: tables with units (the subgrade without thickness)."""
    out = []
    for thickness, modulus, poisson in layers:
        entry = {}
        if thickness is not None:
            entry["thickness"] = _ROWS["layer_thickness"].format(thickness)
        entry["modulus"] = _ROWS["layer_modulus"].format(modulus)
        entry["poisson"] = float(poisson)
        out.append(entry)
    return out


def _plausible_by_position() -> str:
    """The plausible thickness and modulus of the first, middle and last layers, as text."""

    def span(row):
        lo, hi = row.plausible
        return f"{row.show(lo)} to {row.show(hi)}"

    parts = []
    for what, (thickness, modulus, _) in (
        ("asphalt (first)", layer_rows(0, 3)),
        ("base or subbase (between)", layer_rows(1, 3)),
        ("subgrade (last)", layer_rows(2, 3)),
    ):
        sizes = [span(r) for r in (thickness, modulus) if r is not None]
        parts.append(f"{what} {', '.join(sizes)}")
    return "; ".join(parts)


def layers_field():
    """The ``pavement.layers`` field of :class:`coupling.scenario.PavementSection`."""
    return custom(
        "layers",
        DEFAULT_LAYERS,
        "flexible pavement layers, top to bottom, each {thickness, modulus, poisson}; the "
        "first is the asphalt, the last the subgrade half-space (no thickness). Default: 6 in "
        "asphalt (500 ksi, 0.35) on 10 in granular base (40 ksi, 0.40) on subgrade (10 ksi, "
        "0.45), typical textbook values (Huang 2004). Units: in, ksi (required); valid: "
        "thickness > 0 and <= 3 m, modulus > 0, 0 < poisson < 0.5; plausible by position: "
        + _plausible_by_position(),
        convert_layers,
        show_layers,
    )


# --------------------------------------------------------------------------- temperatures


def _temperature(name: str):
    def convert(key, value):
        return convert_temperature(name, value, key)

    return convert


def _temperatures(name: str):
    def convert(key, value):
        if isinstance(value, (str, bytes)) or not hasattr(value, "__iter__"):
            raise ScenarioError(f"{key} = {value!r}: expected a list of temperatures")
        return tuple(convert_temperature(name, v, f"{key}[{i}]") for i, v in enumerate(value))

    return convert


def _show_temperature(kelvin) -> str:
    """``"21.1 degC"`` when that reads back to exactly ``kelvin``, else kelvin in full."""
    for digits in range(6, 18):
        text = f"{kelvin - 273.15:.{digits}g}"
        if float(text) + 273.15 == kelvin:
            return f"{text} degC"
    return f"{float(kelvin)!r} K"


def _show_temperatures(values) -> list:
    return [_show_temperature(v) for v in values]


def _kelvin_text(kelvin) -> str:
    return f"{kelvin - 273.15:g} degC"


# --------------------------------------------------------------------------- section


def _p(name: str):
    return parameter(_ROWS[name])


@dataclass(frozen=True)
class FlexibleSection:
    """Layered asphalt pavement: interfaces, viscoelastic asphalt, damage laws, seasons."""

    SECTION = "pavement.flexible"
    bonded: bool = boolean(
        True, "layer interfaces bonded (continuous displacements) or frictionless (full slip)"
    )
    viscoelastic: bool = boolean(
        True, "asphalt as a Prony relaxation series shifted to each season's temperature "
        "(false: the first layer's elastic modulus in every season)",
    )  # fmt: skip
    relaxation_equilibrium: float = _p("relaxation_equilibrium")
    relaxation_coefficients: tuple = quantity_list(
        tuple(f"{v / 1e9:g} GPa" for v in DEFAULT_RELAXATION_COEFFICIENTS), "Pa", "GPa",
        "Prony terms E_i of the asphalt's relaxation modulus E(t) = E_inf + sum E_i "
        "exp(-t / tau_i) at the reference temperature (assumed, shaped like a dense-graded "
        "mix at 70 degF: E(0.01 s) = 4.6 GPa, E(0.1 s) = 2.1 GPa)", lo=0.0,
    )  # fmt: skip
    relaxation_times: tuple = quantity_list(
        tuple(f"{v:g} s" for v in DEFAULT_RELAXATION_TIMES), "s", "s",
        "relaxation times tau_i of the Prony terms, one per coefficient (> 0)", lo=0.0,
    )  # fmt: skip
    shift: str = choice(
        "arrhenius", SHIFTS,
        "time-temperature shift of the asphalt: 'arrhenius' (activation energy), 'wlf' (C1, "
        "C2) or 'none' (the reference temperature in every season)",
    )  # fmt: skip
    reference_temperature: float = custom(
        "temperature", _kelvin_text(_ROWS["reference_temperature"].default),
        _ROWS["reference_temperature"].meaning + ". Unit: degC or degF (absolute; required)",
        _temperature("reference_temperature"), _show_temperature,
    )  # fmt: skip
    arrhenius_activation_energy: float = _p("arrhenius_activation_energy")
    wlf_c1: float = _p("wlf_c1")
    wlf_c2: float = _p("wlf_c2")
    fatigue_law: str = choice(
        "asphalt_institute", tuple(ASPHALT_FATIGUE_LAWS),
        "asphalt fatigue law from the tensile strain at the bottom of the asphalt: "
        "'asphalt_institute' (N = 0.0796 C eps^-3.291 E^-0.854, E in psi) or 'mepdg' "
        "(N = 0.007566 C C_H eps^-3.9492 E^-1.281, with its thickness correction C_H)",
    )  # fmt: skip
    fatigue_beta1: float = _p("fatigue_beta1")
    fatigue_beta2: float = _p("fatigue_beta2")
    fatigue_beta3: float = _p("fatigue_beta3")
    air_voids: float = _p("air_voids")
    binder_volume: float = _p("binder_volume")
    cracking_c1: float = _p("cracking_c1")
    cracking_c2: float = _p("cracking_c2")
    cracking_c3: float = _p("cracking_c3")
    rutting_mu: tuple = number_list(
        DEFAULT_RUTTING_MU, "VESYS GNU (mu) of each entry of pavement.layers, the subgrade "
        "last (>= 0; assumed within the usual ranges)", lo=0.0, hi=10.0,
    )  # fmt: skip
    rutting_alpha: tuple = number_list(
        DEFAULT_RUTTING_ALPHA, "VESYS ALPHA of each entry of pavement.layers, the subgrade "
        "last (0 < alpha < 1; assumed within the usual ranges)", lo=0.0, hi=1.0,
    )  # fmt: skip
    rutting_subgrade_depth: float = _p("rutting_subgrade_depth")
    subgrade_k1: float = _p("subgrade_k1")
    subgrade_k2: float = _p("subgrade_k2")
    season_temperatures: tuple = custom(
        "temperature_list", tuple(_kelvin_text(t) for t in DEFAULT_SEASON_TEMPERATURES),
        "mean asphalt temperature of each season (assumed: winter, spring, summer, fall of "
        "a mid-latitude climate). Unit: degC or degF (absolute; required); valid: -60 degC "
        "to 80 degC",
        _temperatures("season_temperature"), _show_temperatures,
    )  # fmt: skip
    season_shares: tuple = number_list(
        DEFAULT_SEASON_SHARES, "share of the year's traffic in each season (sum 1)", lo=0.0,
        hi=1.0,
    )  # fmt: skip
    initial_slope_variance: float = _p("initial_slope_variance")
    initial_roughness: str = text(
        "1.0 m/km", "new road's roughness, a seeded random profile (pavement.roughness_seed) "
        "whose slope variance starts the PSI: an IRI with its unit (new asphalt 0.8-1.2 m/km) "
        "or an ISO 8608 class ('A' .. 'H'); '' = roughness of initial_slope_variance",
    )  # fmt: skip
    prony_method: str = choice("auto", PRONY_METHODS, "time fit of the step responses: 'auto' "
                               "(sign-constrained) or 'collocation' (the older fit)")  # fmt: skip

    def __post_init__(self):
        for f in dataclasses.fields(self):
            key = f"{self.SECTION}.{f.name}"
            object.__setattr__(self, f.name, coerce(key, getattr(self, f.name), f.metadata))
        self._check()

    def _check(self):
        key = self.SECTION
        if len(self.relaxation_coefficients) != len(self.relaxation_times):
            raise ScenarioError(
                f"{key}.relaxation_times: {len(self.relaxation_times)} times for "
                f"{len(self.relaxation_coefficients)} relaxation_coefficients; give one each"
            )
        for i, t in enumerate(self.relaxation_times):
            if not t > 0:
                raise ScenarioError(f"{key}.relaxation_times[{i}] = {t!r} s: valid: > 0 s")
        for i, a in enumerate(self.rutting_alpha):
            if not 0 < a < 1:
                raise ScenarioError(
                    f"{key}.rutting_alpha[{i}] = {a!r}: out of range; valid: 0 < value < 1"
                )
        if len(self.season_temperatures) != len(self.season_shares) or not self.season_shares:
            raise ScenarioError(
                f"{key}.season_shares: {len(self.season_shares)} shares for "
                f"{len(self.season_temperatures)} season_temperatures; give one share each"
            )
        if abs(sum(self.season_shares) - 1.0) > 1e-9:
            raise ScenarioError(
                f"{key}.season_shares = {list(self.season_shares)}: must sum to 1 "
                f"(sum {sum(self.season_shares):.12g})"
            )
        check_initial_roughness(key, self.initial_roughness)
        if self.shift == "wlf":
            low = self.reference_temperature - self.wlf_c2
            for i, t in enumerate(self.season_temperatures):
                if t <= low:
                    raise ScenarioError(
                        f"{key}.season_temperatures[{i}] = {_kelvin_text(t)}: the WLF shift is "
                        f"valid above reference_temperature - wlf_c2 = {_kelvin_text(low)}"
                    )

    def to_dict(self, units: bool = True) -> dict:
        out = {}
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            out[f.name] = (
                display(v, f.metadata) if units else (list(v) if isinstance(v, tuple) else v)
            )
        return out


def _convert_section(key: str, value) -> FlexibleSection:
    if isinstance(value, FlexibleSection):
        return value
    if not isinstance(value, Mapping):
        raise ScenarioError(f"{key} = {value!r}: expected a table [{key}]")
    names = [f.name for f in dataclasses.fields(FlexibleSection)]
    for k in value:
        if k not in names:
            near = difflib.get_close_matches(str(k), names, n=1, cutoff=0.6)
            hint = f"; did you mean '{key}.{near[0]}'?" if near else ""
            raise ScenarioError(f"unknown scenario key '{key}.{k}'{hint}")
    return FlexibleSection(**value)


def flexible_field():
    """The ``pavement.flexible`` field of :class:`coupling.scenario.PavementSection`."""
    return custom(
        "section",
        FlexibleSection(),
        "the layered asphalt pavement's options (pavement.type = 'flexible')",
        _convert_section,
        lambda section: section.to_dict(units=True),
        section=FlexibleSection,
    )


# --------------------------------------------------------------------------- cross-check


def other_type_keys(pavement_type: str) -> tuple:
    """The ``[pavement]`` keys that a pavement of ``pavement_type`` does not use."""
    return RIGID_ONLY_KEYS if pavement_type == "flexible" else FLEXIBLE_ONLY_KEYS


def check_pavement_type(pavement) -> None:
    """Keys of the other pavement type keep their defaults; the rutting lists have one
    entry per layer. Raises :class:`ScenarioError` naming the key."""
    defaults = type(pavement)()
    flexible = pavement.type == "flexible"
    other, owner = (RIGID_ONLY_KEYS, "rigid") if flexible else (FLEXIBLE_ONLY_KEYS, "flexible")
    for name in other:
        if getattr(pavement, name) != getattr(defaults, name):
            raise ScenarioError(
                f"pavement.{name}: applies to {owner} pavements only, but pavement.type = "
                f"{pavement.type!r}; remove it (keep its default) or set pavement.type = "
                f"{owner!r}"
            )
    n = len(pavement.layers)
    for name in ("rutting_mu", "rutting_alpha"):
        values = getattr(pavement.flexible, name)
        if len(values) != n:
            raise ScenarioError(
                f"pavement.flexible.{name} = {list(values)}: {len(values)} values for {n} "
                "entries of pavement.layers; give one per layer, the subgrade last"
            )


def check_flexible_traffic(pavement, traffic, climate) -> None:
    """A flexible scenario shares its traffic over the year by seasons
    (``pavement.flexible.season_shares``), not by hourly gradients: ``traffic.hourly_shares``
    and ``climate.hourly_file`` are refused rather than ignored (ScenarioError naming
    the key)."""
    if pavement.type != "flexible":
        return
    given = (
        ("traffic.hourly_shares", list(traffic.hourly_shares)),
        ("climate.hourly_file", climate.hourly_file),
    )
    for key, value in given:
        if value:
            raise ScenarioError(
                f"{key} = {value!r}: a flexible pavement (pavement.type = 'flexible') has "
                "seasons, not hourly thermal gradients; its traffic over the year is set by "
                "pavement.flexible.season_shares at pavement.flexible.season_temperatures; "
                f"remove {key}"
            )
