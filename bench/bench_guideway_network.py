"""Benchmark of the lockstep network with the guideway node, against the rigid network.

Prints and writes ``bench/results/guideway_network.json``: lockstep
real-time factor (simulated s per wall s after start-up) of ``ls20`` at
80 km/h over the German high spectrum with one PID container,

- on a rigid guideway (``ls20_german_high_80kmh``),
- over seed 001's girders with the staggered guideway stepped in the
  simulator (``ls20_girder_80kmh``),
- the same with the guideway stepped by the ``guideway`` node
  (``guideway_node:=true``), which answers each step's loads while the
  controllers answer the frame,

in alternating rounds (the machine's speed drifts), and the ratio of the
guideway-node network's speed to the rigid network's (medians).

Run from a shell with the workspace environment: ``python bench/bench_guideway_network.py``.
"""

from __future__ import annotations

import os
import statistics
import sys
from pathlib import Path

from bench_network import network_run, publish_results

RESULTS = Path(__file__).resolve().parent / "results" / "guideway_network.json"
RIGID, GIRDER = "ls20_german_high_80kmh", "ls20_girder_80kmh"
DURATION = 3.0  # s simulated per run
ROUNDS = 3


def main() -> int:
    os.environ.setdefault("ROS_DOMAIN_ID", str(100 + os.getpid() % 20))
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    cases = {"rigid": (RIGID, False), "girder_in_simulator": (GIRDER, False), "girder_guideway_node": (GIRDER, True)}
    factors: dict[str, list[float]] = {name: [] for name in cases}
    for _ in range(ROUNDS):
        for name, (scenario, node) in cases.items():
            factors[name].append(float(network_run(scenario, DURATION, guideway_node=node)["real_time_factor"]))
            print(f"{name}: real-time factor {factors[name][-1]:.3f}", flush=True)
    medians = {name: statistics.median(values) for name, values in factors.items()}
    publish_results(RESULTS, {
        "duration_s": DURATION,
        "real_time_factors": factors,
        "median_real_time_factor": medians,
        "guideway_node_over_rigid": round(medians["girder_guideway_node"] / medians["rigid"], 3),
        "in_simulator_over_rigid": round(medians["girder_in_simulator"] / medians["rigid"], 3),
    })
    return 0


if __name__ == "__main__":
    sys.exit(main())
