"""ROS 2 YAML launch files: parsing, substitutions and validation.

Supports the part of the YAML front-end of ``launch``/``launch_ros`` that
maglev's launch files use, with the same spelling, so a file works unchanged
with the real ``ros2 launch``: ``launch`` with ``arg``, ``let``, ``set_env``,
``include`` and ``node`` (``pkg``, ``exec``, ``name``, ``namespace``,
``param`` with ``name``/``value`` or ``from``, ``remap``, ``args``,
``ros_args``, ``launch-prefix``, ``output``, ``on_exit``, ``env``, and the
conditions ``if`` / ``unless``). Substitutions: ``$(var)``,
``$(find-pkg-share)``, ``$(find-pkg-prefix)``, ``$(env)``, ``$(dirname)``.
Errors name the file, the line and the field.
"""

from __future__ import annotations

import os
import re
import shlex
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from maglev_ros2.packages import LookupError_, executable_path, package_prefix, package_share

OUTPUT_CHOICES = ("screen", "log", "both")
ON_EXIT_CHOICES = ("shutdown",)
NODE_KEYS = {"pkg", "exec", "name", "namespace", "param", "remap", "args", "ros_args", "launch-prefix", "output",
             "on_exit", "env", "if", "unless"}
# What launch's IfCondition / UnlessCondition accept (case-insensitive); anything else is an error.
CONDITION_VALUES = {"true": True, "1": True, "false": False, "0": False}
_SUBSTITUTION = re.compile(r"\$\(([a-z-]+)((?:\s+[^)\s]+)*)\s*\)")


class LaunchFileError(Exception):
    """A malformed launch file: says where (file:line) and which field."""

    def __init__(self, path: Path, line: int | None, where: str, message: str) -> None:
        location = f"{path}:{line}" if line is not None else str(path)
        super().__init__(f"{location}: {where}: {message}")


class _Mapping(dict):
    """A YAML mapping that remembers the line of each key (1-based)."""

    line: int = 0
    key_lines: dict[str, int]


class _LocatedLoader(yaml.SafeLoader):
    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> _Mapping:
        mapping = _Mapping(super().construct_mapping(node, deep=True))
        mapping.line = node.start_mark.line + 1
        mapping.key_lines = {k.value: k.start_mark.line + 1 for k, _ in node.value if hasattr(k, "value")}
        return mapping


_LocatedLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _LocatedLoader.construct_mapping)


@dataclass
class NodeSpec:
    """One node to start, fully resolved."""

    package: str
    executable: str
    command: list[str]
    name: str | None
    namespace: str
    output: str
    shutdown_on_exit: bool
    env: dict[str, str] = field(default_factory=dict)
    line: int = 0


@dataclass
class LaunchArgument:
    name: str
    default: str | None
    description: str


@dataclass
class LaunchDescription:
    arguments: list[LaunchArgument] = field(default_factory=list)
    nodes: list[NodeSpec] = field(default_factory=list)
    environment: dict[str, str] = field(default_factory=dict)


class _Context:
    """Where substitutions are resolved: launch configurations and the file's directory."""

    def __init__(self, path: Path, variables: dict[str, str]) -> None:
        self.path = path
        self.variables = dict(variables)

    def error(self, line: int | None, where: str, message: str) -> LaunchFileError:
        return LaunchFileError(self.path, line, where, message)

    def substitute(self, value: Any, line: int, where: str) -> Any:
        if not isinstance(value, str):
            return value

        def replace(match: re.Match[str]) -> str:
            kind, arguments = match.group(1), match.group(2).split()
            try:
                return self._resolve(kind, arguments)
            except (LookupError_, KeyError) as error:
                raise self.error(line, where, f"$({kind} {' '.join(arguments)}): {error}") from None

        return _SUBSTITUTION.sub(replace, value)

    def _resolve(self, kind: str, arguments: list[str]) -> str:
        if kind == "var":
            if arguments[0] not in self.variables:
                raise KeyError(f"launch configuration '{arguments[0]}' does not exist")
            return self.variables[arguments[0]]
        if kind == "find-pkg-share":
            return str(package_share(arguments[0]))
        if kind == "find-pkg-prefix":
            return str(package_prefix(arguments[0]))
        if kind == "env":
            if arguments[0] in os.environ or len(arguments) > 1:
                return os.environ.get(arguments[0], " ".join(arguments[1:]))
            raise KeyError(f"environment variable '{arguments[0]}' does not exist")
        if kind == "dirname":
            return str(self.path.parent)
        raise KeyError(f"unknown substitution '{kind}'")


def load(path: Path, arguments: dict[str, str]) -> LaunchDescription:
    """Parse ``path`` with launch arguments ``name:=value`` already split."""
    description = LaunchDescription()
    _load_into(description, Path(path), arguments, top_level=True)
    return description


