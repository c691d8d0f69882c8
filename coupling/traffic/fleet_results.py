"""A fleet's results: the scenario Dataset plus damage and cracking by fleet entry, axle
group and load level (dimensions ``vehicle``, ``group``, ``load_bin``), the summary's
most damaging entry and the plot of damage shares."""

from __future__ import annotations

import numpy as np
import xarray as xr

from coupling.rigid.contact_passes import with_foundation
from coupling.rigid.measures import cracking_measures
from coupling.rigid.one_pass import aggregate_force
from coupling.rigid.pipeline import MODES, build_dataset
from coupling.shared import limits
from coupling.shared.fault_levels import interpolate_forces
from pavement.damage import area_weighted_mean


def vehicle_labels(entries) -> list[str]:
    """One label per fleet entry: its truck type, numbered where a type repeats."""
    kinds = [e.type for e in entries]
    return [
        k if kinds.count(k) == 1 else f"{k}_{kinds[:i].count(k) + 1}" for i, k in enumerate(kinds)
    ]


def stacked(life: dict):
    """A variant's service life as arrays: damage (case, year, mode, node), load stress
    (case, mode, node) and damage by group (case, year, group, node)."""
    damage = np.stack([life[m][0] for m in MODES], axis=2)
    stress = np.stack([life[m][1] for m in MODES], axis=1)
    groups = sum(life[m][0][:, :, None, :] if life[m][2] is None else life[m][2] for m in MODES)
    return damage, stress, groups


def fleet_dataset(fp, forces: list, lives: list) -> xr.Dataset:
    """The Dataset of a :class:`coupling.traffic.fleet.FleetPipeline` run: the scenario's variables
    for the whole fleet (damage summed over the trucks, each weighted by its load
    spectrum; the aggregate force and axle forces of the first truck at its first load),
    and by fleet entry, axle group and spectrum load bin."""
    case, variants = fp.case, fp.variants
    first = variants[0].pipeline
    names = fp.group_names()
    per = [stacked(life) for life in lives]
    n_entries = len(fp.entries)
    shape = per[0][0].shape  # (case, year, mode, node)
    entry_damage = np.zeros((n_entries, *shape))
    entry_groups = np.zeros((n_entries, shape[0], shape[1], len(names), shape[3]))
    for v, (damage, _, groups) in zip(variants, per, strict=True):
        w = fp.weight(v)
        entry_damage[v.entry] += w * damage
        idx = [names.index(g) for g in v.pipeline.groups.names]
        entry_groups[v.entry][:, :, idx] += w * groups
    damage_by_mode = entry_damage[0] if n_entries == 1 else entry_damage.sum(axis=0)
    load_stress = np.max([p[1] for p in per], axis=0)
    pv = case.pavement
    base = interpolate_forces(first.levels, forces[0], pv.fault_height)
    kw = dict(skip_slabs=case.analysis.transient_slabs)
    stations, agg_dyn, axle_dyn, _ = aggregate_force(base, first.joints, pv.joint_spacing, **kw)
    _, agg_sta, axle_sta, _ = aggregate_force(
        base.as_static(), first.joints, pv.joint_spacing, **kw
    )
    areas = first.areas
    m = cracking_measures(damage_by_mode, areas, first.fractions, case.slab.cracking_laws)
    ds = build_dataset(
        groups=names,
        measures=m,
        group_damage=area_weighted_mean(entry_groups.sum(axis=0), areas),
        stations=stations,
        aggregate=np.stack([agg_dyn, agg_sta]),
        axle_force=np.stack([axle_dyn, axle_sta]),
        axle_names=base.names,
        years=np.arange(1, case.traffic.years + 1),
        faults=fp.faults,
        passes=fp.passes,
        damage=damage_by_mode.sum(axis=2),
        load_stress=load_stress,
        nodes=first.nodes,
        areas=areas,
        attrs={
            **case.attrs(),
            **limits.describe_case(case, fp.levels, fp.faults),
            **case.slab.strength_attrs(case.traffic.years),
        },
    )
    gradients = case.slab.climate().gradients + case.slab.built_in_gradient
    ds = with_foundation(ds, first.contact, gradients)  # the curled slab: any truck's
    by_entry = cracking_measures(entry_damage, areas, first.fractions, case.slab.cracking_laws)
    labels = vehicle_labels(fp.entries)
    # damage by spectrum bin: each bin's frequency times its interpolation weights over
    # the simulated loads, applied to each simulated load's (unweighted) damage
    level_damage = [area_weighted_mean(p[0].sum(axis=2), areas) for p in per]  # (case, year)
    n_bins = max(b.shape[0] for b in fp.bin_weights)
    by_load = np.full((shape[0], shape[1], n_entries, n_bins), np.nan)
    loads = np.full((n_entries, n_bins), np.nan)
    freqs = np.full((n_entries, n_bins), np.nan)
    for e, entry in enumerate(fp.entries):
        mine = [level_damage[i] for i, v in enumerate(variants) if v.entry == e]
        bins = fp.bin_weights[e]
        by_load[:, :, e, : bins.shape[0]] = np.einsum("bl,lcy->cyb", bins, np.stack(mine))
        if entry.spectrum is not None:
            loads[e, : bins.shape[0]] = entry.spectrum.loads
            freqs[e, : bins.shape[0]] = entry.spectrum.frequencies
        else:
            freqs[e, 0] = 1.0
    basis = [e.spectrum.basis if e.spectrum is not None else "static" for e in fp.entries]
    return ds.assign(
        slab_damage_by_vehicle=(
            ("case", "year", "vehicle", "group"),
            np.moveaxis(area_weighted_mean(entry_groups, areas), 0, 2),
            {"units": "1", "long_name": "area-weighted mean Miner damage by fleet entry and "
             "repetition group (bottom-up plus top-down)"},
        ),
        slab_cracking_by_vehicle=(
            ("case", "year", "vehicle"),
            np.moveaxis(by_entry["slab_cracking"], 0, 2),
            {"units": "percent", "long_name": "area-weighted probability of cracking from "
             "each fleet entry's damage alone"},
        ),
        percent_slabs_cracked_by_vehicle=(
            ("case", "year", "vehicle"),
            np.moveaxis(by_entry["percent_slabs_cracked"], 0, 2),
            {"units": "percent", "long_name": "percent slabs cracked (MEPDG) from each "
             "fleet entry's damage alone"},
        ),
        slab_damage_by_load=(
            ("case", "year", "vehicle", "load_bin"),
            by_load,
            {"units": "1", "long_name": "area-weighted mean Miner damage by fleet entry and "
             "load spectrum bin (NaN past an entry's last bin)"},
        ),
    ).assign_coords(
        vehicle=labels,
        vehicle_type=("vehicle", [e.type for e in fp.entries]),
        fleet_share=("vehicle", [e.share for e in fp.entries], {"units": "1"}),
        load_basis=("vehicle", basis),
        load=(("vehicle", "load_bin"), loads, {"units": "N", "long_name": "load of the bin "
              "(gross weight or axle group load, see load_basis)"}),
        load_frequency=(("vehicle", "load_bin"), freqs, {"units": "1"}),
    )  # fmt: skip


