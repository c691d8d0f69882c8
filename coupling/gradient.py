"""Exact gradients of pavement damage with respect to truck parameters (issue 6).

The chain, for the moving dynamic load of one scenario:

    p -> tire forces F_l at each fault level (IDAS, :class:`vehicles.Simulator`)
      -> forces of each year, interpolated between the levels at that year's fault
      -> slab response R(u, n) = sum_j F_j(joint + u) I_j(u - offset_j, n)  (eq. 1, 6)
      -> each node's maximum per slab pass, plus thermal stress
      -> damage per pass (fatigue law), Miner's sum over the years, cracking (transfer)
      -> area-weighted slab average.

Everything after IDAS has a hand-written adjoint here (numpy). The per-pass maximum
uses the active-index subgradient: the derivative of ``max_u R(u, n)`` is that of
``R(u*, n)`` at the maximising position ``u*``; it is the exact derivative wherever
the maximum is attained at a single position (generic), and a valid subgradient
where two positions tie. The vector-Jacobian product through IDAS is CasADi's
reverse mode (adjoint sensitivities), one backward sweep per fault level that some
output uses, for all outputs at once, so the cost does not grow with the number of
parameters (it grows with the number of outputs). The sweep never re-integrates the
forward problem (one checkpoint interval, :class:`vehicles.Simulator`), is built once
per Simulator and, with ``jit``, runs compiled C: about 3.2-3.9x one forward evaluation
on the base case (``benchmarks/bench_gradient.py``).

Parameters that can be differentiated: every truck parameter of the compiled model
(e.g. ``drive.beta``, ``drive.stiffness``, ``steer.tire.pressure``, masses, axle
positions), ``speed``, and ``fault_height`` (the scenario's fault height). Not in the
chain: the effect of tire pressure and axle load on the size of the tire patch in
the slab model (influence functions are computed once at the nominal patch).
"""

from __future__ import annotations

import functools
import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from coupling.one_pass import AxleForces, aggregate_force
from coupling.run import level_weights, mix_forces
from pavement import damage as damage_laws

OUTPUTS = ("peak_aggregate_load", "slab_damage", "slab_cracking")
OUTPUT_UNITS = {"peak_aggregate_load": "1", "slab_damage": "1", "slab_cracking": "percent"}


@dataclass
class GradientResult:
    """Values of the outputs and their derivatives with respect to the parameters (SI)."""

    values: dict[str, float]
    gradient: dict[str, dict[str, float]]
    parameters: dict[str, float]
    timings: dict = field(default_factory=dict)

    def elasticity(self, output: str, parameter: str) -> float:
        """Relative sensitivity (dJ/J) / (dp/p)."""
        return self.gradient[output][parameter] * self.parameters[parameter] / self.values[output]

    def table(self) -> str:
        """Plain-text table: output, parameter, value, derivative, elasticity."""
        rows = [("output", "parameter", "p (SI)", "dJ/dp (SI)", "elasticity")]
        for out, grads in self.gradient.items():
            for par, g in grads.items():
                rows.append(
                    (
                        out,
                        par,
                        f"{self.parameters[par]:.6g}",
                        f"{g:.6g}",
                        f"{self.elasticity(out, par):+.4f}",
                    )
                )
        widths = [max(len(r[i]) for r in rows) for i in range(5)]
        return "\n".join(
            "  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip() for r in rows
        )

    def to_dict(self) -> dict:
        return {"values": self.values, "gradient": self.gradient, "parameters": self.parameters}


def _elementwise_derivative(fn):
    """Numpy evaluator of ``fn`` and its derivative for an elementwise CasADi-able ``fn``."""
    cache = {}

    def evaluate(x: np.ndarray):
        n = x.size
        if n not in cache:
            xs = ca.SX.sym("x", n)
            f = fn(xs)
            cache[n] = ca.Function("f", [xs], [f, ca.gradient(ca.sum1(f), xs)])
        f, df = cache[n](x.ravel())
        return np.asarray(f).reshape(x.shape), np.asarray(df).reshape(x.shape)

    return evaluate


