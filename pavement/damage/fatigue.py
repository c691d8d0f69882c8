"""Concrete fatigue: allowable repetitions, damage per repetition, Miner's sum.

The stress ratio ``SR = sigma / MR`` (tensile stress over modulus of rupture) gives the
allowable number of repetitions ``N`` from a fatigue law; Miner's hypothesis sums
``n / N``.

The functions accept numpy arrays (and scalars) and CasADi ``SX``, ``MX`` or ``DM``
expressions alike, so that the whole chain from vehicle parameters to damage stays
differentiable (for gradients of the life). They are written with operators and a small
namespace switch (``numpy`` or ``casadi``); the only branches are the PCA law's
stress-ratio ranges, built with ``casadi.if_else`` for symbolic input.

Sources
-------
- MEPDG fatigue: NCHRP 1-37A (2004), *Guide for Mechanistic-Empirical Design of New and
  Rehabilitated Pavement Structures*, Part 3, Ch. 4 (JPCP transverse cracking), and
  AASHTO, *Mechanistic-Empirical Pavement Design Guide: A Manual of Practice* (2008):
  ``log10 N = C1 (MR / sigma)^C2`` with the global calibration C1 = 2.0, C2 = 1.22.
  (NCHRP 1-37A printed the law with an additional constant ``+ 0.4371``; pass
  ``offset=0.4371`` to use that form.) As published in those documents, not checked
  against the originals here.
- PCA fatigue: Portland Cement Association (1984), *Thickness Design for Concrete
  Highway and Street Pavements* (EB109), as written in Y. H. Huang, *Pavement Analysis
  and Design*, 2nd ed. (2004), ch. 12: SR >= 0.55: ``log10 N = 11.737 - 12.077 SR``;
  0.45 < SR < 0.55: ``N = (4.2577 / (SR - 0.4325))^3.268``; SR <= 0.45: unlimited.
  (The two finite branches agree to 0.15 percent at SR = 0.55, a check on the
  constants, see ``tests/test_damage.py``; the first band is the IRC:58 form
  ``N = 10^((0.9718 - SR) / 0.0828)``, and an IRC:58 worked fatigue table is reproduced
  by these equations to within 1 percent.)
"""

from __future__ import annotations

import math

import numpy as np

from pavement.damage.numeric import as_numeric, check_nonnegative, is_casadi, namespace

__all__ = [
    "MEPDG_C1",
    "MEPDG_C2",
    "FATIGUE_LAWS",
    "allowable_repetitions",
    "damage_per_repetition",
    "damage_per_repetition_slope",
    "damage_per_repetition_with_slope",
    "mepdg_damage_in_place",
    "mepdg_damage_with_slope_in_place",
    "mepdg_zero_below",
    "miner_damage",
    "cumulative_miner_damage",
    "miner_sum",
    "miner_sum_vjp",
]

MEPDG_C1 = 2.0
MEPDG_C2 = 1.22
FATIGUE_LAWS = ("mepdg", "pca")

# PCA (1984) fatigue law constants (see module docstring).
_PCA_UPPER = 0.55  # SR at and above which the log-linear branch applies
_PCA_ENDURANCE = 0.45  # SR at or below which repetitions are unlimited
_PCA_A, _PCA_B = 11.737, 12.077
_PCA_C, _PCA_D, _PCA_E = 4.2577, 0.4325, 3.268

_LN10 = math.log(10.0)


def allowable_repetitions(
    stress_ratio, law: str = "mepdg", *, C1=MEPDG_C1, C2=MEPDG_C2, offset=0.0
):
    """Allowable load repetitions ``N`` at a stress ratio ``SR = sigma / MR`` (dimensionless).

    ``law="mepdg"``: ``log10 N = C1 (1/SR)^C2 + offset`` (MEPDG JPCP fatigue;
    C1 = 2.0, C2 = 1.22, offset 0 by default). ``SR <= 0`` (compression or no
    stress) gives ``N = inf``.

    ``law="pca"``: PCA (1984), three ranges (see the module docstring);
    ``SR <= 0.45`` gives ``N = inf`` (unlimited).

    Works elementwise on numpy arrays and on CasADi expressions (the PCA
    ranges become ``casadi.if_else``; ``inf`` where unlimited). For symbolic
    work prefer :func:`damage_per_repetition` (= 1/N), which stays finite.
    """
    law = _check_law(law)
    sr = as_numeric(stress_ratio, "stress_ratio")
    if is_casadi(sr):
        return 1.0 / damage_per_repetition(sr, law, C1=C1, C2=C2, offset=offset)
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        inv = damage_per_repetition(sr, law, C1=C1, C2=C2, offset=offset)
        return np.where(inv > 0, 1.0 / np.where(inv > 0, inv, 1.0), np.inf)


