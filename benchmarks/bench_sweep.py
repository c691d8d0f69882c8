"""Sweep speed-up: a 24-point study, serial in one process vs a local Dask cluster of 2
worker processes (target: speed-up >= 0.9 of the machine's ceiling measured in the run).

    python benchmarks/bench_sweep.py                 # the real pipeline, base case size
    python benchmarks/bench_sweep.py --warm          # both runs on filled disk caches
    python benchmarks/bench_sweep.py --point-cpu     # CPU of a warm point, here and on workers
    python benchmarks/bench_sweep.py --runner cpu    # a 1 s CPU-bound stand-in per point

The real-pipeline points vary fault height x speed x tire pressure (4 x 3 x 2) around
a scenario of ``--size``:

- ``full`` (default): the paper's base case size (20 slabs, 15 years, faults growing
  and fed back through 4 fault levels; about 1 s of CPU a warm point);
- ``reduced``: the report notebooks' reduced size (7 slabs, 3 years);
- ``small``: 15 ft slabs, 5 slabs, 2 years, 0.25 m stations (a few tenths of a second).

Each run has its own empty cache folder (DYNAPAVE_CACHE: slab results and compiled truck
models), so neither run reuses the other's work (``--warm``: one folder filled by an
untimed serial run first; this process's in-memory models are dropped before each run).
The parallel time includes starting the cluster. Prints both times, the speed-up and
what the machine allows at best right now (two CPU-bound processes against one).

Result now (full size, six runs on a quiet machine, load average 0.4-1.5; same results
to the bit in every run): 0.94, 0.84, 0.80, 0.91, 0.87, 0.99 of the ceiling (median
0.89; parallel 13.6-15.4 s, serial 23.1-25.6 s, ceilings 1.83-1.97). What changed: the
two tire pressures' trucks share one compiled model (the road's pad around the profile
no longer follows the footprint, ``vehicles.simulation.ROAD_PAD``), so a cold sweep
compiles one truck instead of two, in both runs: the workers' truck task (one compiles,
the other waits and loads) takes 3.6 s instead of 6.9 s, and the serial run 3 s less.
Timeline of a parallel run now (Dask task stream): cluster ready at 2.2 s, trucks at 5.8
s, the first set's slab results at 6.2 s (the client's FE build is the critical path
again), all 24 points done at 15.7 s, both workers busy to the end. A worker's first
evaluation takes 1.46 s of CPU against 0.54 s for its second (profiled in a worker: the
first touches of the mapped slab results in the pass's interpolation, 0.39 s against
0.01 s, and of the fatigue law's arrays, 0.35 s against 0.07 s); the serial run pays
that once. First touches are dear on this VM: memory left free for some seconds goes
back to the host, and touching 400 MB of new numpy memory took 3.8-4.2 s (10-40 us per
4 KB page) against 0.05 s right after another process had freed it; mapping 190 MB of a
slab file not read for a while, 0.32 s. Keeping freed memory in the process (glibc's
mmap off, no trimming) changed a warm point's CPU by nothing measurable (0.535 s
against 0.556 s, 12 points 1 s apart): within a process the pages are reused.
Checked: forked workers have one BLAS thread (threadpoolctl) and
``DYNAPAVE_THREADS=1``, as spawned ones. The code before, four runs earlier in the
same session (two compiles): 0.98, 0.86, 0.87, 0.86 (parallel 16.4-20.1 s, serial
28.8-34.4 s). Found on the way: Python 3.11-3.12 start the workers' server without the
client's ``sys.path``, so a script run from another folder had its workers fork from
an installed copy of the package (here a stale one); the server now gets the client's
path (:func:`coupling.study.worker_start.prepare_forkserver`). This script's own runs
from the repository were not affected (the server's path starts with its working
directory).

The round before (six runs one after the other on a quiet machine, load average
0.5-1.5): 0.82, 0.89, 1.00, 0.94, 0.92, 0.85 of the ceiling (median 0.905; parallel
15.3-17.0 s, serial 26.3-30.4 s). The round before that: 0.69-0.79 (parallel 20.2-23.0
s). What that round changed:

- Kept: the workers forked from one server process that imported the pipeline once
  (``forkserver``, :mod:`coupling.study.worker_start`) instead of each spawned worker
  importing numpy, scipy, xarray, casadi, Dask and the slab and truck packages (about
  1.4 s of CPU each, more on its first point). Per-process CPU of a parallel run (load
  1-3, other work on the machine): the workers 8.2-9.4 s each against 10.5-12.0 s, the
  server 1.1-1.6 s, the whole run 32.5-34.1 s against 36.8-38.5 s in runs alternating
  with spawned workers. Two runs each alternating at load 0.5-1.9: 0.82 and 0.96 of the
  ceiling forked, 0.84 and 0.79 spawned (``DYNAPAVE_WORKER_START=spawn``).
- Kept: the slab model's dense products and solves on one BLAS thread
  (``pavement.rigid.blas_threads.one_blas_thread``). With two, the client's FE build beside the
  workers spent 1.2-2 s of CPU in OpenBLAS threads waiting for each other (one thread
  1.17 s of CPU in a run, now 0.1 s), and its numbers depended on the thread count (5e-13
  relative), which is why the slab results could not be built on the workers. The build
  alone: 4.2 s wall and CPU against 4.6 s wall, 5.4 s CPU with two threads.
- Kept: CasADi's per-call CPU timer suspended in truck runs
  (``vehicles._casadi.call_timing``, now opt-in): the points' truck forces and the
  trucks' first runs cost less CPU, in both runs.
- Fixed: the intermittent "stored function ... is corrupt; rebuilding it" of parallel
  runs (a worker loading a stored function wrote its library into the builder's
  private folder, which the builder emptied; now each stored function keeps its
  library in its own folder of the cache, :mod:`vehicles._casadi.compiled_store`), which
  cost a recompile when it happened.
- Where the parallel run's time goes now (Dask task stream, quiet machine): workers
  ready at 2.0 s; each builds the trucks (one compiles, the other waits and loads) until
  6.9-7.0 s while the client computes the first set's slab results (ready at 6.6 s);
  then forces and evaluations alternate on both workers (0.12 s and 0.45-0.6 s), the
  first evaluation of each worker 1.5-1.7 s (beside the client's second set, ready at
  8.8 s); all 24 points done at 16.0 s, the study file written at 16.3 s. The cores are
  busy throughout; the parallel run spends 33-39 s of CPU against the serial 27-28 s,
  most of the difference work slowed by work beside it on the other core (the client's
  FE build 6.2-6.4 s of CPU against 4.2 s alone, the compiles 6.0-7.1 s against 4.6 s),
  the workers' server 1.2-1.6 s and Dask's event loop 1.1 s.

What a parallel point lost against a serial one, and what was done (2 vCPUs shared
with other agents' CPU work; wall times move with their load, so CPU seconds per point,
timed inside the worker, are the measure):

- Kept: ``MALLOC_TRIM_THRESHOLD_`` unset in the workers. Dask's nanny sets it (65536),
  which also switches off glibc's growing mmap threshold, so each large numpy array of
  the pass and the life is mapped, faulted in and unmapped again. In a plain process it
  costs the same: 1.28-1.46 s of CPU a warm base-case point against 1.02-1.14 s, system
  time 5.4 s against 1.6 s over 12 points. One worker, quiet machine (load 0.8-1.0):
  0.94 s a point against 1.23 s with it, 0.98 s in a plain process.
- Kept: the workers' statistical profiler off (it samples the stack every 10 ms):
  about 0.02-0.3 s a point, within the noise at one worker.
- ``--point-cpu`` at load average 3.3-3.9 (two workers busy at once): a warm point
  took 1.10 s of CPU in a worker with the study's settings, 1.91 s with Dask's
  defaults, 1.20 s in this process: 0.8 s of overhead a point removed; again at load
  2.5-3.2: 1.20 s, 1.86 s and 1.25 s.
- Kept (was so already): one BLAS / OpenMP thread per worker (Dask's nanny sets
  OMP / OPENBLAS / MKL_NUM_THREADS = 1 before the worker imports numpy; now stated in
  ``LOCAL_CLUSTER_CONFIG``). Messages were small already: the scenario's TOML text
  out, the point's kept outputs back.
- Checked: each worker builds each truck simulator once and keeps it for every speed
  and fault height (``profile and truck model`` 0.00-0.07 s after its first point);
  slab results are read once per worker and kept in memory (0.01-0.3 s after that).
- Kept: the trucks are compiled (or loaded) on the workers, one task per worker at the
  start (every model set, each worker starting at another one: each truck compiles
  once, the other worker waits for it and loads it), while the client computes the slab
  influence functions; a model set's points go as soon as its slab results are on disk,
  while the client computes the next set's. Before, the client compiled both trucks and
  built the slab model twice before any worker started, and each worker then spent
  1-3 s loading each truck during its points.
- Kept: one slab model kept per process (``coupling.rigid.slab_inputs.KEPT_SLAB_MODELS``): the two
  tire pressures of one pavement build its FE model once, in serial runs too (the
  influence functions are a new model's to the bit; the second set took 1.6 s instead
  of a second FE build).
- Dropped: building the slab influence functions on the workers, one model set each
  (their FE builds side by side). The workers' single BLAS thread changes them by up
  to 1.8e-13 relative against a 2-thread process (and the study's outputs by 2e-14),
  so the sweep was no longer a serial run's to the bit; the client, with the BLAS
  threads a serial run has, builds them.
- Kept: a point in two stages (``coupling.study.point_stages``): its truck forces at
  its fault levels (``coupling.shared.truck_side.TruckSide``: IDAS runs, no slab model), then
  their evaluation on the slab (pass, life, cracking). The workers simulate every
  point's forces right after building the trucks, while the client still computes the
  slab influence functions, and a point's evaluation follows on the worker holding its
  forces once its set's slab results are on disk. Before, the workers had nothing to
  do after the trucks until the first set's slab results were ready. A warm base-case
  point in one process: forces 0.13-0.15 s of CPU (four fault levels, compiled truck),
  pipeline build 0.09 s, evaluation 0.44 s (0.68 s in all, 0.76 s in a worker with
  the other worker busy); so the forces are about a fifth of a point, 3.4 s of CPU of
  the 24 points, and that much less is left for after the FE build.
- Kept: the client's slab work in a thread started before the local cluster
  (``coupling.study.slab_thread``), so the cluster's start (1.1-1.7 s wall here:
  spawning the workers; their imports then run beside the FE build) overlaps the first
  FE build instead of coming before it; the thread's numbers are the serial run's to
  the bit (the same process, the same BLAS threads). The local cluster's Client is not
  the default one, so the thread's and the main thread's netCDF locks stay local (a
  default Client would also change Dask's global scheduler setting while the thread
  holds its own).
- Dropped: the workers building the trucks and simulating the forces in a thread of
  lower CPU priority (nice +5; Linux keeps a nice value per thread) while the client
  computes the slab results, so that the client's FE build, the critical path, keeps
  its cores. Its two BLAS threads (the serial run's, for its numbers) suffer far more
  than the work beside them when a core is taken away: beside two CPU-bound processes
  (load average 5-6 with other agents' work) the first set's slab results took 38.9 s
  wall and 7.5 s of CPU with two BLAS threads against 25.8 s and 4.8 s with one (joint
  calibration 7.2 s against 1.9 s: the dense solves' threads wait for each other); with
  the two processes at nice 10 28.0 s and 18.1 s against 47.0 s and 24.2 s at nice 0.
  But with other agents' processes on the machine the nicer workers got less than
  their share: parallel runs at load average 3.3-4.9 took 65.7, 36.1 and 38.5 s against
  34.1, 25.1 and 46.3 s without (the same CPU, 38.8-44.5 s against 37.6-46.9 s).
- Not removed: the slab FE build (assembly, factorisation, joint calibration: 6-19 s
  wall of a cold sweep here, about 8 s of CPU) comes before any evaluation in both
  runs. What a worker spends that the serial run does not: its imports (1.0-1.5 s of
  CPU), its first evaluation's extra (1.3-1.5 s against 0.55 s: the slab modules'
  imports 0.33 s, the slab results read 0.31 s, first touches of the arrays), loading
  the other set's truck (0.25 s) and about 0.08 s a point (two processes busy at once
  against one).

Figures (full size, 24 points, 2 workers): before, 0.88 against a ceiling of 1.86,
0.47 of it (load average 1.4-5.5). After: 1.45 against 1.79, 0.81 of it (load 6.3-4.9);
0.78 against 1.04, 0.75 (load 3.0-3.2); 0.83 against 1.01, 0.82 (load 1.8-3.7); 0.64
against 0.99 (load 2.4-3.2, the client also writing the slab results without the
scheduler's file lock); the last run, at load 2.4-1.6-2.2: serial 45.4 s, parallel
30.0 s, 1.51 against 1.62, 0.94 of the ceiling; same results to the bit in every run.
With a ceiling near 1 (the other agents took a core) the workers' own start (imports,
loading both trucks, the cluster) is extra CPU the serial run does not spend. A run's
timeline at load 3: first set's slab results at 18.9 s, the second's at 20.5 s, the 24
points done by 35.2 s (0.9-1.4 s of CPU each). With ``--warm`` at load 2.5-3.1:
serial 32.8 s, parallel 47.3 s (0.39 of the ceiling): each worker's first point read
the slab results in 5 s and points took 1.3-1.9 s of CPU while the load rose; not
understood in the time available.

Figures with the two stages and the slab thread (full size; same results to the bit
in every run; other agents kept the load average at 2-5, so each run of this code was
followed by one of the code before it): 1.52 against a ceiling of 1.97 (0.77; serial
31.1 s, parallel 20.5 s), 0.82 against 1.00 (0.82), 1.10 against 1.91 (0.58), 1.65
against 1.94 (0.85; serial 35.5 s, parallel 21.5 s; load 2.1-2.2); the code before,
each right after: 0.90 against 1.01 (0.89), 0.77 against 0.99 (0.78), 1.37 against
1.85 (0.74), 1.53 against 1.70 (0.90; serial 31.1 s, parallel 20.3 s). Earlier runs at
load 1.7-4.8: this code 1.14/1.80, 0.62/0.87, 0.66/0.92, 0.70/1.04, 0.67/1.00,
0.73/1.03; before 1.15/1.97 (0.59), 0.89/0.47, 1.03/0.80, 0.75/1.32, 1.30/0.93,
1.00/0.91. At full size the difference is within the noise. At ``--size reduced``
(the slab build is most of the run), pairs back to back at load 2.4-3.4: this code
1.30 against 1.97, 0.79 against 1.01, 0.69 against 1.00; before 0.70 against 1.88,
0.67 against 1.03, 0.69 against 1.02. Two more full-size pairs at load 0.8-2.3: this
code 1.26 against 1.53 (0.82; parallel 23.2 s), 1.52 against 1.90 (0.80; 22.8 s);
before 1.29 against 1.84 (0.70; 24.4 s), 1.33 against 1.62 (0.82; 22.7 s).

Timelines of the parallel run from the Dask task stream (full size, load 2.1-2.4, one
right after the other), seconds from the start: before, the cluster was ready at 3.1,
the workers' truck tasks ran 4.3-9.9 and 5.4-10.0, the first set's slab results were
ready at 11.5 (the workers idle 1.6 s each), the second's at 15.3, all done at 25.5;
this code: cluster ready at 2.9 (the FE build already running), truck tasks 4.5-9.9
and 4.5-9.7, five points' forces before the first set's slab results at 10.4, the
second's at 13.0, all done at 22.8 (the other forces between evaluations). A worker's
first evaluation took 2.0-3.5 s in both (beside the client's second set, with the
slab modules' imports and the slab results' first read).

CPU of a whole full-size sweep (this process and its children: workers, compilers):
serial 28.9-30.0 s, parallel 37.6-46.9 s with this code, 38.5 s before (load 2.6).
The parallel run spends 9-17 s more (the workers' imports and first evaluations,
loading both trucks in each worker, Dask, and work slowed by other work beside it),
so on two cores it cannot take less than about 19-20 s: a speed-up of about 1.5 against
a serial 29-31 s, 0.75-0.8 of a ceiling of 1.97. The target needs that extra CPU cut
to about 4 s; the two stages only move work into the FE build's time, where the
workers are idle on a quiet machine (after their imports and truck compiles, 5-6 s
of an FE build of about 8 s) but not when other work shares the cores.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository, if not installed

from coupling.study import Study, default_runner, run_study  # noqa: E402
from coupling.study.execution import LOCAL_CLUSTER_CONFIG, compute_point  # noqa: E402

FULL: dict = {}
REDUCED = {
    "analysis.n_slabs_simulated": 7,
    "analysis.transient_slabs": 2,
    "traffic.years": 3,
    "analysis.fault_feedback": False,
}
SMALL = {
    "pavement.joint_spacing": "15 ft",
    "analysis.output_spacing": "0.25 m",
    "analysis.n_slabs_simulated": 5,
    "analysis.transient_slabs": 1,
    "traffic.years": 2,
    "analysis.fault_feedback": False,
}

VARY = {
    "pavement.fault_height": ["0.1 in", "0.25 in", "0.5 in", "0.75 in"],
    "vehicle.speed": ["35 mph", "45 mph", "55 mph"],
    "vehicle.parameters.drive.tire.pressure": {
        "values": ["80 psi", "100 psi"],
        "with": ["vehicle.parameters.trailer.tire.pressure"],
    },
}


def cpu_runner(scenario_toml: str):
    """About 1 s of pure-Python work per point, then the closed-form outputs of the
    scenario (no slab model): measures the sweep machinery, not the pipeline."""
    import numpy as np
    import xarray as xr

    from coupling.scenario import Scenario

    s = Scenario.from_toml(scenario_toml)
    t_end = time.process_time() + 1.0
    acc = 0.0
    while time.process_time() < t_end:
        acc += sum(i * 1e-9 for i in range(10_000))
    peak = 1.0 + s.pavement.fault_height / s.pavement.thickness * s.vehicle.speed / 15.6
    years = np.arange(1, s.traffic.years + 1)
    return xr.Dataset(
        {
            "peak_normalised_aggregate_load": ((), peak),
            "slab_cracking": (("case", "year"), np.outer([peak, 1.0], years)),
        },
        coords={"case": ["dynamic", "static"], "year": years},
    )


def _spin(seconds: float) -> float:
    t0, c0 = time.perf_counter(), time.process_time()
    while time.process_time() - c0 < seconds:
        sum(range(10_000))
    return time.perf_counter() - t0


def machine_ceiling(n: int, seconds: float = 2.0) -> float:
    """Speed-up of ``n`` independent CPU-bound processes over one: what this machine can
    give at best right now (shared or stolen cores show here as less than ``n``)."""
    import multiprocessing

    one = _spin(seconds)
    ctx = multiprocessing.get_context("spawn")
    with ctx.Pool(n) as pool:
        pool.map(_spin, [0.0] * n)  # start-up (imports) not counted
        t0 = time.perf_counter()
        pool.map(_spin, [seconds] * n)
        many = time.perf_counter() - t0
    return n * one / many


def forget_models() -> None:
    """Drop what this process keeps in memory (slab results and models, simulators), so
    a serial run starts as a new process would, disk caches aside."""
    from coupling.rigid import slab_inputs
    from coupling.shared import simulators
    from pavement.rigid import cache as slab_cache

    slab_cache.clear_memory_cache()
    simulators.clear()
    slab_inputs.KEPT_SLAB_MODELS.clear()


def timed_run(study, scheduler, n_workers, runner, cache=None):
    """Wall time and Dataset of the study in a new output folder; ``cache``: the disk
    cache folder (default: a new, empty one)."""
    with tempfile.TemporaryDirectory() as out, tempfile.TemporaryDirectory() as empty:
        os.environ["DYNAPAVE_CACHE"] = cache or empty  # inherited by the worker processes
        forget_models()
        t0 = time.perf_counter()
        ds = run_study(study, out, scheduler=scheduler, n_workers=n_workers, runner=runner)
        return time.perf_counter() - t0, ds


def timed_point(scenario_toml: str) -> float:
    """CPU seconds of one point of the real pipeline in this process (a worker's timer)."""
    c0 = time.process_time()
    compute_point(default_runner, scenario_toml, ("peak_normalised_aggregate_load",))
    return time.process_time() - c0


def point_cpu(study, n_workers: int, n: int = 8) -> dict:
    """Mean CPU seconds of a warm point (caches filled, models kept) in this process and
    in the workers of a local cluster, with the study's cluster settings and with
    Dask's defaults: the per-point overhead of a worker, with timers inside it."""
    import dask
    from distributed import Client, LocalCluster

    tomls = [s.to_toml() for s in study.scenarios]
    out = {}
    with tempfile.TemporaryDirectory() as cache:
        os.environ["DYNAPAVE_CACHE"] = cache
        for t in tomls[:2]:  # fills the caches (both tire pressures)
            timed_point(t)
        out["this process"] = sum(timed_point(t) for t in tomls[2 : 2 + n]) / n
        base = {k: v for k, v in LOCAL_CLUSTER_CONFIG.items() if "scheduler" in k}
        for label, config in (("workers", LOCAL_CLUSTER_CONFIG), ("workers, Dask defaults", base)):
            with (
                dask.config.set(config),
                LocalCluster(
                    n_workers=n_workers, threads_per_worker=1, dashboard_address=None
                ) as c,
                Client(c) as client,
            ):
                client.gather(client.map(timed_point, tomls[: 2 * n_workers], pure=False))
                cpu = client.gather(client.map(timed_point, tomls[2 : 2 + n], pure=False))
            out[label] = sum(cpu) / n
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runner", choices=["real", "cpu"], default="real")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--size", choices=["full", "reduced", "small"], default="full")
    parser.add_argument(
        "--warm",
        action="store_true",
        help="both runs on a disk cache filled beforehand (a machine's second sweep)",
    )
    parser.add_argument(
        "--point-cpu", action="store_true", help="only the CPU of a warm point, here and on workers"
    )
    args = parser.parse_args()
    outputs = None if args.runner == "real" else ["peak_normalised_aggregate_load", "slab_cracking"]
    fixed = {"full": FULL, "reduced": REDUCED, "small": SMALL}[args.size]
    study = Study(vary=VARY, fixed=fixed, outputs=outputs, name="bench")
    runner = default_runner if args.runner == "real" else cpu_runner
    shape = " x ".join(map(str, study.shape))
    print(f"study: {len(study)} points ({shape}), runner {args.runner}, size {args.size}")
    print(f"load average before: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    if args.point_cpu:
        for label, cpu in point_cpu(study, args.workers).items():
            print(f"CPU of a warm point, {label}: {cpu:.3f} s")
        print(f"load average after: {os.getloadavg()[0]:.2f}")
        return
    warm = tempfile.TemporaryDirectory() if args.warm else None
    cache = warm.name if warm else None
    if warm:
        timed_run(study, "serial", None, runner, cache)  # fills the disk caches
        print("disk caches filled by a first serial run (not timed)")
    t_serial, ds_serial = timed_run(study, "serial", None, runner, cache)
    per_point = t_serial / len(study)
    print(f"serial, one process:     {t_serial:7.1f} s ({per_point:.2f} s/point)")
    print(f"load average before the parallel run: {os.getloadavg()[0]:.2f}")
    t_par, ds_par = timed_run(study, None, args.workers, runner, cache)
    print(f"local cluster, {args.workers} workers:   {t_par:7.1f} s (cluster start included)")
    failed = ds_serial.attrs["points_failed"], ds_par.attrs["points_failed"]
    print(f"failed points: serial {failed[0]}, parallel {failed[1]}")
    same = ds_par.drop_attrs().equals(ds_serial.drop_attrs())
    print(f"same results (bit for bit): {same}")
    if not same:
        for name, var in ds_serial.data_vars.items():
            if var.dtype.kind == "f" and not var.equals(ds_par[name]):
                diff = abs(var - ds_par[name]).max().item()
                scale = abs(var).max().item()
                print(f"  {name}: max |serial - parallel| = {diff:.3g} (max {scale:.3g})")
    print(f"speed-up: {t_serial / t_par:.2f} (target: >= 0.9 of the ceiling below)")
    ceiling = machine_ceiling(args.workers)
    print(f"machine ceiling now ({args.workers} CPU-bound processes vs one): {ceiling:.2f}")
    print(
        f"speed-up / ceiling: {t_serial / t_par / ceiling:.2f} (target >= 0.9; both measured "
        "in this run, the ceiling after the parallel run)"
    )
    print(f"load average after: {os.getloadavg()[0]:.2f} (other processes skew the figures)")


if __name__ == "__main__":
    main()
