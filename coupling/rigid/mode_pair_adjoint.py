"""Both cracking modes' damage by year from one pass, kept for the gradient, and its
vector-Jacobian product for several outputs at once.

Forward: the dynamic damage of :func:`coupling.rigid.mode_pair.service_life_pair` (the same
numbers to the bit: the pass at the candidate steer positions of
:mod:`coupling.rigid.peak_candidates`, then :func:`coupling.rigid.life.damage_per_pass` per mode and
Miner's sum), plus each node's maximising steer position per slab and repetition group.
The candidates hold every position whose response can reach the extreme (ties within
rounding included), in increasing order, so the first maximising candidate is the first
maximising position of the full pass (:meth:`coupling.rigid.one_pass.PassOperator.pass_maximum`
with ``return_index``, ties broken the same way); the top fibre's maximum is minus the
bottom response's minimum, at the first minimising position.

Backward (:func:`damage_by_year_pair_vjp`): the tests' ``life_reference.damage_by_year_vjp`` of
both modes for a stack of output seeds. The fatigue law's slope is evaluated once per
pass and strength (a year's modulus of rupture, :meth:`coupling.rigid.life.LifeInputs.strength`),
with the damage (not once per output and mode); the seeds of all outputs go
through the pass maximum together (the influence, its slope and the forces at the
maximising positions gathered once per fault state), and their scatter onto the force
histories is one ``bincount``. The chain is linear after the fatigue law, so the
products are those of the per-output sweep, summed in another order (equal to rounding).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coupling.outputs import progress
from coupling.rigid.cotangents import LifeCotangent
from coupling.rigid.life import (
    LifeInputs,
    Rates,
    accumulate_years,
    combined_stress_ratio,
    pass_average,
    sweep_fault_states,
)
from coupling.rigid.measures import MODES
from coupling.rigid.one_pass import PassOperator
from coupling.rigid.peak_candidates import PeakCandidates, force_bounds
from coupling.shared.axle_forces import AxleForces
from coupling.shared.fault_levels import level_weights
from pavement import damage


@dataclass
class PairState:
    """One fault height's pass for both modes: the level weights, the mixed forces, per
    mode the pass maxima and the maximising steer positions (indices into the operator's
    ``u``), each (n_groups, n_slabs, n_nodes). Its damage per pass at a strength is a
    :class:`coupling.rigid.life.Rates` whose ``gain`` (n_groups, n_slabs, n_nodes) is
    d(damage per pass of node n) / d(peak load stress) (per Pa), the fatigue law's slope
    weighted by the bins' traffic shares and averaged over the slabs."""

    weights: np.ndarray
    forces: AxleForces
    peaks: tuple
    index: tuple


@dataclass
class PairRecord:
    """What :func:`damage_by_year_pair` keeps for :func:`damage_by_year_pair_vjp`: its
    inputs, one :class:`PairState` per distinct fault height and its
    :class:`coupling.rigid.life.Rates` per distinct (fault height, strength)."""

    inputs: LifeInputs
    at_fault: dict
    at_strength: dict


def _full_extremes(operator: PassOperator, f: np.ndarray, axles: slice):
    """The full pass's maximum and minimum per node with their first positions."""
    R = np.einsum("ju,jun->un", f[axles], operator.influence[axles])
    return R.max(axis=0), R.argmax(axis=0), R.min(axis=0), R.argmin(axis=0)


