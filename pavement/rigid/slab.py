"""Jointed rigid pavement: a row of Kirchhoff slabs on a Winkler foundation.

``SlabModel`` meshes ``n_slabs`` identical slabs (default 3; the middle one is analysed)
separately with scikit-fem BFS elements (:mod:`pavement.rigid.slab_fe`), couples neighbours
by line springs across the transverse joints (shear only: the jump of w is resisted with a
stiffness per unit joint length, N/m per m; slopes are free), and returns influence
functions of axle loads (tire patches: :mod:`pavement.rigid.tire_patches`) and the
thermal-curling stress field as xarray Datasets, cached on disk
(:mod:`pavement.rigid.cache`).

Solution method (exact, no approximation beyond the FE discretisation): the slabs are
identical, so one slab stiffness is factorised once (block tridiagonal Cholesky). The joint
springs only touch the slab edge dofs; the coupled solution is the uncoupled one corrected
through a small dense system on the edge dofs (static condensation / Woodbury identity).
The same small system gives the load transfer efficiency for any joint stiffness, which is
how an LTE is calibrated to a stiffness. LTE 0 is a free edge: no joint spring at all.

Coordinates: road position x along travel with 0 at the approach joint of the analysed
slab (the slab spans 0 <= x <= L, the previous one -L <= x <= 0), y across from the outer
longitudinal edge (0 <= y <= lane width). Deflection positive downward, stresses at the
bottom fibre, tension positive; the top fibre stress is minus the bottom one (Kirchhoff
plate, no membrane force). Self weight adds only a uniform settlement rho g h / k of a slab
on a full-contact Winkler foundation (no bending), so it is left out of the stresses there;
the tensionless foundation (:mod:`pavement.rigid.contact_states`) applies it.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import time

import numpy as np
import scipy.sparse as sp
import xarray as xr

from dynapave.errors import ScenarioError
from dynapave.units import to_si

from ..parameters import PARAMETERS, positive
from . import tire_patches, westergaard
from .blas_threads import one_blas_thread
from .cache import cached
from .slab_fe import (
    BlockTridiagonalCholesky,
    PlateFE,
    bending_stresses,
    max_principal,
)
from .slab_joints import LTE_PLATE_AREA, SlabJoints  # noqa: F401

#: Default load transfer efficiency (deflection ratio unloaded / loaded side, a fraction).
#: Typical field values: well doweled joints 0.85-0.95, undoweled (aggregate interlock)
#: joints 0.3-0.7 and falling with traffic. These are the usual ranges quoted in pavement
#: texts (e.g. Huang, Pavement Analysis and Design, 2nd ed., 2004); not from the paper.
#: The undoweled default is the pavement parameter table's (``joint_lte``).
DEFAULT_LTE_DOWELED = 0.9
DEFAULT_LTE_UNDOWELED = PARAMETERS["joint_lte"].default

#: Default element size (m). Peak bottom stress under a dual axle mid-slab (10 in slab, 100 psi
#: PCA patches): 11.68, 11.44, 11.19, 11.23 Pa/N at h = 0.14, 0.10, 0.07, 0.05 m, i.e. within
#: about 2 % of the finest mesh (node sampling of the peak is not monotone); deflection 0.03 %.
DEFAULT_ELEMENT_SIZE = 0.1

#: Plan dimensions of the slab. Their rows' upper bounds are the design range of a traffic
#: lane; the plate model holds for any size (it is checked against closed forms on strips
#: 14 m wide), so only the lower bounds apply here.
PLAN_DIMENSIONS = ("joint_spacing", "lane_width")

#: Foundation models: springs in tension and compression, or in compression only.
FOUNDATIONS = ("full_contact", "tensionless")

_CACHE_VERSION = "slab-3"  # slab-3: joint LTE as a fraction in the key and attributes


def _input(name, value):
    """A model input checked against its row of the pavement parameter table (SI float);
    ``None`` takes the row's default."""
    row = PARAMETERS[name]
    if value is None:
        return row.default
    if name in PLAN_DIMENSIONS:
        row = dataclasses.replace(row, hi=None)
    return row.convert(value, name)


