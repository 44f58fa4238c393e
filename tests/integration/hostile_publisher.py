#!/usr/bin/env python3
"""A hostile source for hostile_input_test.sh: a healthy simulated run on /actuator/measurements
with seeded bad frames after every good one, while it watches what the diagnosis publishes.

    hostile_publisher.py --seconds 5 [--bad-per-good 2] [--seed 7] [--fusion-bad 3000]

Bad frames (issue 13): non-finite and absurd finite values, duplicate channel names, name and
position counts that differ (23 names and 10 or 22 positions), truncated CDR bytes, repeated
and reordered stamps, wild stamps (a day ahead, a second back and more). It waits until ekf_node
and parity_node subscribe, publishes 1 kHz of frames in wall time, good and bad alike (a third
of them good with --bad-per-good 2: 15 s for a 5 s run), then listens until every output has
reached the run's end in sample time (at most 60 s). Prints JSON: what it sent, and per output
topic the frames received and any value that is not finite (the NIS window mean's NaN before
its window has an update excepted: it means "not yet") or absurd (|v| > 1e10).

Then, with ``--fusion-bad N``, the decision stage's input contract (fdi_fusion.input_check): N
seeded bad frames on ``/parity/residuals`` and the three estimate topics, copies of the last
frames the nodes published with one thing broken (a non-finite or absurd value, a flag beyond
0..1, an alarm flag without its partner, a parameter beyond the range the EKF clamps it to,
a duplicate name), stamped as the next samples: fusion_node must refuse every one.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time

import numpy as np
import rclpy
from sensor_msgs.msg import JointState

from actuator_sim.bag_io import FrameSerializer
from actuator_sim.channels import MEASUREMENT_CHANNELS, TOPIC_MEASUREMENTS, TOPIC_RESIDUALS, ekf_topic
from actuator_sim.frame_codec import FrameDecoder
from actuator_sim.ros import main as ros_main
from actuator_sim.ros import qos as ros_qos
from actuator_sim.scenario import from_mapping
from actuator_sim.simulator import Simulator

MS = 1_000_000
KINDS = ("non_finite", "absurd", "duplicate_names", "count_mismatch", "truncated", "reordered", "wild_stamp")
ABSURD = 1e10


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--bad-per-good", type=int, default=2, help="bad frames after each good one")
    ap.add_argument("--fusion-bad", type=int, default=0, help="bad residual and estimate frames for fusion_node")
    a = ap.parse_args()
    sc = from_mapping({"name": "hostile", "duration": a.seconds, "seed": a.seed,
                       "profile": {"type": "pilot", "amplitude": 0.01, "bandwidth": 2.0, "mean_interval": 0.6}})
    sim = Simulator(sc)
    rows = [sim.step().copy() for _ in range(sc.samples)]
    rng = np.random.default_rng(a.seed)
    names = MEASUREMENT_CHANNELS
    serialize = FrameSerializer(names)
    dup = list(names)
    dup[names.index("yS4")] = "yS2"
    serialize_dup = FrameSerializer(dup)

    rclpy.init()
    node = rclpy.create_node("hostile_publisher")
    pub = node.create_publisher(JointState, TOPIC_MEASUREMENTS, ros_qos.stream())
    seen: dict[str, dict] = {}
    last: dict[str, tuple] = {}  # the newest frame of each watched topic (stamp, names, values)

    def watch(topic: str, skip_nan: tuple[str, ...] = ()) -> None:
        decoder, stats = FrameDecoder(), {"frames": 0, "nonfinite": [], "absurd": []}
        seen[topic] = stats

        def on_msg(cdr: bytes) -> None:
            stamp, ns, values = decoder.decode(cdr)
            last[topic] = (stamp, ns, values)
            stats["frames"] += 1
            for n, v in zip(ns, values):
                if not math.isfinite(v) and n not in skip_nan and len(stats["nonfinite"]) < 5:
                    stats["nonfinite"].append(f"{n}={v} at {stamp * 1e-9:.3f} s")
                elif math.isfinite(v) and abs(v) > ABSURD and len(stats["absurd"]) < 5:
                    stats["absurd"].append(f"{n}={v:.3g} at {stamp * 1e-9:.3f} s")

        # taken with drain() in the publishing loop: one spin_once per sample fell behind the
        # residuals (1 kHz) and the estimates, and the 5000-frame history overflowed. The
        # subscription's own callback counts too: the spin_once of the waits takes a frame when
        # one is ready. Symptom: with a no-op callback there, every frame spin_once took was lost
        # uncounted, most of them at the end, when the lagging filters' last frames come in
        # (CI stop 25: 192, 214 and 232 of 250 estimate frames seen; ekf_node had published all)
        subs.append((node.create_subscription(JointState, topic, on_msg, ros_qos.stream(), raw=True), on_msg))

    subs: list = []

    def take() -> None:
        for sub, handler in subs:
            ros_main.drain(sub, handler, limit=100_000)

    for f in ("ddv", "cyl1", "cyl2"):
        watch(ekf_topic(f), skip_nan=("nis_window_mean",))
    watch(TOPIC_RESIDUALS)

    # the watcher matched to every output too before the first frame: a quiet run that matched
    # /parity/residuals late saw 4800 of the 4991 frames (2026-12-23), 0.2 s of the run missed
    def unmatched() -> str | None:
        if pub.get_subscription_count() < 2:
            return "ekf_node and parity_node did not subscribe within 60 s"
        if any(sub.get_publisher_count() < 1 for sub, _ in subs):
            return "the watcher matched no publisher of an output within 60 s"
        return None

    t_end = time.monotonic() + 60.0
    while unmatched() and time.monotonic() < t_end:
        rclpy.spin_once(node, timeout_sec=0.05)
    if (why := unmatched()) is not None:
        print(json.dumps({"error": why}))
        return 1

    sent = dict.fromkeys(KINDS, 0)
    publish_bad = _bad_frames(pub, serialize, serialize_dup, names, rng, sent)
    start = time.monotonic()
    for k, row in enumerate(rows):
        stamp = k * MS
        pub.publish(serialize(stamp, row))
        for _ in range(a.bad_per_good):
            publish_bad(k, stamp, row)
        if k % 10 == 0:
            take()
        # 1 kHz of frames, the contract's rate, so that a node that lags has the 5 s its
        # measurement history holds. Symptom: at 1 kHz of good samples (3 kHz of frames) ekf_node
        # and parity_node took 0.5 core each and the publisher 1; with the unit tests beside
        # (a fresh clone, 2026-12-24) ekf_node fell more than the history's 1.7 s of that stream
        # behind, lost 2008 frames, and two wild stamps that the loss had put next to each
        # other passed as a new time base: 4354 of 5001 good samples processed
        rest = start + (k + 1) * (1 + a.bad_per_good) * 1e-3 - time.monotonic()
        if rest > 0:
            time.sleep(rest)
    pub.publish(serialize(len(rows) * MS, rows[-1]))  # a last good frame: a held wild stamp is refused by it
    # until every output has reached the run's end in sample time (its newest frame stamped 0.1 s
    # or less before the last regular sample; each topic comes in order), at most 60 s. Symptom:
    # it waited 3 s of wall time, and a fresh-clone run with --busy (two pytest workers and a
    # spinning process beside, 2026-12-24) counted 216 of the DDV filter's 250 estimate frames
    # while ekf_node, which lagged behind, processed all 5001 good samples. 0.1 s, not one
    # estimate period: the filters' last frames came at 4.955 s (DDV) and 4.975 s (cylinders) of a
    # run whose last regular sample is at 4.999 s, and an end at 4.979 s made every run wait 60 s.
    # Under three spinning processes the DDV's newest frame seen stayed at 4.835 s for the whole
    # 60 s (236 of 250 seen, the check passes); ending after 2 s without a frame instead saw only
    # 189 there: the frames come in late bursts under such load, so the cap, not silence, ends it
    end_ns = (len(rows) - 101) * MS
    t_end = time.monotonic() + 60.0
    while time.monotonic() < t_end and any(last.get(t, (-1,))[0] < end_ns for t in seen):
        rclpy.spin_once(node, timeout_sec=0.05)
        take()
    for _ in range(10):  # and what is still on its way within 0.5 s
        rclpy.spin_once(node, timeout_sec=0.05)
        take()
    for sub, _ in subs:  # the counts end here: the fusion phase publishes its own bad frames there
        node.destroy_subscription(sub)
    out = {"good": len(rows) + 1, "bad": sum(sent.values()), "sent": sent, "seen": seen}
    if a.fusion_bad:
        out["fusion"] = _fusion_phase(node, last, a.fusion_bad, rng)
        if "error" in out["fusion"]:
            print(json.dumps(out))
            return 1
    print(json.dumps(out))
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


def _bad_frames(pub, serialize, serialize_dup, names, rng, sent):
    """publish_bad(k, stamp, row): one seeded bad frame next to the good frame ``row``."""

    def publish_bad(k: int, stamp: int, row) -> None:
        kind = KINDS[int(rng.integers(len(KINDS)))]
        sent[kind] += 1
        bad = row.copy()
        j = int(rng.integers(len(names)))
        if kind == "non_finite":
            bad[j] = float(rng.choice([math.nan, math.inf, -math.inf]))
            pub.publish(serialize(stamp, bad))
        elif kind == "absurd":
            bad[j] = float(rng.choice([-1.0, 1.0]) * 10.0 ** rng.uniform(9, 308))
            pub.publish(serialize(stamp + MS // 2, bad))
        elif kind == "duplicate_names":
            pub.publish(serialize_dup(stamp + MS // 2, bad))
        elif kind == "count_mismatch":
            n = int(rng.choice([10, len(names) - 1]))
            msg = JointState(name=list(names), position=[float(x) for x in bad[:n]])
            msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp + MS // 2, 1_000_000_000)
            pub.publish(msg)
        elif kind == "truncated":
            cdr = serialize(stamp + MS // 2, bad)
            pub.publish(cdr[:int(rng.integers(4, len(cdr) - 8))])
        elif kind == "reordered":
            pub.publish(serialize(stamp - int(rng.integers(0, 50)) * MS, bad))
        else:  # a second to a day away, either way
            pub.publish(serialize(stamp + int(rng.choice([-1, 1]) * 10.0 ** rng.uniform(9.1, 13.9)), bad))

    return publish_bad


FUSION_KINDS = ("non_finite", "absurd", "flag_range", "unpaired_flag", "parameter_range", "duplicate_names")


def _fusion_phase(node, last: dict, n_bad: int, rng) -> dict:
    """Bad copies of the newest residual and estimate frames, to fusion_node (module doc)."""
    topics = [TOPIC_RESIDUALS] + [ekf_topic(f) for f in ("ddv", "cyl1", "cyl2")]
    if any(t not in last for t in topics):
        return {"error": f"no frame received on {', '.join(t for t in topics if t not in last)}"}
    pubs = {TOPIC_RESIDUALS: node.create_publisher(JointState, TOPIC_RESIDUALS, ros_qos.stream())}
    for t in topics[1:]:  # as ekf_node offers them (fusion_node asks for transient local)
        pubs[t] = node.create_publisher(JointState, t, ros_qos.latched(ros_qos.ESTIMATE_HISTORY))
    t_end = time.monotonic() + 30.0
    while any(p.get_subscription_count() < 1 for p in pubs.values()) and time.monotonic() < t_end:
        rclpy.spin_once(node, timeout_sec=0.05)
    if any(p.get_subscription_count() < 1 for p in pubs.values()):
        return {"error": "fusion_node did not subscribe to the residual and estimate topics within 30 s"}
    sent = dict.fromkeys(FUSION_KINDS, 0)
    for k in range(n_bad):
        topic = topics[0] if k % 2 == 0 else topics[1 + (k // 2) % 3]
        stamp, names, values = last[topic]
        names, values = list(names), values.copy()
        kind = FUSION_KINDS[int(rng.integers(len(FUSION_KINDS)))]
        j = int(rng.integers(len(names)))
        if kind == "non_finite":  # NaN is an estimate frame's "not yet": there, an infinity
            values[j] = math.inf if topic != TOPIC_RESIDUALS else float(rng.choice([math.nan, math.inf]))
        elif kind == "absurd":
            values[j] = float(rng.choice([-1.0, 1.0]) * 10.0 ** rng.uniform(12.5, 308))
        elif kind == "flag_range":
            j = next(i for i, n in enumerate(names) if n.endswith((".alarm_var", ".support")))
            values[j] = 1.0 + float(rng.uniform(0.1, 10.0))
        elif kind in ("unpaired_flag", "parameter_range"):  # the residual and the estimate variant
            if topic == TOPIC_RESIDUALS:
                kind = "unpaired_flag"
                j = next(i for i, n in enumerate(names) if n.endswith(".alarm_var"))
                del names[j]
                values = np.delete(values, j)
            else:
                kind = "parameter_range"
                j = names.index("coil_resistance_1" if topic == ekf_topic("ddv") else "inner_leakage")
                values[j] = -1.0
        else:
            names[j] = names[(j + 1) % len(names)]
        sent[kind] += 1
        # the next sample's stamp: accepted by the stamp rules were its values good
        pubs[topic].publish(FrameSerializer(names)(stamp + (k + 1) * MS, values))
        if k % 50 == 0:
            rclpy.spin_once(node, timeout_sec=0.0)
        time.sleep(0.0005)
    t_end = time.monotonic() + 2.0
    while time.monotonic() < t_end:
        rclpy.spin_once(node, timeout_sec=0.05)
    return {"bad": n_bad, "sent": sent}


if __name__ == "__main__":
    sys.exit(main())
