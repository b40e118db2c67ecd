"""CDR bytes of flat ROS messages with NumPy: the lockstep loop's codec.

rclpy's typed path costs tens of microseconds per message in Python (a
``float64[]`` setter copies element by element, ``deserialize_message`` of a
sensor frame takes about 57 us), while publishing serialized bytes and
reading a subscription's raw bytes go straight to rcl. On a 1 kHz lockstep
loop that difference is most of a step, so the simulator and the PID
containers exchange CDR bytes built and read here: a double sequence is one
``np.frombuffer`` (a view, no copy) or one ``tobytes``.

The layout is XCDR1 little endian, as Fast DDS writes it: a 4-byte
encapsulation header, then the fields in order, each primitive aligned to
its size counted from the end of that header, a ``uint32`` element count
before each sequence and a ``uint32`` length (with the NUL) before each
string. Layouts are derived from the generated message classes, so a
changed ``.msg`` changes the codec; the round trip against
``rclpy.serialization`` is tested for every message that uses it.

Supported: primitive numbers, strings, nested messages, and unbounded
sequences of primitives and strings -- what the maglev loop messages use.
"""

from __future__ import annotations

import importlib
import struct
from functools import cache
from types import SimpleNamespace
from typing import Any

import numpy as np

ENCAPSULATION = b"\x00\x01\x00\x00"  # CDR, little endian
_PRIMITIVES = {  # ROS field type -> NumPy dtype
    "boolean": "<u1", "octet": "<u1", "uint8": "<u1", "int8": "<i1", "char": "<u1",
    "uint16": "<u2", "int16": "<i2", "uint32": "<u4", "int32": "<i4",
    "uint64": "<u8", "int64": "<i8", "float": "<f4", "double": "<f8",
}
MAX_LAYOUTS = 8  # message shapes a codec remembers
_STRUCT = {"<u1": "B", "<i1": "b", "<u2": "H", "<i2": "h", "<u4": "I", "<i4": "i", "<u8": "Q", "<i8": "q",
           "<f4": "f", "<f8": "d"}


class CdrError(ValueError):
    """Bytes that are not a message of the expected layout."""


class Fields(dict):
    """Decoded fields by dotted name (``header.stamp.sec``); plain names also as attributes."""

    def __getattr__(self, name: str) -> Any:
        try:
            return self[name]
        except KeyError:
            raise AttributeError(name) from None

    def nested(self) -> SimpleNamespace:
        """The fields as nested attributes (``.header.stamp.sec``), like the message object
        rclpy would have deserialized: code written for those reads these unchanged."""
        root = SimpleNamespace()
        for name, value in self.items():
            *parents, leaf = name.split(".")
            node = root
            for parent in parents:
                node = node.__dict__.setdefault(parent, SimpleNamespace())
            setattr(node, leaf, value)
        return root


def _message_class(type_name: str) -> type:
    package, name = type_name.split("/")
    return getattr(importlib.import_module(f"{package}.msg"), name)


def _flatten(message_type: type, prefix: str = "") -> list[tuple[str, str]]:
    """(dotted name, kind) of every leaf field; kind is a dtype, 'string', or either with '[]'."""
    leaves = []
    for name, ros_type in message_type.get_fields_and_field_types().items():
        path = prefix + name
        sequence = ros_type.startswith("sequence<") and ros_type.endswith(">")
        element = ros_type[len("sequence<"):-1] if sequence else ros_type
        if element in _PRIMITIVES or element == "string":
            kind = _PRIMITIVES.get(element, "string")
            leaves.append((path, kind + "[]" if sequence else kind))
        elif "/" in element and not sequence:
            leaves += _flatten(_message_class(element), path + ".")
        else:
            raise TypeError(f"{message_type.__name__}.{path}: {ros_type} is not supported by the CDR codec")
    return leaves


