"""International Roughness Index with the golden quarter car.

ASTM E1926 / Sayers (1995), "On the calculation of International Roughness
Index from longitudinal road profile", Transp. Res. Rec. 1501:

* golden car, per unit sprung mass: k1 = 653 s^-2 (tyre), k2 = 63.3 s^-2
  (suspension), c = 6.0 s^-1, mu = 0.15 (unsprung / sprung mass), at 80 km/h;
* the profile is smoothed by a 250 mm moving average, fed in as slope
  ``(y[i+k] - y[i]) / (k dx)``, ``k = max(1, base_samples(dx))``: 0.25 m / dx to the
  nearest integer with halves rounded up, as ASTM E1926 states it (at dx = 0.1 m the
  base is 3 samples = 0.3 m; Python's ``round`` would give 2);
* state ``Z = [z_s, z_s', z_u, z_u']`` (slope units), initialised with the mean
  slope of the first 11 m, ``Z = [s11, 0, s11, 0]``;
* exact discretisation of the linear car for an input held over each step:
  ``Z[i+1] = ST Z[i] + PR u[i]``, ``ST = expm(A dt)``, ``PR = A^-1 (ST - I) B``,
  ``dt = dx / V``;
* rectified slope ``RS[i] = |Z3 - Z1|`` (m/m); IRI is its mean, reported in m/km.

The recursion runs on the modal coordinates of ``ST``: one complex first-order
filter (``scipy.signal.lfilter``) per conjugate pair of modes (body and wheel hop),
no per-point Python loop; tests check it against the plain loop.

``ST`` matches Sayers' published values (dx = 0.25 m) to 6 significant digits,
``PR`` too except its first element, printed 0.005476107: the exact value,
0.005476206, follows from the steady-state identity ``ST[0,0] + ST[0,2] + PR[0] = 1``
(a single-precision artefact of the original table).

Each rectified-slope value is attributed to the distance ``x[i] + k dx / 2`` (the
centre of its 250 mm base); segment IRIs average the values inside a segment of
one continuous run over the whole profile, as profile software does.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from dynapave.units import to_si

from .profile import Profile

__all__ = [
    "GOLDEN_CAR",
    "base_samples",
    "golden_car_matrices",
    "golden_car_transition",
    "rectified_slope",
    "iri",
    "iri_segments",
    "IRISegments",
]

#: Golden quarter car (ASTM E1926), per unit sprung mass.
GOLDEN_CAR = {"k1": 653.0, "k2": 63.3, "c": 6.0, "mu": 0.15}
IRI_SPEED = 80.0 / 3.6  # m/s
BASE_LENGTH = 0.25  # m, moving average
INIT_LENGTH = 11.0  # m, initial slope
MAX_SPACING = 0.3  # m; ASTM E1926 asks for short intervals (<= 0.3 m here)
MILE_TENTH = 160.9344  # m


def golden_car_matrices():
    """Continuous state-space ``(A, B)`` of the golden car, ``Z' = A Z + B u`` (1/s)."""
    k1, k2, c, mu = (GOLDEN_CAR[k] for k in ("k1", "k2", "c", "mu"))
    A = np.array(
        [
            [0.0, 1.0, 0.0, 0.0],
            [-k2, -c, k2, c],
            [0.0, 0.0, 0.0, 1.0],
            [k2 / mu, c / mu, -(k1 + k2) / mu, -c / mu],
        ]
    )
    B = np.array([0.0, 0.0, 0.0, k1 / mu])
    return A, B


def golden_car_transition(sample_spacing):
    """Sayers' ``(ST, PR)`` for a step ``sample_spacing`` (m) at 80 km/h."""
    dx = to_si(sample_spacing, "m", "sample_spacing")
    if not dx > 0:
        raise ValueError(f"sample_spacing = {sample_spacing!r}: must be > 0 m")
    A, B = golden_car_matrices()
    ST = scipy.linalg.expm(A * dx / IRI_SPEED)
    PR = np.linalg.solve(A, (ST - np.eye(4)) @ B)
    return ST, PR


def base_samples(sample_spacing: float) -> int:
    """Samples in the 250 mm moving-average base at ``sample_spacing`` (m): the nearest
    integer to 0.25 m / dx with halves rounded up (ASTM E1926), at least 1."""
    ratio = BASE_LENGTH / sample_spacing
    return max(1, int(np.floor(ratio + 0.5 + 1e-9)))  # 1e-9: a spacing of 0.1 m in roundoff


def _check(profile):
    if not isinstance(profile, Profile):
        raise TypeError(f"profile: expected a pavement.road.Profile, got {type(profile)}")
    dx = profile.sample_spacing
    if dx > MAX_SPACING:
        raise ValueError(
            f"profile.sample_spacing = {dx!r} m: too coarse for IRI; need <= {MAX_SPACING} m"
        )
    k = base_samples(dx)
    if profile.distance.size <= k:
        raise ValueError(
            f"profile length {profile.length!r} m: shorter than one IRI base length "
            f"({k * dx:.4g} m, the 250 mm moving average); need a longer profile"
        )
    return dx, k


#: the golden car's modal form per sample spacing (m), made once per process
_MODAL: dict = {}


