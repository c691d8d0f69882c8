"""The paper's base case end to end: stage times and peak memory, cold and warm caches.

    python benchmarks/bench_base_case.py [--criterion component|principal] [--warm]

``--criterion`` sets ``analysis.stress_criterion``; ``--warm`` skips the cold run and
uses the slab cache as it is (runs the base case twice: from the disk cache and again
in the same process). Targets: under 60 s with empty caches, under 10 s with warm caches
(this machine, 2 cores). The slab cache and the compiled truck models go to a
temporary folder (DYNAPAVE_CACHE) so the cold run is really cold (it compiles the
truck model); the warm run reads them from disk, as a new process would, and a third
run reuses what the process already holds (the slab results and the truck simulator).
Wall and CPU seconds are printed (other processes on a shared machine inflate wall
time).

Slab model from disk (the warm run's "slab model": the influence functions of the
truck's tire sets and the curling stress read from the slab cache): 0.43 s wall, 0.16 s
CPU when xarray opened and decoded each netCDF file and loaded all five stored
responses (38 MB a tire set, of which a pass uses one); 0.09 s wall, 0.025 s CPU (load
average 5.3) since the files are mapped into memory and each array taken at the offset
HDF5 stored it at (:mod:`pavement.rigid.cache_files`; same files, same numbers to the
bit). What is left: the cache keys (JSON of the positions and tire patches, 12 ms), the
slab model's unit conversions (10 ms), h5py's open and offsets (14 ms for three files).
Not done: one .npy file per response (the files would stop being netCDF, which users
and the tests read with xarray); compressed files (slower to read, 38 MB is small).
"""

import argparse
import os
import resource
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--criterion", choices=("component", "principal"), default="component")
    parser.add_argument("--warm", action="store_true", help="no cold run: the slab cache as is")
    args = parser.parse_args()
    if args.warm:
        run(args.criterion, ("warm caches (disk)", "warm, same process"))
        return
    with tempfile.TemporaryDirectory() as cache:
        os.environ["DYNAPAVE_CACHE"] = cache
        run(args.criterion, ("cold caches", "warm caches (disk)", "warm, same process"))


def run(criterion, labels):
    from coupling import simulators
    from coupling.run import run_scenario
    from coupling.scenario import Scenario
    from pavement import rigid as slab

    scenario = Scenario().with_overrides({"analysis.stress_criterion": criterion})
    print(f"analysis.stress_criterion = {criterion!r}")
    for label in labels:
        if label == "warm caches (disk)":
            # as in a new process: the slab cache is read from disk, the compiled truck
            # model loaded from the compiled-model cache
            slab.clear_memory_cache()
            simulators.clear()
        t, c = time.perf_counter(), time.process_time()
        res = run_scenario(scenario)
        total, cpu = time.perf_counter() - t, time.process_time() - c
        stages = ", ".join(f"{k} {v:.2f} s" for k, v in res.timings.items())
        print(f"{label}: {total:.1f} s in all, {cpu:.1f} s CPU ({stages})")
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"peak memory {peak:.0f} MB")
    print(f"targets: cold < 60 s, warm < 10 s; summary: {res.summary}")


if __name__ == "__main__":
    main()
