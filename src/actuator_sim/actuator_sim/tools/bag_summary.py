"""bag_summary: what is in a bag of the actuator (topics, counts, rate, stamps) and which faults.

    bag_summary <bag> [--json]

From /actuator/measurements: sample count, span, mean rate, gaps and reordered stamps, channel
ranges; from /actuator/ground_truth (when recorded): each fault's first and last appearance
and its final effective magnitude.
"""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from ..bag_io import BagError, StorageDamaged, open_bag, read_frames
from ..channels import TOPIC_GROUND_TRUTH, TOPIC_MEASUREMENTS


def summarize(path: str) -> dict:
    """What is in the recording at ``path`` (a damaged one: what can be read, and ``damage``)."""
    source = open_bag(path)
    counts = source.topics
    out: dict = {"bag": str(path), "topics": {t: {"type": ty, "count": n} for t, (ty, n) in counts.items()},
                 "damage": source.damage}
    if TOPIC_MEASUREMENTS in counts:
        stamps, names, lo, hi = [], None, None, None
        try:
            for f in read_frames(source, TOPIC_MEASUREMENTS):
                stamps.append(f.stamp_ns)
                if names is None:
                    names, lo, hi = f.names, f.values.copy(), f.values.copy()
                elif f.names == names:
                    np.minimum(lo, f.values, out=lo)
                    np.maximum(hi, f.values, out=hi)
        except StorageDamaged:
            pass  # the readable part (source.damage says where it breaks off)
        st = np.array(stamps, dtype=np.int64)
        d = np.diff(st)
        period = float(np.median(d)) if d.size else 0.0
        out["measurements"] = {
            "samples": int(st.size),
            "span_s": float((st[-1] - st[0]) / 1e9) if st.size else 0.0,
            "rate_hz": 1e9 / period if period > 0 else 0.0,
            "gaps": int(np.sum(d > 1.5 * period)) if period > 0 else 0,
            "reordered_or_duplicate": int(np.sum(d <= 0)),
            "channels": {n: [float(a), float(b)] for n, a, b in zip(names or [], lo if lo is not None else [],
                                                                     hi if hi is not None else [])},
        }
    if TOPIC_GROUND_TRUTH in counts:
        faults: dict[str, dict] = {}
        t0 = None
        try:
            for f in read_frames(source, TOPIC_GROUND_TRUTH):
                t0 = f.stamp_ns if t0 is None else t0
                for n, v in zip(f.names, f.values.tolist()):
                    if n.startswith("fault."):
                        e = faults.setdefault(n, {"first_s": (f.stamp_ns - t0) / 1e9})
                        e["last_s"] = (f.stamp_ns - t0) / 1e9
                        e["magnitude"] = v
        except StorageDamaged:
            pass
        out["faults"] = faults
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="bag_summary", description=__doc__.split("\n\n")[0])
    ap.add_argument("bag")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    try:
        s = summarize(a.bag)
    except BagError as e:
        print(f"bag_summary: error: {e}", file=sys.stderr)
        return 2
    try:
        _print(s, a.json)
    except BrokenPipeError:  # `bag_summary BAG | head`: the reader left, nothing to report
        sys.stderr.close()
    return 0


def _print(s: dict, as_json: bool) -> None:
    if as_json:
        print(json.dumps(s, indent=2))
        return
    print(f"bag {s['bag']}")
    if s["damage"]:
        print(f"damaged: {s['damage']}")
    for t, info in s["topics"].items():
        print(f"  {t:<28} {info['type']:<36} {info['count']:>8} messages")
    m = s.get("measurements")
    if m:
        print(f"measurements: {m['samples']} samples over {m['span_s']:.3f} s at {m['rate_hz']:.1f} Hz, "
              f"{m['gaps']} gaps, {m['reordered_or_duplicate']} reordered/duplicate stamps")
    if "faults" in s:
        if not s["faults"]:
            print("faults: none")
        for n, e in sorted(s["faults"].items(), key=lambda kv: kv[1]["first_s"]):
            print(f"fault {n:<32} from {e['first_s']:7.3f} s to {e['last_s']:7.3f} s, magnitude {e['magnitude']:g}")


if __name__ == "__main__":
    sys.exit(main())
