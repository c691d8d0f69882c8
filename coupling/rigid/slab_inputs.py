"""What the slab side of a rigid run reads from its scenario (SI throughout): the slab
model, its influence functions and curling stresses, the climate's gradient bins, the
fault history and the cracking laws.

:class:`SlabInputs` is the rigid chain's :attr:`coupling.shared.models.Case.slab`; the
truck side is :class:`coupling.shared.truck_inputs.TruckInputs`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from coupling.rigid import life
from coupling.shared.tire_sets import axle_tire_sets
from dynapave.errors import ScenarioError

__all__ = ["KEPT_SLAB_MODELS", "Influences", "SlabInputs", "read_only"]

#: the process's most recent slab model by its inputs (:meth:`SlabInputs.slab_model`)
KEPT_SLAB_MODELS: dict = {}


@dataclass
class Influences:
    """Influence of each axle (n_positions, n_nodes) per N of axle load on ``positions``,
    and the thermal response (n_nodes,) to a gradient of 1 K/m (curling is linear in the
    gradient), in the scenario's thermal form."""

    positions: np.ndarray
    by_axle: list[np.ndarray]
    thermal_unit: np.ndarray


def read_only(array) -> np.ndarray:
    """``array`` as a float array that cannot be written (shared between pipelines)."""
    out = np.asarray(array, float)
    out.flags.writeable = False
    return out


