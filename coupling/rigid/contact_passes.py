"""The passes of a truck over slabs that lift off (``pavement.foundation = "tensionless"``).

On a tensionless foundation the response to the moving loads is no longer a sum of
single-axle influence functions: the contact set changes with the curl of each gradient
bin and with where the loads are. Per gradient bin ``b`` and repetition group ``g`` the
pavement gives the group's state at its static loads ``S_b(p)`` (curl, self-weight and the
loads) and its tangent ``T_b,j(p)`` per N of each axle's load change at every group
position ``p`` (:meth:`pavement.rigid.RigidPavement.lift_off_correction`: what lift-off
adds to the full-contact responses). A pass at bin ``b`` is then::

    R_b(u) = curled_b + sum_j F_j(u) (I_j + dT_b,j)(u - offset_j) + C_b,g(u)
    C_b,g  = dS_b(p) - sum_j Fstatic_j dT_b,j(p) - dcurled_b

exact at the static loads, first order in the dynamic part (the tangent). ``C_b,g`` does
not depend on the forces: it enters as one more "axle" of each group whose force is 1 N
all along (``augment`` adds those rows to the forces, ``real_rows`` drops them from
a cotangent), so every pass, peak search and vector-Jacobian product of
:mod:`coupling.rigid.mode_pair` and :mod:`coupling.rigid.mode_pair_adjoint` runs unchanged
on the bin's :class:`~coupling.rigid.one_pass.PassOperator`. The bins' damage adds up with
their traffic shares, as lateral wander's points do
(:meth:`coupling.rigid.pipeline.Pipeline.life_points`).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from coupling.rigid.one_pass import PassOperator
from coupling.shared.axle_forces import AxleForces
from coupling.shared.tire_sets import axle_tire_sets
from dynapave.errors import ScenarioError

__all__ = [
    "ContactPasses",
    "LIFT_OFF_STRIDE",
    "contact_passes",
    "life_points",
    "tensionless_lives",
    "with_foundation",
]

#: the contact problems are solved at every LIFT_OFF_STRIDE-th axle position of the
#: influence functions (0.3 m at the default 0.1 m), linear between (ARCHITECTURE.md)
LIFT_OFF_STRIDE = 3


@dataclass
class ContactPasses:
    """The pass operators of each (wander point, gradient bin) and what they need.

    ``operators[point][bin]``: the bottom fibre's operator over the augmented axles;
    ``thermal`` (n_bins, n_nodes): the curled state's stress of the bottom fibre (curl
    and self-weight) per bin; ``rows``: index of each real axle in the augmented order;
    ``virtual``: (index, group start) of each group's constant row; ``contact_fraction``
    (n_bins,): the curled slab's area in contact (no load: the same at every wander
    point), ``passing_contact`` (n_points, n_bins): the smallest contact area while a
    group passes, and ``deflection`` (n_bins, n_nodes, m, downward) of the curled slab.
    A bin without traffic has no operator (None) and a NaN ``passing_contact``.
    """

    operators: list
    thermal: np.ndarray
    rows: np.ndarray
    virtual: list
    contact_fraction: np.ndarray
    passing_contact: np.ndarray
    deflection: np.ndarray
    _top: dict = field(default_factory=dict, repr=False)

    @classmethod
    def build(
        cls, slab_inputs, vehicle, infl, thermal, offsets, spacing, groups, contact_groups,
        points, say,
    ):  # fmt: skip
        """From the rigid run's :class:`~coupling.rigid.slab_inputs.SlabInputs`, the truck,
        its full-contact :class:`~coupling.rigid.slab_inputs.Influences` ``infl`` and bin
        stresses ``thermal`` (n_bins, n_nodes), axle ``offsets`` (m), the operators'
        steer-grid ``spacing`` (m), repetition ``groups`` (the operator's ranges or None:
        the whole vehicle one repetition), the ``contact_groups`` solved together (the
        axle groups: the repetition groups, or with repetitions by vehicle the truck's
        axle groups, whose corrections then add up) and the wander ``points``' wheel
        paths (m; one: the single path)."""
        scenario = slab_inputs.scenario
        if scenario.analysis.thermal_form != "plate":
            raise ScenarioError(
                'pavement.foundation = "tensionless" needs analysis.thermal_form = "plate" '
                f"(got {scenario.analysis.thermal_form!r}): the contact states are solved with "
                'the plate moment; use pavement.foundation = "full_contact" with "beam"'
            )
        model = slab_inputs.pavement_type()
        comp = slab_inputs.bottom_component
        offsets = np.asarray(offsets, float)
        order, virtual = [], []
        for lo, hi in contact_groups:
            order += list(range(lo, hi))
            virtual.append((len(order), lo))
            order.append(-1 - lo)  # the group's constant row
        order = np.array(order)
        rows = np.array([int(np.flatnonzero(order == j)[0]) for j in range(offsets.size)])
        aug_offsets = np.where(
            order >= 0, offsets[np.maximum(order, 0)], offsets[-1 - np.minimum(order, -1)]
        )
        aug_groups = None
        if groups is not None:
            starts = [int(np.flatnonzero(order == lo)[0]) for lo, _ in groups]
            aug_groups = list(zip(starts, [*starts[1:], order.size], strict=True))
        climate = slab_inputs.climate()
        g_bins = climate.gradients + slab_inputs.built_in_gradient
        n_bins, n_points = g_bins.size, len(points)
        curled = np.empty((n_bins, thermal.shape[-1]))
        deflection = np.outer(g_bins, model.state_response(1.0, "deflection"))
        frac, passing = np.empty(n_bins), np.full((n_points, n_bins), np.nan)
        layout = _Layout(infl.positions, offsets, contact_groups, rows, virtual, comp)
        operators = []
        for k, path in enumerate(points):
            tires = axle_tire_sets(vehicle, float(path))
            by_axle = _influences(slab_inputs, vehicle, infl, comp, path, k)
            per_bin = []
            for b, g in enumerate(g_bins):
                say(
                    f"3/5 slabs lifting off: gradient bin {b + 1} of {n_bins}"
                    + (f", wander point {k + 1} of {n_points}" if n_points > 1 else "")
                    + " (a one-off: cached on disk)"
                )
                # a bin without traffic: its curled slab only (no pass adds its damage)
                sets = layout.corrections(model, tires, float(g), climate.shares[b] > 0)
                if k == 0:  # the curled slab, no load (the same at every wander point)
                    first = sets[0]
                    curled[b] = thermal[b] + first[f"curled_{comp}"].values
                    deflection[b] += first["curled_deflection"].values
                    frac[b] = first.attrs["curled_contact_fraction"]
                if climate.shares[b] == 0:
                    per_bin.append(None)
                    continue
                passing[k, b] = min(float(ds.contact_fraction.min()) for ds in sets)
                tables = layout.tables(sets, by_axle, tires, order.size)
                per_bin.append(
                    PassOperator.build(
                        infl.positions, tables, aug_offsets, spacing, groups=aug_groups
                    )
                )
            operators.append(per_bin)
        return cls(operators, curled, rows, virtual, frac, passing, deflection)

    def with_offsets(self, offsets, spacing: float) -> ContactPasses:
        """The same contact states with the truck's axles at ``offsets`` (m behind the
        steer axle; each constant row where its group's lead axle is): every operator
        rebuilt from its tables on a steer grid of ``spacing`` (m), as
        :class:`~coupling.rigid.one_pass.PassOperator` is for full contact."""
        offsets = np.asarray(offsets, float)
        aug = np.empty(len(self.rows) + len(self.virtual))
        aug[self.rows] = offsets
        for i, lo in self.virtual:
            aug[i] = offsets[lo]

        def moved(op):
            if op is None:
                return None
            positions, tables, _, _ = op.slope_source
            return PassOperator.build(positions, tables, aug, spacing, groups=op.groups)

        operators = [[moved(op) for op in per_bin] for per_bin in self.operators]
        return replace(self, operators=operators, _top={})

    def operator(self, point: int, b: int, top: bool = False) -> PassOperator:
        """The pass operator at wander ``point`` (0: the single path) and bin ``b``, of the
        bottom fibre or (``top``) the top fibre (minus it, made once)."""
        op = self.operators[point][b]
        if not top:
            return op
        if (point, b) not in self._top:
            self._top[point, b] = op.negated()
        return self._top[point, b]

    def life_inputs(self, inputs, cell: tuple, top: bool):
        """``inputs`` (:class:`~coupling.rigid.life.LifeInputs`) for the pass of ``cell``
        (wander point, bin): its operator, the augmented forces, the bin's curled stress
        (of the ``top`` fibre or the bottom one) with the whole traffic share."""
        k, b = cell
        thermal = self.thermal[b][None]
        return replace(
            inputs,
            operator=self.operator(k, b, top),
            forces_by_level=[self.augment(f) for f in inputs.forces_by_level],
            thermal=-thermal if top else thermal,
            shares=np.ones(1),
        )

    def augment(self, forces: AxleForces) -> AxleForces:
        """``forces`` with each group's constant row (1 N all along, static 1 N)."""
        n = len(self.rows) + len(self.virtual)
        force = np.ones((n, forces.distance.size))
        force[self.rows] = forces.force
        offsets, static = np.zeros(n), np.ones(n)
        offsets[self.rows], static[self.rows] = forces.offsets, forces.static_load
        for i, lo in self.virtual:
            offsets[i] = forces.offsets[lo]
        return AxleForces(forces.distance, force, offsets, static, list(forces.names))

    def real_rows(self, array: np.ndarray, axis: int = -2) -> np.ndarray:
        """The real axles' rows of an augmented array (a cotangent's forces)."""
        return np.take(np.asarray(array), self.rows, axis=axis)

    def real_axles(self, bar):
        """A :class:`~coupling.rigid.cotangents.LifeCotangent` of an augmented pass in the
        truck's axles: the constant rows' force cotangents dropped (their force is fixed),
        their offset cotangents added to their group's lead axle (a constant row stands
        where its group's lead axle stands, :meth:`augment`)."""
        offsets = np.asarray(bar.offsets)
        real = np.take(offsets, self.rows, axis=-1).copy()
        for i, lo in self.virtual:
            real[..., lo] += offsets[..., i]
        return replace(bar, forces=[self.real_rows(f) for f in bar.forces], offsets=real)


