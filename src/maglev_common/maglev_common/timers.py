"""Timers whose callbacks rclpy can call without working out their signature each time.

rclpy inspects a timer callback's signature at every call, so that a
callback which asks for a ``TimerInfo`` gets one. For a bound method that
takes about 25 us; for a function whose signature is given, about 3 us. A
1 kHz timer (the simulator's real-time tick, which starts the controllers'
deadline) then costs some 50 us of CPU less per tick.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable

from rclpy.node import Node
from rclpy.timer import Timer

_NO_PARAMETERS = inspect.Signature()


def plain_callback(callback: Callable[[], object]) -> Callable[[], None]:
    """``callback`` as a function that declares no parameters, ready-made for ``inspect.signature``."""

    def call() -> None:
        callback()

    call.__signature__ = _NO_PARAMETERS  # type: ignore[attr-defined]
    return call


def create_timer(node: Node, period_s: float, callback: Callable[[], object]) -> Timer:
    """``node.create_timer(period_s, callback)`` with a callback rclpy inspects cheaply."""
    return node.create_timer(period_s, plain_callback(callback))
