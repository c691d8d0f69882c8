"""Exact gradients of pavement damage with respect to truck parameters.

The chain, for the moving dynamic load of one scenario:

    p -> tire forces F_l at each fault level (IDAS, :class:`vehicles.Simulator`)
      -> forces of each year, interpolated between the levels at that year's fault
      -> slab response R(u, n) = sum_j F_j(joint + u) I_j(u - offset_j, n)  (eq. 1, 6)
      -> each node's maximum per slab pass, plus thermal stress
      -> damage per pass (fatigue law), Miner's sum over the years, cracking (transfer)
      -> area-weighted slab average.

Everything after IDAS is differentiated stage by stage: each stage's vector-Jacobian
product (numpy) lives beside its forward function (:mod:`coupling.shared.fault_levels`,
:mod:`coupling.rigid.one_pass`, :mod:`coupling.rigid.life`, :mod:`pavement.damage`), and this module
runs the same forward functions as :meth:`coupling.rigid.pipeline.Pipeline.evaluate`, keeps what
they return and composes the products in reverse. The per-pass maximum
uses the active-index subgradient: the derivative of ``max_u R(u, n)`` is that of
``R(u*, n)`` at the maximising position ``u*``; it is the exact derivative wherever
the maximum is attained at a single position (generic), and a valid subgradient
where two positions tie. The vector-Jacobian product through IDAS is CasADi's
reverse mode (adjoint sensitivities), one backward sweep per fault level that some
output uses, for all outputs at once, so the cost does not grow with the number of
parameters (it grows with the number of outputs). The sweep starts from the states of
the forward run that gave the forces (``Simulator.function_with_states`` and
``Simulator.adjoint``: IDAS's taped run is the only other forward integration, one
checkpoint interval, :class:`vehicles.Simulator`), is built once per Simulator and, with
``jit``, runs compiled C. The post-processing's pass runs both
cracking modes at the candidate steer positions, and the outputs' products through it
are taken together (:mod:`coupling.rigid.mode_pair_adjoint`); only the fault levels the
outputs depend on are simulated. About 4 forward evaluations on the base case, two
thirds of it the IDAS sweeps (``benchmarks/bench_gradient.py``).

With lateral wander (:mod:`coupling.shared.wander`) the damage is the weighted sum over the
points' passes, and so is its adjoint: each point's life stages are differentiated with
the output's seed times the point's weight, through the same forces.

Parameters that can be differentiated: every truck parameter of the compiled model
(e.g. ``drive.beta``, ``drive.stiffness``, ``steer.tire.pressure``, masses, axle
positions), ``speed``, and ``fault_height`` (the scenario's fault height). Not in the
chain: the effect of tire pressure and axle load on the size of the tire patch in
the slab model (influence functions are computed once at the nominal patch).
"""

from __future__ import annotations

import time
from dataclasses import replace

import casadi as ca
import numpy as np

from coupling.rigid import principal_life
from coupling.rigid.cotangents import OutputCotangent
from coupling.rigid.measures import OUTPUTS as MEASURES
from coupling.rigid.measures import UNITS as MEASURE_UNITS
from coupling.rigid.measures import cracking_measures, cracking_measures_vjp
from coupling.rigid.mode_pair_adjoint import damage_by_year_pair, damage_by_year_pair_vjp
from coupling.rigid.one_pass import aggregate_force, aggregate_force_vjp
from coupling.shared.axle_forces import AxleForces
from coupling.shared.fault_levels import (
    level_weights,
    level_weights_vjp,
    mix_forces,
    mix_forces_vjp,
)
from coupling.shared.gradient_request import check_gradient_request
from coupling.shared.gradient_result import GradientResult
from coupling.shared.tire_sets import tire_pressure
from coupling.shared.wander import weighted_sum
from dynapave.errors import ScenarioError

OUTPUTS = ("peak_aggregate_load", "slab_damage", "slab_cracking", "percent_slabs_cracked")
FAULT_HEIGHT = "fault_height"  # the pavement table's name (pavement.parameters)
BUILT_IN_CURL = "built_in_curl"  # climate.built_in_curl, a temperature difference (K)
FATIGUE_SCATTER = "fatigue_scatter"  # analysis.fatigue_scatter (std of log10 N)
ROAD_FAULT = "road.fault_height"  # the truck simulator's scale of the road's unit fault
OUTPUT_UNITS = {"peak_aggregate_load": "1", **MEASURE_UNITS}


