"""Lateral wander: discretised normal or given points, damage as the weighted sum over
the points' passes (exact identities against single wheel-path runs)."""

import copy

import numpy as np
import pytest
from support.chain import REDUCED

from coupling import cli
from coupling.rigid.gradient import evaluate_with_adjoint
from coupling.rigid.slab_inputs import SlabInputs
from coupling.run import Pipeline
from coupling.scenario import Scenario
from coupling.shared.tire_sets import axle_tire_sets
from coupling.shared.truck_inputs import TruckInputs
from coupling.shared.wander import lateral_wander, standard_normal_points, weighted_sum
from dynapave.errors import ScenarioError
from dynapave.units import INCH

#: the reduced base case with fewer years (each run builds its own pipeline), on full
#: contact: wander's identities on the tensionless foundation, whose contact states each
#: wheel path computes anew, are tests/coupling/rigid/test_tensionless_wander.py's
SHORT = {**REDUCED, "traffic.years": 3, "pavement.foundation": "full_contact"}


# --------------------------------------------------------------------------- points


@pytest.mark.parametrize("rule", ["equal_probability", "gauss_hermite"])
@pytest.mark.parametrize("n", [1, 2, 3, 5, 8])
def test_points_are_symmetric_with_unit_weight(rule, n):
    z, w = standard_normal_points(n, rule)
    assert w.sum() == pytest.approx(1.0, abs=1e-15) and np.all(w > 0)
    np.testing.assert_array_equal(z, -z[::-1])  # the mean is kept exactly
    assert np.all(np.diff(z) > 0)


def test_equal_probability_points_are_the_bins_conditional_means():
    z, w = standard_normal_points(2, "equal_probability")
    np.testing.assert_allclose(z, [-np.sqrt(2 / np.pi), np.sqrt(2 / np.pi)], rtol=1e-14)
    np.testing.assert_array_equal(w, [0.5, 0.5])
    z, w = standard_normal_points(5, "equal_probability")
    # outer bin above the 80 % quantile 0.841621: mean phi(0.841621) / 0.2
    outer = np.exp(-0.5 * 0.8416212335729143**2) / np.sqrt(2 * np.pi) / 0.2
    assert z[-1] == pytest.approx(outer, rel=1e-12) and z[2] == 0.0
    assert float(w @ z**2) == pytest.approx(0.896955, rel=1e-5)  # spread within bins dropped


def test_gauss_hermite_points_integrate_the_normal_moments():
    z, w = standard_normal_points(5, "gauss_hermite")
    for k, moment in ((2, 1.0), (4, 3.0), (6, 15.0), (8, 105.0)):
        assert float(w @ z**k) == pytest.approx(moment, rel=1e-12)


def traffic(**over):
    keys = {f"traffic.{k}": v for k, v in over.items()}
    return Scenario().with_overrides(keys).traffic


def test_zero_deviation_is_the_single_wheel_path_and_one_point_too():
    for t in (traffic(), traffic(wander_std="10 in", wander_points=1)):
        w = lateral_wander(t, 0.4572, (0.1, 1.4))
        assert w.kind == "single"
        np.testing.assert_array_equal(w.offsets, [0.4572])
        np.testing.assert_array_equal(w.weights, [1.0])


def test_normal_points_off_the_slab_are_moved_to_its_edge_and_merged():
    t = traffic(wander_std="20 in", wander_points=5)
    mean, lo, hi = 18 * INCH, 3 * INCH, 56 * INCH
    w = lateral_wander(t, mean, (lo, hi))
    z, _ = standard_normal_points(5)
    expected = np.clip(mean + 20 * INCH * z, lo, hi)
    assert expected[0] == lo and expected[1] > lo  # one point beyond the edge
    np.testing.assert_array_equal(w.offsets, expected)
    far = lateral_wander(traffic(wander_std="36 in", wander_points=5), mean, (lo, hi))
    assert far.offsets[0] == lo and far.offsets.size == 4  # two points at the edge: merged
    np.testing.assert_allclose(far.weights, [0.4, 0.2, 0.2, 0.2], rtol=1e-15)


def test_given_points_must_keep_the_tires_on_the_slab():
    t = traffic(wander_offsets=["-6 in", "6 in"], wander_weights=[0.25, 0.75])
    w = lateral_wander(t, 18 * INCH, (3 * INCH, 56 * INCH))
    np.testing.assert_allclose(w.offsets / INCH, [12, 24], rtol=1e-14)
    assert w.kind == "given"
    with pytest.raises(ScenarioError, match=r"traffic.wander_offsets\[0\] = -16 in.*tires off"):
        bad = traffic(wander_offsets=["-16 in", "6 in"], wander_weights=[0.5, 0.5])
        lateral_wander(bad, 18 * INCH, (3 * INCH, 56 * INCH))


