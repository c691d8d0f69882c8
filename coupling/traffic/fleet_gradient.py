"""Exact gradients of a fleet's damage with respect to the parameters of one fleet entry.

The fleet's final-year damage per cracking mode and node is the spectrum-weighted sum of
its trucks' damage (:mod:`coupling.traffic.fleet`); the cracking measures of that sum
(:mod:`coupling.rigid.measures`) are differentiated once, their cotangent is handed to every
simulated load of the chosen entry (times its spectrum weight), each of which runs the
chain :func:`coupling.rigid.gradient.scenario_gradient` runs for one truck: the life stages'
vector-Jacobian products (both modes from one pass, all outputs at once:
:mod:`coupling.rigid.mode_pair_adjoint`), then IDAS's adjoint, one sweep per fault level, and
the axle-geometry Jacobian. Under the component stress criterion
(``analysis.stress_criterion = "component"``). With lateral wander each truck's damage
is the weighted sum over the wander points' passes, as in the forward fleet run
(:func:`coupling.shared.wander.combine_lives`), and each point's pass is differentiated
with the seed times its weight.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from coupling.rigid.measures import OUTPUTS as MEASURES
from coupling.rigid.measures import cracking_measures, cracking_measures_vjp
from coupling.rigid.mode_pair_adjoint import damage_by_year_pair, damage_by_year_pair_vjp
from coupling.rigid.pipeline import MODES
from coupling.shared.axle_forces import AxleForces
from coupling.shared.gradient_result import GradientResult
from coupling.shared.wander import weighted_sum
from dynapave.errors import ScenarioError


def variant_forces(pipe, parameters: dict | None = None):
    """A variant's parameter vectors at the fault levels, the truck's states at the
    stations (for the adjoint, ``Simulator.adjoint``) and the :class:`AxleForces`."""
    sim = pipe.simulator
    P = [pipe.parameter_values(f, parameters) for f in pipe.levels]
    with sim.unchecked():  # compiled: no Ctrl+C check per residual (the same numbers)
        solved = [sim.function_with_states(p) for p in P]
    raw = [F for F, _ in solved]
    geometry = sim.axle_geometry(P[0])
    shape = raw[0].shape
    forces = [
        AxleForces(
            sim.distance,
            np.asarray(F).reshape(shape),
            geometry.offsets,
            geometry.static_loads,
            list(pipe.vehicle.axle_names),
        )
        for F in raw
    ]
    return P, [X for _, X in solved], forces


def fleet_measures(fleet, forces: list, outputs=MEASURES):
    """Final-year measures of the fleet's dynamic damage and what their adjoints need:
    ``(values, final, runs)`` with ``final`` (mode, node) and ``runs[v]`` the
    ``[(weight, run)]`` of variant ``v``'s lateral wander points, ``run`` the
    :func:`coupling.rigid.mode_pair_adjoint.damage_by_year_pair` result (both modes from
    one pass; one point of weight 1 without wander)."""
    runs, final = [], 0.0
    for v, f in zip(fleet.variants, forces, strict=True):
        pipe = v.pipeline
        points = [
            (w, damage_by_year_pair(pipe.life_inputs(f, MODES[0], k)))
            for w, k in pipe.life_points()
        ]
        runs.append(points)
        damage = weighted_sum([w for w, _ in points], [run[0][:, -1] for _, run in points])
        final = final + fleet.weight(v) * damage
    first = fleet.variants[0].pipeline
    measures = cracking_measures(final, first.areas, first.fractions, fleet.case.slab.cracking_laws)
    return {o: float(measures[o]) for o in outputs}, final, runs


def variant_bars(points, seeds: np.ndarray, pipe=None):
    """The cotangents of a variant's forces at each fault level (n_out, n_axles,
    n_distance) and of its axle offsets (n_out, n_axles) from ``seeds`` (n_out, mode,
    node), the derivatives of the outputs with respect to its final-year damage, summed
    over its wander ``points`` (``[(weight, run)]``, :func:`fleet_measures`; on a
    tensionless foundation each point's gradient bins, ``pipe`` its pipeline)."""
    level_bars = offsets_bar = None
    for w, (cumulative, record) in points:
        bar = np.zeros((seeds.shape[0], *cumulative.shape))
        bar[:, :, -1] = w * seeds
        point = damage_by_year_pair_vjp(record, bar)
        if pipe is not None:
            point = pipe.real_axles(point)
        if level_bars is None:
            level_bars, offsets_bar = point.forces, point.offsets
        else:
            level_bars = [a + b for a, b in zip(level_bars, point.forces, strict=True)]
            offsets_bar = offsets_bar + point.offsets
    return level_bars, offsets_bar


def fleet_gradient(
    fleet, wrt, *, entry: int = 0, outputs=MEASURES, parameters: dict | None = None
) -> GradientResult:
    """Values of ``outputs`` (final-year measures of the fleet's dynamic damage) and their
    derivatives with respect to truck parameters ``wrt`` of fleet entry ``entry`` (every
    simulated load of it moves), on a built :class:`coupling.traffic.fleet.FleetPipeline`
    (build it with tight IDAS tolerances: ARCHITECTURE.md). ``parameters``: SI overrides
    of that entry's truck parameters evaluated without rebuilding (they must leave the
    axle positions, static loads and tire pressures alone)."""
    if fleet.case.slab.principal:
        raise ScenarioError(
            'fleet gradients: analysis.stress_criterion = "principal" is not supported; '
            'use "component"'
        )
    if not 0 <= entry < len(fleet.entries):
        raise ScenarioError(f"entry = {entry}: the fleet has {len(fleet.entries)} entries")
    outputs = tuple(outputs)
    for o in outputs:
        if o not in MEASURES:
            raise ScenarioError(f"output {o!r} unknown; valid: {', '.join(MEASURES)}")
    mine = [i for i, v in enumerate(fleet.variants) if v.entry == entry]
    for w in wrt:
        if w not in fleet.variants[mine[0]].pipeline.simulator.parameter_names:
            raise ScenarioError(f"{w!r}: not a parameter of fleet entry {entry}'s truck")
    solved, forces = {}, []
    for i, v in enumerate(fleet.variants):
        solved[i] = variant_forces(v.pipeline, parameters if i in mine else None)
        forces.append(solved[i][2])
    values, final, runs = fleet_measures(fleet, forces, outputs)
    first = fleet.variants[0].pipeline
    laws = fleet.case.slab.cracking_laws
    gradient = {o: dict.fromkeys(wrt, 0.0) for o in outputs}
    params = {}
    seeds = {o: cracking_measures_vjp(final, first.areas, laws, o).damage for o in outputs}
    for i in mine if wrt and outputs else ():  # values alone need no adjoint
        v = fleet.variants[i]
        sim, (P, states, _) = v.pipeline.simulator, solved[i]
        level_bars, offsets_bar = variant_bars(
            runs[i], fleet.weight(v) * np.stack([seeds[o] for o in outputs]), v.pipeline
        )
        jacobian = sim.axle_geometry_jacobian(P[0]).offsets
        g = {o: offsets_bar[k] @ jacobian for k, o in enumerate(outputs)}
        for lv, p in enumerate(P):  # one adjoint sweep per fault level, all outputs at once
            active = [k for k in range(len(outputs)) if np.any(level_bars[lv][k])]
            if not active:
                continue
            cot = ca.horzcat(*[ca.DM(level_bars[lv][k]) for k in active])
            adjoint = sim.adjoint(len(active))
            with sim.unchecked():
                out = ca.horzsplit(adjoint(p, states[lv], cot))
            for k, d in zip(active, out, strict=True):
                g[outputs[k]] = g[outputs[k]] + np.asarray(d).ravel()
        for o in outputs:
            for w in wrt:
                gradient[o][w] += float(g[o][sim.index(w)])
                params[w] = float(P[0][sim.index(w)])
    return GradientResult(values=values, gradient=gradient, parameters=params)
