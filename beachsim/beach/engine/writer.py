"""Output writers: a streaming CF netCDF4 file, or records kept in memory.

Both take the same calls from the driver (``write(t, record)``,
``write_snapshot(t, arrays)``, ``close(run_status, attrs)``) and build the
same variables from the declared outputs
(:class:`beachsim.beach.engine.variables.Output`, as
:class:`beachsim.beach.engine.diagnostics.Diagnostics` selects them), so a run to
a file and a run in memory give equal datasets. The netCDF file has an
unlimited ``time`` dimension, zlib-compressed variables, and is synced to
disk after every output time, so an interrupted run leaves a readable file
holding every completed output time; the global attribute ``run_status``
reads ``running`` until the driver closes it as ``completed`` or
``interrupted``. Where the file goes (a partial file renamed on completion)
is :mod:`beachsim.beach.engine.output_files`; for resuming, the netCDF
writer keeps a digest of everything written to each variable and can append
the same bytes to an append-only journal (:meth:`NetCDFWriter.open_journal`),
from which :meth:`NetCDFWriter.copy_records` starts a continued file.
"""
from __future__ import annotations

import collections
import hashlib
import os
import struct

import numpy as np
import xarray as xr

from beachsim.beach.engine.cf import label_file_coord, time_file_attrs, time_file_values
from beachsim.beach.engine.diagnostics import Grid
from beachsim.beach.engine.output_files import JOURNAL_MAGIC

#: attributes of the CF ragged-array count of the snapshots
SNAPSHOT_COUNT_ATTRS = {"long_name": "pebbles in the snapshot", "sample_dimension": "obs", "units": "1"}


def grid_dimensions(grid: Grid) -> dict:
    """Every dimension of the grid's coordinates (but ``nv``) and its size."""
    sizes = {}
    for dims, vals, _ in grid.coords.values():
        for d, n in zip(dims, np.shape(vals)):
            if d != "nv":
                sizes.setdefault(d, n)
    return sizes


def _attr_value(v):
    if isinstance(v, bool):
        return int(v)
    if v is None:
        return "None"
    return v


class RecordsDamaged(ValueError):
    """The records a resume would copy differ from those written before the checkpoint."""


def read_journal(path: str | os.PathLike, length: int) -> dict:
    """The bytes written to each variable in the first ``length`` bytes of a journal (name -> bytes)."""
    out: dict[str, bytearray] = collections.defaultdict(bytearray)
    with open(path, "rb") as f:
        data = f.read(length)
    if len(data) < length:
        raise RecordsDamaged(f"{path}: {len(data)} bytes; the checkpoint needs {length}")
    if not data.startswith(JOURNAL_MAGIC):
        raise RecordsDamaged(f"{path}: does not start as a beachsim journal")
    pos = len(JOURNAL_MAGIC)
    while pos < length:
        nk, nb = struct.unpack_from("<HQ", data, pos)
        pos += 10
        name = data[pos:pos + nk].decode()
        out[name] += data[pos + nk:pos + nk + nb]
        pos += nk + nb
    return out


class _NetCDFSource:
    """An earlier output file's variables, for ``copy_records``."""

    def __init__(self, nc, path):
        self.nc, self.path = nc, path

    def values(self, name: str, n: int):
        v = self.nc.variables[name]
        if v.shape[0] < n:
            raise RecordsDamaged(f"{self.path}: {name} holds {v.shape[0]} entries; the checkpoint needs {n}")
        return v[:n]


class _JournalSource:
    """A journal read back, looking like the netCDF variables ``copy_records`` reads."""

    def __init__(self, path, length, nc):
        self.raw = read_journal(path, length)
        self.nc = nc

    def values(self, name: str, n: int):
        v = self.nc.variables[name]
        arr = np.frombuffer(bytes(self.raw.get(name, b"")), dtype=v.dtype)
        shape = v.shape[1:]
        arr = arr.reshape((-1,) + shape)
        if arr.shape[0] < n:
            raise RecordsDamaged(f"journal: {name} holds {arr.shape[0]} entries; the checkpoint needs {n}")
        return arr[:n]


