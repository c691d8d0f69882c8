"""Response of a viscoelastic layered pavement to a moving sequence of loads.

A point of the pavement is passed by loads whose positions change from one time
step to the next (the vehicle moves ``spacing`` m along the road in ``dt = spacing /
speed`` s) and whose magnitudes change with them (the dynamic tire forces). As VESYS
does, the viscoelastic memory enters through the system's *unit-step response*: the
response at the point to 1 N applied at time 0 at a fixed position and held,

    S(d, t) = S0(d) + sum_i S_i(d) (1 - exp(-t / tau_i)),

(:class:`StepResponse`; ``d`` the load position relative to the point, from the
quasi-elastic collocation of :class:`~pavement.flexible.viscoelastic.ViscoelasticSystem`).
The load stands at position ``d_k`` during step ``k`` (``k dt <= t < (k + 1) dt``),
so it is a sum of step loads switched on and off (Boltzmann superposition); the
response at the end of step ``n`` (the load still on) is

    R_n = sum_j F_jn S0_j(d_jn) + sum_i b_i M_in,
    M_in = a_i M_i,n-1 + sum_j F_jn S_ij(d_jn),   a_i = exp(-dt / tau_i), b_i = 1 - a_i,

summed over the loads ``j`` (the axles and tires). For a stationary constant load it
is ``F S(d, (n + 1) dt)`` exactly; for an elastic material (no terms) it is the elastic
influence times the force. The response is linear in the forces; :func:`moving_response_vjp`
is its transpose (and the derivative in ``dt``, i.e. in the speed). SI units.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dynapave.errors import ScenarioError

__all__ = [
    "MovingCotangent",
    "StepResponse",
    "decay_factors",
    "moving_response",
    "moving_response_vjp",
]


@dataclass(frozen=True)
class StepResponse:
    """Unit-step responses at points to 1 N held at load positions (a Prony series in time).

    ``positions`` (n_positions,): load positions relative to the points' station (m along
    travel); ``constant`` (n_positions, n_points): the response at loading time 0 (the
    glassy, instantaneous response); ``terms`` (n_terms, n_positions, n_points): the
    Prony amplitudes; ``relaxation_times`` (n_terms,) in s. Response per N.
    """

    positions: np.ndarray
    constant: np.ndarray
    terms: np.ndarray
    relaxation_times: np.ndarray

    def __post_init__(self):
        n_pos, n_pts = np.shape(self.constant)
        if np.shape(self.terms) != (len(self.relaxation_times), n_pos, n_pts):
            raise ScenarioError(
                f"step response terms of shape {np.shape(self.terms)}: expected "
                f"{(len(self.relaxation_times), n_pos, n_pts)}"
            )
        if len(self.positions) != n_pos:
            raise ScenarioError(
                f"step response: {len(self.positions)} positions for {n_pos} rows of constants"
            )

    @classmethod
    def elastic(cls, positions, influence) -> StepResponse:
        """A time-independent response: the elastic influence (n_positions, n_points)."""
        influence = np.asarray(influence, float)
        return cls(
            np.asarray(positions, float),
            influence,
            np.zeros((0, *influence.shape)),
            np.zeros(0),
        )

    @property
    def n_points(self) -> int:
        return self.constant.shape[1]

    def at(self, time) -> np.ndarray:
        """``S(d, t)`` at loading time ``time`` (s, scalar): (n_positions, n_points)."""
        growth = -np.expm1(-float(time) / np.asarray(self.relaxation_times))
        return self.constant + np.tensordot(growth, self.terms, axes=(0, 0))

    def long_time(self) -> np.ndarray:
        """``S(d, t -> infinity)``: the constant plus all terms."""
        return self.constant + self.terms.sum(axis=0)

    def __add__(self, other: StepResponse) -> StepResponse:
        if not (
            np.array_equal(self.positions, other.positions)
            and np.array_equal(self.relaxation_times, other.relaxation_times)
        ):
            raise ValueError("step responses on different positions or relaxation times")
        return StepResponse(
            self.positions,
            self.constant + other.constant,
            self.terms + other.terms,
            self.relaxation_times,
        )

    def scaled(self, factor: float) -> StepResponse:
        return StepResponse(
            self.positions, factor * self.constant, factor * self.terms, self.relaxation_times
        )

    def sampled(self, xq) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Linear interpolation in position at ``xq`` (zero outside ``positions``).

        Returns ``(constant, terms, constant_slope, terms_slope)`` of shapes
        (len(xq), n_points) and (n_terms, len(xq), n_points); the slopes are the
        derivatives in the load position (per m), zero outside.
        """
        x = np.asarray(self.positions, float)
        xq = np.asarray(xq, float)
        idx = np.clip(np.searchsorted(x, xq, side="right") - 1, 0, x.size - 2)
        inside = (xq >= x[0]) & (xq <= x[-1])
        dx = x[idx + 1] - x[idx]
        w = ((xq - x[idx]) / dx)[:, None]
        on = inside[:, None]

        def interp(table):
            value = (1.0 - w) * table[..., idx, :] + w * table[..., idx + 1, :]
            slope = (table[..., idx + 1, :] - table[..., idx, :]) / dx[:, None]
            return np.where(on, value, 0.0), np.where(on, slope, 0.0)

        c, cs = interp(self.constant)
        t, ts = interp(self.terms)
        return c, t, cs, ts


