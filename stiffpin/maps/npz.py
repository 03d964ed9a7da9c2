"""A map's ``.npz`` written while the map is computed: a zip of ``.npy`` members, stored (not
compressed), read by ``numpy.load`` and :func:`~stiffpin.maps.result.load_map` like any ``.npz``.

``numpy.savez`` writes whole arrays, one member after the other, so a map had to be gathered in
memory, then written. Here a member is *reserved* at its full size (its shape is known from the
grid and the first chunk) and its rows are written in place as the chunks come, in grid order,
its CRC-32 kept as they go; the small members (axes, names, masks) follow at the end. A member's
data starts at a multiple of 64 bytes in the file (padding in the zip's extra field, as Android's
zipalign does), so the arrays of the finished file can be memory-mapped (:meth:`NpzWriter.view`).

The zip is ZIP64 throughout (as ``numpy.savez`` writes it), so no member or offset has a size
limit. Compressed maps are ``numpy.savez_compressed``'s: zlib needs the whole array, in order.
"""

from __future__ import annotations

import io
import os
import struct
import time
import zlib
from dataclasses import dataclass

import numpy as np

#: Where a member's array data starts in the file: a multiple of this [bytes] (numpy's own
#: ``.npy`` header alignment, so the header's end and the data's start coincide).
ALIGNMENT = 64

_LOCAL = struct.Struct("<4s2B4HL2L2H")  # zipfile's structFileHeader: 30 bytes
_CENTRAL = struct.Struct("<4s4B4HL2L5H2L")  # structCentralDir: 46 bytes
_END64 = struct.Struct("<4sQ2H2L4Q")  # structEndArchive64: 56 bytes
_LOCATOR64 = struct.Struct("<4sLQL")  # structEndArchive64Locator: 20 bytes
_END = struct.Struct("<4s4H2LH")  # structEndArchive: 22 bytes
_ZIP64 = 0x0001  # the ZIP64 extra field's id
_PADDING = 0xD935  # Android zipalign's padding extra field's id (readers skip unknown ids)
_VERSION = 45  # version needed to extract: ZIP64
_UNIX = 3
_FULL32 = 0xFFFFFFFF


def _npy_header(shape: tuple, dtype: np.dtype) -> bytes:
    """The ``.npy`` header of a C-ordered array (numpy's own writer: padded to 64 bytes)."""
    fields = {"descr": np.lib.format.dtype_to_descr(np.dtype(dtype)), "fortran_order": False, "shape": tuple(int(n) for n in shape)}
    buffer = io.BytesIO()
    try:
        np.lib.format.write_array_header_1_0(buffer, fields)
    except ValueError:  # pragma: no cover - a header over 64 KiB (a very long structured dtype)
        buffer = io.BytesIO()
        np.lib.format.write_array_header_2_0(buffer, fields)
    return buffer.getvalue()


@dataclass
class _Member:
    name: bytes
    offset: int  # of its local header
    data_offset: int  # of its array's data (after the .npy header)
    size: int  # of the member: .npy header and data [bytes]
    shape: tuple
    dtype: np.dtype
    flags: int
    header_size: int  # of the .npy header [bytes]
    padding: int  # of the local header's padding field [bytes]
    crc: int = 0
    written: int = 0  # bytes of the member written so far, .npy header included


