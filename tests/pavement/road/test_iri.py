"""IRI: Sayers' published transition matrix, exact identities, frequency-response oracle."""

import numpy as np
import pytest

from pavement.road import Profile, faulted_profile
from pavement.road.iri import (
    base_samples,
    golden_car_transition,
    iri,
    iri_segments,
    rectified_slope,
)

# Sayers (1995), Transp. Res. Rec. 1501, table for dx = 0.25 m (as used in ASTM E1926
# implementations).
ST_PUBLISHED = np.array(
    [
        [0.9966071, 0.01091514, -0.002083274, 0.0003190145],
        [-0.5563044, 0.9438768, -0.8324718, 0.05064701],
        [0.02153176, 0.002126763, 0.7508714, 0.008221888],
        [3.335013, 0.3376467, -39.12762, 0.4347564],
    ]
)
PR_PUBLISHED = np.array([0.005476107, 1.388776, 0.2275968, 35.79262])

# Golden car written out here from its published parameters, independently of the
# implementation (ASTM E1926: k1 = 653, k2 = 63.3, c = 6, mu = 0.15, 80 km/h).
K1, K2, C, MU, V = 653.0, 63.3, 6.0, 0.15, 80 / 3.6
A = np.array(
    [[0, 1, 0, 0], [-K2, -C, K2, C], [0, 0, 0, 1], [K2 / MU, C / MU, -(K1 + K2) / MU, -C / MU]]
)
B = np.array([0, 0, 0, K1 / MU])


def _half_unit_6th_digit(x):
    return 0.5 * 10.0 ** (np.floor(np.log10(np.abs(x))) - 5)


def test_transition_matrix_matches_sayers_to_6_significant_digits():
    ST, PR = golden_car_transition(0.25)
    assert np.all(np.abs(ST - ST_PUBLISHED) <= _half_unit_6th_digit(ST_PUBLISHED))
    # PR[1:] too. PR[0] as printed (0.005476107) breaks the exact steady-state
    # identity ST[0,0] + ST[0,2] + PR[0] = 1 by 7e-8 given the printed ST
    # (a single-precision artefact); it agrees to 5 digits and we check the identity.
    assert np.all(np.abs(PR[1:] - PR_PUBLISHED[1:]) <= _half_unit_6th_digit(PR_PUBLISHED[1:]))
    assert abs(PR[0] / PR_PUBLISHED[0] - 1) < 2e-5
    # steady state of a constant slope input u: Z = [u, 0, u, 0] exactly
    np.testing.assert_allclose(
        np.linalg.solve(np.eye(4) - ST, PR), [1, 0, 1, 0], rtol=0, atol=1e-12
    )


def test_transition_accepts_units():
    ST1, _ = golden_car_transition("25 cm")
    ST2, _ = golden_car_transition(0.25)
    np.testing.assert_array_equal(ST1, ST2)


def _grid(length, dx):
    return np.arange(int(round(length / dx)) + 1) * dx


def test_flat_and_graded_profiles_have_zero_iri():
    x = _grid(200, 0.025)
    assert iri(Profile(x, np.zeros_like(x))) == 0.0
    # a constant 3 % grade (30000 m/km of slope): the 11 m initial slope puts the car
    # in steady state; what is left is rounding
    assert iri(Profile(x, 0.03 * x)) < 1e-9


def test_iri_is_linear_in_amplitude():
    p = faulted_profile(n_slabs=10, roughness_slope_variance=1e-5)
    base = iri(p)
    assert base > 0
    for a in (0.1, 3.0, 17.0):
        q = Profile(p.distance, a * p.elevation)
        assert iri(q) == pytest.approx(a * base, rel=1e-12)