def damage_per_repetition(
    stress_ratio, law: str = "mepdg", *, C1=MEPDG_C1, C2=MEPDG_C2, offset=0.0
):
    """Miner damage of one repetition, ``1 / N(SR)`` (dimensionless); 0 where N is unlimited.

    Same laws and arguments as :func:`allowable_repetitions`. Finite and
    continuous for every stress ratio (MEPDG: smooth for SR > 0 and tends to 0
    as SR -> 0+; PCA: continuous except for the law's own jump at SR = 0.45 and
    its 0.15 percent mismatch at SR = 0.55), so it is the form to differentiate.

    MEPDG: ``1/N = 10^-(C1 SR^-C2 + offset)``, written ``exp(-ln10 (...))``.
    For SR <= 0 the value is 0 (no tensile stress, no damage); numpy and
    CasADi give the same numbers.
    """
    law = _check_law(law)
    sr = as_numeric(stress_ratio, "stress_ratio")
    ns = namespace(sr)
    if law == "mepdg":
        if is_casadi(sr):
            import casadi

            positive = sr > 0
            safe = casadi.if_else(positive, sr, 1.0)
            value = ns.exp(-_LN10 * (C1 * safe ** (-C2) + offset))
            return casadi.if_else(positive, value, 0.0)
        return mepdg_damage_in_place(np.array(sr, dtype=float), C1=C1, C2=C2, offset=offset)
    # PCA (1984), three ranges; each branch evaluated on a clamped argument so
    # that neither numpy nor CasADi sees a negative base or an overflow.
    if is_casadi(sr):
        import casadi

        hi = casadi.fmax(sr, _PCA_UPPER)
        mid = casadi.fmin(casadi.fmax(sr, _PCA_ENDURANCE), _PCA_UPPER)
        upper = casadi.exp(-_LN10 * (_PCA_A - _PCA_B * hi))
        middle = ((mid - _PCA_D) / _PCA_C) ** _PCA_E
        return casadi.if_else(
            sr >= _PCA_UPPER, upper, casadi.if_else(sr > _PCA_ENDURANCE, middle, 0.0)
        )
    hi = np.maximum(sr, _PCA_UPPER)
    mid = np.clip(sr, _PCA_ENDURANCE, _PCA_UPPER)
    upper = np.exp(-_LN10 * (_PCA_A - _PCA_B * hi))
    middle = ((mid - _PCA_D) / _PCA_C) ** _PCA_E
    return np.where(sr >= _PCA_UPPER, upper, np.where(sr > _PCA_ENDURANCE, middle, 0.0))


def mepdg_zero_below(C1=MEPDG_C1, C2=MEPDG_C2, offset=0.0) -> float:
    """A stress ratio at and below which the MEPDG damage ``10^-(C1 SR^-C2 + offset)`` is
    exactly 0.0 in double precision: there the exponent is at most -800 (``exp``
    underflows to zero below -745). 0.0 when the coefficients are not positive scalars."""
    if np.ndim(C1) or np.ndim(C2) or np.ndim(offset) or not (C1 > 0 and C2 > 0):
        return 0.0
    need = 800.0 / _LN10 - offset
    return float((C1 / need) ** (1.0 / C2)) if need > 0 else 0.0


