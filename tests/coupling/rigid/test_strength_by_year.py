"""The concrete's strength of each year in the rigid life (``pavement.strength_gain``).

A fault height's pass maxima serve every year at that fault; the damage per pass is taken
at each year's modulus of rupture. Checked on small synthetic inputs: the fast stages
against the plain year loop of ``life_reference`` (which evaluates every year on its own),
a constant strength given per year against the one number, the damage of each year
against the MEPDG law at that year's strength written out here, and the vector-Jacobian
products against central differences.
"""

import dataclasses

import numpy as np
import pytest
from support import life_reference as life
from support.synthetic_pass import JOINTS, forces_with, operator_with

from coupling.rigid import principal_life
from coupling.rigid.life import LifeInputs
from coupling.rigid.mode_pair import service_life_pair
from coupling.rigid.mode_pair_adjoint import MODES, damage_by_year_pair, damage_by_year_pair_vjp
from coupling.rigid.tensor_pass import TensorPassOperator
from pavement.damage.strength_gain import modulus_of_rupture_at, modulus_of_rupture_ratio

MR = 4.5e6  # Pa, 28-day
GROUPS = [None, ((0, 1), (1, 3))]
# years 2 and 3 share an interpolated fault, the last two lie beyond the last level
# (clamped): one pass each, two strengths
FAULTS = [0.0035, 0.0062, 0.0062, 0.0081, 0.0097, 0.012, 0.012]
AGES = np.arange(len(FAULTS)) + 0.5  # each year's middle age
GAIN = modulus_of_rupture_at(MR, AGES)  # (years,) Pa


def inputs(op, by_level, strength=GAIN, faults=FAULTS):
    return LifeInputs(
        operator=op,
        joints=JOINTS,
        slabs=op.slabs(by_level[0], JOINTS, skip_slabs=2),
        fault_levels=np.array([0.0, 0.005, 0.01]),
        forces_by_level=by_level,
        faults=np.asarray(faults, float),
        passes=np.linspace(4e3, 1e4, len(faults)),
        thermal=np.array([np.full(7, -0.4e6), np.linspace(0.1e6, 0.5e6, 7)]),
        shares=np.array([0.45, 0.55]),
        modulus_of_rupture=strength,
        law="mepdg",
    )


def levels():
    return [forces_with(seed) for seed in (0, 1, 2)]


def test_the_strength_of_each_year_grows_as_mepdg_says():
    assert np.all(np.diff(GAIN) > 0) and GAIN[0] > MR
    np.testing.assert_array_equal(GAIN, MR * modulus_of_rupture_ratio(AGES))
    x = inputs(operator_with(), levels(), strength=MR)
    np.testing.assert_array_equal(x.strength(), np.full(len(FAULTS), MR))


@pytest.mark.parametrize("groups", GROUPS)
def test_a_constant_strength_per_year_is_the_one_number_to_the_bit(groups):
    op, by_level = operator_with(groups=groups), levels()
    one, _ = damage_by_year_pair(inputs(op, by_level, strength=MR))
    per_year, _ = damage_by_year_pair(inputs(op, by_level, strength=np.full(len(FAULTS), MR)))
    np.testing.assert_array_equal(per_year, one)
    gained, _ = damage_by_year_pair(inputs(op, by_level))
    assert np.all(gained <= one)
    assert np.all(gained[:, -1][one[:, -1] > 0] < one[:, -1][one[:, -1] > 0])
    assert gained[:, -1].max() < 0.5 * one[:, -1].max()  # the law is steep in the strength


@pytest.mark.parametrize("groups", GROUPS)
def test_the_fast_stages_take_each_year_at_its_strength_as_the_plain_loop(groups):
    op, by_level = operator_with(groups=groups), levels()
    x = inputs(op, by_level)
    top = dataclasses.replace(x, operator=op.negated(), thermal=-x.thermal)
    both, record = damage_by_year_pair(x)
    np.testing.assert_array_equal(both[0], life.damage_by_year(x)[0])
    np.testing.assert_array_equal(both[1], life.damage_by_year(top)[0])
    assert len(record.at_fault) == 5 and len(record.at_strength) == 7  # passes reused
    pair = service_life_pair(x)
    for mode, fibre in zip(MODES, (x, top), strict=True):
        for got, want in zip(pair[mode], life.service_life(fibre, by_group=True), strict=True):
            if want is None:
                assert got is None
            else:
                np.testing.assert_array_equal(got, want)


