"""Finite elements of one rectangular Kirchhoff slab on a Winkler foundation (scikit-fem).

Conventions (SI): x, y in the plane (m), z and the deflection w positive downward (in the
direction of a tire load), load q (Pa) positive downward. The plate equation is
``D lap^2 w + k w = q`` with ``D = E h^3 / (12 (1 - nu^2))``. Bending stress at the bottom
fibre (tension positive)::

    sigma_xx = -E h / (2 (1 - nu^2)) (w_xx + nu w_yy) + sigma_free
    sigma_xy = -E h / (2 (1 + nu)) w_xy

and the top fibre stress is its negative. ``sigma_free`` is the thermal term (see
:meth:`PlateFE.thermal_load`). Element: Bogner-Fox-Schmit (``ElementQuadBFS``, bicubic,
C1 on rectangles) with dofs (w, w_x, w_y, w_xy) per node, on a tensor mesh.

Nodes and dofs are renumbered column by column (x outer, y inner), so that the stiffness of
a row of slabs is block tridiagonal with one block per column of nodes: see
:class:`BlockTridiagonalCholesky`.
"""

from __future__ import annotations

import itertools

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
from skfem import (
    Basis,
    BilinearForm,
    ElementLineHermite,
    ElementQuadBFS,
    LinearForm,
    MeshLine,
    MeshQuad,
)
from skfem.element.discrete_field import DiscreteField
from skfem.helpers import dd, ddot, trace

from dynapave.errors import SolverError

from .blas_threads import one_blas_thread

# 3-point Gauss-Legendre on [0, 1]: exact for the bicubic BFS basis on each piece.
_GX, _GW = np.polynomial.legendre.leggauss(3)
_GX, _GW = 0.5 * (_GX + 1.0), 0.5 * _GW


class ElementQuadBFSLocal(ElementQuadBFS):
    """``ElementQuadBFS`` with its power basis centred on each element's first vertex.

    scikit-fem's ``ElementGlobal`` builds the basis from monomials in global coordinates and
    inverts a Vandermonde matrix per element; for small elements far from the origin that
    loses all accuracy (seen: a 0.023 m element 5 m from the origin gave a 40 % wrong
    deflection). Shifting the monomials to each element's corner keeps it exact to roundoff;
    the dofs (w, w_x, w_y, w_xy) and the function space are unchanged.
    """

    def _origin(self, mesh, tind):
        return mesh.p[:, mesh.t[0, tind]]

    def gbasis(self, mapping, X, i, tind=None):
        if tind is None:
            tind = np.arange(mapping.mesh.t.shape[1])
        if self.V is None:
            self._pbasis_init(self.maxdeg, self.dim, self.derivatives, self.tensorial_basis)
            self.V = np.linalg.inv(self._eval_dofs(mapping.mesh))
        V = self.V[tind]
        x = mapping.F(X, tind=tind) - self._origin(mapping.mesh, tind)[:, :, None]
        U = [np.zeros((self.dim,) * k + x[0].shape) for k in range(self.derivatives + 1)]
        for k in range(self.derivatives + 1):
            for diff in itertools.product(*((list(range(self.dim)),) * k)):
                for itr in range(len(self._pbasis[()])):
                    U[k][diff] += V[:, itr, i][:, None] * self._pbasis[diff][itr](*x)
        return (DiscreteField(value=U[0], grad=U[1], hess=U[2]),)

    def _eval_dofs(self, mesh, tind=None):
        if tind is None:
            tind = np.arange(mesh.t.shape[1])
        N = len(self._pbasis[()])
        V = np.zeros((len(tind), N, N))
        o = self._origin(mesh, tind)
        w = {"v": np.array([mesh.p[:, mesh.t[c, tind]] - o for c in range(mesh.t.shape[0])])}
        for itr in range(N):
            F = {k: self._pbasis[k][itr] for k in self._pbasis}
            for jtr in range(N):
                V[:, jtr, itr] = self.gdof(F, w, jtr)
        return V


@BilinearForm
def plate_bending(u, v, w):
    """Kirchhoff bending: D [(1 - nu) dd(u) : dd(v) + nu lap(u) lap(v)]."""
    return w.D * ((1.0 - w.nu) * ddot(dd(u), dd(v)) + w.nu * trace(dd(u)) * trace(dd(v)))


@BilinearForm
def winkler(u, v, w):
    """Winkler (dense liquid) foundation: k u v."""
    return w.k * u * v


@LinearForm
def thermal_moment(v, w):
    """Restrained thermal curvature: M_T lap(v), M_T = D (1 + nu) alpha g."""
    return w.M_T * trace(dd(v))


@BilinearForm
def edge_mass(u, v, w):
    """Line spring energy density along a joint: u v (times the joint stiffness)."""
    return u * v


