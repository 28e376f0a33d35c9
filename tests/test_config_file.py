"""Tests of vdcpin.config_file: the one YAML loader every file goes through, bounded and
strict, and errors that never echo what a file holds."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

import vdcpin
from vdcpin.baselines import BASELINE_CLASSES, read_baseline_gains
from vdcpin.config_file import MAX_FILE_BYTES, read_yaml
from vdcpin.studies.space import search_space
from vdcpin.studies.sweep import SweepSpec
from vdcpin.vdc.gains import load_gains

#: paper_2dof's joints, each with a valid entry.
JOINTS = (
    "joints:\n"
    "  joint1: {stiffness: 1.0e+4, motor_inertia: 2.0, motor_friction: 1.0}\n"
    "  joint2: {stiffness: 1.0e+4, motor_inertia: 2.0, motor_friction: 1.0}\n"
)


def alias_bomb(levels: int) -> str:
    """A YAML flow list that aliases expand to 10**levels strings ("billion laughs")."""
    text = "&l1 [x, x, x, x, x, x, x, x, x, x]"
    for level in range(2, levels + 1):
        text = f"&l{level} [{text}" + f", *l{level - 1}" * 9 + "]"
    return text


@pytest.fixture(scope="module")
def paper() -> vdcpin.Robot:
    return vdcpin.load_robot("paper_2dof")


def _load(kind: str, path: Path, robot: vdcpin.Robot) -> object:
    """Read ``path`` as the ``kind`` of file vdcpin reads."""
    if kind == "sidecar":
        return vdcpin.load_robot("paper_2dof", elastic=path)
    if kind == "gains":
        return load_gains(path, robot)
    if kind == "baselines":
        return read_baseline_gains(robot, BASELINE_CLASSES["ct-pd"], path)
    return SweepSpec.load(path)


BOMBS = [  # where a value is checked, and the check formats it in its error
    pytest.param("sidecar", "joints:\n  joint1:\n    stiffness: BOMB\n", id="stiffness"),
    pytest.param("sidecar", JOINTS + "gravity: [BOMB, 0, 0]\n", id="gravity"),
    pytest.param("gains", "joints:\n  joint1: {k_p: BOMB}\n", id="gains"),
    pytest.param("baselines", "ct-pd: {K_p: [BOMB, 1.0]}\n", id="baselines"),
    pytest.param("sweep", "robots: [paper_2dof]\ncontrollers: [vdc]\ncases: BOMB\n", id="sweep"),
]


@pytest.mark.parametrize(("kind", "text"), BOMBS)
def test_an_alias_bomb_is_refused_in_one_short_line(tmp_path, paper, kind, text):
    """Aliases are refused where they stand: 290 bytes of aliases make a million strings
    (440 bytes a billion), which the checks formatted whole into their errors (megabytes, or
    without end)."""
    path = tmp_path / "bomb.yaml"
    path.write_text(text.replace("BOMB", alias_bomb(6)))
    assert path.stat().st_size < 1000
    with pytest.raises(vdcpin.ConfigError) as info:
        _load(kind, path, paper)
    message = str(info.value)
    assert message.startswith(f"{path}: line ") and "aliases (*name) are not allowed" in message
    assert len(message) < len(str(path)) + 100 and "\n" not in message


@pytest.mark.parametrize(
    ("text", "line", "key"),
    [
        pytest.param(JOINTS + JOINTS, 4, "joints", id="top-level"),
        pytest.param(JOINTS + "  joint1: {stiffness: 2.0}\n", 4, "joint1", id="joint"),
        pytest.param(
            "joints:\n  joint1: {stiffness: 1.0, stiffness: 2.0}\n", 2, "stiffness", id="value"
        ),
    ],
)
def test_a_repeated_key_is_refused_naming_the_file_line_and_key(tmp_path, text, line, key):
    """PyYAML keeps the last of repeated keys without a word."""
    path = tmp_path / "arm.elastic.yaml"
    path.write_text(text)
    with pytest.raises(vdcpin.ConfigError) as info:
        vdcpin.load_robot("paper_2dof", elastic=path)
    assert re.fullmatch(
        rf"{re.escape(str(path))}: line {line}, column \d+: key '{key}' given twice",
        str(info.value),
    )


#: A file given in place of a gains file (the shape of /etc/passwd).
PASSWD = "".join(
    f"{user}:x:{uid}:{uid}:{user}:/home/{user}:/bin/sh\n"
    for uid, user in enumerate(["root", "daemon", "alice", "bob"])
)


@pytest.mark.parametrize(
    "read",
    [
        pytest.param(lambda path, robot: load_gains(path, robot), id="gains"),
        pytest.param(
            lambda path, robot: read_baseline_gains(robot, BASELINE_CLASSES["ct"], path),
            id="baseline-gains",
        ),
        pytest.param(lambda path, robot: search_space(robot, "vdc", start=path), id="start"),
        pytest.param(lambda path, robot: search_space(robot, "fl", start=path), id="start-fl"),
    ],
)
def test_a_file_of_another_kind_is_refused_without_echoing_it(tmp_path, paper, read):
    """``--gains /etc/passwd``, ``--baseline-gains``, ``tune --start``: the error says what
    is wrong, not what the file holds (it went into the message, and a sweep's table)."""
    path = tmp_path / "passwd"
    path.write_text(PASSWD)
    with pytest.raises(vdcpin.ConfigError) as info:
        read(path, paper)
    message = str(info.value)
    folded = len(PASSWD.strip())  # YAML reads the lines as one text, newlines as spaces
    assert (
        message == f"{path}: must be a mapping of keys to values, got text of {folded} characters"
    )


def test_a_yaml_error_gives_its_place_without_the_text_around_it(tmp_path, paper):
    path = tmp_path / "arm.gains.yaml"
    path.write_text("joints:\n  joint1: {k_p: [1.0, 2.0}\napi_token: hunter2\n")
    with pytest.raises(vdcpin.ConfigError) as info:
        load_gains(path, paper)
    message = str(info.value)
    assert message.startswith(f"{path}: not valid YAML: line 2, column ")
    assert "hunter2" not in message and "k_p" not in message and "\n" not in message


def test_a_file_larger_than_any_vdcpin_file_is_not_read(tmp_path, paper):
    """A device or a log given as a gains file (``--gains /dev/zero`` read without end)."""
    path = tmp_path / "big.gains.yaml"
    path.write_bytes(b"# comment\n" * (MAX_FILE_BYTES // 10 + 1))
    with pytest.raises(vdcpin.ConfigError, match="not a gains file: larger than 4 MiB"):
        load_gains(path, paper)
    path.write_bytes(b"# comment\n" * (MAX_FILE_BYTES // 10))
    assert read_yaml(path, "gains file") is None


def test_every_yaml_file_goes_through_read_yaml():
    """The loader's checks hold only if no module loads YAML by itself."""
    package = Path(vdcpin.__file__).parent
    sources = [*package.rglob("*.py"), *(package.parent / "apps").rglob("*.py")]
    loading = [
        path.name
        for path in sources
        if re.search(r"yaml\.(safe_|full_|unsafe_)?load(_all)?\(", path.read_text())
    ]
    assert loading == ["config_file.py"]
