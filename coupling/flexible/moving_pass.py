"""One vehicle pass over a flexible pavement: the moving dynamic loads at response points.

The response points of :class:`pavement.flexible.FlexiblePavement` stand at road
stations ``x_s`` (m along the road; a station plays the part of a slab's approach joint
in :mod:`coupling.rigid.one_pass`). With the steer axle at ``u`` (m from the station), axle
``j`` is at ``u - offset_j`` and presses with its force ``F_j(x_s + u)``; the pavement
answers with the viscoelastic memory of its step response
(:func:`pavement.flexible.moving_response`: each road position held for one time step
``dt = spacing / speed``). One repetition is one passage of an axle group
(:mod:`coupling.shared.repetitions`): each point's peak of the group's response over the pass
counts once.

:meth:`MovingPassOperator.pass_maximum_vjp` is the vector-Jacobian product of the peaks
(active-index subgradient, as :meth:`coupling.rigid.one_pass.PassOperator.pass_maximum_vjp`):
derivatives with respect to the forces, the axle offsets and the time step.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coupling.shared.axle_forces import AxleForces, ForceCotangent
from pavement.flexible import StepResponse, moving_response, moving_response_vjp


@dataclass(frozen=True)
class MovingPassOperator:
    """Eq. 1 and 6 with viscoelastic memory for one vehicle passing one station.

    ``u`` (n_u,): steer-axle positions from the station on a uniform grid; ``constant``
    (n_axles, n_u, n_points) and ``terms`` (n_axles, n_terms, n_u, n_points): each axle's
    step response at its position ``u - offset_j`` (per N of axle load), with their
    slopes in the position; ``groups``: repetition groups as axle ranges (None: the
    whole vehicle); ``sign``: peaks are taken of ``sign * response`` (-1 for compressive
    vertical strains).
    """

    u: np.ndarray
    constant: np.ndarray
    terms: np.ndarray
    constant_slope: np.ndarray
    terms_slope: np.ndarray
    relaxation_times: np.ndarray
    groups: tuple[tuple[int, int], ...] | None = None
    sign: float = 1.0

    @classmethod
    def build(
        cls, steps: list[StepResponse], offsets, spacing: float, groups=None, points=None
    ) -> MovingPassOperator:
        """``steps[j]``: axle j's step response (positions from the station, all on the
        same grid); ``offsets``: axle positions behind the steer axle (m); ``spacing``:
        of the force stations (m); ``points``: indices of the response points kept."""
        offsets = np.asarray(offsets, float)
        positions = np.asarray(steps[0].positions, float)
        lo, hi = positions[0], positions[-1] + offsets.max()
        n_u = int(np.ceil((hi - lo) / spacing)) + 1
        u = lo + np.arange(n_u) * spacing
        parts = []
        for step, off in zip(steps, offsets, strict=True):
            if points is not None:
                step = StepResponse(
                    step.positions,
                    step.constant[:, points],
                    step.terms[:, :, points],
                    step.relaxation_times,
                )
            parts.append(step.sampled(u - off))
        c, t, cs, ts = (np.stack([p[i] for p in parts]) for i in range(4))
        ranges = None if groups is None else tuple((int(a), int(b)) for a, b in groups)
        return cls(u, c, t, cs, ts, np.asarray(steps[0].relaxation_times, float), ranges)

    def negated(self) -> MovingPassOperator:
        """The same operator taking peaks of minus the response (compression)."""
        return MovingPassOperator(
            self.u,
            self.constant,
            self.terms,
            self.constant_slope,
            self.terms_slope,
            self.relaxation_times,
            self.groups,
            -self.sign,
        )

    @property
    def n_points(self) -> int:
        return self.constant.shape[2]

    def stations(self, forces: AxleForces, road_stations) -> np.ndarray:
        """The road stations whose whole pass lies within the simulated run."""
        s = np.asarray(road_stations, float)
        ok = (s + self.u[0] >= forces.distance[0] - 1e-9) & (
            s + self.u[-1] <= forces.distance[-1] + 1e-9
        )
        if not np.any(ok):
            raise ValueError(
                "no station has its whole pass simulated: simulate a longer road "
                f"(the pass spans {self.u[0]:.2f} .. {self.u[-1]:.2f} m around a station)"
            )
        return s[ok]

    def _ranges(self):
        n_ax = self.constant.shape[0]
        return [(0, n_ax)] if self.groups is None else list(self.groups)

    def _forces(self, forces: AxleForces, stations) -> np.ndarray:
        """Forces (n_axles, n_u, n_stations) with the steer axle at ``station + u``."""
        s = (np.asarray(stations, float)[None, :] + self.u[:, None]).ravel()
        return forces.at_steer(s).reshape(-1, self.u.size, len(stations))

    def steered(self, forces: AxleForces, stations) -> np.ndarray:
        """The forces every group's response reads, (n_axles, n_u, n_stations): the
        ``steered`` argument of :meth:`response` and :meth:`pass_maximum`, the same for
        every operator of the same ``u`` (each period's of a pipeline)."""
        return self._forces(forces, stations)

    def response(
        self, forces: AxleForces, stations, dt: float, group=None, steered=None
    ) -> np.ndarray:
        """Response histories (n_u, n_stations, n_points) at the road ``stations`` of the
        axles ``group`` (an axle range; default all), the steer axle at ``station + u``;
        ``steered``: :meth:`steered` of these forces and stations, if made already."""
        lo, hi = group or (0, self.constant.shape[0])
        f = (self._forces(forces, stations) if steered is None else steered)[lo:hi]
        return moving_response(
            f, self.constant[lo:hi], self.terms[lo:hi], self.relaxation_times, dt
        )

    def pass_maximum(
        self, forces: AxleForces, stations, dt: float, *, return_index=False, steered=None
    ):
        """Each point's peak of ``sign * response`` per group and station:
        (n_groups, n_stations, n_points); with ``return_index`` also the steps of the
        peaks (indices into ``u``), which :meth:`pass_maximum_vjp` needs. ``steered``:
        :meth:`steered` of these forces and stations (default: made here, once for all
        the groups)."""
        steered = self.steered(forces, stations) if steered is None else steered
        peaks, index = [], []
        for group in self._ranges():
            r = self.sign * self.response(forces, stations, dt, group, steered)
            i = np.argmax(r, axis=0)
            index.append(i)
            peaks.append(np.take_along_axis(r, i[None], axis=0)[0])
        peaks, index = np.stack(peaks), np.stack(index)
        return (peaks, index) if return_index else peaks

    def pass_maximum_vjp(
        self, forces: AxleForces, stations, dt: float, index, peak_bar, radius=None
    ):
        """Vector-Jacobian product of :meth:`pass_maximum`: ``(ForceCotangent, dt_bar)``.

        ``index``: the peaks' steps from the forward; ``peak_bar``: the derivative with
        respect to the peaks (same shape). The peak is differentiated at its step (the
        exact derivative where it is attained at one step). The force cotangent holds
        the derivatives with respect to the force histories and the axle offsets
        (through the slopes of the step responses in the load position). ``radius``: an
        operator of the same axles and grid holding the derivatives of the step responses
        in each axle's tire radius (:meth:`build` from
        ``FlexiblePavement.step_responses(..., radius_derivative=True)``); then the
        result is ``(ForceCotangent, dt_bar, radius_bar)`` with ``radius_bar`` per axle
        (per m).
        """
        n_ax = self.constant.shape[0]
        n_st = len(stations)
        f = self._forces(forces, stations)
        full = np.zeros_like(f)
        offsets_bar = np.zeros(n_ax)
        radius_bar = np.zeros(n_ax)
        dt_bar = 0.0
        peak_bar = np.asarray(peak_bar, float)
        # only the points whose peaks carry a derivative (a damage law's critical point,
        # the deepest rut's lateral position): the others add exact zeros
        keep = np.flatnonzero(np.any(peak_bar != 0, axis=tuple(range(peak_bar.ndim - 1))))
        sub = (Ellipsis, keep)
        constant, terms = self.constant[sub], self.terms[sub]
        constant_slope, terms_slope = self.constant_slope[sub], self.terms_slope[sub]
        if radius is not None:
            radius_constant, radius_terms = radius.constant[sub], radius.terms[sub]
        st, pt = np.meshgrid(np.arange(n_st), np.arange(keep.size), indexing="ij")
        for g, (lo, hi) in enumerate(self._ranges()):
            rb = np.zeros((self.u.size, n_st, keep.size))
            rb[np.asarray(index[g])[sub], st, pt] = self.sign * peak_bar[g][sub]
            bar = moving_response_vjp(
                f[lo:hi],
                constant[lo:hi],
                terms[lo:hi],
                self.relaxation_times,
                dt,
                rb,
                constant_slope[lo:hi],
                terms_slope[lo:hi],
                None if radius is None else radius_constant[lo:hi],
                None if radius is None else radius_terms[lo:hi],
            )
            if radius is not None:
                radius_bar[lo:hi] += bar.tables
            full[lo:hi] += bar.forces
            offsets_bar[lo:hi] -= bar.position.sum(axis=1)  # axle j is read at u - offset_j
            dt_bar += bar.dt
        s = (np.asarray(stations, float)[None, :] + self.u[:, None]).ravel()
        force_bar = forces.at_steer_vjp(s, full.reshape(n_ax, -1))
        cot = ForceCotangent(force_bar, offsets_bar, np.zeros(n_ax))
        return (cot, dt_bar) if radius is None else (cot, dt_bar, radius_bar)
