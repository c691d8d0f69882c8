"""Result cache of the slab model: influence functions and curling stresses on disk.

Building and solving the FE model of a row of slabs takes seconds; its results depend
only on the model's inputs and the loading, so each result is stored once as a netCDF
file ``slab-<key>.nc`` (``key``: a hash of the model's inputs and the loading) and read
back by later runs, by the workers of a study and by notebooks.

Location (:func:`default_cache_dir`): the environment variable ``DYNAPAVE_CACHE`` if
set, else the user cache directory of the platform (``platformdirs``:
``$XDG_CACHE_HOME/dynapave`` or ``~/.cache/dynapave`` on Linux). :func:`cache_info`
and :func:`clear_cache` report its size and empty it.

Files are netCDF, read back by mapping them into memory (:mod:`pavement.rigid.cache_files`:
a few milliseconds, and only the variables used are read from disk). A file read (or
written) once is also kept in memory for the rest of the process while
it is unchanged on disk (same path, modification time and size), with read-only arrays,
so repeated runs of one pavement (sweeps, notebooks) skip the read.
"""

from __future__ import annotations

import collections
import os
import tempfile
from collections.abc import Callable
from pathlib import Path

import numpy as np
import platformdirs
import xarray as xr

from . import cache_files

__all__ = [
    "MEMORY_CACHE_BYTES",
    "cache_info",
    "cached",
    "clear_cache",
    "clear_memory_cache",
    "default_cache_dir",
]

#: Environment variable that overrides the cache directory.
CACHE_ENV = "DYNAPAVE_CACHE"
#: File name pattern of the cached results.
FILE_GLOB = "slab-*.nc"

#: loaded cache files kept in this process, most recent last: (path, mtime, size) -> Dataset
_MEMORY: collections.OrderedDict = collections.OrderedDict()
MEMORY_CACHE_BYTES = 512 * 2**20  # what the process keeps at most; the oldest go first


def default_cache_dir() -> Path:
    """``DYNAPAVE_CACHE`` if set, else ``platformdirs.user_cache_dir("dynapave")``.

    Read from the environment on every call (nothing is remembered), so a changed
    ``XDG_CACHE_HOME`` or ``DYNAPAVE_CACHE`` takes effect at once.
    """
    env = os.environ.get(CACHE_ENV)
    return Path(env) if env else Path(platformdirs.user_cache_dir("dynapave"))


def _resolve(cache_dir) -> Path:
    return Path(cache_dir) if cache_dir is not None else default_cache_dir()


def cache_info(cache_dir=None) -> dict:
    """The cache directory and what it holds: ``{"path": str, "files": int, "bytes": int}``.

    ``cache_dir``: default :func:`default_cache_dir`. A missing directory holds nothing.
    """
    d = _resolve(cache_dir)
    files = sorted(d.glob(FILE_GLOB)) if d.is_dir() else []
    size = 0
    for f in files:
        try:
            size += f.stat().st_size
        except OSError:  # removed meanwhile
            pass
    return {"path": str(d), "files": len(files), "bytes": size}


def clear_cache(cache_dir=None) -> int:
    """Remove the cached slab results (``slab-*.nc``) and forget those held in memory.

    Returns the number of files removed. Other files in the directory are left alone.
    """
    d = _resolve(cache_dir)
    removed = 0
    if d.is_dir():
        for f in d.glob(FILE_GLOB):
            try:
                f.unlink()
                removed += 1
            except OSError:  # removed meanwhile or not ours to remove
                pass
    clear_memory_cache()
    return removed


def clear_memory_cache() -> None:
    """Forget the cache files this process holds in memory (the files stay on disk)."""
    _MEMORY.clear()


def _stamp(path: Path):
    try:
        st = path.stat()
    except OSError:
        return None
    return (str(path), st.st_mtime_ns, st.st_size)


def _remember(stamp, ds: xr.Dataset) -> xr.Dataset:
    """Keep ``ds`` for the file ``stamp``; its arrays become read-only (they are shared)."""
    for var in ds.variables.values():
        if isinstance(var.data, np.ndarray):
            var.data.setflags(write=False)
    _MEMORY[stamp] = ds
    while len(_MEMORY) > 1 and sum(d.nbytes for d in _MEMORY.values()) > MEMORY_CACHE_BYTES:
        _MEMORY.popitem(last=False)
    return ds.copy(deep=False)


def cached(key: str, compute: Callable[[], xr.Dataset], cache_dir=None) -> xr.Dataset:
    """Load ``key`` from the cache or compute and store it (atomic write, corrupt = recompute).

    ``cache_dir``: a directory, ``None`` for :func:`default_cache_dir`, or ``False`` to
    compute without the cache. An unwritable cache is not an error.
    """
    if cache_dir is False:
        return compute()
    d = _resolve(cache_dir)
    path = d / f"slab-{key}.nc"
    stamp = _stamp(path)
    if stamp is not None:
        if stamp in _MEMORY:
            _MEMORY.move_to_end(stamp)
            return _MEMORY[stamp].copy(deep=False)
        try:
            ds = cache_files.read(path)  # mapped: a few ms, the arrays read when used
            if ds is None:  # no layout (an older file): xarray reads it all
                with xr.open_dataset(path, engine="h5netcdf") as opened:
                    ds = cache_files.strip_layout(opened.load())
            return _remember(stamp, ds)
        except Exception:  # corrupt or partial file: recompute below
            pass
    ds = compute()
    try:
        d.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=d, suffix=".tmp")
        os.close(fd)
        cache_files.write(ds, tmp)
        os.replace(tmp, path)
    except OSError:
        return ds  # an unwritable cache is not an error
    stamp = _stamp(path)
    return _remember(stamp, ds) if stamp is not None else ds
