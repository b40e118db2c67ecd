"""Shared validation helpers for the YAML data files (vehicles, scenarios, gains).

Every problem in a parameter file is reported as one :class:`ConfigError`
that names the file and the dotted field path, so a user can fix the file
without reading code. Loaders check everything before anything is built or
written.
"""

from __future__ import annotations

import copy
import functools
import math
import re
from collections.abc import Iterable, Mapping, Sequence
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

__all__ = ["ConfigError", "Fields", "YamlLoader", "load_yaml_file", "parse_yaml_text"]


class YamlLoader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):  # type: ignore[misc]
    """Safe loader that also reads ``1e5`` / ``2.0e6`` as floats.

    Plain PyYAML follows YAML 1.1 and returns such scientific literals as
    strings, which would make ordinary parameter files fail validation.
    The libyaml parser, where PyYAML has it, reads a vehicle file some ten
    times faster than the pure-Python one (sweeps load one per case).
    """


YamlLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
    |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
    |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
    |[-+]?\.(?:inf|Inf|INF)
    |\.(?:nan|NaN|NAN))$""", re.X),
    list("-+0123456789."),
)


class ConfigError(ValueError):
    """Invalid configuration: ``file`` and ``field`` locate it, ``reason`` explains it."""

    def __init__(self, file: str, field: str, reason: str) -> None:
        super().__init__(f"{file}: {field}: {reason}")
        self.file = file
        self.field = field
        self.reason = reason


def load_yaml_file(path: str | Path) -> dict[str, Any]:
    """Read a YAML mapping; a missing file or a YAML syntax error is a ConfigError."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(str(path), "<file>", f"cannot read: {exc.strerror or exc}") from exc
    return parse_yaml_text(text, str(path))


def packaged_names(package: str, folder: str) -> list[str]:
    """Names of the YAML files a package ships in ``folder`` (without ``.yaml``)."""
    return sorted(p.name[:-5] for p in (resources.files(package) / folder).iterdir() if p.name.endswith(".yaml"))


def load_named_yaml(package: str, folder: str, name_or_path: str | Path, base_dir: Path | None,
                    field: str, noun: str) -> tuple[dict[str, Any], str]:
    """(data, source) of a packaged file by name (``hs77``) or of a YAML path.

    A bare name is looked up in the package's ``folder``; anything else is a
    path, relative ones resolved against ``base_dir`` (e.g. a scenario's folder).
    """
    text = str(name_or_path)
    if not text.endswith((".yaml", ".yml")) and "/" not in text:
        resource = resources.files(package) / folder / f"{text}.yaml"
        if not resource.is_file():
            raise ConfigError(text, field, f"unknown {noun}; available: {packaged_names(package, folder)}")
        source = f"{folder}/{text}.yaml"
        return copy.deepcopy(_parse_packaged(resource.read_text(encoding="utf-8"), source)), source
    path = Path(text)
    if not path.is_absolute() and base_dir is not None:
        path = base_dir / path
    return load_yaml_file(path), str(path)


@functools.lru_cache(maxsize=64)
def _parse_packaged(text: str, source: str) -> dict[str, Any]:
    """Packaged files are read again for every case of a sweep: parse each text once."""
    return parse_yaml_text(text, source)


def parse_yaml_text(text: str, source: str) -> dict[str, Any]:
    """Parse YAML text that must hold a mapping at top level."""
    try:
        data = yaml.load(text, Loader=YamlLoader)  # noqa: S506 (safe subclass)
    except yaml.YAMLError as exc:
        raise ConfigError(source, "<file>", f"YAML syntax error: {exc}") from exc
    if not isinstance(data, Mapping):
        raise ConfigError(source, "<file>", "top level must be a mapping")
    return dict(data)