def _read(path: Path) -> list[Any]:
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as error:
        raise LaunchFileError(path, None, "file", f"cannot read: {error.strerror}") from None
    try:
        document = yaml.load(text, Loader=_LocatedLoader)  # noqa: S506 - SafeLoader subclass
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        line = mark.line + 1 if mark is not None else None
        raise LaunchFileError(path, line, "yaml", str(getattr(error, "problem", error))) from None
    if not isinstance(document, dict) or set(document) != {"launch"}:
        raise LaunchFileError(path, 1, "launch", "the file must be a mapping with the single key 'launch'")
    actions = document["launch"]
    if not isinstance(actions, list):
        raise LaunchFileError(
            path, getattr(document, "key_lines", {}).get("launch"), "launch", "must be a list of actions"
        )
    return actions


@dataclass
class _Parse:
    """What every action handler of one file works on."""

    description: LaunchDescription
    context: _Context
    pending: dict[str, str]  # launch arguments given but not yet declared by an ``arg``
    top_level: bool


def _load_into(description: LaunchDescription, path: Path, arguments: dict[str, str], top_level: bool) -> None:
    context = _Context(path, {})
    parse = _Parse(description, context, dict(arguments), top_level)
    for index, action in enumerate(_read(path)):
        where = f"launch[{index}]"
        if not isinstance(action, _Mapping) or len(action) != 1:
            raise context.error(
                getattr(action, "line", None),
                where,
                "each action is a mapping with one key (arg, let, node, include, set_env)",
            )
        kind, body = next(iter(action.items()))
        line = action.line
        if not isinstance(body, _Mapping):
            raise context.error(line, f"{where}.{kind}", "must be a mapping")
        handler = _ACTIONS.get(kind)
        if handler is None:
            raise context.error(line, where, f"unknown action '{kind}'; known: {', '.join(sorted(_ACTIONS))}")
        handler(parse, body, f"{where}.{kind}")
    if top_level and parse.pending:
        unknown = ", ".join(sorted(parse.pending))
        raise LaunchFileError(path, None, "arguments", f"unknown launch argument(s): {unknown}")


def _require(context: _Context, body: _Mapping, key: str, where: str) -> Any:
    if key not in body:
        raise context.error(body.line, where, f"missing required field '{key}'")
    return context.substitute(body[key], body.key_lines.get(key, body.line), f"{where}.{key}")


def _optional(context: _Context, body: _Mapping, key: str, where: str, default: Any = None) -> Any:
    """A field's value after substitution, errors pointing at the field's own line."""
    return context.substitute(body.get(key, default), body.key_lines.get(key, body.line), f"{where}.{key}")


def _check_keys(context: _Context, body: _Mapping, allowed: set[str], where: str) -> None:
    for key in body:
        if key not in allowed:
            raise context.error(
                body.key_lines.get(key, body.line),
                f"{where}.{key}",
                f"unknown field; allowed: {', '.join(sorted(allowed))}",
            )


def _arg(parse: _Parse, body: _Mapping, where: str) -> None:
    description, context = parse.description, parse.context
    _check_keys(context, body, {"name", "default", "description"}, where)
    name = str(_require(context, body, "name", where))
    default = _optional(context, body, "default", where)
    if name in parse.pending:
        value = parse.pending.pop(name)
    elif default is not None:
        value = str(default)
    else:
        raise context.error(body.line, where, f"launch argument '{name}' has no default; give it as {name}:=<value>")
    context.variables[name] = value
    if parse.top_level:
        description.arguments.append(
            LaunchArgument(name, None if default is None else str(default), str(body.get("description", "")))
        )


def _let(parse: _Parse, body: _Mapping, where: str) -> None:
    context = parse.context
    _check_keys(context, body, {"name", "value"}, where)
    context.variables[str(_require(context, body, "name", where))] = str(_require(context, body, "value", where))


def _set_env(parse: _Parse, body: _Mapping, where: str) -> None:
    description, context = parse.description, parse.context
    _check_keys(context, body, {"name", "value"}, where)
    description.environment[str(_require(context, body, "name", where))] = str(_require(context, body, "value", where))


def _include(parse: _Parse, body: _Mapping, where: str) -> None:
    context = parse.context
    _check_keys(context, body, {"file", "arg"}, where)
    target = Path(str(_require(context, body, "file", where)))
    if not target.is_absolute():
        target = context.path.parent / target
    included_args = {}
    for k, item in enumerate(body.get("arg", []) or []):
        item_where = f"{where}.arg[{k}]"
        if not isinstance(item, _Mapping):
            raise context.error(body.line, item_where, "must be a mapping with name and value")
        included_args[str(_require(context, item, "name", item_where))] = str(
            _require(context, item, "value", item_where)
        )
    _load_into(parse.description, target, included_args, top_level=False)


