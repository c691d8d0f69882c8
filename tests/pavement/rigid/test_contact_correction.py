"""The lift-off correction from coarse meshes (pavement.rigid.contact_correction) against
the contact solution on the analysis mesh, and its exact cases."""

import numpy as np
import pytest

from pavement.rigid import SlabModel
from pavement.rigid.contact_correction import group_correction, node_interpolation
from pavement.rigid.contact_states import curled_state, group_contact_influence

pytestmark = pytest.mark.slow

DRIVE = [dict(offset=0.0, load=88964.0, tires_per_side=2)]
TANDEM = [
    dict(offset=0.0, load=75620.0, tires_per_side=2),
    dict(offset=-1.3208, load=75620.0, tires_per_side=2),
]
NIGHT = -48.12  # K/m: -3 degF/in and MEPDG's -10 degF built-in curl on 10 in


@pytest.fixture(scope="module")
def slabs():
    inputs = dict(joint_spacing="15 ft")
    return SlabModel(**inputs), SlabModel(**inputs, foundation="tensionless")


def test_node_interpolation_is_exact_for_bilinear_fields(slabs):
    full, _ = slabs
    coarse = SlabModel(joint_spacing="15 ft", element_size=0.3)
    cx, cy = coarse.node_coordinates()
    fx, fy = full.node_coordinates()
    P = node_interpolation(coarse, full)
    f = lambda x, y: 2.0 + 0.5 * x - 1.5 * y + 0.25 * x * y  # noqa: E731
    assert np.allclose(P @ f(cx, cy), f(fx, fy), rtol=0, atol=1e-12)
    assert np.allclose(P.sum(axis=1), 1.0)


def test_in_full_contact_the_correction_is_the_weight_settlement_alone(slabs):
    """No gradient and a light axle: every point presses on the foundation, so the
    tensionless and full-contact problems are the same linear one; the weight settles
    the slabs uniformly (gamma h / k) without bending."""
    full, _ = slabs
    light = [dict(DRIVE[0], load=20000.0, axle_load=88964.0)]  # the full axle's patches
    ds = group_correction(full, [1.0, 2.0, 4.0], light, 0.0, cache_dir=False)
    assert ds.contact_fraction.values == pytest.approx(1.0)
    scale = np.abs(full.axle_influence([2.0], cache_dir=False).stress_bottom_xx).max() * 20000.0
    for name in ("static_stress_bottom_xx", "static_stress_bottom_yy", "curled_stress_bottom_xy"):
        assert np.abs(ds[name].values).max() < 1e-7 * float(scale), name
    assert np.abs(ds.tangent_stress_bottom_xx.values).max() < 1e-7 * float(scale) / 20000.0
    settle = full.unit_weight * full.thickness / full.foundation_k
    assert ds.curled_deflection.values == pytest.approx(settle, rel=1e-7)
    assert ds.static_deflection.values == pytest.approx(settle, rel=1e-7)


@pytest.mark.parametrize("axles", [DRIVE, TANDEM], ids=["drive", "tandem"])
def test_correction_gives_the_fine_mesh_contact_solution(slabs, axles):
    """Night curl (the slab lifted over about 40 % of its area): the full-contact
    responses plus the coarse correction against the contact problem solved on the fine
    mesh, at the static loads and for a 30 % load change (the tangent). The largest
    differences are at the slab corners, where the stresses are small (free edges)."""
    full, tensionless = slabs
    positions = np.array([0.3, 1.5, 2.7, 4.2])
    corr = group_correction(full, positions, axles, NIGHT, cache_dir=False)
    linear = group_contact_influence(full, positions, axles, NIGHT, cache_dir=False)
    exact = group_contact_influence(tensionless, positions, axles, NIGHT, cache_dir=False)
    assert 0.45 < exact.contact_fraction.values.min() < 0.8  # a real lift-off case
    rows = np.arange(positions.size)
    for name in ("stress_bottom_xx", "stress_bottom_yy"):
        e = exact[name].values
        approx = linear[name].values + corr[f"static_{name}"].values
        crit = np.abs(e).max(axis=1)
        node = np.abs(e).argmax(axis=1)
        err = np.abs(approx - e)
        assert np.all(err[rows, node] < 0.005 * crit), name
        high = np.abs(e) >= 0.5 * crit[:, None]  # where the stress is half the critical
        assert np.all(err[high] < 0.01 * np.broadcast_to(crit[:, None], e.shape)[high]), name
        assert np.all(err.max(axis=1) < 0.05 * crit), name  # at a corner: stress about 0
        dF = 0.3 * np.array([a["load"] for a in axles])
        t_exact = np.einsum("a,apn->pn", dF, exact[f"tangent_{name}"].values)
        t_approx = np.einsum(
            "a,apn->pn", dF, linear[f"tangent_{name}"].values + corr[f"tangent_{name}"].values
        )
        assert np.all(np.abs(t_approx - t_exact)[rows, node] < 0.005 * crit), name
    # without the correction the full-contact foundation is far off somewhere
    e = exact.stress_bottom_yy.values
    off = np.abs(linear.stress_bottom_yy.values - e).max(axis=1) / np.abs(e).max(axis=1)
    assert off.max() > 0.05


def test_curled_correction_gives_the_fine_curled_state(slabs):
    full, tensionless = slabs
    ds = group_correction(full, [1.5], DRIVE, NIGHT, cache_dir=False)
    curled = curled_state(tensionless, NIGHT, cache_dir=False)
    linear = NIGHT * full.thermal_stress(1.0, cache_dir=False).stress_bottom_xx.values
    e = curled.stress_bottom_xx.values
    approx = linear + ds.curled_stress_bottom_xx.values
    err, crit = np.abs(approx - e), np.abs(e).max()
    assert err[np.abs(e).argmax()] < 0.005 * crit
    assert err.max() < 0.05 * crit  # at the slab corners, where the stress is small
    assert ds.attrs["curled_contact_fraction"] == pytest.approx(
        curled.attrs["contact_fraction"], abs=0.01
    )


def test_stride_interpolates_linearly_between_the_solved_positions(slabs):
    full, _ = slabs
    positions = np.arange(0.5, 1.31, 0.1)  # 9 positions: 0, 2, 4, 6, 8 solved
    every = group_correction(full, positions, DRIVE, NIGHT, cache_dir=False)
    second = group_correction(full, positions, DRIVE, NIGHT, stride=2, cache_dir=False)
    a, b = every.static_stress_bottom_xx.values, second.static_stress_bottom_xx.values
    scale = np.abs(a).max()
    assert np.abs(a[::2] - b[::2]).max() < 1e-9 * scale
    assert np.allclose(b[1::2], 0.5 * (b[:-1:2] + b[2::2]), rtol=0, atol=1e-12 * scale)
    assert np.abs(a - b).max() < 0.01 * scale  # smooth between positions 0.1 m apart
