"""Service life: traffic by year, fault growth (eq. 2-3), Miner's fatigue sum, cracking.

All arrays SI. Stresses in Pa, areas in m^2, fault heights in m. The stages that the
gradient differentiates have their vector-Jacobian product beside them (``*_vjp``:
given the derivative of a scalar output with respect to the stage's result, the
derivatives with respect to its inputs).

Every rigid life stage (:mod:`coupling.rigid.mode_pair`,
:mod:`coupling.rigid.mode_pair_adjoint`, :mod:`coupling.rigid.principal_life`) takes one
frozen :class:`LifeInputs` and runs the years through :func:`accumulate_years`; their
products run back over the fault states through :func:`sweep_fault_states`. The concrete's
strength is each year's (:meth:`LifeInputs.strength`, MEPDG's gain with age or the 28-day
value every year): a fault height's pass maxima serve every year at that fault, the
damage per pass is taken at each year's modulus of rupture.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from coupling.outputs import progress
from coupling.rigid.cotangents import LifeCotangent
from coupling.shared.axle_forces import AxleForces
from coupling.shared.fault_levels import (
    level_weights,
    level_weights_vjp,
    mix_forces,
    mix_forces_vjp,
)
from coupling.shared.repetitions import passes_per_year  # noqa: F401 (the traffic it sums)
from pavement import damage


@dataclass(frozen=True, eq=False)
class LifeInputs:
    """The inputs of the rigid chain's service life, one frozen object.

    Built once for the forces at the fault levels and a lateral wander point
    (:meth:`coupling.rigid.pipeline.Pipeline.life_inputs`, or the stress criterion's
    :meth:`coupling.rigid.criteria.ComponentCriterion.life_inputs`) and passed whole to
    every life stage (:func:`accumulate_years`,
    :func:`coupling.rigid.mode_pair.service_life_pair`,
    :func:`coupling.rigid.mode_pair_adjoint.damage_by_year_pair`,
    :func:`coupling.rigid.principal_life.service_life`, ...) and kept in their records
    for the vector-Jacobian products; ``dataclasses.replace(inputs, operator=...,
    thermal=...)`` gives another fibre's or criterion's.

    Parameters
    ----------
    operator : PassOperator or TensorPassOperator
        The pass over the analysed slab (of the cracking mode's fibre).
    joints : numpy.ndarray
        Road positions of the transverse joints (m).
    slabs : numpy.ndarray
        Indices of the slabs evaluated.
    fault_levels : numpy.ndarray
        Fault heights (m) the truck was simulated at.
    forces_by_level : list of AxleForces
        The truck's forces at each fault level (N).
    faults : numpy.ndarray
        Fault height (m) at the end of each year.
    passes : numpy.ndarray
        Vehicle passes in each year.
    thermal : numpy.ndarray
        Curling stress of each gradient bin (Pa), of the mode's fibre: (n_bins, n_nodes),
        or the curling tensor (n_bins, 3, n_nodes) under the principal criterion.
    shares : numpy.ndarray
        Traffic share of each gradient bin (sum 1).
    modulus_of_rupture : float or numpy.ndarray
        Concrete modulus of rupture (Pa) of each year (n_years,), or one for every year:
        :meth:`strength` gives it per year (the pipeline's: at each year's middle age,
        :meth:`coupling.rigid.slab_inputs.SlabInputs.strength_by_year`).
    law : str
        The fatigue law's name (:func:`pavement.damage.damage_per_repetition`).
    """

    operator: object
    joints: np.ndarray
    slabs: np.ndarray
    fault_levels: np.ndarray
    forces_by_level: list
    faults: np.ndarray
    passes: np.ndarray
    thermal: np.ndarray
    shares: np.ndarray
    modulus_of_rupture: float | np.ndarray
    law: str

    def strength(self) -> np.ndarray:
        """The modulus of rupture (Pa) of each year, (n_years,)."""
        n = np.shape(self.faults)
        return np.broadcast_to(np.asarray(self.modulus_of_rupture, float), n)


def accumulate_years(
    inputs: LifeInputs,
    pass_at: Callable[[np.ndarray, AxleForces], Any],
    rate_at: Callable[[Any, float], Any],
):
    """The year loop of the rigid service life: every forward life stage runs this one.

    Year by year the fault height (``inputs.faults``) sets the mix of the fault levels'
    forces (:func:`coupling.shared.fault_levels.level_weights`,
    :func:`~coupling.shared.fault_levels.mix_forces`). A fault height met for the first
    time gets its pass, ``pass_at(weights, forces)`` (its result kept: the pass maxima);
    the years at a fault height met before reuse it. The damage per vehicle pass is the
    year's: ``rate_at(state, strength)`` of the fault's pass at the year's modulus of
    rupture (:meth:`LifeInputs.strength`), once per distinct (fault height, strength);
    its result has ``rate``, each cracking mode's damage per vehicle pass ([n_groups,]
    n_nodes) in the order of :data:`coupling.rigid.measures.MODES`. Miner's sum then runs
    over the years (:func:`pavement.damage.miner_sum`).

    The backward sweep (:func:`sweep_fault_states`) is a loop of its own: it runs over
    the distinct fault heights and strengths, not the years (a year on its own only where
    the level weights move with the fault).

    Parameters
    ----------
    inputs : LifeInputs
        The life's inputs.
    pass_at : callable
        ``pass_at(weights, forces)``: one fault height's pass, from the level weights
        (n_levels,) and the mixed forces.
    rate_at : callable
        ``rate_at(state, strength)``: the damage per pass of ``pass_at``'s result at the
        modulus of rupture ``strength`` (Pa).

    Returns
    -------
    cumulative : numpy.ndarray
        Cumulative Miner damage per mode (mode, year, [group,] node).
    at_fault : dict
        ``{fault height (m): pass_at's result}``, in the order first met.
    at_strength : dict
        ``{(fault height (m), strength (Pa)): rate_at's result}``, in the order first met.
    """
    faults = np.asarray(inputs.faults, float)
    strength = inputs.strength()
    at_fault: dict[float, Any] = {}
    at_strength: dict[tuple[float, float], Any] = {}
    rates = None
    for y, f in enumerate(faults):
        f, s = float(f), float(strength[y])
        if f not in at_fault:
            progress.note(f"year {y + 1} of {faults.size}")
            weights = level_weights(inputs.fault_levels, f)[0]
            at_fault[f] = pass_at(weights, mix_forces(inputs.forces_by_level, weights))
        if (f, s) not in at_strength:
            at_strength[f, s] = rate_at(at_fault[f], s)
        rate = at_strength[f, s].rate
        if rates is None:
            rates = np.empty((len(rate), faults.size, *np.shape(rate[0])))
        for m, r in enumerate(rate):
            rates[m, y] = r
    cumulative = np.stack([damage.miner_sum(inputs.passes, r) for r in rates])
    return cumulative, at_fault, at_strength


@dataclass(frozen=True)
class Rates:
    """``rate_at``'s result (:func:`accumulate_years`): each mode's damage per vehicle
    pass ([n_groups,] n_nodes) at one fault height and strength; ``gain``, where kept, the
    derivative of the damage per pass in each pass maximum (per Pa)."""

    rate: tuple
    gain: tuple | None = None


def constant_load_damage(passes, strength, rate_at) -> np.ndarray:
    """Cumulative Miner damage (year, [group,] node) of a load whose pass maxima are the
    same every year (the moving constant load): ``rate_at(s)``, its damage per pass at
    the modulus of rupture ``s`` (Pa), once per distinct strength of ``strength`` (Pa,
    (n_years,)), each year at its own."""
    strength = np.asarray(strength, float)
    values = list(dict.fromkeys(strength.tolist()))
    by_value = {s: rate_at(s) for s in values}
    if len(values) == 1:
        rate = by_value[values[0]]
        return damage.miner_sum(passes, np.broadcast_to(rate, (strength.size, *rate.shape)))
    return damage.miner_sum(passes, np.stack([by_value[s] for s in strength.tolist()]))


def fault_by_year(
    passes: np.ndarray,
    *,
    initial_fault: float,
    feedback: bool,
    doweled: bool,
    thickness: float,
    joint_spacing: float,
    subgrade: str,
    subbase: str,
    traffic_term: str = "cumulative_passes",
    growth_from: str = "equivalent_age",
) -> np.ndarray:
    """Fault height (m) at the end of each year.

    Without feedback the fault stays at ``initial_fault``. With feedback it follows the
    faulting model (eq. 2 undoweled, eq. 3 doweled; ``traffic_term`` as in
    :func:`pavement.damage.fault_undoweled`) from the traffic at which the model reaches
    ``initial_fault`` (``growth_from="equivalent_age"``, the traffic before the analysis
    at the first year's rate: :meth:`pavement.damage.JointFaulting.fault_history`), so
    a 0.5 in fault grows as a 0.5 in fault would. At or below eq. 2's constant
    (0.0403 in), and with ``growth_from="age_zero"``, the model's growth since age zero
    is added to ``initial_fault``. A doweled fault eq. 3 never reaches: ScenarioError
    naming ``pavement.fault_height``.
    """
    years = passes.size
    if not feedback:
        return np.full(years, float(initial_fault))
    model = damage.JointFaulting(
        thickness, joint_spacing, subgrade, subbase, doweled=doweled, traffic_term=traffic_term
    )
    return model.fault_history(
        initial_fault, passes, growth_from=growth_from, name="pavement.fault_height"
    )


def fault_by_year_vjp(
    fault_bar: np.ndarray,
    passes: np.ndarray,
    *,
    initial_fault: float,
    feedback: bool,
    doweled: bool,
    thickness: float,
    joint_spacing: float,
    subgrade: str,
    subbase: str,
    traffic_term: str = "cumulative_passes",
    growth_from: str = "equivalent_age",
) -> float:
    """Vector-Jacobian product of :func:`fault_by_year` in ``initial_fault`` (same
    arguments, and ``fault_bar``, the derivative with respect to each year's fault).

    Without feedback, or when the growth is added to the initial fault, every year's
    fault moves one for one with it (the sum of ``fault_bar``). From the equivalent
    traffic ``N0``, undoweled: ``d fault_y / d f0 = JF'(N0 + N_y) / JF'(N0)``; doweled
    through the equivalent age
    (:meth:`pavement.damage.JointFaulting.fault_history_derivative`).
    """
    fault_bar = np.asarray(fault_bar, float)
    if not feedback:
        return float(np.sum(fault_bar))
    model = damage.JointFaulting(
        thickness, joint_spacing, subgrade, subbase, doweled=doweled, traffic_term=traffic_term
    )
    slope = model.fault_history_derivative(
        initial_fault, passes, growth_from=growth_from, name="pavement.fault_height"
    )
    return float(slope @ fault_bar)


def combined_stress_ratio(
    traffic_stress: np.ndarray, thermal_stress: np.ndarray, modulus_of_rupture: float
) -> np.ndarray:
    """Stress ratio of a pass, (load + thermal stress) / MR: (..., n_levels, n_slabs, n_nodes).

    ``traffic_stress``: (..., n_slabs, n_nodes) maximum load stress per slab passed (Pa),
    with any leading axes (the repetition groups); ``thermal_stress``: (n_levels,
    n_nodes) thermal stress at each gradient level (Pa), constant during a pass; tension
    positive.
    """
    total = traffic_stress[..., None, :, :] + thermal_stress[:, None, :]
    return np.divide(total, modulus_of_rupture, out=total)


def combined_stress_ratio_vjp(ratio_bar: np.ndarray, modulus_of_rupture: float):
    """Vector-Jacobian product of :func:`combined_stress_ratio`: ``(traffic_bar,
    thermal_bar)`` (per Pa) from the derivative with respect to the stress ratios."""
    ratio_bar = np.asarray(ratio_bar, float)
    thermal_bar = ratio_bar.reshape(-1, *ratio_bar.shape[-3:]).sum(axis=(0, 2))
    return ratio_bar.sum(axis=-3) / modulus_of_rupture, thermal_bar / modulus_of_rupture


def pass_average(per_repetition: np.ndarray, shares: np.ndarray) -> np.ndarray:
    """Damage per vehicle pass at each node: the damage of one repetition
    (..., n_levels, n_slabs, n_nodes) weighted by the traffic share of each
    thermal-gradient level and averaged over the slabs passed; (..., n_nodes)."""
    return np.einsum("g,...gsn->...n", shares, per_repetition) / per_repetition.shape[-2]


def pass_average_vjp(shares: np.ndarray, n_slabs: int, rate_bar: np.ndarray) -> np.ndarray:
    """Vector-Jacobian product of :func:`pass_average` in ``per_repetition``:
    (..., n_levels, n_slabs, n_nodes) from the derivative with respect to the damage per
    pass (..., n_nodes)."""
    shares = np.asarray(shares, float)
    rate_bar = np.asarray(rate_bar, float)
    per_level = shares[:, None, None] * rate_bar[..., None, None, :] / n_slabs
    shape = (*rate_bar.shape[:-1], shares.size, n_slabs, rate_bar.shape[-1])
    return np.broadcast_to(per_level, shape)


def damage_per_pass(
    traffic_stress: np.ndarray,
    thermal_stress: np.ndarray,
    shares: np.ndarray,
    modulus_of_rupture: float,
    law: str = "mepdg",
) -> np.ndarray:
    """Miner damage per vehicle pass at each node, averaged over the slabs passed.

    ``traffic_stress``: (..., n_slabs, n_nodes) maximum load stress per slab passed (Pa),
    one per repetition group on the leading axes (the result then keeps them);
    ``thermal_stress``: (n_levels, n_nodes) thermal stress at each gradient level;
    ``shares``: (n_levels,) share of traffic at each level. The stress of a pass is
    load plus thermal stress (:func:`combined_stress_ratio`), its damage that of the
    fatigue law (:func:`pavement.damage.damage_per_repetition`), averaged by
    :func:`pass_average`.
    """
    if str(law).lower() == "mepdg":
        per_repetition = mepdg_per_repetition(traffic_stress, thermal_stress, modulus_of_rupture)
        return pass_average(per_repetition, shares)
    ratio = combined_stress_ratio(traffic_stress, thermal_stress, modulus_of_rupture)
    per_repetition = np.asarray(damage.damage_per_repetition(ratio, law=law))
    return pass_average(per_repetition, shares)


def mepdg_per_repetition(traffic_stress, thermal_stress, modulus_of_rupture: float):
    """The MEPDG damage of one repetition (..., n_levels, n_slabs, n_nodes) of
    :func:`combined_stress_ratio`'s stress ratios, the same numbers as
    :func:`pavement.damage.damage_per_repetition` gives, computed one gradient level and
    leading index at a time in place (a block that stays in the processor's cache)."""
    traffic = np.asarray(traffic_stress, float)
    thermal = np.asarray(thermal_stress, float)
    if np.isnan(traffic).any() or np.isnan(thermal).any():
        raise ValueError("stress_ratio: contains NaN")
    n_levels, tail = thermal.shape[0], traffic.shape[-2:]
    if tail[0] > 1 and same_slabs(traffic):  # the moving constant load: once, repeated
        one = mepdg_per_repetition(traffic[..., :1, :], thermal, modulus_of_rupture)
        return np.repeat(one, tail[0], axis=-2)
    out = np.empty((*traffic.shape[:-2], n_levels, *tail))
    blocks, peaks = out.reshape(-1, n_levels, *tail), traffic.reshape(-1, *tail)
    zero_below, mask = damage.mepdg_zero_below(), np.empty(tail, bool)
    for i in range(peaks.shape[0]):
        for level in range(n_levels):
            block = blocks[i, level]
            np.add(peaks[i], thermal[level], out=block)
            np.divide(block, modulus_of_rupture, out=block)
            damage.mepdg_damage_in_place(block, zero_below=zero_below, mask=mask)
    return out


def same_slabs(stress: np.ndarray) -> bool:
    """Whether every slab's row (axis -2) of ``stress`` equals the first's."""
    first = stress[..., :1, :]
    return bool(np.array_equal(stress[..., 1:2, :], first) and np.all(stress == first))


def damage_per_pass_vjp(
    traffic_stress: np.ndarray,
    thermal_stress: np.ndarray,
    shares: np.ndarray,
    modulus_of_rupture: float,
    law: str,
    rate_bar: np.ndarray,
    *,
    with_thermal: bool = False,
):
    """Vector-Jacobian product of :func:`damage_per_pass` in ``traffic_stress``: the
    derivative (per Pa, (..., n_slabs, n_nodes)) from that with respect to the damage per
    pass (..., n_nodes), through the closed-form slope of the fatigue law. With
    ``with_thermal`` also the derivative in ``thermal_stress`` (per Pa, (n_levels,
    n_nodes)): ``(traffic_bar, thermal_bar)``."""
    ratio = combined_stress_ratio(traffic_stress, thermal_stress, modulus_of_rupture)
    per_repetition_bar = pass_average_vjp(shares, traffic_stress.shape[-2], rate_bar)
    ratio_bar = per_repetition_bar * damage.damage_per_repetition_slope(ratio, law=law)
    traffic_bar, thermal_bar = combined_stress_ratio_vjp(ratio_bar, modulus_of_rupture)
    return (traffic_bar, thermal_bar) if with_thermal else traffic_bar


def sweep_fault_states(at_fault, faults, strength, levels, rate_bar_of, backward, faults_bar):
    """The backward sweep over a life record's fault states (one per distinct fault
    height, :func:`accumulate_years`), shared by every life stage's VJP.

    ``strength``: each year's modulus of rupture (Pa, (n_years,),
    :meth:`LifeInputs.strength`); ``rate_bar_of(years)``: the derivative with respect to
    the damage per pass of the given years (indices), summed; ``backward(state, s,
    rate_bar, fault)``: the products of the state's pass at the strength ``s``
    (accumulated by the caller) and the derivative with respect to its fault height,
    written into ``faults_bar[..., year]``. Once per year where the level weights move
    with the fault, once for all its years of one strength where they do not (clamped:
    those years' ``faults_bar`` stay as they were).
    """
    strength = np.asarray(strength, float)
    for f, state in at_fault.items():
        years = np.flatnonzero(faults == f)
        if np.any(level_weights(levels, f)[1]):
            for y in years:  # each year's fault has its own derivative
                faults_bar[..., y] = backward(state, float(strength[y]), rate_bar_of([y]), f)
        else:  # the weights do not move with the fault: one sweep per strength
            for s in dict.fromkeys(strength[years].tolist()):
                backward(state, s, rate_bar_of(years[strength[years] == s]), f)


def fault_states_vjp(at_fault, faults, strength, levels, by_level, rate_bar_of, pass_vjp):
    """The backward sweep (:func:`sweep_fault_states`) of one output, with the mixed
    forces differentiated through the fault-level weights
    (:mod:`coupling.shared.fault_levels`); used by the principal-stress chain.

    ``strength`` and ``rate_bar_of(years)``: as :func:`sweep_fault_states`;
    ``pass_vjp(state, s, rate_bar)``: the cotangent of the state's mixed forces
    (``.force``, ``.offsets``) at the strength ``s`` (Pa). Returns a
    :class:`coupling.rigid.cotangents.LifeCotangent` without ``thermal``.
    """
    level_bars = [np.zeros_like(f.force) for f in by_level]
    offsets_bar = np.zeros(by_level[0].force.shape[0])
    faults_bar = np.zeros(faults.size)

    def backward(state, s: float, rate_bar, fault: float) -> float:
        bar = pass_vjp(state, s, rate_bar)
        mixed = mix_forces_vjp(by_level, state.weights, bar.force)
        for total, b in zip(level_bars, mixed.forces, strict=True):
            total += b
        offsets_bar[:] += bar.offsets
        return level_weights_vjp(levels, fault, mixed.weights)

    sweep_fault_states(at_fault, faults, strength, levels, rate_bar_of, backward, faults_bar)
    return LifeCotangent(level_bars, offsets_bar, faults_bar)
