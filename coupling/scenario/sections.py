"""The five sections of a scenario: vehicle, pavement, traffic, climate, analysis.

Each is a frozen dataclass of SI values; its fields carry their meaning, unit and
valid range (:mod:`coupling.scenario.fields`). The defaults are the paper's base case.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from coupling.scenario.fields import (
    boolean,
    choice,
    coerce,
    display,
    integer,
    mapping,
    number,
    number_list,
    parameter,
    quantity,
    quantity_list,
    records,
    switch,
    text,
)
from coupling.scenario.fleet import convert_fleet, display_fleet
from coupling.scenario.flexible import PAVEMENT_TYPES, flexible_field, layers_field
from dynapave.units import INCH, MPH
from pavement.parameters import PARAMETERS as PAVEMENT
from pavement.parameters import STRENGTH_GAIN
from vehicles.kinds import KINDS

VEHICLE_TYPES = tuple(KINDS)
WANDER_RULES = ("equal_probability", "gauss_hermite")
STRESS_COMPONENTS = ("stress_bottom_xx", "stress_bottom_yy", "stress_top_xx", "stress_top_yy")


class Section:
    """Shared conversion/validation of a section's fields (``__post_init__``)."""

    SECTION = ""

    def __post_init__(self):
        for f in dataclasses.fields(self):
            key = f"{self.SECTION}.{f.name}"
            object.__setattr__(self, f.name, coerce(key, getattr(self, f.name), f.metadata))

    def to_dict(self, units: bool = True) -> dict:
        out = {}
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            out[f.name] = display(v, f.metadata) if units else _plain(v)
        return out


def _plain(v):
    if hasattr(v, "to_dict"):  # a sub-table ([pavement.flexible])
        return v.to_dict(units=False)
    if isinstance(v, tuple):
        return list(v)
    if isinstance(v, dict):
        return dict(v)
    return v


@dataclass(frozen=True)
class VehicleSection(Section):
    """The truck and its speed."""

    SECTION = "vehicle"
    type: str = choice(
        "single_leaf",
        VEHICLE_TYPES,
        "truck: "
        + "; ".join(f"'{k}' {v}" for k, v in KINDS.items())
        + " ('single_leaf' is the paper's base case)",
    )
    speed: float = quantity(
        "35 mph", "m/s", "mph", "constant vehicle speed (base case 35 mph)", lo=0.0, hi=50.0,
        plausible=(5 * MPH, 85 * MPH, "highway trucks; the paper studied 35-70 mph"),
    )  # fmt: skip
    parameters: dict = mapping(
        "overrides of the vehicle model's parameters by dotted name, e.g. "
        '"drive.beta" = "4e-3 ft" (names and units: see the vehicles package)'
    )

    def __post_init__(self):
        super().__post_init__()
        from coupling.scenario.truck_overrides import with_units

        # plain SI numbers (Python API) kept as exact text with units, so TOML reads back
        object.__setattr__(self, "parameters", with_units(self.parameters, self.type))