class Fields:
    """Typed, tracked access to one mapping of a config file.

    Every key read is recorded; :meth:`finish` then rejects the keys nobody
    asked for, which is how unknown (often misspelt) keys are caught.
    """

    def __init__(self, data: Any, source: str, path: str = "") -> None:
        if not isinstance(data, Mapping):
            raise ConfigError(source, path or "<root>", f"must be a mapping, got {type(data).__name__}")
        self.data = data
        self.source = source
        self.path = path
        self._used: set[str] = set()

    def where(self, key: str) -> str:
        """Dotted path of ``key`` inside this mapping."""
        return f"{self.path}.{key}" if self.path else key

    def error(self, key: str, reason: str) -> ConfigError:
        """A ConfigError located at ``key``."""
        return ConfigError(self.source, self.where(key), reason)

    def has(self, key: str) -> bool:
        """True when ``key`` is present (marks it used)."""
        self._used.add(key)
        return key in self.data

    def raw(self, key: str, default: Any = ...) -> Any:
        """Value of ``key``; missing without default is an error."""
        self._used.add(key)
        if key not in self.data or self.data[key] is None:
            if default is ...:
                raise self.error(key, "missing required field")
            return default
        return self.data[key]

    def number(self, key: str, default: Any = ..., *, positive: bool = False,
               nonnegative: bool = False) -> float:
        """A finite real number, optionally > 0 or >= 0."""
        value = self.raw(key, default)
        return check_number(value, self.source, self.where(key), positive=positive,
                            nonnegative=nonnegative)

    def integer(self, key: str, default: Any = ..., *, minimum: int | None = None) -> int:
        """An integer (bools rejected), optionally bounded below."""
        value = self.raw(key, default)
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(key, f"must be an integer, got {value!r}")
        if minimum is not None and value < minimum:
            raise self.error(key, f"must be >= {minimum}, got {value}")
        return value

    def string(self, key: str, default: Any = ...) -> str:
        """A non-empty string."""
        value = self.raw(key, default)
        if not isinstance(value, str) or not value:
            raise self.error(key, f"must be a non-empty string, got {value!r}")
        return value

    def choice(self, key: str, allowed: Sequence[str], default: Any = ...) -> str:
        """One of ``allowed``."""
        value = self.raw(key, default)
        if value not in allowed:
            raise self.error(key, f"must be one of {list(allowed)}, got {value!r}")
        return value

    def boolean(self, key: str, default: Any = ...) -> bool:
        """A YAML boolean."""
        value = self.raw(key, default)
        if not isinstance(value, bool):
            raise self.error(key, f"must be true or false, got {value!r}")
        return value

    def vector(self, key: str, length: int, default: Any = ...) -> tuple[float, ...]:
        """A list of ``length`` finite numbers."""
        value = self.raw(key, default)
        if not isinstance(value, (list, tuple)) or len(value) != length:
            raise self.error(key, f"must be a list of {length} numbers, got {value!r}")
        return tuple(check_number(v, self.source, f"{self.where(key)}[{i}]") for i, v in enumerate(value))

    def sub(self, key: str, default: Any = ...) -> Fields:
        """Nested mapping as its own Fields."""
        return Fields(self.raw(key, default), self.source, self.where(key))

    def items(self, key: str, default: Any = ...) -> list[Fields]:
        """A list of mappings, each as Fields with an indexed path."""
        value = self.raw(key, default)
        if not isinstance(value, list):
            raise self.error(key, "must be a list")
        return [Fields(v, self.source, f"{self.where(key)}[{i}]") for i, v in enumerate(value)]

    def finish(self, extra_allowed: Iterable[str] = ()) -> None:
        """Reject keys that were never read (unknown fields)."""
        allowed = self._used | set(extra_allowed)
        for key in self.data:
            if key not in allowed:
                raise ConfigError(self.source, self.where(str(key)), "unknown field")


def check_number(value: Any, source: str, field: str, *, positive: bool = False,
                 nonnegative: bool = False) -> float:
    """Validate one real number (no bools, no NaN/inf, optional sign)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(source, field, f"must be a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise ConfigError(source, field, f"must be finite, got {value}")
    if positive and value <= 0.0:
        raise ConfigError(source, field, f"must be > 0, got {value}")
    if nonnegative and value < 0.0:
        raise ConfigError(source, field, f"must be >= 0, got {value}")
    return value
