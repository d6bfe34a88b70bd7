"""The append-only journal of a parameter study: finished points survive a kill.

Each block of finished points is one record, appended and ``fsync``'d before
the points count as done::

    offset  size  content
    0       4     magic b"BGJ1"
    4       8     payload length L (little-endian unsigned)
    12      4     CRC-32 of the payload
    16      L     payload: 4-byte header length H, H bytes of JSON header,
                  then the arrays the header lists, raw little-endian

The header lists the arrays (name, dtype, shape) and carries the error
messages of failed points. A reader takes records while they are complete and
their CRC matches, and stops at the first that is not: a record cut short by
a kill (or a torn write) is ignored as a whole, and the file is truncated
back to the last good record before more are appended. No pickle is read, so
a journal is as safe to open as a CSV file.
"""

import json
import os
import struct
import zlib

import numpy as np

from ..exceptions import ModelFileError

__all__ = ["Journal", "read_records", "MAGIC"]

MAGIC = b"BGJ1"
_HEAD = struct.Struct("<4sQI")


def encode(arrays, meta):
    """The payload of one record: ``arrays`` (name -> ndarray) and JSON ``meta``."""
    specs, blobs = [], []
    for name, a in arrays.items():
        a = np.asarray(a)
        dt = a.dtype.newbyteorder("<") if a.dtype.byteorder == ">" else a.dtype
        a = np.ascontiguousarray(a, dtype=dt)
        specs.append([name, a.dtype.str, list(a.shape)])
        blobs.append(a.tobytes())
    header = json.dumps({"arrays": specs, **meta}, allow_nan=True).encode()
    return struct.pack("<I", len(header)) + header + b"".join(blobs)


def decode(payload):
    """``(arrays, meta)`` of a payload written by :func:`encode`."""
    (h,) = struct.unpack_from("<I", payload, 0)
    meta = json.loads(payload[4:4 + h].decode())
    off = 4 + h
    arrays = {}
    for name, dtype, shape in meta.pop("arrays"):
        dt = np.dtype(dtype)
        if dt.hasobject:
            raise ModelFileError(f"journal array {name!r} has dtype {dtype}; refused")
        count = int(np.prod(shape, dtype=np.int64))
        arrays[name] = np.frombuffer(payload, dtype=dt, count=count, offset=off) \
            .reshape(shape).copy()
        off += count * dt.itemsize
    return arrays, meta


def read_records(path):
    """``(records, end)``: the complete records of the journal at ``path`` (a list of
    ``(arrays, meta)``) and the byte offset where the last one ends."""
    records, end = [], 0
    try:
        fh = open(path, "rb")
    except FileNotFoundError:
        return records, 0
    with fh:
        while True:
            head = fh.read(_HEAD.size)
            if len(head) < _HEAD.size:
                break
            magic, length, crc = _HEAD.unpack(head)
            if magic != MAGIC:
                break
            payload = fh.read(length)
            if len(payload) < length or zlib.crc32(payload) != crc:
                break
            try:
                records.append(decode(payload))
            except (ValueError, KeyError, TypeError, struct.error):
                break
            end = fh.tell()
    return records, end


class Journal:
    """Appends records to ``path`` (created if missing), after cutting off any
    incomplete tail; use as a context manager."""

    def __init__(self, path):
        self.path = os.fspath(path)
        _, end = read_records(self.path)
        self._fh = open(self.path, "ab")
        if self._fh.tell() != end:
            self._fh.truncate(end)
            self._fh.seek(end)
        self._sync_dir()

    def append(self, arrays, meta):
        """Write one record and make it durable (fsync) before returning."""
        payload = encode(arrays, meta)
        self._fh.write(_HEAD.pack(MAGIC, len(payload), zlib.crc32(payload)) + payload)
        self._fh.flush()
        os.fsync(self._fh.fileno())

    def _sync_dir(self):
        # The journal's directory entry must be durable too, or a crash right
        # after creating it could lose the whole file.
        try:
            fd = os.open(os.path.dirname(os.path.abspath(self.path)), os.O_RDONLY)
        except OSError:
            return
        try:
            os.fsync(fd)
        except OSError:
            pass
        finally:
            os.close(fd)

    def close(self):
        self._fh.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False
