"""Package and executable lookup through the ament index, as ros2cli does it."""

from __future__ import annotations

import os
from pathlib import Path

from ament_index_python.packages import PackageNotFoundError, get_package_prefix, get_package_share_directory


class LookupError_(Exception):
    """A package, executable or file that cannot be found: ros2cli's wording."""


def package_prefix(package: str) -> Path:
    try:
        return Path(get_package_prefix(package))
    except PackageNotFoundError:
        raise LookupError_(f"Package '{package}' not found") from None


def package_share(package: str) -> Path:
    try:
        return Path(get_package_share_directory(package))
    except PackageNotFoundError:
        raise LookupError_(f"Package '{package}' not found") from None


def executables(package: str) -> list[str]:
    """Names of the executables a package installs to ``lib/<package>``."""
    directory = package_prefix(package) / "lib" / package
    if not directory.is_dir():
        return []
    return sorted(entry.name for entry in directory.iterdir() if entry.is_file() and os.access(entry, os.X_OK))


def executable_path(package: str, name: str) -> Path:
    """``<prefix>/lib/<package>/<name>``, or ros2cli's 'No executable found'."""
    if name not in executables(package):
        raise LookupError_("No executable found")
    return package_prefix(package) / "lib" / package / name
