"""Messages from YAML values and to CSV, as rosidl_runtime_py does (it is not among the wheels).

``ros2 topic pub``, ``ros2 service call`` and ``ros2 topic echo --csv``
need the two conversions; they work on the generated Python classes alone
(no rclpy), so they are tested without a ROS graph.
"""

from __future__ import annotations

import array
import re
from typing import Any

from maglev_ros2.graph import message_class

_NESTED = re.compile(r"^(?:sequence<)?([A-Za-z_]\w*)/([A-Za-z_]\w*)(?:, *\d+)?>?(?:\[\d*\])?$")


def _nested_class(field_type: str) -> type | None:
    """The message class of a field whose type is ``pkg/Type`` (single, array or sequence), else None."""
    match = _NESTED.match(field_type.replace(" ", ""))
    return message_class(f"{match.group(1)}/msg/{match.group(2)}") if match else None


def _converted(current: Any, value: Any, field_type: str) -> Any:
    """``value`` in the form the field takes: messages built from dicts, numbers widened to float."""
    cls = _nested_class(field_type)
    if cls is not None and isinstance(value, list):
        return [set_message_fields(cls(), item) if isinstance(item, dict) else item for item in value]
    if cls is not None and isinstance(value, dict):
        return set_message_fields(current if hasattr(current, "get_fields_and_field_types") else cls(), value)
    if "float" in field_type or "double" in field_type:
        return [float(v) for v in value] if isinstance(value, list) else float(value)
    return value


def set_message_fields(message: Any, values: dict[str, Any]) -> Any:
    """Fill ``message`` from a dict (parsed YAML); a missing field keeps its default. Returns ``message``."""
    if not isinstance(values, dict):
        raise TypeError(f"expected a dictionary of field values for {type(message).__name__}, got {values!r}")
    fields = message.get_fields_and_field_types()
    for name, value in values.items():
        if name not in fields:
            raise AttributeError(f"{type(message).__name__} has no field '{name}' (fields: {', '.join(fields)})")
        setattr(message, name, _converted(getattr(message, name), value, fields[name]))
    return message


def _csv_value(value: Any) -> str:
    if isinstance(value, (list, tuple, array.array)) or type(value).__name__ == "ndarray":
        return ",".join(_csv_value(item) for item in value)
    if hasattr(value, "get_fields_and_field_types"):
        return message_to_csv(value)
    if hasattr(value, "item"):  # a NumPy scalar
        value = value.item()
    return str(value)


def message_to_csv(message: Any) -> str:
    """One line of comma-separated field values, nested messages and arrays flattened in field order."""
    return ",".join(_csv_value(getattr(message, name)) for name in message.get_fields_and_field_types())
