"""Benchmark: the paper's trucks at 55 mph over 20 slabs of 30 ft with 0.5 in faults.

Prints model build time, simulation wall time (and CPU time, which is less
sensitive to other processes on the machine), real-time factor (simulated s per
wall s), peak memory, and the accuracy of the peak tire forces against a
tight-tolerance reference (rtol 1e-9). Run: ``python benchmarks/bench_vehicles.py``
(options: ``--kinds single_leaf walking_beam``, ``--no-jit``, ``--repeat 5``;
``--base-case``: the base case's own truck runs instead, the 2S1 at 35 mph over
its 20 slabs with 0.1 m output stations at each fault level).

Where a compiled run's time goes (four-leaf 3S2, rtol 1e-4, casadi 3.8.2, CPU):
IDAS takes 18 500 steps and 29 100 residual evaluations (about 1.4 us each, 40 % of
the run; the road input, 20 B-spline evaluations per call for the footprint averages,
is most of it), 2 900 Jacobian evaluations (about 8 us each, 20 %: CasADi's forward
mode with 16 directions through the SX model, seeds on all 46 parameters included),
the rest in IDAS and its QR factorisations and solves; outside the integrator the
tire forces at the 3 700 stations (3-4 ms, 3 %) and under 0.1 ms of Python per run.
The 2S1 (36 ms): 8 100 steps, 13 400 residuals (1.0 us each, 38 %), 1 700
Jacobians (2.8 us, 13 %), about half in IDAS itself and its QR factorisations and
solves; the walking beam takes 9 400 steps, the air 3S2 7 900.

Tried, with the base-case summary required to stay the same to the bit (IDAS's
path is chaotic at the rounding level: any change of the arithmetic moved the
states by 0.2-2 % of their range at rtol 1e-4):

- kept: ``-O3`` instead of ``-O2`` (:data:`vehicles.compiled.FLAGS`): 4-5 % less CPU
  per run (four-leaf 104-106 ms against 110-111 ms in one process), same results
  to the bit. No ``-ffast-math`` or ``-march=native`` (they reorder and fuse).
- dropped: the full-Jacobian strategy for the model's SX function (``jac_penalty``
  0: 149 entries directly instead of 16 seeded sweeps): 9-11 % less CPU, but the
  Jacobian differs in the last bit at a few points and the path moves (max state
  difference 7e-3 for the 2S1, 2e-2 for the four-leaf; the base-case summary
  moved by 3e-6 to 3e-5 relative, e.g. the peak normalised load 1.1161599 ->
  1.1161885); IDAS's linear solver
  ``csparse`` (+7 %), ``lapacklu`` (+9 %), ``lapackqr`` (+55 %) against the
  default ``qr``, each moving the path by 2-3e-3; fewer output stations or a grid
  of two points (the stations are IDAS stop times: the path moves, and the forces
  there are the output); ``ad_weight`` 0 (same code, same time).
- the compiled-model cache's own cost is in ``bench_base_case.py``.
"""

from __future__ import annotations

import argparse
import os
import resource
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import vehicles  # noqa: E402

SLAB, FAULT, MPH = 30 * 0.3048, 0.5 * 0.0254, 0.44704


def faulted_profile(n_slabs=20, lead_in=20.0, h=0.02):
    """Level slabs; each next slab starts one fault height lower (staircase)."""
    x = np.arange(-lead_in, n_slabs * SLAB + 1.0, h)
    z = -FAULT * np.floor(np.clip(x, 0, None) / SLAB)
    return x, z


