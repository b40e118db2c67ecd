"""Round-trip check of every maglev message type over DDS.

``interface_relay`` echoes each maglev message from ``~/in/<Type>`` to
``~/out/<Type>``; ``interface_probe`` publishes one message of each type
filled with distinct, non-default values, waits for the echo and compares it
field by field. Run them in two processes to prove the generated type
support and the middleware carry every field intact.
"""

from __future__ import annotations

import argparse
import importlib
import json
import sys
import time
from collections.abc import Sequence
from typing import Any

import rclpy
from rclpy.node import Node

from maglev_common.qos import LATCHED
from maglev_common.runtime import run_nodes

INTERFACE_PACKAGE = "maglev_msgs"

_INT_LIMITS = {
    "int8": 127,
    "uint8": 255,
    "int16": 32767,
    "uint16": 65535,
    "int32": 2**31 - 1,
    "uint32": 2**32 - 1,
    "int64": 2**63 - 1,
    "uint64": 2**64 - 1,
}


def message_types(package: str = INTERFACE_PACKAGE) -> dict[str, type]:
    """All message classes of ``package``, by name."""
    module = importlib.import_module(f"{package}.msg")
    return {
        name: cls
        for name, cls in vars(module).items()
        if isinstance(cls, type) and hasattr(cls, "get_fields_and_field_types")
    }


def _import_type(type_name: str) -> type:
    package, name = type_name.split("/")
    return getattr(importlib.import_module(f"{package}.msg"), name)


def _sample_value(field_type: str, seed: int) -> Any:
    """A distinctive value of a ROS field type, different for each seed."""
    if field_type.startswith("sequence<"):
        inner = field_type[len("sequence<") : -1].split(",")[0]
        return [_sample_value(inner, seed * 7 + k) for k in range(3)]
    if field_type in ("float64", "double", "float32", "float"):
        return float(seed) + 0.25  # exact in float32 as well
    if field_type in _INT_LIMITS:
        return (seed * 37 + 1) % (min(_INT_LIMITS[field_type], 10_000) + 1)
    if field_type == "boolean":
        return seed % 2 == 0
    if field_type.startswith("string"):
        return f"value-{seed}"
    return sample_message(_import_type(field_type), seed)


def sample_message(cls: type, seed: int = 1) -> Any:
    """An instance of ``cls`` with every field set to a non-default value."""
    message = cls()
    for index, (field, field_type) in enumerate(cls.get_fields_and_field_types().items()):
        setattr(message, field, _sample_value(field_type, seed * 13 + index + 1))
    return message


class InterfaceRelay(Node):
    """Echoes every maglev message type back to the probe."""

    def __init__(self) -> None:
        super().__init__("interface_relay")
        self._echoes = {}
        for name, cls in message_types().items():
            publisher = self.create_publisher(cls, f"~/out/{name}", LATCHED)
            self._echoes[name] = publisher
            self.create_subscription(cls, f"/interface_probe/{name}", publisher.publish, LATCHED)
        self.get_logger().info(f"relaying {len(self._echoes)} {INTERFACE_PACKAGE} types")


def _compare(sent: Any, received: Any) -> str:
    """'equal', 'missing', or the names of the fields that differ."""
    if received is None:
        return "missing"
    differing = [f for f in sent.get_fields_and_field_types() if getattr(sent, f) != getattr(received, f)]
    return "equal" if not differing else "different: " + ", ".join(differing)


def relay_main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``ros2 run maglev_common interface_relay``."""
    return run_nodes(lambda _args: [InterfaceRelay()], argv)


def probe_main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``ros2 run maglev_common interface_probe [--timeout S]``.

    Prints a JSON report and exits 0 only if every type came back equal.
    """
    args = list(sys.argv if argv is None else argv)
    rclpy.init(args=args)
    parser = argparse.ArgumentParser(prog="interface_probe")
    parser.add_argument("--timeout", type=float, default=30.0, help="seconds to wait for all echoes")
    options = parser.parse_args(rclpy.utilities.remove_ros_args(args)[1:])
    node = Node("interface_probe")
    sent = {name: sample_message(cls) for name, cls in message_types().items()}
    received: dict[str, Any] = {}
    for name, cls in message_types().items():
        node.create_subscription(
            cls, f"/interface_relay/out/{name}", lambda message, name=name: received.setdefault(name, message), LATCHED
        )
        node.create_publisher(cls, f"~/{name}", LATCHED).publish(sent[name])
    deadline = time.monotonic() + options.timeout
    while len(received) < len(sent) and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.1)
    report = {name: _compare(message, received.get(name)) for name, message in sent.items()}
    print(json.dumps(report, indent=1, sort_keys=True))
    node.destroy_node()
    rclpy.try_shutdown()
    return 0 if all(result == "equal" for result in report.values()) else 1
