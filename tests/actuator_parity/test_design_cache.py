"""The on-disk cache of the nominal parity design: the same design bit for bit, made once per
code version and options, and a bad cache never gives a wrong design or an error."""

from __future__ import annotations

import dataclasses
import os

import numpy as np
import pytest

from actuator_parity import design_cache
from actuator_parity.design import Design, DesignOptions, design

# a cheaper design than the nodes' (fewer nodes and models): the cache does not care
SMALL = DesignOptions(nonlinear_nodes=5, set_speeds=(1e-3, 0.1), resistance_factors=(0.7, 1.0))


@pytest.fixture
def counted(tmp_path, monkeypatch):
    monkeypatch.setenv("FDI_CACHE_DIR", str(tmp_path))
    calls = []

    def counting(*args, **kwargs):
        calls.append(kwargs.get("options"))
        return design(*args, **kwargs)

    monkeypatch.setattr(design_cache.design_module, "design", counting)
    return calls


def assert_same(a: Design, b: Design) -> None:
    for f in dataclasses.fields(Design):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if isinstance(x, np.ndarray):
            assert x.dtype == y.dtype and x.shape == y.shape and np.array_equal(x, y, equal_nan=True), f.name
        else:
            assert x == y and type(x) is type(y), f.name


def test_a_cached_design_is_the_design_bit_for_bit_and_is_made_once(counted, tmp_path):
    first = design_cache.nominal_design(SMALL)
    again = design_cache.nominal_design(SMALL)
    assert len(counted) == 1, "the second call must come from the cache"
    assert_same(first, again)
    assert_same(dataclasses.replace(design(options=SMALL), design_seconds=first.design_seconds), again)
    assert len(list(tmp_path.glob("parity_design_*.npz"))) == 1


def test_other_options_or_other_code_are_other_entries(counted, monkeypatch):
    design_cache.nominal_design(SMALL)
    other = dataclasses.replace(SMALL, primary_order=5)
    assert design_cache.key(other) != design_cache.key(SMALL)
    assert design_cache.nominal_design(other).window == 6
    assert len(counted) == 2
    before = design_cache.key(SMALL)
    monkeypatch.setattr(design_cache, "code_fingerprint", lambda: "edited source")
    assert design_cache.key(SMALL) != before, "a change of the source must invalidate the entry"


def test_a_corrupt_entry_is_designed_again_and_replaced(counted, tmp_path, capsys):
    good = design_cache.nominal_design(SMALL)
    (entry,) = tmp_path.glob("parity_design_*.npz")
    entry.write_bytes(b"not an npz file")
    again = design_cache.nominal_design(SMALL)
    assert "ignoring" in capsys.readouterr().err
    assert len(counted) == 2
    assert_same(dataclasses.replace(good, design_seconds=again.design_seconds), again)
    design_cache.nominal_design(SMALL)
    assert len(counted) == 2, "the corrupt entry must have been replaced by a good one"


def test_an_unwritable_cache_costs_a_design_not_an_error(counted, tmp_path, monkeypatch, capsys):
    blocker = tmp_path / "file"  # a file where the directory should be: unwritable, even for root
    blocker.write_text("x")
    monkeypatch.setenv("FDI_CACHE_DIR", str(blocker))
    assert design_cache.nominal_design(SMALL).window == 5
    assert design_cache.nominal_design(SMALL).window == 5
    assert len(counted) == 2 and "cannot write" in capsys.readouterr().err


def test_only_the_newest_entries_are_kept(counted, tmp_path):
    for k in range(design_cache.KEEP + 3):  # stale entries of older code versions
        old = tmp_path / f"parity_design_{k:032x}.npz"
        old.write_bytes(b"old")
        os.utime(old, (1000.0 + k, 1000.0 + k))
    design_cache.nominal_design(SMALL)
    kept = sorted(tmp_path.glob("parity_design_*.npz"))
    assert len(kept) == design_cache.KEEP
    assert (tmp_path / f"parity_design_{design_cache.key(SMALL)}.npz") in kept  # the new one
    assert not (tmp_path / f"parity_design_{0:032x}.npz").exists()  # the oldest went first