def _damage_law_derivative(law: str):
    """Damage per repetition and its derivative (closed form, numpy)."""

    def evaluate(x: np.ndarray):
        return (
            damage_laws.damage_per_repetition(x, law=law),
            damage_laws.damage_per_repetition_slope(x, law=law),
        )

    return evaluate


@functools.cache
def _cracking_derivative():
    return _elementwise_derivative(damage_laws.cracking_probability)


class _Scatter:
    """Adjoint of linear interpolation on the simulation's uniform distance grid."""

    def __init__(self, distance: np.ndarray):
        self.d0 = float(distance[0])
        self.h = float(distance[1] - distance[0])
        self.n = distance.size

    def add(self, target: np.ndarray, s: np.ndarray, values: np.ndarray):
        t = (np.asarray(s, float) - self.d0) / self.h
        i = np.clip(np.floor(t).astype(int), 0, self.n - 2)
        w = t - i
        np.add.at(target, i, (1.0 - w) * values)
        np.add.at(target, i + 1, w * values)


def _force_slope(forces: AxleForces, s: np.ndarray) -> np.ndarray:
    """d F_j / d s of the linear interpolant at steer positions ``s``: (n_axles, len(s))."""
    d = forces.distance
    h = d[1] - d[0]
    i = np.clip(np.floor((s - d[0]) / h).astype(int), 0, d.size - 2)
    return (forces.force[:, i + 1] - forces.force[:, i]) / h


