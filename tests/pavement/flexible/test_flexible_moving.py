"""Moving loads on a viscoelastic layered pavement: Boltzmann superposition of step responses."""

import math

import numpy as np
import pytest

from dynapave.errors import ScenarioError
from pavement.flexible import (
    LayeredSystem,
    PronyCompliance,
    PronyRelaxation,
    ViscoelasticSystem,
)
from pavement.flexible.moving import (
    StepResponse,
    moving_response,
    moving_response_vjp,
)

TAU = np.array([1e-3, 1e-2, 1e-1, 1.0])


def random_step(rng, n_pos=41, n_pts=3, n_terms=4):
    positions = np.linspace(-2.0, 2.0, n_pos)
    shape = np.exp(-(positions[:, None] ** 2) / 0.3) * rng.uniform(0.5, 1.5, n_pts)
    constant = 1e-9 * shape
    terms = 1e-9 * rng.uniform(0.0, 1.0, (n_terms, 1, n_pts)) * shape[None]
    return StepResponse(positions, constant, terms, TAU[:n_terms])


def tables(step, load_positions):
    """Sampled tables (and slopes) of each load, stacked over the loads."""
    parts = [step.sampled(x) for x in load_positions]
    return [np.stack([p[i] for p in parts]) for i in range(4)]


def test_elastic_material_gives_influence_times_force():
    rng = np.random.default_rng(0)
    step = random_step(rng, n_terms=0)
    x = np.linspace(-1.9, 1.9, 60)
    f = rng.uniform(2e4, 4e4, (1, x.size))
    c, t, _, _ = tables(step, [x])
    r = moving_response(f, c, t, step.relaxation_times, dt=0.006)
    influence = step.sampled(x)[0]
    np.testing.assert_allclose(r, f[0][:, None] * influence, rtol=1e-14, atol=0)


def test_stationary_constant_load_follows_the_step_response():
    rng = np.random.default_rng(1)
    step = random_step(rng)
    n, dt = 300, 0.01
    x = np.full(n, 0.3)
    c, t, _, _ = tables(step, [x])
    f = np.full((1, n), 5e4)
    r = moving_response(f, c, t, step.relaxation_times, dt)
    want = np.stack([5e4 * _at(step, 0.3, (k + 1) * dt) for k in range(n)])
    np.testing.assert_allclose(r, want, rtol=1e-12)


def _at(step, x, time):
    c, t, _, _ = step.sampled([x])
    growth = -np.expm1(-time / step.relaxation_times)
    return c[0] + growth @ t[:, 0, :]


def test_linear_in_the_forces_and_superposed_over_loads():
    rng = np.random.default_rng(2)
    step = random_step(rng)
    x = np.linspace(-1.5, 1.5, 80)
    loads = [x, x - 1.2, x - 0.35]
    c, t, _, _ = tables(step, loads)
    f = rng.uniform(1e4, 5e4, (3, x.size))
    g = rng.uniform(1e4, 5e4, (3, x.size))
    dt = 0.004
    r = moving_response(f, c, t, TAU, dt)
    alone = sum(
        moving_response(f[j : j + 1], c[j : j + 1], t[j : j + 1], TAU, dt) for j in range(3)
    )
    np.testing.assert_allclose(r, alone, rtol=1e-12, atol=1e-18)
    both = moving_response(2.0 * f - 0.5 * g, c, t, TAU, dt)
    np.testing.assert_allclose(
        both, 2.0 * r - 0.5 * moving_response(g, c, t, TAU, dt), rtol=1e-11, atol=1e-16
    )


def test_vjp_is_the_transpose_and_matches_central_differences():
    rng = np.random.default_rng(3)
    step = random_step(rng)
    x = np.linspace(-1.5, 1.5, 70)
    offsets = np.array([0.0, 1.13])  # no position on a table node (kinks)
    loads = [x - o for o in offsets]
    c, t, cs, ts = tables(step, loads)
    f = rng.uniform(1e4, 5e4, (2, x.size))
    rbar = rng.normal(size=(x.size, step.n_points))
    dt = 0.005
    r = moving_response(f, c, t, TAU, dt)
    bar = moving_response_vjp(f, c, t, TAU, dt, rbar, cs, ts)
    # transpose identity (the response is linear in the forces)
    assert np.vdot(r, rbar) == pytest.approx(np.vdot(f, bar.forces), rel=1e-12)

    # dt: central differences
    def J(d):
        return np.vdot(moving_response(f, c, t, TAU, d), rbar)

    h = 1e-6 * dt
    assert bar.dt == pytest.approx((J(dt + h) - J(dt - h)) / (2 * h), rel=1e-6)

    # axle offset (every step's position of load 1 moves together)
    def K(o):
        cc, tt, _, _ = tables(step, [x - offsets[0], x - o])
        return np.vdot(moving_response(f, cc, tt, TAU, dt), rbar)

    h = 1e-6
    fd = (K(offsets[1] + h) - K(offsets[1] - h)) / (2 * h)
    assert -bar.position[1].sum() == pytest.approx(fd, rel=1e-6)


