"""The moving-load contact states by preconditioned CG (pavement.rigid.contact_pcg)
against the direct active-set solver of pavement.rigid.contact."""

import numpy as np
import pytest
from support.contact_reference import direct_group_states

from pavement.rigid import SlabModel
from pavement.rigid import contact_pcg as pcg_module
from pavement.rigid.contact_states import axle_spec, group_states, _state_load, contact_row

PROPS = dict(thickness=0.254, elastic_modulus=27.6e9, poisson_ratio=0.15, foundation_k=54.3e6)
TANDEM = [dict(offset=-0.65, load=68e3, tires_per_side=2), dict(offset=0.65, load=68e3,
          tires_per_side=2)]  # fmt: skip


@pytest.fixture(scope="module")
def slab():
    kw = dict(joint_spacing=4.0, lane_width=3.0, **PROPS, joint_lte=0.6, element_size=0.1)
    return SlabModel(**kw, foundation="tensionless")


def _cg(slab, positions, axles, g):
    specs = [axle_spec(slab, a) for a in axles]
    rects = [slab.tire_rectangles(positions + off, **t) for off, _, t in specs]
    sets = []
    ds = group_states(slab, positions, specs, rects, g, record=sets)
    return sets, ds.stress_bottom_xx.values, ds.tangent_stress_bottom_xx.values


@pytest.mark.parametrize("cg_iterations", [pcg_module.PCG_MAX_ITERATIONS, 0])
def test_group_states_by_cg_are_the_direct_solvers(slab, monkeypatch, cg_iterations):
    """Same converged sets, stresses and tangents to 1e-9 of the largest, at 0.1 m steps
    across a joint under night curl (lift-off moving with the load), with CG and with
    every solve falling back to the direct factorisation (no CG iterations allowed)."""
    monkeypatch.setattr(pcg_module, "PCG_MAX_ITERATIONS", cg_iterations)
    row = contact_row(slab)
    row.__dict__.pop("_curled", None)
    row.__dict__.pop("_reference", None)
    pos = np.arange(-0.7, 0.75, 0.1)
    g = -60.0
    _, sets0, s0, t0, _ = direct_group_states(slab, pos, TANDEM, g)
    t0 = t0.transpose(1, 0, 2)
    sets1, s1, t1 = _cg(slab, pos, TANDEM, g)
    assert any(0 < (a != sets0[0]).sum() for a in sets0)  # the set moves with the load
    assert all(np.array_equal(a, b) for a, b in zip(sets0, sets1, strict=True))
    assert np.abs(s1 - s0).max() < 1e-9 * np.abs(s0).max()
    assert np.abs(t1 - t0).max() < 1e-9 * np.abs(t0).max()
    if cg_iterations:
        assert row._reference[1].refactorisations > 0


def test_refactorisation_from_the_first_changed_dof_is_the_full_factorisation(slab):
    """The factor's columns before the first dof a changed point touches are kept, the
    rest refactorised from the trailing Schur complement: the same factor as a new one."""
    row = contact_row(slab)
    f = _state_load(slab, row, -60.0)
    curled = row.solve(f, np.zeros(len(row.spring), bool)).lifted
    ref = pcg_module.ReferenceContact(row, curled)
    other = curled.copy()
    other[np.flatnonzero(curled)[-200:]] = False  # press the last lifted points down
    ref.refactor(other)
    full = pcg_module.BandCholesky(ref.ab)
    j0 = row.H[np.flatnonzero(other != curled)].indices.min()
    assert ref.ab.shape[0] - 1 <= j0 < ref.ab.shape[1]  # a partial refactorisation
    assert np.abs(ref.factor.c - full.c).max() < 1e-12 * np.abs(full.c).max()
    assert np.array_equal(ref.factor_lifted, other)