def test_each_years_damage_is_the_mepdg_law_at_that_years_strength():
    """One fault every year (one pass): the damage of year y per pass is
    ``sum_b share_b mean_s 10^-(2 (MR_y / sigma)^1.22)`` of the same pass maxima."""
    op, by_level = operator_with(), levels()
    x = inputs(op, by_level, faults=[0.0062] * len(FAULTS))
    cumulative, record = life.damage_by_year(x)
    fast, _ = damage_by_year_pair(x)
    np.testing.assert_array_equal(fast[0], cumulative)
    (state,) = record.at_fault.values()
    total = state.peak[None] + x.thermal[:, None, :]  # (bin, slab, node)
    per_year = np.diff(cumulative, axis=0, prepend=0.0) / x.passes[:, None]
    for y, mr in enumerate(GAIN):
        ratio = np.where(total > 0, total / mr, np.nan)
        law = np.nan_to_num(10.0 ** (-2.0 * ratio**-1.22), nan=0.0)
        want = np.einsum("b,bn->n", x.shares, law.mean(axis=1))
        np.testing.assert_allclose(per_year[y], want, rtol=1e-12, atol=1e-300)
    # and year to year only the strength moves: later years damage less
    assert np.all(np.diff(per_year.max(axis=1)) < 0)


def fd(f, h):
    return (f(h) - f(-h)) / (2 * h)


@pytest.mark.parametrize("groups", GROUPS)
def test_pair_vjp_with_the_strength_of_each_year_against_central_differences(groups):
    rng = np.random.default_rng(7)
    op, by_level = operator_with(groups=groups), levels()
    x = inputs(op, by_level)
    both, record = damage_by_year_pair(x)
    assert 1e-3 < both[:, -1].max() < 100
    bars = rng.normal(size=(2, *both.shape))  # two outputs
    level_bars, offsets_bar, faults_bar, thermal_bar = damage_by_year_pair_vjp(record, bars)

    def total(o, **changed):  # at a generic point: the maximising positions stay
        d, moved = damage_by_year_pair(dataclasses.replace(x, **changed))
        for f, state in moved.at_fault.items():
            if f in record.at_fault:
                for i, i0 in zip(state.index, record.at_fault[f].index, strict=True):
                    np.testing.assert_array_equal(i, i0)
        return np.vdot(d, bars[o])

    dv = [f.force * rng.normal(size=f.force.shape) for f in by_level]
    d_fault = rng.normal(size=len(FAULTS))
    d_off, offsets = rng.normal(size=3), by_level[0].offsets
    dt = rng.normal(size=x.thermal.shape[-1]) * 1e5

    def moved(t):
        return [forces_with(force=f.force + t * d) for f, d in zip(by_level, dv, strict=True)]

    for o in range(bars.shape[0]):
        want = fd(lambda t, o=o: total(o, forces_by_level=moved(t)), 1e-6)
        got = sum(np.vdot(b[o], d) for b, d in zip(level_bars, dv, strict=True))
        assert got == pytest.approx(want, rel=1e-6)
        want = fd(lambda t, o=o: total(o, faults=x.faults + t * d_fault), 1e-8)
        assert faults_bar[o] @ d_fault == pytest.approx(want, rel=1e-6)
        want = fd(
            lambda t, o=o: total(o, operator=operator_with(offsets + t * d_off, groups=groups)),
            1e-7,
        )
        assert offsets_bar[o] @ d_off == pytest.approx(want, rel=1e-6)
        # every bin's thermal stress of the bottom fibre moved alike (the top fibre's is
        # its negative): the derivative summed over the bins, bottom-up + and top-down -
        want = fd(lambda t, o=o: total(o, thermal=x.thermal + t * dt), 1e-4)
        got = np.einsum("mn,m,n->", thermal_bar[o], [1.0, -1.0], dt)
        assert got == pytest.approx(want, rel=1e-6)
    assert np.all(faults_bar[:, -2:] == 0.0)  # clamped beyond the last level


