"""The tensionless foundation's effect on a slab model, computed on a coarser mesh.

The contact states of a moving axle group (:mod:`pavement.rigid.contact_states`: one
contact problem per position, gradient level and group) cost too much on the analysis
mesh (0.1 m elements: 7-8 minutes of CPU for the base case). What lift-off changes is
smooth, though: the support under the curled slab and far from the tires. So the
difference it makes is computed on a coarse mesh (:data:`COARSE_ELEMENT_SIZE`), as the
coarse tensionless solution minus the coarse full-contact one, and added to the fine
full-contact responses, which are exact and linear (the influence functions and the
curling stress)::

    state(p)   = fine full contact(p) + [coarse tensionless(p) - coarse full contact(p)]
    tangent(p) = fine influence(p)    + [coarse tensionless'(p) - coarse full contact'(p)]

for the group at its static loads at position p and the tangent per N of each axle's
load. The coarse models have the fine one's inputs and its calibrated joint stiffness
(the same joints; the tire patches are the fine model's rectangles, integrated exactly on
any mesh). The differences are interpolated to the fine nodes bilinearly and, with
``stride``, linearly between every ``stride``-th position. With full contact at every
point both differences vanish (the coarse problems are the same linear problem).

The error against the contact solution on the fine mesh is printed by
``benchmarks/bench_slab_contact.py --treatment`` (ARCHITECTURE.md, "Slabs that lift off").
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import xarray as xr

from dynapave.units import to_si

from .cache import cached
from .contact_states import axle_spec, group_states

__all__ = ["COARSE_ELEMENT_SIZE", "coarse_models", "group_correction", "node_interpolation"]

#: element size (m) of the meshes the lift-off correction is computed on
COARSE_ELEMENT_SIZE = 0.3

_COMPONENTS = ("deflection", "stress_bottom_xx", "stress_bottom_yy", "stress_bottom_xy")


def coarse_models(slab, element_size: float = COARSE_ELEMENT_SIZE):
    """``(tensionless, full_contact)``: the slab model's inputs on the coarse mesh, with
    its calibrated joint stiffness (kept on ``slab``)."""
    memo = slab.__dict__.setdefault("_coarse_models", {})
    if element_size not in memo:
        from .slab import SlabModel

        inputs = dict(
            joint_spacing=slab.joint_spacing,
            lane_width=slab.lane_width,
            thickness=slab.thickness,
            elastic_modulus=slab.elastic_modulus,
            poisson_ratio=slab.poisson_ratio,
            foundation_k=slab.foundation_k,
            modulus_of_rupture=slab.modulus_of_rupture,
            density=slab.density,
            joint_stiffness=slab.joint_stiffness,
            thermal_expansion=slab.thermal_expansion,
            n_slabs=slab.n_slabs,
            element_size=element_size,
            unit_weight=slab.unit_weight,
        )
        memo[element_size] = tuple(
            SlabModel(**inputs, foundation=f) for f in ("tensionless", "full_contact")
        )
    return memo[element_size]


def node_interpolation(coarse, fine) -> sp.csr_matrix:
    """Bilinear interpolation (n_fine_nodes, n_coarse_nodes) from the coarse model's node
    values to the fine model's nodes (both in the results' node order: x outer, y inner)."""
    xs, ys = coarse._grid()
    fx, fy = fine.node_coordinates()
    ix = np.clip(np.searchsorted(xs, fx, side="right") - 1, 0, xs.size - 2)
    iy = np.clip(np.searchsorted(ys, fy, side="right") - 1, 0, ys.size - 2)
    tx = (fx - xs[ix]) / (xs[ix + 1] - xs[ix])
    ty = (fy - ys[iy]) / (ys[iy + 1] - ys[iy])
    rows = np.repeat(np.arange(fx.size), 4)
    cols = np.stack(
        [
            ix * ys.size + iy,
            ix * ys.size + iy + 1,
            (ix + 1) * ys.size + iy,
            (ix + 1) * ys.size + iy + 1,
        ]
    ).T.ravel()
    vals = np.stack([(1 - tx) * (1 - ty), (1 - tx) * ty, tx * (1 - ty), tx * ty]).T.ravel()
    return sp.csr_matrix((vals, (rows, cols)), shape=(fx.size, xs.size * ys.size))


def _position_interpolation(n: int, stride: int) -> tuple[np.ndarray, sp.csr_matrix]:
    """The positions solved (every ``stride``-th and the last) and the linear
    interpolation (n, n_solved) from them to all ``n`` uniform positions."""
    solved = np.unique(np.r_[np.arange(0, n, stride), n - 1])
    i = np.clip(np.searchsorted(solved, np.arange(n), side="right") - 1, 0, max(solved.size - 2, 0))
    if solved.size == 1:
        return solved, sp.csr_matrix(np.ones((n, 1)))
    t = (np.arange(n) - solved[i]) / (solved[i + 1] - solved[i])
    rows = np.repeat(np.arange(n), 2)
    cols = np.stack([i, i + 1]).T.ravel()
    vals = np.stack([1 - t, t]).T.ravel()
    return solved, sp.csr_matrix((vals, (rows, cols)), shape=(n, solved.size))


def group_correction(
    slab,
    positions,
    axles,
    gradient,
    *,
    stride: int = 1,
    element_size=COARSE_ELEMENT_SIZE,
    components=None,
    cache_dir=None,
) -> xr.Dataset:
    """What the tensionless foundation adds to the full-contact responses of an axle group.

    Parameters
    ----------
    slab : SlabModel
        The analysis model (its foundation setting is not used: the correction is that of
        a tensionless foundation with the slab's ``unit_weight``).
    positions : road positions of the group (m, uniform steps when ``stride > 1``).
    axles : as :func:`pavement.rigid.contact_states.group_contact_influence` (``offset``,
        static ``load`` and tire arguments per axle).
    gradient : linear temperature gradient (K/m), built-in curl included.
    stride : the contact problems are solved at every ``stride``-th position (and the
        last), linearly interpolated between.
    element_size : of the coarse meshes (m).
    components : the responses whose ``static_`` and ``tangent_`` arrays are wanted (default
        all four; the ``curled_`` ones are always given): only these are interpolated to
        the slab's nodes and positions (the cache holds all four).

    Returns
    -------
    xarray.Dataset on the slab's nodes: ``static_<component>`` (("position", "node"): of
    the whole response with the group at its static loads, curl and weight included),
    ``tangent_<component>`` (("axle", "position", "node"), per N of each axle's load),
    ``curled_<component>`` (("node",): curl and weight alone), for deflection (m) and the
    bottom-fibre stresses xx, yy, xy (Pa); ``contact_fraction`` (("position",)) and the
    attribute ``curled_contact_fraction`` of the coarse tensionless solution.
    """
    g = to_si(gradient, "K/m", "gradient")
    positions = np.atleast_1d(np.asarray([to_si(p, "m", "positions") for p in np.ravel(positions)]))
    specs = [axle_spec(slab, a) for a in axles]
    rects = [slab.tire_rectangles(positions + off, **tires) for off, _, tires in specs]
    key = slab._cache_key(
        "contact_correction_coarse",
        positions=positions.tolist(),
        axles=[[off, load, sorted(t.items())] for off, load, t in specs],
        rects=[r.tolist() for r in rects],
        gradient=g,
        unit_weight=slab.unit_weight,
        stride=int(stride),
        coarse_element_size=float(element_size),
    )

    def compute():
        return _coarse_correction(slab, positions, specs, rects, g, int(stride), element_size)

    # kept on the coarse nodes and the solved positions (a 25th of the fine arrays' size)
    wanted = _COMPONENTS if components is None else tuple(components)
    unknown = sorted(set(wanted) - set(_COMPONENTS))
    if unknown:
        raise ValueError(f"components = {unknown}: not among {list(_COMPONENTS)}")
    return _on_fine(slab, cached(key, compute, cache_dir), positions.size, wanted)


def _coarse_correction(slab, positions, specs, rects, g, stride, element_size):
    """The differences on the coarse nodes at the solved positions."""
    tensionless, full = coarse_models(slab, element_size)
    solved, _ = _position_interpolation(positions.size, max(stride, 1))
    sub = [r[np.isin(r[:, 5], solved)] for r in rects]
    renumber = np.full(positions.size, -1)
    renumber[solved] = np.arange(solved.size)
    for r in sub:
        r[:, 5] = renumber[r[:, 5].astype(int)]
    states = [group_states(m, positions[solved], specs, sub, g) for m in (tensionless, full)]
    curled = [
        group_states(m, positions[:1], specs, [r[:0] for r in sub], g) for m in (tensionless, full)
    ]
    ds = xr.Dataset()
    for name in _COMPONENTS:
        unit = "m" if name == "deflection" else "Pa"
        diff = states[0][name].values - states[1][name].values  # (solved, coarse node)
        ds[f"static_{name}"] = (("solved", "coarse_node"), diff, {"units": unit})
        t = states[0][f"tangent_{name}"].values - states[1][f"tangent_{name}"].values
        ds[f"tangent_{name}"] = (("axle", "solved", "coarse_node"), t, {"units": f"{unit}/N"})
        c = curled[0][name].values[0] - curled[1][name].values[0]
        ds[f"curled_{name}"] = (("coarse_node",), c, {"units": unit})
    ds["contact_fraction"] = ("solved", states[0].contact_fraction.values, {"units": "1"})
    ds = ds.assign_coords(position=("position", positions, {"units": "m"}))
    ds.attrs.update(
        slab._attrs(),
        unit_weight_N_per_m3=slab.unit_weight,
        gradient_K_per_m=g,
        coarse_element_size_m=element_size,
        stride=stride,
        curled_contact_fraction=float(curled[0].contact_fraction.values[0]),
    )
    return ds


def _on_fine(slab, coarse: xr.Dataset, n_positions: int, components) -> xr.Dataset:
    """The coarse differences on the slab's nodes (bilinear) and at every position
    (linear between the solved ones): the curled state of every response, the static
    states and tangents of ``components``."""
    _, along = _position_interpolation(n_positions, int(coarse.attrs["stride"]))
    from .slab import SlabModel

    # the coarse mesh's nodes only (a model never built: reading a cached correction
    # needs neither FE model, nor the fine model's calibrated joint stiffness)
    mesh = SlabModel(
        joint_spacing=slab.joint_spacing,
        lane_width=slab.lane_width,
        element_size=float(coarse.attrs["coarse_element_size_m"]),
    )
    to_fine = node_interpolation(mesh, slab)
    ds = xr.Dataset(coords=slab._node_coords())
    for name in _COMPONENTS:
        c = coarse[f"curled_{name}"]
        ds[f"curled_{name}"] = (("node",), to_fine @ c.values, c.attrs)
        if name not in components:
            continue
        static = coarse[f"static_{name}"]
        ds[f"static_{name}"] = (
            ("position", "node"),
            along @ (to_fine @ static.values.T).T,
            static.attrs,
        )
        t = coarse[f"tangent_{name}"]
        ds[f"tangent_{name}"] = (
            ("axle", "position", "node"),
            np.stack([along @ (to_fine @ ta.T).T for ta in t.values]),
            t.attrs,
        )
    ds["contact_fraction"] = ("position", along @ coarse.contact_fraction.values, {"units": "1"})
    ds = ds.assign_coords(position=coarse.position)
    ds.attrs.update(coarse.attrs)
    return ds