def _checked_overrides(pipe, parameters: dict) -> dict:
    """Truck parameter overrides that keep the pipeline's slab model valid (see
    :func:`pipeline_gradient`), converted to SI."""
    if not parameters:
        return {}
    nominal = pipe.vehicle
    moved = nominal.with_parameters(parameters)  # validates names, units and ranges

    def pressures(v):
        return [tire_pressure(v, j) for j in range(len(v.axle_names))]

    same = {
        "axle positions": np.allclose(moved.axle_offsets, nominal.axle_offsets, 1e-12, 1e-12),
        "static axle loads": np.allclose(
            moved.static_axle_loads, nominal.static_axle_loads, rtol=1e-12, atol=0
        ),
        "tire pressures": pressures(moved) == pressures(nominal),
    }
    changed = [what for what, ok in same.items() if not ok]
    if changed:
        raise ScenarioError(
            f"parameters = {parameters!r} change the {' and '.join(changed)}, which shape "
            "the pipeline's slab influence functions; put them in the scenario's "
            "vehicle.parameters and build a new pipeline"
        )
    return nominal.convert(parameters)


class _Clock:
    """Wall and CPU seconds of each stage into ``timings`` (``name``, ``name + " cpu"``)."""

    def __init__(self, timings: dict):
        self.timings = timings

    def start(self):
        self.t, self.c = time.perf_counter(), time.process_time()

    def stop(self, name: str):
        self.timings[name] = time.perf_counter() - self.t
        self.timings[name + " cpu"] = time.process_time() - self.c


def evaluate_with_adjoint(pipe, forces_by_level: list[AxleForces], outputs=OUTPUTS):
    """Values of ``outputs`` and their adjoints.

    Runs the forward stages that :meth:`coupling.rigid.pipeline.Pipeline.evaluate` runs, keeps what
    they return, and calls their vector-Jacobian products in reverse order. Returns
    ``(values, adj)`` where ``adj[out]`` is the output's
    :class:`coupling.rigid.cotangents.OutputCotangent` (dJ/dF_l per level, dJ/d offset_j,
    dJ/d static load_j, dJ/d scenario fault height through the interpolation weights, and
    for the slab measures dJ/d built-in gradient and dJ/d fatigue scatter).
    """
    values, adj = {}, {}
    if "peak_aggregate_load" in outputs:
        values["peak_aggregate_load"], adj["peak_aggregate_load"] = _peak_aggregate_load(
            pipe, forces_by_level
        )
    wanted = [o for o in MEASURES if o in outputs]
    if wanted:
        slab_values, slab_adj = pipe.criterion.slab_outputs(pipe, forces_by_level, wanted)
        values.update(slab_values)
        adj.update(slab_adj)
    return values, adj


def _peak_aggregate_load(pipe, forces_by_level):
    """Peak of the mean aggregate force at the scenario's fault height, and its adjoint."""
    pv = pipe.case.pavement
    weights = level_weights(pipe.levels, pv.fault_height)[0]
    base = mix_forces(forces_by_level, weights)
    kw = dict(skip_slabs=pipe.case.analysis.transient_slabs)
    _, aggregate, _, _ = aggregate_force(base, pipe.joints, pv.joint_spacing, **kw)
    peak = int(np.argmax(aggregate))
    # the maximum over stations: the derivative of the maximising station's value
    aggregate_bar = np.zeros_like(aggregate)
    aggregate_bar[peak] = 1.0
    base_bar = aggregate_force_vjp(
        base, pipe.joints, pv.joint_spacing, aggregate, aggregate_bar, **kw
    )
    mixed = mix_forces_vjp(forces_by_level, weights, base_bar.force)
    return float(aggregate[peak]), OutputCotangent(
        forces=mixed.forces,
        offsets=base_bar.offsets,
        static_loads=base_bar.static_load,
        fault_height=level_weights_vjp(pipe.levels, pv.fault_height, mixed.weights),
    )


