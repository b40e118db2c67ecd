"""``ros2 param list|get|set|dump|load`` through the nodes' parameter services, with ros2param's output.

This is how gains are tuned from a shell while the network runs: a PID node
validates a change in its on-set-parameters callback and applies it from the
next step, or refuses it with the reason, which ``set`` prints.
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path
from typing import Any

import rclpy
import yaml
from rcl_interfaces.msg import Parameter, ParameterType
from rcl_interfaces.srv import DescribeParameters, GetParameters, ListParameters, SetParameters
from rclpy.node import Node
from rclpy.parameter import Parameter as RclpyParameter
from rclpy.parameter import get_parameter_value, parameter_value_to_python

from maglev_ros2.graph import DEFAULT_SPIN_TIME, graph_node, node_names, wait_for_node

SERVICE_TIMEOUT = 10.0  # s a parameter service gets to appear, and then to answer
LABELS = {
    ParameterType.PARAMETER_BOOL: "Boolean value is:", ParameterType.PARAMETER_INTEGER: "Integer value is:",
    ParameterType.PARAMETER_DOUBLE: "Double value is:", ParameterType.PARAMETER_STRING: "String value is:",
    ParameterType.PARAMETER_BYTE_ARRAY: "Byte values are:", ParameterType.PARAMETER_BOOL_ARRAY: "Boolean values are:",
    ParameterType.PARAMETER_INTEGER_ARRAY: "Integer values are:",
    ParameterType.PARAMETER_DOUBLE_ARRAY: "Double values are:",
    ParameterType.PARAMETER_STRING_ARRAY: "String values are:",
}
TYPE_NAMES = {
    ParameterType.PARAMETER_BOOL: "boolean", ParameterType.PARAMETER_INTEGER: "integer",
    ParameterType.PARAMETER_DOUBLE: "double", ParameterType.PARAMETER_STRING: "string",
    ParameterType.PARAMETER_BYTE_ARRAY: "byte array", ParameterType.PARAMETER_BOOL_ARRAY: "boolean array",
    ParameterType.PARAMETER_INTEGER_ARRAY: "integer array", ParameterType.PARAMETER_DOUBLE_ARRAY: "double array",
    ParameterType.PARAMETER_STRING_ARRAY: "string array", ParameterType.PARAMETER_NOT_SET: "not set",
}

# rclpy refuses a value of the wrong type naming both types by their ParameterType number (an IntEnum in an
# f-string): "expected '3' got '4'"; older releases wrote "expected 'Type.DOUBLE' got 'Type.STRING'".
_WRONG_TYPE = re.compile(r"expected '(?:Type\.)?(\w+)' got '(?:Type\.)?(\w+)'")


class ParamError(RuntimeError):
    """What ros2param prints (on stderr) and exits 1 with."""


def _spin_arg(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--spin-time", type=float, default=DEFAULT_SPIN_TIME,
                        help="Spin time in seconds to wait for discovery")


def add_arguments(verbs: argparse._SubParsersAction) -> None:
    parser = verbs.add_parser("param", help="Various param related sub-commands")
    commands = parser.add_subparsers(title="Commands", dest="param_verb",
                                     metavar="Call `ros2 param <command> -h` for more detailed usage.")
    parser.set_defaults(handler=lambda _options: parser.print_help() or 0)
    listing = commands.add_parser("list", help="Output a list of available parameters")
    listing.add_argument("node_name", nargs="?", help="Name of the ROS node")
    listing.add_argument("--param-prefixes", nargs="+", default=[],
                         help="Only list parameters with the provided prefixes")
    listing.add_argument("--param-type", action="store_true", help="Print parameter types with parameter names")
    get = commands.add_parser("get", help="Get parameter")
    get.add_argument("node_name", help="Name of the ROS node")
    get.add_argument("parameter_name", help="Name of the parameter")
    get.add_argument("--hide-type", action="store_true", help="Hide the type information")
    setter = commands.add_parser("set", help="Set parameter")
    setter.add_argument("node_name", help="Name of the ROS node")
    setter.add_argument("params_and_values", nargs="+", metavar="name value",
                        help="Parameter name and value pair(s): name value [name value ...]")
    dump = commands.add_parser("dump", help="Show all of the parameters of a node in a YAML file format")
    dump.add_argument("node_name", help="Name of the ROS node")
    dump.add_argument("--output-dir", help="Save the YAML to this directory as <node>.yaml instead of printing it")
    load = commands.add_parser("load", help="Load parameter file for a node")
    load.add_argument("node_name", help="Name of the ROS node")
    load.add_argument("parameter_file", help="Parameter file")
    load.add_argument("--no-use-wildcard", action="store_true",
                      help="Do not load parameters in the '/**' namespace into the node")
    for sub, handler in ((listing, param_list), (get, param_get), (setter, param_set), (dump, param_dump),
                         (load, param_load)):
        _spin_arg(sub)
        sub.set_defaults(handler=lambda options, handler=handler: _run(handler, options))


def absolute(name: str) -> str:
    return name if name.startswith("/") else f"/{name}"


def _run(handler: Any, options: argparse.Namespace) -> int:
    try:
        with graph_node(options.spin_time) as node:
            return int(handler(node, options) or 0)
    except ParamError as error:
        print(error, file=sys.stderr)
        return 1


def _require_node(node: Node, name: str) -> str:
    name = absolute(name)
    if not wait_for_node(node, name):
        raise ParamError("Node not found")
    return name


def call(node: Node, service_type: type, service: str, request: Any) -> Any:
    """One service call, waited for while spinning; ParamError if the service does not answer."""
    client = node.create_client(service_type, service)
    try:
        if not client.wait_for_service(timeout_sec=SERVICE_TIMEOUT):
            raise ParamError("Wait for service timed out")
        future = client.call_async(request)
        rclpy.spin_until_future_complete(node, future, timeout_sec=SERVICE_TIMEOUT)
        if future.result() is None:
            raise ParamError(f"Exception while calling service of node '{service.rsplit('/', 1)[0]}': "
                             f"{future.exception() or 'no answer'}")
        return future.result()
    finally:
        node.destroy_client(client)


def _names(node: Node, target: str, prefixes: list[str] | None = None) -> list[str]:
    return sorted(call(node, ListParameters, f"{target}/list_parameters",
                       ListParameters.Request(prefixes=prefixes or [])).result.names)


def _values(node: Node, target: str, names: list[str]) -> list[Any]:
    return list(call(node, GetParameters, f"{target}/get_parameters", GetParameters.Request(names=names)).values)


def param_list(node: Node, options: argparse.Namespace) -> int:
    if options.node_name:
        # Asked even if its services are not discovered yet: the call waits for them and fails saying so.
        _print_parameters(node, _require_node(node, options.node_name), options, heading=False)
        return 0
    services = {name for name, _types in node.get_service_names_and_types()}
    for target in node_names(node):  # the whole graph's listing skips nodes without parameters
        if f"{target}/list_parameters" in services:
            _print_parameters(node, target, options, heading=True)
    return 0


def _print_parameters(node: Node, target: str, options: argparse.Namespace, heading: bool) -> None:
    names = _names(node, target, options.param_prefixes)
    if heading:
        print(f"{target}:")
    types = {}
    if options.param_type and names:
        described = call(node, DescribeParameters, f"{target}/describe_parameters",
                         DescribeParameters.Request(names=names)).descriptors
        types = {d.name: TYPE_NAMES.get(d.type, "unknown") for d in described}
    for name in names:
        print(f"  {name} (type: {types[name]})" if options.param_type else f"  {name}")


def param_get(node: Node, options: argparse.Namespace) -> int:
    target = _require_node(node, options.node_name)
    values = _values(node, target, [options.parameter_name])
    if not values or values[0].type == ParameterType.PARAMETER_NOT_SET:
        raise ParamError("Parameter not set")
    value = parameter_value_to_python(values[0])
    if isinstance(value, tuple | bytes) or type(value).__name__ == "array":
        value = list(value)
    print(value if options.hide_type else f"{LABELS[values[0].type]} {value}")
    return 0


def set_parameters(node: Node, target: str, parameters: list[Parameter]) -> list[Any]:
    return list(call(node, SetParameters, f"{target}/set_parameters",
                     SetParameters.Request(parameters=parameters)).results)


def _type_name(code: str) -> str:
    """A ParameterType as ``ros2 param describe`` names it, from its number or its rclpy enum name."""
    if code.isdigit():
        return TYPE_NAMES.get(int(code), code)
    member = RclpyParameter.Type.__members__.get(code)
    return TYPE_NAMES.get(member.value, code) if member is not None else code


def readable_reason(reason: str) -> str:
    """A node's refusal with type names where rclpy put numbers: "expected '3' got '4'" tells an operator
    nothing, "expected type 'double', got 'string'" does."""
    return _WRONG_TYPE.sub(lambda m: f"expected type '{_type_name(m[1])}', got '{_type_name(m[2])}'", reason)


def param_set(node: Node, options: argparse.Namespace) -> int:
    pairs = options.params_and_values
    if len(pairs) % 2:
        raise ParamError("Parameters must be provided as name/value pairs: name value [name value ...]. "
                         f"Got {len(pairs)} argument(s).")
    target = _require_node(node, options.node_name)
    named = list(zip(pairs[::2], pairs[1::2], strict=True))
    parameters = [Parameter(name=name, value=get_parameter_value(text)) for name, text in named]
    failed = False
    for (name, _text), result in zip(named, set_parameters(node, target, parameters), strict=True):
        message = "Set parameter successful" if result.successful else "Setting parameter failed"
        if result.reason:
            message += f": {readable_reason(result.reason)}"
        print(f"{name}: {message}" if len(named) > 1 else message,
              file=sys.stdout if result.successful else sys.stderr)
        failed |= not result.successful
    return 1 if failed else 0


def _nest(into: dict[str, Any], dotted: str, value: Any) -> None:
    head, _, rest = dotted.partition(".")
    if rest:
        _nest(into.setdefault(head, {}), rest, value)
    else:
        into[head] = value


def param_dump(node: Node, options: argparse.Namespace) -> int:
    target = _require_node(node, options.node_name)
    names = _names(node, target)
    parameters: dict[str, Any] = {}
    for name, value in zip(names, _values(node, target, names), strict=True):
        python = parameter_value_to_python(value)
        _nest(parameters, name, list(python) if isinstance(python, tuple | bytes) or
              type(python).__name__ == "array" else python)
    text = yaml.safe_dump({target: {"ros__parameters": parameters}}, default_flow_style=False)
    if options.output_dir is None:
        print(text)
        return 0
    path = Path(options.output_dir) / f"{target.lstrip('/').replace('/', '__')}.yaml"
    print("Saving to: ", path)
    path.write_text(text, encoding="utf-8")
    return 0


def _flatten(values: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    flat: dict[str, Any] = {}
    for key, value in values.items():
        if isinstance(value, dict):
            flat.update(_flatten(value, f"{prefix}{key}."))
        else:
            flat[f"{prefix}{key}"] = value
    return flat


def file_parameters(document: Any, target: str, use_wildcard: bool = True) -> dict[str, Any]:
    """The parameters a params file gives ``target`` (its own section, '/**' first unless disabled)."""
    if not isinstance(document, dict):
        raise ParamError("Param file is not a dictionary of node names")
    name = target.rsplit("/", 1)[-1]
    sections = (["/**"] if use_wildcard else []) + [name, target, target.lstrip("/")]
    values: dict[str, Any] = {}
    for key in sections:
        section = document.get(key)
        if isinstance(section, dict):
            values.update(_flatten(section.get("ros__parameters") or {}))
    if not values:
        raise ParamError(f"Param file does not contain parameters for {target}, only for nodes: "
                         f"{', '.join(map(str, document))}")
    return values


def _read_only(node: Node, target: str, names: list[str]) -> list[str]:
    """Those of ``names`` that ``target`` declared read-only: a dump holds them (such as
    ``start_type_description_service``), but a running node refuses every change to them."""
    declared = sorted(set(_names(node, target)) & set(names))  # rclcpp describes nothing if one is undeclared
    if not declared:
        return []
    described = call(node, DescribeParameters, f"{target}/describe_parameters",
                     DescribeParameters.Request(names=declared)).descriptors
    return sorted(d.name for d in described if d.read_only)


def param_load(node: Node, options: argparse.Namespace) -> int:
    target = _require_node(node, options.node_name)
    try:
        document = yaml.safe_load(Path(options.parameter_file).read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError) as error:
        raise ParamError(f"cannot read {options.parameter_file}: {error}") from None
    values = file_parameters(document, target, not options.no_use_wildcard)
    read_only = _read_only(node, target, list(values))
    if read_only:
        print(f"Skipping read-only parameter(s), which only a node's start sets: {', '.join(read_only)}")
        values = {name: value for name, value in values.items() if name not in read_only}
    try:
        parameters = [RclpyParameter(name, value=value).to_parameter_msg() for name, value in values.items()]
    except TypeError as error:
        raise ParamError(f"{options.parameter_file}: {error}") from None
    failed = False
    for parameter, result in zip(parameters, set_parameters(node, target, parameters), strict=True):
        message = f"Set parameter {parameter.name} " + ("successful" if result.successful else "failed")
        if result.reason:
            message += f": {readable_reason(result.reason)}"
        print(message)
        failed |= not result.successful
    return 1 if failed else 0
