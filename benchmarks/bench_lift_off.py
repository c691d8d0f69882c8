"""Benchmark of the chain on a tensionless foundation: the error of its treatment of the
moving dynamic loads, the cold build of its contact states and the warm run.

1. Error: the full-contact responses plus the lift-off correction of
   :mod:`pavement.rigid.contact_correction` (coarse 0.3 m meshes), static state plus
   tangent, ``R(p) + sum_a T_a(p) (F_a - F_a,static)``, against the contact problem solved
   on the analysis mesh (0.1 m) at the dynamic loads (0.7 and 1.3 times static, and a
   tandem at 0.7 / 1.3), for the 2S1 drive axle and the 3S2 tandem at four positions and
   the practice defaults' night and day bins, stress_xx and stress_yy: at the critical
   node (the largest |stress| of the exact solution), where the stress is at least half
   the critical one, and anywhere (in percent of the critical stress); in brackets the
   same treatment with the states and tangents solved on the analysis mesh (the error of
   the first-order tangent alone).
2. Cold build: the base case's contact states (5 gradient bins x 3 axle groups, every
   third of the 269 axle positions) from an empty cache, after the full-contact
   influence functions; CPU and wall time (target 60 s), and the share of the slab lifted
   off per bin.
3. Warm: the base case's pass and service life on the tensionless foundation against
   full contact in one process (target at most 3x).

Run: python benchmarks/bench_lift_off.py [--skip-error]
"""

import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

LEVELS = {"night": -48.12, "day": 21.87}  # K/m, built-in curl included
GROUPS = {
    "2S1 drive": [dict(offset=0.0, load=88964.0, tires_per_side=2)],
    "3S2 tandem": [
        dict(offset=0.6604, load=75620.0, tires_per_side=2),
        dict(offset=-0.6604, load=75620.0, tires_per_side=2),
    ],
}
FACTORS = {"x0.7": (0.7, 0.7), "x1.3": (1.3, 1.3), "0.7/1.3": (0.7, 1.3)}


def treatment_error():
    from pavement.rigid import SlabModel
    from pavement.rigid.contact_correction import group_correction
    from pavement.rigid.contact_states import group_contact_influence

    full, tensionless = SlabModel(), SlabModel(foundation="tensionless")
    pos = np.array([0.4, 2.0, 4.6, 8.7])
    rows = np.arange(pos.size)
    worst = {"critical": 0.0, "high": 0.0, "anywhere": 0.0}
    for level, g in LEVELS.items():
        for name, axles in GROUPS.items():
            c = time.process_time()
            corr = group_correction(full, pos, axles, g, cache_dir=False)
            linear = group_contact_influence(full, pos, axles, g, cache_dir=False)
            cpu = time.process_time() - c
            on_fine = group_contact_influence(tensionless, pos, axles, g, cache_dir=False)
            for label, fac in FACTORS.items():
                if len(axles) == 1 and label == "0.7/1.3":
                    continue
                moved = [
                    dict(a, load=a["load"] * f, axle_load=a["load"])
                    for a, f in zip(axles, fac, strict=False)
                ]
                exact = group_contact_influence(tensionless, pos, moved, g, cache_dir=False)
                dF = np.array([a["load"] * (f - 1) for a, f in zip(axles, fac, strict=False)])
                for comp in ("stress_bottom_xx", "stress_bottom_yy"):
                    e = exact[comp].values
                    t = linear[f"tangent_{comp}"].values + corr[f"tangent_{comp}"].values
                    approx = linear[comp].values + corr[f"static_{comp}"].values
                    approx = approx + np.einsum("a,apn->pn", dF, t)
                    fine = on_fine[comp].values
                    fine = fine + np.einsum("a,apn->pn", dF, on_fine[f"tangent_{comp}"].values)
                    crit = np.abs(e).max(axis=1)[:, None]
                    node = np.abs(e).argmax(axis=1)
                    high = np.abs(e) >= 0.5 * crit
                    shown = []
                    for a in (approx, fine):
                        err = np.abs(a - e) / crit
                        shown.append(
                            100 * np.array([err[rows, node].max(), err[high].max(), err.max()])
                        )
                    for key, v in zip(worst, shown[0], strict=True):
                        worst[key] = max(worst[key], v)
                    print(
                        f"{level:5s} {name:10s} {label:7s} {comp[-2:]}: critical node "
                        f"{shown[0][0]:.3f} % (on the analysis mesh {shown[1][0]:.3f} %), where "
                        f"the stress is half the critical {shown[0][1]:.3f} % ({shown[1][1]:.3f} "
                        f"%), anywhere {shown[0][2]:.2f} % ({shown[1][2]:.2f} %); contact "
                        f"{exact.contact_fraction.values.round(2)}; correction {cpu:.1f} s CPU"
                    )
    print(
        f"largest error of the treatment: {worst['critical']:.3f} % at the critical nodes "
        f"(target 2 %), {worst['high']:.3f} % where the stress is at least half the "
        f"critical, {worst['anywhere']:.2f} % anywhere (slab corners, stress about 0)"
    )


def build_and_run():
    from coupling.run import Pipeline
    from coupling.scenario import Scenario

    quiet = lambda m: None  # noqa: E731
    full_scenario = Scenario().with_overrides({"pavement.foundation": "full_contact"})
    Pipeline.build(full_scenario, quiet, jit=False)  # influence functions (cold)
    t, c = time.perf_counter(), time.process_time()
    full = Pipeline.build(full_scenario, quiet, jit=False)  # the rest of a build, warm
    wall0, cpu0 = time.perf_counter() - t, time.process_time() - c
    t, c = time.perf_counter(), time.process_time()
    tensionless = Pipeline.build(Scenario(), quiet, jit=False)
    wall = time.perf_counter() - t - wall0
    cpu = time.process_time() - c - cpu0
    frac = tensionless.contact.contact_fraction
    print(
        f"cold contact states of the base case (5 bins x 3 axle groups, empty cache, the "
        f"influence functions built before, a warm build's {wall0:.1f} s taken off): "
        f"{wall:.1f} s wall, {cpu:.1f} s "
        f"CPU (target 60 s); lifted off per bin {np.round(100 * (1 - frac)).astype(int)} %"
    )
    times = {}
    for name, pipe in (("full contact", full), ("tensionless", tensionless)):
        forces = pipe.forces()
        pipe.evaluate(forces)  # warm
        t = time.perf_counter()
        pipe.evaluate(forces)
        times[name] = time.perf_counter() - t
    print(
        f"warm pass and service life: full contact {times['full contact']:.2f} s, tensionless "
        f"{times['tensionless']:.2f} s ({times['tensionless'] / times['full contact']:.1f}x; "
        f"target at most 3x of the warm run)"
    )


def main(argv=None):
    import argparse

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--skip-error", action="store_true", help="only the build and run figures")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    if not args.skip_error:
        treatment_error()
    with tempfile.TemporaryDirectory() as cache:
        os.environ["DYNAPAVE_CACHE"] = cache
        build_and_run()
    print(f"total {time.perf_counter() - t0:.1f} s; load average {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
