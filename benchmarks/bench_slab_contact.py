"""Benchmark of the tensionless foundation: cost of the contact states and the error of
the static-state-plus-tangent treatment of dynamic loads.

Base case (three 30 ft x 12 ft x 10 in slabs, LTE 0.5, 0.1 m elements) with
``foundation="tensionless"``, the practice gradient levels plus MEPDG's -10 degF
built-in curl (total gradients 21.9, -4.4, -21.9, -35.0, -48.1 K/m).

1. Curled states (weight + curl) per level: time, active-set iterations, contact area,
   peak top and bottom stress_xx against the full-contact foundation's.
2. Cost per group position of the group states, before and now in one run (40 positions
   at the chain's 0.1 m spacing from the approach joint, 2S1 drive axle, night and day
   curl): "before" is the direct path (``ContactRow.solve`` per position from the previous
   position's set: block tridiagonal Cholesky per set, Woodbury within LOW_RANK_MAX
   points; tangents with its factor), "now" ``contact_states.group_states`` (CG
   preconditioned with the predicted set's banded Cholesky, ``contact_pcg``); the two
   compared (same converged sets, largest stress and tangent differences), and the cold
   base-case build each implies (levels x tire groups x positions of the row, plus the
   curled state per level and group before, per level now).
3. Error of ``R(p) + sum_a T_a(p) (F_a - F_a,static)`` against the nonlinear contact
   solution at the dynamic loads (0.7 and 1.3 times static, and a tandem at 0.7 / 1.3),
   for the 2S1 drive axle (89.0 kN, duals) and the 3S2 tandem (2 x 75.6 kN at 1.32 m),
   at sample positions and gradients: the difference at the critical node (the node of
   the largest |stress_xx|, top or bottom fibre, of the nonlinear solution at each
   position) in percent of that stress, and the largest difference anywhere on the
   slab in percent of the same stress.
Run: python benchmarks/bench_slab_contact.py [--full-pass] (``--full-pass``: section 2 on all
269 positions of the row instead of 40, about 2.5 min more per level)

Measured (2 cores shared with other jobs): build 1.3-1.5 s; curled states 0.2-1.4 s per
level (1-6 active-set iterations from full contact; contact 0.93, 1.00, 0.80, 0.63, 0.52
of the slab; peak top stress 1.5, 25.4, 127.0, 201.1, 272.2 psi against 1.5, 25.4,
126.9, 203.1, 279.3 psi in full contact). Group states, CPU per position before / now:
- ``--full-pass`` (all 269 positions), load average 3.7: night curl (-48.1 K/m) 0.317 /
  0.119 s (3.0 / 1.7 active-set iterations), 2.7x, same converged sets at 269 of 269
  positions, stresses and tangents within 1.2e-11 of the largest; cold base-case build
  (5 x 3 x 269 positions) 1296 s CPU before, 484 s now at that cost per position;
  day curl (21.9 K/m), load 3.0: 0.257 / 0.104 s (2.5 / 1.3 iterations), 2.5x, same sets
  at 269 of 269, within 5.3e-12; cold build 1048 s CPU before, 422 s now;
- default (40 positions from the approach joint, where the load is on the first slab
  and the refactorisations are longest), load average 4.8-5.0: night 0.347 / 0.175 s,
  2.0x, day 0.330 / 0.198 s, 1.7x; the code before the partial refactorisation, load
  2.7-3.1: night 0.418 / 0.165 s (2.5x), day 0.296 / 0.156 s (1.9x); same sets at 40 of
  40 positions in every run.
The 60 s target of a cold slab build is far from met (about 420-800 s of CPU now).
Treatment error unchanged: at most 0.114 % at the critical nodes (day curl 0.004 %),
0.58 % anywhere on the slab relative to the critical stress.

Where the time goes now (night curl, per position, load average 3-5, before the partial
refactorisation): one banded Cholesky of the predicted set 60-100 ms (42 %), 5-9
preconditioner solves (``dpbtrs``, 6-13 ms each; 31 %), 10-14 products with K(A) 1.5 ms
each, the residual 5 ms; the refactorisation from the first changed dof then covers 79 %
of the row on average over a night pass.

What was measured and not kept (same load, scripts not in the repository):
- the changes between sets (``row.solve`` at all 269 positions, night curl): the curled
  set and a position's differ in 4,000-12,600 points, neighbouring positions' in
  250-1,160 points over 51-122 element columns spanning blocks 8-206 of 279 (all three
  slabs): a windowed / two-sided refactorisation would refactor nearly the whole row,
  and Woodbury at 300-700 points costs 300-700 solves (the block Cholesky solves 48
  right-hand sides in 0.11 s, the banded one 0.39 s); warm starts from the previous
  position's set were already used;
- factorisations of one set: block tridiagonal Cholesky 0.17-0.27 s (40 % of it sparse
  block slicing), LAPACK banded ``dpbtrf`` 0.05-0.12 s, ``splu`` (MMD on A^T + A,
  symmetric mode) 0.32 s with 8.4 M factor entries and 12 ms solves (banded 5.5 ms,
  block 16.8 ms); COLAMD did not finish in a minute;
- CG preconditioned with the curled state's factor only: 10-14 iterations per solve to
  1e-12, 0.19-0.23 s per position (1.7-2x); refactoring every 3 or 6 positions: no
  gain; the predicted set factorised at every position (kept): 1-4 iterations;
- the prediction: previous set 250-1,160 points wrong, linear extrapolation median 25,
  quadratic 4, cubic 1 (0 at 41 of 88 positions; a few hundred where a tire crosses a
  joint), kept cubic; refactoring only when the predicted set differs from the factorised
  one in more than 1,500 / 3,000 / 6,000 points: 0.199 / 0.223 / 0.220 s against
  0.164 s for every position;
- a single-precision factor (scaled ``spbtrf``): factorisation 0.033 s against 0.050 s
  and solves 4.7 against 5.9 ms, but 1-3 more iterations per solve: no net gain;
- tangents started from extrapolated tangents (the residual of the shifted load is as
  large as the load: no gain), deflated CG with the last tangents and states as the
  deflation space (unstable after 10 iterations, no gain before);
- two threads for the positions: 20 banded solves and sparse products per thread took
  0.288 s wall against 0.357 s one after the other (load 1.5), three banded
  factorisations per thread 0.337 s against 0.321 s (no overlap): not pursued; two
  processes (a factor each) not tried.
"""

