"""The models of one truck over one scenario (:class:`Pipeline`) and the labelled results
of its run (:func:`build_dataset`).

:class:`Pipeline` holds everything that does not depend on the truck's forces (profile,
compiled truck model, influence functions, traffic and fault history); :meth:`Pipeline.forces`
runs the truck at the fault levels and :meth:`Pipeline.evaluate` turns forces into
results. :mod:`coupling.run` runs a scenario end to end with it; :mod:`coupling.rigid.gradient`
and :mod:`coupling.traffic.fleet` reuse it.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import numpy as np

from coupling.outputs import progress
from coupling.outputs.progress import Progress
from coupling.outputs.style import import_ahead
from coupling.rigid.contact_passes import (
    ContactPasses,
    contact_passes,
    tensionless_lives,
    with_foundation,
)
from coupling.rigid.contact_passes import life_points as contact_life_points
from coupling.rigid.criteria import COMPONENT, CRITERIA
from coupling.rigid.dataset import build_dataset  # noqa: F401  (its home was here)
from coupling.rigid.life import LifeInputs
from coupling.rigid.measures import MODES, cracking_measures
from coupling.rigid.one_pass import PassOperator, aggregate_force
from coupling.rigid.point_threads import map_points
from coupling.rigid.regions import node_areas, region_fractions
from coupling.rigid.tensor_pass import TensorPassOperator
from coupling.shared import limits
from coupling.shared import models as setup
from coupling.shared.axle_forces import AxleForces
from coupling.shared.fault_levels import interpolate_forces
from coupling.shared.repetitions import RepetitionGroups, passes_per_year
from coupling.shared.truck_side import TruckSide, forces_at_levels
from coupling.shared.wander import WanderPasses, combine_lives, with_wander_damage
from pavement.damage import area_weighted_mean


@dataclass
class Pipeline:
    """Everything of one scenario that does not depend on the truck's forces.

    Built once (profile, compiled truck model, influence functions, traffic and
    fault history); :meth:`forces` runs the truck at the fault levels and
    :meth:`evaluate` turns forces into results. The gradient code reuses it.
    """

    case: setup.Case
    profile: object
    vehicle: object
    simulator: object
    passes: np.ndarray
    faults: np.ndarray
    joints: np.ndarray
    operator: PassOperator
    slabs: np.ndarray
    thermal: np.ndarray
    thermal_unit: np.ndarray
    nodes: dict
    areas: np.ndarray
    fractions: np.ndarray
    groups: RepetitionGroups
    timings: dict
    #: the principal-stress criterion's pass over the bottom-fibre tensor, its curling
    #: tensor per bin (n_bins, 3, n_nodes, Pa) and response to 1 K/m (3, n_nodes); None
    #: under the component criterion
    tensor: TensorPassOperator | None = None
    thermal_tensor: np.ndarray | None = None
    thermal_unit_tensor: np.ndarray | None = None
    #: lateral wander: the pass operators at each wheel-path position and their weights
    #: (:mod:`coupling.shared.wander`); None: every pass on pavement.wheel_path_offset
    wander: WanderPasses | None = None
    #: the fault levels simulated (m), None: the scenario's (``TruckInputs.fault_levels``)
    fault_levels: np.ndarray | None = None
    _top: tuple | None = field(default=None, repr=False)
    #: the stress criterion's strategy (:mod:`coupling.rigid.criteria`), picked from
    #: ``analysis.stress_criterion`` when the pipeline is assembled
    criterion: object = COMPONENT
    #: simulator overrides (SI) of every run: a fleet entry's speed, parameters and load
    run_overrides: dict = field(default_factory=dict)
    #: ``pavement.foundation = "tensionless"``: the pass operators and curled states per
    #: wander point and gradient bin (:mod:`coupling.rigid.contact_passes`); None: full
    #: contact
    contact: ContactPasses | None = None

    @classmethod
    def build(
        cls, scenario, say: Progress, *, rtol=None, atol=None, jit=None, overlap: bool = True
    ) -> Pipeline:
        """Build the scenario's models; ``rtol``/``atol`` override IDAS's defaults;
        ``jit``: the truck model as compiled C (default: when a C compiler works; cached,
        see :mod:`vehicles.model_cache`). The slab influence functions are computed while
        the truck model is built in another thread (``overlap``; a first run's compile
        then costs little wall time, :func:`coupling.shared.truck_side.built_alongside`),
        the same numbers as one after the other (``overlap=False``)."""
        truck = TruckSide.build(
            scenario,
            say,
            rtol=rtol,
            atol=atol,
            jit=jit,
            alongside=lambda case, vehicle: case.slab.prepare_influences(vehicle, say),
            overlap=overlap,
            meanwhile=import_ahead,
        )
        return cls.assemble(
            truck.case,
            truck.profile,
            truck.vehicle,
            truck.simulator,
            say,
            truck.timings,
            levels=truck.fault_levels,
            said=True,
        )

    @classmethod
    def assemble(
        cls, case, profile, vehicle, sim, say: Progress, timings: dict, *, levels=None, said=False
    ) -> Pipeline:
        """The pipeline of ``vehicle`` (its axles, tire sets and static loads) simulated
        by ``sim`` over ``profile``: influence functions, traffic, faults, pass operator;
        ``levels``: the fault levels (m) when already found for the case (default: the
        scenario's and any the fault history needs,
        :func:`coupling.shared.limits.case_fault_levels`); ``said``: the slab stage's line
        was said already (:meth:`coupling.rigid.slab_inputs.SlabInputs.prepare_influences`)."""
        traffic, slab = case.traffic, case.slab
        passes = passes_per_year(traffic.vehicles_per_day, traffic.growth_rate, traffic.years)
        faults = slab.fault_history(passes)
        if levels is None:
            levels = limits.case_fault_levels(case, faults, say)
        t = time.perf_counter()
        if not said:
            say("3/5 slab influence functions")
        infl, thermal, nodes = slab.influences(vehicle, slab.bottom_component)
        timings["slab model"] = timings.get("slab model", 0.0) + time.perf_counter() - t
        joints = case.truck.joints(profile)
        spacing = float(sim.distance[1] - sim.distance[0])
        offsets = np.asarray(vehicle.axle_offsets, float)
        groups = case.truck.repetition_groups(vehicle)
        operator = PassOperator.build(
            infl.positions,
            infl.by_axle,
            offsets,
            spacing,
            groups=None if case.analysis.repetitions == "vehicle" else groups.ranges,
        )
        probe = AxleForces(
            sim.distance,
            np.zeros((offsets.size, sim.distance.size)),
            offsets,
            np.ones(offsets.size),
        )
        slabs = operator.slabs(probe, joints, skip_slabs=case.analysis.transient_slabs)
        tensor = thermal_tensor = unit_tensor = None
        if slab.principal:
            t = time.perf_counter()
            parts, thermal_tensor, _ = slab.tensor_influences(vehicle)
            tensor = TensorPassOperator.build(
                infl.positions,
                [p.by_axle for p in parts],
                offsets,
                spacing,
                groups=operator.groups,
            )
            unit_tensor = np.stack([p.thermal_unit for p in parts])
            timings["slab model"] += time.perf_counter() - t
        t = time.perf_counter()
        wander = WanderPasses.of_slab(
            slab, vehicle, offsets, spacing, operator.groups, say, wheel_path=operator
        )
        timings["slab model"] += time.perf_counter() - t
        contact = None
        if case.pavement.foundation == "tensionless":
            t = time.perf_counter()
            contact = contact_passes(
                case, vehicle, infl, thermal, offsets, spacing, groups, wander, say
            )
            timings["slab model"] += time.perf_counter() - t
        return cls(
            case=case,
            profile=profile,
            vehicle=vehicle,
            simulator=sim,
            passes=passes,
            faults=faults,
            joints=joints,
            operator=operator,
            slabs=slabs,
            thermal=thermal,
            thermal_unit=infl.thermal_unit,
            nodes=nodes,
            areas=node_areas(nodes["x"], nodes["y"]),
            fractions=region_fractions(nodes["x"], case.pavement.joint_spacing),
            groups=groups,
            timings=timings,
            tensor=tensor,
            thermal_tensor=thermal_tensor,
            thermal_unit_tensor=unit_tensor,
            wander=wander,
            fault_levels=np.asarray(levels, float),
            criterion=CRITERIA[case.analysis.stress_criterion],
            contact=contact,
        )

    @property
    def levels(self) -> np.ndarray:
        """Fault heights (m) at which the truck runs: ``analysis.fault_levels`` and any
        added for a fault that grows beyond them
        (:func:`coupling.shared.limits.fault_levels_for`)."""
        return self.case.truck.fault_levels if self.fault_levels is None else self.fault_levels

    def parameter_values(self, fault: float, parameters: dict | None = None) -> np.ndarray:
        """The truck model's parameter vector at fault height ``fault`` (m), with truck
        parameter overrides ``parameters`` (dotted names)."""
        return self.simulator.values(**{**self._overrides(fault), **(parameters or {})})

    def forces(self, say: Progress = lambda m: None) -> list[AxleForces]:
        """Tire forces of every axle at each fault level."""
        return forces_at_levels(self.simulator, self.levels, self._overrides, self.timings, say)

    def pass_steps(self) -> int:
        """Slab passes the service life evaluates (the progress of stage 5): per distinct
        fault and the moving constant load (principal criterion: and the load alone
        twice; component criterion: both cracking modes from one pass), per repetition
        group and lateral wander point (and gradient bin on a tensionless foundation)."""
        calls = self.criterion.pass_calls(len({float(f) for f in self.faults}))
        groups = 1 if self.operator.groups is None else len(self.operator.groups)
        points = len(self.life_points())
        return calls * groups * points * len(self.slabs)

    def _overrides(self, fault):
        return {**self.run_overrides, **self.case.truck.road_overrides(self.simulator, fault)}

    @property
    def top_operator(self) -> PassOperator:
        """The pass operator of the top fibre (minus the bottom's, Kirchhoff plate),
        made once per bottom operator (a pipeline whose operator is replaced gets a new
        one)."""
        if self._top is None or self._top[0] is not self.operator:
            self._top = (self.operator, self.operator.negated())
        return self._top[1]

    def lateral_points(self) -> list[tuple[float, int | None]]:
        """``(weight, point)`` of each lateral wander point, the ``point`` argument of
        :meth:`life_inputs`; ``[(1.0, None)]`` without wander (the single wheel path)."""
        if self.wander is None:
            return [(1.0, None)]
        return [(float(w), k) for k, w in enumerate(self.wander.weights)]

    def life_points(self) -> list[tuple[float, object]]:
        """``(weight, point)`` of each pass whose damage adds up to the traffic's: the
        lateral wander points (:meth:`lateral_points`), and on a tensionless foundation
        each point's gradient bins with traffic (``point = (wander point, bin)``, weight
        times the bin's share, :func:`coupling.rigid.contact_passes.life_points`)."""
        if self.contact is None:
            return self.lateral_points()
        return contact_life_points(self.lateral_points(), self.case.slab.climate().shares)

    def real_axles(self, bar):
        """A :class:`~coupling.rigid.cotangents.LifeCotangent` of a tensionless pass in
        the truck's axles (:meth:`ContactPasses.real_axles`; unchanged in full contact)."""
        return bar if self.contact is None else self.contact.real_axles(bar)

    def life_inputs(
        self, forces_by_level: list[AxleForces], mode: str = "bottom_up", point=None
    ) -> LifeInputs:
        """The :class:`~coupling.rigid.life.LifeInputs` of the forces at the fault levels
        and the cracking ``mode``: ``"bottom_up"`` (bottom-fibre stress of
        ``analysis.stress_component``'s direction) or ``"top_down"`` (the top fibre's:
        load and curling stress both change sign); ``point``: the passes at that lateral
        wander point (:meth:`lateral_points`; None: on the single wheel path), on a
        tensionless foundation a ``(point, bin)`` of :meth:`life_points`."""
        case = self.case
        if mode not in MODES:
            raise ValueError(f"mode = {mode!r}: unknown; valid: {', '.join(MODES)}")
        top = mode == "top_down"
        cell = point if isinstance(point, tuple) else None  # tensionless: (point, bin)
        if cell is not None:
            operator = None  # the cell's (ContactPasses.life_inputs)
        elif point is None:
            operator = self.top_operator if top else self.operator
        else:
            operator = self.wander.operator(point, top)
        inputs = LifeInputs(
            operator=operator,
            joints=self.joints,
            slabs=self.slabs,
            fault_levels=self.levels,
            forces_by_level=forces_by_level,
            faults=self.faults,
            passes=self.passes,
            thermal=-self.thermal if top else self.thermal,
            shares=case.slab.climate().shares,
            modulus_of_rupture=case.slab.strength_by_year(self.passes.size),
            law=case.analysis.fatigue_law,
        )
        return inputs if cell is None else self.contact.life_inputs(inputs, cell, top)

    def principal_life_inputs(self, forces_by_level: list[AxleForces], point=None) -> LifeInputs:
        """The :class:`~coupling.rigid.life.LifeInputs` of
        :func:`coupling.rigid.principal_life.service_life` (and
        :func:`coupling.rigid.principal_life.damage_by_year`), both cracking modes at once,
        under ``analysis.stress_criterion = "principal"``: the stress tensor's pass and the
        curling tensor of each bin; ``point`` as in :meth:`life_inputs`."""
        if self.tensor is None:
            raise ValueError(
                'the pipeline was built for analysis.stress_criterion = "component": '
                "no stress tensor pass"
            )
        inputs = self.life_inputs(forces_by_level)
        tensor = self.tensor if point is None else self.wander.tensors[point]
        return replace(inputs, operator=tensor, thermal=self.thermal_tensor)

    def service_life(self, forces_by_level: list[AxleForces]) -> dict:
        """``{mode: (damage, load_stress, by_group)}`` of both cracking modes, as
        the tests' ``life_reference.service_life`` gives them with ``by_group``, under the
        scenario's stress criterion; with lateral wander the weighted sums over the
        points (:func:`coupling.shared.wander.combine_lives`)."""
        return combine_lives(self.service_life_by_point(forces_by_level))

    def service_life_by_point(self, forces_by_level: list[AxleForces]) -> list:
        """``[(weight, lives)]``: :meth:`service_life` at each lateral wander point."""

        def lives(k):
            return self.criterion.lives(self, forces_by_level, k)

        points = self.lateral_points()
        if self.contact is not None:  # a tensionless foundation: (point, bin) passes
            return tensionless_lives(lives, points, self.case.slab.climate().shares)
        # independent points on one thread per core, summed in order (the serial numbers)
        by_point = map_points(lives, [k for _, k in points])
        return [(w, life) for (w, _), life in zip(points, by_point, strict=True)]

    def evaluate(self, forces_by_level: list[AxleForces], say: Progress = lambda m: None):
        """Aggregate force, pass stresses and service life -> labelled Dataset."""
        t = time.perf_counter()
        case = self.case
        pv, years = case.pavement, case.traffic.years
        say(f"5/5 one pass and service life, {years} years")
        base = interpolate_forces(self.levels, forces_by_level, pv.fault_height)
        kw = dict(skip_slabs=case.analysis.transient_slabs)
        stations, agg_dyn, axle_dyn, _ = aggregate_force(base, self.joints, pv.joint_spacing, **kw)
        _, agg_sta, axle_sta, _ = aggregate_force(
            base.as_static(), self.joints, pv.joint_spacing, **kw
        )
        damage_by_mode, load_stress, by_group = [], [], []
        with progress.stage(say, "5/5 service life", self.pass_steps()):
            by_point = self.service_life_by_point(forces_by_level)
        lives = combine_lives(by_point)
        for mode in MODES:
            d, stress, groups = lives[mode]
            damage_by_mode.append(d)
            load_stress.append(stress)
            by_group.append(d[:, :, None, :] if groups is None else groups)
        damage_by_mode = np.stack(damage_by_mode, axis=2)  # (case, year, mode, node)
        damage = damage_by_mode.sum(axis=2)  # both modes' Miner damage
        by_group = sum(by_group)  # (case, year, group, node)
        m = cracking_measures(damage_by_mode, self.areas, self.fractions, case.slab.cracking_laws)
        ds = build_dataset(
            groups=list(self.groups.names),
            measures=m,
            group_damage=area_weighted_mean(by_group, self.areas),
            stations=stations,
            aggregate=np.stack([agg_dyn, agg_sta]),
            axle_force=np.stack([axle_dyn, axle_sta]),
            axle_names=base.names,
            years=np.arange(1, years + 1),
            faults=self.faults,
            passes=self.passes,
            damage=damage,
            load_stress=np.stack(load_stress, axis=1),
            nodes=self.nodes,
            areas=self.areas,
            attrs={
                **case.attrs(),
                **limits.describe_case(case, self.levels, self.faults),
                **case.slab.strength_attrs(years),
            },
        )
        ds = with_wander_damage(ds, self.wander, by_point, self.areas, pv.wheel_path_offset)
        gradients = case.slab.climate().gradients + case.slab.built_in_gradient
        ds = with_foundation(ds, self.contact, gradients)
        self.timings["pass and life"] = time.perf_counter() - t
        return ds
