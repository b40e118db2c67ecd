"""numpy arrays to ROS sequence fields without a per-element Python loop.

Generated message classes store ``float64[]`` and ``uint16[]`` fields as
``array.array``; handing them one built from the raw bytes is far cheaper
than letting the setter check every element of a numpy array.
"""

from __future__ import annotations

from array import array

import numpy as np


def doubles(values: np.ndarray) -> array:
    """A ``float64[]`` field value."""
    field = array("d")
    field.frombytes(np.ascontiguousarray(values, dtype=np.float64).tobytes())
    return field


def uint16s(values: np.ndarray) -> array:
    """A ``uint16[]`` field value."""
    field = array("H")
    field.frombytes(np.ascontiguousarray(values, dtype=np.uint16).tobytes())
    return field
