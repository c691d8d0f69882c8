"""A local worker's work that can wait, run at a lower CPU priority.

On a local cluster the client computes the slab influence functions (the sweep's
critical path: no point can be evaluated before them) while the workers build the
trucks and simulate the points' forces beside it on the same cores. The client's FE
build uses two BLAS threads, which slow down much more than the work beside them when
a core is taken away (a dense solve's threads wait for each other). So the workers
run that early work in a thread of lower priority (Linux: the nice value is the
thread's, and a compiler the thread starts inherits it): it takes the cores the client
leaves. The thread ends with its task, so the worker's own threads and its later tasks
(the points' evaluations) keep their priority; no priority is ever lowered back,
which an unprivileged process may not do. Elsewhere than on Linux the work runs as is.
"""

from __future__ import annotations

import os
import sys
import threading
from collections.abc import Callable

__all__ = ["LOW_PRIORITY_NICE", "at_low_priority"]

#: nice increment of the waiting work (CFS weight 335 against 1024 at nice 0)
LOW_PRIORITY_NICE = 5


def at_low_priority(fn: Callable, *args):
    """``fn(*args)`` in a new thread ``LOW_PRIORITY_NICE`` nicer than this one (Linux;
    elsewhere in this thread); returns its result or raises its exception."""
    if sys.platform != "linux":
        return fn(*args)
    out: dict = {}

    def body():
        try:
            tid = threading.get_native_id()
            nice = os.getpriority(os.PRIO_PROCESS, tid)
            os.setpriority(os.PRIO_PROCESS, tid, min(19, nice + LOW_PRIORITY_NICE))
        except OSError:  # pragma: no cover - raising one's nice value is always allowed
            pass
        try:
            out["value"] = fn(*args)
        except BaseException as err:  # handed to the calling thread
            out["error"] = err

    thread = threading.Thread(target=body, name="dynapave-low-priority")
    thread.start()
    thread.join()
    if "error" in out:
        raise out["error"]
    return out["value"]
