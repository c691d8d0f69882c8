"""Results as labelled arrays: saving (atomically) to netCDF, the summary and its text.

The figures are :mod:`coupling.outputs.figures`'s (imported here too)."""

from __future__ import annotations

import os
import tempfile
import textwrap
from pathlib import Path

import numpy as np
import xarray as xr

from coupling.outputs.display import DEFAULT_UNITS, Line, render, scenario_paragraph
from coupling.outputs.figures import (  # noqa: F401  (the plots' public home was here)
    plot_aggregate_force,
    plot_cracking_by_region,
    plot_cracking_growth,
    plot_damage_by_region,
    plot_damage_by_year,
    plot_slab_contact,
    save_plots,
)
from coupling.outputs.files import apply_user_mode
from coupling.outputs.provenance import cf_dataset
from dynapave.units import FT, INCH, to_si

DEGF_PER_IN = to_si("1 degF/in", "K/m", "gradient")

M_TO_IN = 1.0 / INCH
#: where the traffic share of each gradient bin comes from (:mod:`coupling.traffic.climate`)
HOURLY_TRAFFIC = {
    "levels": "climate.shares at each gradient level",
    "file": "hourly, truck_share column of climate.hourly_file",
    "traffic.hourly_shares": "hourly, traffic.hourly_shares met by the hourly gradients",
    "uniform": "hourly, uniform (1/24 each hour)",
}


