"""``dynapave report --full`` from empty caches: total and per-notebook times.

    python benchmarks/bench_report.py [--quick] [--jobs N] [--keep DIR]

Runs ``python -m coupling.cli report --full`` (``--quick``: without ``--full``) in a new
process with ``DYNAPAVE_CACHE`` set to an empty temporary folder, so every slab result
is computed and every truck model compiled in the run (the cold start of a new
machine). Prints each notebook's wall and kernel CPU seconds (the report's own lines),
the total wall time, the CPU seconds of the report and its kernels (with the C
compiler they waited for) and the load average before and after: on a shared machine
wall time grows with the other processes' load, CPU time much less. ``--keep DIR``
writes the report there instead of a temporary folder. Target: under 3 minutes wall
with 2 cores.

Measured (2 cores shared with four other agents' work, so wall time is inflated; CPU
seconds per notebook are the kernels', with the C compiler they ran):

- before (one notebook after another, a new kernel each, slab files decoded by xarray;
  timed with ``time``): 13.2 min wall, 371 s CPU in all, at load average 5-6; notebook
  wall times 39 / 59 / 148 / 365 / 37 / 71 / 65 s for 01-07, 33 truck-model libraries
  compiled.
- two jobs, one kernel each running its notebooks one after another, the slab models of
  the base pavement prepared first, notebook 4 started last (no costs recorded yet): 3.9
  min wall at load average 3.4-4.8; kernels' CPU 320 s: 04 160 s against 160 s for the
  six others together (01 7, 02 14, 03 48, 05 18, 06 34, 07 39).
- the same with the costliest first (the costs above in the notebooks' metadata): 7.9
  min wall at load average 6-7 (both jobs' kernels ran at about 40 % of a core); kernels'
  CPU 350 s: 04 190 s against 160 s for the others (03 54, 07 36, 06 34, 05 18, 02 17,
  01 1: the last one finds everything loaded in its kernel).
- again at load average 5-6: 7.3 min wall, kernels' CPU 344 s (04 183 s, the others
  161 s; the second job finished 15 s before the first).
- with the trucks' compiled models over the base profile also made in the preparation
  (in the report's process, on the second job), at load average 7.5-9.3: 8.8 min wall,
  CPU of everything 362 s, kernels' CPU 324 s (04 184 s; the others 140 s, their
  compiles now counted in the report's process).
- the same once more at load average 6.1-6.6: 7.4 min wall, CPU of everything 412 s,
  kernels' CPU 371 s (04 206 s, the others 165 s): contention inflates CPU time too.
- every number the notebooks print is the same in all these runs (their text outputs
  compared line by line with the run before the changes).
- the code with the 20-year loop of notebook 06 and every flexible run's rut fed back,
  before and after the flexible pass was made cheaper to the bit (the viscoelastic
  memory recursion in place, the forces interpolated once per pass, the rut loop's
  built-road year reused), machine shared with other work: before 469 s wall at load
  average 0.3 before, 3.3 after, CPU of everything 574 s, kernels' 520 s (04 245 s, 06
  188 s); after, two runs, 533 s at 5.4 / 6.8 and 663 s at 4.2 / 7.5, CPU of everything
  526 s and 511 s, kernels' 470 s and 462 s (04 249 / 245 s, 06 136 / 141 s, the five
  others 85 / 76 s); the printed numbers unchanged (compared as above). The two jobs'
  CPU, about 500 s, puts even a quiet machine near 250 s: notebook 04 is half of it
  (three adjoint compiles about 75 s, eleven gradients at ``rtol = 1e-8`` about 150 s,
  the four-leaf's 15-19 s each).

On a quiet machine the two jobs' CPU (160-190 s each) bounds the wall time: notebook 4
alone is most of the 3 minutes. What is left and not in the report's hands: notebook 4's
eight gradients at ``rtol = 1e-8`` (20-25 s CPU each under load; a looser tolerance
would change the numbers it prints), and the truck-model compiles (2.6 s CPU for the 2S1, 8.9 s
for the four-leaf 3S2 and as much again for its adjoint, at load average 5; about 40 s
of notebook 4's CPU from empty caches; a tire pressure or axle load other than the
default compiles another library, because
the road's level lead-in, ``vehicles.road.Road(pad=2 m + the largest footprint)``, and
with it the generated code follow the footprint).

Not done (reasoned from the figures above, not measured): compiling notebook 4's
adjoints (about 9 s CPU each for the 3S2s; the one of a model at ``rtol = 1e-8`` is
the same library as at the default tolerance, checked) in the preparation: the second
job's CPU (about 170 s with the preparation) is close to notebook 4's (184 s), so moving
18 s would make the second job the longer one; moving one adjoint would gain about 5 s.
"""

import argparse
import os
import re
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="the reduced-size report")
    parser.add_argument("--jobs", type=int, help="notebooks at once (default: the report's)")
    parser.add_argument("--keep", metavar="DIR", help="write the report into DIR")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        cache = Path(tmp) / "cache"
        cache.mkdir()
        out = Path(args.keep) if args.keep else Path(tmp) / "report"
        cmd = [sys.executable, "-m", "coupling.cli", "report", "--out", str(out)]
        cmd += [] if args.quick else ["--full"]
        cmd += [] if args.jobs is None else ["--jobs", str(args.jobs)]
        env = {**os.environ, "DYNAPAVE_CACHE": str(cache)}
        env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), env.get("PYTHONPATH")]))
        print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, cwd=ROOT, env=env, stderr=subprocess.PIPE, text=True)
        lines = []
        for line in proc.stderr:
            lines.append(line)
            if not line.startswith(("wrote ", "[IPKernelApp]")):
                print(line, end="", flush=True)
        code = proc.wait()
        wall = time.perf_counter() - t0
        usage = resource.getrusage(resource.RUSAGE_CHILDREN)
        print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
        per = re.findall(
            r"^  (\S+) (ok|failed) in (\d+) s \(kernel CPU (\d+) s\)", "".join(lines), re.M
        )
        print("notebook                     wall s   kernel CPU s")
        for name, status, w, c in per:
            print(f"{name:28s} {w:>6s}   {c:>6s}  {status}")
        print(
            f"total: {wall:.0f} s wall ({wall / 60:.1f} min), CPU of the report and all it ran "
            f"{usage.ru_utime + usage.ru_stime:.0f} s, kernels' CPU "
            f"{sum(float(c) for *_, c in per):.0f} s; exit code {code}; target < 180 s"
        )
        return code


if __name__ == "__main__":
    sys.exit(main())
