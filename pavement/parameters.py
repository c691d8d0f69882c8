"""The pavement parameter table: one row per physical parameter of a pavement section.

Each row (:class:`dynapave.parameters.Parameter`) holds the name (the scenario key
``pavement.<name>``), the default in SI, the SI unit, the display unit, the valid range
in SI and a one-line meaning with its source. The scenario, the study, the gradient and
the command line read these rows; the slab model (:class:`pavement.rigid.SlabModel`)
checks its inputs against the same rows, so a bound is written once.

Sources: *paper* = Markow, Hedrick, Brademeyer, Abbo, "Analyzing the interactions
between dynamic vehicle loads and highway pavements" (its base case); *MEPDG* =
AASHTO Mechanistic-Empirical Pavement Design Guide (2008); *typical value* = usual
values for paving concrete (PCC) and jointed plain concrete pavements in pavement
texts, e.g. Huang, *Pavement Analysis and Design*, 2nd ed. (2004).

    >>> from pavement.parameters import PARAMETERS
    >>> PARAMETERS["thickness"].convert("10 in")
    0.254
"""

from __future__ import annotations

from dynapave.parameters import Parameter, ParameterTable
from dynapave.units import FT, INCH, PSI, to_si

__all__ = ["PARAMETERS", "STRENGTH_GAIN", "convert", "positive"]

PAPER = "paper (base case)"
MEPDG = "MEPDG (AASHTO 2008)"
TYPICAL = "typical value"
LBF_FT3 = to_si("1 lbf/ft^3", "N/m^3", "unit_weight")


def _row(name, default_text, unit, display, meaning, source, plausible, **bounds) -> Parameter:
    """A row whose default (and ``plausible = (low, high, source)`` range) is given as
    text with units (converted to SI here)."""

    def si(text):
        return to_si(text, unit, name) if unit else float(text)

    lo, hi, why = plausible
    return Parameter(
        name=name,
        default=si(default_text),
        unit=unit,
        meaning=meaning,
        source=source,
        display=display,
        plausible=(si(lo), si(hi)),
        plausible_source=why,
        **bounds,
    )