def _modal_car(dx: float):
    """``(lam, Vinv, g, c_out)`` of the golden car at step ``dx`` (m): the eigenvalues and
    inverse eigenvectors of ``ST``, the input ``Vinv PR`` and the output ``Z3 - Z1`` in
    modal coordinates; computed once per spacing (every year of a rut loop asks again)."""
    key = float(dx)
    if key not in _MODAL:
        ST, PR = golden_car_transition(dx)
        lam, V = np.linalg.eig(ST)
        Vinv = np.linalg.inv(V)
        c_out = np.array([-1.0, 0.0, 1.0, 0.0]) @ V
        if len(_MODAL) >= 32:  # a few spacings per process; bounded all the same
            _MODAL.clear()
        _MODAL[key] = (lam, Vinv, Vinv @ PR, c_out)
    return _MODAL[key]


def rectified_slope(profile: Profile):
    """Golden-car rectified slope along the profile.

    Returns ``(distance, rs)``: m (centre of each 250 mm base) and m/m
    (``|z_u' - z_s'| / V``). Its mean is the IRI in m/m.
    """
    dx, k = _check(profile)
    y = profile.elevation
    u = (y[k:] - y[:-k]) / (k * dx)  # slope of the 250 mm moving average
    i11 = min(int(round(INIT_LENGTH / dx)), y.size - 1)
    s11 = (y[i11] - y[0]) / (i11 * dx)
    z0 = np.array([s11, 0.0, s11, 0.0])

    lam, Vinv, g, c_out = _modal_car(dx)
    q0 = Vinv @ z0
    # imported here: scipy.signal costs about 0.4 s of CPU to import, which every run
    # (a truck simulation needs pavement.road, not the IRI) would pay otherwise
    import scipy.signal

    out = np.zeros(u.size)
    for j in range(4):  # q_j[i+1] = lam_j q_j[i] + g_j u[i]
        if lam[j].imag < 0:
            continue  # the conjugate partner's filter gives it: 2 Re(...) below
        weight = 2.0 if lam[j].imag > 0 else 1.0
        qj, _ = scipy.signal.lfilter([g[j]], [1.0, -lam[j]], u, zi=[lam[j] * q0[j]])
        out += weight * (c_out[j] * qj).real
    rs = np.abs(out)
    return profile.distance[: u.size] + 0.5 * k * dx, rs


def iri(profile: Profile) -> float:
    """IRI of the whole profile, m/km (= mm/m; x 63.36 for in/mi)."""
    return float(1000.0 * rectified_slope(profile)[1].mean())


@dataclass(frozen=True)
class IRISegments:
    """Per-segment IRI: ``start_m``, ``end_m`` (m) and ``iri_m_per_km`` (m/km)."""

    start_m: np.ndarray
    end_m: np.ndarray
    iri_m_per_km: np.ndarray


def iri_segments(profile: Profile, segment_length=None, *, boundaries=None) -> IRISegments:
    """IRI per segment, m/km, from one continuous golden-car run.

    Give either ``segment_length`` (m or e.g. ``"0.1 mi"``; segments from 0, the
    last one may be shorter), or ``boundaries`` (m, increasing), or
    ``boundaries="joints"`` for one segment per slab (between consecutive
    ``profile.joints``). With neither, ``segment_length = 0.1 mi``.
    """
    x, rs = rectified_slope(profile)
    if boundaries is None:
        seg = MILE_TENTH if segment_length is None else to_si(segment_length, "m", "segment_length")
        if not seg > 0:
            raise ValueError(f"segment_length = {segment_length!r}: must be > 0 m")
        n = int(np.ceil(profile.length / seg - 1e-9))
        edges = np.minimum(np.arange(n + 1) * seg, profile.length)
    else:
        if segment_length is not None:
            raise ValueError("iri_segments: give segment_length or boundaries, not both")
        if isinstance(boundaries, str):
            if boundaries != "joints":
                raise ValueError(f"boundaries = {boundaries!r}: use 'joints' or an array in m")
            edges = np.asarray(profile.joints, dtype=float)
            if edges.size < 2:
                raise ValueError("boundaries='joints': the profile has fewer than 2 joints")
        else:
            edges = np.array([to_si(b, "m", "boundaries") for b in np.atleast_1d(boundaries)])
        if edges.size < 2 or np.any(np.diff(edges) <= 0):
            raise ValueError(f"boundaries: need >= 2 increasing positions, got {edges!r}")
    idx = np.searchsorted(x, edges)
    counts = np.diff(idx)
    if boundaries is None and counts.size > 1 and counts[-1] == 0:
        # a last partial segment shorter than half the base holds no sample: drop it
        edges, idx, counts = edges[:-1], idx[:-1], counts[:-1]
    if np.any(counts == 0):
        i = int(np.flatnonzero(counts == 0)[0])
        raise ValueError(
            f"segment {edges[i]:.4g}..{edges[i + 1]:.4g} m holds no rectified-slope sample "
            f"(outside the profile or shorter than {profile.sample_spacing!r} m)"
        )
    csum = np.concatenate([[0.0], np.cumsum(rs)])
    sums = csum[idx[1:]] - csum[idx[:-1]]
    return IRISegments(edges[:-1].copy(), edges[1:].copy(), 1000.0 * sums / counts)
