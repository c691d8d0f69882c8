"""The stress criterion of the rigid chain (``analysis.stress_criterion``) as a strategy.

Which stress a load repetition's peak is decides how the service life is computed:

- :data:`COMPONENT`: the bottom fibre's stress in ``analysis.stress_component``'s
  direction (the paper); both cracking modes from one pass over that response
  (:func:`coupling.rigid.mode_pair.service_life_pair`);
- :data:`PRINCIPAL`: the maximum principal stress of the bottom fibre's stress tensor
  (:mod:`coupling.rigid.tensor_pass`, :func:`coupling.rigid.principal_life.service_life`).

:class:`coupling.rigid.pipeline.Pipeline` holds the scenario's strategy
(:data:`CRITERIA`, picked once when it is assembled); the pipeline and the gradient
(:mod:`coupling.rigid.gradient`) call its members instead of testing a flag.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from coupling.rigid import principal_life
from coupling.rigid.life import LifeInputs
from coupling.rigid.mode_pair import service_life_pair


@dataclass(frozen=True)
class ComponentCriterion:
    """The bottom fibre's stress in one direction; both modes from one pass."""

    name: ClassVar[str] = "component"

    def pass_calls(self, distinct_faults: int) -> int:
        """Slab passes per repetition group, wander point and slab: one per distinct
        fault height and one for the moving constant load."""
        return distinct_faults + 1

    def life_inputs(self, pipe, forces_by_level, point=None) -> LifeInputs:
        """The bottom fibre's :class:`~coupling.rigid.life.LifeInputs` at lateral wander
        ``point`` (:meth:`coupling.rigid.pipeline.Pipeline.life_inputs`)."""
        return pipe.life_inputs(forces_by_level, "bottom_up", point)

    def lives(self, pipe, forces_by_level, point) -> dict:
        """``{mode: (damage, load_stress, by_group)}`` at lateral wander ``point`` (on a
        tensionless foundation a ``(point, bin)`` pair,
        :meth:`coupling.rigid.pipeline.Pipeline.life_points`)."""
        return service_life_pair(self.life_inputs(pipe, forces_by_level, point))

    def slab_outputs(self, pipe, forces_by_level, wanted) -> tuple:
        """``(values, cotangents)`` of the final-year cracking measures ``wanted``
        (:func:`coupling.rigid.gradient.component_slab_outputs`)."""
        from coupling.rigid.gradient import component_slab_outputs

        return component_slab_outputs(pipe, forces_by_level, wanted)


@dataclass(frozen=True)
class PrincipalCriterion:
    """The maximum principal stress of the bottom fibre's tensor; both modes at once."""

    name: ClassVar[str] = "principal"

    def pass_calls(self, distinct_faults: int) -> int:
        """As :meth:`ComponentCriterion.pass_calls`, and the load alone twice."""
        return distinct_faults + 3

    def life_inputs(self, pipe, forces_by_level, point=None) -> LifeInputs:
        """The stress tensor pass's :class:`~coupling.rigid.life.LifeInputs` at lateral
        wander ``point`` (:meth:`coupling.rigid.pipeline.Pipeline.principal_life_inputs`)."""
        return pipe.principal_life_inputs(forces_by_level, point)

    def lives(self, pipe, forces_by_level, point) -> dict:
        """``{mode: (damage, load_stress, by_group)}`` at lateral wander ``point``."""
        return principal_life.service_life(self.life_inputs(pipe, forces_by_level, point))

    def slab_outputs(self, pipe, forces_by_level, wanted) -> tuple:
        """As :meth:`ComponentCriterion.slab_outputs`
        (:func:`coupling.rigid.gradient.principal_slab_outputs`)."""
        from coupling.rigid.gradient import principal_slab_outputs

        return principal_slab_outputs(pipe, forces_by_level, wanted)


COMPONENT = ComponentCriterion()
PRINCIPAL = PrincipalCriterion()
#: the strategy of each ``analysis.stress_criterion``
CRITERIA = {c.name: c for c in (COMPONENT, PRINCIPAL)}
