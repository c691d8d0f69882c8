"""The rigid and fleet runs' figures, each drawn from a result Dataset (or a saved
``results.nc``: ``xarray.load_dataset("results.nc")``) in the display units.

Every helper takes ``ds``, an optional ``ax`` and ``units`` (``"us"`` or ``"si"``,
:mod:`coupling.outputs.display`), labels its axes with units, titles the figure with
the scenario and keeps its legend outside the data (:mod:`coupling.outputs.style`).
:func:`save_plots` writes them all.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import xarray as xr

from coupling.outputs import style
from coupling.outputs.display import DEFAULT_UNITS, axis_label, convert, unit_label
from coupling.outputs.files import apply_user_mode

CASE_LABEL = {"dynamic": "moving dynamic load", "static": "moving constant (static) load"}


def _axes(ax):
    import matplotlib.pyplot as plt

    style.use()
    if ax is None:
        _, ax = plt.subplots(figsize=style.FIGURE_SIZE)
    return ax


def damage_by_region(ds: xr.Dataset) -> xr.DataArray:
    """Area-weighted mean Miner damage (bottom-up plus top-down) of each of the five
    slab regions, by case and year, from the node damage and tributary areas.

    Parameters
    ----------
    ds : xarray.Dataset
        A rigid or fleet result with ``damage`` (case, year, node), ``node_area``, ``x``.

    Returns
    -------
    xarray.DataArray
        (case, year, region), unitless.
    """
    from coupling.rigid.regions import region_fractions

    x = ds["x"].values
    weights = region_fractions(x, float(x.max()), ds.sizes["region"]) * ds["node_area"].values
    w = xr.DataArray(weights, dims=("region", "node"), coords={"region": ds["region"]})
    out = (ds["damage"] * w).sum("node") / w.sum("node")
    return out.transpose("case", "year", "region").assign_attrs(
        units="1", long_name="area-weighted mean Miner damage by slab region"
    )


def plot_aggregate_force(ds: xr.Dataset, ax=None, units: str = DEFAULT_UNITS):
    """Paper figure 3-5 kind: normalised aggregate load along the slab.

    Parameters
    ----------
    ds : xarray.Dataset
        A rigid run's results (``run_scenario(...).dataset`` or a loaded results.nc).
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new figure, 6.5 x 3.6 in).
    units : {"us", "si"}
        Display units of the distance axis (ft or m).

    Returns
    -------
    matplotlib.axes.Axes

    Examples
    --------
    >>> ds = xarray.load_dataset("dynapave-results/results.nc")  # doctest: +SKIP
    >>> dynapave.plot_aggregate_force(ds, units="si")  # doctest: +SKIP
    """
    ax = _axes(ax)
    x = convert(ds["station"].values, "length", units)
    for case in ds["case"].values:
        style_ = "-" if case == "dynamic" else "--"
        ax.plot(x, ds["aggregate_force"].sel(case=case), style_, label=CASE_LABEL[str(case)])
    ax.set_xlabel(axis_label("distance from the approach joint", "length", units))
    ax.set_ylabel("aggregate load / static load (-)")
    return style.finish(ax, ds)


def plot_cracking_growth(ds: xr.Dataset, ax=None, units: str = DEFAULT_UNITS):
    """Paper figure 6 kind: slab-average probability of fatigue cracking against age.

    Parameters
    ----------
    ds : xarray.Dataset
        A rigid run's results.
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new figure).
    units : {"us", "si"}
        Display units (percent either way).

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _axes(ax)
    for case in ds["case"].values:
        fmt = "-o" if case == "dynamic" else "--s"
        ax.plot(ds["year"], ds["slab_cracking"].sel(case=case), fmt, ms=3,
                label=CASE_LABEL[str(case)])  # fmt: skip
    ax.set_xlabel("pavement age (years)")
    ax.set_ylabel(axis_label("area-weighted probability of cracking", "percent", units))
    return style.finish(ax, ds)


