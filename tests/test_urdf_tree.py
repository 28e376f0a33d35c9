"""Tests of vdcpin.urdf_tree: the URDF's kinematic tree, checked before Pinocchio builds it."""

from __future__ import annotations

from pathlib import Path
from xml.etree import ElementTree

import pinocchio as pin
import pytest

import vdcpin
from vdcpin.robot_sources import resolve_source
from vdcpin.urdf_tree import inspect_urdf

INERTIAL = (
    '<inertial><mass value="1"/>'
    '<inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>'
)
LIMIT = '<limit lower="-1" upper="1" effort="10" velocity="1"/>'


def urdf_text(joints: list[tuple[str, str, str, str]], extra: str = "") -> str:
    """A URDF with a unit-mass link per joint child; ``joints`` is (name, type, parent, child)."""
    links = [joints[0][2]] + [child for _, _, _, child in joints]
    parts = [f'<link name="{links[0]}"/>']
    parts += [f'<link name="{link}">{INERTIAL}</link>' for link in dict.fromkeys(links[1:])]
    for name, kind, parent, child in joints:
        parts.append(
            f'<joint name="{name}" type="{kind}"><parent link="{parent}"/>'
            f'<child link="{child}"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>'
            f"{LIMIT if kind in ('revolute', 'prismatic') else ''}</joint>"
        )
    return '<robot name="test">' + "".join(parts) + extra + "</robot>"


def write(tmp_path: Path, text: str, name: str = "arm.urdf") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def moving_joints_in_file(path: Path) -> list[str]:
    """Non-fixed joints in file order, read with the standard library."""
    root = ElementTree.parse(path).getroot()
    return [j.get("name") for j in root.findall("joint") if j.get("type") != "fixed"]


@pytest.fixture(scope="module")
def ur5_tree():
    return inspect_urdf(resolve_source("ur5").urdf_path)


@pytest.fixture(scope="module")
def panda_tree():
    return inspect_urdf(resolve_source("panda").urdf_path)


def test_ur5_tree_matches_the_file_and_pinocchio(ur5_tree):
    path = resolve_source("ur5").urdf_path
    root = ElementTree.parse(path).getroot()
    assert set(ur5_tree.joints) == {j.get("name") for j in root.findall("joint")}
    assert set(ur5_tree.links) == {link.get("name") for link in root.findall("link")}
    assert ur5_tree.base_link == "world"
    assert ur5_tree.is_serial()
    chain = ur5_tree.serial_chain()
    assert chain == list(pin.buildModelFromUrdf(str(path)).names)[1:]
    assert chain == moving_joints_in_file(path)
    assert ur5_tree.chain_to("tool0") == chain
    assert ur5_tree.candidate_tips() == ["ee_link", "tool0"]


def test_links_list_parents_first(ur5_tree, panda_tree):
    for tree in (ur5_tree, panda_tree):
        seen = {tree.base_link}
        for link in tree.links[1:]:
            assert tree.joints[tree.parent_joint[link]].parent in seen
            seen.add(link)


def test_panda_branches_at_the_fingers(panda_tree):
    assert not panda_tree.is_serial()
    assert {"panda_leftfinger", "panda_rightfinger"} <= set(panda_tree.candidate_tips())
    arm = [f"panda_joint{i}" for i in range(1, 8)]
    assert panda_tree.chain_to("panda_hand") == arm
    assert panda_tree.chain_to("panda_leftfinger") == [*arm, "panda_finger_joint1"]
    assert panda_tree.chain_to("panda_link0") == []


def test_branching_tree_lists_candidate_tips(tmp_path):
    path = write(
        tmp_path,
        urdf_text(
            [
                ("j1", "revolute", "base", "l1"),
                ("ja", "revolute", "l1", "tip_a"),
                ("jb", "revolute", "l1", "tip_b"),
            ]
        ),
    )
    tree = inspect_urdf(path)
    assert not tree.is_serial()
    assert tree.candidate_tips() == ["tip_a", "tip_b"]
    with pytest.raises(vdcpin.RobotModelError) as info:
        tree.serial_chain()
    assert str(info.value).startswith(str(path))
    assert str(info.value).endswith("candidate tips: tip_a, tip_b")
    assert tree.chain_to("tip_b") == ["j1", "jb"]


def test_fixed_side_branch_keeps_the_chain_serial(tmp_path):
    path = write(
        tmp_path,
        urdf_text(
            [
                ("j1", "revolute", "base", "l1"),
                ("camera_mount", "fixed", "l1", "camera"),
                ("j2", "continuous", "l1", "l2"),
                ("flange", "fixed", "l2", "tool"),
            ]
        ),
    )
    tree = inspect_urdf(path)
    assert tree.is_serial()
    assert tree.serial_chain() == ["j1", "j2"]
    assert tree.candidate_tips() == ["camera", "tool"]