def peak_rss_mb():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--kinds", nargs="*", default=list(vehicles.KINDS))
    ap.add_argument("--speed", default="55 mph")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--no-jit", action="store_true")
    ap.add_argument("--rtol", type=float, default=None, help="default: the Simulator default")
    ap.add_argument("--base-case", action="store_true", help="the base case's truck runs")
    args = ap.parse_args(argv)
    if args.base_case:
        base_case(args.repeat, not args.no_jit)
        return
    prof = faulted_profile()
    print(f"profile: 20 slabs x 30 ft, 0.5 in faults, {len(prof[0])} points; speed {args.speed}")
    print(f"load average at start: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    for kind in args.kinds:
        t = time.perf_counter()
        v = vehicles.make_vehicle(kind)
        t_vehicle = time.perf_counter() - t
        kw = {} if args.rtol is None else {"rtol": args.rtol, "atol": args.rtol * 1e-3}
        t = time.perf_counter()
        sim = vehicles.Simulator(v, prof, speed=args.speed, jit=not args.no_jit, **kw)
        t_build = time.perf_counter() - t
        sim.run()  # warm-up
        walls, cpus = [], []
        for _ in range(args.repeat):
            t, c = time.perf_counter(), time.process_time()
            res = sim.run()
            walls.append(time.perf_counter() - t)
            cpus.append(time.process_time() - c)
        wall, cpu = min(walls), min(cpus)
        simulated = res.time[-1]
        ref = vehicles.Simulator(v, prof, speed=args.speed, rtol=1e-9, atol=1e-12).run()
        peak_err = np.max(np.abs(res.tire_force.max(axis=1) / ref.tire_force.max(axis=1) - 1))
        hist_err = np.max(np.abs(res.tire_force - ref.tire_force) / ref.static_load[:, None])
        print(
            f"{v.name:22s} rtol {sim.rtol:.0e} jit {not args.no_jit}: model build "
            f"{t_vehicle:.3f} s, simulator build {t_build:.2f} s, run {wall * 1e3:.1f} ms "
            f"(median {np.median(walls) * 1e3:.1f}; CPU {cpu * 1e3:.1f}) for {simulated:.2f} s "
            f"simulated -> {simulated / wall:.0f}x real time (CPU: {simulated / cpu:.0f}x); "
            "peak-force error vs rtol 1e-9: "
            f"{peak_err * 100:.3f} %, max history error {hist_err * 100:.3f} % of static; "
            f"peak RSS {peak_rss_mb():.0f} MB"
        )
        print(
            f"{'':22s} peak/static {np.round(res.tire_force.max(axis=1) / res.static_load, 3)}"
            f", DLC {np.round(res.dlc, 3)}"
        )


def base_case(repeat: int, jit: bool) -> None:
    """Real-time factors of the base case's own truck runs (scenario defaults)."""
    from coupling import setup
    from coupling.scenario import Scenario

    case = setup.Case.from_scenario(Scenario())
    profile, vehicle = case.profile(), case.vehicle()
    t, c = time.perf_counter(), time.process_time()
    sim = case.simulator(vehicle, profile, jit=jit)
    print(
        f"base case: {vehicle.name} ({case.vehicle_label}), rtol {sim.rtol:.0e}, "
        f"{len(sim.distance)} stations {sim.distance[1] - sim.distance[0]:.2f} m apart, "
        f"jit {sim.jit}; simulator {time.perf_counter() - t:.2f} s "
        f"({time.process_time() - c:.2f} s CPU in this process)"
    )
    print(f"load average at start: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    for fault in case.fault_levels:
        over = case.road_overrides(sim, fault)
        sim.run(**over)
        walls, cpus = [], []
        for _ in range(repeat):
            t, c = time.perf_counter(), time.process_time()
            res = sim.run(**over)
            walls.append(time.perf_counter() - t)
            cpus.append(time.process_time() - c)
        simulated = res.time[-1]
        print(
            f"  fault {fault / 0.0254:.2f} in: run {min(walls) * 1e3:.1f} ms (CPU "
            f"{min(cpus) * 1e3:.1f}) for {simulated:.2f} s -> {simulated / min(walls):.0f}x "
            f"real time (CPU: {simulated / min(cpus):.0f}x)"
        )


if __name__ == "__main__":
    main()