class MemoryWriter:
    """Keeps the records; :meth:`dataset` assembles the ``xarray.Dataset``.

    ``outputs`` and ``snapshot_vars``: name -> :class:`~beachsim.beach.engine.variables.Output`
    (``Diagnostics.outputs`` and ``Diagnostics.snapshots``); ``snapshots``: the scene asks for them.
    """

    def __init__(self, grid: Grid, outputs: dict, attrs: dict, snapshots: bool, snapshot_vars: dict):
        self.grid, self.outputs, self.attrs, self.snapshots = grid, dict(outputs), dict(attrs), snapshots
        self.names = list(outputs)
        self.snapshot_vars = dict(snapshot_vars)
        self.times: list[float] = []
        self.records: dict[str, list] = {k: [] for k in self.names}
        self.snap_times: list[float] = []
        self.snap: dict[str, list] = {k: [] for k in self.snapshot_vars}

    @property
    def n_time(self) -> int:
        """Records written so far."""
        return len(self.times)

    def write(self, t: float, record: dict) -> None:
        self.times.append(float(t))
        for k in self.names:
            self.records[k].append(record[k])

    def write_snapshot(self, t: float, arrays: dict) -> None:
        self.snap_times.append(float(t))
        for k in self.snapshot_vars:
            self.snap[k].append(arrays[k])

    def close(self, run_status: str, attrs: dict) -> None:
        self.attrs.update(attrs)
        self.attrs["run_status"] = run_status

    def dataset(self) -> xr.Dataset:
        coords = {k: xr.Variable(dims, vals, attrs) for k, (dims, vals, attrs) in self.grid.coords.items()}
        coords["time"] = xr.Variable(("time",), np.array(self.times, dtype=float), self.grid.time_attrs)
        data = {}
        sizes = grid_dimensions(self.grid)
        for k, o in self.outputs.items():
            data[k] = xr.Variable(o.file_dims, np.array(self.records[k], dtype=o.dtype).reshape(
                (len(self.times),) + tuple(sizes[d] for d in o.dims)), o.attrs)
        if self.snapshots:
            data["snapshot_time"] = xr.Variable(("snapshot",), np.array(self.snap_times, dtype=float),
                                                self.grid.snapshot_time_attrs)
            data["snapshot_count"] = xr.Variable(
                ("snapshot",), np.array([len(a) for a in self.snap["pebble_id"]], dtype="i4"), SNAPSHOT_COUNT_ATTRS)
            for k, o in self.snapshot_vars.items():
                vals = np.concatenate(self.snap[k]) if self.snap[k] else np.zeros(0)
                data[k] = xr.Variable(("obs",), vals.astype(o.dtype), o.attrs)
        ds = xr.Dataset(data, coords=coords, attrs={k: _attr_value(v) for k, v in self.attrs.items()})
        if self.grid.geolocated:
            for k, o in self.outputs.items():
                if "x" in o.dims:
                    ds[k].attrs["coordinates"] = self.grid.aux_coordinates
        return ds


