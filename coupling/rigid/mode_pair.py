"""Both cracking modes' service life from one pass over the bottom fibre's response.

The top fibre's stress is minus the bottom fibre's (Kirchhoff plate; ARCHITECTURE.md,
Damage), so the top-down pass maximum is minus the bottom response's pass minimum:
``max_u (-R) = -min_u R``, the same numbers to the bit (negation is exact in floating
point and commutes with the products and sums of the superposition). One response per
slab and group gives both modes' peaks; everything after is
the tests' ``life_reference.service_life``'s arithmetic, per mode. It halves the cost of the
pass, the dominant stage of a run. The passes visit only the steer positions where each
node's extremes can lie for the forces at hand (:mod:`coupling.rigid.peak_candidates`: the
same numbers as the full pass, to the bit).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coupling.outputs import progress
from coupling.rigid.life import (
    LifeInputs,
    Rates,
    accumulate_years,
    constant_load_damage,
    damage_per_pass,
)
from coupling.rigid.measures import MODES
from coupling.rigid.one_pass import PassOperator
from coupling.rigid.peak_candidates import PeakCandidates, force_bounds
from coupling.shared.axle_forces import AxleForces


def pass_extremes(operator: PassOperator, forces: AxleForces, joints, slabs, candidates=None):
    """``(bottom, top)``: each node's pass maximum of the response and of its negative
    for each slab passed, per repetition group, as :meth:`PassOperator.pass_maximum`
    of ``operator`` and of ``operator.negated()`` give them. With ``candidates`` (a
    :class:`coupling.rigid.peak_candidates.PeakCandidates` whose bounds hold ``forces``) only
    at the positions kept there (the same numbers)."""
    if candidates is not None:
        return candidates.extremes(operator, forces, joints, slabs)

    def extremes(axles):
        high, low = [], []
        for s, k in enumerate(slabs):
            f = forces.at_steer(joints[k] + operator.u)[axles]
            R = np.einsum("ju,jun->un", f, operator.influence[axles])
            high.append(R.max(axis=0))
            low.append(-R.min(axis=0))
            progress.advance(f"slab {s + 1} of {len(slabs)}")
        return np.stack(high), np.stack(low)

    if operator.groups is None:
        return extremes(slice(None))
    parts = [extremes(slice(*g)) for g in operator.groups]
    return np.stack([p[0] for p in parts]), np.stack([p[1] for p in parts])


@dataclass(frozen=True)
class PairPass:
    """One fault height's pass of :func:`service_life_pair`: per mode (bottom-up, top-down)
    each node's pass maximum per slab ([n_groups,] n_slabs, n_nodes, Pa); its damage per
    vehicle pass is each year's, at the year's strength
    (:func:`coupling.rigid.life.accumulate_years`)."""

    peaks: tuple


def service_life_pair(inputs: LifeInputs) -> dict:
    """``{mode: (damage, load_stress, by_group)}`` as the tests' ``life_reference.service_life``
    with ``by_group=True`` gives them for the bottom fibre (``inputs.operator``,
    ``inputs.thermal``) and the top fibre (their negatives), from one pass per fault
    height (the year loop :func:`coupling.rigid.life.accumulate_years`).

    Parameters
    ----------
    inputs : coupling.rigid.life.LifeInputs
        The bottom fibre's life inputs (:class:`~coupling.rigid.one_pass.PassOperator`).

    Returns
    -------
    dict
        Per mode: damage (case, year, node), ``load_stress`` (case, node, Pa: the mean
        over slabs of the first year's pass maxima, of the largest group) and the damage
        per repetition group (case, year, group, node) or None.
    """
    x = inputs
    operator, joints, slabs = x.operator, x.joints, x.slabs
    thermals = (x.thermal, -x.thermal)
    grouped = operator.groups is not None
    static_forces = x.forces_by_level[0].as_static()
    bounds = force_bounds([*x.forces_by_level, static_forces], operator, joints, slabs)
    candidates = PeakCandidates.build(operator, *bounds)

    def rate(peak, thermal, strength: float):
        return damage_per_pass(peak, thermal, x.shares, strength, x.law)

    def pass_at(weights, forces) -> PairPass:
        return PairPass(pass_extremes(operator, forces, joints, slabs, candidates))

    def rate_at(state: PairPass, strength: float) -> Rates:
        pairs = zip(state.peaks, thermals, strict=True)
        return Rates(tuple(rate(p, t, strength) for p, t in pairs))

    cumulative, at_fault, _ = accumulate_years(x, pass_at, rate_at)  # (mode, year, [g,] node)

    def mean_stress(peak):  # mean over slabs; with groups, the largest group's
        mean = peak.mean(axis=-2)
        return mean.max(axis=0) if grouped else mean

    progress.note("moving constant load")
    static_peaks = pass_extremes(operator, static_forces, joints, slabs, candidates)
    first = at_fault[float(x.faults[0])]
    out = {}
    for m, mode in enumerate(MODES):
        dynamic = cumulative[m].sum(axis=1) if grouped else cumulative[m]
        static_by_group = constant_load_damage(
            x.passes, x.strength(), lambda s, m=m: rate(static_peaks[m], thermals[m], s)
        )
        static = static_by_group.sum(axis=1) if grouped else static_by_group
        out[mode] = (
            np.stack([dynamic, static]),
            np.stack([mean_stress(first.peaks[m]), mean_stress(static_peaks[m])]),
            np.stack([cumulative[m], static_by_group]) if grouped else None,
        )
    return out