def save_netcdf(ds: xr.Dataset, path: str | os.PathLike) -> Path:
    """Write ``ds`` to ``path`` through a temporary file in the same folder, then rename,
    so an interrupted run never leaves a half-written file in place of a good one."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        apply_user_mode(tmp)
        clean = cf_dataset(ds)  # CF-1.10 attributes, history, source, references
        for name in list(clean.attrs):
            if isinstance(clean.attrs[name], bool):
                clean.attrs[name] = int(clean.attrs[name])
        for name in clean.variables:  # CF 2.2: text as char arrays, not variable-length
            if clean[name].dtype.kind in "OUS":
                clean[name].encoding.update(dtype="S1")
        clean.to_netcdf(tmp, engine="h5netcdf")
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def summary(ds: xr.Dataset) -> dict:
    """Headline numbers of a scenario run, with units in the keys.

    The headline ratio is that of the area-weighted Miner damage (both cracking modes);
    each measure is given for the dynamic and the static (moving constant) load."""
    final = ds.isel(year=-1)

    def both(name):
        return float(final[name].sel(case="dynamic")), float(final[name].sel(case="static"))

    def ratio(dyn, sta):
        return dyn / sta if sta > 0 else np.inf

    dyn_damage, sta_damage = both("slab_damage")
    out = {
        "peak_normalised_aggregate_load": float(ds["aggregate_force"].sel(case="dynamic").max()),
        "peak_location_ft": float(
            ds["station"][int(np.argmax(ds["aggregate_force"].sel(case="dynamic").values))] / FT
        ),
        "dynamic_to_static_damage_ratio": ratio(dyn_damage, sta_damage),
        "slab_damage_dynamic": dyn_damage,
        "slab_damage_static": sta_damage,
    }
    if "slab_damage_by_mode" in ds:
        for mode in ds["mode"].values:
            by_mode = final["slab_damage_by_mode"].sel(mode=mode)
            dyn, sta = float(by_mode.sel(case="dynamic")), float(by_mode.sel(case="static"))
            out[f"slab_damage_{mode}_dynamic"] = dyn
            out[f"slab_damage_{mode}_static"] = sta
    dyn, sta = both("slab_cracking")
    out["slab_cracking_dynamic_percent"], out["slab_cracking_static_percent"] = dyn, sta
    if "percent_slabs_cracked" in ds:
        dyn, sta = both("percent_slabs_cracked")
        out["slabs_cracked_dynamic_percent"], out["slabs_cracked_static_percent"] = dyn, sta
    out["final_fault_height_in"] = float(final["fault_height"]) * M_TO_IN
    out["years"] = int(ds["year"][-1])
    # the traffic's spread over the lane and the day, the concrete's strength over the years
    for key in ("lateral_wander", "hourly_traffic", "strength_gain"):
        if key in ds.attrs:
            out[key] = str(ds.attrs[key])
    if "foundation" in ds.attrs:
        out["foundation"] = str(ds.attrs["foundation"])
    if "lift_off_fraction" in ds:  # tensionless: per gradient bin, the curled slab
        out["lift_off_percent_by_gradient_bin"] = [
            100 * float(v) for v in ds["lift_off_fraction"].values
        ]
        out["gradient_bins_degF_per_in"] = [float(g) / DEGF_PER_IN for g in ds["gradient"].values]
    return out


HEADLINE = (
    "Headline: the dynamic / static Miner damage ratio (first line). Miner's sum grows in "
    "proportion to the load repetitions and to a power of the stress, so its ratio "
    "measures the dynamic loads' extra fatigue at any traffic level. The percent slabs "
    "cracked is the MEPDG's S-shaped transfer of the critical node's damage: once that "
    "damage passes about 1 it nears 100 % for both loads and their difference vanishes "
    "(it saturates), so read it as a check against MEPDG, not as the comparison."
)


def summary_lines(s: dict) -> list[Line]:
    """The lines of a rigid or fleet run's summary (:func:`summary`), SI values with their
    kinds (:class:`coupling.outputs.display.Line`)."""
    years = s["years"]
    lines = [
        Line(
            "dynamic / static Miner damage ratio",
            s["dynamic_to_static_damage_ratio"],
            "ratio",
            f"area-weighted Miner sum after {years} years, bottom-up + top-down (headline)",
            ".3f",
        ),
        Line(
            "Miner damage, dynamic load",
            s["slab_damage_dynamic"],
            "ratio",
            f"static {s['slab_damage_static']:.4g}; area-weighted mean over the slab",
        ),
    ]
    for mode, label in (("bottom_up", "bottom-up"), ("top_down", "top-down")):
        if f"slab_damage_{mode}_dynamic" in s:
            lines.append(
                Line(
                    f"  {label} Miner damage, dynamic load",
                    s[f"slab_damage_{mode}_dynamic"],
                    "ratio",
                    f"static {s[f'slab_damage_{mode}_static']:.4g}",
                )
            )
    lines += [
        Line(
            "peak aggregate load / static load",
            s["peak_normalised_aggregate_load"],
            "ratio",
            "mean over the simulated slabs (eq. 5)",
            ".3f",
        ),
        Line(
            "  where the aggregate load peaks",
            s["peak_location_ft"] * FT,
            "length",
            "from the approach joint",
            ".2f",
        ),
        Line(
            "area-weighted probability of cracking, dynamic",
            s["slab_cracking_dynamic_percent"],
            "percent",
            f"static {s['slab_cracking_static_percent']:.2f} %; the paper's figure 6",
            ".2f",
        ),
    ]
    if "slabs_cracked_dynamic_percent" in s:
        lines.append(
            Line(
                "percent slabs cracked, bottom-up or top-down, dynamic",
                s["slabs_cracked_dynamic_percent"],
                "percent",
                f"static {s['slabs_cracked_static_percent']:.2f} %; MEPDG: B + T - B*T "
                "of the critical node (saturates)",
                ".2f",
            )
        )
    if "most_damaging_vehicle" in s:
        lines.append(
            Line(
                "most damaging fleet entry",
                s["most_damaging_vehicle"],
                "text",
            )
        )
        lines.append(
            Line(
                "  its share of the fleet's Miner damage",
                100 * s["most_damaging_vehicle_share"],
                "percent",
                "dynamic load, final year",
                ".1f",
            )
        )
    lines.append(
        Line("final joint fault height", s["final_fault_height_in"] * INCH, "thickness", "", ".3f")
    )
    lines.append(Line("service life analysed", years, "years", "", ".0f"))
    if "lateral_wander" in s:
        lines.append(Line("lateral wander", s["lateral_wander"], "text"))
    if "hourly_traffic" in s:
        source = HOURLY_TRAFFIC.get(s["hourly_traffic"], s["hourly_traffic"])
        lines.append(Line("share of traffic at each temperature gradient", source, "text"))
    if "strength_gain" in s:
        lines.append(Line("concrete strength with age", s["strength_gain"], "text"))
    if "foundation" in s:
        lines.append(
            Line("slab foundation", FOUNDATIONS.get(s["foundation"], s["foundation"]), "text")
        )
    if "lift_off_percent_by_gradient_bin" in s:
        bins = ", ".join(
            f"{lift:.0f} % at {g:+.2f} degF/in"
            for lift, g in zip(
                s["lift_off_percent_by_gradient_bin"], s["gradient_bins_degF_per_in"], strict=True
            )
        )
        lines.append(Line("  curled slab lifted off (no traffic)", bins, "text"))
    return lines


#: the summary's words for ``pavement.foundation``
FOUNDATIONS = {
    "tensionless": "tensionless Winkler springs (compression only, the slabs' weight on "
    "them): a curled slab lifts off",
    "full_contact": "Winkler springs in full contact (tension too: a curled slab is held "
    "down; the paper's)",
}


def format_summary(s: dict, units: str = DEFAULT_UNITS, scenario_toml: str | None = None) -> str:
    """The summary as text in ``units`` (``"us"`` or ``"si"``): the scenario in one
    paragraph (with ``scenario_toml``), one line per measure with its unit, the headline."""
    head = scenario_paragraph(scenario_toml, units) if scenario_toml else ""
    return render(
        summary_lines(s), units, head=textwrap.fill(head, 88), tail=textwrap.fill(HEADLINE, 88)
    )