def component_slab_outputs(pipe, forces_by_level, wanted):
    """Final-year cracking measures of the dynamic load (bottom-up and top-down, as
    :meth:`coupling.rigid.pipeline.Pipeline.evaluate` counts them,
    :mod:`coupling.rigid.measures`), and their adjoints, under the component stress
    criterion (:meth:`coupling.rigid.criteria.ComponentCriterion.slab_outputs`).

    Returns
    -------
    values : dict
        ``{output: value}``.
    cotangents : dict
        ``{output: OutputCotangent}``.
    """
    from coupling.rigid.measures import MODES

    # with lateral wander the damage is the weighted sum over the points' passes; both
    # modes from one pass per point, all outputs' products at once
    # (coupling.rigid.mode_pair_adjoint)
    points = pipe.life_points()  # tensionless: each point's gradient bins too
    used = _levels_used(pipe)
    runs = [
        (
            w,
            *damage_by_year_pair(
                pipe.criterion.life_inputs(pipe, forces_by_level, k), levels_used=used
            ),
        )
        for w, k in points
    ]
    final = np.stack(
        [weighted_sum([r[0] for r in runs], [r[1][i][-1] for r in runs]) for i in range(len(MODES))]
    )  # (mode, node)
    laws = pipe.case.slab.cracking_laws
    measures = cracking_measures(final, pipe.areas, pipe.fractions, laws)
    values = {out: float(measures[out]) for out in wanted}
    both = [cracking_measures_vjp(final, pipe.areas, laws, o) for o in wanted]
    seeds = np.stack([b.damage for b in both])  # (output, mode, node)
    scatter = [b.scatter for b in both]
    n_out, n_axles = len(wanted), forces_by_level[0].force.shape[0]
    level_bars = [np.zeros((n_out, *f.force.shape)) for f in forces_by_level]
    offsets_bar, faults_bar = np.zeros((n_out, n_axles)), np.zeros((n_out, pipe.faults.size))
    thermal_bar = np.zeros((n_out, len(MODES), seeds.shape[-1]))
    for w, cumulative, record in runs:
        damage_bar = np.zeros((n_out, *cumulative.shape))  # (output, mode, year, node)
        damage_bar[:, :, -1] = w * seeds
        bar = pipe.real_axles(damage_by_year_pair_vjp(record, damage_bar))
        for total, b in zip(level_bars, bar.forces, strict=True):
            total += b
        offsets_bar += bar.offsets
        faults_bar += bar.faults
        thermal_bar += bar.thermal
    # thermal = +-(g_bin + g_built_in) * unit response: top-down has minus
    built_in = np.einsum("omn,m,n->o", thermal_bar, [1.0, -1.0], pipe.thermal_unit)
    if pipe.contact is not None:  # the curled states are not linear in the gradient
        built_in = np.full(n_out, np.nan)
    adj = {
        out: OutputCotangent(
            forces=[b[o] for b in level_bars],
            offsets=offsets_bar[o],
            static_loads=np.zeros(n_axles),  # static loads do not enter
            fault_height=pipe.case.slab.fault_history_vjp(pipe.passes, faults_bar[o]),
            built_in_gradient=float(built_in[o]),
            fatigue_scatter=scatter[o],
        )
        for o, out in enumerate(wanted)
    }
    return values, adj


def _levels_used(pipe) -> list[int]:
    """Indices of the fault levels whose forces some year mixes in (the others need not
    bound the candidate positions of the pass)."""
    weights = [level_weights(pipe.levels, float(f))[0] for f in set(pipe.faults.tolist())]
    return [i for i in range(len(pipe.levels)) if any(w[i] for w in weights)]


