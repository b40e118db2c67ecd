"""Shared helpers for the maglev_sim tests."""

from __future__ import annotations

from dataclasses import replace

from maglev_sim.runner import run
from maglev_sim.scenario import Scenario, load_scenario, parse_scenario


def scenario_from(data: dict) -> Scenario:
    """Scenario from an in-memory mapping (packaged vehicles and gains)."""
    return parse_scenario(data, "<test>")


def run_packaged(name: str, duration: float, **gain_overrides: float):
    """Run a packaged scenario for ``duration`` with optional levitation gain changes."""
    sc = load_scenario(name).with_duration(duration)
    if gain_overrides:
        sc = replace(sc, gains=sc.gains.with_overrides({"levitation": gain_overrides}))
    return run(sc)
