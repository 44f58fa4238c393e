"""Fixtures shared by the fusion tests."""

from __future__ import annotations

import pytest

from fdi_fusion.offline import run_scenario


@pytest.fixture(scope="session")
def _converged_ddv_items() -> tuple[tuple[str, float], ...]:
    frames = []
    run_scenario({"duration": 2.0, "seed": 9, "profile": {"type": "pilot", "amplitude": 0.01}},
                 on_estimates=lambda t, name, d: frames.append(d) if name == "ddv" else None)
    return tuple((n, float(v)) for n, v in frames[-1].items())


@pytest.fixture
def ddv_frame(_converged_ddv_items) -> dict[str, float]:
    """A DDV estimate frame (names to values) of a converged filter on a healthy, excited run;
    a fresh copy for each test."""
    return dict(_converged_ddv_items)