def fleet_summary(ds: xr.Dataset) -> dict:
    """The most damaging fleet entry (final year, dynamic load) and every entry's share
    of the fleet's damage, dynamic and static."""
    if "slab_damage_by_vehicle" not in ds:
        return {}
    final = ds["slab_damage_by_vehicle"].isel(year=-1).sum("group")
    out = {}
    for case in ("dynamic", "static"):
        d = final.sel(case=case)
        total = float(d.sum())
        for label, x in zip(ds["vehicle"].values, d.values, strict=True):
            out[f"damage_share_{label}_{case}"] = float(x) / total if total > 0 else np.nan
    dyn = final.sel(case="dynamic")
    worst = str(ds["vehicle"].values[int(np.argmax(dyn.values))])
    out["most_damaging_vehicle"] = worst
    out["most_damaging_vehicle_share"] = out[f"damage_share_{worst}_dynamic"]
    return out


def plot_damage_share(ds: xr.Dataset, ax=None):
    """Share of the fleet's final-year damage by fleet entry, stacked by axle group,
    dynamic and static load side by side.

    Parameters
    ----------
    ds : xarray.Dataset
        The results of a fleet run (``traffic.fleet``).
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new figure, 6 x 3.5 in).

    Returns
    -------
    matplotlib.axes.Axes

    Examples
    --------
    >>> res = dynapave.run_scenario(fleet)  # doctest: +SKIP
    >>> dynapave.plot_damage_share(res.dataset)  # doctest: +SKIP
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(6, 3.5))
    final = ds["slab_damage_by_vehicle"].isel(year=-1)
    vehicles = list(ds["vehicle"].values)
    x = np.arange(len(vehicles))
    width = 0.38
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for c, case in enumerate(("dynamic", "static")):
        d = final.sel(case=case)
        share = 100.0 * d / float(d.sum())
        bottom = np.zeros(len(vehicles))
        for g, group in enumerate(ds["group"].values):
            part = share.sel(group=group).values
            ax.bar(
                x + (c - 0.5) * width, part, width, bottom=bottom,
                color=colours[g % len(colours)], hatch="//" if case == "static" else None,
                edgecolor="white", label=group if c == 0 else None,
            )  # fmt: skip
            bottom += part
    ax.set_xticks(x, [f"{v}\n(dynamic | static)" for v in vehicles])
    ax.set_ylabel(f"share of damage after {int(ds['year'][-1])} years (%)")
    ax.grid(alpha=0.3, axis="y")
    ax.legend(title="axle group", loc="upper left", bbox_to_anchor=(1.0, 1.0))
    return ax