@dataclass(frozen=True)
class PavementSection(Section):
    """Slabs, joints, foundation, concrete, surface (faults, warping, roughness); or layers."""

    SECTION = "pavement"
    type: str = choice(
        "rigid", PAVEMENT_TYPES,
        "pavement type: 'rigid' (jointed concrete slabs, the keys below) or 'flexible' "
        "(layered asphalt: pavement.layers and [pavement.flexible]; the slab keys keep "
        "their defaults)",
    )  # fmt: skip
    layers: tuple = layers_field()
    flexible: object = flexible_field()
    joint_spacing: float = parameter(PAVEMENT["joint_spacing"])
    lane_width: float = parameter(PAVEMENT["lane_width"])
    thickness: float = parameter(PAVEMENT["thickness"])
    elastic_modulus: float = parameter(PAVEMENT["elastic_modulus"])
    poisson_ratio: float = parameter(PAVEMENT["poisson_ratio"])
    modulus_of_rupture: float = parameter(PAVEMENT["modulus_of_rupture"])
    strength_gain: bool = switch(STRENGTH_GAIN)
    foundation_k: float = parameter(PAVEMENT["foundation_k"])
    thermal_expansion: float = parameter(PAVEMENT["thermal_expansion"])
    unit_weight: float = parameter(PAVEMENT["unit_weight"])
    foundation: str = choice(
        "tensionless", ("tensionless", "full_contact"),
        "the slabs' foundation: 'tensionless' (Winkler springs in compression only, the "
        "slabs' own weight on them: a curled slab lifts off, as ISLAB2000 and EverFE model "
        "it; practice) or 'full_contact' (springs in tension too: the paper's Winkler "
        "foundation)",
    )  # fmt: skip
    doweled: bool = boolean(
        False, "doweled joints (faulting by eq. 3) or undoweled (eq. 2, the base case)"
    )
    joint_lte: float = parameter(PAVEMENT["joint_lte"])
    fault_height: float = parameter(PAVEMENT["fault_height"])
    curl: str = choice(
        "none", ("none", "up", "down"),
        "slab warping: 'none' (flat), 'up' (edges curled up, concave) or 'down' (convex)",
    )  # fmt: skip
    warp_radius: float = parameter(PAVEMENT["warp_radius"])
    roughness_slope_variance: float = parameter(PAVEMENT["roughness_slope_variance"])
    roughness_seed: int = integer(0, "random seed of the interior roughness", lo=0)
    profile_file: str = text(
        "", "measured longitudinal profile (columns: distance, elevation) used instead of the "
        "synthetic one; relative paths are relative to the scenario file; '' = synthetic",
    )  # fmt: skip
    subgrade: str = choice(
        "good", ("good", "poor"), "subgrade drainage class of the faulting model (S = 1 or 2)"
    )
    subbase: str = choice(
        "granular", ("granular", "stabilized"),
        "subbase type of the faulting model (b = 0.241 or 0.037)",
    )  # fmt: skip
    wheel_path_offset: float = parameter(PAVEMENT["wheel_path_offset"])
    profile_channel: str = text(
        "", "channel of a multi-channel ERD profile_file, by name (its SHORTNAM, e.g. "
        "'left'; 'channel1', 'channel2', ... when the file names none); '' = the file's "
        "only channel",
    )  # fmt: skip


@dataclass(frozen=True)
class TrafficSection(Section):
    """Traffic of this vehicle in the design lane."""

    SECTION = "traffic"
    vehicles_per_day: float = number(
        1000.0, "passes per day of this vehicle in the design lane in the first year (an "
        "illustrative heavy-truck volume; the paper does not state one)", lo=0.0, lo_open=True,
        hi=1e6, plausible=(1.0, 2e4, "design-lane trucks on the busiest interstates about "
                           "10,000 a day"),
    )  # fmt: skip
    growth_rate: float = number(
        0.0, "compound traffic growth per year (fraction; 0 = constant traffic)", lo=-0.5, hi=0.5,
        plausible=(-0.1, 0.1, "truck traffic growth of a few percent a year (MEPDG)"),
    )  # fmt: skip
    years: int = integer(15, "service life analysed, years (the paper: 15)", lo=1, hi=100)
    wander_std: float = quantity(
        "0 in", "m", "in", "lateral wander: standard deviation of the wheel path's lateral "
        "position, normal about pavement.wheel_path_offset (Pavement ME's default 10 in; 0 = "
        "every pass on one wheel path, the paper)", lo=0.0, hi=1.0, lo_open=False,
    )  # fmt: skip
    wander_points: int = integer(
        5, "points that discretise the normal lateral wander (wander_rule)", lo=1, hi=25
    )
    wander_rule: str = choice(
        "equal_probability", WANDER_RULES,
        "discretisation of the normal wander: 'equal_probability' (bins of equal traffic, "
        "each at its conditional mean) or 'gauss_hermite' (Gauss-Hermite nodes and weights)",
    )  # fmt: skip
    wander_offsets: tuple = quantity_list(
        (), "m", "in", "given lateral wander instead of wander_std: shifts of the wheel path "
        "from pavement.wheel_path_offset (positive: away from the outer edge), each with its "
        "share in wander_weights; [] = the normal wander",
    )  # fmt: skip
    wander_weights: tuple = number_list(
        (), "share of the passes at each of wander_offsets (sum 1)", lo=0.0, hi=1.0
    )
    hourly_shares: tuple = number_list(
        (), "share of the day's trucks in each hour 0-23 (24 values, sum 1), met by the "
        "gradient of that hour in climate.hourly_file; [] = the file's truck_share column, "
        "or uniform", lo=0.0, hi=1.0,
    )  # fmt: skip
    fleet: tuple = records(
        "the trucks sharing vehicles_per_day: [[traffic.fleet]] tables with type, share (sum "
        "1), optional speed, parameters (as [vehicle]) and load spectrum "
        "(coupling.scenario.fleet); empty: the [vehicle] truck alone",
        lambda key, value: convert_fleet(key, value, VEHICLE_TYPES),
        display_fleet,
    )

    def to_dict(self, units: bool = True) -> dict:
        """As :meth:`Section.to_dict`, without ``fleet`` when there is none (a scenario
        without a fleet keeps its key)."""
        out = super().to_dict(units)
        if not self.fleet:
            del out["fleet"]
        return out


