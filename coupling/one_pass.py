"""One vehicle pass over the slabs: aggregate force (eq. 5) and slab response (eq. 1, 6).

Conventions (SI): road positions in m; ``joints`` are the road positions of the
transverse joints; slab ``k`` runs from ``joints[k]`` (its approach joint, where
the vehicle enters) to ``joints[k] + joint_spacing``. An influence function gives
the response at every node of the analysed slab to 1 N of axle load at position
``p`` measured from that slab's approach joint.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class AxleForces:
    """Tire force of every axle against the steer axle's road position.

    ``force[j, i]`` (N) is the force of axle ``j`` when the steer axle is at road
    position ``distance[i]`` (m); axle ``j`` is then at ``distance[i] - offsets[j]``.
    """

    distance: np.ndarray
    force: np.ndarray
    offsets: np.ndarray
    static_load: np.ndarray
    names: list[str] = field(default_factory=list)

    @classmethod
    def from_simulation(cls, result) -> AxleForces:
        """From a ``vehicles.SimulationResult`` (or anything with the same attributes)."""
        return cls(
            distance=np.asarray(result.distance, float),
            force=np.asarray(result.tire_force, float),
            offsets=np.asarray(result.axle_offsets, float),
            static_load=np.asarray(result.static_load, float),
            names=list(result.axle_names),
        )

    def as_static(self) -> AxleForces:
        """The moving constant load: every axle at its static load all along."""
        const = np.repeat(self.static_load[:, None], self.distance.size, axis=1)
        return AxleForces(self.distance, const, self.offsets, self.static_load, self.names)

    def scaled(self, factor: float) -> AxleForces:
        return AxleForces(
            self.distance, self.force * factor, self.offsets, self.static_load, self.names
        )

    def at_steer(self, s: np.ndarray) -> np.ndarray:
        """Forces (n_axles, len(s)) in N with the steer axle at road positions ``s`` (m)."""
        s = np.asarray(s, float)
        if s.min() < self.distance[0] - 1e-9 or s.max() > self.distance[-1] + 1e-9:
            raise ValueError(
                f"steer axle position {s.min():.2f}..{s.max():.2f} m lies outside the simulated"
                f" run ({self.distance[0]:.2f}..{self.distance[-1]:.2f} m): simulate more slabs"
            )
        return np.stack([np.interp(s, self.distance, f) for f in self.force])

    def at_road(self, axle: int, x_road: np.ndarray) -> np.ndarray:
        """Force (N) of ``axle`` when that axle stands at road positions ``x_road`` (m)."""
        s = np.asarray(x_road, float) + self.offsets[axle]
        return self.at_steer(s)[axle]


def slabs_covered(forces: AxleForces, joints: np.ndarray, steer_from: float, steer_to: float):
    """Indices of the slabs ``k`` for which the steer-axle positions
    ``joints[k] + steer_from .. joints[k] + steer_to`` all lie within the simulated run."""
    joints = np.asarray(joints, float)
    ok = (joints + steer_from >= forces.distance[0] - 1e-9) & (
        joints + steer_to <= forces.distance[-1] + 1e-9
    )
    return np.flatnonzero(ok)


def aggregate_force(
    forces: AxleForces,
    joints: np.ndarray,
    joint_spacing: float,
    *,
    station_spacing: float = 0.1,
    skip_slabs: int = 3,
):
    """Mean aggregate force along the slab, normalised by the static load (eq. 5).

    Returns ``(stations, aggregate, per_axle, slabs)``: stations (m from the approach
    joint, ``0 <= x < joint_spacing``); ``aggregate[k] = sum_j P_jk / sum_j P_static,j``
    averaged over the slabs ``slabs`` (the first ``skip_slabs`` are left out as
    transient); ``per_axle[j, k] = P_jk / P_static,j`` averaged the same way.
    """
    n_st = max(int(round(joint_spacing / station_spacing)), 1)
    stations = np.arange(n_st) * (joint_spacing / n_st)
    slabs = slabs_covered(forces, joints, 0.0, joint_spacing + forces.offsets.max())
    slabs = slabs[slabs >= skip_slabs]
    if slabs.size == 0:
        raise ValueError(
            f"no slab after the {skip_slabs} transient slabs is fully crossed by all axles:"
            " simulate more slabs"
        )
    n_ax = forces.force.shape[0]
    per_axle = np.zeros((n_ax, n_st))
    for k in slabs:
        for j in range(n_ax):
            per_axle[j] += forces.at_road(j, joints[k] + stations)
    per_axle /= slabs.size
    aggregate = per_axle.sum(axis=0) / forces.static_load.sum()
    return stations, aggregate, per_axle / forces.static_load[:, None], slabs


@dataclass(frozen=True)
class PassOperator:
    """Eq. 1 and 6 as linear operators for one vehicle over the analysed slab.

    With the steer axle at ``u`` (m from the approach joint of slab k), axle ``j``
    is at ``u - offset_j``; the response at node ``n`` is
    ``R(u, n) = sum_j F_j(joint_k + u) * I_j(u - offset_j, n)``.
    ``influence[j]`` holds ``I_j(u - offset_j, n)`` on the grid ``u`` (zero where
    the axle is outside the modelled slabs).
    """

    u: np.ndarray
    influence: np.ndarray  # (n_axles, n_u, n_nodes), per N of axle load
    slope: np.ndarray  # (n_axles, n_u, n_nodes): d influence / d position (per N per m)

    @classmethod
    def build(cls, positions, influences, offsets, spacing: float) -> PassOperator:
        """``influences[j]``: array (n_positions, n_nodes) of axle j's influence on the
        position grid ``positions`` (m from the approach joint)."""
        positions = np.asarray(positions, float)
        offsets = np.asarray(offsets, float)
        lo, hi = positions[0], positions[-1] + offsets.max()
        n_u = int(np.ceil((hi - lo) / spacing)) + 1
        u = lo + np.arange(n_u) * spacing
        out = np.zeros((len(offsets), n_u, np.asarray(influences[0]).shape[1]))
        slope = np.zeros_like(out)
        for j, (off, infl) in enumerate(zip(offsets, influences, strict=True)):
            out[j], slope[j] = _interp_rows(positions, np.asarray(infl, float), u - off)
        return cls(u=u, influence=out, slope=slope)

    def response(self, forces: AxleForces, joint: float) -> np.ndarray:
        """Response history R(u, n) (eq. 6) for the slab whose approach joint is ``joint``."""
        f = forces.at_steer(joint + self.u)
        # one pass over the influence functions: 2.4x faster than summing axle by axle
        # (memory-bound), and the same sums in the same order
        return np.einsum("ju,jun->un", f, self.influence)

    @functools.cached_property
    def influence_by_node(self) -> np.ndarray:
        """``influence`` laid out (n_axles, n_nodes, n_u), for per-node searches over u."""
        return np.ascontiguousarray(self.influence.transpose(0, 2, 1))

    def response_by_node(self, forces: AxleForces, joint: float) -> np.ndarray:
        """:meth:`response` transposed, (n_nodes, n_u), computed in that layout (the
        maximising position per node is then a contiguous search)."""
        f = forces.at_steer(joint + self.u)
        return np.einsum("ju,jnu->nu", f, self.influence_by_node)

    def slabs(self, forces: AxleForces, joints, skip_slabs: int = 0) -> np.ndarray:
        """Indices of the slabs (after ``skip_slabs``) whose whole pass was simulated."""
        k = slabs_covered(forces, joints, self.u[0], self.u[-1])
        k = k[k >= skip_slabs]
        if k.size == 0:
            raise ValueError(
                f"no slab after the {skip_slabs} transient slabs has its whole pass simulated"
                " (the vehicle must cross the slab before and after it): simulate more slabs"
            )
        return k

    def pass_maximum(self, forces: AxleForces, joints, slabs) -> np.ndarray:
        """Each node's maximum response for each slab passed: array (n_slabs, n_nodes)."""
        return np.stack([self.response(forces, joints[k]).max(axis=0) for k in slabs])


def _interp_rows(x: np.ndarray, table: np.ndarray, xq: np.ndarray):
    """Linear interpolation of the rows of ``table`` (given at ``x``) at ``xq`` and its
    slope d/dxq; both zero outside ``x``."""
    idx = np.searchsorted(x, xq, side="right") - 1
    inside = (xq >= x[0]) & (xq <= x[-1])
    idx = np.clip(idx, 0, x.size - 2)
    dx = x[idx + 1] - x[idx]
    w = (xq - x[idx]) / dx
    out = (1.0 - w)[:, None] * table[idx] + w[:, None] * table[idx + 1]
    slope = (table[idx + 1] - table[idx]) / dx[:, None]
    out[~inside] = 0.0
    slope[~inside] = 0.0
    return out, slope