def extremes_with_index(candidates: PeakCandidates, operator: PassOperator, forces, joints, slabs):
    """``(bottom, top, bottom_index, top_index)``, each (n_groups, n_slabs, n_nodes) with a
    group axis also without groups: the pass maximum of the response and of its negative
    (as :meth:`coupling.rigid.peak_candidates.PeakCandidates.extremes`) and the first steer
    positions reaching them (as :meth:`coupling.rigid.one_pass.PassOperator.pass_maximum` of
    ``operator`` and of ``operator.negated()`` with ``return_index``). The slabs within
    the candidates' bounds are evaluated together at the candidates
    (:meth:`coupling.rigid.peak_candidates.NodePositions.extreme_with_index`); a slab whose
    forces leave the bounds is searched over every position."""
    slabs = np.asarray(slabs)
    n_u = operator.u.size
    s = (np.asarray(joints, float)[slabs][:, None] + operator.u).ravel()
    f = forces.at_steer(s).reshape(-1, slabs.size, n_u)  # (n_axles, n_slabs, n_u)
    lo, hi = candidates.lo[:, None], candidates.hi[:, None]
    covered = np.all((f >= lo) & (f <= hi), axis=(0, 2))  # per slab
    shape = (len(candidates.groups), slabs.size, candidates.groups[0].upper.start.size)
    high, low = np.empty(shape), np.empty(shape)
    i_high, i_low = np.empty(shape, int), np.empty(shape, int)
    inside = np.flatnonzero(covered)
    for g, group in enumerate(candidates.groups):
        if inside.size:
            fg = f[group.axles][:, inside]
            high[g, inside], i_high[g, inside] = group.upper.extreme_with_index(fg, True)
            low[g, inside], i_low[g, inside] = group.lower.extreme_with_index(fg, False)
        for k in np.flatnonzero(~covered):
            high[g, k], i_high[g, k], low[g, k], i_low[g, k] = _full_extremes(
                operator, f[:, k], group.axles
            )
        low[g] *= -1.0
        progress.advance(f"slab {slabs.size} of {slabs.size}", slabs.size)  # all at once
    return high, low, i_high, i_low


def _rate_and_gain(peak, thermal, shares, modulus_of_rupture: float, law: str, n_slabs: int):
    """Damage per pass (:func:`coupling.rigid.life.damage_per_pass`, the same numbers) and its
    derivative in each peak per unit derivative of the damage per pass (``gain``, per Pa):
    ``peak`` ([n_groups,] n_slabs, n_nodes, Pa), ``thermal`` (n_bins, n_nodes, Pa)."""
    ratio = combined_stress_ratio(peak, thermal, modulus_of_rupture)
    if str(law).lower() == "mepdg":  # one gradient level at a time, in place (the same numbers)
        if np.isnan(ratio).any():
            raise ValueError("stress_ratio: contains NaN")
        ratio = np.ascontiguousarray(ratio)  # (it is): the blocks below are views of it
        per_repetition, slope = np.empty_like(ratio), ratio
        blocks = ratio.reshape(-1, *ratio.shape[-2:])
        values = per_repetition.reshape(blocks.shape)
        zero_below, mask = damage.mepdg_zero_below(), np.empty(ratio.shape[-2:], bool)
        for block, value in zip(blocks, values, strict=True):
            damage.mepdg_damage_with_slope_in_place(block, value, zero_below=zero_below, mask=mask)
    else:
        per_repetition, slope = damage.damage_per_repetition_with_slope(ratio, law=law)
    rate = pass_average(per_repetition, shares)
    gain = np.einsum("b,...bsn->...sn", np.asarray(shares, float), slope)
    gain /= n_slabs * modulus_of_rupture
    return rate, gain


