"""Parsing of YAML launch files: substitutions, arguments, parameters, errors."""

from __future__ import annotations

import textwrap
from pathlib import Path

import pytest

from maglev_ros2.launch_file import LaunchFileError, _yaml_scalar, load

HEARTBEAT_NODE = """\
- node:
    pkg: maglev_common
    exec: heartbeat
"""


def write(tmp_path: Path, body: str, name: str = "test.launch.yaml") -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(body))
    return path


def test_node_command_carries_name_namespace_params_and_remaps(tmp_path: Path) -> None:
    (tmp_path / "p.yaml").write_text("/**:\n  ros__parameters:\n    rate: 2.0\n")
    path = write(tmp_path, """\
        launch:
        - arg: {name: speed, default: "600.0"}
        - let: {name: label, value: "v=$(var speed)"}
        - node:
            pkg: maglev_common
            exec: heartbeat
            name: beat
            namespace: maglev
            args: "--extra 1"
            param:
            - {from: $(dirname)/p.yaml}
            - {name: message, value: $(var label)}
            - {name: rate, value: 5.0}
            - {name: gains, value: [1, 2.5]}
            remap:
            - {from: ~/heartbeat, to: /pulse}
        """)
    description = load(path, {"speed": "100.0"})
    (node,) = description.nodes
    assert node.command[0].endswith("lib/maglev_common/heartbeat")
    assert node.command[1:3] == ["--extra", "1"]
    ros_args = node.command[node.command.index("--ros-args") + 1:]
    assert ros_args == [
        "-r", "__node:=beat", "-r", "__ns:=/maglev",
        "--params-file", str(tmp_path / "p.yaml"),
        "-p", "message:=v=100.0", "-p", "rate:=5.0", "-p", "gains:=[1, 2.5]",
        "-r", "~/heartbeat:=/pulse",
    ]
    assert [a.name for a in description.arguments] == ["speed"]


@pytest.mark.parametrize(("prefix", "before"), [("chrt --idle 0", ["chrt", "--idle", "0"]), ("''", [])])
def test_launch_prefix_goes_before_the_executable(tmp_path: Path, prefix: str, before: list[str]) -> None:
    path = write(tmp_path, f"""\
        launch:
        - arg: {{name: prefix, default: {prefix}}}
        - node:
            pkg: maglev_common
            exec: heartbeat
            launch-prefix: $(var prefix)
            name: beat
        """)
    (node,) = load(path, {}).nodes
    executable = node.command.index(next(part for part in node.command if part.endswith("lib/maglev_common/heartbeat")))
    assert node.command[:executable] == before
    assert node.command[executable + 1:] == ["--ros-args", "-r", "__node:=beat"]


def test_yaml_scalar_keeps_types_for_rcl() -> None:
    assert _yaml_scalar(5) == "5"
    assert _yaml_scalar(5.0) == "5.0"
    assert _yaml_scalar("8000") == "'8000'"
    assert _yaml_scalar(True) == "true"


def test_include_passes_arguments(tmp_path: Path) -> None:
    write(tmp_path, "launch:\n- arg: {name: who}\n- node:\n    pkg: maglev_common\n    exec: heartbeat\n"
          "    name: $(var who)\n", "inner.launch.yaml")
    path = write(tmp_path, "launch:\n- include:\n    file: inner.launch.yaml\n    arg:\n    - {name: who, value: x1}\n")
    assert [n.name for n in load(path, {}).nodes] == ["x1"]


@pytest.mark.parametrize("flag, started", [
    ("true", ["with"]), ("False", ["without"]), ("1", ["with"]), ("0", ["without"])])
def test_if_and_unless_start_a_node_or_not(tmp_path: Path, flag: str, started: list[str]) -> None:
    nodes = "".join(f"{HEARTBEAT_NODE}    name: {name}\n    {condition}: $(var flag)\n"
                    for name, condition in (("with", "if"), ("without", "unless")))
    path = write(tmp_path, "launch:\n- arg: {name: flag, default: 'false'}\n" + nodes)
    assert [n.name for n in load(path, {"flag": flag}).nodes] == started


@pytest.mark.parametrize("body, expected", [
    ("launch:\n- node:\n    pkg: maglev_common\n", ":3: launch[0].node: missing required field 'exec'"),
    ("launch:\n- nod:\n    pkg: x\n", ":2: launch[0]: unknown action 'nod'"),
    (HEARTBEAT_NODE.replace("- node:", "launch:\n- node:") + "    output: loud\n",
     ":5: launch[0].node.output: 'loud' is not one of screen, log, both"),
    ("launch:\n- node:\n    pkg: maglev_common\n    exec: nope\n",
     ":4: launch[0].node.exec: maglev_common/nope: No executable"),
    ("launch:\n- node:\n    pkg: [unclosed\n", ":4: yaml:"),
    (HEARTBEAT_NODE.replace("- node:", "launch:\n- node:") + "    if: maybe\n",
     ":5: launch[0].node.if: 'maybe' is not a condition: write true, false, 1 or 0"),
    ("nodes: []\n", ":1: launch: the file must be a mapping with the single key 'launch'"),
    ("launch:\n- arg: {name: needed}\n", ":2: launch[0].arg: launch argument 'needed' has no default"),
    ("launch:\n- node:\n    pkg: maglev_common\n    exec: heartbeat\n    name: $(var missing)\n",
     ":5: launch[0].node.name: $(var missing): \"launch configuration 'missing' does not exist\""),
    ("launch:\n- node:\n    pkg: maglev_common\n    exec: heartbeat\n    param:\n    - {from: /no/such.yaml}\n",
     ":6: launch[0].node.param[0].from: parameter file '/no/such.yaml' does not exist"),
])
def test_malformed_files_name_line_and_field(tmp_path: Path, body: str, expected: str) -> None:
    path = write(tmp_path, body)
    with pytest.raises(LaunchFileError) as error:
        load(path, {})
    assert f"{path}{expected}" in str(error.value)


def test_unknown_launch_argument_is_refused(tmp_path: Path) -> None:
    path = write(tmp_path, "launch:\n" + HEARTBEAT_NODE)
    with pytest.raises(LaunchFileError, match="unknown launch argument"):
        load(path, {"speeed": "1"})
