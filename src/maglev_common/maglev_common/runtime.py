"""Start-up and clean shutdown of maglev node processes.

Every executable goes through :func:`run_nodes`, so SIGINT and SIGTERM end
all of them the same way: the executor stops, each node's ``close()`` hook
runs while the ROS context is still valid (so it can still log and publish
final diagnostics or flush files), the nodes are destroyed and the process
exits 0. A node that finishes its work (a simulator reaching its duration)
calls :func:`request_stop` with the exit status it wants.

Each step of that cleanup is watched: one that hangs (a middleware lock
that is never released) would leave the process running after the signal,
unseen and still on the network, and a signal handler cannot help while the
main thread is blocked in C. After :data:`SHUTDOWN_STEP_LIMIT` s in one
step the process prints every thread's Python stack (where it hung) and
exits with status 1.
"""

from __future__ import annotations

import faulthandler
import signal
import sys
import threading
import traceback
from collections.abc import Callable, Sequence
from types import FrameType

import rclpy
from rclpy.context import Context
from rclpy.exceptions import InvalidParameterTypeException
from rclpy.executors import Executor, SingleThreadedExecutor
from rclpy.guard_condition import GuardCondition
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

NodeFactory = Callable[[Sequence[str]], Sequence[Node]]

# How often the spin loop looks at the stop flag; bounds the shutdown latency.
_STOP_POLL_SECONDS = 0.1
# s one cleanup step (a node's close(), its destruction, the context's shutdown) may take before the process
# reports where it hangs and exits 1; writing a long run's record is the slowest legitimate step by far.
SHUTDOWN_STEP_LIMIT = 120.0


class StartupError(Exception):
    """A node cannot start (bad parameter, missing file): text for the user."""


class _StopRequest:
    """Process-wide stop flag set by signals or by a node that has finished."""

    def __init__(self) -> None:
        self.event = threading.Event()
        self.status = 0
        self.reason = ""

    def set(self, status: int, reason: str) -> None:
        if not self.event.is_set():
            self.status, self.reason = status, reason
            self.event.set()


_stop = _StopRequest()
_process_args: list[str] = []  # the arguments run_nodes initialised ROS with: a SideContext's too


def request_stop(status: int = 0, reason: str = "finished") -> None:
    """Ask :func:`run_nodes` to end the process with ``status`` (first call wins)."""
    _stop.set(status, reason)


def _on_signal(signum: int, _frame: FrameType | None) -> None:
    request_stop(0, signal.Signals(signum).name)


def _close(node: Node) -> None:
    close = getattr(node, "close", None)
    if callable(close):
        close()


def spin_until_stopped(executor: Executor) -> None:
    """Spin until :func:`request_stop` is called (by a signal or a node)."""
    while not _stop.event.is_set() and rclpy.ok():
        executor.spin_once(timeout_sec=_STOP_POLL_SECONDS)


def run_nodes(
    make_nodes: NodeFactory,
    argv: Sequence[str] | None = None,
    executor: Executor | None = None,
) -> int:
    """Create nodes with ``make_nodes(argv_without_ros_args)``, spin, clean up.

    Returns the exit status: the one given to :func:`request_stop` (0 on a
    signal), or 2 when start-up fails with a :class:`StartupError`.
    """
    args = list(sys.argv if argv is None else argv)
    _process_args[:] = args
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    _install_signal_handlers()
    nodes: Sequence[Node] = ()
    spun: list[Node] = []  # the nodes added to the executor
    try:
        nodes = make_nodes(rclpy.utilities.remove_ros_args(args))
        executor = executor or SingleThreadedExecutor()
        for node in nodes:
            executor.add_node(node)
            spun.append(node)
        _install_signal_handlers()  # after the executor: some executors install their own
        spin_until_stopped(executor)
    except StartupError as error:
        print(f"[ERROR] {error}", file=sys.stderr)
        request_stop(2, "start-up failed")
    except InvalidParameterTypeException as error:  # e.g. -p duration:=5 for a double parameter
        print(f"[ERROR] {error} (write a double with a decimal point, e.g. 5.0)", file=sys.stderr)
        request_stop(2, "start-up failed")
    finally:
        _install_signal_handlers()  # rclpy may have put back the defaults; a 2nd signal must not kill cleanup
        for node in spun:  # as rclpy.spin does: no executor holds a node's entities while they are destroyed
            _watched(executor.remove_node, node)
        if executor is not None:
            # Now, not when the caller drops it: the executor still holds the nodes' entities, and the
            # middleware teardown they trigger on release must run in a watched step too.
            _watched(executor.shutdown)
        for node in nodes:
            node.get_logger().info(f"shutting down ({_stop.reason or 'context ended'})")
            _watched(_close, node)
            _watched(node.destroy_node)
        _watched(rclpy.try_shutdown)
        # Cleanup is done: a late second signal must not kill the exiting
        # interpreter and turn a clean stop into a "killed by SIGINT" status.
        for signum in (signal.SIGINT, signal.SIGTERM):
            signal.signal(signum, signal.SIG_IGN)
    return _stop.status