def test_branch_through_fixed_joints_is_a_branch(tmp_path):
    path = write(
        tmp_path,
        urdf_text(
            [
                ("mount_a", "fixed", "base", "a"),
                ("mount_b", "fixed", "base", "b"),
                ("ja", "revolute", "a", "tip_a"),
                ("jb", "revolute", "b", "tip_b"),
            ]
        ),
    )
    assert not inspect_urdf(path).is_serial()


def test_unknown_tip_lists_candidates(panda_tree):
    with pytest.raises(vdcpin.RobotModelError) as info:
        panda_tree.chain_to("panda_gripper")
    message = str(info.value)
    assert "tip link 'panda_gripper' is not in the URDF" in message
    assert "panda_leftfinger" in message and "panda_rightfinger" in message
    assert info.value.file == str(resolve_source("panda").urdf_path)


@pytest.mark.parametrize("kind", ["floating", "planar"])
def test_multi_dof_joint_on_the_chain_is_refused(tmp_path, kind):
    path = write(
        tmp_path,
        urdf_text([("free", kind, "base", "l1"), ("j2", "revolute", "l1", "l2")]),
    )
    tree = inspect_urdf(path)
    with pytest.raises(vdcpin.RobotModelError, match=f"joint type '{kind}'") as info:
        tree.check_chain(tree.serial_chain())
    assert info.value.joint == "free"
    assert info.value.file == str(path)


def test_mimic_joint_on_the_chain_is_refused(tmp_path):
    text = urdf_text([("j1", "revolute", "base", "l1"), ("j2", "revolute", "l1", "l2")])
    text = text.replace(f"{LIMIT}</joint></robot>", f'{LIMIT}<mimic joint="j1"/></joint></robot>')
    tree = inspect_urdf(write(tmp_path, text))
    assert tree.joints["j2"].mimic == "j1"
    with pytest.raises(vdcpin.RobotModelError, match="mimic joint") as info:
        tree.check_chain(tree.serial_chain())
    assert info.value.joint == "j2"


def test_chain_without_moving_joint_is_refused(tmp_path):
    path = write(tmp_path, urdf_text([("weld", "fixed", "base", "l1")]))
    tree = inspect_urdf(path)
    assert tree.serial_chain() == []
    with pytest.raises(vdcpin.RobotModelError, match="no moving joint"):
        tree.check_chain([])


ONE = [("j1", "revolute", "base", "l1")]
BROKEN = [
    pytest.param(
        '<robot name="r"><link name="a">\n</robot>', "not well-formed XML", None, id="malformed"
    ),
    pytest.param("not xml at all", "not well-formed XML", None, id="not-xml"),
    pytest.param('<sdf version="1.6"/>', "the root element is <sdf>", None, id="not-urdf"),
    pytest.param('<robot name="r"></robot>', "exactly one root link, found 0", None, id="no-link"),
    pytest.param(
        urdf_text(ONE, '<link name="stray"/>'), "found 2: base, stray", None, id="two-roots"
    ),
    pytest.param(
        urdf_text(ONE).replace('child link="l1"', 'child link="l9"'),
        "refers to link 'l9', which is not defined",
        "j1",
        id="missing-link",
    ),
    pytest.param(
        urdf_text([*ONE, ("j2", "revolute", "base", "l1")]),
        "two parent joints",
        "j2",
        id="two-parents",
    ),
    pytest.param(
        urdf_text([*ONE, ("j1", "revolute", "l1", "l2")]),
        "joint names must be unique; repeated: j1",
        None,
        id="duplicate-joint",
    ),
    pytest.param(
        urdf_text(ONE, '<link name="l1"/>'),
        "link names must be unique; repeated: l1",
        None,
        id="duplicate-link",
    ),
    pytest.param(
        urdf_text(ONE).replace(LIMIT, ""),
        "a revolute joint needs a <limit> element",
        "j1",
        id="no-limit",
    ),
    pytest.param(
        urdf_text([*ONE, ("ja", "revolute", "la", "lb"), ("jb", "revolute", "lb", "la")]),
        "links la, lb are not attached to the root link 'base'",
        None,
        id="loop",
    ),
]


@pytest.mark.parametrize(("text", "message", "joint"), BROKEN)
def test_broken_urdf_names_the_file(tmp_path, text, message, joint):
    path = write(tmp_path, text)
    with pytest.raises(vdcpin.RobotModelError) as info:
        inspect_urdf(path)
    assert message in str(info.value)
    assert str(info.value).startswith(f"{path}: ")
    assert info.value.file == str(path)
    assert info.value.joint == joint
