"""IDAS's adjoint of the tire forces, given the states at the stations.

``Simulator.function.reverse(n)`` (CasADi's reverse mode of the whole graph) evaluates
the graph's forward part again before the adjoint: the integrator's states at the
stations feed the tire-force output function, whose product needs them. The integrator's
own adjoint then integrates forward once more, taping, and backward. So a sweep runs
the forward problem twice, on top of the forward run that gave the forces.

:func:`adjoint_function` takes the states at the stations as an input (they come with the
forces from ``Simulator.function_with_states``), so the only forward integration left in
a sweep is IDAS's taped one. The pieces are the Simulator's own: the output function's
product at the given states, the integrator's adjoint (``integrator.reverse(n)``, the
same backward problem CasADi builds for the whole graph, compiled through the
compiled-model cache with ``jit``) and the static equilibrium's product. Its result
equals ``Simulator.function.reverse(n)``'s to the bit (tested).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

__all__ = ["adjoint_function"]


def adjoint_function(
    integrator: ca.Function,
    tire_out: ca.Function,
    initial: ca.Function,
    initial_state: ca.Function,
    distance: np.ndarray,
    n_seeds: int,
) -> ca.Function:
    """``(p, states, seeds) -> dJ/dp`` for ``n_seeds`` seeds of the tire forces.

    integrator: the Simulator's IDAS integrator (``x0, z0, p -> xf`` on the stations);
    tire_out: ``(x, s, p) -> tire forces`` at one station; initial: ``p -> (x0, z0, r0)``
    (static equilibrium, its values only); initial_state: ``p -> x0`` (differentiated:
    the algebraic form's ``z0`` needs derivatives of the road's splines that CasADi
    cannot take, and the integrator's ``z0`` has no adjoint); distance: the stations (m).
    ``states`` (n_x, n_stations) are the integrator's states at ``p``; ``seeds``
    (n_tires, n_stations * n_seeds) are the seeds stacked side by side; the result
    (n_p, n_seeds) holds one gradient per seed.
    """
    n_st = len(distance)
    p = ca.MX.sym("p", integrator.size1_in("p"))
    states = ca.MX.sym("states", integrator.size1_out("xf"), n_st)
    seeds = ca.MX.sym("seeds", tire_out.size1_out(0), n_st * n_seeds)
    forces = tire_out.map(n_st)(states, ca.DM(distance).T, ca.repmat(p, 1, n_st))
    _, z0, _ = initial(p)
    x0 = initial_state(p)
    states_bar, p_bar = [], []
    for k in range(n_seeds):  # the output function's product, at the given states
        J = ca.dot(seeds[:, k * n_st : (k + 1) * n_st], forces)
        states_bar.append(ca.gradient(J, states))
        p_bar.append(ca.gradient(J, p))
    # IDAS's adjoint: one taped forward run and one backward sweep for all seeds
    backward = integrator.reverse(n_seeds)(x0=x0, z0=z0, p=p, adj2_xf=ca.horzcat(*states_bar))
    x0_bar, through_p = backward["adj2_x0"], backward["adj2_p"]
    gradients = [
        p_bar[k] + through_p[:, k] + ca.jtimes(x0, p, x0_bar[:, k], True)  # equilibrium
        for k in range(n_seeds)
    ]
    return ca.Function(
        f"tire_forces_adjoint{n_seeds}",
        [p, states, seeds],
        [ca.horzcat(*gradients)],
        ["p", "states", "seeds"],
        ["grad_p"],
    )