#: remaps that name one node: the process's main node (e.g. a container launched with ``name:``)
_NODE_NAME_REMAPS = ("__node:=", "__name:=")


def without_node_name(args: Sequence[str]) -> list[str]:
    """``args`` without the remaps of the node's name (``-r __node:=x``, ``--remap __name:=x``).

    ``ros2 launch`` gives a node's ``name:`` as such a remap; applied to every
    node of a side context, it would name each of them after the process's main
    node (a container's 26 control points all ``pid_container_0``).
    Everything else (parameter files, ``-p``, other remaps) still applies.
    """
    out: list[str] = []
    skip = False
    for k, arg in enumerate(args):
        if skip:
            skip = False
            continue
        following = args[k + 1] if k + 1 < len(args) else ""
        if arg in ("-r", "--remap") and following.startswith(_NODE_NAME_REMAPS):
            skip = True
            continue
        out.append(arg)
    return out


class SideContext:
    """Nodes in a ROS context, hence a DDS participant, of their own, spun on a thread of their own.

    For nodes that serve only parameters and services next to a node on the lockstep path. A sample
    whose writer sends it to several readers at once (a sensor frame that a recorder reads too) is
    offered by the receiving participant to every reader it has, each checking whether it is
    matched: a PID container's 26 control-point nodes bring some 200 such readers (parameter and
    type-description services), which made that loop about 40 us of every frame's delivery.
    The nodes here keep their names, parameters (the process's ``--ros-args`` apply, but for the
    main node's name: :func:`without_node_name`) and services.
    """

    def __init__(self) -> None:
        self.context = Context()
        rclpy.init(args=without_node_name(_process_args), context=self.context,
                   signal_handler_options=SignalHandlerOptions.NO)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.nodes: list[Node] = []
        self._stopping = threading.Event()
        self._wake_up: GuardCondition | None = None
        self._thread = threading.Thread(target=self._spin, name="side-context", daemon=True)

    def add_node(self, node: Node) -> None:
        """Spin ``node`` here (it must have been created with ``context=self.context``)."""
        self.executor.add_node(node)
        self.nodes.append(node)
        if self._wake_up is None:  # what ends the thread's wait on close(): a callback, so spin_once returns
            self._wake_up = node.create_guard_condition(lambda: None)

    def start(self) -> None:
        self._thread.start()

    def _spin(self) -> None:
        # No timeout: each return rebuilds the wait set of every node in Python, holding the GIL that the
        # lockstep thread needs (a 0.1 s poll made 2 % of real-time voltages late). close() wakes it.
        try:
            while not self._stopping.is_set() and self.context.ok():
                self.executor.spin_once()
        except Exception:  # a failing callback must end the process, not just this thread
            traceback.print_exc()
            request_stop(1, "a callback of a side context failed")

    def close(self) -> None:
        """Stop the thread, then destroy the nodes and the context (from the caller's thread)."""
        self._stopping.set()
        if self._wake_up is not None:
            self._wake_up.trigger()
        if self._thread.is_alive():
            self._thread.join()
        for node in self.nodes:
            self.executor.remove_node(node)
        self.executor.shutdown()
        for node in self.nodes:
            node.destroy_node()
        self.context.try_shutdown()


def _watched(step: Callable[..., object], *args: object) -> None:
    """Run one cleanup step; should it hang, print all threads' stacks and exit 1 (see the module text)."""
    faulthandler.dump_traceback_later(SHUTDOWN_STEP_LIMIT, exit=True)
    try:
        step(*args)
    finally:
        faulthandler.cancel_dump_traceback_later()


def _install_signal_handlers() -> None:
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, _on_signal)