def _checked_overrides(pipe, parameters: dict) -> dict:
    """Truck parameter overrides that keep the pipeline's slab model valid (see
    :func:`scenario_gradient`), converted to SI."""
    if not parameters:
        return {}
    nominal = pipe.vehicle
    moved = nominal.with_parameters(parameters)  # validates names, units and ranges

    def pressures(v):
        return [pipe.case.tire_pressure(v, j) for j in range(len(v.axle_names))]

    same = {
        "axle positions": np.allclose(moved.axle_offsets, nominal.axle_offsets, 1e-12, 1e-12),
        "static axle loads": np.allclose(
            moved.static_axle_loads, nominal.static_axle_loads, rtol=1e-12, atol=0
        ),
        "tire pressures": pressures(moved) == pressures(nominal),
    }
    changed = [what for what, ok in same.items() if not ok]
    if changed:
        raise ValueError(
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

    Returns ``(values, adj)`` where ``adj[out]`` holds ``F`` (list per level of arrays
    shaped like the forces: dJ/dF_l), ``offsets`` (dJ/d offset_j), ``static``
    (dJ/d static load_j) and ``fault`` (dJ/d scenario fault height through the
    interpolation weights).
    """
    case = pipe.case
    levels = np.asarray(pipe.levels, float)
    n_lv = levels.size
    f0 = forces_by_level[0]
    n_ax = f0.force.shape[0]
    scatter = _Scatter(f0.distance)
    values, adj = {}, {}

    def blank():
        return {
            "F": [np.zeros_like(f.force) for f in forces_by_level],
            "offsets": np.zeros(n_ax),
            "static": np.zeros(n_ax),
            "fault": 0.0,
        }

    def mix(c):
        return mix_forces(forces_by_level, c)

    if "peak_aggregate_load" in outputs:
        a = blank()
        c, dc = level_weights(levels, case.fault_height)
        base = mix(c)
        stations, agg, _, slabs = aggregate_force(
            base, pipe.joints, case.joint_spacing, skip_slabs=case.transient_slabs
        )
        m = int(np.argmax(agg))
        S = float(base.static_load.sum())
        scale = 1.0 / (slabs.size * S)
        values["peak_aggregate_load"] = float(agg[m])
        for j in range(n_ax):
            s = pipe.joints[slabs] + stations[m] + base.offsets[j]
            for lv in range(n_lv):
                if c[lv]:
                    scatter.add(a["F"][lv][j], s, np.full(s.size, c[lv] * scale))
            a["offsets"][j] = scale * _force_slope(base, s)[j].sum()
            a["fault"] += scale * sum(
                dc[lv] * np.interp(s, f0.distance, forces_by_level[lv].force[j]).sum()
                for lv in range(n_lv)
            )
        a["static"][:] = -values["peak_aggregate_load"] / S
        adj["peak_aggregate_load"] = a

    want_damage = [o for o in ("slab_damage", "slab_cracking") if o in outputs]
    if want_damage:
        _damage_outputs(
            pipe, forces_by_level, levels, mix, scatter, want_damage, values, adj, blank
        )
    return values, adj


def _damage_outputs(pipe, forces_by_level, levels, mix, scatter, wanted, values, adj, blank):
    case = pipe.case
    op = pipe.operator
    law, mr = case.fatigue_law, case.modulus_of_rupture
    shares = case.gradient_shares
    thermal = pipe.thermal
    per_rep = _damage_law_derivative(law)
    crack = _cracking_derivative()
    n_nodes = op.influence.shape[2]
    nodes = np.arange(n_nodes)
    K = pipe.slabs.size
    D = np.zeros(n_nodes)
    memo = []  # (year, slab, u*, dD/dsigma) for the backward sweep
    for y, fault in enumerate(pipe.faults):
        c, dc = level_weights(levels, float(fault))
        forces = mix(c)
        for k in pipe.slabs:
            R = op.response_by_node(forces, pipe.joints[k])  # (node, u): fast argmax
            ustar = np.argmax(R, axis=1)
            sigma = R[nodes, ustar]
            d, dd = per_rep((sigma[None, :] + thermal) / mr)
            D += pipe.passes[y] / K * (shares @ d)
            memo.append((y, k, ustar, pipe.passes[y] / K * (shares @ dd) / mr, c, dc))
    A = pipe.areas.sum()
    seeds = {}
    if "slab_damage" in wanted:
        values["slab_damage"] = float(pipe.areas @ D / A)
        seeds["slab_damage"] = pipe.areas / A
    if "slab_cracking" in wanted:
        P, dP = crack(D)
        values["slab_cracking"] = float(100.0 * pipe.areas @ P / A)
        seeds["slab_cracking"] = 100.0 * pipe.areas * dP / A
    for out, seed in seeds.items():
        a = blank()
        for _y, k, ustar, g, c, dc in memo:
            v = seed * g  # dJ/dsigma at each node for this slab pass
            s = pipe.joints[k] + op.u[ustar]
            forces = mix(c)
            F_at = forces.at_steer(s)  # (n_ax, n_nodes) forces at each node's u*
            for j in range(forces.force.shape[0]):
                infl = op.influence[j, ustar, nodes]
                for lv in np.flatnonzero(c):
                    scatter.add(a["F"][lv][j], s, c[lv] * infl * v)
                a["offsets"][j] -= np.sum(v * F_at[j] * op.slope[j, ustar, nodes])
                if np.any(dc):
                    for lv in np.flatnonzero(dc):
                        F_l = np.interp(s, forces.distance, forces_by_level[lv].force[j])
                        a["fault"] += dc[lv] * np.sum(v * F_l * infl)
        adj[out] = a


def scenario_gradient(
    scenario=None,
    wrt=("drive.beta", "drive.stiffness"),
    *,
    outputs=OUTPUTS,
    rtol: float = 1e-8,
    atol: float = 1e-10,
    progress=None,
    pipeline=None,
    jit: bool | None = None,
    parameters: dict | None = None,
) -> GradientResult:
    """Values of ``outputs`` for ``scenario`` and their exact derivatives w.r.t. ``wrt``.

    ``wrt``: truck parameter names (``vehicles.make_vehicle(t).parameter_names``),
    ``"speed"`` and ``"fault_height"``. Derivatives are per SI unit of the parameter.
    IDAS runs at ``rtol``/``atol`` (tight by default: gradients need it, DESIGN.md).
    ``jit``: compile the truck model and its adjoint with the C compiler (default: when
    a C compiler works here, :func:`vehicles.simulation.jit_available`). It costs compile
    time once per process and pipeline (about 10-20 s) and then makes each gradient
    about 3x cheaper; ``pipeline`` (a
    :class:`coupling.run.Pipeline`, e.g. from an earlier call) reuses all of it.
    ``parameters``: truck parameter overrides (dotted names, units allowed) evaluated on
    the same pipeline without rebuilding it, for gradient studies and optimisers, e.g.
    ``{"drive.beta": "5e-3 ft"}``. They must leave the axle positions, static axle loads
    and tire pressures alone (those shape the slab influence functions): change those
    through the scenario's ``vehicle.parameters`` instead.
    """
    from coupling.run import Pipeline
    from coupling.scenario import Scenario

    say = progress or (lambda m: None)
    scenario = scenario if scenario is not None else Scenario()
    outputs = tuple(outputs)
    for o in outputs:
        if o not in OUTPUTS:
            raise ValueError(f"output {o!r} unknown; valid outputs: {', '.join(OUTPUTS)}")
    t = time.perf_counter()
    if pipeline is None:
        if jit is None:
            from vehicles.simulation import jit_available

            jit = jit_available()
        pipeline = Pipeline.build(scenario, say, rtol=rtol, atol=atol, jit=jit)
    pipe = pipeline
    sim = pipe.simulator
    nv = len(pipe.vehicle.model.parameter_names)
    names = list(sim.parameter_names)
    wrt = list(wrt)
    for w in wrt:
        if w not in names[:nv] + ["speed", "fault_height"]:
            import difflib

            near = difflib.get_close_matches(w, names[:nv] + ["speed", "fault_height"], n=1)
            hint = f"; did you mean {near[0]!r}?" if near else ""
            raise ValueError(
                f"cannot differentiate with respect to {w!r}{hint} (valid: truck"
                " parameters, 'speed', 'fault_height')"
            )
    overrides = _checked_overrides(pipe, parameters or {})
    timings = {"build": time.perf_counter() - t}
    clock = _Clock(timings)

    clock.start()
    say(f"forces at {len(pipe.levels)} fault level(s)")
    P = [pipe.parameter_values(f, overrides) for f in pipe.levels]
    raw = [sim.function(p) for p in P]
    shape = raw[0].shape
    geometry = pipe.vehicle.model.f_geometry
    offsets, _, static, _ = (np.asarray(a).ravel() for a in geometry(P[0][:nv]))
    forces = [
        AxleForces(
            sim.distance,
            np.asarray(F).reshape(shape),
            offsets,
            static,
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
        + ("; compiled with gcc on a pipeline's first gradient" if sim.jit else "")
        + ")"
    )
    grad_p = {o: np.zeros(len(names)) for o in outputs}
    timings["adjoint sweeps"] = 0
    for lv, p in enumerate(P):
        # a level whose forces no output uses (zero seeds) needs no sweep
        active = [o for o in outputs if np.any(adj[o]["F"][lv])]
        if not active:
            continue
        seeds = ca.horzcat(*[ca.DM(adj[o]["F"][lv]) for o in active])
        out = ca.horzsplit(sim.reverse(len(active))(p, raw[lv], seeds))
        timings["adjoint sweeps"] += 1
        for o, g in zip(active, out, strict=True):
            grad_p[o] += np.asarray(g).ravel()
    pv = ca.MX.sym("pv", nv)
    off_sym, _, static_sym, _ = geometry(pv)
    jac = ca.Function(
        "geometry_jacobian", [pv], [ca.jacobian(off_sym, pv), ca.jacobian(static_sym, pv)]
    )
    J_off, J_static = (np.asarray(a) for a in jac(P[0][:nv]))
    clock.stop("adjoint")

    fault_idx = names.index("road.fault_height") if "road.fault_height" in names else None
    gradient, params = {}, {}
    for o in outputs:
        a = adj[o]
        g_vehicle = grad_p[o][:nv] + a["offsets"] @ J_off + a["static"] @ J_static
        gradient[o] = {}
        for w in wrt:
            if w == "speed":
                gradient[o][w] = float(grad_p[o][nv])
                params[w] = float(P[0][nv])
            elif w == "fault_height":
                # without feedback the one force level is simulated at the scenario's
                # fault height itself; with feedback the levels are fixed numbers
                direct = (
                    grad_p[o][fault_idx]
                    if fault_idx is not None and not pipe.case.analysis.fault_feedback
                    else 0.0
                )
                gradient[o][w] = float(direct + a["fault"])
                params[w] = float(pipe.case.fault_height)
            else:
                i = names.index(w)
                gradient[o][w] = float(g_vehicle[i])
                params[w] = float(P[0][i])
    return GradientResult(values=values, gradient=gradient, parameters=params, timings=timings)
