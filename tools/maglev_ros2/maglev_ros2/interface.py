"""``ros2 interface list|show``: the installed interfaces and their definitions, as ros2interface prints them.

The interface packages (the wheels' and the workspace's) register in the
ament index (``rosidl_interfaces``) and install their ``.msg``/``.srv``/
``.action`` files under ``share/<pkg>/<kind>/``; both are plain files, so
no ROS graph is needed.
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

from ament_index_python import get_package_share_directory, get_resource, get_resources
from ament_index_python.packages import PackageNotFoundError

KINDS = {"msg": "Messages", "srv": "Services", "action": "Actions"}
PRIMITIVES = frozenset({"bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16",
                        "int32", "uint32", "int64", "uint64", "string", "wstring"})
_FIELD_TYPE = re.compile(r"^\s*([A-Za-z_][\w/]*)")


def add_arguments(verbs: argparse._SubParsersAction) -> None:
    parser = verbs.add_parser("interface", help="Show information about ROS interfaces")
    commands = parser.add_subparsers(title="Commands", dest="interface_verb",
                                     metavar="Call `ros2 interface <command> -h` for more detailed usage.")
    parser.set_defaults(handler=lambda _options: parser.print_help() or 0)
    listing = commands.add_parser("list", help="List all interface types available")
    only = listing.add_mutually_exclusive_group()
    only.add_argument("-m", "--only-msgs", action="store_true", help="Print out only the message types")
    only.add_argument("-s", "--only-srvs", action="store_true", help="Print out only the service types")
    only.add_argument("-a", "--only-actions", action="store_true", help="Print out only the action types")
    listing.set_defaults(handler=interface_list)
    show = commands.add_parser("show", help="Output the interface definition")
    show.add_argument("type", help="Show an interface definition (e.g. 'example_interfaces/msg/String')")
    comments = show.add_mutually_exclusive_group()
    comments.add_argument("--all-comments", action="store_true",
                          help="Show all comments, including for nested interface definitions")
    comments.add_argument("--no-comments", action="store_true", help="Show no comments or whitespace")
    show.set_defaults(handler=interface_show)


def interfaces() -> dict[str, list[str]]:
    """``{kind: sorted 'pkg/kind/Name'}`` of every registered interface."""
    found: dict[str, set[str]] = {kind: set() for kind in KINDS}
    for package in get_resources("rosidl_interfaces"):
        content, _path = get_resource("rosidl_interfaces", package)
        for line in content.splitlines():
            kind, _, file_name = line.strip().partition("/")
            if kind in found and "." in file_name:
                found[kind].add(f"{package}/{kind}/{file_name.rsplit('.', 1)[0]}")
    return {kind: sorted(names) for kind, names in found.items()}


def interface_list(options: argparse.Namespace) -> int:
    wanted = [k for k, flag in (("msg", options.only_msgs), ("srv", options.only_srvs),
                                ("action", options.only_actions)) if flag] or list(KINDS)
    for kind, names in interfaces().items():
        if kind in wanted:
            print(f"{KINDS[kind]}:")
            for name in names:
                print(f"    {name}")
    return 0


def definition_path(type_name: str) -> Path:
    parts = type_name.split("/")
    if len(parts) != 3 or parts[1] not in KINDS:
        raise LookupError(f"Invalid name '{type_name}'. Expected three parts separated by '/'")
    package, kind, name = parts
    try:
        path = Path(get_package_share_directory(package)) / kind / f"{name}.{kind}"
    except PackageNotFoundError:
        raise LookupError(f"Unknown package '{package}'") from None
    if not path.is_file():
        raise LookupError(f"Could not find the interface '{path}'")
    return path


def _is_comment_or_blank(line: str) -> bool:
    return not line.strip() or line.lstrip().startswith("#")


def _strip_comment(line: str) -> str:
    """The line without its trailing comment (a '#' inside a quoted default stays)."""
    quote = None
    for index, char in enumerate(line):
        if char in "'\"" and quote in (None, char):
            quote = None if quote else char
        elif char == "#" and quote is None:
            return line[:index].rstrip()
    return line.rstrip()


def _nested_type(line: str, package: str) -> str | None:
    """``pkg/msg/Type`` of a field line whose type is a message, else None."""
    match = _FIELD_TYPE.match(line)
    if not match or _is_comment_or_blank(line):  # constants are always of primitive types
        return None
    base = re.sub(r"\[.*$", "", match.group(1))
    if base in PRIMITIVES or base.startswith(("string<", "wstring<")) or base == "---":
        return None
    if base == "Header":
        return "std_msgs/msg/Header"
    pkg, _, name = base.rpartition("/")
    return f"{pkg or package}/msg/{name}"


def render(text: str, package: str, depth: int = 0, all_comments: bool = False, no_comments: bool = False) -> list[str]:
    """The definition's lines, each message-typed field followed by its type's, one tab deeper.

    Nested definitions lose their comments and blank lines unless ``all_comments``;
    ``no_comments`` drops them everywhere, as ros2interface does.
    """
    keep_comments = not no_comments and (depth == 0 or all_comments)
    lines: list[str] = []
    for line in text.splitlines():
        if _is_comment_or_blank(line) and not line.strip().startswith("---"):
            if keep_comments:
                lines.append("\t" * depth + line)
            continue
        lines.append("\t" * depth + (line.rstrip() if keep_comments else _strip_comment(line)))
        nested = _nested_type(line, package)
        if nested:
            try:
                nested_text = definition_path(nested).read_text(encoding="utf-8")
            except LookupError:
                continue
            lines += render(nested_text, nested.split("/")[0], depth + 1, all_comments, no_comments)
    return lines


def interface_show(options: argparse.Namespace) -> int:
    try:
        text = definition_path(options.type).read_text(encoding="utf-8")
    except LookupError as error:
        print(error, file=sys.stderr)
        return 1
    for line in render(text, options.type.split("/")[0], 0, options.all_comments, options.no_comments):
        print(line)
    return 0