@dataclass(frozen=True)
class ClimateSection(Section):
    """Thermal gradients (paper eq. 4): levels and the share of traffic at each, or hourly
    from a file, plus the built-in curl added to every level."""

    SECTION = "climate"
    gradients: tuple = quantity_list(
        ("2 degF/in", "0.8 degF/in", "0 degF/in", "-0.6 degF/in", "-1.2 degF/in"), "K/m",
        "degF/in",
        "linear temperature gradients through the slab, top minus bottom over thickness "
        "(positive: top warmer, daytime), before the built-in curl. Illustrative bins (strong "
        "and mild day, neutral, mild and strong night; measured JPCP ranges: day peaks +1.5 "
        "to +3 degF/in, nights -0.5 to -1.5 degF/in), not a site climate: give site data, "
        "e.g. hourly in climate.hourly_file (MEPDG uses hourly EICM profiles)",
        lo=-5 / 1.8 / INCH, hi=5 / 1.8 / INCH,
        plausible=(-4 / 1.8 / INCH, 4 / 1.8 / INCH, "measured JPCP gradients within about "
                   "+-3 degF/in"),
    )  # fmt: skip
    shares: tuple = number_list(
        (0.15, 0.25, 0.15, 0.30, 0.15), "share of the traffic passing at each gradient level "
        "(sum 1; the illustrative bins put 45 percent of trucks at night)",
        lo=0.0, hi=1.0,
    )  # fmt: skip
    built_in_curl: float = quantity(
        "-10 degF", "K", "degF", "equivalent built-in curl: a temperature difference, top "
        "minus bottom, added to every gradient level (permanent curl and warp from "
        "construction and drying shrinkage; MEPDG's calibrated default -10 degF; 0 = flat "
        "slab, the paper)",
        lo=-40 / 1.8, hi=40 / 1.8, lo_open=False,
        plausible=(-30 / 1.8, 10 / 1.8, "MEPDG -10 degF; calibrations and back-calculations "
                   "-5 to -25 degF"),
    )  # fmt: skip
    hourly_file: str = text(
        "", "CSV of hourly gradients and truck shares (columns: hour, gradient [unit], "
        "truck_share; 24 rows; without truck_share the traffic by hour is "
        "traffic.hourly_shares, or uniform) used instead of gradients and shares; relative "
        "paths are relative to the scenario file; '' = the gradient levels above",
    )  # fmt: skip