class NetCDFWriter:
    """Streams records into a compressed CF netCDF4 file (see the module docstring)."""

    def __init__(self, path: str | os.PathLike, grid: Grid, outputs: dict, attrs: dict, snapshots: bool,
                 snapshot_vars: dict, complevel: int = 4):
        import netCDF4

        self.path = os.fspath(path)
        self.outputs = dict(outputs)
        self.names = list(outputs)
        self.snapshot_vars = dict(snapshot_vars)
        self.time_attrs = grid.time_attrs
        nc = netCDF4.Dataset(self.path, "w", format="NETCDF4")
        self.nc = nc
        comp = {"zlib": complevel > 0, "complevel": complevel} if complevel > 0 else {}
        nc.createDimension("time", None)
        nc.createDimension("nv", 2)
        for d, n in grid_dimensions(grid).items():
            nc.createDimension(d, n)
        for k, (dims, vals, vattrs) in grid.coords.items():
            if vals.dtype == object:  # labels: CF flag coordinate (see beachsim.beach.engine.cf)
                vals, vattrs = label_file_coord(vals, vattrs)
            v = nc.createVariable(k, vals.dtype, dims)
            v[:] = vals
            v.setncatts(vattrs)
        t = nc.createVariable("time", "f8", ("time",))
        t.setncatts(time_file_attrs(grid.time_attrs, axis=True))
        for k, o in self.outputs.items():
            v = nc.createVariable(k, o.dtype, o.file_dims, fill_value=o.fill_value, **comp)
            v.setncatts(o.attrs)
            if grid.geolocated and "x" in o.dims:
                v.coordinates = grid.aux_coordinates
        if snapshots:
            nc.createDimension("snapshot", None)
            nc.createDimension("obs", None)
            v = nc.createVariable("snapshot_time", "f8", ("snapshot",))
            v.setncatts(time_file_attrs(grid.snapshot_time_attrs, axis=False))
            v = nc.createVariable("snapshot_count", "i4", ("snapshot",), fill_value=False)
            v.setncatts(SNAPSHOT_COUNT_ATTRS)
            for k, o in self.snapshot_vars.items():
                v = nc.createVariable(k, o.dtype, ("obs",), fill_value=o.fill_value, **comp)
                v.setncatts(o.attrs)
        self.snapshots = snapshots
        nc.setncatts({k: _attr_value(v) for k, v in attrs.items()})
        nc.run_status = "running"
        nc.sync()
        self.n_time = 0
        self.n_snap = 0
        self.n_obs = 0
        self._digest = collections.defaultdict(hashlib.blake2b)
        self._journal = None

    def _put(self, name: str, index, value) -> None:
        """Write ``value`` at ``index`` of variable ``name`` and add its bytes to the variable's digest."""
        v = self.nc.variables[name]
        v[index] = value
        raw = np.ascontiguousarray(value, dtype=v.dtype).tobytes()
        self._digest[name].update(raw)
        if self._journal is not None:
            key = name.encode()
            self._journal.write(struct.pack("<HQ", len(key), len(raw)) + key + raw)

    def open_journal(self, path: str | os.PathLike) -> None:
        """Also append every value written, as raw bytes, to ``path`` (see :meth:`sync_journal`)."""
        self._journal = open(path, "wb")
        self._journal.write(JOURNAL_MAGIC)
        self._journal.flush()  # on disk at once: a file of this name without it is not beachsim's
        self.journal_path = os.fspath(path)

    def sync_journal(self) -> int:
        """Flush the journal to disk; returns its length in bytes (a checkpoint records it).

        The journal is append-only, so a kill leaves every byte before the
        last sync intact, unlike the HDF5 file, whose metadata a kill can
        leave pointing at stale chunks.
        """
        if self._journal is None:
            return 0
        self._journal.flush()
        os.fsync(self._journal.fileno())
        return self._journal.tell()

    def close_journal(self, remove: bool) -> None:
        if self._journal is not None:
            self._journal.close()
            if remove:
                os.unlink(self.journal_path)
            self._journal = None

    def digests(self) -> dict:
        """BLAKE2b digest of everything written to each record and snapshot variable, in order.

        A checkpoint stores them; a resume checks the records it copies
        against them (a file killed while being written may hold damaged
        chunks, which HDF5 does not detect).
        """
        return {k: h.hexdigest() for k, h in self._digest.items()}

    def write(self, t: float, record: dict) -> None:
        k = self.n_time
        for name in self.names:
            self._put(name, k, record[name])
        # time last: a reader never sees a time whose data is not yet written
        self._put("time", k, time_file_values(t, self.time_attrs))
        self.n_time += 1
        self.nc.sync()

    def write_snapshot(self, t: float, arrays: dict) -> None:
        n = len(arrays["pebble_id"])
        s = slice(self.n_obs, self.n_obs + n)
        for name in self.snapshot_vars:
            if n:
                self._put(name, s, arrays[name])
        self._put("snapshot_count", self.n_snap, n)
        self._put("snapshot_time", self.n_snap, time_file_values(t, self.time_attrs))
        self.n_snap += 1
        self.n_obs += n
        self.nc.sync()

    def copy_records(self, src: str | os.PathLike, n_time: int, n_snap: int, n_obs: int,
                     digests: dict | None = None, journal: tuple | None = None) -> None:
        """Start with the first ``n_time`` records and ``n_snap`` snapshots (``n_obs`` pebbles) of ``src``.

        ``src`` is an earlier output of the same scene (a resumed run continues
        it); values are copied unchanged, so the continued file's data equal
        those of a run without interruption.

        ``digests`` (:meth:`digests` when the checkpoint was written) are
        checked against the copied values. With ``journal = (path, length)``
        the values come from the run's journal instead (:meth:`open_journal`),
        which a kill cannot damage before its last sync.

        Raises
        ------
        RecordsDamaged
            If ``src`` cannot be read, holds fewer records than asked for, or a
            copied variable's digest differs from ``digests``.
        """
        import netCDF4

        try:
            if journal is not None:
                self._copy_from(_JournalSource(journal[0], journal[1], self.nc), n_time, n_snap, n_obs)
            else:
                with netCDF4.Dataset(os.fspath(src)) as old:
                    old.set_auto_mask(False)  # raw values (NaN fill included), copied bit for bit
                    self._copy_from(_NetCDFSource(old, src), n_time, n_snap, n_obs)
        except (OSError, RuntimeError, IndexError, KeyError, ValueError, struct.error) as e:
            if isinstance(e, RecordsDamaged):
                raise
            raise RecordsDamaged(f"{journal[0] if journal else src}: cannot read its records ({e})") from None
        self.n_time, self.n_snap, self.n_obs = n_time, n_snap, n_obs
        if digests is not None:
            got = self.digests()
            bad = sorted(k for k, h in digests.items() if got.get(k, hashlib.blake2b().hexdigest()) != h)
            if bad:
                raise RecordsDamaged(f"{src}: the records of {', '.join(bad[:4])} differ from those the checkpoint "
                                     "saw (the file was damaged when the run was killed)")
        self.nc.sync()

    def _copy_from(self, source, n_time: int, n_snap: int, n_obs: int) -> None:
        for name in ("time", *self.names):
            self._put(name, slice(0, n_time), source.values(name, n_time))
        if self.snapshots and n_snap:
            for name in ("snapshot_time", "snapshot_count"):
                self._put(name, slice(0, n_snap), source.values(name, n_snap))
            if n_obs:
                for name in self.snapshot_vars:
                    self._put(name, slice(0, n_obs), source.values(name, n_obs))

    def close(self, run_status: str, attrs: dict) -> None:
        if self.nc is None:
            return
        self.nc.setncatts({k: _attr_value(v) for k, v in attrs.items()})
        self.nc.run_status = run_status
        self.nc.close()
        self.nc = None