def principal_slab_outputs(pipe, forces_by_level, wanted):
    """:func:`component_slab_outputs` under the principal-stress criterion: both modes
    from one pass of the stress tensor (:mod:`coupling.rigid.principal_life`,
    :meth:`coupling.rigid.criteria.PrincipalCriterion.slab_outputs`)."""
    runs = [
        (w, *principal_life.damage_by_year(pipe.criterion.life_inputs(pipe, forces_by_level, k)))
        for w, k in pipe.lateral_points()
    ]
    final = weighted_sum([r[0] for r in runs], [r[1][:, -1] for r in runs])  # (mode, node)
    laws = pipe.case.slab.cracking_laws
    measures = cracking_measures(final, pipe.areas, pipe.fractions, laws)
    values, adj = {}, {}
    for out in wanted:
        values[out] = float(measures[out])
        measure_bar = cracking_measures_vjp(final, pipe.areas, laws, out)
        a = None
        for w, cumulative, record in runs:
            cumulative_bar = np.zeros_like(cumulative)
            cumulative_bar[:, -1] = w * measure_bar.damage
            bar = principal_life.damage_by_year_vjp(record, cumulative_bar, with_thermal=True)
            point = OutputCotangent(
                forces=bar.forces,
                offsets=bar.offsets,
                static_loads=np.zeros_like(bar.offsets),  # static loads do not enter
                fault_height=pipe.case.slab.fault_history_vjp(pipe.passes, bar.faults),
                # the curling tensor of each bin is (g_bin + g_built_in) * the unit response
                built_in_gradient=float(np.vdot(bar.thermal.sum(axis=0), pipe.thermal_unit_tensor)),
            )
            a = point if a is None else a + point  # the passes at two wander points
        adj[out] = replace(a, fatigue_scatter=measure_bar.scatter)
    return values, adj


def levels_needed(pipe, outputs=OUTPUTS) -> list[int]:
    """Indices of the fault levels whose forces ``outputs`` depend on: those the fault of
    some year mixes in, or the scenario's fault height for the aggregate load, with a
    nonzero weight or a nonzero derivative of the weight in the fault (the level below a
    fault that sits on a level). The gradient simulates only these; zero forces stand for
    the others (they enter with zero weight and zero derivative)."""
    faults = {float(f) for f in pipe.faults}
    if "peak_aggregate_load" in outputs:
        faults.add(float(pipe.case.pavement.fault_height))
    parts = [np.abs(a) for f in faults for a in level_weights(pipe.levels, f)]
    return [i for i in range(len(pipe.levels)) if any(a[i] for a in parts)]


def differentiable_parameters(kind: str) -> list[str]:
    """Names :func:`scenario_gradient` differentiates with respect to for truck ``kind``:
    the truck's parameters (its table, ``vehicles.parameters.table``), ``speed``, the
    pavement's ``fault_height`` (``pavement.parameters``), the climate's
    ``built_in_curl`` (a temperature difference, K) and ``fatigue_scatter`` (the
    lognormal scatter of fatigue life in the probability of cracking)."""
    from vehicles.parameters import table

    return [*table(kind), "speed", FAULT_HEIGHT, BUILT_IN_CURL, FATIGUE_SCATTER]


def check_request(kind: str, wrt, outputs) -> tuple[list[str], tuple[str, ...]]:
    """``(wrt, outputs)`` checked for a rigid scenario with truck ``kind`` (before any
    model is built).

    Parameters
    ----------
    kind : str
        The truck type (``vehicle.type``).
    wrt : sequence of str
        Names to differentiate by: :func:`differentiable_parameters`.
    outputs : sequence of str or None
        Outputs to differentiate (:data:`OUTPUTS`); None: all of them.

    Returns
    -------
    tuple
        ``(list(wrt), tuple(outputs))``.

    Raises
    ------
    ScenarioError
        An unknown output or parameter, with the closest valid name.
    """
    return check_gradient_request(
        wrt,
        outputs,
        valid_outputs=OUTPUTS,
        valid_wrt=differentiable_parameters(kind),
        valid_text="the truck's parameters, 'speed', 'fault_height', 'built_in_curl', "
        "'fatigue_scatter'",
    )