class SlabModel(SlabJoints):
    """A row of identical jointed concrete slabs on a Winkler foundation.

    Values are SI floats, pint quantities or strings with units (``"9 in"``), checked
    against the rows of :data:`pavement.parameters.PARAMETERS` of the same name;
    ``None`` takes the row's default (the paper's base case). The finite-element model
    is built on first use (a model whose influence functions are all in the disk cache
    costs nothing). The linear results (:meth:`axle_influence`, :meth:`thermal_stress`)
    are the full-contact ones for either foundation.

    Parameters
    ----------
    joint_spacing : float, str or None
        m, the slab length.
    lane_width : float, str or None
        m, the slab width.
    thickness : float, str or None
        m.
    elastic_modulus : float, str or None
        Pa, the concrete's modulus.
    poisson_ratio : float or None
        -, 0 < nu < 0.5.
    foundation_k : float, str or None
        Pa/m, the Winkler modulus.
    modulus_of_rupture : float, str or None
        Pa.
    density : float or str
        kg/m^3, the self weight (a uniform settlement only).
    joint_lte : float or None
        -, the joints' load transfer efficiency, 0 <= LTE < 1 (0: a free edge, no
        joint spring). Give it or ``joint_stiffness``, not both; neither:
        ``DEFAULT_LTE_DOWELED`` if ``doweled``, else ``DEFAULT_LTE_UNDOWELED`` (the
        table's default, 0.5).
    joint_stiffness : float, str or None
        N/m per m of joint (N/m^2), >= 0.
    doweled : bool
        Doweled joints (the default LTE above).
    thermal_expansion : float, str or None
        1/K.
    n_slabs : int
        Odd >= 1; the middle slab is analysed.
    element_size : float, str or None
        m, default ``DEFAULT_ELEMENT_SIZE``; at most a quarter of the slab's length
        and width.
    foundation : {"full_contact", "tensionless"}
        ``"full_contact"`` (the springs also pull) or ``"tensionless"`` (compression
        only, with the self weight ``unit_weight`` always applied,
        :mod:`pavement.rigid.contact_states`).
    unit_weight : float, str or None
        N/m^3, the concrete's unit weight: the self weight the tensionless foundation
        always applies.

    Raises
    ------
    ScenarioError
        A value out of its range (named with its value and the valid range), an even
        ``n_slabs``, an unknown ``foundation``, an ``element_size`` too coarse for the
        slab, or both ``joint_lte`` and ``joint_stiffness``.

    Examples
    --------
    >>> from dynapave import SlabModel
    >>> slab = SlabModel(joint_spacing="15 ft", thickness="9 in")
    >>> slab.thickness, slab.n_slabs  # m, slabs
    (0.2286, 3)
    >>> SlabModel(n_slabs=2)
    Traceback (most recent call last):
    ...
    dynapave.errors.ScenarioError: n_slabs = 2: must be an odd integer >= 1
    """

    def __init__(
        self,
        joint_spacing=None,
        lane_width=None,
        thickness=None,
        elastic_modulus=None,
        poisson_ratio=None,
        foundation_k=None,
        modulus_of_rupture=None,
        density="150 lb/ft^3",
        joint_lte=None,
        joint_stiffness=None,
        doweled=False,
        thermal_expansion=None,
        n_slabs=3,
        element_size=None,
        foundation="full_contact",
        unit_weight=None,
    ):
        self.joint_spacing = _input("joint_spacing", joint_spacing)
        self.lane_width = _input("lane_width", lane_width)
        self.thickness = _input("thickness", thickness)
        self.elastic_modulus = _input("elastic_modulus", elastic_modulus)
        self.foundation_k = _input("foundation_k", foundation_k)
        self.modulus_of_rupture = _input("modulus_of_rupture", modulus_of_rupture)
        self.density = positive(density, "kg/m^3", "density")
        self.thermal_expansion = _input("thermal_expansion", thermal_expansion)
        self.poisson_ratio = _input("poisson_ratio", poisson_ratio)
        if foundation not in FOUNDATIONS:
            raise ScenarioError(f"foundation = {foundation!r}: must be one of {FOUNDATIONS}")
        self.foundation = foundation
        self.unit_weight = _input("unit_weight", unit_weight)
        if int(n_slabs) != n_slabs or n_slabs < 1 or n_slabs % 2 == 0:
            raise ScenarioError(f"n_slabs = {n_slabs!r}: must be an odd integer >= 1")
        self.n_slabs = int(n_slabs)
        if element_size is None:
            element_size = DEFAULT_ELEMENT_SIZE
        self.element_size = positive(element_size, "m", "element_size")
        if self.element_size > min(self.joint_spacing, self.lane_width) / 4:
            raise ScenarioError(
                f"element_size = {element_size!r}: must be at most a quarter of the slab "
                f"dimensions ({min(self.joint_spacing, self.lane_width) / 4:.3g} m)"
            )
        if joint_lte is not None and joint_stiffness is not None:
            raise ScenarioError("give joint_lte or joint_stiffness, not both")
        if joint_stiffness is not None:
            kj = to_si(joint_stiffness, "N/m^2", "joint_stiffness")
            if not np.isfinite(kj) or kj < 0:
                raise ScenarioError(
                    f"joint_stiffness = {joint_stiffness!r}: must be >= 0 N/m per m of joint"
                )
            self._lte_requested = None
        else:
            if joint_lte is None:
                joint_lte = DEFAULT_LTE_DOWELED if doweled else DEFAULT_LTE_UNDOWELED
            self._lte_requested = _input("joint_lte", joint_lte)
            kj = None
        self.doweled = bool(doweled)
        self.radius_of_relative_stiffness = westergaard.radius_of_relative_stiffness(
            self.elastic_modulus, self.thickness, self.poisson_ratio, self.foundation_k
        )
        self._joint_stiffness_given = kj
        self._building = False

    # The FE model (assembly, factorisation, joint calibration) is built on first use,
    # so that a model whose influence functions are all in the disk cache costs nothing.
    _LAZY = frozenset(
        {
            "plate",
            "slab_stiffness",
            "ops",
            "factor",
            "edge",
            "Z",
            "F_edge",
            "Me",
            "_coupled",
            "joint_stiffness",
            "timings",
        }
    )

    def __getattr__(self, name):
        if name in SlabModel._LAZY and not self.__dict__.get("_building", True):
            self._building = True
            try:
                with one_blas_thread():
                    self._build_and_couple()
            finally:
                self._building = False
            return self.__dict__[name]
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    def _build_and_couple(self):
        """The FE model, the joint stiffness (calibrated to the LTE unless given) and the
        joints' coupling operator."""
        self._build()
        t0 = time.perf_counter()
        kj = self._joint_stiffness_given
        self.joint_stiffness = kj if kj is not None else self._calibrate(self._lte_requested)
        self._coupled = self._coupling_operator(self.joint_stiffness)
        self.timings["joint_calibration"] = time.perf_counter() - t0

    # ------------------------------------------------------------------ building
    def _grid(self):
        """Node coordinates of the tensor mesh of one slab along x and y (m)."""
        L, W, h = self.joint_spacing, self.lane_width, self.element_size
        xs = np.linspace(0.0, L, int(np.ceil(L / h - 1e-9)) + 1)
        ys = np.linspace(0.0, W, int(np.ceil(W / h - 1e-9)) + 1)
        return xs, ys

    def node_coordinates(self) -> tuple[np.ndarray, np.ndarray]:
        """(x, y) of the analysed slab's nodes (m), in the order of the results' ``node``
        dimension (column by column: x outer, y inner); no FE build needed."""
        X, Y = np.meshgrid(*self._grid(), indexing="ij")
        return X.ravel(), Y.ravel()

    def _build(self):
        clock = time.perf_counter()
        self.timings = {}

        def lap(stage):
            nonlocal clock
            now = time.perf_counter()
            self.timings[stage] = now - clock
            clock = now

        xs, ys = self._grid()
        self.plate = pl = PlateFE(
            xs,
            ys,
            thickness=self.thickness,
            elastic_modulus=self.elastic_modulus,
            poisson_ratio=self.poisson_ratio,
            foundation_k=self.foundation_k,
        )
        self.slab_stiffness = pl.stiffness()
        self.ops = pl.nodal_operators()
        lap("assembly")
        self.factor = BlockTridiagonalCholesky(self.slab_stiffness, pl.block_size)
        lap("factorisation")
        wl, sl = pl.edge_dofs("left")
        wr, sr = pl.edge_dofs("right")
        self.edge = np.concatenate([wl, sl, wr, sr])  # 4 ny interface dofs per slab
        ne = len(self.edge)
        E = sp.csc_matrix((np.ones(ne), (self.edge, np.arange(ne))), shape=(pl.ndofs, ne))
        self.Z = self.factor.solve(E)  # K_s^-1 restricted to edge columns (ndofs, 4 ny)
        self.F_edge = self.Z[self.edge]  # slab edge flexibility (4 ny, 4 ny)
        self.Me = pl.edge_mass().toarray()  # (2 ny, 2 ny), dofs (w, w_y)
        lap("edge_flexibility")

    def _solve_row(self, loads, coupled=None):
        """Middle-slab dof solution for loads given per slab: list of (ndofs, m) matrices."""
        Ainv, P = coupled if coupled is not None else self._coupled
        mid = self.n_slabs // 2
        t0 = np.vstack([np.asarray(self.Z.T @ f) for f in loads])  # uncoupled edge values
        t = Ainv @ t0
        g = (P @ t)[mid * len(self.edge) : (mid + 1) * len(self.edge)]
        fm = sp.csc_matrix(loads[mid])
        u0 = np.zeros((fm.shape[0], fm.shape[1]))
        on = np.flatnonzero(np.diff(fm.indptr))  # loads that touch the analysed slab
        if len(on):
            u0[:, on] = self.factor.solve(fm[:, on])
        return u0 - self.Z @ g, t

    # ----------------------------------------------------------------- responses
    def _responses(self, U):
        """Response arrays at the middle slab's nodes from its dof solution U (ndofs, m)."""
        Wop, Hxx, Hyy, Hxy = self.ops
        w = Wop @ U
        sxx, syy, sxy = bending_stresses(
            Hxx @ U,
            Hyy @ U,
            Hxy @ U,
            E=self.elastic_modulus,
            h=self.thickness,
            nu=self.poisson_ratio,
        )
        return w, sxx, syy, sxy

    def _node_coords(self):
        x, y = self.node_coordinates()  # the plate's node_x, node_y (no FE build needed)
        return {
            "node": np.arange(x.size),
            "x": ("node", x, {"units": "m", "long_name": "along travel from joint"}),
            "y": ("node", y, {"units": "m", "long_name": "from the outer edge"}),
        }

    def tire_rectangles(self, positions, **axle):
        """Tire patches of a unit axle load at each position: array (n, 6) of rectangles.

        Keyword arguments and columns as :func:`pavement.rigid.tire_patches.tire_rectangles`
        (tires_per_side, tire_pressure, axle_load, wheel_path_offset (default 0.5 m: the
        outer tire edge about 18 in from the edge, a common mean wheel path), track,
        dual_spacing, patch), on this row of slabs.
        """
        return tire_patches.tire_rectangles(
            positions,
            lane_width=self.lane_width,
            joint_spacing=self.joint_spacing,
            n_slabs=self.n_slabs,
            element_size=self.element_size,
            **axle,
        )

    def rectangle_influence(self, rects, npos):
        """Middle-slab response arrays (w, sxx, syy, sxy), each (nnodes, npos), to rectangles."""
        half = self.n_slabs // 2
        loads = [
            self.plate.rectangle_loads(rects, ncols=npos, x_offset=(s - half) * self.joint_spacing)
            for s in range(self.n_slabs)
        ]
        with one_blas_thread():
            U, _ = self._solve_row(loads)
            return self._responses(U)

    def axle_influence(self, positions, *, cache_dir=None, **axle):
        """Influence functions of a unit axle load (1 N) at road ``positions`` (m).

        Keyword arguments as :meth:`tire_rectangles` (tires_per_side, tire_pressure,
        axle_load (sets the patch size only), wheel_path_offset, track, dual_spacing, patch).
        Returns an xarray Dataset, dims ("position", "node"): deflection (m/N),
        stress_bottom_xx, stress_bottom_yy, stress_bottom_xy, max_principal_bottom (Pa/N;
        the last one is not linear in the load). Top stresses are minus the bottom ones.
        Cached on disk (``cache_dir``; default :func:`pavement.rigid.cache.default_cache_dir`).
        """
        positions = np.atleast_1d(
            np.asarray(
                [to_si(p, "m", "positions") for p in np.ravel(np.asarray(positions, dtype=object))],
                dtype=float,
            )
        )
        rects = self.tire_rectangles(positions, **axle)
        key = self._cache_key("axle", positions=positions.tolist(), rects=rects.tolist())

        def compute():
            w, sxx, syy, sxy = self.rectangle_influence(rects, len(positions))
            ds = self._dataset(w.T, sxx.T, syy.T, sxy.T, dims=("position", "node"))
            ds = ds.assign_coords(
                position=("position", positions, {"units": "m", "long_name": "axle position"})
            )
            ds.attrs.update(
                self._attrs(), load="unit axle load (1 N)", **{k: str(v) for k, v in axle.items()}
            )
            return ds

        return cached(key, compute, cache_dir)

    def thermal_stress(self, gradient="1 degF/in", *, cache_dir=None):
        """Curling response to a linear temperature gradient (K/m, top warmer positive).

        Dataset dims ("node",): deflection (m, relative to the flat slab), stress_bottom_xx,
        stress_bottom_yy, stress_bottom_xy, max_principal_bottom (Pa). The stress is the
        plate stress of the solved curvature minus the restrained thermal part, so a free
        edge has zero normal stress; the loading moment is the plate form
        M_T = E alpha g h^3 / (12 (1 - nu)) (the paper's eq. 4 omits 1 - nu). Linear in the
        gradient (full contact with the foundation assumed; no lift-off).
        """
        g = to_si(gradient, "K/m", "gradient")
        key = self._cache_key("thermal", gradient=g)

        def compute():
            pl = self.plate
            f = sp.csc_matrix(pl.thermal_load(self.thermal_expansion * g)[:, None])
            with one_blas_thread():
                U, _ = self._solve_row([f] * self.n_slabs)
                w, sxx, syy, sxy = self._responses(U)
            free = (
                self.elastic_modulus
                * self.thermal_expansion
                * g
                * self.thickness
                / (2 * (1 - self.poisson_ratio))
            )
            ds = self._dataset(
                w[:, 0],
                sxx[:, 0] + free,
                syy[:, 0] + free,
                sxy[:, 0],
                dims=("node",),
                per_newton=False,
            )
            ds.attrs.update(self._attrs(), gradient_K_per_m=g)
            return ds

        return cached(key, compute, cache_dir)

    # ----------------------------------------------------------------- plumbing
    def _dataset(self, w, sxx, syy, sxy, *, dims, per_newton=True):
        su = "Pa/N" if per_newton else "Pa"
        wu = "m/N" if per_newton else "m"
        data = {
            "deflection": (dims, w, {"units": wu, "long_name": "deflection, downward"}),
            "stress_bottom_xx": (dims, sxx, {"units": su, "long_name": "bottom stress along x"}),
            "stress_bottom_yy": (dims, syy, {"units": su, "long_name": "bottom stress along y"}),
            "stress_bottom_xy": (dims, sxy, {"units": su, "long_name": "bottom shear stress"}),
            "max_principal_bottom": (
                dims,
                max_principal(sxx, syy, sxy),
                {"units": su, "long_name": "max principal bottom stress (single load only)"},
            ),
        }
        ds = xr.Dataset(data, coords=self._node_coords())
        for v in ds.data_vars:
            ds[v].attrs["note"] = "tension positive; top fibre stress = minus bottom"
        return ds

    def _input_attrs(self):
        """The model's defining inputs (the cache key; no FE build needed)."""
        return {
            "joint_spacing_m": self.joint_spacing,
            "lane_width_m": self.lane_width,
            "thickness_m": self.thickness,
            "elastic_modulus_Pa": self.elastic_modulus,
            "poisson_ratio": self.poisson_ratio,
            "foundation_k_Pa_per_m": self.foundation_k,
            "modulus_of_rupture_Pa": self.modulus_of_rupture,
            "joint_lte_requested": self._lte_requested,
            "joint_stiffness_given_N_per_m2": self._joint_stiffness_given,
            "radius_of_relative_stiffness_m": self.radius_of_relative_stiffness,
            "element_size_m": self.element_size,
            "n_slabs": self.n_slabs,
        }

    def _attrs(self):
        """Inputs plus the (calibrated) joint stiffness, for the results' attributes."""
        attrs = {k: v for k, v in self._input_attrs().items() if v is not None}
        attrs["joint_stiffness_N_per_m2"] = self.joint_stiffness
        return attrs

    def _cache_key(self, kind, **extra):
        data = {
            "version": _CACHE_VERSION,
            "kind": kind,
            "model": self._input_attrs(),
            "alpha": self.thermal_expansion,
            **extra,
        }
        return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()[:32]
