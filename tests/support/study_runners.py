"""Cheap, deterministic study runners and small studies (picklable: Dask workers import
this module by name, with the tests folder on their path)."""

import math
import os
import time

import numpy as np
import xarray as xr

from coupling.scenario import Scenario
from coupling.study import Study
from dynapave.units import INCH, MPH

#: A small real-pipeline scenario for study tests (15 ft slabs, 5 simulated, 2 years),
#: with the faults' feedback through the fault levels on.
SMALL_PIPELINE = {
    "pavement.joint_spacing": "15 ft",
    "analysis.output_spacing": "0.25 m",
    "analysis.n_slabs_simulated": 5,
    "analysis.transient_slabs": 1,
    "traffic.years": 2,
}
#: The same without the feedback (one fault height per point).
SMALL_NO_FEEDBACK = {**SMALL_PIPELINE, "analysis.fault_feedback": False}


def closed_form_runner(scenario_toml: str) -> xr.Dataset:
    """Point outputs from closed forms of the scenario values (stands in for the pipeline).

    Westergaard's interior stress of a 9000 lb wheel load, a sine of the fault height
    and speed along the slab, linear cracking growth: cheap, deterministic, and every
    output depends on the varied values.
    """
    s = Scenario.from_toml(scenario_toml)
    p, v = s.pavement, s.vehicle
    if v.speed > 60 * MPH:
        raise ValueError(f"vehicle.speed = {v.speed / MPH:.4g} mph: closed form valid to 60 mph")
    ell = p.elastic_modulus * p.thickness**3 / (12 * (1 - p.poisson_ratio**2) * p.foundation_k)
    ell = ell**0.25
    a, load = 0.15, 40e3
    b = math.sqrt(1.6 * a**2 + p.thickness**2) - 0.675 * p.thickness
    sigma = 0.316 * load / p.thickness**2 * (4 * math.log10(ell / b) + 1.069)
    amp = p.fault_height / INCH * v.speed / (35 * MPH) * 0.1
    station = np.round(np.arange(0.0, p.joint_spacing, s.analysis.output_spacing), 6)
    dyn = 1 + amp * np.sin(2 * np.pi * station / p.joint_spacing)
    years = np.arange(1, s.traffic.years + 1)
    rate = sigma / p.modulus_of_rupture
    cracking = np.stack([(1 + amp) * rate * years, rate * years])
    cases = ["dynamic", "static"]
    return xr.Dataset(
        {
            "peak_normalised_aggregate_load": ((), float(dyn.max()), {"units": "1"}),
            "peak_location_ft": ((), float(station[dyn.argmax()] / 0.3048), {"units": "ft"}),
            "dynamic_to_static_damage_ratio": ((), 1 + amp, {"units": "1"}),
            "slab_cracking_dynamic_percent": ((), float(cracking[0, -1]), {"units": "percent"}),
            "slab_cracking_static_percent": ((), float(cracking[1, -1]), {"units": "percent"}),
            "slabs_cracked_dynamic_percent": ((), float(2 * cracking[0, -1]), {"units": "percent"}),
            "slabs_cracked_static_percent": ((), float(2 * cracking[1, -1]), {"units": "percent"}),
            "slab_damage_bottom_up_dynamic": ((), float(cracking[0, -1] / 200), {"units": "1"}),
            "slab_damage_top_down_dynamic": ((), float(cracking[0, -1] / 200), {"units": "1"}),
            "final_fault_height_in": ((), p.fault_height / INCH, {"units": "in"}),
            "aggregate_force": (("case", "station"), np.stack([dyn, np.ones_like(dyn)])),
            "slab_cracking": (("case", "year"), cracking),
            "slab_damage": (("case", "year"), cracking / 100),
            "fault_height": (("year",), np.full(years.size, p.fault_height)),
            "cracked_area": (("case", "region"), np.outer([1 + amp, 1.0], np.arange(1, 6))),
        },
        coords={"case": cases, "station": station, "year": years, "region": np.arange(1, 6)},
    )


def slow_runner(scenario_toml: str) -> xr.Dataset:
    time.sleep(0.25)
    return closed_form_runner(scenario_toml)


def killer_runner(scenario_toml: str) -> xr.Dataset:
    """Kills its own worker process on 20 ft slabs with 0.25 in faults."""
    p = Scenario.from_toml(scenario_toml).pavement
    if p.joint_spacing < 25 * 0.3048 and p.fault_height < 0.3 * INCH:
        os._exit(3)
    return closed_form_runner(scenario_toml)


def small_study(**kw) -> Study:
    """2 x 3 points over fault height and joint spacing, one linked parameter."""
    return Study(
        vary={
            "pavement.fault_height": ["0.25 in", "0.5 in"],
            "pavement.joint_spacing": {
                "values": ["20 ft", "30 ft", "45 ft"],
                "with": {"traffic.years": [10, 15, 20]},
            },
        },
        fixed={"analysis.fault_feedback": False},
        name="small",
        **kw,
    )


def speed_study() -> Study:
    """4 speeds x 3 fault heights; the 65 mph points fail in the closed-form runner."""
    return Study(
        vary={
            "vehicle.speed": {"start": "35 mph", "stop": "65 mph", "num": 4},
            "pavement.fault_height": ["0.25 in", "0.5 in", "0.75 in"],
        },
        fixed={"analysis.fault_feedback": False},
        name="speed",
    )


def where_runner(scenario_toml: str) -> xr.Dataset:
    """:func:`closed_form_runner`, first writing ``seen-<pid>.json`` in the working
    directory: the worker's cache setting and whether the slab package was imported
    before the point (by the workers' preload)."""
    import json
    import sys

    seen = {
        "cache": os.environ.get("DYNAPAVE_CACHE"),
        "preloaded": "pavement.rigid" in sys.modules,
    }
    with open(f"seen-{os.getpid()}.json", "w", encoding="utf-8") as f:
        json.dump(seen, f)
    return closed_form_runner(scenario_toml)