def mepdg_damage_in_place(
    sr: np.ndarray, *, C1=MEPDG_C1, C2=MEPDG_C2, offset=0.0, zero_below=None, mask=None
):
    """The MEPDG branch of :func:`damage_per_repetition` for a float array ``sr``, written
    into ``sr`` itself and returned: the same numbers. Stress ratios at or below
    ``zero_below`` (default :func:`mepdg_zero_below`: no tension, or a damage that
    underflows to 0.0) are set to 0.0 without evaluating the law (``exp`` of a huge
    negative number is many times slower than of a moderate one); the others go through
    the same operations in the same order. ``mask``: a boolean array shaped like ``sr``
    to work in (optional)."""
    dead = _set_aside_dead(sr, zero_below, mask, C1, C2, offset)
    np.power(sr, -C2, out=sr)
    if np.ndim(C1) == 0 and np.ndim(offset) == 0 and offset == 0.0 and _power_of_two(C1):
        sr *= C1 * -_LN10  # exact: x C1 is exact, so (x C1)(-ln10) = x (C1 (-ln10))
    else:
        sr *= C1
        if np.ndim(offset) or offset != 0.0:  # x + 0.0 is x for the positive x here
            sr += offset
        sr *= -_LN10
    np.exp(sr, out=sr)
    np.copyto(sr, 0.0, where=dead)
    return sr


def mepdg_damage_with_slope_in_place(
    sr: np.ndarray, value: np.ndarray, *, C1=MEPDG_C1, C2=MEPDG_C2, offset=0.0, zero_below=None,
    mask=None,
):  # fmt: skip
    """:func:`damage_per_repetition_with_slope` of the MEPDG law for a float array ``sr``
    without temporaries: the damage written into ``value`` (shaped like ``sr``), the
    slope into ``sr`` itself, the same numbers (the same operations in the same order).
    ``zero_below`` and ``mask`` as for :func:`mepdg_damage_in_place`."""
    dead = _set_aside_dead(sr, zero_below, mask, C1, C2, offset)
    np.power(sr, -C2, out=value)  # SR^-C2
    np.divide(value, sr, out=sr)  # SR^-C2 / SR, for the slope
    value *= C1
    value += offset
    value *= -_LN10
    np.exp(value, out=value)
    np.copyto(value, 0.0, where=dead)
    sr *= _LN10 * C1 * C2
    sr *= value
    return value, sr


def _set_aside_dead(sr, zero_below, mask, C1, C2, offset):
    """The ratios at or below ``zero_below`` (default :func:`mepdg_zero_below`), whose
    damage is exactly 0.0, as a boolean array (in ``mask`` if given); they are set to 1.0
    in ``sr`` so the law runs on harmless values there."""
    if zero_below is None:
        zero_below = mepdg_zero_below(C1, C2, offset)
    if mask is None or np.ndim(sr) == 0:
        dead = ~np.greater(sr, zero_below)
    else:
        dead = np.greater(sr, zero_below, out=mask)
        np.logical_not(dead, out=dead)
    np.copyto(sr, 1.0, where=dead)
    return dead


def _power_of_two(x) -> bool:
    return x > 0 and math.isfinite(x) and math.frexp(x)[0] == 0.5


def damage_per_repetition_slope(
    stress_ratio, law: str = "mepdg", *, C1=MEPDG_C1, C2=MEPDG_C2, offset=0.0
):
    """d(1/N)/d(SR) of :func:`damage_per_repetition`, closed form (numpy arrays).

    MEPDG: ``ln10 C1 C2 SR^-(C2+1) / N``; PCA: ``ln10 B / N`` on the log-linear branch,
    ``(E/C) ((SR - D)/C)^(E-1)`` between the endurance limit and 0.55, 0 below it.
    Equal to CasADi's derivative of the same expression (tests).
    """
    law = _check_law(law)
    sr = np.asarray(as_numeric(stress_ratio, "stress_ratio"), dtype=float)
    value = damage_per_repetition(sr, law, C1=C1, C2=C2, offset=offset)
    if law == "mepdg":
        safe = np.where(sr > 0, sr, 1.0)
        return np.where(sr > 0, _LN10 * C1 * C2 * safe ** (-C2 - 1.0) * value, 0.0)
    mid = np.clip(sr, _PCA_ENDURANCE, _PCA_UPPER)
    middle = _PCA_E / _PCA_C * ((mid - _PCA_D) / _PCA_C) ** (_PCA_E - 1.0)
    return np.where(
        sr >= _PCA_UPPER, _LN10 * _PCA_B * value, np.where(sr > _PCA_ENDURANCE, middle, 0.0)
    )