@dataclass(frozen=True)
class AnalysisSection(Section):
    """Numerical and modelling options."""

    SECTION = "analysis"
    n_slabs_simulated: int = integer(
        20, "slabs the vehicle crosses in one simulated pass (the paper: about 20)", lo=2, hi=500
    )
    transient_slabs: int = integer(
        3, "first slabs left out of the averages (start-up transient)", lo=0
    )
    fault_levels: tuple = quantity_list(
        ("0 in", "0.25 in", "0.5 in", "0.75 in"), "m", "in",
        "fault heights at which the truck forces are computed and then interpolated "
        "(the paper's approximation); increasing, spanning pavement.fault_height",
        lo=0.0,
    )  # fmt: skip
    fatigue_law: str = choice(
        "mepdg", ("mepdg", "pca"), "fatigue law: 'mepdg' (log10 N = 2.0 (MR/sigma)^1.22) or "
        "'pca' (PCA 1984)",
    )  # fmt: skip
    fatigue_scatter: float = number(
        0.5, "lognormal scatter of fatigue life: standard deviation of log10 N at a given "
        "stress ratio, for the probability of cracking per node (an assumption typical of "
        "plain-concrete beam fatigue data, 0.4-0.7; not from the paper or a design method)",
        lo=0.0, hi=3.0, lo_open=True,
    )  # fmt: skip
    cracking_c4: float = number(
        1.0, "MEPDG cracking transfer CRK = 1 / (1 + C4 D^C5), coefficient C4 (> 0); "
        "calibrations: MEPDG 2008 C4 = 1, C5 = -1.98 (the default); NCHRP 1-37A 1, -1.68; "
        "Pavement ME 0.52, -2.17",
        lo=0.0, lo_open=True, hi=100.0,
    )  # fmt: skip
    cracking_c5: float = number(
        -1.98, "MEPDG cracking transfer, exponent C5 (< 0), see cracking_c4",
        lo=-10.0, hi=0.0, hi_open=True,
    )  # fmt: skip
    fault_feedback: bool = boolean(
        True, "faults grow with traffic (eq. 2/3) and the grown fault feeds back into the truck "
        "forces; false: fault held at pavement.fault_height",
    )  # fmt: skip
    rut_levels: tuple = quantity_list(
        ("0 in", "0.1 in", "0.2 in"), "m", "in", "flexible pavements: mean rut depths at "
        "which the truck runs over the rutted profile, interpolated year by year "
        "(roughness_feedback); from 0, increasing; more are added when the rut outgrows them",
        lo=0.0,
    )  # fmt: skip
    roughness_feedback: bool = boolean(
        True, "flexible pavements: the rut depth's variation along the wheel path roughens "
        "the road, and the roughened profile feeds back into the truck forces year by year "
        "(analysis.rut_levels) and into the PSI's slope variance; false: the road "
        "stays as built",
    )  # fmt: skip
    output_spacing: float = quantity(
        "0.1 m", "m", "m", "spacing of the force and response stations along the road (resolves "
        "15 Hz wheel hop at 35 mph with about 10 points per wavelength)", lo=0.0, hi=1.0,
    )  # fmt: skip
    thermal_form: str = choice(
        "plate", ("plate", "beam"),
        "thermal curling moment: 'plate' E alpha g h^3 / (12 (1 - nu)), right for a slab, or "
        "'beam', the paper's eq. 4 E alpha g h^3 / 12 (curling stresses times 1 - nu)",
    )  # fmt: skip
    repetitions: str = choice(
        "axle_group", ("axle_group", "axle", "vehicle"),
        "what one load repetition is: the passage of an axle group (single, tandem, "
        "tridem; the paper, PCA and MEPDG), of each axle, or of the whole vehicle (one "
        "maximum over all axles)",
    )  # fmt: skip
    axle_group_spacing: float = quantity(
        "8 ft", "m", "ft", "consecutive axles closer than this (and of the same suspension "
        "group) form one axle group (FHWA counts axles up to 96 in apart as a tandem)",
        lo=0.0, hi=5.0,
    )  # fmt: skip
    stress_component: str = choice(
        "stress_bottom_xx", STRESS_COMPONENTS,
        "direction of the slab stress used for fatigue (xx = along the traffic direction, yy "
        "= across); both fibres are evaluated: bottom-up cracking from the bottom fibre's "
        "tension, top-down from the top fibre's (the stress_top_ names give the same)",
    )  # fmt: skip
    allow_implausible: bool = boolean(
        False, "accept values outside a parameter's plausible range (its table row says the "
        "range and its source): false refuses them, true runs and records a warning in the "
        "results' attributes (implausible_inputs)",
    )  # fmt: skip
    units: str = choice(
        "us", ("us", "si"),
        "display units of the summary, figures and CSV exports: 'us' (ft, in, kip, mph) or "
        "'si' (m, mm, kN, km/h); results.nc stays SI with a units attribute on every variable",
    )  # fmt: skip
    stress_criterion: str = choice(
        "component", ("component", "principal"),
        "stress a fatigue law sees: 'component', the single stress_component (load and "
        "curling added after the pass maximum), or 'principal', each fibre's maximum "
        "principal stress of load plus curling, maximised over the pass for each gradient "
        "bin (bottom fibre bottom-up, top fibre top-down)",
    )  # fmt: skip


SECTIONS = {
    "vehicle": VehicleSection,
    "pavement": PavementSection,
    "traffic": TrafficSection,
    "climate": ClimateSection,
    "analysis": AnalysisSection,
}
