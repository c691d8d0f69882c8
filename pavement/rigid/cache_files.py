"""The slab cache's files: netCDF written by xarray, read back by mapping them into memory.

A cached result is an ordinary netCDF-4 file (HDF5, written by xarray's ``h5netcdf``
engine), readable by xarray and the netCDF tools. Its global attribute
:data:`LAYOUT_ATTR` holds, as JSON, the Dataset's structure: every variable's
dimensions, dtype, shape and attributes, which of them are coordinates, and the
Dataset's attributes. HDF5 stores an uncompressed, unchunked variable (xarray's default)
as one contiguous block of bytes, so :func:`read` maps the file into memory and takes
each array at the offset HDF5 reports for it: opening costs a few milliseconds instead
of xarray's decoding of every attribute and variable, and a variable's pages are read
only when it is used (a pass reads one stress component of the five stored).

The checks of the slow path stay: a file HDF5 cannot open (partial, overwritten) raises,
and so does a variable whose shape, dtype or storage differ from the layout or whose
bytes lie beyond the end of the file (:class:`UnreadableEntry`); the cache then
recomputes the entry. A file without the layout (written by an older version) or with
anything the layout cannot describe exactly (strings, attributes other than numbers and
text) is read by xarray as before (:func:`read` returns ``None``).

The arrays are read-only views of the mapped file. The cache replaces files atomically
(a new file renamed over the old one, whose mapping stays valid); a cache file cut short
in place while a process maps it would stop that process (SIGBUS), as with any
memory-mapped file.
"""

from __future__ import annotations

import json
import mmap
import os
from pathlib import Path

import numpy as np
import xarray as xr

__all__ = ["LAYOUT_ATTR", "UnreadableEntry", "layout_of", "read", "write"]

#: global attribute holding the Dataset's structure (JSON)
LAYOUT_ATTR = "dynapave_layout"
LAYOUT_VERSION = 1
_KINDS = "fiu"  # float, signed and unsigned integer arrays: stored as raw bytes by HDF5


class UnreadableEntry(ValueError):
    """A cache file that does not hold what its layout says (partial or overwritten)."""


def _plain_attrs(attrs) -> dict | None:
    """``attrs`` as JSON values that come back equal (text, numbers), else None."""
    out = {}
    for key, value in attrs.items():
        if isinstance(value, bool | np.bool_) or not isinstance(key, str):
            return None  # netCDF has no booleans: leave such a Dataset to xarray
        if isinstance(value, str):
            out[key] = value
        elif isinstance(value, int | np.integer):
            out[key] = int(value)
        elif isinstance(value, float | np.floating):
            out[key] = float(value)
        else:
            return None
    return out


def layout_of(ds: xr.Dataset) -> str | None:
    """The JSON layout of ``ds``, or None when it holds anything :func:`read` cannot
    give back exactly (then the file is written and read by xarray alone)."""
    attrs = _plain_attrs(ds.attrs)
    if attrs is None or LAYOUT_ATTR in attrs:
        return None
    variables = {}
    for name, var in ds.variables.items():
        data = var.data
        var_attrs = _plain_attrs(var.attrs)
        if not isinstance(name, str) or var_attrs is None:
            return None
        if not isinstance(data, np.ndarray) or data.dtype.kind not in _KINDS:
            return None
        variables[name] = {
            "dims": list(var.dims),
            "dtype": data.dtype.str,
            "shape": list(data.shape),
            "attrs": var_attrs,
            "coord": name in ds.coords,
        }
    return json.dumps({"version": LAYOUT_VERSION, "attrs": attrs, "variables": variables})


def write(ds: xr.Dataset, path: str | os.PathLike) -> None:
    """Write ``ds`` to ``path`` as netCDF (h5netcdf) with its layout attribute."""
    layout = layout_of(ds)
    out = ds
    if layout is not None:
        out = ds.copy(deep=False)
        out.attrs[LAYOUT_ATTR] = layout
    out.to_netcdf(path, engine="h5netcdf")


def strip_layout(ds: xr.Dataset) -> xr.Dataset:
    """``ds`` (as xarray read it) without the layout attribute."""
    ds.attrs.pop(LAYOUT_ATTR, None)
    return ds


def read(path: str | os.PathLike) -> xr.Dataset | None:
    """The Dataset stored at ``path``, its arrays read-only views of the mapped file;
    None when the file has no layout (read it with xarray). Raises
    :class:`UnreadableEntry` or HDF5's ``OSError`` for a file that is not what it says."""
    import h5py

    path = Path(path)
    with open(path, "rb") as fh:
        size = os.fstat(fh.fileno()).st_size
        with h5py.File(fh, "r") as f:
            text = f.attrs.get(LAYOUT_ATTR)
            if text is None:
                return None
            layout = json.loads(text.decode() if isinstance(text, bytes) else str(text))
            if layout.get("version") != LAYOUT_VERSION:
                return None
            places = _places(f, layout["variables"], size)
        buffer = mmap.mmap(fh.fileno(), 0, access=mmap.ACCESS_READ) if size else b""
    data_vars, coords = {}, {}
    for name, spec in layout["variables"].items():
        dtype, shape = np.dtype(spec["dtype"]), tuple(spec["shape"])
        count = int(np.prod(shape, dtype=np.int64))
        if count:
            array = np.frombuffer(buffer, dtype, count, places[name]).reshape(shape)
        else:
            array = np.empty(shape, dtype)
            array.setflags(write=False)
        target = coords if spec["coord"] else data_vars
        target[name] = (tuple(spec["dims"]), array, spec["attrs"])
    return xr.Dataset(data_vars, coords=coords, attrs=layout["attrs"])


def _places(f, variables: dict, size: int) -> dict[str, int]:
    """Byte offset of each variable's contiguous block, checked against the file."""
    places = {}
    for name, spec in variables.items():
        if name not in f:
            raise UnreadableEntry(f"variable {name!r} missing")
        h = f[name]
        dtype, shape = np.dtype(spec["dtype"]), tuple(spec["shape"])
        if h.shape != shape or h.dtype != dtype or h.chunks is not None:
            raise UnreadableEntry(f"variable {name!r} is not stored as its layout says")
        nbytes = dtype.itemsize * int(np.prod(shape, dtype=np.int64))
        if nbytes == 0:
            continue
        offset = h.id.get_offset()
        if offset is None or offset + nbytes > size:
            raise UnreadableEntry(f"variable {name!r} lies beyond the end of the file")
        places[name] = int(offset)
    return places