@dataclass(frozen=True)
class _Layout:
    """How a truck's axle groups sit on the influence functions' axle positions: the
    group ranges ``groups`` with their real ``rows`` and constant rows ``virtual`` in the
    augmented order, and the stress ``component``."""

    positions: np.ndarray
    offsets: np.ndarray
    groups: list
    rows: np.ndarray
    virtual: list
    component: str

    def _group(self, tires, lo, hi):
        rel = -(self.offsets[lo:hi] - self.offsets[lo])  # m along travel from axle lo
        loads = [t.axle_load for t in tires[lo:hi]]
        ok = self.positions + rel.min() >= self.positions[0] - 1e-9  # all axles on the row
        return rel, loads, ok

    def corrections(self, model, tires, g: float, passes: bool) -> list:
        """Each group's lift-off correction at gradient ``g`` (K/m) over its positions
        (``passes`` false: the first group's at one position, for the curled slab)."""
        out = []
        for lo, hi in self.groups if passes else self.groups[:1]:
            rel, loads, ok = self._group(tires, lo, hi)
            at = self.positions[ok] if passes else self.positions[ok][:1]
            out.append(
                model.lift_off_correction(
                    tires[lo:hi], rel, loads, at, g, LIFT_OFF_STRIDE, (self.component,)
                )
            )
        return out

    def tables(self, sets, by_axle, tires, n_rows: int) -> list:
        """The augmented influence tables on the axle positions: each axle's full-contact
        one plus its tangent correction, each group's constant row ``C``."""
        comp, tables = self.component, [None] * n_rows
        for (lo, hi), (iv, _), ds in zip(self.groups, self.virtual, sets, strict=True):
            rel, loads, ok = self._group(tires, lo, hi)
            dT = ds[f"tangent_{comp}"].values  # (axle, position on the row, node)
            dS = ds[f"static_{comp}"].values - ds[f"curled_{comp}"].values[None]
            C = np.zeros((self.positions.size, dT.shape[-1]))
            C[ok] = dS - np.einsum("a,apn->pn", loads, dT)
            tables[iv] = C
            for a, j in enumerate(range(lo, hi)):  # on axle j's own positions
                tables[self.rows[j]] = by_axle[j] + _shifted(self.positions, ok, rel[a], dT[a])
        return tables