def damage_per_repetition_with_slope(
    stress_ratio, law: str = "mepdg", *, C1=MEPDG_C1, C2=MEPDG_C2, offset=0.0
):
    """``(value, slope)``: :func:`damage_per_repetition` (the same numbers to the bit) and
    its slope d(1/N)/d(SR) (:func:`damage_per_repetition_slope`, equal to rounding) from
    one evaluation of the law (numpy arrays): MEPDG's power ``SR^-C2`` is computed once,
    the slope is ``ln10 C1 C2 SR^-C2 / SR / N``. Stress ratios at or below
    :func:`mepdg_zero_below` (no tension, or a damage that underflows to 0.0) give 0.0
    for both without evaluating the law (``exp`` of a huge negative number is many times
    slower than of a moderate one)."""
    law = _check_law(law)
    sr = np.asarray(as_numeric(stress_ratio, "stress_ratio"), dtype=float)
    if law != "mepdg":
        value = damage_per_repetition(sr, law, C1=C1, C2=C2, offset=offset)
        return value, damage_per_repetition_slope(sr, law, C1=C1, C2=C2, offset=offset)
    positive = sr > mepdg_zero_below(C1, C2, offset)
    safe = np.where(positive, sr, 1.0)
    power = np.power(safe, -C2)
    value = power * C1  # then the operations of damage_per_repetition, in its order
    value += offset
    value *= -_LN10
    np.exp(value, out=value)
    np.copyto(value, 0.0, where=~positive)
    power /= safe
    power *= _LN10 * C1 * C2
    power *= value  # zero where SR <= 0 (the value is)
    return value, power


def miner_damage(n, N):
    """Miner's damage ``n / N`` (dimensionless) for ``n`` applied and ``N`` allowable repetitions.

    Elementwise; ``N = inf`` gives 0. Arrays broadcast; CasADi expressions allowed.
    """
    n = as_numeric(n, "n")
    N = as_numeric(N, "N")
    if is_casadi(n, N):
        return n / N
    check_nonnegative(n, "n")
    if np.any(N <= 0):
        raise ValueError(f"N: allowable repetitions must be > 0, got {np.min(N)!r}")
    return n / N


def cumulative_miner_damage(n, N, axis: int = 0):
    """Running Miner's sum ``cumsum(n / N)`` along ``axis`` (e.g. over years or passes).

    For CasADi input the sum runs along ``axis`` 0 (rows) or 1 (columns).
    """
    d = miner_damage(n, N)
    if is_casadi(d):
        import casadi

        return casadi.cumsum(d, 0 if axis in (0, -2) else 1)
    return np.cumsum(d, axis=axis)


def miner_sum(repetitions, per_repetition):
    """Running Miner's sum ``D_i = sum_{k <= i} n_k / N_k`` written with the damage per
    repetition ``1 / N_k`` (finite where ``N`` is unlimited, so differentiable).

    ``repetitions``: (n_periods,) repetitions ``n_k`` in each period (e.g. vehicle passes
    per year); ``per_repetition``: (n_periods, ...) damage of one repetition in that
    period. Returns the cumulative damage, shaped like ``per_repetition`` (numpy).
    """
    n = np.asarray(repetitions, float)
    d = np.asarray(per_repetition, float)
    return np.cumsum(d * n.reshape(n.shape + (1,) * (d.ndim - 1)), axis=0)


def miner_sum_vjp(repetitions, damage_bar):
    """Vector-Jacobian product of :func:`miner_sum` in ``per_repetition``: from the
    derivative with respect to the cumulative damage (n_periods, ...), the derivative with
    respect to the damage per repetition, ``n_k sum_{i >= k} damage_bar_i``."""
    n = np.asarray(repetitions, float)
    bar = np.asarray(damage_bar, float)
    later = np.flip(np.cumsum(np.flip(bar, axis=0), axis=0), axis=0)
    return later * n.reshape(n.shape + (1,) * (bar.ndim - 1))


def _check_law(law: str) -> str:
    key = str(law).lower()
    if key not in FATIGUE_LAWS:
        raise ValueError(f"law = {law!r}: unknown fatigue law; valid: 'mepdg', 'pca'")
    return key
