#!/usr/bin/env python3
"""Remove Fast DDS shared-memory files left by processes that died (none has them open or mapped).

    shm_clean.py [--since EPOCH_SECONDS]   only files modified since then (default: all)
"""

import argparse
import os
from pathlib import Path


def in_use() -> set[str]:
    used: set[str] = set()
    for proc in Path("/proc").iterdir():
        if not proc.name.isdigit():
            continue
        try:
            for fd in (proc / "fd").iterdir():
                try:
                    used.add(os.readlink(fd))
                except OSError:
                    pass
            for line in (proc / "maps").read_text().splitlines():
                parts = line.split(maxsplit=5)
                if len(parts) == 6:
                    used.add(parts[5].replace(" (deleted)", ""))
        except (OSError, PermissionError):
            continue
    return used


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--since", type=float, default=0.0)
    a = ap.parse_args()
    used = in_use()
    removed = 0
    for f in Path("/dev/shm").glob("*fastrtps*"):
        try:
            if str(f) not in used and f.stat().st_mtime >= a.since:
                f.unlink()
                removed += 1
        except OSError:
            pass
    if removed:
        print(f"shm_clean: removed {removed} stale Fast DDS shared-memory files")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