class NpzWriter:
    """A stored (uncompressed) ``.npz`` written into an open, seekable binary file.

    fh: the file (from :func:`stiffpin.io.atomic_file`), written from its start with positioned
    writes (``os.pwrite``). label: the destination's name, for messages.
    """

    def __init__(self, fh, label: str):
        self._fd = fh.fileno()
        self.label = label
        self._members: dict[str, _Member] = {}
        self._end = 0  # the end of what is laid out so far
        moment = time.localtime()
        self._time = (moment.tm_hour << 11) | (moment.tm_min << 5) | (moment.tm_sec // 2)
        self._date = ((max(moment.tm_year, 1980) - 1980) << 9) | (moment.tm_mon << 5) | moment.tm_mday

    def __contains__(self, name: str) -> bool:
        return name in self._members

    def _pwrite(self, data, offset: int) -> None:
        from stiffpin.io import output_error

        view = memoryview(data.reshape(-1).view(np.uint8) if isinstance(data, np.ndarray) else data)
        try:
            while view:
                done = os.pwrite(self._fd, view, offset)
                view, offset = view[done:], offset + done
        except OSError as exc:
            raise output_error(self.label, exc) from None

    def _local_header(self, member: _Member) -> bytes:
        extra = struct.pack("<2H2Q", _ZIP64, 16, member.size, member.size)
        if member.padding:
            extra += struct.pack("<2H", _PADDING, member.padding - 4) + bytes(member.padding - 4)
        fields = (b"PK\x03\x04", _VERSION, 0, member.flags, 0, self._time, self._date, member.crc, _FULL32, _FULL32, len(member.name), len(extra))
        return _LOCAL.pack(*fields) + member.name + extra

    def reserve(self, name: str, shape: tuple, dtype) -> None:
        """Lay out the member ``name``, an array of ``shape`` and ``dtype``, whose rows
        :meth:`append` then writes in order.
        """
        if name in self._members:
            raise ValueError(f"{self.label}: the member {name!r} is there already")
        encoded = name.encode("utf-8") + b".npy"
        flags = 0 if encoded.isascii() else 0x800  # the name's UTF-8 flag
        header = _npy_header(shape, dtype)
        data_size = int(np.prod(shape, dtype=np.int64)) * np.dtype(dtype).itemsize
        bare = _LOCAL.size + len(encoded) + 20  # the local header with its ZIP64 field
        padding = -(self._end + bare) % ALIGNMENT
        if 0 < padding < 4:  # an extra field takes 4 bytes at least
            padding += ALIGNMENT
        data_offset = self._end + bare + padding + len(header)
        member = _Member(encoded, self._end, data_offset, len(header) + data_size, tuple(shape), np.dtype(dtype), flags, len(header), padding)
        self._members[name] = member
        self._end = data_offset + data_size
        self._pwrite(header, data_offset - len(header))
        member.crc, member.written = zlib.crc32(header), len(header)

    def append(self, name: str, rows: np.ndarray) -> None:
        """Write the next rows of the reserved member ``name`` (its trailing shape, cast to its
        dtype, in C order).
        """
        member = self._members[name]
        data = np.ascontiguousarray(rows, dtype=member.dtype)
        if data.shape[1:] != member.shape[len(member.shape) - data.ndim + 1 :] or member.written + data.nbytes > member.size:
            raise ValueError(f"{self.label}: rows of shape {data.shape} do not fit the member {name!r} of shape {member.shape}")
        self._pwrite(data, member.data_offset + member.written - member.header_size)
        member.crc = zlib.crc32(data, member.crc)
        member.written += data.nbytes

    def add(self, name: str, array) -> None:
        """Write the whole array ``array`` as the member ``name``."""
        array = np.asarray(array)
        if array.dtype.hasobject:
            raise ValueError(f"{self.label}: the member {name!r} holds Python objects")
        self.reserve(name, array.shape, array.dtype)
        self.append(name, array.reshape(-1, *array.shape[1:]) if array.ndim else array.reshape(1))

    def view(self, fh, name: str) -> np.ndarray:
        """The member ``name`` of the file ``fh`` memory-mapped, read-only (valid after ``fh`` is
        closed; a member of no bytes is an empty array).
        """
        member = self._members[name]
        if member.size == member.header_size:
            return np.empty(member.shape, member.dtype)
        return np.memmap(fh, dtype=member.dtype, mode="r", offset=member.data_offset, shape=member.shape)

    def close(self) -> None:
        """Check every member is complete, write the local headers (their CRC-32 known now),
        the central directory and the ZIP64 end records.
        """
        central = []
        for name, member in self._members.items():
            if member.written != member.size:
                raise ValueError(f"{self.label}: the member {name!r} has {member.written} of its {member.size} bytes")
            self._pwrite(self._local_header(member), member.offset)
            extra = struct.pack("<2H3Q", _ZIP64, 24, member.size, member.size, member.offset)
            central.append(_CENTRAL.pack(b"PK\x01\x02", _VERSION, _UNIX, _VERSION, 0, member.flags, 0, self._time, self._date, member.crc,
                                         _FULL32, _FULL32, len(member.name), len(extra), 0, 0, 0, 0o600 << 16, _FULL32) + member.name + extra)
        directory = b"".join(central)
        start, count = self._end, len(central)
        end64 = _END64.pack(b"PK\x06\x06", _END64.size - 12, _VERSION, _VERSION, 0, 0, count, count, len(directory), start)
        locator = _LOCATOR64.pack(b"PK\x06\x07", 0, start + len(directory), 1)
        end = _END.pack(b"PK\x05\x06", 0, 0, min(count, 0xFFFF), min(count, 0xFFFF), min(len(directory), _FULL32), min(start, _FULL32), 0)
        self._pwrite(directory + end64 + locator + end, start)
        self._end = start + len(directory) + len(end64) + len(locator) + len(end)
        os.ftruncate(self._fd, self._end)