class PlateFE:
    """One rectangular plate [0, Lx] x [0, Ly] meshed with BFS elements on the grid xs x ys.

    Parameters are SI floats: thickness (m), elastic_modulus (Pa), poisson_ratio (-),
    foundation_k (Pa/m). ``xs`` and ``ys`` are increasing node coordinates (m).
    """

    def __init__(self, xs, ys, *, thickness, elastic_modulus, poisson_ratio, foundation_k):
        self.xs = np.asarray(xs, dtype=float)
        self.ys = np.asarray(ys, dtype=float)
        self.h, self.E, self.nu, self.k = thickness, elastic_modulus, poisson_ratio, foundation_k
        self.D = elastic_modulus * thickness**3 / (12.0 * (1.0 - poisson_ratio**2))
        self.mesh = MeshQuad.init_tensor(self.xs, self.ys)
        self.basis = Basis(self.mesh, ElementQuadBFSLocal(), intorder=6)
        nx, ny = len(self.xs), len(self.ys)
        self.nx, self.ny = nx, ny
        # node numbering column by column: node (ix, iy) -> ix * ny + iy
        p = self.mesh.p
        ix = np.searchsorted(self.xs, p[0])
        iy = np.searchsorted(self.ys, p[1])
        if not (np.allclose(self.xs[ix], p[0]) and np.allclose(self.ys[iy], p[1])):
            raise RuntimeError("mesh nodes are not on the tensor grid")
        self.node_order = ix * ny + iy  # skfem node -> column-major node index
        # perm[new dof] = skfem dof
        perm = np.empty(4 * nx * ny, dtype=np.int64)
        nd = self.basis.nodal_dofs  # (4, nnodes): w, w_x, w_y, w_xy
        for j in range(4):
            perm[4 * self.node_order + j] = nd[j]
        self.perm = perm
        self.ndofs = 4 * nx * ny
        self.block_size = 4 * ny
        X, Y = np.meshgrid(self.xs, self.ys, indexing="ij")
        self.node_x, self.node_y = X.ravel(), Y.ravel()

    # ----------------------------------------------------------------- matrices
    def _renumber(self, A):
        return A[self.perm][:, self.perm] if A.ndim == 2 else A[self.perm]

    def stiffness(self):
        """Bending plus Winkler stiffness (N/m, column-major dof order), CSR."""
        K = plate_bending.assemble(self.basis, D=self.D, nu=self.nu)
        K = K + winkler.assemble(self.basis, k=self.k)
        return sp.csr_matrix(K)[self.perm][:, self.perm]

    def thermal_load(self, gradient):
        """Load vector (N) of a linear temperature gradient g (K/m, top warmer positive).

        Free curvature kappa_T = alpha g (w downward, top warmer: edges curl down); the
        equivalent plate moment per unit length M_T = D (1 + nu) alpha g
        = E alpha g h^3 / (12 (1 - nu)). The paper's eq. 4 is the beam form E alpha g h^3 / 12
        (no 1 - nu); the plate form is used here. ``gradient`` here is alpha * g (1/m).
        """
        f = thermal_moment.assemble(self.basis, M_T=self.D * (1 + self.nu) * gradient)
        return f[self.perm]

    def edge_dofs(self, side):
        """(w dofs, w_y dofs) of the nodes on the edge x = 0 ("left") or x = Lx ("right")."""
        ix = 0 if side == "left" else self.nx - 1
        nodes = ix * self.ny + np.arange(self.ny)
        return 4 * nodes, 4 * nodes + 2

    def edge_mass(self):
        """Cubic Hermite mass matrix along an x = const edge, dofs (w, w_y) per node (m)."""
        b = Basis(MeshLine(self.ys), ElementLineHermite(), intorder=6)
        M = edge_mass.assemble(b).tocsr()
        # MeshLine node i is ys[i]; dofs: nodal_dofs[0] = w, nodal_dofs[1] = w_y
        order = np.argsort(b.mesh.p[0])
        idx = np.concatenate([b.nodal_dofs[0][order], b.nodal_dofs[1][order]])
        return M[idx][:, idx]

    # --------------------------------------------------------------------- loads
    def hermite_values(self, x, y):
        """Sparse operator (npoints, ndofs): w at points (x, y) (m) inside the plate.

        On a rectangle of a tensor mesh the BFS basis is the tensor product of 1D cubic
        Hermite functions: node value and slope at each end of the element.
        """
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        ix = np.clip(np.searchsorted(self.xs, x, side="right") - 1, 0, self.nx - 2)
        iy = np.clip(np.searchsorted(self.ys, y, side="right") - 1, 0, self.ny - 2)
        hx, hy = self.xs[ix + 1] - self.xs[ix], self.ys[iy + 1] - self.ys[iy]
        vx, sx = _hermite_1d((x - self.xs[ix]) / hx, hx)
        vy, sy = _hermite_1d((y - self.ys[iy]) / hy, hy)
        rows, cols, vals = [], [], []
        npts = len(x)
        for a in (0, 1):
            for b in (0, 1):
                node = (ix + a) * self.ny + iy + b
                for j, val in enumerate(
                    (vx[a] * vy[b], sx[a] * vy[b], vx[a] * sy[b], sx[a] * sy[b])
                ):
                    rows.append(np.arange(npts))
                    cols.append(4 * node + j)
                    vals.append(val)
        return sp.csr_matrix(
            (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
            shape=(npts, self.ndofs),
        )

    def rectangle_loads(self, rects, ncols=None, x_offset=0.0):
        """Load vectors (N) of uniform pressure rectangles, one column per group.

        ``rects`` is an array (n, 6) of (x0, x1, y0, y1, force, column): a rectangle of total
        force ``force`` (N) spread uniformly; x is in the frame where this plate spans
        [x_offset, x_offset + Lx]; the part outside the plate is dropped. Each rectangle is
        split at mesh lines and integrated exactly (3 x 3 Gauss points per piece, the basis
        being bicubic). Returns a CSC matrix (ndofs, ncols).
        """
        rects = np.atleast_2d(np.asarray(rects, dtype=float)).reshape(-1, 6)
        if ncols is None:
            ncols = int(rects[:, 5].max()) + 1 if len(rects) else 0
        xs_, ys_, wts, cols = [], [], [], []
        for x0, x1, y0, y1, force, col in rects:
            q = force / ((x1 - x0) * (y1 - y0))
            xa, xb = max(x0 - x_offset, self.xs[0]), min(x1 - x_offset, self.xs[-1])
            ya, yb = max(y0, self.ys[0]), min(y1, self.ys[-1])
            if xb <= xa or yb <= ya:
                continue
            bx = np.unique(np.r_[xa, self.xs[(self.xs > xa) & (self.xs < xb)], xb])
            by = np.unique(np.r_[ya, self.ys[(self.ys > ya) & (self.ys < yb)], yb])
            dx, dy = np.diff(bx), np.diff(by)
            gx = (bx[:-1, None] + dx[:, None] * _GX).ravel()
            wx = (dx[:, None] * _GW).ravel()
            gy = (by[:-1, None] + dy[:, None] * _GX).ravel()
            wy = (dy[:, None] * _GW).ravel()
            GX, GY = np.meshgrid(gx, gy, indexing="ij")
            xs_.append(GX.ravel())
            ys_.append(GY.ravel())
            wts.append(q * np.outer(wx, wy).ravel())
            cols.append(np.full(GX.size, int(col)))
        if not xs_:
            return sp.csc_matrix((self.ndofs, ncols))
        X, Y = np.concatenate(xs_), np.concatenate(ys_)
        W = sp.csr_matrix(
            (np.concatenate(wts), (np.arange(len(X)), np.concatenate(cols))),
            shape=(len(X), ncols),
        )
        return (self.hermite_values(X, Y).T @ W).tocsc()

    # ------------------------------------------------------------------ stresses
    def nodal_operators(self):
        """Sparse operators (nnodes, ndofs), nodes column-major: w, w_xx, w_yy, w_xy.

        The second derivatives of the BFS field are discontinuous between elements; at a
        node they are averaged over the elements that share it.
        """
        corners = np.array([[0.0, 1.0, 1.0, 0.0], [0.0, 0.0, 1.0, 1.0]])
        cb = Basis(self.mesh, ElementQuadBFSLocal(), quadrature=(corners, np.full(4, 0.25)))
        t = self.node_order[self.mesh.t]  # (4 corners, nel) column-major node index
        ed = cb.element_dofs  # (16, nel) skfem dofs
        inv = np.empty_like(self.perm)
        inv[self.perm] = np.arange(len(self.perm))
        nnodes = self.nx * self.ny
        count = np.bincount(t.ravel(), minlength=nnodes).astype(float)
        ops = []
        for a, b in ((0, 0), (1, 1), (0, 1)):
            rows, cols, vals = [], [], []
            for i in range(ed.shape[0]):
                hess = cb.basis[i][0].hess[a, b]  # (nel, 4 corners)
                for c in range(4):
                    rows.append(t[c])
                    cols.append(inv[ed[i]])
                    vals.append(hess[:, c] / count[t[c]])
            A = sp.coo_matrix(
                (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                shape=(nnodes, self.ndofs),
            ).tocsr()
            ops.append(A)
        W = sp.csr_matrix(
            (np.ones(nnodes), (np.arange(nnodes), 4 * np.arange(nnodes))),
            shape=(nnodes, self.ndofs),
        )
        return W, ops[0], ops[1], ops[2]


def _hermite_1d(xi, h):
    """Cubic Hermite values at xi in [0, 1] on an element of length h: (values, slopes).

    values[a]: shape function of the node value at end a (0 left, 1 right); slopes[a]: of the
    nodal derivative at end a.
    """
    v0 = 1 - 3 * xi**2 + 2 * xi**3
    v1 = 3 * xi**2 - 2 * xi**3
    s0 = h * (xi - 2 * xi**2 + xi**3)
    s1 = h * (-(xi**2) + xi**3)
    return (v0, v1), (s0, s1)


def bending_stresses(w_xx, w_yy, w_xy, *, E, h, nu):
    """Bottom-fibre stresses (Pa) from curvatures (1/m); top = minus bottom."""
    c = -E * h / (2.0 * (1.0 - nu**2))
    sxx = c * (w_xx + nu * w_yy)
    syy = c * (w_yy + nu * w_xx)
    sxy = -E * h / (2.0 * (1.0 + nu)) * w_xy
    return sxx, syy, sxy


def max_principal(sxx, syy, sxy):
    """Largest principal value of a plane stress tensor (Pa)."""
    return 0.5 * (sxx + syy) + np.sqrt(0.25 * (sxx - syy) ** 2 + sxy**2)


class BlockTridiagonalCholesky:
    """Cholesky factorisation of a symmetric positive definite block tridiagonal matrix.

    With dofs ordered column by column, a row of slabs has one block per column of nodes;
    the forward and back substitutions then run as dense level-3 BLAS triangular solves
    over all right-hand sides at once (much faster than sparse LU for hundreds of loads).
    """

    def __init__(self, K, block_size):
        with one_blas_thread():
            self._factor(K, block_size)

    def _factor(self, K, block_size):
        K = sp.csr_matrix(K)
        n = K.shape[0]
        if n % block_size:
            raise ValueError("matrix size is not a multiple of the block size")
        self.nb, self.bs = n // block_size, block_size
        coo = K.tocoo()
        if np.any(np.abs(coo.row // block_size - coo.col // block_size) > 1):
            raise ValueError("matrix is not block tridiagonal for this block size")
        bs = block_size
        self.L, self.C = [], []  # diagonal Cholesky factors, off-diagonal B_i L_i^-T
        prev = None
        for i in range(self.nb):
            s = slice(i * bs, (i + 1) * bs)
            A = K[s, s].toarray()
            if prev is not None:
                A -= prev @ prev.T
            try:
                Li = sla.cholesky(A, lower=True, check_finite=False)
            except sla.LinAlgError as err:
                raise SolverError(
                    f"slab stiffness factorisation failed at block {i} of {self.nb}: the "
                    "matrix is not positive definite (a slab with no foundation support, or "
                    "non-physical moduli); check foundation_k, elastic_modulus and thickness"
                ) from err
            self.L.append(Li)
            if i + 1 < self.nb:
                B = K[(i + 1) * bs : (i + 2) * bs, s].toarray()
                # C_i = B L_i^-T  <=>  L_i C_i^T = B^T
                prev = sla.solve_triangular(Li, B.T, lower=True, check_finite=False).T
                self.C.append(prev)

    def solve(self, F):
        """Solve K U = F for a dense or sparse F (n,) or (n, m).

        BLAS runs single-threaded here: on this project's 2-core machines OpenBLAS's
        threads made these many small (block-size) products 20x slower (4 s against
        0.2 s for 181 right-hand sides).
        """
        with one_blas_thread():
            return self._solve(F)

    def _solve(self, F):
        F = F.toarray() if sp.issparse(F) else np.asarray(F, dtype=float)
        vec = F.ndim == 1
        F = F.reshape(F.shape[0], -1)
        bs = self.bs
        Y = np.empty_like(F)
        for i in range(self.nb):
            r = F[i * bs : (i + 1) * bs]
            if i:
                r = r - self.C[i - 1] @ Y[(i - 1) * bs : i * bs]
            Y[i * bs : (i + 1) * bs] = sla.solve_triangular(
                self.L[i], r, lower=True, check_finite=False
            )
        X = Y
        for i in range(self.nb - 1, -1, -1):
            r = Y[i * bs : (i + 1) * bs]
            if i + 1 < self.nb:
                r = r - self.C[i].T @ X[(i + 1) * bs : (i + 2) * bs]
            X[i * bs : (i + 1) * bs] = sla.solve_triangular(
                self.L[i], r, lower=True, trans="T", check_finite=False
            )
        return X[:, 0] if vec else X