PARAMETERS = ParameterTable(
    [
        _row(
            "joint_spacing", "30 ft", "m", "ft",
            "transverse joint spacing = slab length (base case 30 ft)",
            PAPER, lo=5 * FT, hi=200 * FT,
            plausible=("10 ft", "100 ft",
                "JPCP 12-20 ft, older JPCP to 30 ft, JRCP to 100 ft (Huang ch. "
                "4)"),
        ),
        _row(
            "lane_width", "12 ft", "m", "ft", "slab (lane) width",
            f"{TYPICAL} (a 12 ft lane)", lo=8 * FT, hi=20 * FT,
            plausible=("10 ft", "15 ft", "12 ft lanes, widened slabs 14 ft (MEPDG)"),
        ),
        _row(
            "thickness", "10 in", "m", "in", "slab thickness (base case 10 in)",
            f"{TYPICAL} (highway JPCP; the paper states no slab thickness)", lo=0.0,
            lo_open=True, hi=30 * INCH,
            plausible=("5 in", "20 in",
                "highway JPCP 7-14 in (MEPDG, Huang); airfield slabs "
                "thicker"),
        ),
        _row(
            "elastic_modulus", "4e6 psi", "Pa", "psi",
            "concrete Young's modulus (typical PCC, 4e6 psi = 27.6 GPa)",
            f"{TYPICAL} (PCC)", lo=1e6 * PSI, hi=1e7 * PSI,
            plausible=("2e6 psi", "7e6 psi", "PCC 3e6-6e6 psi (Huang, MEPDG)"),
        ),
        _row(
            "poisson_ratio", 0.15, "", None, "concrete Poisson's ratio (typical PCC 0.15)",
            f"{TYPICAL} (PCC)", lo=0.0, lo_open=True, hi=0.5, hi_open=True,
            plausible=(0.1, 0.25, "PCC 0.15-0.20 (Huang, MEPDG)"),
        ),
        _row(
            "modulus_of_rupture", "650 psi", "Pa", "psi",
            "concrete flexural strength (modulus of rupture), 28-day: it grows with age by "
            "pavement.strength_gain, constant over the life as in the paper when that is "
            "false; 650 psi = 4.48 MPa is a common design value",
            f"{TYPICAL} (design value)", lo=0.0, lo_open=True, hi=2000 * PSI,
            plausible=("400 psi", "1000 psi",
                "paving concrete 550-900 psi at 28 days (MEPDG, "
                "PCA)"),
        ),
        _row(
            "foundation_k", "200 psi/in", "Pa/m", "psi/in",
            "Winkler modulus of subgrade reaction k (typical 50-500 psi/in; 200 psi/in = "
            "54.3 MPa/m)",
            TYPICAL, lo=0.0, lo_open=True, hi=2000 * PSI / INCH,
            plausible=("25 psi/in", "1000 psi/in",
                "subgrades 50-500 psi/in, stabilized bases to 1000 (Huang, "
                "MEPDG)"),
        ),
        _row(
            "unit_weight", "150 lbf/ft^3", "N/m^3", "lbf/ft^3",
            "unit weight of the slab concrete (self-weight gamma h per unit area; applied "
            "with the tensionless foundation, where it holds curled slabs down; 150 pcf = "
            "23.6 kN/m^3)",
            f"{MEPDG} (default PCC unit weight 150 pcf)", lo=0.0, lo_open=True,
            hi=200 * LBF_FT3,
            plausible=("135 lbf/ft^3", "160 lbf/ft^3",
                "normal-weight concrete 140-155 pcf (ACI 318 takes 150 pcf for "
                "normal-weight concrete)"),
        ),
        _row(
            "thermal_expansion", "5.5e-6 1/degF", "1/K", "1/degF",
            "concrete coefficient of thermal expansion alpha (paper eq. 4; typical PCC "
            "5.5e-6 per degF = 9.9e-6 per K)",
            f"{TYPICAL} (PCC)", lo=0.0, lo_open=True, hi=2e-5 * 1.8,
            plausible=("3e-6 1/degF", "8e-6 1/degF",
                "PCC 3.8e-6-7e-6 per degF by aggregate "
                "(MEPDG)"),
        ),
        _row(
            "joint_lte", 0.5, "", None,
            "joint load transfer efficiency, deflection ratio unloaded/loaded side "
            "(0 = free edge; undoweled aggregate interlock typically 0.3-0.7, doweled "
            "0.8-0.95)",
            f"{TYPICAL} (undoweled, aggregate interlock)", lo=0.0, hi=1.0, hi_open=True,
            plausible=(0.0, 0.99, "free edge 0 to doweled 0.95 (MEPDG)"),
        ),
        _row(
            "fault_height", "0.5 in", "m", "in",
            "fault height at every joint, approach slab higher (base case 0.5 in). With "
            "analysis.fault_feedback it is the initial fault, which then grows by eq. 2 or 3 "
            "from the traffic at which the model reaches it",
            PAPER, lo=0.0,
            plausible=("0 in", "1 in",
                "MEPDG limits mean faulting to 0.12-0.25 in; the paper studied 0.1-0.75 "
                "in"),
        ),
        _row(
            "warp_radius", "1350 ft", "m", "ft",
            "radius of curvature of a warped slab, used when curl is not 'none' (the paper: "
            "1350 ft = 1 in rise at the centre of a 30 ft slab)",
            PAPER, lo=0.0, lo_open=True,
            plausible=("200 ft", "1e6 ft",
                "the paper: 1350 ft; measured curl rises of a few hundredths to a few "
                "tenths of an inch"),
        ),
        _row(
            "roughness_slope_variance", 0.0, "", None,
            "slope variance of the random interior roughness of each slab (dimensionless; "
            "the paper varied 1.7e-6 to 22e-6 and found at most 4 percent effect; 0 = smooth)",
            "smooth slabs by default (0); the paper varied 1.7e-6 to 22e-6", lo=0.0, hi=1e-3,
            plausible=(0.0, 1e-4, "the paper: 1.7e-6 to 22e-6"),
        ),
        _row(
            "wheel_path_offset", "18 in", "m", "in",
            "lateral distance from the slab's outer edge to the centre of the outer dual "
            "tires (MEPDG's default mean wheel path, 18 in)",
            f"{MEPDG} (default mean wheel path)", lo=0.0,
            plausible=("0 in", "48 in",
                "MEPDG mean wheel path 18 in, wander standard deviation 10 "
                "in"),
        ),
    ],
    owner="pavement parameter",
)  # fmt: skip


#: the switch ``pavement.strength_gain``: a yes or no, so a row of its own beside the
#: table of values (:func:`coupling.scenario.fields.switch`)
STRENGTH_GAIN = Parameter(
    name="strength_gain",
    default=True,
    unit="",
    meaning="concrete strength gain with age: each year's modulus of rupture at its middle "
    "age, MR(t) / MR28 = 1 + 0.12 log10(t / 0.0767) - 0.01566 [log10(t / 0.0767)]^2 (t in "
    "years, capped at 20 years: at most 1.1985 MR28); false: the 28-day "
    "pavement.modulus_of_rupture every year (the paper)",
    source=f"{MEPDG}, NCHRP 1-37A Part 2 Ch. 2 (PCC strength gain); the paper keeps the "
    "28-day strength constant",
)


def convert(name: str, value, key: str | None = None) -> float:
    """``value`` of the pavement parameter ``name`` as an SI float, checked against its row.

    Raises :class:`~dynapave.errors.ScenarioError` naming ``key`` (default ``name``),
    the value and the valid range.
    """
    return PARAMETERS.lookup(name).convert(value, key or name)


def positive(value, unit: str, name: str) -> float:
    """An input without a table row (tire, mesh, load): a positive finite SI float.

    Raises :class:`~dynapave.errors.ScenarioError` naming the input, the value and the
    valid range.
    """
    return Parameter(name, None, unit, name, lo=0.0, lo_open=True).convert(value)
