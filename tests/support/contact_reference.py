"""The moving-load contact states as computed before conjugate gradients: the oracle of
:mod:`pavement.rigid.contact_pcg` (its tests and ``benchmarks/bench_slab_contact.py``)."""

import time

import numpy as np

from pavement.rigid.blas_threads import one_blas_thread
from pavement.rigid.contact_states import _responses, _state_load, axle_spec, contact_row


def load_columns(slab, row, positions, specs):
    """Per axle of ``specs`` the row's load vectors (n, len(positions)) of a unit load."""
    half = slab.n_slabs // 2
    return [
        row.spread(
            [
                slab.plate.rectangle_loads(
                    slab.tire_rectangles(positions + off, **t),
                    ncols=len(positions),
                    x_offset=(s - half) * slab.joint_spacing,
                )
                for s in range(slab.n_slabs)
            ]
        ).toarray()
        for off, _, t in specs
    ]


def direct_group_states(slab, positions, axles, g):
    """At each position ContactRow.solve (a block Cholesky per set, Woodbury within
    LOW_RANK_MAX points) from the previous position's set, the tangents with its factor.
    Returns (setup CPU s: the curled state; sets, stress_xx (positions, nodes),
    tangent_xx (positions, nodes, axles), iterations)."""
    row = contact_row(slab)
    specs = [axle_spec(slab, a) for a in axles]
    cols = load_columns(slab, row, positions, specs)
    f0 = _state_load(slab, row, g)
    sets, stress, tangent, its = [], [], [], []
    with one_blas_thread():
        row._last = row._lift = None  # nothing kept from earlier solves
        c = time.process_time()
        lifted = row.solve(f0).lifted
        setup = time.process_time() - c
        for p in range(len(positions)):
            f = f0 + sum(load * c[:, p] for (_, load, _), c in zip(specs, cols, strict=True))
            sol = row.solve(f, lifted)
            lifted = sol.lifted
            du = sol.factor.solve(np.column_stack([c[:, p] for c in cols]))
            sets.append(lifted)
            stress.append(_responses(slab, row, sol.u, g)[1][:, 0])
            tangent.append(_responses(slab, row, du)[1].T)
            its.append(sol.iterations)
    return setup, sets, np.array(stress), np.array(tangent), np.array(its)