def _parameter_arguments(context: _Context, body: _Mapping, where: str) -> list[str]:
    """``--params-file`` / ``-p`` arguments, in the order the file gives them."""
    result: list[str] = []
    entries = body.get("param", []) or []
    if not isinstance(entries, list):
        raise context.error(body.key_lines.get("param", body.line), f"{where}.param", "must be a list")
    for k, entry in enumerate(entries):
        entry_where = f"{where}.param[{k}]"
        if not isinstance(entry, _Mapping):
            raise context.error(body.line, entry_where, "must be a mapping with name/value or from")
        if "from" in entry:
            _check_keys(context, entry, {"from"}, entry_where)
            params_file = Path(str(_require(context, entry, "from", entry_where)))
            if not params_file.is_file():
                raise context.error(entry.line, f"{entry_where}.from", f"parameter file '{params_file}' does not exist")
            result += ["--params-file", str(params_file)]
            continue
        _check_keys(context, entry, {"name", "value"}, entry_where)
        name = str(_require(context, entry, "name", entry_where))
        raw = entry.get("value")
        if "value" not in entry:
            raise context.error(entry.line, entry_where, "missing required field 'value'")
        value = context.substitute(raw, entry.line, f"{entry_where}.value")
        if isinstance(raw, str) and "$(" in raw:
            value = yaml.safe_load(value) if value.strip() else ""  # typed as launch does
        text = _yaml_scalar(value)
        result += ["-p", f"{name}:={text}"]
    return result


def _yaml_scalar(value: Any) -> str:
    """A value as rcl parses ``-p name:=value`` (YAML), types preserved."""
    text = yaml.safe_dump(value, default_flow_style=True, width=10**9)
    return text.removesuffix("\n...\n").strip()


def _remap_arguments(context: _Context, body: _Mapping, where: str) -> list[str]:
    result: list[str] = []
    for k, entry in enumerate(body.get("remap", []) or []):
        entry_where = f"{where}.remap[{k}]"
        if not isinstance(entry, _Mapping):
            raise context.error(body.line, entry_where, "must be a mapping with from and to")
        _check_keys(context, entry, {"from", "to"}, entry_where)
        result += [
            "-r",
            f"{_require(context, entry, 'from', entry_where)}:={_require(context, entry, 'to', entry_where)}",
        ]
    return result


def _condition_holds(context: _Context, body: _Mapping, where: str) -> bool:
    """Whether the action's ``if`` is true and its ``unless`` false (a missing one holds)."""
    holds = True
    for key, wanted in (("if", True), ("unless", False)):
        if key not in body:
            continue
        line = body.key_lines.get(key, body.line)
        text = str(context.substitute(body[key], line, f"{where}.{key}")).strip().lower()
        if text not in CONDITION_VALUES:
            raise context.error(line, f"{where}.{key}", f"'{text}' is not a condition: write true, false, 1 or 0")
        holds = holds and CONDITION_VALUES[text] == wanted
    return holds


def _node(parse: _Parse, body: _Mapping, where: str) -> None:
    description, context = parse.description, parse.context
    _check_keys(context, body, NODE_KEYS, where)
    if not _condition_holds(context, body, where):
        return
    package = str(_require(context, body, "pkg", where))
    executable = str(_require(context, body, "exec", where))
    try:
        path = executable_path(package, executable)
    except LookupError_ as error:
        raise context.error(
            body.key_lines.get("exec", body.line), f"{where}.exec", f"{package}/{executable}: {error}"
        ) from None
    name = _optional(context, body, "name", where)
    namespace = str(_optional(context, body, "namespace", where, "") or "")
    output = str(_optional(context, body, "output", where, "log"))
    if output not in OUTPUT_CHOICES:
        raise context.error(
            body.key_lines.get("output"), f"{where}.output", f"'{output}' is not one of {', '.join(OUTPUT_CHOICES)}"
        )
    on_exit = body.get("on_exit")
    if on_exit is not None and on_exit not in ON_EXIT_CHOICES:
        raise context.error(
            body.key_lines.get("on_exit"), f"{where}.on_exit", f"'{on_exit}' is not one of {', '.join(ON_EXIT_CHOICES)}"
        )
    ros_arguments = []
    if name:
        ros_arguments += ["-r", f"__node:={name}"]
    if namespace:
        ros_arguments += ["-r", f"__ns:={namespace if namespace.startswith('/') else '/' + namespace}"]
    ros_arguments += _parameter_arguments(context, body, where) + _remap_arguments(context, body, where)
    ros_arguments += shlex.split(str(_optional(context, body, "ros_args", where, "")))
    # launch-prefix: a command the node runs under (as launch_ros), e.g. 'chrt --idle 0' or 'nice -n 5'
    prefix = [part for part in shlex.split(str(_optional(context, body, "launch-prefix", where, "") or "")) if part]
    command = [*prefix, str(path), *shlex.split(str(_optional(context, body, "args", where, "")))]
    if ros_arguments:
        command += ["--ros-args", *ros_arguments]
    env = {
        str(e["name"]): str(context.substitute(e["value"], body.line, f"{where}.env"))
        for e in body.get("env", []) or []
    }
    description.nodes.append(
        NodeSpec(package, executable, command, name, namespace, output, on_exit == "shutdown", env, body.line)
    )


_ACTIONS = {"arg": _arg, "let": _let, "set_env": _set_env, "include": _include, "node": _node}
