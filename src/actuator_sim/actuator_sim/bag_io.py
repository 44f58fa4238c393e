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


@dataclass
class BagSource:
    """A recording opened for reading, whatever state it was left in: the one way the project's
    tools open a bag (``bag_summary``, ``replay_node``, ``fdi_analyze`` and the helpers below).

    A complete rosbag2 directory is read through rosbags. A directory whose ``metadata.yaml`` is
    missing (a recorder killed with SIGKILL never writes it) or unusable, or whose MCAP file
    rosbags cannot open (cut off part-way: no summary, no footer), is read from its MCAP file
    record by record up to the damage (:mod:`actuator_sim.mcap_salvage`; ``damage`` says what is
    wrong). ``topics``: ``{topic: (msgtype, readable messages)}``."""

    path: Path
    topics: dict[str, tuple[str, int]]
    storage: Path | None = None  # the MCAP file read record by record, or None (rosbags)
    damage: str = ""

    def messages(self, topics: Sequence[str] | None = None) -> Iterator[tuple[str, int, bytes]]:
        """``(topic, receive time ns, cdr)`` of ``topics`` (default: all), in bag order. For a
        damaged recording, :class:`~actuator_sim.mcap_salvage.StorageDamaged` is raised where it
        breaks off, after every message before it."""
        wanted = None if topics is None else set(topics)
        if self.storage is not None:
            for t, _msgtype, t_ns, raw in salvage_messages(self.storage):
                if wanted is None or t in wanted:
                    yield t, t_ns, raw
            return
        reader = open_reader(self.path)
        try:
            conns = [c for c in reader.connections if wanted is None or c.topic in wanted]
            for conn, t_ns, raw in reader.messages(connections=conns):
                yield conn.topic, t_ns, raw
        finally:
            reader.close()

    def require(self, topic: str, msgtype: str = JOINT_STATE) -> int:
        """The number of messages of ``topic``; BagError when it is missing or of another type."""
        if topic not in self.topics:
            have = ", ".join(sorted(self.topics)) or "none"
            raise BagError(f"{self.path}: no topic {topic} (topics: {have})"
                           + (f"; {self.damage}" if self.damage else ""))
        if self.topics[topic][0] != msgtype:
            raise BagError(f"{self.path}: {topic} has type {self.topics[topic][0]}, expected {msgtype}")
        return self.topics[topic][1]


def open_bag(path: str | Path) -> BagSource:
    """Open a recording (:class:`BagSource`), or raise BagError saying why it cannot be read."""
    path = Path(path)
    if not path.exists():
        raise BagError(f"{path}: no such bag")
    if path.is_file():
        if path.suffix != ".mcap":
            raise BagError(f"{path}: not a rosbag2 directory or an MCAP file")
        mcaps, why = [path], "an MCAP file without its bag directory"
    else:
        mcaps = sorted(path.glob("*.mcap"))
        if (path / "metadata.yaml").is_file():
            try:
                reader = open_reader(path)
            except BagError as e:
                if not mcaps:
                    raise
                why = f"rosbags cannot open it ({str(e).removeprefix(f'{path}: ')})"
            else:
                try:
                    return BagSource(path, {c.topic: (c.msgtype, c.msgcount) for c in reader.connections})
                finally:
                    reader.close()
        elif mcaps:
            why = "no metadata.yaml (the recording was never closed: its recorder was killed?)"
        else:
            raise BagError(f"{path}: not a rosbag2 directory (no metadata.yaml)")
    topics, damage = salvage_counts(mcaps[0])
    name = mcaps[0].name
    text = (f"storage damaged ({why}); read from {name} up to the damage: {damage}" if damage
            else f"{why}; read from {name}, which is complete")
    return BagSource(path, topics, mcaps[0], text)


def salvage_counts(storage: Path) -> tuple[dict[str, tuple[str, int]], str]:
    """{topic: (msgtype, readable messages)} of an MCAP file read record by record, and what is
    damaged (empty: the file is complete)."""
    counts: dict[str, list] = {}
    try:
        for topic, msgtype, _, _ in salvage_messages(storage):
            counts.setdefault(topic, [msgtype, 0])[1] += 1
    except StorageDamaged as e:
        return {t: (m, n) for t, (m, n) in counts.items()}, str(e)
    return {t: (m, n) for t, (m, n) in counts.items()}, ""


def read_frames(path: str | Path | BagSource, topic: str) -> Iterator[Frame]:
    """Named-channel frames of one topic, in bag order (:func:`open_bag`: a damaged recording is
    read up to the damage, where :class:`~actuator_sim.mcap_salvage.StorageDamaged` is raised)."""
    source = path if isinstance(path, BagSource) else open_bag(path)
    source.require(topic)
    decoder = FrameDecoder()
    for _topic, t_ns, raw in source.messages([topic]):
        yield _frames(decoder, raw, t_ns)


def topic_counts(path: str | Path) -> dict[str, tuple[str, int]]:
    """{topic: (msgtype, message count)} of a recording (readable messages, for a damaged one)."""
    return open_bag(path).topics
