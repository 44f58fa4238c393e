"""Named-channel frames straight from their CDR bytes: the lean message path of the live graph.

The wire type stays ``sensor_msgs/JointState`` (any ROS tool reads the topics); what changes is
how the high-rate nodes touch it. Building a Python message object per 1 kHz sample costs some
70-90 us of CPU (rclpy's deserialization into lists of str and float); taking the raw CDR bytes
(``create_subscription(..., raw=True)``) and reading the values with one ``numpy.frombuffer``
costs a few us. The channel names of a stream do not change from frame to frame, so
:class:`FrameDecoder` parses them once and afterwards only checks that the bytes of the name
block are the ones it parsed (one comparison of a few hundred bytes); a frame whose layout
differs is parsed again, so correctness never depends on the cache. The publishing side is
:class:`actuator_sim.bag_io.FrameSerializer` (the same bytes rclpy would produce, tested).

CDR (XCDR1, little endian): 4 bytes encapsulation, then ``header.stamp`` (int32 sec, uint32
nanosec), ``header.frame_id`` (uint32 length incl. NUL, bytes), ``name`` (uint32 count, each
a 4-aligned string), ``position`` (uint32 count, 8-aligned float64s), ``velocity``, ``effort``;
alignment is counted from the end of the encapsulation header.
"""

from __future__ import annotations

import struct

import numpy as np

_U32 = struct.Struct("<I")
_STAMP = struct.Struct("<iI")
_ORIGIN = 4  # CDR alignment origin: after the encapsulation header
_LITTLE_ENDIAN_CDR = (b"\x00\x01", b"\x00\x03")  # CDR_LE, PL_CDR_LE


class FrameError(ValueError):
    """The bytes are not a well-formed little-endian JointState frame (the message says where)."""


def _align(pos: int, n: int) -> int:
    return pos + (-(pos - _ORIGIN) % n)


def _u32(cdr: bytes, pos: int, what: str) -> int:
    if pos + 4 > len(cdr):
        raise FrameError(f"frame truncated in {what} (at byte {pos} of {len(cdr)})")
    return _U32.unpack_from(cdr, pos)[0]


class FrameDecoder:
    """``decode(cdr) -> (stamp_ns, names, values)`` for JointState frames used as named-channel
    frames. ``names`` is the same tuple object for every frame of one layout, so consumers can
    test ``names is previous_names`` to skip their own index lookups.

    The layout check compares the bytes of the name block; alignment padding is left out of the
    comparison (rclpy's serializer leaves padding bytes uninitialized, rosbags and
    :class:`~actuator_sim.bag_io.FrameSerializer` write zeros)."""

    def __init__(self) -> None:
        self._block: bytes | None = None  # bytes from frame_id's length to the position count (incl.)
        self._mask: np.ndarray | None = None  # 0 on the padding bytes of the block, 0xff elsewhere
        self._masked: np.ndarray | None = None  # the block with its padding zeroed
        self._names: tuple[str, ...] = ()
        self._data = 0  # offset of the position values
        self._n = 0
        self._end = 0
        self.parsed = 0  # full parses (layout changes); the rest took the cached layout

    def decode(self, cdr: bytes | memoryview) -> tuple[int, tuple[str, ...], np.ndarray]:
        cdr = bytes(cdr) if isinstance(cdr, memoryview) else cdr
        block = self._block
        if block is None or len(cdr) < self._end or (
                cdr[12:12 + len(block)] != block and not self._same_but_padding(cdr)):
            self._parse(cdr)
        sec, nsec = _STAMP.unpack_from(cdr, 4)
        # a writable copy: the bytes are read-only, and compiled kernels take writable arrays
        values = np.frombuffer(cdr, dtype="<f8", count=self._n, offset=self._data).copy()
        return sec * 1_000_000_000 + nsec, self._names, values

    def _same_but_padding(self, cdr: bytes) -> bool:
        got = np.frombuffer(cdr, dtype=np.uint8, count=self._mask.size, offset=12) & self._mask
        return bool(np.array_equal(got, self._masked))

    def _parse(self, cdr: bytes) -> None:
        if len(cdr) < 16 or cdr[:2] not in _LITTLE_ENDIAN_CDR:
            raise FrameError(f"not a little-endian CDR message ({len(cdr)} bytes, header {cdr[:4].hex()})")
        pos = 12
        padding: list[int] = []

        def align4(p: int) -> int:
            q = _align(p, 4)
            padding.extend(range(p, q))
            return q

        flen = _u32(cdr, pos, "header.frame_id")
        pos += 4 + flen
        pos = align4(pos)
        count = _u32(cdr, pos, "name count")
        pos += 4
        if count > (len(cdr) - pos) // 5:  # every string takes at least 5 bytes
            raise FrameError(f"name count {count} does not fit in a {len(cdr)}-byte frame")
        names = []
        for k in range(count):
            pos = align4(pos)
            slen = _u32(cdr, pos, f"name[{k}]")
            pos += 4
            if slen == 0 or pos + slen > len(cdr) or cdr[pos + slen - 1] != 0:
                raise FrameError(f"name[{k}] malformed (length {slen} at byte {pos} of {len(cdr)})")
            try:
                names.append(cdr[pos:pos + slen - 1].decode("utf-8"))
            except UnicodeDecodeError as e:
                raise FrameError(f"name[{k}] is not UTF-8: {e}") from None
            pos += slen
        pos = align4(pos)
        n = _u32(cdr, pos, "position count")
        pos += 4
        if n != count:
            raise FrameError(f"{count} names but {n} positions: not a named-channel frame")
        data = _align(pos, 8) if n else pos
        if data + 8 * n > len(cdr):
            raise FrameError(f"frame truncated in position (needs {data + 8 * n} bytes, has {len(cdr)})")
        # velocity and effort: a frame cut after its positions is truncated too (DDS pads a
        # payload to 4 bytes, so a cut a few bytes into the last value could still hold n values)
        end = data + 8 * n
        for what in ("velocity", "effort"):
            end = _align(end, 4)
            m = _u32(cdr, end, f"{what} count")
            end += 4
            if m:
                end = _align(end, 8) + 8 * m
                if end > len(cdr):
                    raise FrameError(f"frame truncated in {what} (needs {end} bytes, has {len(cdr)})")
        self._block = cdr[12:pos]
        mask = np.full(pos - 12, 0xFF, dtype=np.uint8)
        mask[np.asarray(padding, dtype=np.int64) - 12] = 0
        self._mask = mask
        self._masked = np.frombuffer(self._block, dtype=np.uint8) & mask
        self._names = tuple(names)
        self._data, self._n = data, n
        self._end = data + 8 * n + 8  # the shortest frame of this layout: empty velocity and effort
        self.parsed += 1