def plot_cracking_by_region(ds: xr.Dataset, ax=None, units: str = DEFAULT_UNITS):
    """Paper figure 7 kind: expected cracked area by slab region at the final year.

    Parameters
    ----------
    ds : xarray.Dataset
        A rigid run's results.
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new figure).
    units : {"us", "si"}
        Display units of the area (ft^2 or m^2).

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _axes(ax)
    regions = ds["region"].values
    width = 0.38
    final = convert(ds["cracked_area"].isel(year=-1), "area", units)
    for i, case in enumerate(ds["case"].values):
        ax.bar(regions + (i - 0.5) * width, final.sel(case=case), width,
               label=CASE_LABEL[str(case)])  # fmt: skip
    ax.set_xticks(regions)
    ax.set_xlabel("slab region (1 = approach joint, 5 = leave joint)")
    years = int(ds["year"][-1])
    ax.set_ylabel(axis_label(f"cracked area after {years} years", "area", units))
    ax.grid(False, axis="x")
    return style.finish(ax, ds)


def plot_damage_by_region(ds: xr.Dataset, ax=None, units: str = DEFAULT_UNITS):
    """Final-year Miner damage (area-weighted, both modes) of each slab region.

    Parameters
    ----------
    ds : xarray.Dataset
        A rigid or fleet run's results (:func:`damage_by_region`).
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new figure).
    units : {"us", "si"}
        Display units (Miner damage is unitless either way).

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _axes(ax)
    final = damage_by_region(ds).isel(year=-1)
    regions = ds["region"].values
    width = 0.38
    for i, case in enumerate(ds["case"].values):
        ax.bar(regions + (i - 0.5) * width, final.sel(case=case), width,
               label=CASE_LABEL[str(case)])  # fmt: skip
    ax.set_xticks(regions)
    ax.set_xlabel("slab region (1 = approach joint, 5 = leave joint)")
    ax.set_ylabel(f"Miner damage after {int(ds['year'][-1])} years (-)")
    ax.grid(False, axis="x")
    return style.finish(ax, ds)