def _influences(slab_inputs, vehicle, infl, comp, path, k):
    """The full-contact influence tables at wander point ``k``'s wheel path."""
    if k == 0 and float(path) == slab_inputs.scenario.pavement.wheel_path_offset:
        return infl.by_axle
    return slab_inputs.influences(vehicle, comp, float(path))[0].by_axle


def _shifted(positions, ok, rel, table):
    """A group-position table (rows ``positions[ok]``) on axle positions ``positions``:
    the axle at ``rel`` (m, along travel) from the group's reference; zero where the
    group is not on the modelled row."""
    x = positions[ok] + rel
    out = np.zeros((positions.size, table.shape[-1]))
    inside = (positions >= x[0] - 1e-9) & (positions <= x[-1] + 1e-9)
    i = np.clip(np.searchsorted(x, positions[inside], side="right") - 1, 0, x.size - 2)
    t = np.clip((positions[inside] - x[i]) / (x[i + 1] - x[i]), 0.0, 1.0)[:, None]
    out[inside] = (1 - t) * table[i] + t * table[i + 1]
    return out


def with_foundation(ds, contact: ContactPasses | None, gradients: np.ndarray):
    """``ds`` with its foundation: the attribute ``foundation`` and, when tensionless, per
    gradient bin (``gradients``, K/m with the built-in curl) the curled slab's
    ``contact_fraction``, ``lift_off_fraction`` and ``curled_deflection`` (no traffic),
    and the smallest contact area while an axle group passes."""
    ds.attrs["foundation"] = "full_contact" if contact is None else "tensionless"
    if contact is None:
        return ds
    dims = ("gradient_bin",)
    ds = ds.assign_coords(
        gradient_bin=("gradient_bin", np.arange(1, gradients.size + 1)),
        gradient=(
            dims,
            gradients,
            {"units": "K/m", "long_name": "gradient, built-in curl included"},
        ),
    )
    ds["contact_fraction"] = (
        dims,
        contact.contact_fraction,
        {"units": "1", "long_name": "area of the curled slab on its foundation, no traffic"},
    )
    ds["lift_off_fraction"] = (
        dims,
        1.0 - contact.contact_fraction,
        {"units": "1", "long_name": "area of the curled slab lifted off its foundation"},
    )
    ds["passing_contact_fraction"] = (
        dims,
        np.fmin.reduce(contact.passing_contact, axis=0),  # NaN: a bin without traffic
        {"units": "1", "long_name": "smallest area in contact while an axle group passes"},
    )
    ds["curled_deflection"] = (
        ("gradient_bin", "node"),
        contact.deflection,
        {"units": "m", "long_name": "deflection of the curled slab under its weight, downward"},
    )
    return ds