class FlatCodec:
    """Encoder and decoder of one message type's CDR bytes."""

    def __init__(self, message_type: type) -> None:
        self.message_type = message_type
        self.leaves = _flatten(message_type)
        self._layouts: dict[int, _Layout] = {}  # by message length: offsets of a message decoded before

    def decode(self, data: bytes) -> Fields:
        """The fields of ``data``; number sequences are read-only NumPy views of it.

        A run's messages of one type share their layout (same strings, same
        sequence lengths): the offsets found for the last one are tried first,
        checked by reading every length field in one ``struct`` call.
        """
        layout = self._layouts.get(len(data))
        if layout is not None:
            decoded = layout.read(data)
            if decoded is not None:
                return decoded
        values = self._walk(data)
        self._layouts[len(data)] = _Layout(self, data, values)
        if len(self._layouts) > MAX_LAYOUTS:
            self._layouts.pop(next(iter(self._layouts)))
        return values

    def _walk(self, data: bytes) -> Fields:
        """Decode field by field (the general path)."""
        if data[:2] != ENCAPSULATION[:2]:
            raise CdrError(f"{self.message_type.__name__}: not little-endian CDR (header {data[:4]!r})")
        values = Fields()
        offset = 4
        try:
            for name, kind in self.leaves:
                values[name], offset = _read(data, offset, kind)
        except (struct.error, ValueError, UnicodeDecodeError) as error:
            raise CdrError(f"{self.message_type.__name__}.{name}: {error}") from None
        return values

    def fixed(self, example: dict[str, Any]) -> FixedWriter:
        """A writer that re-encodes messages laid out like ``example`` (every leaf given)."""
        return FixedWriter(self, example)

    def encode(self, values: dict[str, Any]) -> bytes:
        """CDR bytes of a message with these fields (every leaf must be given)."""
        out = bytearray(ENCAPSULATION)
        for name, kind in self.leaves:
            _write(out, values[name], kind)
        return bytes(out)


class _Layout:
    """Where each leaf of one decoded message sits, to read the next one of the same shape at once."""

    def __init__(self, codec: FlatCodec, data: bytes, values: Fields) -> None:
        checks, scalars, self._strings, self._arrays = [], [], [], []
        offset = 4
        for name, kind in codec.leaves:
            start = offset
            _, offset = _read(data, offset, kind)
            if kind in _STRUCT:
                scalars.append((name, _aligned(start, np.dtype(kind).itemsize), _STRUCT[kind]))
            elif kind in ("string", "string[]"):  # the same bytes, so the same text
                checks.append(_aligned(start, 4))
                self._strings.append((name, _aligned(start, 4), offset, data[_aligned(start, 4):offset]))
            else:
                checks.append(_aligned(start, 4))
                count = len(values[name])
                first = offset - count * np.dtype(kind[:-2]).itemsize
                self._arrays.append((name, kind[:-2], count, first))
        self._texts = {name: values[name] for name, *_ in self._strings}
        self._scalar_names = [name for name, _, _ in sorted(scalars, key=lambda field: field[1])]
        self._scalar_format, self._check_format = _gapped(scalars), _gapped([("", at, "I") for at in checks])
        self._check_values = struct.unpack_from(self._check_format, data, 0) if checks else ()

    def read(self, data: bytes) -> Fields | None:
        """The fields of ``data`` if it has this layout (same lengths and strings), else None."""
        if self._check_values and struct.unpack_from(self._check_format, data, 0) != self._check_values:
            return None
        values = Fields(zip(self._scalar_names, struct.unpack_from(self._scalar_format, data, 0), strict=True))
        for name, start, end, raw in self._strings:
            if data[start:end] != raw:
                return None
            values[name] = self._texts[name]
        for name, dtype, count, first in self._arrays:
            values[name] = np.frombuffer(data, dtype=dtype, count=count, offset=first)
        return values


def _gapped(fields: list[tuple[str, int, str]]) -> str:
    """One ``struct`` format reading the given (name, offset, code) fields, with pad bytes between."""
    form, position = "<", 0
    for _, offset, code in sorted(fields, key=lambda field: field[1]):
        form += f"{offset - position}x{code}" if offset > position else code
        position = offset + struct.calcsize("<" + code)
    return form


def _aligned(offset: int, size: int) -> int:
    return offset + (-(offset - 4)) % size