def decay_factors(relaxation_times, dt: float) -> np.ndarray:
    """``a_i = exp(-dt / tau_i)``: how much of each Prony term's memory survives a step."""
    if not dt > 0:
        raise ScenarioError(f"time step dt = {dt!r} s: valid > 0 (spacing / speed)")
    return np.exp(-dt / np.asarray(relaxation_times, float))


def _memory(g: np.ndarray, a: np.ndarray) -> np.ndarray:
    """``M_in = a_i M_i,n-1 + g_in`` along axis 1 (steps) for each term ``i`` (axis 0).

    One vectorised update per step over the terms, batch and points (a step loop over
    arrays is faster than a filter along a strided axis here)."""
    out = np.empty_like(g)
    decay = np.asarray(a, float).reshape(-1, *[1] * (g.ndim - 2))
    out[:, 0] = g[:, 0]
    for n in range(1, g.shape[1]):
        np.multiply(decay, out[:, n - 1], out=out[:, n])
        out[:, n] += g[:, n]
    return out


def _memory_in_place(g: np.ndarray, a: np.ndarray) -> np.ndarray:
    """:func:`_memory` written over ``g`` (returned): the same operations in the same
    order, so the same numbers to the bit, without a second array of ``g``'s size (the
    forward pass's; ``g`` is its own einsum's)."""
    decay = np.asarray(a, float).reshape(-1, *[1] * (g.ndim - 2))
    carry = np.empty_like(g[:, 0])
    for n in range(1, g.shape[1]):
        np.multiply(decay, g[:, n - 1], out=carry)
        g[:, n] += carry  # g + a M: the sum of _memory's a M + g, commuted
    return g


def _memory_transpose(bar: np.ndarray, a: np.ndarray) -> np.ndarray:
    """Transpose of :func:`_memory`: ``L_in = bar_in + a_i L_i,n+1`` (backwards in steps)."""
    return _memory(bar[:, ::-1], a)[:, ::-1]


def moving_response(forces, constant, terms, relaxation_times, dt: float) -> np.ndarray:
    """Response history ``R`` (n_steps, n_points) of the points to moving loads.

    See the module docstring for the recursion.

    Parameters
    ----------
    forces : array_like
        N, shape ``(n_loads, n_steps, *batch)``: load ``j`` during step ``n``, for
        any number of load histories on the trailing ``batch`` axes (e.g. road
        stations).
    constant : ndarray
        Shape ``(n_loads, n_steps, n_points)``: the unit-step response of each load
        at its position during each step at loading time 0 (the glassy response,
        :meth:`StepResponse.sampled`), per N.
    terms : ndarray
        Shape ``(n_loads, n_terms, n_steps, n_points)``: the Prony amplitudes of the
        same step responses, per N, one per relaxation time.
    relaxation_times : sequence of float
        s, one per term; empty for an elastic response.
    dt : float
        s, the step duration.

    Returns
    -------
    ndarray
        Shape ``(n_steps, *batch, n_points)``: the response history, the batch axes
        kept before the points.
    """
    f = np.asarray(forces, float)
    g0 = np.einsum("jn...,jnp->n...p", f, constant)
    if len(relaxation_times) == 0:
        return g0
    a = decay_factors(relaxation_times, dt)
    g = np.einsum("jn...,jinp->in...p", f, terms)
    memory = _memory_in_place(g, a)
    term = np.empty_like(g0)  # b_i M_i, one term at a time, added in term order
    for bi, mi in zip(1.0 - a, memory, strict=True):
        np.multiply(bi, mi, out=term)
        g0 += term
    return g0