def contact_passes(case, vehicle, infl, thermal, offsets, spacing, groups, wander, say):
    """The tensionless foundation's :class:`ContactPasses` of an assembled pipeline."""
    from coupling.shared.repetitions import repetition_groups

    a = case.analysis
    if a.stress_criterion != "component":
        raise ScenarioError(
            'pavement.foundation = "tensionless" works with analysis.stress_criterion = '
            f'"component" (got {a.stress_criterion!r}); use pavement.foundation = '
            '"full_contact" for the principal-stress criterion'
        )
    contact_groups = groups.ranges
    if a.repetitions == "vehicle":
        contact_groups = repetition_groups(
            vehicle.axle_names,
            vehicle.model.tire_groups,
            vehicle.axle_offsets,
            mode="axle_group",
            group_spacing=a.axle_group_spacing,
        ).ranges
    points = [case.pavement.wheel_path_offset] if wander is None else list(wander.wander.offsets)
    return ContactPasses.build(
        case.slab,
        vehicle,
        infl,
        thermal,
        offsets,
        spacing,
        None if a.repetitions == "vehicle" else groups.ranges,
        contact_groups,
        points,
        say,
    )


def life_points(lateral_points, shares) -> list[tuple[float, tuple]]:
    """``(weight, (wander point, bin))`` of every pass on a tensionless foundation: each
    lateral wander point's (``(weight, point)``, point None on the single path) gradient
    bins with traffic, weight times the bin's share (a bin without traffic adds none)."""
    return [
        (float(w * s), (0 if k is None else k, b))
        for w, k in lateral_points
        for b, s in enumerate(shares)
        if s > 0
    ]


def tensionless_lives(lives, lateral_points, shares) -> list:
    """``[(weight, lives)]`` per wander point: every (point, bin) pass of
    :func:`life_points` by ``lives`` on the threads (one per core,
    :func:`coupling.rigid.point_threads.map_points`), each point's bins summed in order
    with their traffic shares."""
    from coupling.rigid.point_threads import map_points
    from coupling.shared.wander import combine_lives

    pairs = [p for _, p in life_points(lateral_points, shares)]
    by_pair = dict(zip(pairs, map_points(lives, pairs), strict=True))
    return [
        (
            w,
            combine_lives(
                [
                    (float(shares[b]), by_pair[k2, b])
                    for k2, b in pairs
                    if k2 == (0 if k is None else k)
                ]
            ),
        )
        for w, k in lateral_points
    ]