def _read(data: bytes, offset: int, kind: str) -> tuple[Any, int]:
    if kind == "string":
        offset = _aligned(offset, 4)
        (length,) = struct.unpack_from("<I", data, offset)
        end = offset + 4 + length
        if length == 0 or end > len(data):
            raise ValueError(f"string of length {length} at byte {offset} does not fit {len(data)} bytes")
        return data[offset + 4:end - 1].decode(), end
    if kind.endswith("[]"):
        offset = _aligned(offset, 4)
        (count,) = struct.unpack_from("<I", data, offset)
        offset += 4
        element = kind[:-2]
        if element == "string":
            strings = []
            for _ in range(count):
                text, offset = _read(data, offset, "string")
                strings.append(text)
            return strings, offset
        size = np.dtype(element).itemsize
        if count:
            offset = _aligned(offset, size)
        return np.frombuffer(data, dtype=element, count=count, offset=offset), offset + count * size
    size = np.dtype(kind).itemsize
    offset = _aligned(offset, size)
    return struct.unpack_from("<" + _STRUCT[kind], data, offset)[0], offset + size


def _pad(out: bytearray, size: int) -> None:
    out += b"\x00" * ((-(len(out) - 4)) % size)


def _write(out: bytearray, value: Any, kind: str) -> int:
    """Append one leaf; returns the offset of its value (of its elements, for a sequence)."""
    if kind == "string":
        encoded = str(value).encode()
        _pad(out, 4)
        out += struct.pack("<I", len(encoded) + 1)
        start = len(out)
        out += encoded + b"\x00"
        return start
    if kind.endswith("[]"):
        element = kind[:-2]
        _pad(out, 4)
        out += struct.pack("<I", len(value))
        if element == "string":
            start = len(out)
            for text in value:
                _write(out, text, "string")
            return start
        if len(value):
            _pad(out, np.dtype(element).itemsize)
        start = len(out)
        out += np.ascontiguousarray(value, dtype=element).tobytes()
        return start
    _pad(out, np.dtype(kind).itemsize)
    start = len(out)
    out += struct.pack("<" + _STRUCT[kind], value)
    return start


class FixedWriter:
    """Re-encodes messages whose strings and sequence lengths stay those of a first example.

    A loop message keeps its layout for a whole run (same frame id, same
    control points), so its bytes are a template in which each step writes
    the numbers in place: one ``struct.pack_into`` per scalar and one
    NumPy copy per sequence, instead of building the message anew.
    """

    def __init__(self, codec: FlatCodec, example: dict[str, Any]) -> None:
        self.codec = codec
        self._buffer = bytearray(ENCAPSULATION)
        self._example = dict(example)
        self._scalars: dict[str, tuple[str, int]] = {}
        starts = [_write(self._buffer, example[name], kind) for name, kind in codec.leaves]
        self._arrays: dict[str, np.ndarray] = {}  # views into the finished buffer (it must not grow after)
        for (name, kind), start in zip(codec.leaves, starts, strict=True):
            if kind in _STRUCT:
                self._scalars[name] = ("<" + _STRUCT[kind], start)
            elif kind.endswith("[]") and kind != "string[]":
                self._arrays[name] = np.frombuffer(self._buffer, dtype=kind[:-2], count=len(example[name]),
                                                   offset=start)

    def encode(self, changes: dict[str, Any]) -> bytes:
        """The bytes with ``changes`` written over the template (the other leaves keep their values)."""
        for name, value in changes.items():
            if name in self._scalars:
                form, start = self._scalars[name]
                struct.pack_into(form, self._buffer, start, value)
            elif name in self._arrays:
                view = self._arrays[name]
                if len(value) != len(view):
                    raise ValueError(f"{self.codec.message_type.__name__}.{name}: {len(value)} elements where "
                                     f"the template has {len(view)}")
                view[:] = value
            elif value != self._example[name]:
                raise ValueError(f"{self.codec.message_type.__name__}.{name}: a string changed ({value!r}); "
                                 "build a new writer")
        return bytes(self._buffer)


@cache
def codec(message_type: type) -> FlatCodec:
    """The (cached) codec of a generated message class."""
    return FlatCodec(message_type)


def stamp_fields(nanoseconds: int, prefix: str = "header.stamp") -> dict[str, int]:
    """A ``builtin_interfaces/Time`` as the codec's leaves."""
    sec, nanosec = divmod(int(nanoseconds), 1_000_000_000)
    return {f"{prefix}.sec": sec, f"{prefix}.nanosec": nanosec}