def damage_by_year_pair(inputs: LifeInputs, levels_used=None):
    """Cumulative Miner damage (mode, year, node) of the moving dynamic load, bottom-up
    (``inputs.operator``, ``inputs.thermal``: the bottom fibre's) and top-down (their
    negatives), as the tests' ``life_reference.damage_by_year`` gives each mode (the same
    numbers), and the :class:`PairRecord` for :func:`damage_by_year_pair_vjp`.

    Parameters
    ----------
    inputs : coupling.rigid.life.LifeInputs
        The bottom fibre's (:meth:`coupling.rigid.pipeline.Pipeline.life_inputs`); the
        years run through :func:`coupling.rigid.life.accumulate_years`.
    levels_used : sequence of int, optional
        Indices of the fault levels whose forces bound the pass (default: all; levels no
        year mixes in may be left out).

    Returns
    -------
    total : numpy.ndarray
        (mode, year, node), summed over the repetition groups.
    record : PairRecord
    """
    x = inputs
    operator, joints, slabs = x.operator, x.joints, x.slabs
    grouped = operator.groups is not None
    thermals = (x.thermal, -x.thermal)
    used = range(len(x.forces_by_level)) if levels_used is None else levels_used
    bounds = force_bounds([x.forces_by_level[i] for i in used], operator, joints, slabs)
    candidates = PeakCandidates.build(operator, *bounds)

    def pass_at(weights, forces) -> PairState:
        high, low, i_high, i_low = extremes_with_index(candidates, operator, forces, joints, slabs)
        return PairState(weights, forces, (high, low), (i_high, i_low))

    def rate_at(state: PairState, strength: float) -> Rates:
        parts = [
            _rate_and_gain(p if grouped else p[0], t, x.shares, strength, x.law, len(slabs))
            for p, t in zip(state.peaks, thermals, strict=True)
        ]
        gain = tuple(g if grouped else g[None] for _, g in parts)
        return Rates(tuple(r for r, _ in parts), gain)

    cumulative, at_fault, at_strength = accumulate_years(x, pass_at, rate_at)  # (m, y, [g,] n)
    total = cumulative.sum(axis=2) if grouped else cumulative
    return total, PairRecord(x, at_fault, at_strength)


def _interval(grid: np.ndarray, s: np.ndarray):
    """Interval index and weight of linear interpolation on ``grid`` at ``s`` (the
    interval ``np.interp`` uses; clamped)."""
    i = np.clip(np.searchsorted(grid, s, side="right") - 1, 0, grid.size - 2)
    w = np.clip((s - grid[i]) / (grid[i + 1] - grid[i]), 0.0, 1.0)
    return i, w


def _pass_vjp(record: PairRecord, state: PairState, gains: tuple, rate_bar: np.ndarray):
    """Cotangents of one state's mixed forces (n_out, n_axles, n_distance) and of the
    axle offsets (n_out, n_axles), and the derivative in each mode's thermal stress
    summed over the bins (n_out, mode, node), from ``rate_bar`` (n_out, mode, node):
    the derivative with respect to the damage per pass (the same for every group) at
    the strength whose ``gains`` (per mode, :class:`coupling.rigid.life.Rates`) are given.

    As :meth:`coupling.rigid.one_pass.PassOperator.pass_maximum_vjp` of each mode's operator
    (the top fibre's is the negated one): the interpolation intervals, the forces and
    the influence and its slope at the maximising positions are gathered once for all
    outputs, from the slabs' steer positions ``joint + u``."""
    x = record.inputs
    operator, forces = x.operator, state.forces
    joints = np.asarray(x.joints, float)[np.asarray(x.slabs)]
    n_out = rate_bar.shape[0]
    n_ax, n_d = forces.force.shape
    n_u, n_nodes = operator.influence.shape[1:]
    groups = operator.groups or ((0, n_ax),)
    steer = joints[:, None] + operator.u[None, :]  # (slab, u): the pass's steer positions
    i_su, w_su = (a.ravel() for a in _interval(forces.distance, steer.ravel()))
    f_su = forces.at_steer(steer.ravel())  # (axle, slab * u)
    slab_start = (np.arange(joints.size) * n_u)[:, None]
    offsets_bar = np.zeros((n_out, n_ax))
    thermal_bar = np.zeros((n_out, len(MODES), n_nodes))
    where = [[] for _ in range(n_ax)]
    amount = [[] for _ in range(n_ax)]  # per axle: (slab * node) values per unit rate_bar
    rows = [[] for _ in range(n_ax)]  # per axle: (mode, rate_bar's node) of each value
    for m, sign in enumerate((1.0, -1.0)):
        if not np.any(rate_bar[:, m]):
            continue
        gain = gains[m]
        thermal_bar[:, m] = rate_bar[:, m] * gain.sum(axis=(0, 1))
        for g, (lo, hi) in enumerate(groups):
            index = state.index[m][g]  # (n_slabs, n_nodes)
            at_su = (slab_start + index).ravel()  # into (slab, u)
            at_un = (index * n_nodes + np.arange(n_nodes)).ravel()  # into (u, node)
            i, w = i_su[at_su], w_su[at_su]
            weight = sign * gain[g].ravel()
            for j in range(lo, hi):
                a = operator.influence[j].ravel().take(at_un) * weight
                b = operator.slope[j].ravel().take(at_un) * weight * f_su[j].take(at_su)
                offsets_bar[:, j] -= rate_bar[:, m] @ b.reshape(-1, n_nodes).sum(axis=0)
                where[j] += [i, i + 1]
                amount[j] += [(1.0 - w) * a, w * a]
                rows[j].append(m)
    force_bar = np.zeros((n_out, n_ax, n_d))
    for j in range(n_ax):
        if not where[j]:
            continue
        cells = np.concatenate(where[j])
        for o in range(n_out):
            scale = np.concatenate(
                [np.tile(rate_bar[o, m], joints.size) for m in rows[j] for _ in (0, 1)]
            )
            force_bar[o, j] = np.bincount(cells, np.concatenate(amount[j]) * scale, minlength=n_d)
    return force_bar, offsets_bar, thermal_bar


