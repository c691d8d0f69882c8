"""Service life under the principal-stress criterion: both cracking modes from one pass.

As :mod:`coupling.rigid.life` for a single stress component, except that the pass
(:class:`coupling.rigid.tensor_pass.TensorPassOperator`) already gives each node's maximum
principal stress of load plus curling for every gradient bin: the stress ratio of a
repetition is that peak over the year's MR, nothing is added afterwards. One pass gives the bottom
fibre's (bottom-up) and the top fibre's (top-down) peaks; results carry a mode axis
(:data:`coupling.rigid.tensor_pass.MODES`). Stresses in Pa; each stage has its
vector-Jacobian product beside it.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from coupling.outputs import progress
from coupling.rigid.life import (
    LifeInputs,
    Rates,
    accumulate_years,
    constant_load_damage,
    fault_states_vjp,
    pass_average,
    pass_average_vjp,
)
from coupling.rigid.tensor_pass import MODES, PrincipalPeaks
from coupling.shared.axle_forces import AxleForces
from pavement import damage


def damage_per_pass(peak, shares, modulus_of_rupture: float, law: str = "mepdg"):
    """Miner damage per vehicle pass at each node ([n_groups,] n_nodes) from the per-bin
    peaks ([n_groups,] n_bins, n_slabs, n_nodes) of one mode: the fatigue law of
    ``peak / MR`` (:func:`pavement.damage.damage_per_repetition`), weighted by the bins'
    traffic ``shares`` and averaged over the slabs (:func:`coupling.rigid.life.pass_average`)."""
    ratio = np.asarray(peak, float) / modulus_of_rupture
    return pass_average(np.asarray(damage.damage_per_repetition(ratio, law=law)), shares)


def damage_per_pass_vjp(peak, shares, modulus_of_rupture: float, law: str, rate_bar):
    """Vector-Jacobian product of :func:`damage_per_pass` in ``peak`` (per Pa)."""
    peak = np.asarray(peak, float)
    ratio = peak / modulus_of_rupture
    per_repetition_bar = pass_average_vjp(shares, peak.shape[-2], rate_bar)
    slope = damage.damage_per_repetition_slope(ratio, law=law)
    return per_repetition_bar * slope / modulus_of_rupture


@dataclass
class PrincipalAtFault:
    """One fault height's pass: level weights, mixed forces, the peaks (with maximising
    positions when kept), per mode in the order of :data:`coupling.rigid.tensor_pass.MODES`;
    the damage per pass is each year's, at its strength
    (:func:`coupling.rigid.life.accumulate_years`)."""

    weights: np.ndarray
    forces: AxleForces
    peaks: PrincipalPeaks


@dataclass
class PrincipalRecord:
    """What :func:`damage_by_year` keeps for :func:`damage_by_year_vjp`."""

    inputs: LifeInputs
    at_fault: dict
    #: cumulative damage per repetition group (mode, year, group, node), None without groups
    by_group: np.ndarray | None = None


def damage_by_year(inputs: LifeInputs, keep: bool = True):
    """Cumulative Miner damage (mode, year, node) of the moving dynamic load, both modes.

    As the tests' ``life_reference.damage_by_year``, through the year loop
    :func:`coupling.rigid.life.accumulate_years`; ``inputs.operator`` is the
    :class:`~coupling.rigid.tensor_pass.TensorPassOperator`, ``inputs.thermal`` the
    curling tensor of each bin (n_bins, 3, n_nodes, Pa)
    (:meth:`coupling.rigid.criteria.PrincipalCriterion.life_inputs`). Returns ``(damage,
    record)``; without ``keep`` the maximising positions are not kept (no gradient).
    """
    x = inputs
    operator = x.operator

    def pass_at(weights, forces) -> PrincipalAtFault:
        peaks = operator.pass_maximum(forces, x.joints, x.slabs, x.thermal, return_index=keep)
        return PrincipalAtFault(weights, forces, peaks)

    def rate_at(state: PrincipalAtFault, strength: float) -> Rates:
        peak = state.peaks.peak
        return Rates(tuple(damage_per_pass(peak[m], x.shares, strength, x.law) for m in MODES))

    cumulative, at_fault, _ = accumulate_years(x, pass_at, rate_at)  # (mode, year, [g,] n)
    grouped = operator.groups is not None
    by_group = cumulative if grouped else None
    total = cumulative.sum(axis=2) if grouped else cumulative
    return total, PrincipalRecord(x, at_fault, by_group)


def damage_by_year_vjp(record: PrincipalRecord, damage_bar: np.ndarray, *, with_thermal=False):
    """Vector-Jacobian product of :func:`damage_by_year`.

    ``damage_bar``: derivative with respect to the cumulative damage (mode, year, node).
    Returns a :class:`coupling.rigid.cotangents.LifeCotangent`: the derivatives with
    respect to each fault level's forces, the axle offsets and each year's fault (as
    :func:`coupling.rigid.life.fault_states_vjp`); with ``with_thermal`` also with respect
    to the curling tensor of each bin (``thermal``, per Pa, (n_bins, 3, n_nodes)).
    """
    if any(state.peaks.index is None for state in record.at_fault.values()):
        raise ValueError("damage_by_year ran with keep=False: no maximising positions kept")
    x = record.inputs
    operator, joints, slabs = x.operator, x.joints, x.slabs
    faults = np.asarray(x.faults, float)
    damage_bar = np.asarray(damage_bar, float)
    rates_bar = np.stack([damage.miner_sum_vjp(x.passes, b) for b in damage_bar])
    if operator.groups is not None:  # the total is the sum over the groups
        rates_bar = np.repeat(rates_bar[:, :, None, :], len(operator.groups), axis=2)
    thermal_bar = np.zeros_like(np.asarray(x.thermal, float))

    def pass_vjp(state: PrincipalAtFault, strength: float, rate_bar: np.ndarray):
        peak_bar = {
            m: damage_per_pass_vjp(state.peaks.peak[m], x.shares, strength, x.law, rate_bar[i])
            for i, m in enumerate(MODES)
        }
        bar, t_bar = operator.pass_maximum_vjp(
            state.forces, joints, slabs, x.thermal, state.peaks.index, peak_bar
        )
        thermal_bar[:] += t_bar
        return bar

    bar = fault_states_vjp(
        record.at_fault,
        faults,
        x.strength(),
        x.fault_levels,
        x.forces_by_level,
        lambda ys: rates_bar[:, ys].sum(axis=1),
        pass_vjp,
    )
    return replace(bar, thermal=thermal_bar) if with_thermal else bar


def service_life(inputs: LifeInputs):
    """Cumulative Miner damage of the dynamic and the static load, per mode.

    Returns ``{mode: (damage, load_stress, by_group)}`` shaped as the tests'
    ``life_reference.service_life`` with ``by_group=True`` returns them: damage (case,
    year, node); ``load_stress`` (case, node, Pa) the mean over slabs of each node's
    pass-maximum principal stress of the load alone in the first year (of the group with
    the largest); damage per group (case, year, group, node) or None. ``inputs`` as for
    :func:`damage_by_year`.
    """
    x = inputs
    operator, joints, slabs, thermal = x.operator, x.joints, x.slabs, x.thermal
    dynamic, record = damage_by_year(x, keep=False)
    grouped = operator.groups is not None
    static_forces = x.forces_by_level[0].as_static()
    progress.note("moving constant load")
    static = operator.pass_maximum(static_forces, joints, slabs, thermal)
    no_curl = np.zeros((1, *np.shape(thermal)[1:]))
    load_only = [
        operator.pass_maximum(f, joints, slabs, no_curl)
        for f in (record.at_fault[float(x.faults[0])].forces, static_forces)
    ]

    def mean_stress(peak):  # the one bin; mean over slabs; with groups, the largest group's
        mean = peak[..., 0, :, :].mean(axis=-2)
        return mean.max(axis=0) if grouped else mean

    out = {}
    for i, m in enumerate(MODES):

        def static_rate(strength: float, m=m):
            return damage_per_pass(static.peak[m], x.shares, strength, x.law)

        static_by_group = constant_load_damage(x.passes, x.strength(), static_rate)
        static_total = static_by_group.sum(axis=1) if grouped else static_by_group
        stress = np.stack([mean_stress(p.peak[m]) for p in load_only])
        groups = np.stack([record.by_group[i], static_by_group]) if grouped else None
        out[m] = np.stack([dynamic[i], static_total]), stress, groups
    return out
