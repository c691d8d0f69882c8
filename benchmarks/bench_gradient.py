"""Cost of the exact gradient w.r.t. 10 truck parameters over one forward evaluation.

    python benchmarks/bench_gradient.py [--quick] [--no-jit]

Target: gradient / forward <= 2.5. Both run the same compiled truck model at
the same IDAS tolerance (rtol 1e-8) on one pipeline:

- forward: the truck forces at every fault level and the outputs' values
  (``Pipeline.forces`` + ``Pipeline.evaluate``, what ``dynapave run`` computes after
  building the models, including the static-load comparison);
- gradient: ``scenario_gradient`` (forces, outputs, stage-wise adjoint of the
  post-processing, one IDAS adjoint sweep per fault level).

The first gradient call builds the adjoint model (and compiles it unless the
compiled-model cache already holds it, :mod:`vehicles.compiled`); that one-off cost is
printed separately, and the ratio is taken on the calls after it, as in a gradient study
or an optimiser loop. Wall times on a shared VM vary with CPU steal, so CPU seconds of
this process (which exclude the compiler's subprocess) are printed too; each figure is
the best of ``REPEAT`` calls.

Result (three runs at load average 4-6): gradient / forward 3.2-4.7 for one output,
4.1-4.8 for three (gradient 5.3-5.9 s and 6.1-7.0 s CPU, forward 1.27-1.66 s); before
6.9 and 7.8 on a quiet machine (9.3 s and 10.5 s CPU against 1.35 s).

Where a gradient's time goes now (base case, CPU s, compiled, load average 3-8; the
forward 1.2-1.4 s): one output (slab damage) 4.5 s = forces 0.4 (the 2 fault levels
the outputs use) + post-processing 1.1 (the two-mode pass with maximising positions
and the fatigue slope 1.05, the products 0.25) + IDAS adjoint 3.05 (2 sweeps); three
outputs 6.5 s = forces 0.75 (3 levels: the aggregate load at the scenario's 0.5 in
fault, which sits on a level, also needs the level below for its fault derivative) +
post-processing 1.6 + IDAS 4.1. The IDAS sweeps are now two thirds of it and set the
floor: one sweep with one seed costs 1.6-1.8 s CPU against 0.21 s for the forward run
of that level, of which 0.47 s is CasADi's forward re-integration with taping (a seed
at the first station only), 0.78 s the backward integration to the start with the 33
parameter quadratures under error control (a seed at the last station only), and
0.38 s the restarts of the backward problem at each of the 1654 stations where the
seed is nonzero (IDAReInitB, order 1 again). Two sweeps alone are 2.4-2.6 forward
evaluations, so the target 2.5 is not reached at this tolerance.

Tried and kept:

- the gradient's pass at the candidate steer positions (:mod:`coupling.peak_candidates`),
  both cracking modes from one pass, the maximising positions the first among the
  candidates (the full pass's, ties broken the same way, tested);
  :mod:`coupling.mode_pair_adjoint`. Before: every position, once per mode (5 of the
  8-11 s of post-processing);
- the fatigue law's slope computed once per pass with the damage
  (``damage_per_repetition_with_slope``, one power for both), not once per output and
  mode (5.3 s of the old post-processing);
- all outputs' seeds through the pass maximum at once: intervals, forces, influence and
  its slope at the maximising positions gathered once per fault state; the pass
  maximum's products 3.9 s (two slab outputs, both modes) -> 0.25 s;
- only the fault levels the outputs depend on simulated (weight or weight derivative
  nonzero): 2 of 4 for the slab outputs, 3 with the aggregate load;
- from before: the adjoint seeds of all outputs stacked into one sweep per level
  (``Simulator.reverse(n)``; 0.67 s against 0.89 s for three one-seed sweeps on 8
  slabs), levels without seeds skipped, one checkpoint interval for the whole run.

Post-processing 8.1 s -> 1.1 s (one output) and 1.6 s (three), the same values to the
bit and adjoints equal to 1e-14 relative to the per-output chain.

Tried and dropped (one sweep, one seed, CPU s, against 1.6-1.8 s):

- forward sensitivities instead of the adjoint (10 directions, no restarts at the
  stations): 4.5 s per level, and 23 s to build;
- no error control on the backward quadratures (``quad_err_con`` off): 1.52 s, but
  single derivatives moved by up to 1 %;
- other linear solvers (``csparse`` 2.06 s, ``lapacklu`` 2.08 s), polynomial instead of
  Hermite interpolation of the forward states (equal within the noise);
- a looser tolerance for the adjoint sweep only (rtol 1e-6: 0.90 s, derivatives moved by
  3e-4 relative): a change of accuracy, not of speed; not done;
- compile flags for the adjoint (``-O1``): no difference measurable at load 6.

First gradient on a fresh machine (empty compiled-model cache): compiling the adjoint
takes 3.7 s of compiler CPU for one seed and 8.1 s for three (the two gradients of this
benchmark each compile their size once), 3.9 s and 8.3 s CPU more than a warm call; at
load average 5-6 the first calls took 1.4 s and 8.8 s more wall time than the calls
after them in this benchmark.
"""

import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

WRT = [
    "drive.beta",
    "drive.stiffness",
    "steer.beta",
    "steer.stiffness",
    "trailer.beta",
    "trailer.stiffness",
    "drive.axle_mass",
    "drive.tire.pressure",
    "speed",
    "fault_height",
]
REPEAT = 2


def timed(fn):
    """Best (wall, CPU) seconds of ``REPEAT`` calls of ``fn``."""
    best = (float("inf"), float("inf"))
    for _ in range(REPEAT):
        t, c = time.perf_counter(), time.process_time()
        fn()
        best = min(best, (time.perf_counter() - t, time.process_time() - c))
    return best


def main():
    from coupling.gradient import scenario_gradient
    from coupling.run import Pipeline
    from coupling.scenario import Scenario
    from vehicles.simulation import jit_available

    scenario = Scenario()
    if "--quick" in sys.argv:
        scenario = scenario.with_overrides({"analysis.n_slabs_simulated": 8, "traffic.years": 3})
    jit = "--no-jit" not in sys.argv and jit_available()
    t = time.perf_counter()
    pipe = Pipeline.build(scenario, lambda m: None, rtol=1e-8, atol=1e-10, jit=jit)
    print(f"pipeline build (jit={jit}): {time.perf_counter() - t:.1f} s")
    fw, fc = timed(lambda: pipe.evaluate(pipe.forces()))
    print(f"forward evaluation: {fw:.2f} s wall, {fc:.2f} s CPU ({len(pipe.levels)} fault levels)")
    for outputs in (("slab_damage",), ("peak_aggregate_load", "slab_damage", "slab_cracking")):

        def gradient(outputs=outputs):
            return scenario_gradient(scenario, wrt=WRT, outputs=outputs, pipeline=pipe)

        t = time.perf_counter()
        gradient()
        first = time.perf_counter() - t
        gw, gc = timed(gradient)
        print(
            f"gradient of {len(outputs)} output(s) {outputs} w.r.t. {len(WRT)} parameters: "
            f"first call {first:.1f} s (builds the adjoint"
            f"{', compiled unless in the compiled-model cache' if jit else ''}), "
            f"then {gw:.2f} s wall, "
            f"{gc:.2f} s CPU; gradient/forward = {gw / fw:.2f} wall, {gc / fc:.2f} CPU "
            f"(target <= 2.5)"
        )


if __name__ == "__main__":
    main()
