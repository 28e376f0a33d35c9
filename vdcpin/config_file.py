"""Reading and checking vdcpin's YAML files (elasticity sidecars, gains, study specs): safe
loading, bounded in size, without aliases or repeated keys, and errors that name the file, the
joint and the key but never echo what the file holds; and the check of a time setting."""

from __future__ import annotations

import math
import numbers
import re
from collections.abc import Collection, Mapping
from pathlib import Path

import yaml

from .exceptions import ConfigError

#: Largest file :func:`read_yaml` reads, bytes: far above any gains file or sidecar (a
#: 200-link chain's gains file, every value written out, is 98 kB), far below what would
#: exhaust memory.
MAX_FILE_BYTES = 4 * 2**20


class RefusedYAML(yaml.MarkedYAMLError):
    """Valid YAML that vdcpin's files may not hold (an alias, a repeated key)."""


class SafeNumberLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that also reads ``3e4``, ``3.0e4`` and ``7.0e-5`` as numbers, and
    refuses aliases and repeated keys.

    PyYAML follows YAML 1.1, where a float needs a dot and a signed exponent (``3.0e+4``); the
    other spellings, valid YAML 1.2 and common in data sheets, would be read as strings. Aliases
    (``*name``) let a 440-byte file expand to a billion values (the "billion laughs"), and a
    repeated key silently loses all but its last value.
    """

    def compose_node(self, parent: yaml.Node | None, index: object) -> yaml.Node | None:
        """The next node; a :class:`RefusedYAML` at an alias."""
        if self.check_event(yaml.AliasEvent):
            raise RefusedYAML(
                None,
                None,
                "aliases (*name) are not allowed: write the value out",
                self.peek_event().start_mark,
            )
        return super().compose_node(parent, index)

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict:
        """The mapping of ``node``; a :class:`RefusedYAML` at a key given twice."""
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            try:
                repeated = key in seen
                seen.add(key)
            except TypeError:  # unhashable: PyYAML's own error follows
                continue
            if repeated:
                raise RefusedYAML(
                    None, None, f"key '{label(key)}' given twice", key_node.start_mark
                )
        return super().construct_mapping(node, deep)


SafeNumberLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+.0123456789"),
)


def positive_time(value: float, key: str, file: str | None = None) -> float:
    """``value`` as a float of seconds, or a :class:`ConfigError` naming ``key`` (and the
    ``file`` it came from) if it is not a positive finite number (a period, a step, a
    duration)."""
    seconds = float(value)
    if not 0.0 < seconds < math.inf:
        raise ConfigError(f"must be a positive number of seconds, got {value}", file=file, key=key)
    return seconds


def shown(value: object) -> str:
    """``value`` for an error message: a number as itself, anything else by its kind and size,
    never its content (a file given in place of another must not be echoed) and never
    unbounded."""
    if isinstance(value, bool) or value is None:
        return "nothing" if value is None else str(value).lower()
    if isinstance(value, numbers.Real):
        return f"{float(value):g}"
    if isinstance(value, str):
        return f"text of {len(value)} characters" if len(value) > 40 else repr(value)
    if isinstance(value, Mapping):
        return f"a mapping of {len(value)} keys"
    if isinstance(value, list | tuple):
        return f"a list of {len(value)} items"
    return f"a value of type {type(value).__name__}"


def label(value: object) -> str:
    """A name the file gives (a key, a joint, a robot) for an error message, at most 40
    characters."""
    text = str(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _yaml_problem(error: yaml.YAMLError) -> str:
    """Where and what the YAML error is, without PyYAML's snippet of the file."""
    if not isinstance(error, yaml.MarkedYAMLError):
        return type(error).__name__
    mark = error.problem_mark or error.context_mark
    where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark else ""
    problem = "; ".join(part for part in (error.context, error.problem) if part)
    return where + (problem if len(problem) <= 200 else problem[:200] + "...")


def read_yaml(path: Path, what: str) -> object:
    """The document in ``path``, loaded safely; a :class:`ConfigError` naming the file otherwise
    (a file above :data:`MAX_FILE_BYTES`, not UTF-8, not YAML, or with an alias or a repeated
    key).

    Args:
        path: The file (UTF-8 text).
        what: What the file is, for the messages (``"sidecar"``, ``"gains file"``).
    """
    try:
        with Path(path).open("rb") as stream:
            raw = stream.read(MAX_FILE_BYTES + 1)
    except OSError as error:
        raise ConfigError(f"cannot read {what}: {error.strerror}", file=str(path)) from error
    if len(raw) > MAX_FILE_BYTES:
        raise ConfigError(
            f"not a {what}: larger than {MAX_FILE_BYTES // 2**20} MiB", file=str(path)
        )
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as error:
        raise ConfigError(f"not UTF-8 text: {error.reason}", file=str(path)) from error
    try:
        return yaml.load(text, Loader=SafeNumberLoader)
    except yaml.YAMLError as error:
        invalid = "" if isinstance(error, RefusedYAML) else "not valid YAML: "
        raise ConfigError(invalid + _yaml_problem(error), file=str(path)) from None


def number(value: object, file: str, joint: str | None, key: str) -> float:
    """``value`` as a finite float, or a :class:`ConfigError` naming file, joint and key."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ConfigError(f"must be a number, got {shown(value)}", file=file, joint=joint, key=key)
    result = float(value)
    if not math.isfinite(result):
        raise ConfigError(f"must be finite, got {result}", file=file, joint=joint, key=key)
    return result


def check_keys(entry: object, file: str, joint: str | None, allowed: tuple[str, ...]) -> dict:
    """``entry`` as a dict whose keys are all in ``allowed`` (``None`` gives ``{}``)."""
    if entry is None:
        return {}
    if not isinstance(entry, Mapping):
        raise ConfigError(
            f"must be a mapping of keys to values, got {shown(entry)}", file=file, joint=joint
        )
    for key in entry:
        if key not in allowed:
            raise ConfigError(
                f"unknown key (allowed: {', '.join(allowed)})",
                file=file,
                joint=joint,
                key=label(key),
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
        raise ConfigError(
            f"must map {kind} names to settings, got {shown(entry)}", file=file, key=key
        )
    for name in entry:
        if name not in known and not (defaults and name == "defaults"):
            where = "" if kind == "joint" else f"{kind} '{label(name)}': "
            raise ConfigError(
                f"{where}no such {kind} in the robot (is this file for another robot?); "
                f"its {kind}s: {', '.join(known)}",
                file=file,
                joint=label(name) if kind == "joint" else None,
            )
    return dict(entry)


def check_robot(top: Mapping, file: str, names: Collection[str]) -> None:
    """Refuse a file whose optional ``robot`` key names another robot than ``names`` (the
    robot's name and its URDF's ``<robot name>``): a file of a robot with the same joint names
    (ur5's on ur10) would otherwise be read without a word."""
    written = top.get("robot")
    if written is not None and str(written) not in names:
        raise ConfigError(
            f"written for robot '{label(written)}', not for this one "
            f"({' or '.join(sorted(set(names)))}): give this robot's file, or correct the key",
            file=file,
            key="robot",
        )
