"""rosbag2 bags (metadata version 9; MCAP by default, sqlite3 on request) through ``rosbags``.

ROS-free: the offline ``simulate`` tool writes bags with it, ``bag_recorder`` writes the raw CDR
it receives with it, and the analysis tools read frames back with it. Types come from
``Stores.ROS2_JAZZY`` (``Stores.LATEST`` is Kilted).
"""

from __future__ import annotations

import struct
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from rosbags.rosbag2 import Reader, StoragePlugin, Writer
from rosbags.rosbag2.metadata import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
from rosbags.typesys import Stores, get_typestore

from .frame_codec import FrameDecoder, FrameError
from .mcap_salvage import StorageDamaged, salvage_messages

JOINT_STATE = "sensor_msgs/msg/JointState"
TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
STORAGES = {"mcap": StoragePlugin.MCAP, "sqlite3": StoragePlugin.SQLITE3}

_JS = TYPESTORE.types[JOINT_STATE]
_HEADER = TYPESTORE.types["std_msgs/msg/Header"]
_TIME = TYPESTORE.types["builtin_interfaces/msg/Time"]
_EMPTY = np.zeros(0)
_STAMP = struct.Struct("<iI")


class BagError(RuntimeError):
    """A bag that cannot be read or written; the message says why."""


def qos(reliable: bool = True, transient_local: bool = False, depth: int = 50) -> Qos:
    """The offered QoS recorded in metadata.yaml (what `ros2 bag play` re-offers)."""
    never = QosTime(sec=0, nsec=0)
    return Qos(QosHistory.KEEP_LAST, depth,
               QosReliability.RELIABLE if reliable else QosReliability.BEST_EFFORT,
               QosDurability.TRANSIENT_LOCAL if transient_local else QosDurability.VOLATILE,
               never, never, QosLiveliness.AUTOMATIC, never, False)


def serialize_frame(stamp_ns: int, names: Sequence[str], values: np.ndarray | Sequence[float],
                    frame_id: str = "") -> bytes:
    """CDR bytes of a named-channel frame (sensor_msgs/JointState, name[k] <-> position[k])."""
    sec, nsec = divmod(int(stamp_ns), 1_000_000_000)
    msg = _JS(header=_HEADER(stamp=_TIME(sec=sec, nanosec=nsec), frame_id=frame_id), name=list(names),
              position=np.asarray(values, dtype=float), velocity=_EMPTY, effort=_EMPTY)
    return TYPESTORE.serialize_cdr(msg, JOINT_STATE)


class FrameSerializer:
    """Fast CDR serialization of frames whose channel names do not change.

    The bytes up to ``position`` depend only on the names, so they are built once (by rosbags)
    and only the stamp and the values are written per message. Identical output to
    :func:`serialize_frame` (checked by a test).
    """

    def __init__(self, names: Sequence[str], frame_id: str = "") -> None:
        self.names = tuple(names)
        n = len(self.names)
        template = serialize_frame(0, self.names, np.zeros(n), frame_id)
        # layout tail: position data (8n bytes, 8-aligned), velocity count (4), effort count (4)
        self._data = len(template) - 8 - 8 * n
        self._template = bytearray(template)
        self._n = n

    def __call__(self, stamp_ns: int, values: np.ndarray) -> bytes:
        if len(values) != self._n:
            raise ValueError(f"expected {self._n} values, got {len(values)}")
        buf = self._template[:]
        sec, nsec = divmod(int(stamp_ns), 1_000_000_000)
        _STAMP.pack_into(buf, 4, sec, nsec)
        buf[self._data:self._data + 8 * self._n] = np.asarray(values, dtype="<f8").tobytes()
        return bytes(buf)


@dataclass
class Frame:
    stamp_ns: int  # header.stamp
    received_ns: int  # bag timestamp
    names: Sequence[str]  # one tuple object for all frames of one channel layout
    values: np.ndarray

    def as_dict(self) -> dict[str, float]:
        return dict(zip(self.names, self.values.tolist()))