def pipeline_gradient(
    pipe, wrt, outputs=OUTPUTS, parameters: dict | None = None, say=lambda m: None
) -> GradientResult:
    """Values of ``outputs`` and their exact derivatives w.r.t. ``wrt`` on a built rigid
    pipeline (:class:`coupling.rigid.pipeline.Pipeline`), checked by
    :func:`check_request`.

    Parameters
    ----------
    pipe : coupling.rigid.pipeline.Pipeline
        The scenario's models (build them at tight IDAS tolerances for derivatives).
    wrt : list of str
        Names to differentiate by; derivatives are per SI unit.
    outputs : tuple of str
        Outputs (:data:`OUTPUTS`).
    parameters : dict, optional
        Truck parameter overrides (dotted names, units allowed) evaluated on the same
        pipeline; they must leave the axle positions, static axle loads and tire
        pressures alone (those shape the slab influence functions).
    say : callable
        Receives one line per stage.

    Returns
    -------
    GradientResult
    """
    sim = pipe.simulator
    overrides = _checked_overrides(pipe, parameters or {})
    timings = {}
    clock = _Clock(timings)

    clock.start()
    say(f"forces at {len(pipe.levels)} fault level(s)")
    P = [pipe.parameter_values(f, overrides) for f in pipe.levels]
    needed = levels_needed(pipe, outputs)
    # the forces and the states they come from (the adjoint starts from the states)
    with sim.unchecked():  # compiled: no Ctrl+C check per residual (the same numbers)
        solved = [sim.function_with_states(p) if i in needed else None for i, p in enumerate(P)]
    raw = [None if r is None else r[0] for r in solved]
    shape = next(F for F in raw if F is not None).shape
    geometry = sim.axle_geometry(P[0])
    forces = [
        AxleForces(
            sim.distance,
            np.zeros(shape) if F is None else np.asarray(F).reshape(shape),
            geometry.offsets,
            geometry.static_loads,
            list(pipe.vehicle.axle_names),
        )
        for F in raw
    ]
    clock.stop("forward")

    clock.start()
    say("post-processing and its adjoint")
    values, adj = evaluate_with_adjoint(pipe, forces, outputs)
    clock.stop("post-processing")

    clock.start()
    say(
        f"adjoint through IDAS ({len(outputs)} output(s), one sweep per level used"
        + ("; compiled C, compiled once per machine and model" if sim.jit else "")
        + ")"
    )
    grad_p = {o: np.zeros(len(sim.parameter_names)) for o in outputs}
    timings["adjoint sweeps"] = 0
    for lv, p in enumerate(P):
        # a level whose forces no output uses (zero seeds) needs no sweep
        active = [o for o in outputs if np.any(adj[o].forces[lv])]
        if not active:
            continue
        seeds = ca.horzcat(*[ca.DM(adj[o].forces[lv]) for o in active])
        adjoint = sim.adjoint(len(active))
        with sim.unchecked():
            out = ca.horzsplit(adjoint(p, solved[lv][1], seeds))
        timings["adjoint sweeps"] += 1
        for o, g in zip(active, out, strict=True):
            grad_p[o] += np.asarray(g).ravel()
    jacobian = sim.axle_geometry_jacobian(P[0])  # columns: every simulator parameter
    clock.stop("adjoint")

    gradient, params = {}, {}
    for o in outputs:
        a = adj[o]
        g = grad_p[o] + a.offsets @ jacobian.offsets + a.static_loads @ jacobian.static_loads
        gradient[o] = {}
        for w in wrt:
            if w == FAULT_HEIGHT:
                # without feedback the one force level is simulated at the scenario's
                # fault height itself; with feedback the levels are fixed numbers
                direct = (
                    g[sim.index(ROAD_FAULT)]
                    if ROAD_FAULT in sim.parameter_names and not pipe.case.analysis.fault_feedback
                    else 0.0
                )
                gradient[o][w] = float(direct + a.fault_height)
                params[w] = float(pipe.case.pavement.fault_height)
            elif w == BUILT_IN_CURL:  # per K of temperature difference across the slab
                thickness = pipe.case.pavement.thickness
                gradient[o][w] = float(a.built_in_gradient / thickness)
                params[w] = float(pipe.case.scenario.climate.built_in_curl)
            elif w == FATIGUE_SCATTER:
                gradient[o][w] = float(a.fatigue_scatter)
                params[w] = float(pipe.case.analysis.fatigue_scatter)
            else:
                gradient[o][w] = float(g[sim.index(w)])
                params[w] = float(P[0][sim.index(w)])
    return GradientResult(values=values, gradient=gradient, parameters=params, timings=timings)
