"""The jointed concrete slab as a pavement type (:class:`pavement.interface.PavementType`).

A thin adapter over :class:`~pavement.rigid.slab.SlabModel`: influence functions of a tire
set come from :meth:`SlabModel.axle_influence`, the state is a linear temperature gradient
through the slab (:meth:`SlabModel.thermal_stress`), and the damage of one repetition is
the fatigue law of the stress ratio sigma / MR (:func:`pavement.damage.damage_per_repetition`).

Components: the slab model computes bottom-fibre responses; a Kirchhoff plate under
transverse load and a linear gradient has top-fibre stress equal to minus the bottom one,
so ``stress_top_xx`` and ``stress_top_yy`` are the bottom stresses with the sign changed.
"""

from __future__ import annotations

import numpy as np

from dynapave.errors import ScenarioError

from .. import damage
from ..interface import TireSet
from .slab import SlabModel
from .tire_patches import wheel_path_range

__all__ = ["RigidPavement"]

_BOTTOM = ("deflection", "stress_bottom_xx", "stress_bottom_yy", "stress_bottom_xy")
_TOP = ("stress_top_xx", "stress_top_yy", "stress_top_xy")


class RigidPavement:
    """A row of jointed concrete slabs (``slab``) seen through the pavement-type interface.

    ``cache_dir`` is passed to the slab model's result cache (``None``: the default
    directory, ``False``: no cache).
    """

    components = _BOTTOM + _TOP

    def __init__(self, slab: SlabModel, *, cache_dir=None):
        self.slab = slab
        self.cache_dir = cache_dir

    def _stored(self, component: str) -> tuple[str, float]:
        """The stored (bottom) component and the sign that gives ``component``."""
        if component not in self.components:
            raise ScenarioError(
                f"component = {component!r}: unknown; valid: {', '.join(self.components)}"
            )
        if component in _TOP:
            return component.replace("stress_top_", "stress_bottom_"), -1.0
        return component, 1.0

    def nodes(self) -> dict[str, np.ndarray]:
        """Node coordinates of the analysed slab, ``{"x", "y"}`` (m)."""
        x, y = self.slab.node_coordinates()
        return {"x": x, "y": y}

    def influence(self, tires: TireSet, positions, component: str) -> np.ndarray:
        """(n_positions, n_nodes) response per N of axle load (see the interface)."""
        name, sign = self._stored(component)
        ds = self.slab.axle_influence(
            positions,
            cache_dir=self.cache_dir,
            tires_per_side=tires.tires_per_side,
            tire_pressure=tires.tire_pressure,
            axle_load=tires.axle_load,
            wheel_path_offset=tires.wheel_path_offset,
        )
        return sign * np.asarray(ds[name].transpose("position", "node").values)

    def lateral_range(self, tires: TireSet) -> tuple[float, float]:
        """The range of ``tires.wheel_path_offset`` (m) over which the tire set stands on
        the slab (:func:`pavement.rigid.tire_patches.wheel_path_range`)."""
        return wheel_path_range(
            lane_width=self.slab.lane_width,
            tires_per_side=tires.tires_per_side,
            tire_pressure=tires.tire_pressure,
            axle_load=tires.axle_load,
        )

    def state_response(self, state, component: str) -> np.ndarray:
        """(n_nodes,) curling response to the temperature gradient ``state`` (K/m, top
        warmer positive; a quantity such as ``"1 degF/in"`` is accepted)."""
        name, sign = self._stored(component)
        ds = self.slab.thermal_stress(gradient=state, cache_dir=self.cache_dir)
        return sign * np.asarray(ds[name].values)

    def group_contact_influence(self, tires, offsets, static_loads, positions, state, component):
        """An axle group on the slab's foundation (tensionless or full contact):
        ``(static, tangent)``, ``static`` (n_positions, n_nodes) the whole response
        ``component`` (curl and weight included, Pa or m) with the group at its static
        loads, ``tangent`` (n_axles, n_positions, n_nodes) per N of each axle's load
        change. ``tires``: a :class:`TireSet` per axle; ``offsets`` (m, along travel from
        the group's position), ``static_loads`` (N) per axle; ``positions`` (m) of the
        group; ``state``: temperature gradient (K/m, built-in curl included)
        (:func:`pavement.rigid.contact_states.group_contact_influence`)."""
        from .contact_states import group_contact_influence

        name, sign = self._stored(component)
        axles = _axle_dicts(tires, offsets, static_loads)
        ds = group_contact_influence(self.slab, positions, axles, state, cache_dir=self.cache_dir)
        static = sign * np.asarray(ds[name].transpose("position", "node").values)
        tangent = sign * np.asarray(ds[f"tangent_{name}"].values)
        return static, tangent

    def lift_off_correction(
        self, tires, offsets, static_loads, positions, state, stride=1, components=None
    ):
        """What a tensionless foundation (with the slab's self-weight) adds to the
        full-contact responses of an axle group: a Dataset with ``static_<component>``
        (("position", "node"), at the static loads), ``tangent_<component>`` (("axle",
        "position", "node"), per N), ``curled_<component>`` (("node",), no load) and
        ``contact_fraction`` for the bottom-fibre components and deflection; arguments
        as :meth:`group_contact_influence`, ``stride`` and ``components`` as
        :func:`pavement.rigid.contact_correction.group_correction` (computed on a coarse
        mesh there; its error is stated in ARCHITECTURE.md)."""
        from .contact_correction import group_correction

        return group_correction(
            self.slab,
            positions,
            _axle_dicts(tires, offsets, static_loads),
            state,
            stride=stride,
            components=components,
            cache_dir=self.cache_dir,
        )

    def curled_state(self, state):
        """The slabs under the gradient ``state`` (K/m) and (tensionless) their weight,
        no traffic: :func:`pavement.rigid.contact_states.curled_state` (deflection shape,
        stresses, contact area per slab)."""
        from .contact_states import curled_state

        return curled_state(self.slab, state, cache_dir=self.cache_dir)

    def damage_per_repetition(self, response, law: str = "mepdg") -> np.ndarray:
        """Fatigue damage of one repetition of the total stress ``response`` (Pa):
        ``damage.damage_per_repetition(response / modulus_of_rupture, law)``."""
        ratio = np.asarray(response, float) / self.slab.modulus_of_rupture
        return np.asarray(damage.damage_per_repetition(ratio, law=law))


def _axle_dicts(tires, offsets, static_loads) -> list[dict]:
    """The axles of a group as :func:`pavement.rigid.contact_states.group_contact_influence`
    takes them, from their tire sets, offsets (m) and static loads (N)."""
    return [
        dict(
            offset=float(o),
            load=float(load),
            tires_per_side=t.tires_per_side,
            tire_pressure=t.tire_pressure,
            axle_load=t.axle_load,
            wheel_path_offset=t.wheel_path_offset,
        )
        for t, o, load in zip(tires, offsets, static_loads, strict=True)
    ]
