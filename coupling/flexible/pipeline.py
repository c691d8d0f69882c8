"""One flexible-pavement scenario end to end: profile -> truck forces -> strains -> life.

The flexible chain beside the rigid one (:mod:`coupling.run`); the same truck model and
IDAS simulation over the wheel path's profile (road roughness, no joints), then:

1. for each axle's tire set and each season (the asphalt at the season's temperature)
   the unit-step responses at the response points of
   :class:`pavement.flexible.FlexiblePavement`, arranged as two
   :class:`coupling.flexible.moving_pass.MovingPassOperator` (horizontal tensile strains at
   the asphalt bottom; compressive vertical strains at the rutting points and the top
   of the subgrade);
2. per pass, at road stations along the simulated run, each point's peak strain per
   axle group (the moving dynamic load, and the moving constant load for comparison);
3. the service life (:mod:`coupling.flexible.life`): fatigue damage and alligator
   cracking, rut depth per layer, the subgrade criterion, PSI, over the years.

**Lateral wander** (``FlexibleSetup.wander_offsets``, ``wander_weights``): each pass runs
at one lateral position of the wheel path while the response points stay where they are
(under the nominal wheel path), so each (season, wander point) has its own operators and
is one *period* of the life, sharing the season's traffic by the point's weight: the
periods run season-major, wander point minor (``n_seasons * n_wander`` of them). Fatigue
and subgrade damage, linear in the repetitions, are then the weighted sums over the
points; VESYS rutting by strain hardening takes the points as further periods of the
accumulation, each with its share of the season's repetitions, in the order of the
points (ARCHITECTURE.md, "Damage (flexible)"). One point of weight 1 is the single
wheel path to the bit.

:class:`FlexiblePipeline` keeps everything that does not depend on the forces, so the
gradient (:mod:`coupling.flexible.gradient`) reuses it.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import numpy as np
import xarray as xr

from coupling.flexible import life as flexible_life
from coupling.flexible.life import FlexibleLaws, LifeInputs
from coupling.flexible.moving_pass import MovingPassOperator
from coupling.shared import tire_sets
from coupling.shared.axle_forces import AxleForces
from coupling.shared.tire_sets import shifted_tire_sets
from pavement.flexible import FlexiblePavement, StepResponse, rutting_thickness
from pavement.flexible.layer_names import layer_names
from pavement.interface import TireSet

CASES = ("dynamic", "static")
TENSILE_COMPONENTS = ("strain_xx", "strain_yy")


@dataclass(frozen=True)
class FlexibleSetup:
    """What a flexible run needs besides the truck and the profile (SI).

    ``pavement``: the section (its asphalt at any temperature: the seasons set it);
    ``temperatures`` (K) and ``shares`` of the seasons; ``laws``; traffic
    ``vehicles_per_day``, ``growth_rate``, ``years``; ``station_spacing``: between the
    road stations whose passes are evaluated (m), from ``transient`` m after the start
    of the run; ``reach``: the distance from a station (m) within which a tire set's
    load is felt; ``fatigue_loading_time``: the loading time (s) of the asphalt modulus
    in the fatigue law (None: ``2 (a + h) / v`` at the bottom of the asphalt, ``a`` the
    largest tire circle, :func:`pavement.flexible.seasons.loading_time`);
    ``repetitions`` and ``group_spacing`` as ``analysis.repetitions`` and
    ``analysis.axle_group_spacing``.
    """

    pavement: FlexiblePavement
    temperatures: tuple
    shares: tuple
    laws: FlexibleLaws
    vehicles_per_day: float = 1000.0
    growth_rate: float = 0.0
    years: int = 20
    station_spacing: float = 1.0
    transient: float = 30.0
    reach: float = 3.0
    fatigue_loading_time: float | None = None
    repetitions: str = "axle_group"
    group_spacing: float = 2.4384
    #: lateral wander: the wheel path's positions (m, outer dual centre from the outer
    #: edge) and the share of the passes at each (sum 1); empty: every pass at the
    #: pavement's ``wheel_path_offset``
    wander_offsets: tuple = ()
    wander_weights: tuple = ()

    def wander(self) -> tuple[np.ndarray, np.ndarray]:
        """``(offsets, weights)`` of the wander points (one point without wander)."""
        if not len(self.wander_offsets):
            return np.array([self.pavement.wheel_path_offset]), np.array([1.0])
        offsets = np.asarray(self.wander_offsets, float)
        weights = np.asarray(self.wander_weights, float)
        if offsets.shape != weights.shape or np.any(offsets < 0):
            raise ValueError(
                f"wander_offsets = {list(offsets)}, wander_weights = {list(weights)}: need one "
                "weight per offset and offsets >= 0 m"
            )
        return offsets, weights


def axle_tire_sets(vehicle, pavement: FlexiblePavement) -> list[TireSet]:
    """Each axle's tire set on the layered ``pavement``'s wheel path and dual spacing
    (:func:`coupling.shared.tire_sets.axle_tire_sets`)."""
    return tire_sets.axle_tire_sets(vehicle, pavement.wheel_path_offset, pavement.dual_spacing)


def _concatenated(steps: list[StepResponse]) -> StepResponse:
    """Step responses of several components side by side on the points axis."""
    s = steps[0]
    return StepResponse(
        s.positions,
        np.concatenate([x.constant for x in steps], axis=1),
        np.concatenate([x.terms for x in steps], axis=2),
        s.relaxation_times,
    )


def season_operators(
    pavement: FlexiblePavement,
    temperature,
    tire_sets,
    positions,
    offsets,
    spacing,
    ranges,
    *,
    radius_derivative: bool = False,
) -> tuple[MovingPassOperator, MovingPassOperator]:
    """The season's pass operators: horizontal tensile strains at the asphalt bottom
    (``strain_xx`` points, then ``strain_yy``) and compressive vertical strains at the
    rutting points and the top of the subgrade (negated). With ``radius_derivative`` the
    operators hold the step responses' derivatives in each axle's tire radius instead
    (not negated: :meth:`MovingPassOperator.pass_maximum_vjp` applies the sign)."""
    season = pavement.at_temperature(temperature) if pavement.asphalt is not None else pavement
    by_axle = [
        season.step_responses(ts, positions, radius_derivative=radius_derivative)
        for ts in tire_sets
    ]
    bottom = pavement.point_index("asphalt_bottom").ravel()
    n_points = season.nodes()["x"].size
    ten = [_concatenated([s[c] for c in TENSILE_COMPONENTS]) for s in by_axle]
    top = MovingPassOperator.build(
        ten, offsets, spacing, ranges, np.concatenate([bottom, bottom + n_points])
    )
    vertical_points = np.concatenate(
        [pavement.point_index("layer_mid"), pavement.point_index("subgrade_top")], axis=1
    ).ravel()
    ver = [s["strain_zz"] for s in by_axle]
    down = MovingPassOperator.build(ver, offsets, spacing, ranges, vertical_points)
    return top, down if radius_derivative else down.negated()


@dataclass
class FlexiblePipeline:
    """Everything of a flexible run that does not depend on the truck's forces."""

    setup: FlexibleSetup
    profile: object
    vehicle: object
    simulator: object
    groups: object
    passes: np.ndarray
    stations: np.ndarray
    tensile: list[MovingPassOperator]  # one per period (season, wander point)
    vertical: list[MovingPassOperator]  # one per period (negated: compression)
    inputs: LifeInputs
    spacing: float
    #: the largest tire circle's radius (m), for the fatigue law's loading time
    loading_radius: float
    timings: dict = field(default_factory=dict)
    #: provenance written into the results (the scenario as TOML, its key)
    attrs: dict = field(default_factory=dict)
    #: each axle's tire set and the load positions of the step responses
    tire_sets: list = field(default_factory=list)
    positions: np.ndarray | None = None
    #: the wander points' wheel paths (m) and weights (:meth:`FlexibleSetup.wander`)
    wander_offsets: np.ndarray | None = None
    wander_weights: np.ndarray | None = None
    _radius: list | None = field(default=None, repr=False)

    @classmethod
    def build(
        cls, setup: FlexibleSetup, vehicle, profile, simulator, say=lambda m: None, attrs=None
    ):
        """From the setup, the truck, the profile and its :class:`vehicles.Simulator`;
        ``attrs``: the provenance the results carry."""
        attrs = dict(attrs or {})
        from coupling.shared.repetitions import passes_per_year, repetition_groups

        t = time.perf_counter()
        pv = setup.pavement
        spacing = float(simulator.distance[1] - simulator.distance[0])
        offsets = np.asarray(vehicle.axle_offsets, float)
        groups = repetition_groups(
            vehicle.axle_names,
            vehicle.model.tire_groups,
            offsets,
            mode=setup.repetitions,
            group_spacing=setup.group_spacing,
        )
        ranges = None if setup.repetitions == "vehicle" else groups.ranges
        positions = np.arange(-setup.reach, setup.reach + spacing / 2, spacing)
        tire_sets = axle_tire_sets(vehicle, pv)
        wander_offsets, wander_weights = setup.wander()
        tensile, vertical = [], []
        for k, temperature in enumerate(setup.temperatures):
            say(f"flexible step responses, season {k + 1}/{len(setup.temperatures)}")
            for y in wander_offsets:
                sets = shifted_tire_sets(tire_sets, y, pv.wheel_path_offset)
                top, bottom = season_operators(
                    pv, temperature, sets, positions, offsets, spacing, ranges
                )
                tensile.append(top)
                vertical.append(bottom)
        probe = AxleForces(
            simulator.distance,
            np.zeros((offsets.size, simulator.distance.size)),
            offsets,
            np.ones(offsets.size),
        )
        road = np.arange(
            simulator.distance[0] + setup.transient, simulator.distance[-1], setup.station_spacing
        )
        stations = tensile[0].stations(probe, road)
        passes = passes_per_year(setup.vehicles_per_day, setup.growth_rate, setup.years)
        inputs = LifeInputs(
            passes=passes,
            shares=np.outer(np.asarray(setup.shares, float), wander_weights).ravel(),
            asphalt_moduli=np.zeros(len(tensile)),  # per period, at the speed, below
            thickness=rutting_thickness(pv.system, pv.subgrade_depth),
            asphalt_thickness=float(pv.system.thickness[0]),
            laws=setup.laws,
        )
        pipe = cls(
            setup, profile, vehicle, simulator, groups, passes, stations, tensile, vertical,
            inputs, spacing, max(pv.contact_radius(ts) for ts in tire_sets), attrs=attrs,
            tire_sets=tire_sets, positions=positions, wander_offsets=wander_offsets,
            wander_weights=wander_weights,
        )  # fmt: skip
        pipe = replace(pipe, inputs=pipe.life_inputs(pipe.speed))  # the moduli at the speed
        pipe.timings["flexible responses"] = time.perf_counter() - t
        return pipe

    # ------------------------------------------------------------------ stages
    @property
    def speed(self) -> float:
        return float(self.simulator.values()[self.simulator.index("speed")])

    @property
    def loading_axle(self) -> int:
        """The axle whose tire circle is the largest (:attr:`loading_radius`)."""
        radii = [self.setup.pavement.contact_radius(ts) for ts in self.tire_sets]
        return int(np.argmax(radii))

    def _loading_time(self, speed: float) -> tuple[float, float]:
        """Loading time (s) of the fatigue law's asphalt modulus, and d/d speed."""
        from pavement.flexible.seasons import loading_time, loading_time_slope

        if self.setup.fatigue_loading_time is not None:
            return self.setup.fatigue_loading_time, 0.0
        args = (speed, float(self.setup.pavement.system.thickness[0]), self.loading_radius)
        return loading_time(*args), loading_time_slope(*args)

    def asphalt_moduli(self, speed: float, *, radius_slope=False):
        """The seasons' asphalt moduli (Pa) at the fatigue loading time for ``speed``
        (m/s), and their derivative in the speed (Pa s/m); with ``radius_slope`` also
        their derivative in :attr:`loading_radius` (Pa/m; the loading time is
        ``2 (a + h) / v``)."""
        from pavement.flexible.seasons import seasonal_moduli, seasonal_moduli_slope

        pv = self.setup.pavement
        temps = self.setup.temperatures
        zero = np.zeros(len(temps))
        if pv.asphalt is None:
            e = np.full(len(temps), float(pv.system.modulus[pv.asphalt_layers[0]]))
            return (e, zero, zero) if radius_slope else (e, zero)
        t, dt_dv = self._loading_time(speed)
        e = seasonal_moduli(pv.asphalt, temps, t)
        slope = zero if dt_dv == 0.0 else seasonal_moduli_slope(pv.asphalt, temps, t)
        if not radius_slope:
            return e, slope * dt_dv
        return e, slope * dt_dv, slope * (2.0 / speed if dt_dv != 0.0 else 0.0)

    @property
    def n_wander(self) -> int:
        """The number of wander points (1 without wander)."""
        return 1 if self.wander_offsets is None else int(self.wander_offsets.size)

    def per_period(self, by_season) -> np.ndarray:
        """A per-season array repeated for each wander point: the life's periods
        (season-major, wander point minor)."""
        return np.repeat(np.asarray(by_season, float), self.n_wander, axis=0)

    def by_season(self, by_period) -> np.ndarray:
        """The weighted sum over the wander points of a per-period array
        (n_seasons * n_wander, ...) -> (n_seasons, ...); one point gives it unchanged."""
        from coupling.shared.wander import weighted_sum

        x = np.asarray(by_period, float)
        x = x.reshape(-1, self.n_wander, *x.shape[1:])
        if self.n_wander == 1:
            return x[:, 0]
        return weighted_sum(self.wander_weights, [x[:, k] for k in range(self.n_wander)])

    def life_inputs(self, speed: float) -> LifeInputs:
        """The life's inputs with the asphalt moduli at ``speed`` (per period)."""
        moduli = self.per_period(self.asphalt_moduli(speed)[0])
        return LifeInputs(**{**vars(self.inputs), "asphalt_moduli": moduli})

    def time_step(self, speed: float | None = None) -> float:
        """Duration (s) of one force station: ``spacing / speed``."""
        return self.spacing / (self.speed if speed is None else speed)

    def forces(self, **overrides) -> AxleForces:
        """The truck's tire forces over the profile (IDAS)."""
        t = time.perf_counter()
        out = AxleForces.from_simulation(self.simulator.run(**overrides))
        self.timings["truck forces"] = time.perf_counter() - t
        return out

    def peaks(self, forces: AxleForces, dt: float | None = None, *, return_index=False):
        """Pass peaks of every period (season, wander point): ``tensile`` (n_periods,
        n_groups, n_stations, n_tensile) and ``vertical`` (n_periods, n_groups,
        n_stations, n_lateral, n_sublayers + 1); with ``return_index`` also the peaks'
        steps of each."""
        dt = self.time_step() if dt is None else dt
        n_lat = self.setup.pavement.lateral.size
        ten, ver, it, iv = [], [], [], []
        made: list = []  # (u, steered forces): interpolated once per grid of steer positions

        def steered(op):
            for u, f in made:
                if u is op.u or np.array_equal(u, op.u):
                    return f
            made.append((op.u, op.steered(forces, self.stations)))
            return made[-1][1]

        for top, bottom in zip(self.tensile, self.vertical, strict=True):
            a, ia = top.pass_maximum(
                forces, self.stations, dt, return_index=True, steered=steered(top)
            )
            b, ib = bottom.pass_maximum(
                forces, self.stations, dt, return_index=True, steered=steered(bottom)
            )
            ten.append(a)
            ver.append(b.reshape(*b.shape[:2], n_lat, -1))
            it.append(ia)
            iv.append(ib)
        ten, ver = np.stack(ten), np.stack(ver)
        return (ten, ver, it, iv) if return_index else (ten, ver)

    def radius_operators(self) -> list[tuple[MovingPassOperator, MovingPassOperator]]:
        """Per period (season, wander point) the operators of the step responses'
        derivatives in each axle's tire radius (:func:`season_operators`), made on first
        use."""
        if self._radius is None:
            offsets = np.asarray(self.vehicle.axle_offsets, float)
            ranges = self.tensile[0].groups
            pv = self.setup.pavement
            wander = self.setup.wander()[0] if self.wander_offsets is None else self.wander_offsets
            self._radius = [
                season_operators(
                    pv, t, shifted_tire_sets(self.tire_sets, y, pv.wheel_path_offset),
                    self.positions, offsets, self.spacing, ranges, radius_derivative=True,
                )
                for t in self.setup.temperatures
                for y in wander
            ]  # fmt: skip
        return self._radius

    def peaks_vjp(
        self, forces: AxleForces, dt: float, index, tensile_bar, vertical_bar, radius=False
    ):
        """Vector-Jacobian product of :meth:`peaks`: ``(ForceCotangent, dt_bar)``; with
        ``radius`` also the derivative with respect to each axle's tire radius (per m)."""
        it, iv = index
        total, dt_bar = None, 0.0
        radius_bar = np.zeros(np.asarray(self.vehicle.axle_offsets).size)
        derivative = self.radius_operators() if radius else [(None, None)] * len(self.tensile)
        for s, (top, bottom) in enumerate(zip(self.tensile, self.vertical, strict=True)):
            vb = np.asarray(vertical_bar[s]).reshape(*vertical_bar.shape[1:3], -1)
            pairs = ((top, it[s], tensile_bar[s], derivative[s][0]),
                     (bottom, iv[s], vb, derivative[s][1]))  # fmt: skip
            for op, idx, bar, d_op in pairs:
                if not np.any(bar):
                    continue
                out = op.pass_maximum_vjp(forces, self.stations, dt, idx, bar, d_op)
                cot, d = out[0], out[1]
                if radius:
                    radius_bar += out[2]
                dt_bar += d
                if total is None:
                    total = cot
                else:
                    total.force += cot.force
                    total.offsets += cot.offsets
        return (total, dt_bar, radius_bar) if radius else (total, dt_bar)

    def service_life(self, forces: AxleForces) -> dict:
        """``{case: results}`` of :func:`coupling.flexible.life.service_life` for the
        moving dynamic load and the moving constant load, with the mean peak strains."""
        out = {}
        for case, f in zip(CASES, (forces, forces.as_static()), strict=True):
            ten, ver = self.peaks(f)
            res = flexible_life.service_life(ten, ver, self.inputs)
            res["tensile_strain"] = self.by_season(ten.mean(axis=2))
            res["vertical_strain"] = self.by_season(ver.mean(axis=2))
            out[case] = res
        return out

    def evaluate(self, forces: AxleForces, say=lambda m: None) -> xr.Dataset:
        """Peaks and service life of both load cases as a labelled Dataset."""
        t = time.perf_counter()
        say(f"flexible passes and service life, {self.setup.years} years")
        lives = self.service_life(forces)
        ds = build_dataset(self, lives, forces)
        ds.attrs.update(self.attrs)
        self.timings["pass and life"] = time.perf_counter() - t
        return ds


