"""The lean frame decoder (actuator_sim.frame_codec) reads what rclpy and rosbags write."""

import numpy as np
import pytest

from actuator_sim.bag_io import FrameSerializer, serialize_frame
from actuator_sim.channels import MEASUREMENT_CHANNELS
from actuator_sim.frame_codec import FrameDecoder, FrameError


@pytest.mark.parametrize("names,frame_id", [
    (MEASUREMENT_CHANNELS, ""),
    (("a",), "base"),  # odd string lengths: every alignment case
    (("ab", "abc", "abcd", "abcde"), "xyz"),
    ((), ""),
    (tuple(f"secondary.f_{k}.alarm_mean" for k in range(150)), "parity"),
])
def test_decodes_what_rosbags_serializes(names, frame_id):
    rng = np.random.default_rng(1)
    dec = FrameDecoder()
    for stamp in (0, 1_234_567_891_011, 5):
        values = rng.normal(size=len(names)) * 1e6
        t, n, v = dec.decode(serialize_frame(stamp, names, values, frame_id))
        assert t == stamp and n == tuple(names) and np.array_equal(v, values)
    assert dec.parsed == 1  # one layout: parsed once, then read from the cached layout


def test_decodes_what_rclpy_serializes_whatever_its_padding_bytes():
    """rclpy leaves CDR padding uninitialized: the layout cache must not depend on it."""
    from rclpy.serialization import deserialize_message, serialize_message
    from sensor_msgs.msg import JointState

    dec = FrameDecoder()
    ours = FrameSerializer(MEASUREMENT_CHANNELS)
    for k in range(5):
        values = np.linspace(-1, 1, len(MEASUREMENT_CHANNELS)) * (k + 1)
        msg = JointState(name=list(MEASUREMENT_CHANNELS), position=values.tolist())
        msg.header.stamp.sec, msg.header.stamp.nanosec = 12, 345 + k
        raw = serialize_message(msg)
        t, n, v = dec.decode(raw)
        assert (t, n) == (12_000_000_345 + k, MEASUREMENT_CHANNELS) and np.array_equal(v, values)
        mine = ours(t, values)  # the publishers' fast serializer: the same message for rclpy
        back = deserialize_message(mine, JointState)
        assert tuple(back.name) == MEASUREMENT_CHANNELS and np.array_equal(back.position, values)
        assert dec.decode(mine)[0] == t
    assert dec.parsed == 1


def test_a_changed_layout_is_parsed_again():
    dec = FrameDecoder()
    first = dec.decode(serialize_frame(1, ("a", "b"), [1.0, 2.0]))[1]
    assert dec.decode(serialize_frame(2, ("a", "c"), [3.0, 4.0]))[1:][0] == ("a", "c")
    assert dec.decode(serialize_frame(3, ("a", "b", "c"), [1.0, 2.0, 3.0]))[2].tolist() == [1.0, 2.0, 3.0]
    assert dec.parsed == 3 and first == ("a", "b")


@pytest.mark.parametrize("cut", [3, 10, 20, 40, -9])
def test_truncated_or_garbage_bytes_are_refused_with_the_place(cut):
    raw = serialize_frame(7, MEASUREMENT_CHANNELS, np.zeros(len(MEASUREMENT_CHANNELS)))
    with pytest.raises(FrameError, match=r"truncated|malformed|not a little-endian|does not fit"):
        FrameDecoder().decode(raw[:cut])


@pytest.mark.parametrize("cut", [1, 4, 5, 8, 9, 12])
def test_a_frame_cut_near_its_end_is_refused_also_once_padded_to_4_bytes(cut):
    """DDS pads a payload to 4 bytes: a cut into the last value or the velocity and effort
    counts could still hold every position (seen live: 13 of 1473 truncated frames passed)."""
    raw = serialize_frame(7, MEASUREMENT_CHANNELS, np.ones(len(MEASUREMENT_CHANNELS)))
    short = bytes(raw)[:-cut]
    padded = short + bytes(-len(short) % 4)
    dec = FrameDecoder()
    dec.decode(raw)  # the layout cached: the fast path must refuse them too
    for frame in (short, padded) if padded != bytes(raw) else (short,):  # (a zero byte cut and put back: the frame)
        with pytest.raises(FrameError, match="truncated"):
            dec.decode(frame)
        with pytest.raises(FrameError, match="truncated"):
            FrameDecoder().decode(frame)


def test_names_and_positions_must_pair():
    from rosbags.typesys import Stores, get_typestore
    ts = get_typestore(Stores.ROS2_JAZZY)
    js, hd, tm = (ts.types[k] for k in ("sensor_msgs/msg/JointState", "std_msgs/msg/Header",
                                        "builtin_interfaces/msg/Time"))
    msg = js(header=hd(stamp=tm(sec=0, nanosec=0), frame_id=""), name=["a", "b"], position=np.zeros(1),
             velocity=np.zeros(0), effort=np.zeros(0))
    with pytest.raises(FrameError, match="2 names but 1 positions"):
        FrameDecoder().decode(ts.serialize_cdr(msg, "sensor_msgs/msg/JointState"))