import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

from pavement.rigid import SlabModel  # noqa: E402
from pavement.rigid.contact_states import curled_state, group_contact_influence  # noqa: E402

# the direct solver's states, the oracle the tests compare with (tests/support, appended
# last so that tests/coupling does not hide the package)
sys.path.append(str(Path(__file__).resolve().parents[1] / "tests"))
from support.contact_reference import direct_group_states  # noqa: E402

LEVELS = np.array([43.74, 17.50, 0.0, -13.12, -26.25]) - 21.87  # K/m, + built-in curl
GROUPS = {
    "2S1 drive": [dict(offset=0.0, load=88964.0, tires_per_side=2)],
    "3S2 tandem": [
        dict(offset=-0.6604, load=75620.0, tires_per_side=2),
        dict(offset=0.6604, load=75620.0, tires_per_side=2),
    ],
}
FACTORS = {"x0.7": (0.7, 0.7), "x1.3": (1.3, 1.3), "0.7/1.3": (0.7, 1.3)}


def scaled(axles, factors):
    out = []
    for a, f in zip(axles, factors, strict=False):
        b = dict(a, load=a["load"] * f, axle_load=a["load"])  # same tire patches
        out.append(b)
    return out


def compare_group_states(slab, positions, axles, g, npos):
    """CPU of the group states before (direct) and now (CG) in one run, their results
    compared, and the cold base-case build each implies: before, the curled state per
    level and group; now, per level (kept for the level's groups); then per position."""
    from pavement.rigid.blas_threads import one_blas_thread
    from pavement.rigid.contact_states import (
        _curled_solution,
        _reference,
        _state_load,
        axle_spec,
        contact_row,
        group_states,
    )

    c = time.process_time()
    setup0, sets0, s0, t0, its0 = direct_group_states(slab, positions, axles, g)
    before = (time.process_time() - c - setup0) / len(positions)
    row = contact_row(slab)
    row.__dict__.pop("_curled", None)
    row.__dict__.pop("_reference", None)
    c = time.process_time()
    with one_blas_thread():
        _reference(row, g, _curled_solution(row, _state_load(slab, row, g), g))
    setup1 = time.process_time() - c
    specs = [axle_spec(slab, a) for a in axles]
    rects = [slab.tire_rectangles(positions + off, **t) for off, _, t in specs]
    sets1 = []
    c = time.process_time()
    ds = group_states(slab, positions, specs, rects, g, record=sets1)
    now = (time.process_time() - c) / len(positions)
    same = sum(np.array_equal(a, b) for a, b in zip(sets0, sets1, strict=True))
    s1, t1 = ds.stress_bottom_xx.values, ds.tangent_stress_bottom_xx.values.transpose(1, 0, 2)
    ds_ = np.abs(s1 - s0).max() / np.abs(s0).max()
    dt_ = np.abs(t1 - t0).max() / np.abs(t0).max()
    nl, ng = len(LEVELS), 3
    cold0 = nl * ng * (setup0 + npos * before)
    cold1 = nl * setup1 + nl * ng * npos * now
    print(
        f"group states g = {g:7.2f} K/m, {len(positions)} positions at 0.1 m: CPU per "
        f"position before {before:.3f} s ({its0.mean():.1f} active-set iterations), now "
        f"{now:.3f} s ({ds.iterations.values.mean():.1f}): {before / now:.1f}x; curled "
        f"state {setup0:.2f} s, now with the preconditioner {setup1:.2f} s; same converged "
        f"sets at {same} of {len(positions)} positions, stress_xx within {ds_:.1e} and its "
        f"tangents within {dt_:.1e} of the largest; cold base-case build ({nl} levels x "
        f"{ng} groups x {npos} positions) {cold0:.0f} s CPU before, {cold1:.0f} s now "
        f"({cold0 / cold1:.1f}x; target 60 s); load average {os.getloadavg()[0]:.2f}"
    )


