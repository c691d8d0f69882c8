"""The joints of a row of slabs: their coupling operator and the joint stiffness that
gives a stated load transfer efficiency (LTE) on the FE model.

A mixin of :class:`pavement.rigid.slab.SlabModel`: it uses the model's edge flexibility
(``F_edge``), edge energy matrix (``Me``), edge map (``Z``, ``edge``), plate and
foundation.
"""

from __future__ import annotations

import numpy as np
import scipy.optimize as so
import scipy.sparse as sp

from dynapave.errors import ScenarioError

from .blas_threads import one_blas_thread

#: Falling-weight-deflectometer-like load used to define the LTE: a 0.30 m diameter plate,
#: here as a square of equal area, with one side on the joint, centred across the slab.
LTE_PLATE_AREA = np.pi * 0.15**2


class SlabJoints:
    """Joint springs between neighbouring slabs (a mixin of the slab model)."""

    def _joint_matrix(self):
        """Joint energy matrix per unit stiffness on the stacked interface vector."""
        n2 = 2 * self.plate.ny
        ns = self.n_slabs
        P = np.zeros((ns * 2 * n2, ns * 2 * n2))
        for j in range(ns - 1):
            a = slice(j * 2 * n2 + n2, (j + 1) * 2 * n2)  # right edge of slab j
            b = slice((j + 1) * 2 * n2, (j + 1) * 2 * n2 + n2)  # left edge of slab j+1
            P[a, a] += self.Me
            P[b, b] += self.Me
            P[a, b] -= self.Me
            P[b, a] -= self.Me
        return P

    def _coupling_operator(self, kj):
        """(I + F P)^-1 for the interface values, and kj P."""
        ns = self.n_slabs
        F = np.kron(np.eye(ns), self.F_edge)
        P = kj * self._joint_matrix()
        A = np.eye(F.shape[0]) + F @ P
        return np.linalg.inv(A), P

    def load_transfer_efficiency(self, joint_stiffness):
        """Deflection LTE (a fraction) of the first joint for a joint stiffness (N/m per m).

        Load: a square plate of area ``LTE_PLATE_AREA`` on the slab before the joint, one
        side on the joint, centred on the node row nearest mid-width; LTE = w(unloaded joint
        edge) / w(loaded joint edge) on that row (0 for ``joint_stiffness = 0``).
        """
        if self.n_slabs < 2:
            raise ScenarioError("load transfer needs n_slabs >= 3")
        loads, iy = self._lte_load()
        with one_blas_thread():
            w_unloaded, w_loaded = self._joint_deflections(loads, iy, joint_stiffness)
        return w_unloaded / w_loaded

    def _lte_load(self):
        pl = self.plate
        iy = int(np.argmin(np.abs(pl.ys - self.lane_width / 2)))
        c = np.sqrt(LTE_PLATE_AREA)
        yc = pl.ys[iy]
        L = self.joint_spacing
        rect = [[L - c, L, yc - c / 2, yc + c / 2, 1.0, 0]]
        loads = [sp.csc_matrix((pl.ndofs, 1)) for _ in range(self.n_slabs)]
        loads[self.n_slabs // 2 - 1] = pl.rectangle_loads(rect, ncols=1)
        return loads, iy

    def _joint_deflections(self, loads, iy, kj):
        """(unloaded, loaded) joint edge deflection on node row ``iy`` of the first joint."""
        F = np.kron(np.eye(self.n_slabs), self.F_edge)
        t0 = np.vstack([np.asarray(self.Z.T @ f) for f in loads])
        t = np.linalg.solve(np.eye(F.shape[0]) + kj * (F @ self._joint_matrix()), t0)
        ne, n2 = len(self.edge), 2 * self.plate.ny
        j = self.n_slabs // 2 - 1
        w_loaded = t[j * ne + n2 + iy, 0]
        w_unloaded = t[(j + 1) * ne + iy, 0]
        return w_unloaded, w_loaded

    def _calibrate(self, lte):
        """Joint stiffness (N/m per m) giving the requested LTE (fraction) on this FE model.

        LTE 0 is a free edge: stiffness 0. Otherwise the stiffness is found on a log scale
        between 1e-6 and 1e6 times Ioannides' k l; the residual is in percent points.
        """
        if self.n_slabs < 2 or lte == 0.0:
            return 0.0
        scale = self.foundation_k * self.radius_of_relative_stiffness  # Ioannides' k l
        loads, iy = self._lte_load()
        target = 100.0 * lte

        def resid(log_kj):
            w_unloaded, w_loaded = self._joint_deflections(loads, iy, scale * 10.0**log_kj)
            return 100.0 * w_unloaded / w_loaded - target

        lo, hi = -6.0, 6.0
        if resid(lo) > 0:
            return scale * 10.0**lo
        if resid(hi) < 0:
            return scale * 10.0**hi
        return scale * 10.0 ** so.brentq(resid, lo, hi, xtol=1e-10, rtol=1e-12)