@pytest.mark.slow
def test_the_truck_limits_keep_every_tire_patch_on_the_slab():
    s = Scenario().with_overrides({"traffic.wander_std": "10 in"})
    slab = SlabInputs(s)
    vehicle = TruckInputs(s).vehicle()
    model = slab.pavement_type()
    w = slab.lateral_wander(vehicle)
    assert w.offsets.size == 5 and w.kind.startswith("normal")
    wide = SlabInputs(s.with_overrides({"traffic.wander_std": "1 m"})).lateral_wander(vehicle)
    lo, hi = wide.offsets[[0, -1]]  # both outer points beyond the slab: at its limits
    for y in (lo, hi):
        fits = [model.lateral_range(ts) for ts in axle_tire_sets(vehicle, y)]
        offsets = [ts.wheel_path_offset for ts in axle_tire_sets(vehicle, y)]
        for (a, b), o in zip(fits, offsets, strict=True):
            assert a - 1e-12 <= o <= b + 1e-12  # every tire set on the slab
        bound = [a if y == lo else b for a, b in fits]
        assert min(abs(np.subtract(bound, offsets))) < 1e-12  # one at the slab's edge
        slab.influences(vehicle, wheel_path=y)  # the slab model accepts the extreme positions


def test_weighted_sum_of_one_point_is_that_point_to_the_bit():
    x = np.random.default_rng(1).random((3, 4))
    assert weighted_sum([1.0], [x]) is not None
    np.testing.assert_array_equal(weighted_sum([1.0], [x]), x)
    assert weighted_sum([0.5, 0.5], [None, None]) is None


# --------------------------------------------------------------------------- bad input


@pytest.mark.parametrize(
    "over, message",
    [
        ({"traffic.wander_std": "-1 in"}, "traffic.wander_std = '-1 in': out of range"),
        ({"traffic.wander_points": 0}, "traffic.wander_points = 0: out of range"),
        ({"traffic.wander_rule": "gauss"}, "traffic.wander_rule = 'gauss': unknown"),
        (
            {"traffic.wander_offsets": ["0 in", "5 in"], "traffic.wander_weights": [0.5, 0.6]},
            "traffic.wander_weights = .*must sum to 1",
        ),
        (
            {"traffic.wander_offsets": ["0 in", "5 in"], "traffic.wander_weights": [-0.5, 1.5]},
            r"traffic.wander_weights\[0\] = -0.5: out of range",
        ),
        (
            {"traffic.wander_offsets": ["0 in", "5 in"], "traffic.wander_weights": [1.0]},
            "traffic.wander_weights: 1 weights for 2 traffic.wander_offsets",
        ),
        (
            {"traffic.wander_offsets": ["0 in", "-20 in"], "traffic.wander_weights": [0.5, 0.5]},
            r"traffic.wander_offsets\[1\] = -20 in: .*off the pavement",
        ),
        (
            {
                "traffic.wander_std": "10 in",
                "traffic.wander_offsets": ["0 in"],
                "traffic.wander_weights": [1.0],
            },
            "traffic.wander_std = 10 in with traffic.wander_offsets",
        ),
    ],
)
def test_bad_wander_is_refused_naming_the_key(over, message):
    with pytest.raises(ScenarioError, match=message):
        Scenario().with_overrides(over)


def test_bad_wander_exits_2_on_the_command_line(capsys):
    assert cli.main(["run", "--set", "traffic.wander_std=-1 in"]) == 2
    assert "traffic.wander_std" in capsys.readouterr().err


# --------------------------------------------------------------------------- whole chain


def run(over):
    pipe = Pipeline.build(Scenario().with_overrides({**SHORT, **over}), lambda m: None)
    forces = pipe.forces()
    return pipe, forces, pipe.evaluate(forces)


@pytest.fixture(scope="module")
def single():
    return run({})


@pytest.mark.slow
def test_one_given_point_and_zero_deviation_equal_the_single_wheel_path(single):
    pipe0, _, ref = single
    assert pipe0.wander is None
    one_pipe, _, one = run({"traffic.wander_offsets": ["0 in"], "traffic.wander_weights": [1.0]})
    assert one_pipe.wander is not None  # through the wander machinery, one point
    _, _, zero = run({"traffic.wander_std": "0 in", "traffic.wander_points": 7})
    for ds in (one, zero):
        for name in ref.data_vars:
            np.testing.assert_array_equal(ds[name].values, ref[name].values, err_msg=name)
    assert one.attrs["lateral_wander"].startswith("given: 1 points")
    assert ref.attrs["lateral_wander"].startswith("none")