def main(argv=None):
    import argparse

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--full-pass", action="store_true", help="group states at all positions")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    slab = SlabModel(foundation="tensionless")
    _ = slab.plate  # builds the FE model
    print(f"build (assembly, factorisation, joints) {time.perf_counter() - t0:.2f} s")
    unit = SlabModel().thermal_stress(1.0, cache_dir=False).stress_bottom_xx.values
    for g in LEVELS:
        t = time.perf_counter()
        cs = curled_state(slab, g, cache_dir=False)
        full = g * unit  # full contact: linear in the gradient
        print(
            f"curled state g = {g:7.2f} K/m: {time.perf_counter() - t:5.2f} s, "
            f"{cs.attrs['iterations']} iterations, contact {cs.attrs['contact_fraction']:.3f}, "
            f"top stress max {float((-cs.stress_bottom_xx).max()) / 6894.76:6.1f} psi, "
            f"bottom {float(cs.stress_bottom_xx.max()) / 6894.76:6.1f} psi (full contact: top "
            f"{(-full).max() / 6894.76:6.1f}, bottom {full.max() / 6894.76:6.1f} psi)"
        )
    L = slab.joint_spacing
    npos = len(np.arange(-L + 0.3, 2 * L - 0.3 + 0.05, 0.1))
    sample = np.arange(-0.5, 3.5, 0.1)  # 40 positions at 0.1 m from the approach joint
    if args.full_pass:
        sample = np.arange(-L + 0.3, 2 * L - 0.3 + 0.05, 0.1)
    for g in (LEVELS[-1], LEVELS[0]):
        compare_group_states(slab, sample, GROUPS["2S1 drive"], g, npos)
    worst = worst_all = 0.0
    pos = np.array([0.4, 2.0, 4.6, 8.7])
    for g in (LEVELS[0], LEVELS[-1]):
        for name, axles in GROUPS.items():
            base = group_contact_influence(slab, pos, axles, g, cache_dir=False)
            for label, fac in FACTORS.items():
                if len(axles) == 1 and label == "0.7/1.3":
                    continue
                nl = group_contact_influence(slab, pos, scaled(axles, fac), g, cache_dir=False)
                dF = np.array([a["load"] * (f - 1) for a, f in zip(axles, fac, strict=False)])
                approx = base.stress_bottom_xx.values + np.einsum(
                    "a,apn->pn", dF, base.tangent_stress_bottom_xx.values
                )
                exact = nl.stress_bottom_xx.values
                # critical node: the largest |stress_xx| (top or bottom fibre) at each
                # position; also the largest error over all nodes, in % of that stress
                crit = np.abs(exact).max(axis=1)
                node = np.abs(exact).argmax(axis=1)
                rows = np.arange(len(pos))
                e = 100 * np.max(np.abs(approx[rows, node] - exact[rows, node]) / crit)
                e_all = 100 * np.max(np.abs(approx - exact).max(axis=1) / crit)
                worst = max(worst, e)
                worst_all = max(worst_all, e_all)
                print(
                    f"g = {g:7.2f} K/m {name:10s} {label:8s}: error at the critical node "
                    f"{e:.3f} %, largest over the slab {e_all:.3f} % of the critical stress "
                    f"(contact {nl.contact_fraction.values.round(3)})"
                )
    print(
        f"largest error of the treatment: {worst:.3f} % at the critical nodes (target 2 %), "
        f"{worst_all:.3f} % anywhere on the slab (of the critical stress)"
    )
    print(f"total {time.perf_counter() - t0:.1f} s; load average {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