def damage_by_year_pair_vjp(record: PairRecord, damage_bar: np.ndarray):
    """Vector-Jacobian product of :func:`damage_by_year_pair` for ``n_out`` seeds at once.

    ``damage_bar``: (n_out, mode, year, node), the derivatives of each output with respect
    to the cumulative damage. Returns a :class:`coupling.rigid.cotangents.LifeCotangent`
    ``(forces, offsets, faults, thermal)``: per fault level the derivatives with respect
    to its forces (n_out,
    n_axles, n_distance), with respect to the axle offsets (n_out, n_axles, per m), each
    year's fault height (n_out, year, per m) and each mode's thermal stress summed over
    the gradient bins (n_out, mode, node, per Pa; the top-down mode's thermal stress is
    minus the bottom fibre's). As the tests' ``life_reference.damage_by_year_vjp`` per output and
    mode, with the fault states differentiated as
    :func:`coupling.rigid.life.fault_states_vjp` does.
    """
    x = record.inputs
    levels, by_level = x.fault_levels, x.forces_by_level
    faults = np.asarray(x.faults, float)
    damage_bar = np.asarray(damage_bar, float)
    n_out = damage_bar.shape[0]
    # (year, out, mode, node): the derivative with respect to each year's damage per pass
    rates_bar = damage.miner_sum_vjp(x.passes, np.moveaxis(damage_bar, 2, 0))
    n_ax = by_level[0].force.shape[0]
    level_bars = [np.zeros((n_out, *f.force.shape)) for f in by_level]
    offsets_bar = np.zeros((n_out, n_ax))
    faults_bar = np.zeros((n_out, faults.size))
    thermal_bar = np.zeros((n_out, len(MODES), damage_bar.shape[-1]))
    level_forces = np.stack([f.force for f in by_level])

    def backward(state, strength: float, rate_bar, fault: float):
        gains = record.at_strength[fault, strength].gain
        force_bar, off, therm = _pass_vjp(record, state, gains, rate_bar)
        for total, w in zip(level_bars, state.weights, strict=True):
            if w:
                total += w * force_bar
        offsets_bar[:] += off
        thermal_bar[:] += therm
        weights_bar = np.einsum("lad,oad->ol", level_forces, force_bar)
        return weights_bar @ level_weights(levels, fault)[1]

    def rate_bar_of(years):
        return rates_bar[years].sum(axis=0)

    strength = x.strength()
    sweep_fault_states(record.at_fault, faults, strength, levels, rate_bar_of, backward, faults_bar)
    return LifeCotangent(level_bars, offsets_bar, faults_bar, thermal_bar)