@dataclass(frozen=True)
class SlabInputs:
    """The slab side of one rigid run, made from its scenario on demand.

    Holds the scenario and what it has read: the slab model (``[pavement]``: joint
    spacing, lane width and thickness in m, moduli in Pa, ``foundation_k`` in Pa/m,
    joint LTE, dowels), its influence functions (stress in Pa per N of axle load) and
    curling stresses (Pa) of ``analysis.stress_component`` or the principal criterion,
    the climate's thermal-gradient bins (K/m) and their traffic shares, the built-in
    curl as a gradient, the fault history (m) by eq. 2 or 3 and the cracking laws.

    Parameters
    ----------
    scenario : coupling.scenario.Scenario
        The run's scenario.
    read : dict
        Influence tables and thermal responses already read in this process, by tire set
        and component (a fleet's trucks at several loads and wander points share tire
        sets); filled as they are read.
    """

    scenario: object
    read: dict = field(default_factory=dict, repr=False, compare=False)
    #: the climate bins once read (:meth:`climate`)
    _kept: dict = field(default_factory=dict, repr=False, compare=False)

    # ------------------------------------------------------------------ climate
    def climate(self):
        """The thermal-gradient bins and their traffic shares, read once (an hourly file
        is not read again for every stage).

        Returns
        -------
        coupling.traffic.climate.ClimateBins
            ``gradients`` (K/m, before the built-in curl) and ``shares`` (sum 1).
        """
        if "climate" not in self._kept:
            from coupling.traffic.climate import climate_bins

            s = self.scenario
            self._kept["climate"] = climate_bins(s.climate, s.traffic.hourly_shares)
        return self._kept["climate"]

    @property
    def built_in_gradient(self) -> float:
        """The built-in curl as a gradient (K/m): ``climate.built_in_curl`` (K) over
        ``pavement.thickness`` (m), added to every bin."""
        return self.scenario.climate.built_in_curl / self.scenario.pavement.thickness

    @property
    def thermal_form_factor(self) -> float:
        """Curling stress relative to the plate moment: 1 for ``thermal_form = "plate"``,
        ``1 - nu`` for ``"beam"`` (the paper's eq. 4 omits ``1 - nu``)."""
        if self.scenario.analysis.thermal_form == "plate":
            return 1.0
        return 1.0 - self.scenario.pavement.poisson_ratio

    def thermal_stress(self, thermal_unit: np.ndarray, built_in_gradient: float | None = None):
        """Thermal stress of each climate bin: the bin's gradient plus the built-in one,
        times the response to 1 K/m.

        Parameters
        ----------
        thermal_unit : numpy.ndarray
            Response to 1 K/m (n_nodes,), Pa; or a tensor's (3, n_nodes).
        built_in_gradient : float, optional
            K/m; default :attr:`built_in_gradient`.

        Returns
        -------
        numpy.ndarray
            (n_bins, n_nodes) or (n_bins, 3, n_nodes), Pa.
        """
        g0 = self.built_in_gradient if built_in_gradient is None else built_in_gradient
        thermal_unit = np.asarray(thermal_unit, float)
        per_bin = (self.climate().gradients + g0).reshape(-1, *[1] * thermal_unit.ndim)
        return per_bin * thermal_unit[None]

    # ------------------------------------------------------------------ damage laws
    @property
    def cracking_laws(self):
        """Scatter of fatigue life and the MEPDG transfer's coefficients
        (:class:`coupling.rigid.measures.CrackingLaws`, from ``analysis.fatigue_scatter``,
        ``cracking_c4``, ``cracking_c5``)."""
        from coupling.rigid.measures import CrackingLaws

        a = self.scenario.analysis
        return CrackingLaws(a.fatigue_scatter, a.cracking_c4, a.cracking_c5)

    def strength_by_year(self, years: int) -> np.ndarray:
        """The concrete's modulus of rupture (Pa) of each year, (years,): at the year's
        middle age (``y + 0.5`` years, ``y = 0 .. years - 1``) by MEPDG's strength gain
        with ``pavement.strength_gain``
        (:func:`pavement.damage.strength_gain.modulus_of_rupture_at`), else the 28-day
        ``pavement.modulus_of_rupture`` every year (the paper)."""
        from pavement.damage.strength_gain import modulus_of_rupture_at

        pv = self.scenario.pavement
        ages = np.arange(years) + 0.5
        return modulus_of_rupture_at(pv.modulus_of_rupture, ages, strength_gain=pv.strength_gain)

    def strength_attrs(self, years: int) -> dict:
        """What the results record of the concrete's strength: ``strength_gain`` (text:
        MEPDG's gain with age, with the first and the last year's modulus of rupture
        relative to the 28-day value, or the constant 28-day value)."""
        pv = self.scenario.pavement
        if not pv.strength_gain:
            return {
                "strength_gain": "none (pavement.strength_gain = false): the 28-day modulus "
                "of rupture every year, as the paper"
            }
        ratio = self.strength_by_year(years) / pv.modulus_of_rupture
        return {
            "strength_gain": "MEPDG (NCHRP 1-37A Part 2 Ch. 2; pavement.strength_gain = true): "
            f"each year's modulus of rupture at its middle age, {ratio[0]:.3f} to "
            f"{ratio[-1]:.3f} times the 28-day value (year 1 to {years})"
        }

    def fault_history(self, passes: np.ndarray) -> np.ndarray:
        """Joint fault height (m) at the end of each year (eq. 2 or 3,
        :func:`coupling.rigid.life.fault_by_year`).

        Parameters
        ----------
        passes : numpy.ndarray
            Vehicle passes of each year (n_years,).

        Returns
        -------
        numpy.ndarray
            (n_years,), m; zeros for a measured profile (its faults are what was measured).
        """
        if self.scenario.pavement.profile_file:
            return np.zeros(passes.size)
        return life.fault_by_year(passes, **self._fault_inputs())

    def fault_history_vjp(self, passes: np.ndarray, fault_bar: np.ndarray) -> float:
        """Derivative with respect to ``pavement.fault_height`` from that with respect to
        each year's fault (:func:`coupling.rigid.life.fault_by_year_vjp`).

        Parameters
        ----------
        passes : numpy.ndarray
            Vehicle passes of each year (n_years,).
        fault_bar : numpy.ndarray
            Cotangent of :meth:`fault_history` (n_years,), per m.

        Returns
        -------
        float
            Per m of initial fault; 0 for a measured profile.
        """
        if self.scenario.pavement.profile_file:
            return 0.0
        return life.fault_by_year_vjp(fault_bar, passes, **self._fault_inputs())

    def _fault_inputs(self) -> dict:
        pv = self.scenario.pavement
        return dict(
            initial_fault=pv.fault_height,
            feedback=self.scenario.analysis.fault_feedback,
            doweled=pv.doweled,
            thickness=pv.thickness,
            joint_spacing=pv.joint_spacing,
            subgrade=pv.subgrade,
            subbase=pv.subbase,
        )

    # ------------------------------------------------------------------ slab model
    def slab_model(self):
        """The slab model of the pavement, the same object for equal inputs while it is
        the process's most recent one (:data:`KEPT_SLAB_MODELS`): a study's tire sets on
        one pavement build its FE model once (the numbers are a new model's to the bit).

        Returns
        -------
        pavement.rigid.SlabModel
        """
        from pavement.rigid import SlabModel

        pv = self.scenario.pavement
        inputs = dict(
            joint_spacing=pv.joint_spacing,
            lane_width=pv.lane_width,
            thickness=pv.thickness,
            elastic_modulus=pv.elastic_modulus,
            poisson_ratio=pv.poisson_ratio,
            foundation_k=pv.foundation_k,
            modulus_of_rupture=pv.modulus_of_rupture,
            joint_lte=pv.joint_lte,
            doweled=pv.doweled,
            thermal_expansion=pv.thermal_expansion,
            unit_weight=pv.unit_weight,
        )
        key = tuple(sorted(inputs.items()))
        kept = KEPT_SLAB_MODELS.get(key)
        if kept is None:
            kept = SlabModel(**inputs)
            KEPT_SLAB_MODELS.clear()  # one built FE model kept (tens of MB)
            KEPT_SLAB_MODELS[key] = kept
        return kept

    def pavement_type(self):
        """The slab model seen through the pavement-type interface.

        Returns
        -------
        pavement.rigid.RigidPavement
            A :class:`pavement.interface.PavementType`.
        """
        from pavement.rigid import RigidPavement

        return RigidPavement(self.slab_model())

    @property
    def principal(self) -> bool:
        """Fatigue from the fibres' maximum principal stresses (``analysis.stress_criterion
        = "principal"``), else from the single ``analysis.stress_component``."""
        return self.scenario.analysis.stress_criterion == "principal"

    @property
    def bottom_component(self) -> str:
        """The bottom-fibre stress of ``analysis.stress_component``'s direction: the
        bottom-up criterion (the top-down one is its top fibre, minus it)."""
        return self.scenario.analysis.stress_component.replace("stress_top_", "stress_bottom_")

    # ------------------------------------------------------------------ influences
    def influences(self, vehicle, component: str | None = None, wheel_path: float | None = None):
        """Influence functions of every axle's tire set and the curling stress of each bin.

        Parameters
        ----------
        vehicle : vehicles.Vehicle
            The truck (its tire sets, :func:`coupling.shared.tire_sets.axle_tire_sets`).
        component : str, optional
            The stress component; default ``analysis.stress_component``.
        wheel_path : float, optional
            The outer dual's centre line, m from the outer edge; default
            ``pavement.wheel_path_offset``.

        Returns
        -------
        tuple
            :class:`Influences` (axle positions over the modelled row, m), the thermal
            stress of each bin (n_bins, n_nodes) in Pa, the node coordinates.
        """
        scenario = self.scenario
        pavement_model = self.pavement_type()
        comp = component or scenario.analysis.stress_component
        L = scenario.pavement.joint_spacing
        spacing = scenario.analysis.output_spacing
        # axle positions over the modelled row (the tire patches must stay on it: keep
        # 0.3 m from its ends); loads further away are ignored (zero influence)
        positions = np.arange(-L + 0.3, 2 * L - 0.3 + spacing / 2, spacing)
        cache: dict = {}
        by_axle = []
        path = scenario.pavement.wheel_path_offset if wheel_path is None else wheel_path
        for j, tire_set in enumerate(axle_tire_sets(vehicle, path)):
            if (tire_set, comp) in self.read:
                cache[tire_set] = self.read[tire_set, comp]
            if tire_set not in cache:
                try:
                    cache[tire_set] = self.read[tire_set, comp] = read_only(
                        pavement_model.influence(tire_set, positions, comp)
                    )
                except ScenarioError as err:  # name the scenario keys that set the patches
                    group = vehicle.model.tire_groups[j]
                    raise ScenarioError(
                        f"axle {j + 1} ({group}) of vehicle.type = {scenario.vehicle.type!r}"
                        f": {err} (scenario keys: vehicle.parameters.{group}.tire.pressure, "
                        "pavement.wheel_path_offset, traffic.wander_*, pavement.lane_width)"
                    ) from err
            by_axle.append(cache[tire_set])
        if ("thermal", comp) not in self.read:
            self.read["thermal", comp] = read_only(pavement_model.state_response(1.0, comp))
        unit = self.thermal_form_factor * self.read["thermal", comp]
        influences = Influences(positions, by_axle, unit)
        return influences, self.thermal_stress(unit), pavement_model.nodes()

    def tensor_influences(self, vehicle, wheel_path: float | None = None):
        """The bottom-fibre stress tensor's influence functions (the principal criterion).

        Parameters
        ----------
        vehicle : vehicles.Vehicle
            The truck.
        wheel_path : float, optional
            As in :meth:`influences`.

        Returns
        -------
        tuple
            One :class:`Influences` per component (xx, yy, xy,
            :data:`coupling.rigid.tensor_pass.COMPONENTS`), the curling tensor of each bin
            (n_bins, 3, n_nodes) in Pa, the node coordinates.
        """
        from coupling.rigid.tensor_pass import COMPONENTS

        parts = [self.influences(vehicle, c, wheel_path) for c in COMPONENTS]
        unit = np.stack([p[0].thermal_unit for p in parts])
        return [p[0] for p in parts], self.thermal_stress(unit), parts[0][2]

    def prepare_influences(self, vehicle, say) -> None:
        """The influence functions :meth:`coupling.rigid.pipeline.Pipeline.assemble` reads,
        kept in :attr:`read`: the criterion's bottom-fibre component and, for the principal
        criterion, the stress tensor's; computed while the truck model is built.

        Parameters
        ----------
        vehicle : vehicles.Vehicle
            The truck.
        say : callable
            Told of the stage.
        """
        say("3/5 slab influence functions")
        self.influences(vehicle, self.bottom_component)
        if self.principal:
            self.tensor_influences(vehicle)

    def lateral_wander(self, vehicle):
        """The wheel path's lateral positions and the share of the passes at each.

        Parameters
        ----------
        vehicle : vehicles.Vehicle
            The truck; positions are kept where every tire of it stands on the slab.

        Returns
        -------
        coupling.shared.wander.LateralWander
            From ``traffic.wander_*`` about ``pavement.wheel_path_offset`` (m).
        """
        from coupling.shared.wander import lateral_wander

        model = self.pavement_type()
        path = self.scenario.pavement.wheel_path_offset
        lo, hi = -np.inf, np.inf
        for tire_set in axle_tire_sets(vehicle, path):
            a, b = model.lateral_range(tire_set)
            shift = tire_set.wheel_path_offset - path  # singles sit inboard of the path
            lo, hi = max(lo, a - shift), min(hi, b - shift)
        return lateral_wander(self.scenario.traffic, path, (lo, hi))