@pytest.mark.slow
def test_two_points_are_the_weighted_sum_of_the_two_wheel_path_runs():
    """Each cracking mode's damage (case, year, node), its load stress and its damage by
    group are the weighted sums of the runs on the two wheel paths, to the bit; the
    Dataset's sums over the modes to rounding."""
    weights = [0.3, 0.7]
    over = {"traffic.wander_offsets": ["-6 in", "5 in"], "traffic.wander_weights": weights}
    pipe, forces, ds = run(over)
    offsets = pipe.wander.wander.offsets
    refs = [run({"pavement.wheel_path_offset": float(y)}) for y in offsets]
    lives = pipe.service_life(forces)
    ref_lives = [p.service_life(f) for p, f, _ in refs]
    for mode, parts in lives.items():
        for i, got in enumerate(parts):
            expected = weighted_sum(weights, [r[mode][i] for r in ref_lives])
            np.testing.assert_array_equal(got, expected, err_msg=f"{mode} {i}")
    for name in ("damage", "load_stress", "slab_damage_by_group", "slab_damage_by_mode"):
        expected = weighted_sum(weights, [r[2][name].values for r in refs])
        np.testing.assert_allclose(ds[name].values, expected, rtol=1e-14, err_msg=name)
    for name in ("fault_height", "passes", "aggregate_force"):  # the truck and traffic alone
        np.testing.assert_array_equal(ds[name].values, refs[0][2][name].values, err_msg=name)
    by_point = ds["slab_damage_by_wander"]
    for k, r in enumerate(refs):
        np.testing.assert_allclose(by_point.isel(wander=k), weights[k] * r[2]["slab_damage"], 1e-13)
    np.testing.assert_allclose(by_point.sum("wander"), ds["slab_damage"], rtol=1e-13)
    np.testing.assert_array_equal(ds["wander_offset"], offsets)
    assert ds.attrs["lateral_wander"].startswith("given: 2 points")


@pytest.mark.slow
def test_principal_stresses_with_wander_are_the_weighted_sum_of_the_points():
    """Under the principal-stress criterion, the passes at each point (the tensor pass of
    that wheel path) weighted and summed, to the bit; the slab damage's adjoint the
    weighted sum of the points' adjoints."""
    weights = [0.3, 0.7]
    over = {
        **SHORT,
        "analysis.n_slabs_simulated": 7,
        "analysis.transient_slabs": 2,
        "traffic.years": 2,
        "analysis.stress_criterion": "principal",
        "pavement.foundation": "full_contact",  # the principal criterion's foundation
        "traffic.wander_offsets": ["-6 in", "5 in"],
        "traffic.wander_weights": weights,
    }
    pipe = Pipeline.build(Scenario().with_overrides(over), lambda m: None)
    forces = pipe.forces()
    lives = pipe.service_life(forces)
    refs = []
    for k in range(2):  # the same pipeline on one wheel path: that point's tensor pass
        one = copy.copy(pipe)
        one.wander, one.tensor = None, pipe.wander.tensors[k]
        refs.append(one.service_life(forces))
    for mode, parts in lives.items():
        for i, got in enumerate(parts):
            expected = weighted_sum(weights, [r[mode][i] for r in refs])
            np.testing.assert_array_equal(got, expected, err_msg=f"{mode} {i}")
    # the slab damage is linear in each point's damage: so are its value and adjoint
    values, adj = evaluate_with_adjoint(pipe, forces, ["slab_damage"])
    alone = []
    for k in range(2):
        one = copy.copy(pipe)
        one.wander, one.tensor = None, pipe.wander.tensors[k]
        alone.append(evaluate_with_adjoint(one, forces, ["slab_damage"]))
    expected = weighted_sum(weights, [v["slab_damage"] for v, _ in alone])
    assert values["slab_damage"] == pytest.approx(expected, rel=1e-13)
    a, parts = adj["slab_damage"], [x["slab_damage"] for _, x in alone]
    for key in ("offsets", "fault_height", "built_in_gradient"):
        expected = weighted_sum(weights, [np.asarray(getattr(p, key)) for p in parts])
        np.testing.assert_allclose(getattr(a, key), expected, rtol=1e-12, atol=0, err_msg=key)
    for level, got in enumerate(a.forces):
        expected = weighted_sum(weights, [p.forces[level] for p in parts])
        np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-300)
    assert any(np.any(f) for f in a.forces) and a.built_in_gradient != 0


def test_wheel_path_range_is_where_the_slab_model_accepts_the_tires():
    from pavement.rigid.tire_patches import tire_rectangles, wheel_path_range

    geometry = dict(lane_width=3.6576, joint_spacing=9.144, n_slabs=3, element_size=0.05)
    for per_side in (1, 2):
        axle = dict(tires_per_side=per_side, tire_pressure="100 psi", axle_load="18 kip")
        lo, hi = wheel_path_range(lane_width=geometry["lane_width"], **axle)
        assert 0 < lo < hi < geometry["lane_width"]
        for y in (lo, hi):  # on the bounds the patches touch the slab's edges
            rects = tire_rectangles([1.0], wheel_path_offset=y, **geometry, **axle)
            assert min(rects[:, 2]) > 0 and max(rects[:, 3]) < geometry["lane_width"]
            assert min(min(rects[:, 2]), geometry["lane_width"] - max(rects[:, 3])) < 1e-8
        for y in (lo - 1e-3, hi + 1e-3):
            with pytest.raises(ScenarioError, match="outside the slab"):
                tire_rectangles([1.0], wheel_path_offset=y, **geometry, **axle)
