"""On-disk cache of the nominal parity design (ROS-free).

Every parity_node and every offline pipeline (fdi_analyze, fdi_evaluate's workers) starts from
the design of the nominal DDV parameters: 1.4-1.7 s of SVDs and matrix exponentials
(:func:`actuator_parity.design.design`, 662 ``expm`` calls) that give the same matrices each time.
:func:`nominal_design` makes it once per code version and options and keeps it as an ``.npz``
file (arrays only, ``allow_pickle=False``: a file in the cache cannot run code) with the
non-array fields as JSON beside them.

The key hashes everything the result depends on: the options, the nominal parameter vector and
sensor specification, the source of ``actuator_parity`` and ``actuator_sim`` (the physics), and
the numpy and scipy versions (their LAPACK can differ in the last bits). A changed file, a
corrupt or unreadable entry, or an unwritable directory costs one design, never a wrong one.
Re-designs at run time (other parameters) are not cached. Directory: ``$FDI_CACHE_DIR``
(``ros2_ws/env.sh`` sets ``ros2_ws/.design_cache``), else ``~/.cache/actuator_fdi``.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import os
import sys
import tempfile
from pathlib import Path

import numpy as np
import scipy

import actuator_sim
from actuator_sim.parameters import DDV, SensorSpec

from . import design as design_module
from .design import Design, DesignOptions

FORMAT = 1  # bump when the file layout changes
KEEP = 8  # entries kept (the newest): every edit of the source makes a new one


def cache_dir() -> Path:
    d = os.environ.get("FDI_CACHE_DIR")
    if d:
        return Path(d)
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "actuator_fdi"


@functools.lru_cache(maxsize=1)
def code_fingerprint() -> str:
    """Hash of the source the design depends on (both packages, every module: cheap, and no list
    of 'relevant' files to keep up to date) and of the numerical libraries' versions."""
    h = hashlib.sha256(f"{FORMAT} numpy {np.__version__} scipy {scipy.__version__}".encode())
    for package in (Path(actuator_sim.__file__).parent, Path(design_module.__file__).parent):
        for f in sorted(package.rglob("*.py")):
            h.update(f.relative_to(package).as_posix().encode())
            h.update(f.read_bytes())
    return h.hexdigest()


def key(options: DesignOptions, sensors: SensorSpec | None = None) -> str:
    h = hashlib.sha256(code_fingerprint().encode())
    h.update(repr(dataclasses.astuple(options)).encode())
    h.update(repr(sensors).encode())
    h.update(DDV.default().tobytes())
    return h.hexdigest()[:32]


def _to_files(d: Design) -> tuple[dict[str, np.ndarray], dict]:
    arrays, meta = {}, {}
    for f in dataclasses.fields(d):
        v = getattr(d, f.name)
        if isinstance(v, np.ndarray):
            arrays[f.name] = v
        elif isinstance(v, slice):
            meta[f.name] = {"slice": [v.start, v.stop, v.step]}
        elif f.name == "linear_slices":
            meta[f.name] = {k: [s.start, s.stop, s.step] for k, s in v.items()}
        else:  # window, names (tuples become lists), speed_row, friction_velocity, design_seconds
            meta[f.name] = v
    return arrays, meta


def _from_files(arrays: dict[str, np.ndarray], meta: dict) -> Design:
    v: dict = dict(arrays)
    for name, m in meta.items():
        if name == "linear_slices":
            v[name] = {k: slice(*s) for k, s in m.items()}
        elif name == "names":
            v[name] = {k: tuple(n) for k, n in m.items()}
        elif isinstance(m, dict) and set(m) == {"slice"}:
            v[name] = slice(*m["slice"])
        else:
            v[name] = m
    return Design(**v)


def load(path: Path) -> Design | None:
    """The design kept in ``path``, or None when it is missing or unreadable."""
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files if k != "meta"}
            meta = json.loads(bytes(z["meta"]).decode())
        return _from_files(arrays, meta)
    except FileNotFoundError:
        return None
    except Exception as e:  # a corrupt or foreign file: make the design again, and say so once
        print(f"design cache: ignoring {path} ({type(e).__name__}: {e}); designing again", file=sys.stderr)
        return None


def save(path: Path, d: Design) -> bool:
    """Writes atomically (temporary file, then rename: a reader never sees half a file)."""
    arrays, meta = _to_files(d)
    tmp: str | None = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=path.parent, suffix=".tmp", delete=False) as f:
            tmp = f.name
            np.savez(f, meta=np.frombuffer(json.dumps(meta).encode(), dtype=np.uint8), **arrays)
        os.replace(tmp, path)
        _prune(path.parent)
        return True
    except OSError as e:
        print(f"design cache: cannot write {path} ({e}); the design is made at every start", file=sys.stderr)
        if tmp is not None:
            Path(tmp).unlink(missing_ok=True)
        return False


def _prune(directory: Path) -> None:
    """Remove all but the :data:`KEEP` newest entries (a missing one is only a design again)."""
    entries = sorted(directory.glob("parity_design_*.npz"), key=lambda f: f.stat().st_mtime, reverse=True)
    for old in entries[KEEP:]:
        old.unlink(missing_ok=True)


def nominal_design(options: DesignOptions | None = None, sensors: SensorSpec | None = None) -> Design:
    """:func:`~actuator_parity.design.design` of the nominal DDV parameters for ``options``, from
    the cache when it holds it (the same arrays, bit for bit: tested), else made and kept."""
    options = options or DesignOptions()
    path = cache_dir() / f"parity_design_{key(options, sensors)}.npz"
    d = load(path)
    if d is None:
        d = design_module.design(options=options, sensors=sensors)
        save(path, d)
    return d