class BagWriter:
    """Thin wrapper of rosbags' Writer with topic bookkeeping and message counts."""

    def __init__(self, path: str | Path, storage: str = "mcap") -> None:
        if storage not in STORAGES:
            raise BagError(f"storage must be one of {', '.join(STORAGES)}, got {storage!r}")
        self.path = Path(path)
        if self.path.exists():
            raise BagError(f"{self.path} already exists: refusing to overwrite a bag")
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._writer = Writer(self.path, version=9, storage_plugin=STORAGES[storage])
            self._writer.open()
        except OSError as e:  # an unwritable place: one line for the user, not a traceback
            raise BagError(f"{self.path}: cannot create the bag ({e.strerror or e})") from None
        self._conns: dict[str, object] = {}
        self.counts: dict[str, int] = {}

    def add_topic(self, topic: str, msgtype: str, offered_qos: Qos | None = None) -> None:
        if topic in self._conns:
            return
        if msgtype not in TYPESTORE.types:
            raise BagError(f"{topic}: message type {msgtype} is not known to the Jazzy type store")
        self._conns[topic] = self._writer.add_connection(
            topic, msgtype, typestore=TYPESTORE, serialization_format="cdr",
            offered_qos_profiles=[offered_qos or qos()])
        self.counts[topic] = 0

    def write(self, topic: str, timestamp_ns: int, data: bytes | memoryview) -> None:
        self._writer.write(self._conns[topic], int(timestamp_ns), bytes(data))
        self.counts[topic] += 1

    def write_frame(self, topic: str, stamp_ns: int, names: Sequence[str], values) -> None:
        self.write(topic, stamp_ns, serialize_frame(stamp_ns, names, values))

    def close(self) -> None:
        if self._writer is not None:
            self._writer.close()
            self._writer = None

    def __enter__(self) -> BagWriter:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def open_reader(path: str | Path) -> Reader:
    """Open a rosbag2 directory for reading, or raise BagError saying what is wrong."""
    path = Path(path)
    if not path.exists():
        raise BagError(f"{path}: no such bag")
    if not path.is_dir() or not (path / "metadata.yaml").is_file():
        raise BagError(f"{path}: not a rosbag2 directory (no metadata.yaml)")
    try:
        reader = Reader(path)
        reader.open()
    except Exception as e:  # rosbags raises several types for damaged bags
        raise BagError(f"{path}: cannot open bag: {e}") from None
    return reader


def header_stamp(cdr: bytes | memoryview) -> tuple[int, int]:
    """(sec, nanosec) of the header stamp of a CDR-serialized stamped message (JointState, ...):
    the first field after the 4-byte CDR encapsulation header, read without deserializing."""
    return _STAMP.unpack_from(cdr, 4)


def _deserialize_frame(raw: bytes, t_ns: int) -> Frame:
    msg = TYPESTORE.deserialize_cdr(raw, JOINT_STATE)
    st = msg.header.stamp
    return Frame(st.sec * 1_000_000_000 + st.nanosec, t_ns, tuple(msg.name), np.asarray(msg.position))


def _frames(decoder: FrameDecoder, raw: bytes, t_ns: int) -> Frame:
    """A frame by the lean decoder (the live nodes' path, some 20x faster than building the
    message); what it refuses (big-endian CDR, another layout) goes through rosbags."""
    try:
        stamp, names, values = decoder.decode(raw)
    except FrameError:
        return _deserialize_frame(raw, t_ns)
    return Frame(stamp, t_ns, names, values)


def damaged_mcap(path: str | Path) -> Path | None:
    """The MCAP storage file of a bag directory that rosbags cannot open (None: not that case)."""
    path = Path(path)
    files = sorted(path.glob("*.mcap")) if path.is_dir() and (path / "metadata.yaml").is_file() else []
    if not files:
        return None
    try:
        open_reader(path).close()
    except BagError:
        return files[0]
    return None


def salvage_counts(storage: Path) -> tuple[dict[str, tuple[str, int]], str]:
    """{topic: (msgtype, readable messages)} of a damaged MCAP file, and what is damaged."""
    counts: dict[str, list] = {}
    try:
        for topic, msgtype, _, _ in salvage_messages(storage):
            counts.setdefault(topic, [msgtype, 0])[1] += 1
    except StorageDamaged as e:
        return {t: (m, n) for t, (m, n) in counts.items()}, str(e)
    return {t: (m, n) for t, (m, n) in counts.items()}, ""


def read_frames(path: str | Path, topic: str, salvage: bool = False) -> Iterator[Frame]:
    """Named-channel frames of one topic, in bag order. With ``salvage``, a bag whose MCAP file
    rosbags cannot open (truncated) is read record by record up to the damage, where
    :class:`~actuator_sim.mcap_salvage.StorageDamaged` is raised."""
    storage = damaged_mcap(path) if salvage else None
    decoder = FrameDecoder()
    if storage is not None:
        for t, msgtype, t_ns, raw in salvage_messages(storage):
            if t == topic:
                if msgtype != JOINT_STATE:
                    raise BagError(f"{path}: {topic} has type {msgtype}, expected {JOINT_STATE}")
                yield _frames(decoder, raw, t_ns)
        return
    reader = open_reader(path)
    try:
        conns = [c for c in reader.connections if c.topic == topic]
        if not conns:
            have = ", ".join(sorted({c.topic for c in reader.connections})) or "none"
            raise BagError(f"{path}: no topic {topic} (topics: {have})")
        if conns[0].msgtype != JOINT_STATE:
            raise BagError(f"{path}: {topic} has type {conns[0].msgtype}, expected {JOINT_STATE}")
        for _conn, t_ns, raw in reader.messages(connections=conns):
            yield _frames(decoder, raw, t_ns)
    finally:
        reader.close()


def topic_counts(path: str | Path) -> dict[str, tuple[str, int]]:
    """{topic: (msgtype, message count)} from the bag's metadata."""
    reader = open_reader(path)
    try:
        return {c.topic: (c.msgtype, c.msgcount) for c in reader.connections}
    finally:
        reader.close()
