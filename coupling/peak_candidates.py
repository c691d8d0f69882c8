"""Where each node's pass extremes can lie: the pass evaluated at a few steer positions.

A node's response during a pass, ``R(u) = sum_j F_j(u) I_j(u)`` over a repetition
group's axles (eq. 6), is peaked: the influence function of a node is large only while
the axle is near it. With every axle force bounded, ``lo_j <= F_j <= hi_j`` (over all
force histories the pass will see: the fault levels' and their mixtures, which are
convex combinations of them, and the static loads), each position's response lies in
``[B_lo(u), B_hi(u)]`` with ``B_hi = sum_j max(lo_j I_j, hi_j I_j)`` and ``B_lo`` the
same with min. The maximum over the pass is at least ``max_u B_lo``, so it can only be
reached where ``B_hi(u) >= max_u B_lo`` (the minimum likewise); on the base case that
keeps 3 % of the positions for the maximum and 8 % for the minimum.

The response is then evaluated at those positions only, with the same force values
(the same interpolation of the same histories) and the same products summed in the
same axle order as the full pass (:meth:`coupling.one_pass.PassOperator.response`), so
each node's extremes are the full pass's to the bit. The comparison keeps a margin of
1e-9 of the node's largest response, far above rounding, so positions that tie with
the extreme within rounding are kept. Positions where none of the group's axles loads
the node give exactly zero response; one of them stands for all.

Forces outside the bounds (a history the candidates were not built for) are refused
(:meth:`PeakCandidates.covers` says whether they fit): the caller runs the full pass.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coupling import progress
from coupling.one_pass import AxleForces, PassOperator

#: margin of the position test, relative to each node's largest possible response
MARGIN = 1e-9


def force_bounds(histories: list[AxleForces], operator: PassOperator, joints, slabs):
    """Per axle and steer position of the pass (n_axles, n_u) the smallest and largest
    force (N) over the ``slabs`` passed of the ``histories`` and of their static loads:
    bounds of every mixture of them (interpolation in the fault is a convex combination,
    interpolation along the road too) and of the moving constant load. Widened by
    1e-12 of the largest force, against the rounding of the mixtures."""
    lo = hi = None
    for h in histories:
        for k in slabs:
            f = h.at_steer(joints[k] + operator.u)
            lo = f if lo is None else np.minimum(lo, f)
            hi = f if hi is None else np.maximum(hi, f)
    static = np.stack([h.static_load for h in histories], axis=1)
    lo = np.minimum(lo, static.min(axis=1)[:, None])
    hi = np.maximum(hi, static.max(axis=1)[:, None])
    slack = 1e-12 * max(np.abs(lo).max(), np.abs(hi).max())
    return lo - slack, hi + slack


@dataclass(frozen=True)
class NodePositions:
    """Steer positions to evaluate per node, flattened node by node (positions in
    increasing order within a node): ``position`` indices into the operator's ``u``,
    ``start[n]`` where node ``n``'s run begins, ``influence`` (n_group_axles, n) the
    group axles' influence at those positions and nodes (per N)."""

    position: np.ndarray
    start: np.ndarray
    influence: np.ndarray

    def response(self, f: np.ndarray) -> np.ndarray:
        """The response at the kept positions from the group's forces ``f``
        (n_group_axles, n_u), summed axle by axle as the full pass sums them."""
        r = f[0][self.position] * self.influence[0]
        for j in range(1, f.shape[0]):
            r += f[j][self.position] * self.influence[j]
        return r


@dataclass(frozen=True)
class GroupCandidates:
    """One repetition group's kept positions: for the maximum and for the minimum."""

    axles: slice
    upper: NodePositions
    lower: NodePositions


def _positions(keep: np.ndarray, influence: np.ndarray) -> NodePositions:
    position, node = np.nonzero(keep)
    order = np.argsort(node, kind="stable")  # node-major: by node, then position
    position, node = position[order], node[order]
    values = influence[:, position, node]
    # one unloaded position (exactly zero response) stands for all of a node's
    zero = np.flatnonzero(np.all(values == 0.0, axis=0))
    first = zero[np.unique(node[zero], return_index=True)[1]]
    distinct = np.ones(node.size, bool)
    distinct[zero] = False
    distinct[first] = True
    node, position, values = node[distinct], position[distinct], values[:, distinct]
    counts = np.bincount(node, minlength=keep.shape[1])
    if np.any(counts == 0):  # cannot happen: the position of max B_lo passes the test
        raise AssertionError("a node without a candidate position")
    start = np.concatenate([[0], np.cumsum(counts)[:-1]])
    return NodePositions(position, start, np.ascontiguousarray(values))


