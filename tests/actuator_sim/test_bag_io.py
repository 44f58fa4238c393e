"""Bags written by the project read back with rosbags and with the independent mcap reader."""

import numpy as np
import pytest
from mcap.reader import make_reader

from actuator_sim import bag_io
from actuator_sim.bag_io import BagError, BagWriter, FrameSerializer, read_frames, serialize_frame, topic_counts
from actuator_sim.channels import MEASUREMENT_CHANNELS


def test_fast_serializer_is_byte_identical_to_rosbags():
    ser = FrameSerializer(MEASUREMENT_CHANNELS)
    rng = np.random.default_rng(0)
    for stamp in (0, 1, 1_700_000_000_123_456_789):
        v = rng.normal(size=len(MEASUREMENT_CHANNELS))
        assert ser(stamp, v) == serialize_frame(stamp, MEASUREMENT_CHANNELS, v)
    for names in (["a"], ["ab", "cde", "f"], [f"ch{k}" for k in range(7)]):
        ser = FrameSerializer(names, frame_id="frame")
        v = rng.normal(size=len(names))
        assert ser(5, v) == serialize_frame(5, names, v, frame_id="frame")
    with pytest.raises(ValueError, match="expected 3 values"):
        FrameSerializer(["a", "b", "c"])(0, np.zeros(2))


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_write_and_read_back(tmp_path, storage):
    path = tmp_path / "bag"
    ser = FrameSerializer(["x", "y"])
    with BagWriter(path, storage) as bag:
        bag.add_topic("/actuator/measurements", bag_io.JOINT_STATE)
        for k in range(100):
            bag.write("/actuator/measurements", k * 1_000_000, ser(k * 1_000_000, [k, -k]))
    assert topic_counts(path) == {"/actuator/measurements": (bag_io.JOINT_STATE, 100)}
    frames = list(read_frames(path, "/actuator/measurements"))
    assert [f.stamp_ns for f in frames] == [k * 1_000_000 for k in range(100)]
    assert frames[42].as_dict() == {"x": 42.0, "y": -42.0}
    if storage == "mcap":
        (mcap_file,) = path.glob("*.mcap")
        with open(mcap_file, "rb") as fh:
            reader = make_reader(fh)
            summary = reader.get_summary()
            assert summary.statistics.message_count == 100
            schemas = {s.name for s in summary.schemas.values()}
            assert schemas == {"sensor_msgs/msg/JointState"}
            msgs = list(reader.iter_messages())
            assert [m.log_time for _, _, m in msgs] == [k * 1_000_000 for k in range(100)]


def test_bad_bags_are_refused_with_a_reason(tmp_path):
    with pytest.raises(BagError, match="no such bag"):
        topic_counts(tmp_path / "missing")
    (tmp_path / "plain").mkdir()
    with pytest.raises(BagError, match="not a rosbag2 directory"):
        topic_counts(tmp_path / "plain")
    path = tmp_path / "bag"
    with BagWriter(path) as bag:
        bag.add_topic("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray")
    with pytest.raises(BagError, match="no topic /actuator/measurements"):
        list(read_frames(path, "/actuator/measurements"))
    with pytest.raises(BagError, match="has type diagnostic_msgs/msg/DiagnosticArray"):
        list(read_frames(path, "/diagnostics"))
    with pytest.raises(BagError, match="already exists"):
        BagWriter(path)
    broken = tmp_path / "broken"
    broken.mkdir()
    (broken / "metadata.yaml").write_text("rosbag2_bagfile_information: [\n")
    with pytest.raises(BagError, match="cannot open bag"):
        topic_counts(broken)


def _recording(path, frames: int = 3000) -> None:
    ser = FrameSerializer(MEASUREMENT_CHANNELS)
    with BagWriter(path) as bag:
        bag.add_topic("/actuator/measurements", bag_io.JOINT_STATE)
        for k in range(frames):
            values = np.full(len(MEASUREMENT_CHANNELS), float(k))
            bag.write("/actuator/measurements", k * 1_000_000, ser(k * 1_000_000, values))


@pytest.mark.parametrize("cut", [None, 0.92, 0.5])
def test_a_recording_killed_at_any_moment_opens_with_what_it_holds(tmp_path, cut):
    """A recorder killed with SIGKILL leaves no metadata.yaml and (cut) an MCAP file without its
    summary: open_bag, and with it bag_summary, replay_node and fdi_analyze, read what it holds."""
    from actuator_sim.tools.bag_summary import summarize

    path = tmp_path / "killed"
    _recording(path)
    (path / "metadata.yaml").unlink()
    (mcap,) = path.glob("*.mcap")
    if cut is not None:
        mcap.write_bytes(mcap.read_bytes()[:int(mcap.stat().st_size * cut)])
    source = bag_io.open_bag(path)
    assert source.storage == mcap and "no metadata.yaml" in source.damage
    n = source.require("/actuator/measurements")
    if cut is None:
        assert n == 3000 and "complete" in source.damage
        stamps = [f.stamp_ns for f in read_frames(source, "/actuator/measurements")]
        assert stamps == [k * 1_000_000 for k in range(3000)]
    else:
        assert 3000 * cut * 0.9 < n < 3000 and "storage damaged" in source.damage
        got = []
        with pytest.raises(bag_io.StorageDamaged):
            for f in read_frames(source, "/actuator/measurements"):
                got.append(f.values[0])
        assert got == list(range(n))  # every whole message before the damage, in order
    s = summarize(str(path))
    assert s["measurements"]["samples"] == n and s["damage"] == source.damage


def test_the_mcap_walker_recovers_a_cut_chunk_the_stream_reader_loses(tmp_path):
    """Why actuator_sim.mcap_salvage and not mcap's StreamReader (its docstring)."""
    import io

    from mcap.records import Message
    from mcap.stream_reader import StreamReader

    path = tmp_path / "b"
    _recording(path, 1000)
    (mcap,) = path.glob("*.mcap")
    data = mcap.read_bytes()[:int(mcap.stat().st_size * 0.6)]
    mcap.write_bytes(data)
    streamed = 0
    with pytest.raises(Exception):  # noqa: B017 (mcap.exceptions.EndOfFile)
        for r in StreamReader(io.BytesIO(data)).records:
            streamed += isinstance(r, Message)
    (path / "metadata.yaml").unlink()
    assert streamed == 0 and bag_io.open_bag(path).topics["/actuator/measurements"][1] > 550