@dataclass
class MovingCotangent:
    """Derivatives of a scalar with respect to the inputs of :func:`moving_response`:
    ``forces`` (shaped like them), ``dt`` (per s), and the contractions with the
    position slopes of the tables, ``position`` (n_loads, n_steps): the derivative with
    respect to each load's position during each step (per m, summed over the batch
    axes), when slopes were given."""

    forces: np.ndarray
    dt: float
    position: np.ndarray | None = None
    #: the contraction with given derivatives of the tables (e.g. in the tire radius), one
    #: per load, when they were given
    tables: np.ndarray | None = None


def moving_response_vjp(
    forces,
    constant,
    terms,
    relaxation_times,
    dt: float,
    response_bar,
    constant_slope=None,
    terms_slope=None,
    constant_dot=None,
    terms_dot=None,
) -> MovingCotangent:
    """Vector-Jacobian product of :func:`moving_response`.

    ``response_bar`` (n_steps, n_points): the derivative of a scalar with respect to the
    response. Returns its derivatives with respect to the forces and ``dt`` (through
    ``a_i`` and ``b_i``) and, with the slopes of the tables in the load position
    (:meth:`StepResponse.sampled`), with respect to each load's position; with table
    derivatives ``constant_dot``, ``terms_dot`` (shaped like ``constant``, ``terms``; e.g.
    in a tire radius) the derivative along them, one per load (``tables``).
    """
    f = np.asarray(forces, float)
    batch = f.shape[2:]
    f = f.reshape(*f.shape[:2], -1)  # (n_loads, n_steps, n_batch)
    rb = np.asarray(response_bar, float).reshape(f.shape[1], f.shape[2], -1)
    force_bar = np.einsum("nbp,jnp->jnb", rb, constant)
    position_bar = None
    if constant_slope is not None:
        position_bar = np.einsum("jnb,nbp,jnp->jn", f, rb, constant_slope)
    tables_bar = None
    if constant_dot is not None:
        tables_bar = np.einsum("jnb,nbp,jnp->j", f, rb, constant_dot)
    if len(relaxation_times) == 0:
        return MovingCotangent(
            force_bar.reshape(*f.shape[:2], *batch), 0.0, position_bar, tables_bar
        )
    tau = np.asarray(relaxation_times, float)
    a = decay_factors(tau, dt)
    b = 1.0 - a
    g = np.einsum("jnb,jinp->inbp", f, terms)
    memory = _memory(g, a)
    # adjoint of M: L_in = b_i rbar_n + a_i L_i,n+1; g_bar = L
    lam = _memory_transpose(b[:, None, None, None] * rb[None], a)
    force_bar += np.einsum("inbp,jinp->jnb", lam, terms)
    if terms_slope is not None:
        position_bar += np.einsum("jnb,inbp,jinp->jn", f, lam, terms_slope)
    if terms_dot is not None:
        tables_bar += np.einsum("jnb,inbp,jinp->j", f, lam, terms_dot)
    # R depends on b_i directly and on a_i through M_in = a_i M_i,n-1 + g_in
    b_bar = np.einsum("nbp,inbp->i", rb, memory)
    a_bar = np.einsum("inbp,inbp->i", lam[:, 1:], memory[:, :-1])
    force_bar = force_bar.reshape(*f.shape[:2], *batch)
    dt_bar = float(np.sum((a / tau) * (b_bar - a_bar)))
    return MovingCotangent(force_bar, dt_bar, position_bar, tables_bar)
