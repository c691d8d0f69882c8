"""Contact states of a row of slabs on its foundation, and their data for moving loads.

With the tensionless foundation (``SlabModel(foundation="tensionless")``) superposition of
unit-load influence functions no longer holds. Per temperature gradient and axle group:

- :func:`curled_state`: the slabs under self-weight and curl alone (deflection shape,
  stresses, contact area);
- :func:`group_contact_influence`: at each position of the group, the contact solution
  with every axle at its static load, and the tangent of the responses with respect to
  each axle's load (for the fixed contact set the response is affine in the loads, so the
  tangent is the solve with that set's stiffness: :mod:`pavement.rigid.contact`).

A dynamic pass is then ``R(p) + sum_a T_a(p) (F_a - F_a,static)`` at the group position
p (the group's static state ``R`` already holds curl and weight): exact while the contact
set stays the static one's, first order in the load change otherwise (the error at
0.7 and 1.3 times the static loads is printed by ``benchmarks/bench_slab_contact.py``).
Groups are solved one at a time (one group is one load repetition).

The positions are solved in order, each from an estimate extrapolated from the last four
(cubic in the position: its contact set is right in all but 0-9 of 163,000 points at
0.1 m steps) by :class:`pavement.rigid.contact_pcg.ReferenceContact`: conjugate gradients
preconditioned with the banded Cholesky factor of the predicted set, one factorisation
per position, the curled state's stiffness as the base of the products. The curled
solution (and that preconditioner) is kept on the row per gradient level, shared by the
level's curled state and its groups. Same converged sets as the direct solver of
:mod:`pavement.rigid.contact`, stresses and tangents within about 1e-11 of the largest
(``benchmarks/bench_slab_contact.py`` compares them in one run).

With ``foundation="full_contact"`` the same functions solve the linear problem (no
self-weight, as the full-contact model leaves it out): the state is the thermal stress
plus the static loads times the influence functions, and the tangents are the influence
functions. Results are cached on disk like the influence functions
(:mod:`pavement.rigid.cache`), the key holding the foundation and the unit weight.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import xarray as xr

from dynapave.units import to_si

from .blas_threads import one_blas_thread
from .cache import cached
from .contact import ContactRow
from .contact_pcg import ReferenceContact

__all__ = ["contact_by_level", "contact_row", "curled_state", "group_contact_influence"]

_COMPONENTS = ("deflection", "stress_bottom_xx", "stress_bottom_yy", "stress_bottom_xy")


def contact_row(slab) -> ContactRow:
    """The slab model's :class:`~pavement.rigid.contact.ContactRow` (built once)."""
    row = slab.__dict__.get("_contact_row")
    if row is None:
        with one_blas_thread():
            row = ContactRow(slab, tensionless=slab.foundation == "tensionless")
        slab.__dict__["_contact_row"] = row
    return row


def _state_load(slab, row, g):
    f = row.thermal_load(g)
    if slab.foundation == "tensionless":
        f = f + row.weight_load(slab.unit_weight)
    return f


def _free_stress(slab, g):
    """The restrained thermal stress (Pa, bottom fibre) removed from the plate stress."""
    return (
        slab.elastic_modulus
        * slab.thermal_expansion
        * g
        * slab.thickness
        / (2 * (1 - slab.poisson_ratio))
    )


def _responses(slab, row, u, g=None):
    """(w, sxx, syy, sxy) of the middle slab, each (n_nodes, m), from row dofs (n, m)."""
    w, sxx, syy, sxy = slab._responses(row.middle(u.reshape(u.shape[0], -1)))
    if g is not None:
        free = _free_stress(slab, g)
        sxx, syy = sxx + free, syy + free
    return w, sxx, syy, sxy


def _curled_solution(row, f0, g):
    """The row's curled solution under f0 at gradient g (kept on the row per gradient:
    the curled state and every group at that level start from it)."""
    memo = row.__dict__.setdefault("_curled", {})
    if g not in memo:
        sol = row.solve(f0, np.zeros(len(row.spring), bool), label=f" at gradient {g:.4g} K/m")
        memo[g] = dataclasses.replace(sol, factor=None)  # not its factor (100 MB)
    return memo[g]


def _reference(row, g, curled):
    """The preconditioner of the group states at gradient g (the latest level's kept)."""
    kept = row.__dict__.get("_reference")
    if kept is None or kept[0] != g:
        kept = (g, ReferenceContact(row, curled.lifted))
        row.__dict__["_reference"] = None  # release the previous level's factor first
        row.__dict__["_reference"] = kept
    return kept[1]


def _key_extra(slab, g):
    return {"foundation": slab.foundation, "unit_weight": slab.unit_weight, "gradient": g}


