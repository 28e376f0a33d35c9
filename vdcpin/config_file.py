"""Reading and checking vdcpin's YAML files (elasticity sidecars, gains): safe loading, and
errors that name the file, the joint and the key; and the check of a time setting."""

from __future__ import annotations

import math
import numbers
import re
from collections.abc import Mapping
from pathlib import Path

import yaml

from .exceptions import ConfigError


class SafeNumberLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that also reads ``3e4``, ``3.0e4`` and ``7.0e-5`` as numbers.

    PyYAML follows YAML 1.1, where a float needs a dot and a signed exponent (``3.0e+4``); the
    other spellings, valid YAML 1.2 and common in data sheets, would be read as strings.
    """


SafeNumberLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+.0123456789"),
)


def positive_time(value: float, key: str) -> float:
    """``value`` as a float of seconds, or a :class:`ConfigError` naming ``key`` if it is not a
    positive finite number (a period, a step, a duration)."""
    seconds = float(value)
    if not 0.0 < seconds < math.inf:
        raise ConfigError(f"must be a positive number of seconds, got {value}", key=key)
    return seconds


def read_yaml(path: Path, what: str) -> object:
    """The document in ``path``, loaded safely; a :class:`ConfigError` naming the file otherwise.

    Args:
        path: The file (UTF-8 text).
        what: What the file is, for the messages (``"sidecar"``, ``"gains file"``).
    """
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as error:
        raise ConfigError(f"cannot read {what}: {error.strerror}", file=str(path)) from error
    except UnicodeDecodeError as error:
        raise ConfigError(f"not UTF-8 text: {error.reason}", file=str(path)) from error
    try:
        return yaml.load(text, Loader=SafeNumberLoader)
    except yaml.YAMLError as error:
        raise ConfigError(f"not valid YAML: {error}", file=str(path)) from error


def number(value: object, file: str, joint: str | None, key: str) -> float:
    """``value`` as a finite float, or a :class:`ConfigError` naming file, joint and key."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ConfigError(f"must be a number, got {value!r}", file=file, joint=joint, key=key)
    result = float(value)
    if not math.isfinite(result):
        raise ConfigError(f"must be finite, got {value!r}", file=file, joint=joint, key=key)
    return result


def check_keys(entry: object, file: str, joint: str | None, allowed: tuple[str, ...]) -> dict:
    """``entry`` as a dict whose keys are all in ``allowed`` (``None`` gives ``{}``)."""
    if entry is None:
        return {}
    if not isinstance(entry, Mapping):
        raise ConfigError(
            f"must be a mapping of keys to values, got {entry!r}", file=file, joint=joint
        )
    for key in entry:
        if key not in allowed:
            raise ConfigError(
                f"unknown key (allowed: {', '.join(allowed)})",
                file=file,
                joint=joint,
                key=str(key),
            )
    return dict(entry)


def check_names(
    entry: object, file: str, known: list[str], kind: str, key: str, *, defaults: bool = False
) -> dict:
    """``entry`` as a dict keyed by names of ``known``.

    Args:
        entry: A mapping from joint or link names to their settings (``None`` gives ``{}``).
        file: Name reported in errors.
        known: The robot's names of that kind.
        kind: ``"joint"`` or ``"link"``, for the message.
        key: The key that holds ``entry`` (``"joints"``, ``"links"``).
        defaults: Whether a ``defaults`` entry is allowed beside the names.
    """
    if entry is None:
        return {}
    if not isinstance(entry, Mapping):
        raise ConfigError(f"must map {kind} names to settings, got {entry!r}", file=file, key=key)
    for name in entry:
        if name not in known and not (defaults and name == "defaults"):
            where = "" if kind == "joint" else f"{kind} '{name}': "
            raise ConfigError(
                f"{where}no such {kind} in the robot (is this file for another robot?); "
                f"its {kind}s: {', '.join(known)}",
                file=file,
                joint=str(name) if kind == "joint" else None,
            )
    return dict(entry)
