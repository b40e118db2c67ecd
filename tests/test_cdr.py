"""The lockstep codec against rclpy's own serialization, both ways.

Bytes are compared through rclpy's decoder, not directly: Fast DDS leaves the
alignment padding of a serialized message uninitialised, and its buffers can
end in spare bytes.
"""

from __future__ import annotations

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Header

from maglev_common.cdr import CdrError, codec, stamp_fields
from maglev_msgs.msg import (
    BodyAccelerations,
    ControlVoltage,
    ControlVoltageBatch,
    GuidewayDeflection,
    GuidewayLoad,
    GuidewaySpans,
    MagnetForces,
    SensorFrame,
)

RNG = np.random.default_rng(7)


def header(frame_id: str) -> Header:
    message = Header(frame_id=frame_id)
    message.stamp.sec, message.stamp.nanosec = 12, 345_678_901
    return message


def doubles(n: int) -> list[float]:
    return [float(v) for v in RNG.normal(size=n)]


def examples(n: int, frame_id: str) -> list[object]:
    """One message of each type the loop exchanges, with ``n`` elements per sequence."""
    ids = [int(k) for k in RNG.permutation(max(n, 1))[:n]]
    return [
        SensorFrame(header=header(frame_id), step=2**40 + 3, position=1.5, speed=166.7, control_point_ids=ids,
                    gap=doubles(n), gap_rate=doubles(n), acceleration=doubles(n), current=doubles(n)),
        ControlVoltageBatch(header=header(frame_id), step=7, control_point_ids=ids, voltage=doubles(n),
                            current_reference=doubles(n)),
        ControlVoltage(header=header(frame_id), control_point_id=3, step=9, voltage=-1.25, current_reference=20.0),
        BodyAccelerations(header=header(frame_id), step=11, sample_count=3, sample_period=1e-3,
                          body_names=[f"body{k}" for k in range(n)], body_kinds=["carbody"] * n,
                          vertical=doubles(3 * n), lateral=doubles(3 * n)),
        MagnetForces(header=header(frame_id), step=13, sample_count=2, sample_period=1e-3, control_point_ids=ids,
                     force=doubles(2 * n)),
        Clock(clock=header(frame_id).stamp),
        GuidewayLoad(header=header(frame_id), step=17, dt=1e-3, velocity=22.2, load=doubles(n), position=doubles(n)),
        GuidewayDeflection(header=header(frame_id), step=19, deflection=doubles(n), rate=doubles(n)),
        GuidewaySpans(header=header(frame_id), step=23, span_index=[int(k) for k in range(n)],
                      span_start=doubles(n), deflection=doubles(n), acceleration=doubles(n)),
    ]


def as_leaves(message: object, leaves: list[tuple[str, str]]) -> dict[str, object]:
    values = {}
    for name, _ in leaves:
        value = message
        for part in name.split("."):
            value = getattr(value, part)
        values[name] = value
    return values


# Element counts and frame ids chosen to move every alignment: odd uint16 counts, empty sequences,
# strings whose length leaves the next field on every offset modulo 8.
CASES = [(n, frame_id) for n in (0, 1, 3, 52) for frame_id in ("", "a", "hs77", "ls20_x")]


@pytest.mark.parametrize("n, frame_id", CASES)
def test_encoded_bytes_deserialize_to_the_message(n: int, frame_id: str) -> None:
    for message in examples(n, frame_id):
        flat = codec(type(message))
        encoded = flat.encode(as_leaves(message, flat.leaves))
        assert deserialize_message(encoded, type(message)) == message, type(message).__name__


@pytest.mark.parametrize("n, frame_id", CASES)
def test_decode_reads_what_rclpy_serialized(n: int, frame_id: str) -> None:
    for message in examples(n, frame_id):
        flat = codec(type(message))
        decoded = flat.decode(serialize_message(message))
        for name, expected in as_leaves(message, flat.leaves).items():
            value = decoded[name]
            if isinstance(value, np.ndarray):
                assert np.array_equal(value, np.asarray(expected)), name
            else:
                assert value == (list(expected) if isinstance(expected, list) else expected), name
        assert deserialize_message(flat.encode(decoded), type(message)) == message


def test_truncated_bytes_are_a_clear_error() -> None:
    message = examples(52, "hs77")[0]
    data = serialize_message(message)
    with pytest.raises(CdrError, match="SensorFrame"):
        codec(SensorFrame).decode(data[: len(data) // 2])
    with pytest.raises(CdrError, match="not little-endian CDR"):
        codec(SensorFrame).decode(b"\x00\x00\x00\x00" + data[4:])


def test_stamp_fields_split_nanoseconds() -> None:
    assert stamp_fields(12_345_678_901) == {"header.stamp.sec": 12, "header.stamp.nanosec": 345_678_901}


@pytest.mark.parametrize("n, frame_id", [(0, ""), (3, "a"), (52, "hs77")])
def test_fixed_writer_rewrites_the_numbers_in_place(n: int, frame_id: str) -> None:
    first, second = examples(n, frame_id)[0], examples(n, frame_id)[0]
    flat = codec(SensorFrame)
    writer = flat.fixed(as_leaves(first, flat.leaves))
    changed = {name: value for name, value in as_leaves(second, flat.leaves).items()
               if name not in ("header.frame_id", "control_point_ids")}
    expected = second
    expected.control_point_ids = first.control_point_ids
    assert deserialize_message(writer.encode(changed), SensorFrame) == expected
    assert deserialize_message(writer.encode({}), SensorFrame) == expected  # unchanged leaves stay
    with pytest.raises(ValueError, match=f"gap: {n + 1} elements"):
        writer.encode({"gap": np.zeros(n + 1)})
    with pytest.raises(ValueError, match="a string changed"):
        writer.encode({"header.frame_id": frame_id + "x"})


def test_decoding_messages_of_a_known_layout_reads_each_one() -> None:
    """The remembered offsets serve the next message of the same shape, never a different one."""
    flat = codec(SensorFrame)
    first, second = examples(52, "hs77")[0], examples(52, "hs77")[0]
    other_name = examples(52, "ls20")[0]
    other_name.header = first.header
    for message in (first, second, other_name, first):
        decoded = flat.decode(serialize_message(message))
        assert decoded["header.frame_id"] == message.header.frame_id
        assert decoded.step == message.step and decoded.position == message.position
        assert np.array_equal(decoded.gap, np.asarray(message.gap))
        assert np.array_equal(decoded.control_point_ids, np.asarray(message.control_point_ids))


@pytest.mark.parametrize("n, frame_id", CASES)
def test_nested_fields_read_as_the_deserialized_message(n: int, frame_id: str) -> None:
    """Code written for rclpy's message objects (``message.header.stamp.sec``) reads the decoded bytes alike."""
    for message in examples(n, frame_id):
        flat = codec(type(message))
        nested = flat.decode(serialize_message(message)).nested()
        for name in as_leaves(message, flat.leaves):
            expected, value = message, nested
            for part in name.split("."):
                expected, value = getattr(expected, part), getattr(value, part)
            assert np.array_equal(np.asarray(value), np.asarray(expected)), name