def curled_state(slab, gradient="0 degF/in", *, cache_dir=None) -> xr.Dataset:
    """The row of slabs under curl (and self-weight when tensionless), no traffic.

    ``gradient``: linear temperature gradient (K/m, top warmer positive; include any
    built-in curl as its equivalent gradient). Returns a Dataset: ``deflection``,
    ``stress_bottom_xx``/``yy``/``xy``, ``max_principal_bottom`` (dims ("node",), m and
    Pa: the analysed slab), ``in_contact`` (node, 1 where the node presses on the
    foundation), ``deflection_row`` (("slab", "node"): every slab of the row, m),
    ``contact_fraction`` (("slab",): area fraction in contact) and attributes
    ``contact_fraction`` (analysed slab), ``iterations``, ``residual``.
    """
    g = to_si(gradient, "K/m", "gradient")
    key = slab._cache_key("contact_curled", **_key_extra(slab, g))

    def compute():
        row = contact_row(slab)
        with one_blas_thread():
            sol = _curled_solution(row, _state_load(slab, row, g), g)
            w, sxx, syy, sxy = (a[:, 0] for a in _responses(slab, row, sol.u, g))
        ds = slab._dataset(w, sxx, syy, sxy, dims=("node",), per_newton=False)
        W = slab.ops[0]
        u = sol.u.reshape(row.ns, row.nd)
        ds["deflection_row"] = (("slab", "node"), np.stack([W @ x for x in u]), {"units": "m"})
        ds["in_contact"] = ("node", (w >= 0.0).astype(np.int8), {"long_name": "w >= 0"})
        frac = [row.contact_fraction(sol.lifted, s) for s in range(row.ns)]
        ds["contact_fraction"] = ("slab", np.array(frac), {"units": "1"})
        ds.attrs.update(
            slab._attrs(),
            foundation=slab.foundation,
            unit_weight_N_per_m3=slab.unit_weight,
            gradient_K_per_m=g,
            contact_fraction=frac[row.ns // 2],
            iterations=sol.iterations,
            residual=sol.residual,
        )
        return ds

    return cached(key, compute, cache_dir)


def contact_by_level(slab, gradients, *, cache_dir=None) -> xr.Dataset:
    """Contact area and curled shape of the analysed slab at each gradient level.

    ``gradients``: the levels (K/m, built-in curl included). Returns a Dataset with
    ``contact_fraction`` (("level",): area fraction in contact; 1 - the lift-off
    fraction), ``lift_off_fraction`` (("level",)), ``deflection`` (("level", "node"), m)
    and the coordinate ``gradient`` (("level",), K/m); each level from
    :func:`curled_state` (cached).
    """
    g = np.array(
        [to_si(x, "K/m", "gradients") for x in np.ravel(np.asarray(gradients, dtype=object))]
    )
    states = [curled_state(slab, x, cache_dir=cache_dir) for x in g]
    frac = np.array([st.attrs["contact_fraction"] for st in states])
    ds = xr.Dataset(
        {
            "contact_fraction": ("level", frac, {"units": "1"}),
            "lift_off_fraction": ("level", 1.0 - frac, {"units": "1"}),
            "deflection": (
                ("level", "node"),
                np.stack([st.deflection.values for st in states]),
                {"units": "m", "long_name": "curled deflection, downward"},
            ),
        },
        coords={"gradient": ("level", g, {"units": "K/m"}), "x": states[0].x, "y": states[0].y},
    )
    ds.attrs["foundation"] = slab.foundation
    return ds


def axle_spec(slab, axle):
    """An axle of a group as SI values: offset (m), static load (N), tire arguments."""
    a = dict(axle)
    offset = to_si(a.pop("offset", 0.0), "m", "offset")
    load = to_si(a.pop("load"), "N", "load")
    a.setdefault("axle_load", load)  # the patch size follows the static load
    tires = {
        k: (v if isinstance(v, int | str) else float(to_si(v, _UNITS[k], k))) for k, v in a.items()
    }
    return offset, load, tires


_UNITS = {
    "tire_pressure": "Pa",
    "axle_load": "N",
    "wheel_path_offset": "m",
    "track": "m",
    "dual_spacing": "m",
    "tires_per_side": "",
}


def group_contact_influence(slab, positions, axles, gradient, *, cache_dir=None):
    """Contact states of an axle group at its static loads and their load tangents.

    Parameters
    ----------
    positions : road positions of the group (m; x of the group's reference point).
    axles : sequence of dicts, one per axle of the group: ``offset`` (m, along travel
        from the reference point), ``load`` (static axle load, N) and the tire arguments
        of :meth:`SlabModel.tire_rectangles` (tires_per_side, tire_pressure,
        wheel_path_offset, ...; the patch size follows ``load`` unless ``axle_load`` is
        given). Every tire must stand on the modelled row at every position.
    gradient : linear temperature gradient (K/m), built-in curl included.

    Returns
    -------
    xarray.Dataset with ``deflection``, ``stress_bottom_xx``/``yy``/``xy`` (("position",
    "node"), m and Pa: the whole response, curl and weight included, with the group at
    its static loads), ``tangent_deflection``, ``tangent_stress_bottom_xx``/``yy``/``xy``
    (("axle", "position", "node"), m/N and Pa/N: per N of each axle's load change),
    ``contact_fraction`` and ``iterations`` (("position",)), coordinates ``position``,
    ``axle_offset`` and ``static_load`` (("axle",)).
    """
    g = to_si(gradient, "K/m", "gradient")
    positions = np.atleast_1d(
        np.asarray(
            [to_si(p, "m", "positions") for p in np.ravel(np.asarray(positions, dtype=object))]
        )
    )
    specs = [axle_spec(slab, a) for a in axles]
    rects = [slab.tire_rectangles(positions + off, **tires) for off, _, tires in specs]
    key = slab._cache_key(
        "contact_group",
        positions=positions.tolist(),
        axles=[[off, load, sorted(t.items())] for off, load, t in specs],
        rects=[r.tolist() for r in rects],
        **_key_extra(slab, g),
    )

    def compute():
        return group_states(slab, positions, specs, rects, g)

    return cached(key, compute, cache_dir)


def _extrapolate(hist, x):
    """Estimate of the solution at position x (m) from the latest ones ``hist`` (list of
    (position, u), oldest first): the Lagrange polynomial through the last four (cubic;
    fewer at the start), or the latest solution when the steps are uneven (ratio beyond
    2). At 0.1 m steps it predicts all but 0-9 of the contact set's 163,000 points (a few
    hundred where a tire crosses a joint); the previous position's set differs in 300-700."""
    pts = hist[-4:]
    xs = np.array([h[0] for h in pts])
    steps = np.diff(np.append(xs, x))
    if len(pts) < 2 or np.any(steps == 0.0) or np.ptp(np.log(np.abs(steps))) > np.log(2.0):
        return pts[-1][1]
    w = [np.prod([(x - xj) / (xi - xj) for xj in xs if xj != xi]) for xi in xs]
    return sum(wi * h[1] for wi, h in zip(w, pts, strict=True))


def group_states(slab, positions, specs, rects, g, record=None):
    """The group's states and tangents; ``record`` (a list): gets each position's
    converged set of lifted points (for comparisons)."""
    row = contact_row(slab)
    npos, na, half = len(positions), len(specs), slab.n_slabs // 2
    per_axle = [
        row.spread(
            [
                slab.plate.rectangle_loads(r, ncols=npos, x_offset=(s - half) * slab.joint_spacing)
                for s in range(slab.n_slabs)
            ]
        )
        for r in rects
    ]
    loads = np.array([load for _, load, _ in specs])
    f0 = _state_load(slab, row, g)
    nn = slab.plate.nx * slab.plate.ny
    state = np.empty((4, npos, nn))
    tangent = np.empty((4, na, npos, nn))
    frac, its = np.empty(npos), np.empty(npos, np.int64)
    with one_blas_thread():
        curled = _curled_solution(row, f0, g)
        near = _reference(row, g, curled) if row.tensionless else None
        if near is not None:
            near.reset()  # the group's numbers do not depend on what was solved before
        lifted, hist = curled.lifted, []
        for p in range(npos):
            cols = [F[:, p] for F in per_axle]
            f = f0 + sum(load * c.toarray()[:, 0] for load, c in zip(loads, cols, strict=True))
            label = f" at gradient {g:.4g} K/m, group position {positions[p]:.4g} m"
            if near is None:
                sol = row.solve(f, lifted, label=label)
            else:
                u = _extrapolate(hist, positions[p]) if hist else curled.u
                sol = near.solve(f, row.H @ u < 0.0, u, label=label)
                hist = [*hist[-4:], (positions[p], sol.u)]
            du = sol.factor.solve(np.hstack([c.toarray() for c in cols]))
            lifted = sol.lifted
            if record is not None:
                record.append(lifted)
            state[:, p] = np.stack([a[:, 0] for a in _responses(slab, row, sol.u, g)])
            tangent[:, :, p] = np.stack([a.T for a in _responses(slab, row, du)])
            frac[p] = row.contact_fraction(lifted)
            its[p] = sol.iterations
    ds = slab._dataset(*state, dims=("position", "node"), per_newton=False)
    ds = ds.drop_vars("max_principal_bottom")
    units = {"deflection": "m/N"}
    for name, t in zip(_COMPONENTS, tangent, strict=True):
        ds[f"tangent_{name}"] = (
            ("axle", "position", "node"),
            t,
            {"units": units.get(name, "Pa/N"), "long_name": f"d {name} / d axle load"},
        )
    ds["contact_fraction"] = ("position", frac, {"units": "1"})
    ds["iterations"] = ("position", its)
    ds = ds.assign_coords(
        position=("position", positions, {"units": "m"}),
        axle_offset=("axle", np.array([o for o, _, _ in specs]), {"units": "m"}),
        static_load=("axle", loads, {"units": "N"}),
    )
    ds.attrs.update(
        slab._attrs(),
        foundation=slab.foundation,
        unit_weight_N_per_m3=slab.unit_weight,
        gradient_K_per_m=g,
    )
    return ds
