"""The paper's loop on an asphalt road: the rut roughens the road, the truck feels it.

VESYS rutting is a function of each road station's load (:mod:`coupling.flexible.life`):
under the dynamic tire forces the rut depth varies along the wheel path, and that
variation is new roughness (:mod:`pavement.road.rut_profile`). The profile a truck meets
in year ``n`` is the built profile minus the rut depth profile at the end of year
``n - 1``. As the fault levels of the rigid chain (:mod:`coupling.shared.fault_levels`):

1. the truck runs over the built profile; its dynamic forces, held over the life, give
   the rut depth at the stations in the final year, ``r(x)``; its shape ``r(x) / mean
   r`` is the rut profile of unit mean depth;
2. the truck runs over ``built - L shape(x)`` at the rut levels ``L``
   (``analysis.rut_levels``, m of mean rut depth; level 0 is step 1's run);
3. year by year, the forces are the linear interpolation between the levels at the
   mean rut depth reached by the end of the year before (0 in year 1); the pass peaks,
   Miner sums and the VESYS strain hardening take each year's own strains
   (:func:`coupling.flexible.life.service_life_by_year`);
4. a rut growing beyond the highest level adds levels with the step of the two highest
   (:func:`coupling.shared.limits.fault_levels_for`), simulated and the years rerun,
   stated in the results' ``model_limits``.

The slope variance of each year (the PSI's) is that of the built profile minus that
year's rut depth profile, :func:`pavement.road.rutted_slope_variance` (the cross term
included), shifted so that year 0 is the scenario's initial slope variance when the road
has no stated initial roughness; the IRI of each year is that of the same profile
(ASTM E1926). The static case runs the same years with the static loads, whose rut does
not vary along the road. Step 2 approximates each year's rut profile by the fixed shape
scaled to its mean; the slope variance and the IRI use the rut profile itself.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from coupling.flexible import life as flexible_life
from coupling.shared.axle_forces import AxleForces
from coupling.shared.fault_levels import level_weights, mix_forces
from coupling.shared.limits import fault_levels_for

#: simulator parameter of the rut component's scale (the mean rut depth, m)
RUT_SCALE = "road.rut"
#: rounds of added levels before giving up (each adds every level the rut needs)
MAX_ROUNDS = 8


@dataclass
class LevelForces:
    """The truck's forces at the rut levels (m of mean rut depth) and the rut profile's
    shape at the stations (rut depth per m of mean rut depth); ``lives``: the service
    lives of both load cases found while choosing the levels."""

    levels: np.ndarray
    by_level: list
    shape: np.ndarray
    added: np.ndarray
    lives: dict = field(default_factory=dict)
    #: the truck's simulator over the rutted road (scale ``road.rut``: the level)
    rutted: object = None


@dataclass
class RoughnessFeedback:
    """What the loop needs besides the pipeline: the built profile, the slope variance of
    year 0 (rad^2), the rut levels (m), a maker of a simulator over a profile (the
    pipeline's truck, speed and tolerances) and the simulator overrides of every run."""

    built: object
    initial_slope_variance: float
    levels: np.ndarray
    make_simulator: object
    #: ``analysis.roughness_feedback``; false: the road stays as built
    enabled: bool = True
    overrides: dict = field(default_factory=dict)
    timings: dict = field(default_factory=dict)

    def slope_variance(self, pipe, rut_by_station) -> np.ndarray:
        """Slope variance (rad^2) of each year's surface from its station ruts (m)."""
        from pavement.damage import profile_slope_variance
        from pavement.road import rutted_slope_variance

        built = self.built
        sv_built = profile_slope_variance(built.elevation, built.sample_spacing)
        shift = self.initial_slope_variance - sv_built
        return np.array(
            [
                max(shift + rutted_slope_variance(built, pipe.stations, r), 0.0)
                for r in rut_by_station
            ]
        )

    def iri(self, pipe, rut_by_station) -> np.ndarray:
        """IRI (m/km) of each year's surface, the built profile minus its rut."""
        from pavement.road import iri, rutted_profile

        return np.array([iri(rutted_profile(self.built, pipe.stations, r)) for r in rut_by_station])

    # ---------------------------------------------------------------- the years
    def grow(self, pipe, levels, by_level, static: bool = False, peaks=None) -> dict:
        """The service life with the forces of each year interpolated at the mean rut
        depth of the year before; ``static``: the static loads (no level matters).
        ``peaks``: a dict of the pass peaks of the dynamic forces found by an earlier call
        over the same ``by_level`` objects (e.g. the built road's year of the one-level
        call), read and filled: a year whose forces mix the same levels with the same
        weights reuses them (the same forces, so the same peaks)."""
        inputs = pipe.inputs
        n_years = inputs.passes.size
        by_level = [f.as_static() for f in by_level] if static else by_level
        cache: dict = {} if static or peaks is None else peaks
        ten_y, ver_y, rut_level = [], [], []
        level = 0.0
        for n in range(n_years):
            w = level_weights(levels, level)[0]
            # the levels mixed (the objects, zero weights left out as mix_forces does)
            mixed = zip(w, by_level, strict=True)
            key = () if static else tuple((float(x), id(f)) for x, f in mixed if x)
            if key not in cache:
                cache[key] = pipe.peaks(mix_forces(by_level, w))
            ten, ver = cache[key]
            ten_y.append(ten)
            ver_y.append(ver)
            rut_level.append(level)
            if n + 1 < n_years:
                level = float(flexible_life.rut_depth_by_year(np.stack(ver_y), inputs)[-1])
        res = flexible_life.service_life_by_year(
            np.stack(ten_y), np.stack(ver_y), inputs, lambda r: self.slope_variance(pipe, r)
        )
        res["rut_level"] = np.asarray(rut_level)
        res["iri"] = self.iri(pipe, res["rut_by_station"])
        res["tensile_strain"] = pipe.by_season(ten_y[-1].mean(axis=2))
        res["vertical_strain"] = pipe.by_season(ver_y[-1].mean(axis=2))
        return res

    def forces(self, pipe, say=lambda m: None, simulate=None) -> LevelForces:
        """The forces at the rut levels (adding levels while the rut outgrows them) and
        the service lives they give; ``simulate``: ``(simulator, overrides) ->
        AxleForces`` in place of ``Simulator.run`` (the gradient's, which keeps each
        run's states)."""
        t = time.perf_counter()
        if simulate is None:
            base = pipe.forces(**self.overrides)
        else:
            base = simulate(pipe.simulator, dict(self.overrides))
        peaks: dict = {}  # the dynamic pass peaks by the levels mixed, across the calls
        one = self.grow(pipe, np.zeros(1), [base], peaks=peaks)
        final = one["rut_by_station"][-1]
        shape = final / final.mean()
        from pavement.road import rutted_profile

        rutted = rutted_profile(self.built, pipe.stations, shape)
        sim = self.make_simulator(rutted)
        levels = np.asarray(self.levels, float)
        by_level = [base]

        def at_levels(new):
            for v in new:
                say(f"truck forces over the rutted road, mean rut {v * 1000:.3g} mm")
                overrides = {**self.overrides, RUT_SCALE: float(v)}
                if simulate is not None:
                    by_level.append(simulate(sim, overrides))
                    continue
                by_level.append(AxleForces.from_simulation(sim.run(**overrides)))

        at_levels(levels[1:])
        for _ in range(MAX_ROUNDS):
            life = self.grow(pipe, levels, by_level, peaks=peaks)
            need = life["rut_level"].max()
            levels_new, added = fault_levels_for(levels, [need])
            if not added.size:
                break
            at_levels(added)
            levels = levels_new
        added = levels[len(self.levels) :]
        lives = {"dynamic": life, "static": self.grow(pipe, levels, by_level, static=True)}
        self.timings["truck forces and years"] = time.perf_counter() - t
        return LevelForces(levels, by_level, shape, added, lives, sim)

    def evaluate(self, pipe, forces: LevelForces, say=lambda m: None):
        """The results Dataset of the loop (:func:`coupling.flexible.pipeline.build_dataset`
        with the roughness of each year, :func:`with_roughness`)."""
        from coupling.flexible.pipeline import build_dataset

        t = time.perf_counter()
        say(f"flexible passes and service life, {pipe.setup.years} years, rut fed back")
        lives = forces.lives
        ds = build_dataset(pipe, lives, forces.by_level[0])
        ds.attrs.update(pipe.attrs)
        ds.attrs.update(describe(forces.levels, forces.added, lives["dynamic"]["rut_level"]))
        pipe.timings["pass and life"] = time.perf_counter() - t
        return with_roughness(ds, lives, self.iri(pipe, [np.zeros(pipe.stations.size)])[0])

    def annotate(self, pipe, ds):
        """A Dataset of the road as built (no feedback) with its IRI and slope variance,
        constant over the years."""
        n = pipe.setup.years
        flat = np.zeros(pipe.stations.size)
        iri0 = float(self.iri(pipe, [flat])[0])
        sv0 = pipe.setup.laws.slope_variance
        lives = {c: {"iri": np.full(n, iri0), "slope_variance": np.full(n, sv0),
                     "rut_level": np.zeros(n)} for c in ("dynamic", "static")}  # fmt: skip
        ds = with_roughness(ds, lives, iri0)
        ds.attrs["model_limits"] = (
            "analysis.roughness_feedback = false: the truck runs over the road as built in "
            "every year; its IRI and slope variance are held"
        )
        return ds


def with_roughness(ds, lives: dict, built_iri: float):
    """``ds`` with the IRI (m/km), slope variance (rad^2) and the mean rut depth the truck
    met (m) of each year, both load cases."""

    def stack(key):
        return np.stack([lives[c][key] for c in ("dynamic", "static")])

    ds = ds.assign(
        iri=(("case", "year"), stack("iri"), {"units": "m/km", "long_name": "international "
             "roughness index (ASTM E1926) of the wheel path at the end of the year"}),
        slope_variance=(("case", "year"), stack("slope_variance"), {"units": "rad^2",
                        "long_name": "slope variance of the wheel path (AASHO, 300 mm base) "
                        "in the PSI"}),
        rut_level=(("case", "year"), stack("rut_level"), {"units": "m", "long_name": "mean "
                   "rut depth of the profile the truck met during the year"}),
    )  # fmt: skip
    ds.attrs["initial_iri_m_per_km"] = float(built_iri)
    return ds


def describe(levels, added, rut_level) -> dict:
    """The results' statement of the loop's limits: the levels simulated (in), those
    added, the largest mean rut the truck met."""
    from dynapave.units import INCH

    def inch(v):
        return f"{v / INCH:.4g} in"

    text = (
        "truck forces simulated over the rutted road at mean rut depths "
        f"{', '.join(inch(v) for v in levels)} (the final year's rut profile of the built "
        "road's forces, scaled) and interpolated at each year's mean rut; largest mean rut "
        f"met {inch(float(np.max(rut_level)))}; rut profile resolved at the station spacing"
    )
    if len(added):
        text += (
            f"; levels {', '.join(inch(v) for v in added)} were added because the rut "
            "grows beyond analysis.rut_levels' highest"
        )
    return {
        "model_limits": text,
        "rut_levels_in": ", ".join(f"{v / INCH:.6g}" for v in levels),
        "rut_levels_added_in": ", ".join(f"{v / INCH:.6g}" for v in added),
    }
