"""Make the CMake exports of the ROS 2 PyPI wheels usable on this machine.

The wheels were built in a manylinux container, and their exported CMake
targets name that container's Python include directory and numpy include
directory. CMake refuses imported targets with non-existent include paths,
so building any interface package fails until those two paths are rewritten
to the local ones. Idempotent: a second run finds nothing to rewrite.
"""

from __future__ import annotations

import sys
import sysconfig
from pathlib import Path

import numpy

BUILDER_PYTHON_INCLUDE = "/opt/python/cp311-cp311/include/python3.11"
BUILDER_NUMPY_INCLUDE = "/opt/python/cp311-cp311/lib/python3.11/site-packages/numpy/_core/include"


def rewrite(cmake_file: Path, replacements: dict[str, str]) -> bool:
    """Rewrite one file in place; return whether anything changed."""
    text = cmake_file.read_text(encoding="utf-8")
    new_text = text
    for old, new in replacements.items():
        new_text = new_text.replace(old, new)
    if new_text == text:
        return False
    cmake_file.write_text(new_text, encoding="utf-8")
    return True


def main(prefix: str) -> int:
    replacements = {
        # numpy's path first: it contains the Python prefix of the builder.
        BUILDER_NUMPY_INCLUDE: numpy.get_include(),
        BUILDER_PYTHON_INCLUDE: sysconfig.get_paths()["include"],
    }
    changed = [f for f in sorted(Path(prefix, "share").rglob("*.cmake")) if rewrite(f, replacements)]
    print(f"  rewrote builder paths in {len(changed)} CMake file(s)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
