"""The rigid chain's one-mode service life written plainly: the reference the fast paths
are checked against.

:func:`damage_by_year` (one cracking mode, year by year), its VJP
:func:`damage_by_year_vjp`, :func:`service_life` (dynamic and static load) and
:func:`cracking_summary` are the straightforward forms of what
:func:`coupling.rigid.mode_pair.service_life_pair`,
:mod:`coupling.rigid.mode_pair_adjoint` and the pipeline's dataset compute faster; only
the tests call them, as oracles. The module also re-exports the public names of
:mod:`coupling.rigid.life`, so a test reads ``life.fault_by_year`` and
``life.damage_by_year`` from one place.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coupling.outputs import progress
from coupling.rigid.life import (  # noqa: F401 (re-exported for the tests)
    LifeInputs,
    combined_stress_ratio,
    combined_stress_ratio_vjp,
    damage_per_pass,
    damage_per_pass_vjp,
    fault_by_year,
    fault_by_year_vjp,
    mepdg_per_repetition,
    pass_average,
    pass_average_vjp,
    passes_per_year,
    same_slabs,
)
from coupling.rigid.one_pass import PassOperator
from coupling.shared.axle_forces import AxleForces
from coupling.shared.fault_levels import (
    level_weights,
    level_weights_vjp,
    mix_forces,
    mix_forces_vjp,
)
from pavement import damage


@dataclass
class PassesAtFault:
    """One fault height's pass, as :func:`damage_by_year` computed it: the weights of the
    fault levels, the mixed forces, each node's maximum load stress per slab (Pa) with
    the maximising positions (indices into the pass operator's ``u``, or None)."""

    weights: np.ndarray
    forces: AxleForces
    peak: np.ndarray
    index: np.ndarray | None


@dataclass
class LifeRecord:
    """What :func:`damage_by_year` keeps for :func:`damage_by_year_vjp`: its inputs and
    one :class:`PassesAtFault` per distinct fault height."""

    inputs: LifeInputs
    at_fault: dict
    #: cumulative damage per repetition group (year, group, node), None without groups
    by_group: np.ndarray | None = None


def damage_by_year(inputs: LifeInputs, keep: bool = True):
    """Cumulative Miner damage (year, node) of the moving dynamic load.

    For each year the forces are interpolated at that year's fault height
    (:mod:`coupling.shared.fault_levels`), each node's maximum load stress is taken for every slab
    passed (:meth:`PassOperator.pass_maximum`), the damage per pass follows at the year's
    modulus of rupture (:func:`damage_per_pass`, ``inputs.strength()``) and Miner's sum
    runs over the years
    (:func:`pavement.damage.miner_sum`): its own plain year loop, not
    :func:`coupling.rigid.life.accumulate_years`, so that it checks that one. Returns
    ``(damage, record)``; the record is what :func:`damage_by_year_vjp` needs (without
    ``keep`` it leaves out the maximising positions, whose search costs a little more).
    """
    operator: PassOperator = inputs.operator
    joints, slabs, fault_levels = inputs.joints, inputs.slabs, inputs.fault_levels
    forces_by_level, faults, passes = inputs.forces_by_level, inputs.faults, inputs.passes
    thermal, shares, law = inputs.thermal, inputs.shares, inputs.law
    strength = inputs.strength()
    at_fault: dict[float, PassesAtFault] = {}
    groups = () if operator.groups is None else (len(operator.groups),)
    rates = np.empty((faults.size, *groups, operator.influence.shape[2]))
    for y, f in enumerate(np.asarray(faults, float)):
        f = float(f)
        if f not in at_fault:
            progress.note(f"year {y + 1} of {faults.size}")
            weights = level_weights(fault_levels, f)[0]
            forces = mix_forces(forces_by_level, weights)
            if keep:
                peak, index = operator.pass_maximum(forces, joints, slabs, return_index=True)
            else:
                peak, index = operator.pass_maximum(forces, joints, slabs), None
            at_fault[f] = PassesAtFault(weights, forces, peak, index)
        rates[y] = damage_per_pass(at_fault[f].peak, thermal, shares, float(strength[y]), law)
    cumulative = damage.miner_sum(passes, rates)  # (year, [group,] node)
    by_group = cumulative if groups else None
    total = cumulative.sum(axis=1) if groups else cumulative
    return total, LifeRecord(inputs, at_fault, by_group)


def damage_by_year_vjp(record: LifeRecord, damage_bar: np.ndarray, *, with_thermal=False):
    """Vector-Jacobian product of :func:`damage_by_year`.

    ``damage_bar``: derivative with respect to the cumulative damage (year, node).
    Returns ``(level_force_bars, offsets_bar, faults_bar)``: the derivatives with respect
    to the forces at each fault level (arrays shaped like the forces), the axle offsets
    (per m) and each year's fault height (per m, through the interpolation weights); with
    ``with_thermal`` also the derivative with respect to the thermal stress of each
    gradient level (per Pa, (n_levels, n_nodes)).
    """
    if any(state.index is None for state in record.at_fault.values()):
        raise ValueError("damage_by_year ran with keep=False: no maximising positions kept")
    x = record.inputs
    operator, joints, slabs = x.operator, x.joints, x.slabs
    levels, by_level = x.fault_levels, x.forces_by_level
    faults, strength = np.asarray(x.faults, float), x.strength()
    rates_bar = damage.miner_sum_vjp(x.passes, damage_bar)
    if operator.groups is not None:  # the total is the sum over the groups
        rates_bar = np.repeat(rates_bar[:, None, :], len(operator.groups), axis=1)
    thermal_bar = np.zeros_like(np.asarray(x.thermal, float))
    level_bars = [np.zeros_like(f.force) for f in by_level]
    offsets_bar, faults_bar = np.zeros(by_level[0].force.shape[0]), np.zeros(faults.size)
    for y, f in enumerate(faults):  # year by year, each at its own strength
        state = record.at_fault[float(f)]
        peak_bar, level_thermal_bar = damage_per_pass_vjp(
            state.peak,
            x.thermal,
            x.shares,
            float(strength[y]),
            x.law,
            rates_bar[y],
            with_thermal=True,
        )
        thermal_bar += level_thermal_bar
        bar = operator.pass_maximum_vjp(state.forces, joints, slabs, state.index, peak_bar)
        mixed = mix_forces_vjp(by_level, state.weights, bar.force)
        for total, b in zip(level_bars, mixed.forces, strict=True):
            total += b
        offsets_bar += bar.offsets
        faults_bar[y] = level_weights_vjp(levels, float(f), mixed.weights)
    if with_thermal:
        return level_bars, offsets_bar, faults_bar, thermal_bar
    return level_bars, offsets_bar, faults_bar


def service_life(inputs: LifeInputs, by_group: bool = False):
    """Cumulative Miner damage (case, year, node) for the dynamic and the static load.

    The dynamic load as in :func:`damage_by_year`; the static load is the first level's
    forces at their static values. Returns ``(damage, load_stress)`` with
    ``load_stress`` (case, node) the mean over slabs of each node's pass-maximum load
    stress in the first year (with repetition groups, of the group with the largest).
    With ``by_group`` also the damage of each repetition group (case, year, group, node),
    None when the operator counts by vehicle; the damage is their sum.
    """
    dynamic, record = damage_by_year(inputs, keep=False)
    operator, joints, slabs, faults = inputs.operator, inputs.joints, inputs.slabs, inputs.faults
    thermal, shares, law, passes = inputs.thermal, inputs.shares, inputs.law, inputs.passes
    strength, forces_by_level = inputs.strength(), inputs.forces_by_level
    grouped = operator.groups is not None

    def mean_stress(peak):  # mean over slabs; with groups, the largest group's
        mean = peak.mean(axis=-2)
        return mean.max(axis=0) if grouped else mean

    first_peak = mean_stress(record.at_fault[float(faults[0])].peak)
    progress.note("moving constant load")
    static_peak = operator.pass_maximum(forces_by_level[0].as_static(), joints, slabs)
    static_rates = [damage_per_pass(static_peak, thermal, shares, s, law) for s in strength]
    static_by_group = damage.miner_sum(passes, np.stack(static_rates))
    static = static_by_group.sum(axis=1) if grouped else static_by_group
    out = np.stack([dynamic, static]), np.stack([first_peak, mean_stress(static_peak)])
    if not by_group:
        return out
    if not grouped:
        return (*out, None)
    return (*out, np.stack([record.by_group, static_by_group]))


def cracking_summary(cumulative_damage: np.ndarray, areas: np.ndarray, fractions: np.ndarray):
    """Cracking probability per node, area-weighted slab percentage and cracked area per region.

    ``cumulative_damage``: (..., n_nodes). Returns ``(probability, slab_percent,
    region_area)`` with shapes (..., n_nodes), (...), (..., n_regions) (m^2).
    """
    prob = np.asarray(damage.cracking_probability(cumulative_damage), float)
    slab_percent = 100.0 * damage.area_weighted_mean(prob, areas)
    region_area = np.einsum("...n,rn->...r", prob * areas, fractions)
    return prob, slab_percent, region_area