@pytest.mark.parametrize("groups", GROUPS)
def test_pair_vjp_with_the_strength_of_each_year_is_the_plain_loops(groups):
    rng = np.random.default_rng(3)
    op, by_level = operator_with(groups=groups), levels()
    x = inputs(op, by_level)
    both, record = damage_by_year_pair(x)
    bars = rng.normal(size=(1, *both.shape))
    level_bars, offsets_bar, faults_bar, _ = damage_by_year_pair_vjp(record, bars)
    top = dataclasses.replace(x, operator=op.negated(), thermal=-x.thermal)
    want_levels = [np.zeros_like(f.force) for f in by_level]
    want_offsets, want_faults = 0.0, 0.0
    for m, fibre in enumerate((x, top)):
        lv, off, fb = life.damage_by_year_vjp(life.damage_by_year(fibre)[1], bars[0, m])
        for total, b in zip(want_levels, lv, strict=True):
            total += b
        want_offsets, want_faults = want_offsets + off, want_faults + fb
    for got, want in zip(level_bars, want_levels, strict=True):
        np.testing.assert_allclose(got[0], want, rtol=1e-12, atol=1e-12 * np.abs(want).max())
    np.testing.assert_allclose(offsets_bar[0], want_offsets, rtol=1e-11)
    np.testing.assert_allclose(faults_bar[0], want_faults, rtol=1e-11, atol=1e-300)


def tensor_operator(offsets=None, groups=None):
    kw = {} if offsets is None else {"offsets": offsets}
    xx, yy, xy = (operator_with(seed=s, groups=groups, **kw) for s in (0, 1, 2))
    return TensorPassOperator((xx, yy.negated(), xy))


def curling(n_nodes=7):
    x = np.linspace(0.0, 1.0, n_nodes)
    base = np.stack([1.0e6 * (1 - 0.3 * x), 0.6e6 * (0.5 + x), 0.2e6 * np.sin(3 * x)])
    return np.stack([0.8 * base, -1.1 * base])  # (bin, 3, node)


@pytest.mark.parametrize("groups", GROUPS)
def test_principal_life_with_the_strength_of_each_year(groups):
    """The principal-stress stage: a constant strength per year is the one number to the
    bit; with the gain each year's damage per pass is that of the year's strength, and
    its VJP matches central differences (forces, faults)."""
    rng = np.random.default_rng(13)
    op, by_level = tensor_operator(groups=groups), levels()
    x = dataclasses.replace(inputs(op, by_level), thermal=curling())
    flat = dataclasses.replace(x, modulus_of_rupture=MR)
    one, _ = principal_life.damage_by_year(flat)
    per_year = dataclasses.replace(x, modulus_of_rupture=np.full(len(FAULTS), MR))
    np.testing.assert_array_equal(principal_life.damage_by_year(per_year)[0], one)
    cumulative, record = principal_life.damage_by_year(x)
    assert np.all(cumulative <= one) and cumulative[:, -1].max() < one[:, -1].max()
    rates = np.diff(cumulative, axis=1, prepend=0.0) / x.passes[:, None]
    for y, f in enumerate(FAULTS):
        peaks = record.at_fault[f].peaks.peak
        for i, m in enumerate(MODES):
            rate = principal_life.damage_per_pass(peaks[m], x.shares, GAIN[y], x.law)
            np.testing.assert_allclose(rates[i, y], rate.sum(axis=0) if groups else rate,
                                       rtol=1e-12, atol=1e-300)  # fmt: skip
    static, static_flat = principal_life.service_life(x), principal_life.service_life(flat)
    for m in MODES:  # the constant load: each year at its strength too
        assert np.all(static[m][0][1] <= static_flat[m][0][1])
        assert static[m][0][1][-1].max() < static_flat[m][0][1][-1].max()
    bar = rng.normal(size=cumulative.shape)
    level_bars, _, faults_bar = principal_life.damage_by_year_vjp(record, bar)

    def total(**changed):  # at a generic point: the maximising positions stay
        d, moved = principal_life.damage_by_year(dataclasses.replace(x, **changed))
        for f, state in moved.at_fault.items():
            if f in record.at_fault:
                for m in MODES:
                    want = record.at_fault[f].peaks.index[m]
                    np.testing.assert_array_equal(state.peaks.index[m], want)
        return np.vdot(d, bar)

    dv = [f.force * rng.normal(size=f.force.shape) for f in by_level]
    want = fd(  # (a step of 1e-6 moves some maximising positions here)
        lambda t: total(
            forces_by_level=[
                forces_with(force=f.force + t * d) for f, d in zip(by_level, dv, strict=True)
            ]
        ),
        1e-7,
    )
    got = sum(np.vdot(b, d) for b, d in zip(level_bars, dv, strict=True))
    assert got == pytest.approx(want, rel=1e-6)
    d_fault = rng.normal(size=len(FAULTS))
    want = fd(lambda t: total(faults=x.faults + t * d_fault), 1e-9)
    assert faults_bar @ d_fault == pytest.approx(want, rel=1e-6)