def test_half_space_surface_deflection_is_boussinesq_times_the_creep_compliance():
    # standard linear solid in compliance form: D(t) = D0 + D1 (1 - exp(-t / tau))
    d0, d1, tau, nu, a = 1 / 3e9, 1 / 4e8, 0.05, 0.35, 0.1
    law = PronyCompliance(d0, [d1], [tau])
    system = LayeredSystem([(0.2, 1e9, nu)], (1e9, nu))  # one material: a half-space
    vs = ViscoelasticSystem(system, {0: law, 1: law})
    q = 1.0 / (math.pi * a * a)  # 1 N
    series = vs.creep_response(q, 0.0, 0.0, 0.0, radius=a, relaxation_times=[tau, 10 * tau])
    coef = series.coefficients()
    step = StepResponse(
        np.array([-1.0, 1.0]),
        np.repeat(coef["deflection_constant"].values[None], 2, 0),
        np.repeat(coef["deflection_terms"].values.T[:, None, :], 2, 1),
        series.relaxation_times,
    )
    n, dt = 200, 2e-3
    c, t, _, _ = tables(step, [np.zeros(n)])
    w = moving_response(np.full((1, n), 1.0), c, t, step.relaxation_times, dt)[:, 0]
    times = (np.arange(n) + 1) * dt
    closed = 2.0 * (1 - nu**2) / (math.pi * a) * law(times)  # Boussinesq, E = 1 / D(t)
    np.testing.assert_allclose(w, closed, rtol=1e-9)


def test_elastic_limits_at_short_and_long_times():
    e_inf, e1, tau, nu, a = 2e8, 3e9, 0.01, 0.35, 0.1
    law = PronyRelaxation(e_inf, [e1], [tau])
    system = LayeredSystem([(0.15, 1e9, nu), (0.3, 2e8, 0.4)], (5e7, 0.45))
    vs = ViscoelasticSystem(system, {0: law})
    taus = np.logspace(-4, 2, 7)
    series = vs.creep_response("100 psi", 0.0, 0.0, [0.0, 0.15], radius=a, relaxation_times=taus)
    coef = series.coefficients()
    glassy = system.with_moduli([e_inf + e1, 2e8, 5e7]).response("100 psi", 0, 0, [0.0, 0.15],
                                                                  radius=a)  # fmt: skip
    rubbery = system.with_moduli([e_inf, 2e8, 5e7]).response("100 psi", 0, 0, [0.0, 0.15],
                                                              radius=a)  # fmt: skip
    late = series(100.0)  # loading time 1e4 relaxation times: E(t) = E_inf
    for name in ("deflection", "strain_xx", "strain_zz"):
        c0 = coef[f"{name}_constant"].values
        np.testing.assert_allclose(c0, glassy[name].values, rtol=1e-12)
        np.testing.assert_allclose(late[name].values[0], rubbery[name].values, rtol=1e-12)


def test_bad_moving_input():
    with pytest.raises(ScenarioError, match="dt"):
        moving_response(np.ones((1, 3)), np.ones((1, 3, 2)), np.ones((1, 1, 3, 2)), [0.1], 0.0)
    with pytest.raises(ScenarioError, match="terms"):
        StepResponse(np.zeros(2), np.zeros((2, 3)), np.zeros((1, 2, 2)), np.ones(1))


def test_load_histories_on_batch_axes_are_independent():
    rng = np.random.default_rng(4)
    step = random_step(rng)
    x = np.linspace(-1.5, 1.5, 50)
    c, t, cs, ts = tables(step, [x, x - 0.9])
    f = rng.uniform(1e4, 5e4, (2, x.size, 3))  # three stations
    dt = 0.004
    r = moving_response(f, c, t, TAU, dt)
    assert r.shape == (x.size, 3, step.n_points)
    for k in range(3):
        np.testing.assert_allclose(r[:, k], moving_response(f[..., k], c, t, TAU, dt), rtol=1e-13)
    rbar = rng.normal(size=r.shape)
    bar = moving_response_vjp(f, c, t, TAU, dt, rbar, cs, ts)
    assert bar.forces.shape == f.shape
    assert np.vdot(r, rbar) == pytest.approx(np.vdot(f, bar.forces), rel=1e-12)
    single = [moving_response_vjp(f[..., k], c, t, TAU, dt, rbar[:, k], cs, ts) for k in range(3)]
    assert bar.dt == pytest.approx(sum(s.dt for s in single), rel=1e-12)
    np.testing.assert_allclose(bar.position, sum(s.position for s in single), rtol=1e-12)


def test_the_in_place_recursion_gives_the_plain_one_to_the_bit():
    from pavement.flexible.moving import _memory, decay_factors

    rng = np.random.default_rng(7)
    step = random_step(rng, n_pts=4)
    n = 90
    xs = [np.linspace(-1.9, 1.9, n) - off for off in (0.0, 0.4, 1.2)]
    c, t, _, _ = tables(step, xs)
    f = rng.uniform(-1e4, 4e4, (3, n, 5))  # three loads, five histories on a batch axis
    f[:, ::7] = 0.0  # exact zeros (a wheel off the ground)
    got = moving_response(f, c, t, step.relaxation_times, 0.004)
    # the recursion as written before: a second array for the memory, a product per term
    a = decay_factors(step.relaxation_times, 0.004)
    want = np.einsum("jn...,jnp->n...p", f, c)
    memory = _memory(np.einsum("jn...,jinp->in...p", f, t), a)
    for bi, mi in zip(1.0 - a, memory, strict=True):
        want += bi * mi
    assert np.array_equal(got.view(np.int64), want.view(np.int64))