def plot_damage_by_year(ds: xr.Dataset, ax=None, units: str = DEFAULT_UNITS):
    """The headline: slab-average Miner damage against age, by cracking mode.

    Parameters
    ----------
    ds : xarray.Dataset
        A rigid or fleet run's results (``slab_damage_by_mode``, else ``slab_damage``).
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new figure).
    units : {"us", "si"}
        Display units (Miner damage is unitless either way).

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _axes(ax)
    years = ds["year"].values
    for case in ds["case"].values:
        line = "-" if case == "dynamic" else "--"
        ax.plot(years, ds["slab_damage"].sel(case=case), line + "o", ms=3,
                label=f"{CASE_LABEL[str(case)]}, both modes")  # fmt: skip
        if "slab_damage_by_mode" in ds:
            for mode, mark in zip(ds["mode"].values, ("^", "v"), strict=False):
                label = f"{CASE_LABEL[str(case)]}, {str(mode).replace('_', '-')}"
                by_mode = ds["slab_damage_by_mode"].sel(case=case, mode=mode)
                ax.plot(years, by_mode, line + mark, ms=3, alpha=0.6, label=label)
    ax.set_xlabel("pavement age (years)")
    ax.set_ylabel("area-weighted Miner damage (-)")
    return style.finish(ax, ds)


def plot_slab_contact(ds: xr.Dataset, ax=None, units: str = DEFAULT_UNITS):
    """Where the curled slab lifts off its tensionless foundation, per gradient bin.

    Parameters
    ----------
    ds : xarray.Dataset
        A rigid run's results on a tensionless foundation (``curled_deflection``,
        ``lift_off_fraction`` and ``gradient`` per ``gradient_bin``).
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new figure).
    units : {"us", "si"}
        Display units of the slab's plan and the gradients.

    Returns
    -------
    matplotlib.axes.Axes
        The slab's plan with each bin's lifted area (no traffic) outlined and shaded.
    """
    import numpy as np

    ax = _axes(ax)
    x = convert(ds["x"].values, "length", units)
    y = convert(ds["y"].values, "length", units)
    nx = np.unique(ds["x"].values).size
    X, Y = x.reshape(nx, -1), y.reshape(nx, -1)
    colours = ax._get_lines.get_next_color
    for b in range(ds.sizes["gradient_bin"]):
        w = ds["curled_deflection"].isel(gradient_bin=b).values.reshape(nx, -1)
        lifted = float(ds["lift_off_fraction"].isel(gradient_bin=b))
        g = convert(float(ds["gradient"].isel(gradient_bin=b)), "gradient", units)
        colour = colours()
        label = f"{g:+.2f} {unit_label('gradient', units)}: {100 * lifted:.0f} % lifted"
        if (w < 0).any():
            ax.contourf(X, Y, (w < 0).astype(float), levels=[0.5, 1.5], colors=[colour], alpha=0.15)
            ax.contour(X, Y, w, levels=[0.0], colors=[colour], linewidths=1.2)
        ax.plot([], [], color=colour, label=label)
    ax.set_xlabel(axis_label("along travel from the approach joint", "length", units))
    ax.set_ylabel(axis_label("from the outer edge", "length", units))
    ax.set_aspect("equal")
    ax.grid(False)
    return style.finish(ax, ds, legend_title="gradient bin (curl and self-weight, no traffic)")


def _save(fig, path: Path, fmt: str) -> Path:
    fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix="." + fmt, dir=path.parent)
    os.close(fd)
    try:
        apply_user_mode(tmp)
        fig.savefig(tmp, format=fmt, dpi=style.MIN_DPI, bbox_inches="tight")
        os.replace(tmp, path)
    finally:
        Path(tmp).unlink(missing_ok=True)
    return path


def save_plots(
    ds: xr.Dataset, out_dir: str | os.PathLike, units: str = DEFAULT_UNITS,
    figure_format: str = "png",
) -> list[Path]:  # fmt: skip
    """Write every figure of a rigid or fleet run into ``out_dir``.

    Parameters
    ----------
    ds : xarray.Dataset
        The run's results.
    out_dir : str or path
        The folder (made if missing).
    units : {"us", "si"}
        Display units.
    figure_format : {"png", "pdf", "svg"}
        File format (PNG at 150 dpi; PDF and SVG are vector).

    Returns
    -------
    list of pathlib.Path
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    style.check_format(figure_format)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    helpers = [
        ("aggregate_force", plot_aggregate_force),
        ("cracking_growth", plot_cracking_growth),
        ("cracking_by_region", plot_cracking_by_region),
        ("damage_by_year", plot_damage_by_year),
        ("damage_by_region", plot_damage_by_region),
    ]
    if "curled_deflection" in ds:  # a tensionless foundation: where the slab lifts off
        helpers.append(("slab_contact", plot_slab_contact))
    if "slab_damage_by_vehicle" in ds:  # a fleet: damage shares by truck and axle group
        from coupling.traffic.fleet_results import plot_damage_share

        helpers.append(
            ("damage_share", lambda d, ax, units: style.finish(plot_damage_share(d, ax=ax), d))
        )
    paths = []
    for name, fn in helpers:
        style.use()
        fig, ax = plt.subplots(figsize=style.FIGURE_SIZE)
        fn(ds, ax=ax, units=units)
        paths.append(_save(fig, out / f"{name}.{figure_format}", figure_format))
        plt.close(fig)
    return paths


__all__ = [
    "damage_by_region",
    "plot_aggregate_force",
    "plot_cracking_by_region",
    "plot_cracking_growth",
    "plot_damage_by_region",
    "plot_damage_by_year",
    "plot_slab_contact",
    "save_plots",
]
