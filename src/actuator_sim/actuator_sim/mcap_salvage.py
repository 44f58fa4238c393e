"""Read what is left of a damaged MCAP storage file (truncated recording, a crash mid-write).

A complete MCAP file ends with a summary and a footer that ``rosbags`` needs to open it; a file
cut off part-way has neither. :func:`salvage_messages` walks the records from the start instead
(MCAP spec: magic, then ``opcode u8 | length u64 | content`` records; uncompressed chunks hold
the same records), yields every message up to the damage and then raises :class:`StorageDamaged`
saying where the file broke off (a complete file, read this way because its bag directory lacks
its metadata, ends without it). Compressed chunks are not salvaged (the writers here do not
compress).

Why not the ``mcap`` library's stream reader: it reads a chunk record whole, and rosbags writes
chunks of 1 MiB — a recording of 1000 measurement frames is one chunk; cut at 60 %, the stream
reader recovered none of them (``mcap.exceptions.EndOfFile``), this walker every whole message
of the cut chunk, 623 (2026-12-19; ``tests/actuator_sim/test_bag_io.py``).
"""

from __future__ import annotations

import struct
from collections.abc import Iterator
from pathlib import Path

MAGIC = b"\x89MCAP0\r\n"
OP_SCHEMA, OP_CHANNEL, OP_MESSAGE, OP_CHUNK, OP_DATA_END, OP_FOOTER = 0x03, 0x04, 0x05, 0x06, 0x0F, 0x02


class StorageDamaged(RuntimeError):
    """The storage file breaks off; the messages before the damage were yielded."""


def _string(buf: bytes, pos: int) -> tuple[str, int]:
    (n,) = struct.unpack_from("<I", buf, pos)
    return buf[pos + 4:pos + 4 + n].decode(), pos + 4 + n


class _Walker:
    def __init__(self) -> None:
        self.schemas: dict[int, str] = {}
        self.channels: dict[int, tuple[str, str]] = {}  # id -> (topic, msgtype)
        self.messages = 0
        self.complete = False  # the data section ended (data end or footer record): nothing is missing

    def records(self, buf: bytes, pos: int, end: int, partial: bool = False) -> Iterator[tuple[str, str, int, bytes]]:
        """Records in ``buf[pos:end]``; ``partial``: the range is a cut chunk, stop at the first cut record."""
        while pos < end:
            if pos + 9 > end:
                if partial:
                    return
                raise StorageDamaged(f"a record header is cut off at byte {pos}")
            op = buf[pos]
            (length,) = struct.unpack_from("<Q", buf, pos + 1)
            body, nxt = pos + 9, pos + 9 + length
            if nxt > end and partial:
                return
            if nxt > end and op != OP_CHUNK:  # a cut chunk still holds whole messages: read them first
                raise StorageDamaged(f"a record (opcode 0x{op:02x}, {length} bytes) is cut off at byte {pos}")
            if op == OP_SCHEMA:
                (sid,) = struct.unpack_from("<H", buf, body)
                self.schemas[sid], _ = _string(buf, body + 2)
            elif op == OP_CHANNEL:
                cid, sid = struct.unpack_from("<HH", buf, body)
                topic, _ = _string(buf, body + 4)
                self.channels[cid] = (topic, self.schemas.get(sid, ""))
            elif op == OP_MESSAGE:
                cid, _seq, log_time, _pub = struct.unpack_from("<HIQQ", buf, body)
                topic, msgtype = self.channels.get(cid, ("", ""))
                self.messages += 1
                yield topic, msgtype, log_time, bytes(buf[body + 22:nxt])
            elif op == OP_CHUNK:
                comp, p = _string(buf, body + 28)
                (n,) = struct.unpack_from("<Q", buf, p)
                if comp:
                    raise StorageDamaged(f"chunk at byte {pos} is {comp}-compressed: not salvaged")
                yield from self.records(buf, p + 8, min(p + 8 + n, nxt, end), partial=nxt > end)
                if nxt > end:
                    raise StorageDamaged(f"the chunk at byte {pos} is cut off")
            elif op in (OP_DATA_END, OP_FOOTER):
                self.complete = True
                return
            pos = nxt


def salvage_messages(path: str | Path) -> Iterator[tuple[str, str, int, bytes]]:
    """``(topic, msgtype, log_time_ns, cdr)`` of every message before the damage, in file order;
    raises :class:`StorageDamaged` at the damage (or if the file is not MCAP at all)."""
    buf = Path(path).read_bytes()
    if not buf.startswith(MAGIC):
        raise StorageDamaged(f"{path}: not an MCAP file (bad magic)")
    w = _Walker()
    try:
        yield from w.records(buf, len(MAGIC), len(buf))
    except struct.error:
        raise StorageDamaged(f"{path}: a record is malformed after {w.messages} messages") from None
    except StorageDamaged as e:
        raise StorageDamaged(f"{Path(path).name}: {e} (after {w.messages} messages)") from None
    if not w.complete:
        raise StorageDamaged(f"{Path(path).name}: no summary or footer: the file ends after {w.messages} messages")
