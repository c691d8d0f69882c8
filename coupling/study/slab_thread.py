"""The model sets' slab influence functions computed in a thread of this process while
the local cluster starts.

A study on a new local cluster computes each model set's slab results in this process
(with this process's BLAS threads, so the numbers are a serial run's to the bit;
:func:`coupling.study.execution.run_study`). Starting the cluster (its worker
processes, their imports) takes a second or more in which this process only waits;
:class:`SlabSetsInThread` starts the slab work first, one set after another in a
background thread, and hands each set's progress lines over when it is done, so the
sweep's points of that set can go. Lines are said by the caller's thread only.
"""

from __future__ import annotations

import queue
import threading
from collections.abc import Callable, Sequence

__all__ = ["SlabSetsInThread"]


class SlabSetsInThread:
    """``prepare(set)`` -> its progress lines, for each of ``sets`` in order, in a daemon
    thread (a sweep that stops early does not wait for it at exit); :meth:`next_set`
    waits for the next set's lines. ``prepare`` reports its own failures in its lines;
    anything it raises ends the thread, and each set still to come gets a line saying
    why."""

    def __init__(self, sets: Sequence, prepare: Callable[[object], list[str]]):
        self._done: queue.Queue = queue.Queue()
        self._stop = threading.Event()
        self._thread = threading.Thread(
            target=self._run, args=(list(sets), prepare), name="dynapave-slab-sets", daemon=True
        )
        self._thread.start()

    def _run(self, sets: list, prepare) -> None:
        for i, members in enumerate(sets):
            if self._stop.is_set():
                return
            try:
                lines = prepare(members)
            except BaseException as err:  # the waiting thread must not wait for ever
                text = f"slab influence functions stopped: {type(err).__name__}: {err}"
                for _ in sets[i:]:
                    self._done.put([text])
                return
            self._done.put(list(lines))

    def next_set(self) -> list[str]:
        """The progress lines of the next set, once its slab results are on disk."""
        return self._done.get()

    def stop(self) -> None:
        """No further set is started (the one being computed runs to its end)."""
        self._stop.set()