def _oracle(amplitude, wavelength, base=0.25):
    """Steady-state IRI (m/km) of y = a sin(2 pi x / lambda) from the frequency response.

    Slope amplitude a k, 250 mm moving average |sinc|, car response |H(i w)| from
    slope input to Z3 - Z1, and the mean of |cos| = 2 / pi.
    """
    k = 2 * np.pi / wavelength
    H = np.array([-1, 0, 1, 0]) @ np.linalg.solve(1j * k * V * np.eye(4) - A, B)
    return 1000 * (2 / np.pi) * amplitude * k * abs(np.sinc(base / wavelength)) * abs(H)


@pytest.mark.parametrize("wavelength", [1.0, 2.0, 3.0, 5.0, 10.0, 20.0, 40.0])
def test_long_sinusoid_matches_frequency_response(wavelength):
    dx, a = 0.025, 2e-3
    x = _grid(4000, dx)
    p = Profile(x, a * np.sin(2 * np.pi * x / wavelength))
    ref = _oracle(a, wavelength)
    assert iri(p) == pytest.approx(ref, rel=5e-3)  # whole profile, start transient included
    # steady state: whole periods after 200 m; the only error left is the zero-order
    # hold of the recursion, O((dx / lambda)^2)
    n = int((4000 - 201) // wavelength)
    seg = iri_segments(p, boundaries=[200.0, 200.0 + n * wavelength]).iri_m_per_km[0]
    tol = 1e-4 if wavelength >= 5 else 5e-3
    assert seg == pytest.approx(ref, rel=tol)


def test_segments_average_to_overall_and_per_slab():
    # 1 in grid: 30 ft slabs are exactly 360 samples, so every slab is sampled alike
    p = faulted_profile(n_slabs=30, lead_in="100 ft", lead_out="100 ft", sample_spacing="1 in")
    x, rs = rectified_slope(p)
    tenth = iri_segments(p)  # default 0.1 mi
    assert tenth.start_m[0] == 0 and tenth.end_m[-1] == pytest.approx(p.length)
    np.testing.assert_allclose(np.diff(tenth.start_m), 160.9344)
    counts = [
        np.count_nonzero((x >= s) & (x < e))
        for s, e in zip(tenth.start_m, tenth.end_m, strict=True)
    ]
    overall = np.sum(np.array(counts) * tenth.iri_m_per_km) / np.sum(counts)
    assert overall == pytest.approx(iri(p), rel=1e-12)
    # a last partial segment too short to hold a sample is dropped, not an error
    x161 = _grid(161.0, 0.025)
    one = iri_segments(Profile(x161, 1e-3 * np.sin(x161)))
    assert one.end_m.tolist() == [160.9344]
    slabs = iri_segments(p, boundaries="joints")
    assert slabs.iri_m_per_km.size == 30
    np.testing.assert_allclose(slabs.end_m - slabs.start_m, 30 * 0.3048, rtol=1e-12)
    # identical slabs after the first few: the per-slab IRI settles to one value
    # (the car's start transient dies out); the last slab differs, no drop follows it
    tail = slabs.iri_m_per_km[12:-1]
    assert np.ptp(tail) < 1e-6 * tail.mean()
    assert abs(slabs.iri_m_per_km[0] / tail.mean() - 1) > 1e-3  # the first one is not
    # linear in the fault height
    half = iri_segments(p.with_scales(fault_height="0.25 in"), boundaries="joints")
    np.testing.assert_allclose(half.iri_m_per_km, 0.5 * slabs.iri_m_per_km, rtol=1e-12)


def test_bad_input():
    x = _grid(0.1, 0.025)
    with pytest.raises(ValueError, match="shorter than one IRI base length"):
        iri(Profile(x, np.zeros_like(x)))
    x = np.arange(100) * 0.5
    with pytest.raises(ValueError, match="sample_spacing"):
        iri(Profile(x, np.zeros_like(x)))
    p = faulted_profile(n_slabs=3)
    with pytest.raises(ValueError, match="segment_length"):
        iri_segments(p, segment_length="-1 m")
    with pytest.raises(ValueError, match="increasing"):
        iri_segments(p, boundaries=[10.0, 5.0])
    with pytest.raises(ValueError, match="no rectified-slope sample"):
        iri_segments(p, boundaries=[10.001, 10.002])
    with pytest.raises(ValueError, match="sample_spacing"):
        golden_car_transition(0)


def _sayers_loop(y, dx, ST, PR):
    """Sayers' recursion written as the plain per-point loop of ASTM E1926."""
    k = max(1, int(round(0.25 / dx)))
    i11 = int(round(11 / dx))
    z = np.array([(y[i11] - y[0]) / 11, 0.0, (y[i11] - y[0]) / 11, 0.0])
    rs = []
    for i in range(y.size - k):
        z = ST @ z + PR * (y[i + k] - y[i]) / (k * dx)
        rs.append(abs(z[2] - z[0]))
    return np.array(rs)


@pytest.mark.parametrize("dx", [0.25, 0.05])
def test_vectorised_recursion_equals_the_plain_loop(dx):
    p = faulted_profile(n_slabs=8, lead_in=12, lead_out=5, sample_spacing=dx, warp_radius=500)
    rough = np.random.default_rng(0).standard_normal(p.distance.size) * 1e-3
    q = Profile(p.distance, p.elevation + rough)
    _, rs = rectified_slope(q)
    np.testing.assert_allclose(
        rs, _sayers_loop(q.elevation, dx, *golden_car_transition(dx)), rtol=1e-9, atol=1e-12
    )
    if dx == 0.25:  # with Sayers' printed matrices: the same IRI to their precision
        ref = 1000 * _sayers_loop(q.elevation, dx, ST_PUBLISHED, PR_PUBLISHED).mean()
        assert iri(q) == pytest.approx(ref, rel=1e-5)


def test_base_length_rounds_halves_up_as_astm_e1926():
    # 0.25 m / 0.1 m = 2.5 samples: ASTM E1926's nearest integer with halves up gives 3
    # (Python's round gives 2); also for a 0.1 m spacing carrying roundoff either way
    assert base_samples(0.1) == 3
    assert base_samples(0.1 * (1 + 1e-15)) == 3 and base_samples(0.1 * (1 - 1e-15)) == 3
    for dx, k in [(0.25, 1), (0.05, 5), (0.025, 10), (0.0254, 10), (0.2, 1), (0.3, 1)]:
        assert base_samples(dx) == k


@pytest.mark.parametrize("wavelength", [1.5, 2.0])
def test_sinusoid_at_0_1_m_spacing_sees_a_0_3_m_base(wavelength):
    # at dx = 0.1 m the moving average spans 3 samples = 0.3 m: the steady-state IRI
    # follows the frequency response with a 0.3 m base (sinc(0.3 / lambda)), not 0.2 m
    dx, a = 0.1, 2e-3
    x = _grid(4000, dx)
    p = Profile(x, a * np.sin(2 * np.pi * x / wavelength))
    n = int((4000 - 201) // wavelength)
    seg = iri_segments(p, boundaries=[200.0, 200.0 + n * wavelength]).iri_m_per_km[0]
    assert seg == pytest.approx(_oracle(a, wavelength, base=0.3), rel=1e-2)
    assert abs(seg / _oracle(a, wavelength, base=0.2) - 1) > 2.5e-2


def test_the_modal_car_is_made_once_per_spacing_with_the_same_numbers():
    import importlib

    iri_module = importlib.import_module("pavement.road.iri")  # the package exports iri()

    rng = np.random.default_rng(3)
    p = Profile(np.arange(0.0, 60.0, 0.05), 1e-3 * rng.standard_normal(1200))
    iri_module._MODAL.clear()
    first = iri_module.rectified_slope(p)[1]
    assert list(iri_module._MODAL) == [0.05]
    kept = iri_module.rectified_slope(p)[1]  # from the kept modal form
    iri_module._MODAL.clear()
    fresh = iri_module.rectified_slope(p)[1]  # made again
    assert np.array_equal(first, kept) and np.array_equal(first, fresh)