def build_dataset(pipe: FlexiblePipeline, lives: dict, forces: AxleForces) -> xr.Dataset:
    """The flexible results with units in attributes."""
    pv = pipe.setup.pavement

    def stack(key):
        return np.stack([lives[c][key] for c in CASES])

    n_sub = pipe.inputs.thickness.size
    lateral_of_bottom = np.tile(pv.lateral, len(TENSILE_COMPONENTS))
    component = np.repeat(TENSILE_COMPONENTS, pv.lateral.size)
    sublayers = list(layer_names(n_sub, pv.asphalt_layers))  # asphalt, base, ..., subgrade
    data = {
        "fatigue_damage": (("case", "year"), stack("fatigue_damage"), "1",
                           "Miner fatigue damage at the critical point of the asphalt bottom"),
        "alligator_cracking": (("case", "year"), stack("alligator_cracking"), "percent",
                               "bottom-up alligator cracking, percent of the lane area"),
        "subgrade_damage": (("case", "year"), stack("subgrade_damage"), "1",
                            "Miner damage by the subgrade-strain criterion"),
        "rut_depth": (("case", "year"), stack("rut_depth"), "m",
                      "rut depth (VESYS), deepest lateral position"),
        "rut_by_layer": (("case", "year", "sublayer"), stack("rut_by_layer"), "m",
                         "rut depth contributed by each layer"),
        "psi": (("case", "year"), stack("psi"), "1", "present serviceability index (AASHO)"),
        "fatigue_damage_by_point": (("case", "year", "tensile_point"),
                                    stack("fatigue_damage_by_point"), "1",
                                    "Miner fatigue damage at each asphalt-bottom point"),
        "tensile_strain": (("case", "season", "group", "tensile_point"), stack("tensile_strain"),
                           "1", "mean pass peak of the horizontal tensile strain "
                           "(weighted over the wander points)"),
        "vertical_strain": (("case", "season", "group", "lateral", "depth"),
                            stack("vertical_strain"), "1",
                            "mean pass peak of the compressive vertical strain "
                            "(weighted over the wander points)"),
        "passes": (("year",), pipe.passes, "1", "vehicle passes"),
        "asphalt_modulus": (("season",), pipe.inputs.asphalt_moduli[:: pipe.n_wander], "Pa",
                            "asphalt modulus at the fatigue loading time"),
    }  # fmt: skip
    ds = xr.Dataset(
        {k: (dims, v, {"units": u, "long_name": n}) for k, (dims, v, u, n) in data.items()},
        coords={
            "case": list(CASES),
            "year": ("year", np.arange(1, pipe.setup.years + 1), {"units": "year"}),
            "season": np.arange(1, len(pipe.setup.temperatures) + 1),
            "temperature": ("season", np.asarray(pipe.setup.temperatures), {"units": "K"}),
            "group": list(pipe.groups.names),
            "tensile_point": np.arange(lateral_of_bottom.size),
            "tensile_component": ("tensile_point", list(component)),
            "tensile_y": ("tensile_point", lateral_of_bottom, {"units": "m"}),
            "lateral": ("lateral", pv.lateral, {"units": "m", "long_name": "from the outer edge"}),
            "depth": ("depth", [*sublayers[:-1], "subgrade mid", "subgrade top"]),
            "sublayer": sublayers,
        },
        attrs={"pavement_type": "flexible", "stations": pipe.stations.size},
    )
    if pipe.n_wander > 1:
        ds = ds.assign(
            wander_weight=(("wander",), pipe.wander_weights,
                           {"units": "1", "long_name": "share of passes"}),
        ).assign_coords(
            wander_offset=("wander", pipe.wander_offsets,
                           {"units": "m", "long_name": "wheel path (outer dual centre) from "
                            "the outer edge"}),
        )  # fmt: skip
    return ds


def summary(ds: xr.Dataset) -> dict:
    """Headline numbers of a flexible run (:func:`coupling.flexible.summary.summary`)."""
    from coupling.flexible.summary import summary as flexible_summary

    return flexible_summary(ds)