def _group(influence: np.ndarray, lo: np.ndarray, hi: np.ndarray, axles: slice):
    """Kept positions of one group from its axles' ``influence`` (n, n_u, n_nodes)."""
    upper = lower = size = None
    for j in range(influence.shape[0]):
        a = lo[j][:, None] * influence[j]
        b = hi[j][:, None] * influence[j]
        up = np.maximum(a, b)
        down = np.minimum(a, b, out=a)
        if influence.shape[0] > 1:  # the size of the axle's term, max(|a|, |b|)
            term = np.maximum(up, -down)
            size = term if size is None else np.add(size, term, out=size)
        upper = up if upper is None else np.add(upper, up, out=upper)
        lower = down if lower is None else np.add(lower, down, out=lower)
    if size is None:  # one axle: its term's size is max(B_hi, -B_lo)
        largest = np.maximum(upper.max(axis=0), -lower.min(axis=0))
    else:
        largest = size.max(axis=0)
    margin = MARGIN * largest
    keep_upper = upper >= lower.max(axis=0) - margin
    keep_lower = lower <= upper.min(axis=0) + margin
    return GroupCandidates(
        axles, _positions(keep_upper, influence), _positions(keep_lower, influence)
    )


@dataclass(frozen=True)
class PeakCandidates:
    """The positions where each node's pass maximum and minimum can lie, per repetition
    group of ``operator``, for forces within ``lo``..``hi`` (N, per axle and steer
    position, :func:`force_bounds`) on every slab passed."""

    lo: np.ndarray
    hi: np.ndarray
    groups: tuple[GroupCandidates, ...]
    grouped: bool
    n_positions: int

    @classmethod
    def build(cls, operator: PassOperator, lo, hi) -> PeakCandidates:
        lo, hi = np.asarray(lo, float), np.asarray(hi, float)
        ranges = [(0, lo.size)] if operator.groups is None else operator.groups
        groups = tuple(
            _group(operator.influence[a:b], lo[a:b], hi[a:b], slice(a, b)) for a, b in ranges
        )
        return cls(lo, hi, groups, operator.groups is not None, operator.u.size)

    def kept_fraction(self) -> tuple[float, float]:
        """Fractions of the (axle group, position, node) triples kept for the maximum
        and for the minimum (an indication of the saving)."""
        n = self.groups[0].upper.start.size
        return tuple(
            sum(getattr(g, side).position.size for g in self.groups)
            / (len(self.groups) * n * self.n_positions)
            for side in ("upper", "lower")
        )

    def covers(self, f: np.ndarray) -> bool:
        """Whether the forces ``f`` (n_axles, n_u) of a slab's pass lie within the bounds."""
        return bool(np.all(f >= self.lo) and np.all(f <= self.hi))

    def extremes(self, operator: PassOperator, forces: AxleForces, joints, slabs):
        """``(bottom, top)``: each node's pass maximum of the response and of its negative
        for each slab passed, per repetition group (n_groups, n_slabs, n_nodes; without
        groups (n_slabs, n_nodes)), as :func:`coupling.mode_pair.pass_extremes` gives
        them from the full pass."""
        high = np.empty((len(self.groups), len(slabs), self.groups[0].upper.start.size))
        low = np.empty_like(high)
        previous = None
        for s, k in enumerate(slabs):
            f = forces.at_steer(joints[k] + operator.u)
            if previous is not None and np.array_equal(f, previous):
                high[:, s], low[:, s] = high[:, s - 1], low[:, s - 1]  # the same forces
                progress.advance(f"slab {s + 1} of {len(slabs)}", len(self.groups))
                continue
            previous = f
            if not self.covers(f):
                raise ValueError("forces outside the bounds the candidate positions were built for")
            for g, group in enumerate(self.groups):
                fg = f[group.axles]
                high[g, s] = np.maximum.reduceat(group.upper.response(fg), group.upper.start)
                low[g, s] = np.minimum.reduceat(group.lower.response(fg), group.lower.start)
                low[g, s] *= -1.0
                progress.advance(f"slab {s + 1} of {len(slabs)}")
        if not self.grouped:
            return high[0], low[0]
        return high, low
