"""The rigid chain behind the chain protocol (:class:`coupling.shared.chain.Chain`).

One truck over jointed concrete slabs: :class:`coupling.rigid.pipeline.Pipeline` holds
the models, :mod:`coupling.rigid.gradient` differentiates them. What a study keeps of a
rigid point (:data:`POINT_OUTPUTS`, :func:`point_outputs`) is here too, so a study asks
the chain (:attr:`RigidChain.study_outputs`, :meth:`RigidChain.point_outputs`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import xarray as xr

from coupling.rigid import gradient as rigid_gradient
from coupling.rigid.pipeline import Pipeline
from coupling.shared.chain import PipelineSteps, Progress, headline_scalars, quiet
from coupling.shared.solver import SolverSettings
from dynapave.errors import ScenarioError

#: the headline numbers of :func:`coupling.outputs.results.summary` a study keeps
SUMMARY_OUTPUTS = (
    "peak_normalised_aggregate_load",
    "peak_location_ft",
    "dynamic_to_static_damage_ratio",
    "slab_cracking_dynamic_percent",
    "slab_cracking_static_percent",
    "slabs_cracked_dynamic_percent",
    "slabs_cracked_static_percent",
    "slab_damage_bottom_up_dynamic",
    "slab_damage_top_down_dynamic",
    "final_fault_height_in",
)
#: the arrays of a rigid run's Dataset a study keeps
ARRAY_OUTPUTS = ("aggregate_force", "slab_cracking", "slab_damage", "cracked_area", "fault_height")
POINT_OUTPUTS = SUMMARY_OUTPUTS + ARRAY_OUTPUTS
"""Names a study of rigid points keeps by default and can keep: the headline numbers of
``results.summary`` and arrays."""
SUMMARY_UNITS = {"_ft": "ft", "_in": "in", "_percent": "percent"}
"""The unit of a headline number, by the end of its name (else ``"1"``)."""
#: what each headline number of a rigid study is (its ``long_name`` in study.nc)
LONG_NAMES = {
    "peak_normalised_aggregate_load": "peak mean aggregate load / static load (eq. 5)",
    "peak_location_ft": "distance from the approach joint of the peak aggregate load",
    "dynamic_to_static_damage_ratio": "dynamic / static area-weighted Miner damage, final year",
    "slab_cracking_dynamic_percent": "area-weighted probability of cracking, dynamic load",
    "slab_cracking_static_percent": "area-weighted probability of cracking, static load",
    "slabs_cracked_dynamic_percent": "percent slabs cracked (MEPDG B + T - B*T), dynamic load",
    "slabs_cracked_static_percent": "percent slabs cracked (MEPDG B + T - B*T), static load",
    "slab_damage_bottom_up_dynamic": "area-weighted bottom-up Miner damage, dynamic load",
    "slab_damage_top_down_dynamic": "area-weighted top-down Miner damage, dynamic load",
    "final_fault_height_in": "joint fault height at the end of the last year",
}


def _headline_attrs(name: str) -> dict:
    unit = next((u for s, u in SUMMARY_UNITS.items() if name.endswith(s)), "1")
    return {"units": unit, "long_name": LONG_NAMES.get(name, name.replace("_", " "))}


def point_outputs(ds: xr.Dataset, summary: dict) -> xr.Dataset:
    """What a study keeps of one rigid run (one truck or a fleet over the slabs), as
    :meth:`coupling.shared.chain.Chain.point_outputs`: the numbers of
    :data:`SUMMARY_OUTPUTS` as scalars (units in the name), ``aggregate_force`` (case,
    station), ``slab_cracking`` and ``slab_damage`` (case, year), ``fault_height`` (year)
    and ``cracked_area`` (case, region) at the final year."""
    out = headline_scalars(summary, SUMMARY_OUTPUTS, _headline_attrs)
    for name in ("aggregate_force", "slab_cracking", "slab_damage", "fault_height"):
        out[name] = ds[name].copy()
    final = ds["cracked_area"].isel(year=-1, drop=True)
    out["cracked_area"] = final.assign_attrs(
        {**ds["cracked_area"].attrs, "long_name": "expected cracked area by region, final year"}
    )
    out.attrs = {}
    return out


@dataclass(frozen=True)
class RigidChain(PipelineSteps):
    """One truck over jointed concrete slabs (``pavement.type = "rigid"``, no fleet).

    Parameters
    ----------
    pipeline : coupling.rigid.pipeline.Pipeline
        The scenario's models: profile, truck model, influence functions, traffic and
        fault history.
    """

    kind: ClassVar[str] = "rigid"
    splits_truck_side: ClassVar[bool] = True
    study_outputs: ClassVar[tuple[str, ...]] = POINT_OUTPUTS
    pipeline: Pipeline

    @classmethod
    def build(cls, scenario, say: Progress = quiet, solver: SolverSettings | None = None):
        """The memory pre-check, then the models (:meth:`Pipeline.build`)."""
        solver = solver or SolverSettings.resolve()
        return cls(Pipeline.build(scenario, say, **solver.simulator_options()))

    @classmethod
    def check_gradient(cls, scenario, wrt, outputs) -> tuple:
        """:func:`coupling.rigid.gradient.check_request` for the scenario's truck; on a
        tensionless foundation not with respect to ``built_in_curl`` (the contact set
        moves with the curl: no derivative of the cached states)."""
        checked = rigid_gradient.check_request(scenario.vehicle.type, wrt, outputs)
        if (
            scenario.pavement.foundation == "tensionless"
            and rigid_gradient.BUILT_IN_CURL in checked[0]
        ):
            raise ScenarioError(
                f"wrt = {rigid_gradient.BUILT_IN_CURL!r}: not available with "
                'pavement.foundation = "tensionless" (the slabs\' contact with the '
                "foundation changes with the curl); differentiate it with "
                'pavement.foundation = "full_contact" or by finite differences'
            )
        return checked

    @classmethod
    def from_pipeline(cls, pipeline: Pipeline, scenario=None) -> RigidChain:
        """The chain of a pipeline built before (``scenario``: the pipeline's own)."""
        return cls(pipeline)

    @staticmethod
    def point_outputs(ds, summary) -> xr.Dataset:
        """What a study keeps of a run (:func:`point_outputs`)."""
        return point_outputs(ds, summary)

    @property
    def scenario(self):
        return self.pipeline.case.scenario

    def summary(self, ds) -> dict:
        from coupling.outputs import results

        return results.summary(ds)

    def plots(self, ds, folder, units: str = "us", figure_format: str = "png") -> None:
        from coupling.outputs import results

        results.save_plots(ds, folder, units, figure_format)

    def gradient(self, wrt, *, outputs=None, parameters=None, say: Progress = quiet):
        wrt, outputs = self.check_gradient(self.scenario, wrt, outputs)
        return rigid_gradient.pipeline_gradient(self.pipeline, wrt, outputs, parameters, say)
