"""The labelled results of a rigid run (:func:`build_dataset`): the Dataset's variables
with their units, assembled from the stages' arrays (:meth:`coupling.rigid.pipeline.
Pipeline.evaluate`)."""

from __future__ import annotations

import numpy as np
import xarray as xr

from coupling.rigid.measures import MODES

__all__ = ["build_dataset"]


def build_dataset(
    *,
    groups,
    group_damage,
    measures,
    stations,
    aggregate,
    axle_force,
    axle_names,
    years,
    faults,
    passes,
    damage,
    load_stress,
    nodes,
    areas,
    attrs,
) -> xr.Dataset:
    """Assemble the labelled results of a scenario run (units in attributes);
    ``measures``: the cracking measures of the damage by mode
    (:func:`coupling.rigid.measures.cracking_measures`)."""
    mode_damage = measures["slab_damage_by_mode"]
    percent_slabs_cracked = measures["percent_slabs_cracked"]
    probability, region_area = measures["probability"], measures["cracked_area"]
    slab_cracking, slab_damage = measures["slab_cracking"], measures["slab_damage"]
    case = ["dynamic", "static"]
    ds = xr.Dataset(
        {
            "aggregate_force": (
                ("case", "station"),
                aggregate,
                {"units": "1", "long_name": "mean aggregate load / static load (eq. 5)"},
            ),
            "axle_force": (
                ("case", "axle", "station"),
                axle_force,
                {"units": "1", "long_name": "mean axle load / static axle load"},
            ),
            "fault_height": (
                ("year",),
                faults,
                {"units": "m", "long_name": "joint fault height at the end of the year"},
            ),
            "passes": (("year",), passes, {"units": "1", "long_name": "vehicle passes"}),
            "damage": (
                ("case", "year", "node"),
                damage,
                {
                    "units": "1",
                    "long_name": "cumulative Miner fatigue damage, bottom-up plus top-down",
                },
            ),
            "cracking_probability": (
                ("case", "year", "node"),
                probability,
                {
                    "units": "1",
                    "long_name": "probability of fatigue cracking (lognormal scatter of "
                    "fatigue life, bottom-up or top-down)",
                },
            ),
            "slab_cracking": (
                ("case", "year"),
                slab_cracking,
                {
                    "units": "percent",
                    "long_name": "area-weighted probability of cracking (the paper's figure 6)",
                },
            ),
            "slab_damage": (
                ("case", "year"),
                slab_damage,
                {"units": "1", "long_name": "area-weighted mean Miner damage"},
            ),
            "slab_damage_by_group": (
                ("case", "year", "group"),
                group_damage,
                {
                    "units": "1",
                    "long_name": "area-weighted mean Miner damage of each repetition group",
                },
            ),
            "percent_slabs_cracked": (
                ("case", "year"),
                percent_slabs_cracked,
                {
                    "units": "percent",
                    "long_name": "percent slabs cracked (MEPDG transfer of the critical node's "
                    "damage, bottom-up and top-down combined B + T - B T)",
                },
            ),
            "slab_damage_by_mode": (
                ("case", "year", "mode"),
                mode_damage,
                {
                    "units": "1",
                    "long_name": "area-weighted mean Miner damage, bottom-up and top-down",
                },
            ),
            "cracked_area": (
                ("case", "year", "region"),
                region_area,
                {"units": "m^2", "long_name": "expected cracked area by region"},
            ),
            "load_stress": (
                ("case", "mode", "node"),
                load_stress,
                {
                    "units": "Pa",
                    "long_name": "mean pass-maximum load stress, first year, bottom (bottom-up) "
                    "and top fibre (top-down)",
                },
            ),
            "node_area": (("node",), areas, {"units": "m^2"}),
        },
        coords={
            "case": case,
            "station": (
                "station",
                stations,
                {"units": "m", "long_name": "distance from the approach joint"},
            ),
            "axle": list(axle_names),
            "group": list(groups),
            "mode": list(MODES),
            "year": ("year", years, {"units": "year"}),
            "region": ("region", np.arange(1, region_area.shape[-1] + 1)),
            "node": np.arange(len(nodes["x"])),
            "x": (
                "node",
                np.asarray(nodes["x"]),
                {"units": "m", "long_name": "along travel from the approach joint"},
            ),
            "y": (
                "node",
                np.asarray(nodes["y"]),
                {"units": "m", "long_name": "from the outer slab edge"},
            ),
        },
        attrs=attrs,
    )
    return ds
