"""Timers with callbacks rclpy inspects cheaply: the signature is given, the callback still runs."""

from __future__ import annotations

import inspect
import time

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

from maglev_common.timers import create_timer, plain_callback


class Ticks:
    def __init__(self) -> None:
        self.count = 0

    def tick(self) -> None:
        self.count += 1


def test_a_plain_callback_hands_inspect_its_given_signature_and_calls_the_method() -> None:
    ticks = Ticks()
    call = plain_callback(ticks.tick)
    assert inspect.signature(call) is call.__signature__  # no introspection of the method at each call
    assert list(inspect.signature(call).parameters) == []
    call()
    assert ticks.count == 1


def test_a_timer_made_with_create_timer_calls_back_under_an_executor() -> None:
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        node = Node("timers_test", context=context)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        ticks = Ticks()
        create_timer(node, 0.001, ticks.tick)
        deadline = time.monotonic() + 60.0  # a hang guard: three ticks take milliseconds
        while ticks.count < 3 and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.1)
        assert ticks.count >= 3
        executor.shutdown()
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
